//! Tests of `kinrel ik`, running the built binary.
//!
//! References and tolerances: the fuzzy paper's 3R pose [0.2, 0, 0] m (joint values
//! ≈ [−2.866, −29.023, −14.280]°, ±0.01°); `kinrel fk` of the returned joint values is the
//! reference of every round trip, to 1e-9 m (the JSON numbers are printed in full precision).

mod common;

use std::path::Path;

use serde_json::Value;

use common::{example, json, kinrel, numbers};

fn join(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

/// The position `kinrel fk` gives at `q` (file units).
fn fk_position(file: &Path, q: &[f64]) -> Vec<f64> {
    let q = join(q);
    numbers(&json(&["fk", file.to_str().unwrap(), "--q", &q, "--json"])["position"])
}

/// Reference: the fuzzy paper's pose, ±0.01°; the reached position to 1e-9 m.
#[test]
fn ik_json_gives_the_one_solution_of_the_paper_pose() {
    let file = example("fuzzy-3r.toml");
    let doc = json(&["ik", file.to_str().unwrap(), "--position", "0.2,0,0", "--json"]);
    let solutions = doc["solutions"].as_array().expect("solutions");
    assert_eq!(solutions.len(), 1, "{doc}");
    assert!(solutions[0]["rotation_residual"].is_null());
    assert_eq!(doc["converged"], Value::Bool(true));
    assert!(doc["residual"].as_f64().unwrap() < 1e-10);
    let q = numbers(&doc["q"]);
    for (got, want) in q.iter().zip([-2.866, -29.023, -14.280]) {
        assert!((got - want).abs() <= 0.01, "{q:?}");
    }
    for (got, want) in numbers(&doc["position"]).iter().zip([0.2, 0.0, 0.0]) {
        assert!((got - want).abs() <= 1e-9);
    }
    assert_eq!(doc["rotation"].as_array().map(Vec::len), Some(3));
    assert_eq!(doc["length_unit"], "m");
    assert_eq!(doc["angle_unit"], "deg");
}

/// Reference: `kinrel fk` of the solution, 1e-9 m. A list whose first item is negative parses.
#[test]
fn leading_minus_position_round_trips_through_fk() {
    let file = example("fuzzy-3r.toml");
    let doc = json(&["ik", file.to_str().unwrap(), "--position", "-0.02,-0.21,-0.11", "--json"]);
    let q = numbers(&doc["q"]);
    for (got, want) in fk_position(&file, &q).iter().zip([-0.02, -0.21, -0.11]) {
        assert!((got - want).abs() <= 1e-9, "fk {got} vs {want}");
    }
}

/// Reference: `kinrel fk`. A full pose (position and rpy) of the SOFM arm from the joint values
/// of its point A; with `--from` those values come first (±1e-6°).
#[test]
fn full_pose_with_warm_start_returns_the_nearby_solution() {
    let file = example("sofm-6dof-normal.toml");
    let q0 = [15.94, -87.43, -2.62, 10.0, 90.06, 61.68];
    let fk = json(&["fk", file.to_str().unwrap(), "--q", &join(&q0), "--json"]);
    let p = numbers(&fk["position"]);
    let r: Vec<Vec<f64>> = fk["rotation"].as_array().unwrap().iter().map(numbers).collect();
    let matrix: Vec<f64> = r.concat();
    let from = join(&q0.map(|v| v + 1.0));
    let args = ["ik", file.to_str().unwrap(), "--position", &join(&p), "--orientation", &join(&matrix)];
    let doc = json(&[&args[..], &["--from", &from, "--json"]].concat());
    let q = numbers(&doc["q"]);
    for (got, want) in q.iter().zip(q0) {
        assert!((got - want).abs() <= 1e-6, "{q:?}");
    }
    for s in doc["solutions"].as_array().unwrap() {
        assert!(s["rotation_residual"].as_f64().unwrap() <= 1e-6);
    }
    // the table form runs too
    assert!(kinrel(&args).status.success());
}

#[test]
fn unreachable_target_fails_with_a_message() {
    let file = example("fuzzy-3r.toml");
    let out = kinrel(&["ik", file.to_str().unwrap(), "--position", "10,0,0", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("out of reach"), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn wrong_list_lengths_fail_with_clear_messages() {
    let file = example("fuzzy-3r.toml");
    let f = file.to_str().unwrap();
    for (args, needle) in [
        (vec!["--position", "1,2"], "--position takes 3 numbers"),
        (vec!["--position", "0.2,0,0", "--from", "1,2"], "expected 3 joint values, found 2"),
        (vec!["--position", "0.2,0,0", "--orientation", "1,2"], "--orientation takes 3 numbers"),
        (vec!["--position", "0.2,0,0", "--orientation", "1,0,0,0,1,0,0,0,2"], "not a rotation"),
        (vec!["--position", "0.2,x,0"], "not a number"),
        (vec!["--position", "0.2,0,0", "--starts", "0"], "--starts"),
    ] {
        let out = kinrel(&[&["ik", f][..], &args].concat());
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
