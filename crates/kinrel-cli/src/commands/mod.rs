//! One module per subcommand.

mod error;
mod fk;
mod ik;
mod run;

use crate::args::{Cli, Command};

/// Runs the chosen subcommand.
pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run(a) => run::run(&a),
        Command::Fk(a) => fk::run(&a),
        Command::Error(a) => error::run(&a),
        Command::Ik(a) => ik::run(&a),
    }
}
