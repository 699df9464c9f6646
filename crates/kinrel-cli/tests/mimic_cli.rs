//! End-to-end tests of URDF mimic joints through the binary: examples/mimic-arm.toml, whose
//! `forearm` mimics `elbow` (−0.5, +0.1 rad) and `slide` mimics `shoulder` (0.05 m/rad, +0.02 m),
//! in mm and degrees. Each test says its reference and tolerance.

mod common;

use std::path::Path;

use common::{example, fails_with, json, kinrel, numbers, ok, tmp};

fn arm() -> String {
    example("mimic-arm.toml").display().to_string()
}

/// Reference: the coupling by hand in file units, forearm = −0.5 · 30° + 0.1 rad · 180/π and
/// slide = 50 mm/rad · 20° · π/180 + 20 mm (1e-9). `fk` takes the three independent values, echoes
/// them exactly, and lists the coupled joints' derived values; a configuration of five values
/// (every joint) is refused with exit code 1, naming the independent joints.
#[test]
fn fk_takes_the_independent_joints_and_lists_the_derived_ones() {
    let v = json(&["fk", &arm(), "--q", "20,30,-40", "--json"]);
    assert_eq!(numbers(&v["q"]), [20.0, 30.0, -40.0]);
    let mimic = v["mimic"].as_array().unwrap();
    assert_eq!(mimic.len(), 2);
    assert_eq!((mimic[0]["joint"].as_str(), mimic[0]["master"].as_str()), (Some("forearm"), Some("elbow")));
    let forearm = -0.5 * 30.0 + 0.1f64.to_degrees();
    assert!((mimic[0]["value"].as_f64().unwrap() - forearm).abs() < 1e-9, "{}", mimic[0]);
    let slide = 50.0 * 20f64.to_radians() + 20.0;
    assert!((mimic[1]["value"].as_f64().unwrap() - slide).abs() < 1e-9, "{}", mimic[1]);
    assert!(numbers(&v["position"]).iter().all(|p| p.is_finite()));
    let out = kinrel(&["fk", &arm(), "--q", "20,30,-40,0,0"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("one per independent joint [\"shoulder\", \"elbow\", \"wrist\"], found 5"), "{err}");
    // the table lists the derived values too
    let text = String::from_utf8_lossy(&ok(&["fk", &arm(), "--q", "0,0,0"]).stdout).to_string();
    assert!(text.contains("mimic    forearm = 5.729578"), "{text}");
}

/// Reference: the linear model's own Monte Carlo on the same seeded draws. `error` gives finite
/// numbers with the joint errors on the independent joints (the elbow's drives the forearm) and
/// clearances on all five; at e_max = 0.2 mm (p_f ≈ 0.11, 20 000 samples) the exact model's
/// Monte Carlo p_f agrees with the linear model's within 5 %.
#[test]
fn error_and_analyze_run_and_the_exact_model_agrees_with_the_linear_one() {
    let v = json(&["error", &arm(), "--q", "20,30,-40", "--json"]);
    let e_t = v["e_t"].as_f64().unwrap();
    assert!(e_t.is_finite() && e_t > 0.0, "{v}");
    let text = v.to_string();
    assert!(text.contains("joint elbow error") && text.contains("joint forearm b_xy"), "{text}");
    assert!(!text.contains("joint forearm error"), "{text}");
    let pf = |model: &str| {
        let v = json(&[
            "analyze",
            &arm(),
            "--q",
            "20,30,-40",
            "--e-max",
            "0.2",
            "--model",
            model,
            "--method",
            "mcs",
            "--json",
        ]);
        v["results"][0]["pf"].as_f64().unwrap()
    };
    let (linear, exact) = (pf("linear"), pf("exact"));
    assert!(linear > 0.05 && exact.is_finite(), "{linear} {exact}");
    assert!((exact / linear - 1.0).abs() < 0.05, "exact {exact} vs linear {linear}");
}

/// Reference: the configuration the target was computed from (fk at 20, 30, −40 degrees, printed
/// to full precision). `ik --from` near it returns it first, within 1e-6 degrees.
#[test]
fn ik_round_trip_through_the_binary() {
    let p = numbers(&json(&["fk", &arm(), "--q", "20,30,-40", "--json"])["position"]);
    let position = format!("{},{},{}", p[0], p[1], p[2]);
    let v = json(&["ik", &arm(), "--position", &position, "--from", "22,28,-38", "--json"]);
    let q = numbers(&v["solutions"][0]["q"]);
    assert_eq!(q.len(), 3);
    assert!(q.iter().zip([20.0, 30.0, -40.0]).all(|(a, b)| (a - b).abs() < 1e-6), "{q:?}");
}

/// `kinrel run`'s summary and results.json mark each coupled joint with its master.
#[test]
fn the_run_summary_marks_the_coupled_joints() {
    let dir = tmp("mimic-run");
    let out_dir = dir.join("out");
    let out = ok(&["run", &arm(), "-o", out_dir.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("5 joints, 3 independent"), "{text}");
    assert!(text.contains("joint `forearm` mimics `elbow`: q = -0.5 · q_elbow + 5.729578"), "{text}");
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(results["robot"]["dof"], 3);
    assert_eq!(results["robot"]["joints"][3]["mimic"]["master"], "shoulder");
    assert!(results["robot"]["joints"][0].get("mimic").is_none());
    let index = std::fs::read_to_string(out_dir.join("index.md")).unwrap();
    assert!(index.contains("joint `slide` mimics `shoulder`"), "{index}");
}

/// Writes a study with a two-joint URDF whose second joint `b` (line 3) carries `mimic`, a
/// third joint `x` (line 4) off the path.
fn study_with(dir: &Path, name: &str, mimic: &str) -> String {
    let urdf = format!(
        "<robot name=\"r\"><link name=\"l0\"/><link name=\"l1\"/><link name=\"l2\"/><link name=\"lx\"/>\n\
         <joint name=\"a\" type=\"revolute\"><parent link=\"l0\"/><child link=\"l1\"/><axis xyz=\"0 0 1\"/>\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n\
         <joint name=\"b\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/><origin xyz=\"0.5 0 0\"/>\
         <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>{mimic}</joint>\n\
         <joint name=\"x\" type=\"revolute\"><parent link=\"l0\"/><child link=\"lx\"/><axis xyz=\"0 0 1\"/>\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>"
    );
    std::fs::write(dir.join(format!("{name}.urdf")), urdf).unwrap();
    let study = dir.join(format!("{name}.toml"));
    std::fs::write(
        &study,
        format!("[robot]\nurdf = \"{name}.urdf\"\nbase_link = \"l0\"\ntip_link = \"l2\"\n\n[[analysis]]\nq = [0.1]\n"),
    )
    .unwrap();
    study.display().to_string()
}

/// Refusals with exit code 1, each naming the joint and its line: a master the file does not
/// have, one off the path, the joint itself, a NaN multiplier, a cycle (b mimics a, a mimics b).
/// A good mimic runs (one value, `--q 0.1`).
#[test]
fn bad_mimics_exit_1_naming_the_joint_and_its_line() {
    let dir = tmp("mimic-bad");
    for (name, mimic, want) in [
        (
            "missing",
            "<mimic joint=\"nope\"/>",
            "line 3: joint `b` mimics joint `nope`, which is not a joint of the file",
        ),
        ("off-path", "<mimic joint=\"x\"/>", "line 3: joint `b` mimics joint `x`, which is not on the path"),
        ("self", "<mimic joint=\"b\"/>", "line 3: joint `b` mimics itself"),
        ("nan", "<mimic joint=\"a\" multiplier=\"nan\"/>", "line 3: joint `b` mimics joint `a` with multiplier NaN"),
    ] {
        let study = study_with(&dir, name, mimic);
        let out = kinrel(&["fk", &study, "--q", "0.1"]);
        assert_eq!(out.status.code(), Some(1), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want) && !err.contains("panicked"), "{name}: {err}");
    }
    let cycle = study_with(&dir, "cycle", "<mimic joint=\"a\"/>");
    let urdf = dir.join("cycle.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap().replacen(
        "velocity=\"1\"/></joint>",
        "velocity=\"1\"/><mimic joint=\"b\"/></joint>",
        1,
    );
    std::fs::write(&urdf, text).unwrap();
    fails_with(&["fk", &cycle, "--q", "0.1"], &["line 2: joint `a` is on a cycle of <mimic> joints"]);
    assert_eq!(kinrel(&["fk", &cycle, "--q", "0.1"]).status.code(), Some(1));
    let good = study_with(&dir, "good", "<mimic joint=\"a\" multiplier=\"2\" offset=\"0.1\"/>");
    let v = json(&["fk", &good, "--q", "0.1", "--json"]);
    // b = 2 · 0.1 + 0.1 = 0.3 rad; the tip is at b's origin, 0.5 m along x turned by a = 0.1
    assert!((v["mimic"][0]["value"].as_f64().unwrap() - 0.3).abs() < 1e-15, "{v}");
    let p = numbers(&v["position"]);
    assert!((p[0] - 0.5 * 0.1f64.cos()).abs() < 1e-15 && (p[1] - 0.5 * 0.1f64.sin()).abs() < 1e-15, "{p:?}");
    // b's limits ±1 apply to its derived value: a = 0.5 makes b = 1.1, warned by fk and refused
    // with --strict (exit 1), naming both joints
    let out = ok(&["fk", &good, "--q", "0.5"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning") && err.contains("joint `b`") && err.contains("mimics joint `a`"), "{err}");
    let out = kinrel(&["fk", &good, "--q", "0.5", "--strict"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("joint `b`"));
    fails_with(&["error", &good, "--q", "0.5"], &["joint `b`", "mimics joint `a`"]);
}
