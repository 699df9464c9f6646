//! Closed chains on the command line: a Stewart–Gough platform (examples/stewart.toml) at a
//! commanded platform orientation through `error`, `ik`, `map` and `analyze`, and the Delta
//! (examples/delta.toml, translation only) refusing one.

mod common;

use common::{example, fails_with, json, kinrel, numbers, tmp};

// Reference: the commanded pose: `error --orientation` reports the platform's roll, pitch, yaw
// (file units) equal to the command to 1e-9 deg and the platform position to 1e-9 mm; `ik` at
// the same pose gives the same joint values (to 1e-9 in file units: the same continuation from
// home); the linear and exact models agree to first order (relative 1e-2 at these clearances:
// the s² law is checked in crates/kinrel/tests/closure.rs); and a tilted platform has another
// error than the level one at the same position.
#[test]
fn error_and_ik_at_a_commanded_platform_orientation() {
    let s = example("stewart.toml");
    let s = s.to_str().unwrap();
    let at = ["--position", "80,-40,760", "--orientation", "4,-3,6"];
    let lin = json(&[&["error", s][..], &at, &["--json"]].concat());
    let ex = json(&[&["error", s][..], &at, &["--exact", "--json"]].concat());
    let level = json(&["error", s, "--position", "80,-40,760", "--json"]);
    for (a, b) in numbers(&lin["orientation"]).iter().zip([4.0, -3.0, 6.0]) {
        assert!((a - b).abs() < 1e-9, "{:?}", lin["orientation"]);
    }
    for (a, b) in numbers(&lin["position"]).iter().zip([80.0, -40.0, 760.0]) {
        assert!((a - b).abs() < 1e-9, "{:?}", lin["position"]);
    }
    let (et, ee, e0) = (lin["e_t"].as_f64().unwrap(), ex["e_t"].as_f64().unwrap(), level["e_t"].as_f64().unwrap());
    assert!(et > 0.0 && (et - ee).abs() < 1e-2 * et, "{et} vs {ee}");
    assert!((et - e0).abs() > 1e-6 * et, "tilted {et} against level {e0}");
    let ik = json(&[&["ik", s][..], &at, &["--json"]].concat());
    for (a, b) in numbers(&ik["q"]).iter().zip(numbers(&lin["q"])) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
}

// Reference: `error` at each node's pose: a map held at an orientation gives at its node the
// `e_t` of `error` at that position and orientation (the same linear model, to 1e-12 relative:
// both print shortest round-trip decimals of one computation).
#[test]
fn a_map_holds_the_platform_orientation_at_every_node() {
    let s = example("stewart.toml");
    let s = s.to_str().unwrap();
    let csv = tmp("closed_map_orientation").join("m.csv");
    let out = kinrel(&[
        "map",
        s,
        "--metric",
        "error",
        "--plane",
        "xy",
        "--offset",
        "760",
        "--range",
        "80,80,-40,-40",
        "--step",
        "10",
        "--orientation",
        "4,-3,6",
        "--csv",
        csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let row: Vec<f64> = text.lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    let e = json(&["error", s, "--position", "80,-40,760", "--orientation", "4,-3,6", "--json"]);
    let et = e["e_t"].as_f64().unwrap();
    assert!((row[2] - et).abs() <= 1e-12 * et, "{row:?} against {et}");
}

#[test]
fn an_orientation_is_refused_where_the_mechanism_does_not_command_one() {
    let delta = example("delta.toml");
    let d = delta.to_str().unwrap();
    fails_with(&["error", d, "--position", "0,0,-900", "--orientation", "0,0,5"], &["--orientation", "x, y, z only"]);
    fails_with(
        &["analyze", d, "--position", "0,0,-900", "--orientation", "0,0,5", "--method", "fosm"],
        &["--orientation", "x, y, z only"],
    );
    let ur5 = example("ur5.toml");
    fails_with(
        &["error", ur5.to_str().unwrap(), "--position", "300,100,300", "--orientation", "0,0,5"],
        &["--orientation", "closed chain"],
    );
    let s = example("stewart.toml");
    fails_with(&["error", s.to_str().unwrap(), "--position", "0,0,700", "--orientation", "1,2"], &["roll,pitch,yaw"]);
}

// Reference: ISO 9283's own relations between the reported figures (RP_l = l̄ + 3 S_l, to 1e-9
// relative, the printed digits): the Delta's [[analysis]] poses through `kinrel iso9283`, from its exact closure.
#[test]
fn iso9283_of_the_delta() {
    let d = example("delta.toml");
    let v = json(&["iso9283", d.to_str().unwrap(), "--robots", "3", "--cycles", "5", "--quiet", "--json"]);
    let poses = v["poses"].as_array().unwrap();
    let names: Vec<&str> = poses.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["centre", "edge"]);
    for p in poses {
        let (rp, l, s) = (p["RP_l"].as_f64().unwrap(), p["l_mean"].as_f64().unwrap(), p["S_l"].as_f64().unwrap());
        assert!(rp > 0.0 && (rp - (l + 3.0 * s)).abs() <= 1e-9 * rp, "{p}");
    }
}
