//! `kinrel`: kinematic reliability of robotic manipulators, from the command line.
//!
//! Thin by design: parse the arguments, load the study, call the library, print a table or one
//! JSON document. Errors go to stderr with a non-zero exit code.
//!
//! The commands are a library so that the binary (`src/main.rs`) and the Python module's
//! `Study.run` (crates/kinrel-py) run the same code: [`run`] parses a command line and runs it.

mod args;
mod commands;
#[cfg(test)]
mod fuzz;
mod output;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::Parser;

/// Parses `args` (the program name first, as `std::env::args_os` gives them) and runs the
/// subcommand, printing as the binary does.
///
/// # Errors
/// Arguments clap refuses (its message, or the help text for `--help`), or the subcommand's error.
pub fn run<I, T>(args: I) -> anyhow::Result<()>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    commands::dispatch(args::Cli::try_parse_from(args)?)
}

/// The binary's `main`: parses the process's arguments (clap prints help, version and usage
/// errors and exits), runs the subcommand, and reports an error on stderr with exit code 1.
pub fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
