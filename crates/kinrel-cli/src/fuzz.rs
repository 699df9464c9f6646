//! Fuzzing of the command-line parser (proptest, stable Rust): random argument vectors built
//! from every subcommand, every option, and values that have broken parsers (extremes,
//! non-finite numbers, malformed lists and shards, empty strings, lone dashes). The property: the
//! parser answers every vector (a parsed command, or a usage error that clap reports with exit
//! code 2) and never panics; a list option gives finite numbers only.
//!
//! Short budget by default; a long run:
//!
//! ```text
//! KINREL_FUZZ_CASES=1000000 cargo test --release -p kinrel-cli --lib fuzz
//! ```

use clap::Parser;
use proptest::prelude::*;

use crate::args::{Cli, Command};

const WORDS: &[&str] = &[
    "run",
    "fk",
    "ik",
    "error",
    "analyze",
    "sensitivity",
    "path",
    "map",
    "merge",
    "design",
    "iso9283",
    "help",
    "--q",
    "--position",
    "--orientation",
    "--from",
    "--starts",
    "--seed",
    "--samples",
    "--target-cov",
    "--e-max",
    "--model",
    "--sample-fuzzy-as",
    "--optimizer",
    "--alpha-levels",
    "--alpha-cut",
    "--form-starts",
    "--target-pf",
    "--reliability",
    "--quiet",
    "--method",
    "--export-samples",
    "--json",
    "--metric",
    "--plane",
    "--offset",
    "--range",
    "--step",
    "--shard",
    "--csv",
    "-o",
    "--force",
    "--allow-empty",
    "--strict",
    "--robots",
    "--cycles",
    "--scale",
    "--bootstrap",
    "--exact",
    "-h",
    "--version",
    "--",
    "-",
    "",
    "examples/fuzzy-3r.toml",
    "no-such.toml",
    "0",
    "-0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "1e-320",
    "18446744073709551616",
    "1000000000000000",
    "0,0,0",
    "10,20,30",
    "1,,2",
    ",",
    "1,nan,2",
    "1e308,1e308,1e308",
    "0/0",
    "1/3",
    "4/3",
    "3/8",
    "x/y",
    "/",
    "mcs,fosm",
    "mcs,,",
    "sofm,form",
    "fuzzy",
    "bogus",
    "xz",
    "xyz",
    "qq",
    "linear",
    "exact",
    "triangular",
    "uniform",
    "-0.25,0.25",
    "0.1",
    "é",
    "--q=1,2,3",
    "--step=-0.05",
];

fn argv() -> impl Strategy<Value = Vec<String>> {
    prop::collection::vec(0..WORDS.len(), 0..12)
        .prop_map(|ix| std::iter::once("kinrel").chain(ix.into_iter().map(|i| WORDS[i])).map(str::to_owned).collect())
}

fn cases() -> u32 {
    std::env::var("KINREL_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(5000)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn argument_vectors_parse_or_are_usage_errors(args in argv()) {
        match Cli::try_parse_from(&args) {
            Ok(cli) => {
                // Lists that parsed hold finite numbers only.
                if let Command::Fk(a) = &cli.command {
                    prop_assert!(a.q.0.iter().all(|v| v.is_finite()), "{args:?}");
                }
            }
            Err(e) => {
                // Help and version are "errors" that print and exit 0; everything else is a
                // usage error, exit code 2.
                let code = e.exit_code();
                prop_assert!(code == 0 || code == 2, "{args:?}: exit code {code}");
                let _ = e.render().to_string();
            }
        }
    }
}

/// The generator reaches real commands (a harness that only makes usage errors tests little).
/// Reference: `fk examples/fuzzy-3r.toml --q 10,20,30` by hand.
#[test]
fn the_generator_reaches_a_parsed_command() {
    let cli = Cli::try_parse_from(["kinrel", "fk", "examples/fuzzy-3r.toml", "--q", "10,20,30"]).unwrap();
    let Command::Fk(a) = cli.command else { panic!("not fk") };
    assert_eq!(a.q.0, vec![10.0, 20.0, 30.0]);
    for w in ["fk", "examples/fuzzy-3r.toml", "--q", "10,20,30"] {
        assert!(WORDS.contains(&w), "{w}");
    }
}
