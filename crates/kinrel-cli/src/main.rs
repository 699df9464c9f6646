//! `kinrel`: kinematic reliability of robotic manipulators, from the command line.
//!
//! Thin by design: parse the arguments, load the study, call the library, print a table or one
//! JSON document. Errors go to stderr with a non-zero exit code.

mod args;
mod commands;
#[cfg(test)]
mod fuzz;
mod output;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
