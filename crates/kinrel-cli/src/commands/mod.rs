//! One module per subcommand.

mod fk;
mod run;

use crate::args::{Cli, Command};

/// Runs the chosen subcommand.
pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run(a) => run::run(&a),
        Command::Fk(a) => fk::run(&a),
        Command::Ik(a) => anyhow::bail!("ik: {} is not available in this build", a.robot.display()),
    }
}
