//! `kinrel`: kinematic reliability of robotic manipulators, from the command line (the commands
//! are in the library target, `src/lib.rs`).

fn main() -> std::process::ExitCode {
    kinrel_cli::main()
}
