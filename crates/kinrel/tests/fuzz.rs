//! Mutation fuzzing of the study reader (TOML parse, then validation into a scenario, with the
//! forward kinematics and the linear pose error at the home configuration) and of the URDF
//! reader, driven by proptest so that it runs on stable Rust and shrinks a failure to a small
//! reproducer.
//!
//! Seeds: every study and URDF of `examples/` and `tests/data/`, and the reproducers of
//! `tests/fuzz/corpus/`. Each case applies 1–6 mutations (a value replaced by an interesting one,
//! a line deleted, duplicated, swapped or inserted, a character changed, the text truncated) and
//! reads the result. The property: no panic, no abort (a stack overflow or a failed allocation
//! ends the test binary), no hang (every case answers within a minute) — an error is a fine
//! answer, and every error names a field, a file or a line.
//!
//! The default budget is short (CI); a long run sets the number of cases:
//!
//! ```text
//! KINREL_FUZZ_CASES=1000000 cargo test --release -p kinrel --test fuzz -- --nocapture
//! ```

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use kinrel::mechanism::urdf::chain_from_urdf_text;
use kinrel::propagation::{ErrorKind, ModelKind};
use kinrel::study::{Study, parse_spec};
use kinrel::units::Units;
use proptest::prelude::*;
use proptest::test_runner::Config;

/// The number of cases of each fuzz target: `KINREL_FUZZ_CASES`, else a short CI budget.
fn cases(default: u32) -> u32 {
    std::env::var("KINREL_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn config(default: u32) -> Config {
    Config { cases: cases(default), failure_persistence: None, max_shrink_iters: 2000, ..Config::default() }
}

/// The seed files with an extension `ext`, in a fixed order: examples, test data, corpus.
fn seeds(ext: &str) -> Vec<(PathBuf, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in [root.join("../../examples"), root.join("tests/data"), root.join("tests/fuzz/corpus")] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == ext))
            .collect();
        files.sort();
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            out.push((f, text));
        }
    }
    assert!(!out.is_empty());
    out
}

/// Values that have broken readers: extremes, non-finite numbers, wrong types, deep or long
/// expressions, two distribution keys, empty lists.
const VALUES: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "1000000000000000",
    "18446744073709551615",
    "9223372036854775807",
    "\"\"",
    "\"t\"",
    "\"x\"",
    "[]",
    "[0]",
    "[0, 0, 0]",
    "[1e308, 1e308, 1e308]",
    "[[0, 0, 0]]",
    "{}",
    "true",
    "{ normal = [0, 1], uniform = [0, 1] }",
    "{ triangular = [1, 0, -1] }",
    "{ normal = [0, -1] }",
    "\"((((((((((((t))))))))))))\"",
    "\"----------t\"",
    "\"sin(sin(sin(sin(t))))^t^t^t\"",
    "\"1/0\"",
    "\"ln(-1)\"",
];

/// Lines that have broken readers.
const LINES: &[&str] = &[
    "samples = 1000000000000000",
    "samples = 0",
    "alpha_levels = []",
    "methods = []",
    "methods = [\"mcs\", \"mcs\"]",
    "seed = -1",
    "[methods]",
    "[limit]",
    "[[analysis]]",
    "[[map]]\nname = \"m\"\nmetrics = [\"error\"]\nplane = \"xz\"\nrange = [-1, 1]\nstep = 1e-9",
    "[[map]]\nname = \"m\"\nmetrics = [\"error\"]\nplane = \"xyz\"\nrange = [0, 1]\nstep = 0.5",
    "[path]\ncurve = { x = \"t\", y = \"0\", z = \"0\", t = { from = 0, to = 1, count = 100001 } }",
    "[path]\ncurve = { x = \"t\", y = \"0\", z = \"0\", t = { from = 0, to = 1e300, step = 1e-300 } }",
    "[path]\npoints = [[0, 0, 0], [1e308, 0, 0]]",
    "include = \"ur5.toml\"",
    "include = \"fuzz.toml\"",
    "urdf = \"ur5.urdf\"",
    "home = [1e308]",
    "x = [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]",
    "<a><b><c><d><e><f><g><h><i><j></j></i></h></g></f></e></d></c></b></a>",
    "<texture/>",
    "<mimic joint=\"a\" multiplier=\"nan\"/>",
    "<joint name=\"x\" type=\"revolute\"><parent link=\"base_link\"/><child link=\"base_link\"/></joint>",
];

/// Characters that break structure.
const CHARS: &[char] = &['[', ']', '{', '}', '=', '"', ',', '.', '#', '\n', '-', '0', '<', '>', '/', '\'', 'é'];

/// One mutation: which operation, and two numbers that pick where and what.
#[derive(Debug, Clone)]
struct Mutation(u8, usize, usize);

fn mutation() -> impl Strategy<Value = Mutation> {
    (0u8..7, any::<usize>(), any::<usize>()).prop_map(|(op, a, b)| Mutation(op, a, b))
}

/// Whether `c` belongs to a value token (number, bare word, quoted string).
fn token_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-' | '_' | '"')
}

/// Applies the mutations to `text`, line by line (so that every edit keeps valid UTF-8).
fn mutate(text: &str, ms: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    for Mutation(op, a, b) in ms {
        let n = lines.len();
        let i = a % n;
        match op {
            // Replace the value token nearest to a position of line i.
            0 => {
                let chars: Vec<char> = lines[i].chars().collect();
                if let Some(p) = (0..chars.len()).map(|k| (b + k) % chars.len()).find(|&k| token_char(chars[k])) {
                    let (mut s, mut e) = (p, p);
                    while s > 0 && token_char(chars[s - 1]) {
                        s -= 1;
                    }
                    while e < chars.len() && token_char(chars[e]) {
                        e += 1;
                    }
                    let v = VALUES[b % VALUES.len()];
                    lines[i] = chars[..s].iter().collect::<String>() + v + &chars[e..].iter().collect::<String>();
                }
            }
            1 if n > 1 => {
                lines.remove(i);
            }
            2 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            3 => lines.insert(i, LINES[b % LINES.len()].to_owned()),
            4 => {
                let mut chars: Vec<char> = lines[i].chars().collect();
                let c = CHARS[b % CHARS.len()];
                if chars.is_empty() {
                    chars.push(c);
                } else {
                    let k = b % chars.len();
                    chars[k] = c;
                }
                lines[i] = chars.into_iter().collect();
            }
            5 => lines.truncate(i.max(1)),
            _ => lines.swap(i, b % n),
        }
    }
    lines.join("\n")
}

/// Reads a study text as the file `path` (so that its includes and URDF resolve), and runs the
/// cheap computations every command starts with.
fn read_study(text: &str, path: &Path) -> Result<(), String> {
    let spec = parse_spec(text, path).map_err(|e| e.to_string())?;
    let study = Study::from_spec(spec, path).map_err(|e| e.to_string())?;
    let robot = study.scenario.robot();
    let chain = &robot.chain;
    let _ = chain.pose(&robot.home);
    let _ = chain.jacobian(&robot.home);
    if let Some(mech) = study.scenario.closed_chain() {
        // A closed chain: its error at home, and its IK a little away from home.
        let _ = kinrel::analysis::pose::closed_error(
            mech,
            study.scenario.inputs(),
            &mech.home,
            ModelKind::Exact,
            ErrorKind::Translation,
        );
        let p = mech.platform_pose(&mech.home).translation.vector + nalgebra::Vector3::repeat(0.01 * mech.size);
        let _ = mech.inverse(&kinrel::mechanism::closed::PlatformTarget { position: p, rpy: None }, None);
    } else if study.scenario.parallel_manipulator().is_none() {
        let _ = kinrel::analysis::pose::serial_error(
            chain,
            study.scenario.inputs(),
            &robot.home,
            ModelKind::Linear,
            ErrorKind::Translation,
        );
    }
    Ok(())
}

/// An error message names what it is about: a file (a path), a field (between backticks) or a
/// line.
fn names_something(msg: &str) -> bool {
    msg.contains('/') || msg.contains('`') || msg.contains("line")
}

/// A case must answer within this (a hang is a failure).
const HANG: Duration = Duration::from_secs(60);

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn mutated_studies_are_read_or_refused(seed in any::<usize>(), ms in prop::collection::vec(mutation(), 1..7)) {
        let all = seeds("toml");
        let (path, text) = &all[seed % all.len()];
        let mutated = mutate(text, &ms);
        let t0 = Instant::now();
        if let Err(msg) = read_study(&mutated, path) {
            prop_assert!(names_something(&msg), "the error names nothing: {msg}");
        }
        prop_assert!(t0.elapsed() < HANG, "{:?} on\n{mutated}", t0.elapsed());
    }
}

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn mutated_urdfs_are_read_or_refused(seed in any::<usize>(), ms in prop::collection::vec(mutation(), 1..7)) {
        let all = seeds("urdf");
        let (path, text) = &all[seed % all.len()];
        let mutated = mutate(text, &ms);
        let t0 = Instant::now();
        for (base, tip) in [("base_link", "tool0"), ("base", "tool"), ("base", "tip")] {
            if let Err(e) = chain_from_urdf_text(&mutated, path, base, tip, Units::M_RAD) {
                let msg = e.to_string();
                prop_assert!(names_something(&msg), "the error names nothing: {msg}");
            }
        }
        prop_assert!(t0.elapsed() < HANG, "{:?} on\n{mutated}", t0.elapsed());
    }
}

/// The reproducers of the crashes the fuzzer and the bad-input catalogue found, at their full
/// size (too large to keep as files): each is refused with a message naming the limit, where it
/// used to overflow the stack or abort on an allocation.
#[test]
fn the_crash_reproducers_are_refused() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let base = std::fs::read_to_string(root.join("../../examples/sofm-6dof-arbitrary.toml")).unwrap();
    let path = root.join("../../examples/sofm-6dof-arbitrary.toml");
    let curve = |x: &str| {
        let start = base.find("x = \"").unwrap();
        let end = start + base[start..].find('\n').unwrap();
        let line = &base[start..end];
        let q = line[5..].find('"').unwrap() + 5;
        base.replacen(line, &format!("x = \"{x}\"{}", &line[q + 1..]), 1)
    };
    for (what, text, needle) in [
        ("12,000 parentheses", curve(&format!("{}t{}", "(".repeat(12_000), ")".repeat(12_000))), "characters"),
        ("100,000 minuses", curve(&format!("{}t", "-".repeat(100_000))), "characters"),
        ("a sum of 200,000 terms", curve(&vec!["t"; 200_000].join("+")), "characters"),
        ("300 parentheses", curve(&format!("{}t{}", "(".repeat(300), ")".repeat(300))), "levels"),
        ("samples = 1e15", base.replacen("samples = ", "samples = 1000000000000000 #", 1), "100000000000"),
    ] {
        let e = read_study(&text, &path).expect_err(what);
        assert!(e.contains(needle), "{what}: {e}");
    }
    let deep = format!("<robot name=\"r\">{}{}</robot>", "<a>".repeat(100_000), "</a>".repeat(100_000));
    let e = chain_from_urdf_text(&deep, Path::new("deep.urdf"), "a", "b", Units::M_RAD).unwrap_err().to_string();
    assert!(e.contains("nests more than 100 levels"), "{e}");
}

/// The mutator itself: each operation does what it says (a fuzzer that mutates nothing finds
/// nothing). Reference: the edits by hand.
#[test]
fn the_mutations_edit_the_text() {
    let t = "a = 1\nb = 2";
    assert_eq!(mutate(t, &[Mutation(0, 0, 4)]), "a = 1e308\nb = 2");
    assert_eq!(mutate(t, &[Mutation(1, 1, 0)]), "a = 1");
    assert_eq!(mutate(t, &[Mutation(2, 0, 0)]), "a = 1\na = 1\nb = 2");
    assert_eq!(mutate(t, &[Mutation(3, 1, 2)]), "a = 1\nalpha_levels = []\nb = 2");
    assert_eq!(mutate(t, &[Mutation(4, 0, 0)]), "[ = 1\nb = 2");
    assert_eq!(mutate(t, &[Mutation(5, 1, 0)]), "a = 1");
    assert_eq!(mutate(t, &[Mutation(6, 0, 1)]), "b = 2\na = 1");
}
