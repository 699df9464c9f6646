//! The `kinrel` binary end to end: fk, error and run on the bundled examples, and bad input
//! refused with a message and a non-zero exit code.

mod common;

use common::{example, fails_with, json, kinrel, numbers};

// Reference: CONVENTIONS.md, FK of the SOFM arm at θ̄ = [350.053, 99.980, 644.954] mm (±1e-3).
#[test]
fn fk_json_of_the_sofm_arm() {
    let sofm = example("sofm-6dof-normal.toml");
    let v = json(&["fk", sofm.to_str().unwrap(), "--q", "15.94,-87.43,-2.62,0,90.06,61.68", "--json"]);
    let p = numbers(&v["position"]);
    for (a, b) in p.iter().zip([350.053, 99.980, 644.954]) {
        assert!((a - b).abs() < 1e-3, "{p:?}");
    }
    assert_eq!(v["rotation"].as_array().unwrap().len(), 3);
}

// Reference: the crisp error of the 3R at the paper's pose, linear model, against the exact model
// run by the same command (first-order agreement: relative difference < 1e-3 at these
// clearances, see tests/propagation.rs for the s² law); contributions sorted, in metres.
#[test]
fn error_command_linear_and_exact() {
    let s = example("fuzzy-3r.toml");
    let lin = json(&["error", s.to_str().unwrap(), "--position", "0.2,0,0", "--json"]);
    let ex = json(&["error", s.to_str().unwrap(), "--q", "-2.865984,-29.02276,-14.28035", "--exact", "--json"]);
    assert_eq!(lin["model"], "linear");
    assert_eq!(ex["model"], "exact");
    let (et, ee) = (lin["e_t"].as_f64().unwrap(), ex["e_t"].as_f64().unwrap());
    assert!(et > 1e-5 && (et - ee).abs() / et < 1e-3, "{et} vs {ee}");
    assert_eq!(numbers(&lin["dp"]).len(), 6);
    let q = numbers(&lin["q"]);
    for (a, b) in q.iter().zip([-2.866, -29.023, -14.280]) {
        assert!((a - b).abs() < 1e-2, "{q:?}");
    }
    let c: Vec<f64> =
        lin["contributions"].as_array().unwrap().iter().map(|c| c["contribution"].as_f64().unwrap()).collect();
    assert_eq!(c.len(), 15);
    assert!(c.windows(2).all(|w| w[0] >= w[1]), "sorted: {c:?}");
    assert_eq!(lin["contribution_basis"], "gradient");
}

// Reference: definitions — the SOFM arm at its means has zero nominal error (all deviations have
// mean 0), so contributions fall back to column norms; link a2's is its σ (0.32 mm) because a
// deviation of a along x moves the tool by the same length.
#[test]
fn error_command_zero_nominal_uses_column_norms() {
    let s = example("sofm-6dof-normal.toml");
    let v = json(&["error", s.to_str().unwrap(), "--q", "15.94,-87.43,-2.62,0,90.06,61.68", "--json"]);
    assert_eq!(v["e_t"].as_f64().unwrap(), 0.0);
    assert_eq!(v["contribution_basis"], "column-norm");
    let a2 = v["contributions"].as_array().unwrap().iter().find(|c| c["name"] == "link a2").unwrap();
    assert!((a2["contribution"].as_f64().unwrap() - 0.32).abs() < 1e-12);
}

// The parallel example: readings echoed, three limb configurations.
#[test]
fn error_command_on_the_parallel_example() {
    let s = example("fuzzy-cpm.toml");
    let v = json(&["error", s.to_str().unwrap(), "--position", "0.069,0.089,0.089", "--json"]);
    assert_eq!(v["readings"]["rotate"], "after");
    assert_eq!(v["readings"]["combine"], "signed-min");
    assert_eq!(v["limbs"].as_array().unwrap().len(), 3);
    fails_with(&["error", s.to_str().unwrap(), "--position", "1,1,1"], &["out of reach", "limb"]);
    fails_with(&["error", s.to_str().unwrap(), "--q", "0,0,0,0"], &["platform --position"]);
}

#[test]
fn run_writes_results() {
    let dir = std::env::temp_dir().join(format!("kinrel-run-{}", std::process::id()));
    let s = example("fuzzy-3r.toml");
    let out = kinrel(&["run", s.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(v["robot"]["dof"], 3);
    assert_eq!(v["analyses"][0]["solutions"].as_array().unwrap().len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

// Bad input: one case each, refused with a message naming the problem, exit code non-zero,
// never a panic.
#[test]
fn bad_input_is_refused() {
    let r3 = example("fuzzy-3r.toml");
    let r3 = r3.to_str().unwrap();
    fails_with(&["fk", r3, "--q", "1,2"], &["expected 3 joint values, found 2"]);
    fails_with(&["fk", r3, "--q", "1,x,2"], &["(`x`) is not a number"]);
    fails_with(&["fk", r3, "--q", "1,nan,2"], &["not a finite number"]);
    fails_with(&["fk", "no-such-file.toml", "--q", "1,2,3"], &["cannot read no-such-file.toml"]);
    fails_with(&["error", r3, "--q", "0,0,120"], &["joint 3", "outside its limits"]);
    fails_with(&["error", r3, "--position", "1,1"], &["three numbers"]);
    fails_with(&["error", r3, "--position", "5,0,0"], &["out of reach"]);
    fails_with(&["error", r3], &["--position"]);
    let dir = std::env::temp_dir().join(format!("kinrel-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[robot]\nlength_unit = \"m\"\nangle_unit = \"deg\"\ncolour = 1\n").unwrap();
    fails_with(&["fk", bad.to_str().unwrap(), "--q", "0"], &["unknown field `colour`"]);
    std::fs::write(&bad, "[robot\n").unwrap();
    fails_with(&["run", bad.to_str().unwrap()], &["TOML parse error"]);
    std::fs::remove_dir_all(&dir).ok();
}

// `fk` computed joint values outside the limits without a word, where `error` and `analyze`
// refuse them; and the echoed q came back converted there and back (30° as 29.999999999999996).
// Reference: the limits of examples/fuzzy-3r.toml (joint 3 in [-90, 90] deg) and the values as
// typed, bit for bit (the JSON numbers parse to exactly 30, -20.1 and 95).
#[test]
fn fk_warns_outside_the_limits_and_echoes_q_exactly() {
    let s = example("fuzzy-3r.toml");
    let sp = s.to_str().unwrap();
    let out = kinrel(&["fk", sp, "--q", "30,-20.1,95", "--json"]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning: --q: joint 3 value 95") && err.contains("--strict"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(numbers(&v["q"]), vec![30.0, -20.1, 95.0]);
    fails_with(&["fk", sp, "--q", "30,-20.1,95", "--strict"], &["--q", "joint 3 value 95", "[-90, 90]"]);
    // Within the limits no warning; and `analyze`'s echo of q is exact too.
    let out = kinrel(&["fk", sp, "--q", "30,-20.1,45"]);
    assert!(out.status.success() && out.stderr.is_empty());
    let v = json(&["analyze", sp, "--q", "30,-20.1,45", "--method", "fuzzy", "--json"]);
    assert_eq!(numbers(&v["q"]), vec![30.0, -20.1, 45.0]);
}
