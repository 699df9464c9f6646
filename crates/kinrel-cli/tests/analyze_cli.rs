//! `kinrel analyze` and `kinrel path` end to end: reproducibility across thread counts, the
//! series system of a path, and bad input refused with a message naming the problem.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{data, example, json, json_env, kinrel, kinrel_env};

/// Runs `args`, expects a non-zero exit, no panic, no result on stdout, and every needle in stderr.
fn fails_with(args: &[&str], needles: &[&str]) {
    let out = kinrel(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail; stdout: {}", String::from_utf8_lossy(&out.stdout));
    assert!(!err.contains("panicked"), "{err}");
    assert!(!String::from_utf8_lossy(&out.stdout).contains("pf"), "{args:?} printed a result");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` missing from: {err}");
    }
}

/// The temporary folder of this test binary's study variants.
fn variant_dir() -> PathBuf {
    std::env::temp_dir().join(format!("kinrel-analyze-cli-{}", std::process::id()))
}

/// A copy of a study file with one substring replaced, in a temporary folder.
fn variant(src: &Path, from: &str, to: &str, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(src).unwrap();
    assert!(text.contains(from), "`{from}` not in {}", src.display());
    let dir = variant_dir();
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join(name);
    std::fs::write(&f, text.replace(from, to)).unwrap();
    f
}

const THETA_A: &str = "15.94,-87.43,-2.62,0,90.06,61.68";

// Reference: the MCS design (one random stream per chunk, chunks combined in order): the same
// seed gives identical results with RAYON_NUM_THREADS = 1 and 2 (300 000 samples: 74 chunks in
// two waves); compared as JSON numbers, i.e. to the last bit.
#[test]
fn mcs_same_bits_with_one_and_two_threads() {
    let s = example("sofm-6dof-normal.toml");
    let args =
        ["analyze", s.to_str().unwrap(), "--q", THETA_A, "--method", "mcs", "--samples", "300000", "--seed", "7"];
    let run = |threads: &str| {
        let mut a = args.to_vec();
        a.push("--json");
        let v = json_env(&a, &[("RAYON_NUM_THREADS", threads)]);
        let r = v["results"][0].clone();
        (r["pf"].clone(), r["failures"].clone(), r["pf_ci95"].clone(), r["cov"].clone())
    };
    let one = run("1");
    assert!(one.0.as_f64().unwrap() > 0.5, "{one:?}");
    assert_eq!(one, run("2"));
}

// Reference: the fuzzy method's seeded optimiser: de-paper at the fuzzy paper's pose gives the
// same membership function and failure possibility on two runs and with 1 or 2 threads.
#[test]
fn fuzzy_de_paper_is_reproducible() {
    let s = example("fuzzy-3r.toml");
    let args = [
        "analyze",
        s.to_str().unwrap(),
        "--position",
        "0.2,0,0",
        "--method",
        "fuzzy",
        "--optimizer",
        "de-paper",
        "--seed",
        "5",
        "--json",
    ];
    let run = |threads: &str| {
        let v = json_env(&args, &[("RAYON_NUM_THREADS", threads)]);
        let r = v["results"][0].clone();
        assert_eq!(r["optimizer"], "de-paper");
        (r["membership"].clone(), r["alpha_f"].clone(), r["e_alpha0"].clone())
    };
    let first = run("2");
    assert_eq!(first.0.as_array().unwrap().len(), 11);
    assert_eq!(first, run("2"));
    assert_eq!(first, run("1"));
}

// Reference: definitions. The SOFM paper's 10-point path: every point has q (6 joint values) and
// one result per method, in the order asked; the table has A_err (Eq. 31) for fosm and sofm and
// not for mcs; and a series system fails at least as often as its worst point, so the path-wide
// MCS pf is ≥ the largest per-point MCS pf minus 3 standard errors of both estimates.
#[test]
fn path_on_the_sofm_arm() {
    let s = example("sofm-6dof-normal.toml");
    let v = json(&[
        "path",
        s.to_str().unwrap(),
        "--method",
        "mcs,fosm,sofm",
        "--samples",
        "20000",
        "--seed",
        "3",
        "--json",
    ]);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 10);
    let mut worst: f64 = 0.0;
    for p in points {
        assert_eq!(p["q"].as_array().unwrap().len(), 6, "{p}");
        let names: Vec<&str> = p["results"].as_array().unwrap().iter().map(|r| r["method"].as_str().unwrap()).collect();
        assert_eq!(names, ["mcs", "fosm", "sofm"]);
        let pf = p["results"][0]["pf"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&pf));
        worst = worst.max(pf);
    }
    let table = v["table"].as_array().unwrap();
    let names: Vec<&str> = table.iter().map(|t| t["method"].as_str().unwrap()).collect();
    assert_eq!(names, ["mcs", "fosm", "sofm"]);
    assert!(table[0].get("a_err").is_none());
    for t in &table[1..] {
        let a = t["a_err"].as_f64().unwrap();
        assert!((0.0..0.1).contains(&a), "{t}");
        assert_eq!(t["pf"].as_array().unwrap().len(), 10);
    }
    let path_pf = v["path_mcs"]["pf"].as_f64().unwrap();
    let n = 20_000.0;
    let se = |p: f64| (p * (1.0 - p) / n).sqrt();
    assert!(path_pf >= worst - 3.0 * (se(worst) + se(path_pf)), "path {path_pf} < worst point {worst}");
    assert_eq!(v["path_mcs"]["samples"], 20_000);
}

// Reference: docs (`--e-max` is in the angle unit for a rotation limit) and the closed form of
// the 1R rotation study: δr = δθ, σ = 0.5°, so `--e-max 1` (degrees) must give the study's own
// limit of 1° and FOSM's Pf = 2Φ(−2) = 0.0455003 (1e-6, the closed form printed to 7 digits),
// while `--e-max 1.5` gives 2Φ(−3) = 0.0026998.
#[test]
fn rotation_e_max_on_the_command_line_is_in_the_angle_unit() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("../kinrel/tests/data/rel-1r-rotation.toml");
    let f = f.to_str().unwrap();
    let base = ["analyze", f, "--q", "10", "--method", "fosm", "--model", "linear", "--json"];
    let pf = |extra: &[&str]| -> (f64, f64) {
        let a: Vec<&str> = base.iter().chain(extra).copied().collect();
        let v = json(&a);
        (v["results"][0]["pf"].as_f64().unwrap(), v["e_max"].as_f64().unwrap())
    };
    let (own, e_own) = pf(&[]);
    let (one, e_one) = pf(&["--e-max", "1"]);
    assert_eq!((own, e_own), (one, e_one));
    assert!((e_own - 1.0).abs() < 1e-12 && (own - 0.045_500_3).abs() < 1e-6, "{own} at {e_own} deg");
    let (wide, e_wide) = pf(&["--e-max", "1.5"]);
    assert!((e_wide - 1.5).abs() < 1e-12 && (wide - 0.002_699_8).abs() < 1e-6, "{wide}");
}

// Reference: the exported Monte Carlo responses of the 1R rotation study (δr = δθ, σ = 0.5°) are
// in the file's angle unit: one line per sample, the fraction above e_max = 1° is the reported pf
// exactly, and the mean of ε² estimates σ² = 0.25 deg² (within 3 standard errors, σ²√(2/N)).
#[test]
fn exported_samples_are_in_file_units() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("../kinrel/tests/data/rel-1r-rotation.toml");
    let dir = std::env::temp_dir().join(format!("kinrel-analyze-cli-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("samples.txt");
    let args = ["analyze", f.to_str().unwrap(), "--q", "10", "--method", "mcs", "--samples", "20000", "--seed", "4"];
    let mut a = args.to_vec();
    a.extend(["--export-samples", file.to_str().unwrap(), "--json"]);
    let pf = json(&a)["results"][0]["pf"].as_f64().unwrap();
    let e: Vec<f64> = std::fs::read_to_string(&file).unwrap().lines().map(|l| l.parse().unwrap()).collect();
    assert_eq!(e.len(), 20_000);
    assert!(e.iter().all(|v| *v >= 0.0));
    let above = e.iter().filter(|v| **v > 1.0).count();
    assert!((above as f64 / 20_000.0 - pf).abs() < 1e-15, "{above} vs pf {pf}");
    let m2 = e.iter().map(|v| v * v).sum::<f64>() / 20_000.0;
    assert!((m2 - 0.25).abs() < 3.0 * 0.25 * (2.0f64 / 20_000.0).sqrt(), "mean ε² = {m2} deg²");
    std::fs::remove_dir_all(&dir).ok();
}

// A kill while --export-samples writes left a truncated file in place. Reference: the previous
// file, byte for byte — the kill (the hidden hook aborts half-way through the writing) must leave
// it whole; the next, uninterrupted export replaces it with all 20000 lines.
#[test]
fn killed_export_leaves_the_previous_file_whole() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("../kinrel/tests/data/rel-1r-rotation.toml");
    let dir = std::env::temp_dir().join(format!("kinrel-analyze-cli-export-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("samples.txt");
    std::fs::write(&file, "previous\n").unwrap();
    let args = ["analyze", f.to_str().unwrap(), "--q", "10", "--method", "mcs", "--samples", "20000", "--seed", "4"];
    let mut a = args.to_vec();
    a.extend(["--export-samples", file.to_str().unwrap(), "--json"]);
    let killed = kinrel_env(&a, &[("KINREL_ABORT_AT", "export-samples")]);
    assert!(!killed.status.success());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "previous\n");
    json(&a);
    assert_eq!(std::fs::read_to_string(&file).unwrap().lines().count(), 20_000);
    std::fs::remove_dir_all(&dir).ok();
}

// A reader that stops early (`kinrel analyze … --json | head -1`) closes the pipe: the command
// should end quietly (or with a short error), not panic. The pipe's read end is closed before the
// command starts, so the write fails every time (Rust ignores SIGPIPE: the write returns EPIPE).
#[test]
fn closed_stdout_does_not_panic() {
    let s = example("sofm-6dof-normal.toml");
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_kinrel"))
        .args(["analyze", s.to_str().unwrap(), "--q", THETA_A, "--method", "fosm", "--json"])
        .stdout(writer)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
}

// Bad input, each refused with a non-zero exit, no panic, no result, and a message naming it.
#[test]
fn bad_moments_and_sigma_are_refused() {
    let s = example("sofm-6dof-normal.toml");
    let normal = "all = { normal = { mean = 0, std = 0.5 } }";
    // Kurtosis 2 < 1 + skewness² = 3.25: no distribution has these moments.
    let f = variant(&s, normal, "all = { moments = { mean = 0, std = 0.5, skewness = 1.5, kurtosis = 2 } }", "m.toml");
    fails_with(&["analyze", f.to_str().unwrap(), "--q", THETA_A, "--method", "mcs"], &["kurtosis"]);
    for std in ["0", "-0.5"] {
        let f = variant(&s, normal, &format!("all = {{ normal = {{ mean = 0, std = {std} }} }}"), "s.toml");
        fails_with(&["analyze", f.to_str().unwrap(), "--q", THETA_A, "--method", "fosm"], &["std", "must be > 0"]);
    }
    std::fs::remove_dir_all(variant_dir()).ok();
}

// The SOFM arm at θ̄ has zero error at the mean inputs, where ε = ‖δp‖ has a cusp: the scalar
// FOSM and the literal SOFM must refuse (their Taylor expansion of e_max − ε would say Pf = 0).
#[test]
fn cusp_methods_refuse_at_a_zero_error_mean() {
    let s = example("sofm-6dof-normal.toml");
    for m in ["fosm-scalar", "sofm-paper"] {
        fails_with(&["analyze", s.to_str().unwrap(), "--q", THETA_A, "--method", m], &[m, "cusp"]);
    }
}

// The paper's Eqs. 14–17 on the 3R at [0.2, 0, 0] give kurtosis 0.80 < 1 + skewness² = 1.18:
// no distribution has such moments, so sofm-paper refuses instead of fitting something.
#[test]
fn sofm_paper_refuses_impossible_moments() {
    let s = example("fuzzy-3r.toml");
    fails_with(
        &["analyze", s.to_str().unwrap(), "--position", "0.2,0,0", "--method", "sofm-paper"],
        &["sofm-paper", "1 + skewness²", "Eqs. 14–17"],
    );
}

#[test]
fn path_point_out_of_reach_is_named() {
    let f = data("path-unreachable.toml");
    fails_with(&["path", f.to_str().unwrap(), "--method", "fosm"], &["path point 2 of 3", "0.9"]);
}

#[test]
fn bad_options_are_refused() {
    let s = example("sofm-6dof-normal.toml");
    let s = s.to_str().unwrap();
    let base = ["analyze", s, "--q", THETA_A];
    let with = |extra: &[&'static str]| -> Vec<&str> { base.iter().copied().chain(extra.iter().copied()).collect() };
    fails_with(&with(&["--method", "fosm", "--e-max", "0"]), &["e_max", "positive"]);
    fails_with(&with(&["--method", "fosm", "--e-max", "-1"]), &["e_max", "positive"]);
    fails_with(&with(&["--method", "fosm,magic"]), &["unknown method `magic`", "fosm-scalar"]);
    fails_with(&with(&["--method", "fuzzy"]), &["joint 1 error", "fuzzy methods take"]);
    let r3 = example("fuzzy-3r.toml");
    let r3 = ["analyze", r3.to_str().unwrap(), "--position", "0.2,0,0", "--method", "fuzzy"];
    let with3 = |extra: &[&'static str]| -> Vec<&str> { r3.iter().copied().chain(extra.iter().copied()).collect() };
    fails_with(&with3(&["--alpha-levels", "0,0.5,1.5"]), &["alpha", "1.5"]);
    fails_with(&with3(&["--optimizer", "genetic"]), &["unknown optimizer `genetic`"]);
}

// `--target-pf` / `--reliability`: every probabilistic method reports the error it can promise.
// Reference: the SOFM arm at point A, where the methods' own Pf curves cross P at their e_at_pf:
// each method's Pf at e_max = its e_at_pf equals P (FOSM and FORM to 1e-6 relative, their own
// inverses; MCS inside its interval). Also: R = 1 − P gives the same numbers; bad targets exit 1.
#[test]
fn target_pf_reports_the_error_each_method_promises() {
    let s = example("sofm-6dof-normal.toml");
    let st = s.to_str().unwrap();
    let base = ["analyze", st, "--q", THETA_A, "--samples", "200000", "--json"];
    let run = |methods: &str, extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(&["--method", methods]);
        a.extend_from_slice(extra);
        json(&a)
    };
    let with = |extra: &[&str]| run("mcs,fosm,form,sofm", extra);
    let untimed = |mut v: serde_json::Value| {
        for r in v["results"].as_array_mut().unwrap() {
            r["seconds"] = serde_json::Value::Null;
        }
        v
    };
    let v = with(&["--target-pf", "0.01"]);
    assert_eq!(untimed(v.clone()), untimed(with(&["--reliability", "0.99"])));
    for r in v["results"].as_array().unwrap() {
        let m = r["method"].as_str().unwrap();
        let e = r["e_at_pf"].as_f64().unwrap_or_else(|| panic!("{m}: no e_at_pf"));
        assert!(e > 2.8 && e < 20.0, "{m}: {e} mm");
        let at = run(m, &["--e-max", &e.to_string()]);
        let pf = at["results"][0]["pf"].as_f64().unwrap();
        match m {
            "fosm" | "form" => assert!((pf - 0.01).abs() <= 1e-6 * 0.01 + 1e-9, "{m}: pf {pf} at its e_at_pf {e}"),
            "mcs" => {
                let [lo, hi] = [0, 1].map(|k| r["e_at_pf_ci95"][k].as_f64().unwrap());
                assert!(lo <= e && e <= hi, "{m}: {e} outside [{lo}, {hi}]");
            }
            _ => assert!((pf - 0.01).abs() <= 1e-6, "{m}: pf {pf} at its e_at_pf {e}"),
        }
    }
    for bad in [["--target-pf", "0.7"], ["--target-pf", "0"], ["--reliability", "1.2"]] {
        let mut a = base.to_vec();
        a.extend_from_slice(&bad);
        common::fails_with(&a, &["0.5"]);
    }
}

// `path --target-pf`: every point gets every method's e_at_pf (MCS from the point's own samples),
// and the point's FOSM value equals the single-pose analysis at that configuration.
#[test]
fn path_target_pf_gives_every_point_its_quantiles() {
    let s = example("sofm-6dof-normal.toml");
    let st = s.to_str().unwrap();
    let v =
        json(&["path", st, "--method", "mcs,fosm,form,sofm", "--target-pf", "0.01", "--samples", "20000", "--json"]);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 10);
    for p in points {
        for r in p["results"].as_array().unwrap() {
            assert!(r["e_at_pf"].as_f64().is_some_and(|e| e > 0.0), "point {}: {}", p["index"], r["method"]);
        }
    }
    let q: Vec<String> = points[2]["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap().to_string()).collect();
    let one = json(&["analyze", st, "--q", &q.join(","), "--method", "fosm", "--target-pf", "0.01", "--json"]);
    let (a, b) = (points[2]["results"][1]["e_at_pf"].as_f64().unwrap(), one["results"][0]["e_at_pf"].as_f64().unwrap());
    assert!((a - b).abs() <= 1e-9 * b, "{a} vs {b}");
}

/// A UR5 study on examples/ur5.urdf whose inputs are origin tolerances by dotted URDF names:
/// normal deviations of the xyz of `shoulder_pan_joint` (σ₁ = 0.06 mm; its rpy is zero, so they
/// translate the whole arm) and of the fixed tool joint (σ₂ = 0.08 mm, in the flange frame).
fn ur5_origin_study(extra: &str) -> PathBuf {
    let dir = variant_dir();
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = example("ur5.urdf");
    let text = format!(
        "[robot]\nlength_unit = \"mm\"\nangle_unit = \"deg\"\nurdf = \"{}\"\ntip_link = \"tool0\"\n\n[link_error]\n\
         shoulder_pan_joint.xyz.x = {{ normal = {{ mean = 0, std = 0.06 }} }}\n\
         shoulder_pan_joint.xyz.y = {{ normal = {{ mean = 0, std = 0.06 }} }}\n\
         shoulder_pan_joint.xyz.z = {{ normal = {{ mean = 0, std = 0.06 }} }}\n\
         [link_error.wrist_3_link-tool0_fixed_joint.xyz]\nx = {{ normal = {{ mean = 0, std = 0.08 }} }}\n\
         y = {{ normal = {{ mean = 0, std = 0.08 }} }}\nz = {{ normal = {{ mean = 0, std = 0.08 }} }}\n\n\
         [limit]\ne_max = 0.3\n{extra}",
        urdf.display()
    );
    let f = dir.join(format!("ur5-origins-{}.toml", extra.len()));
    std::fs::write(&f, text).unwrap();
    f
}

// Reference: closed form. Both groups are pure translations of the tool point (exact in both
// models), isotropic normals, so δt ~ N(0, σ² I₃) with σ² = σ₁² + σ₂² = 0.1² mm² and
// e_t = σ χ₃: Pf = P(χ₃ > r) = erfc(r/√2) + √(2/π) r e^{−r²/2} at r = e_max/σ = 3 (0.0292909),
// against MCS (exact model, 100 000 samples, tolerance 4 standard errors); FORM's β is the
// distance r = 3 of the failure sphere (tolerance 1e-6).
#[test]
fn urdf_origin_tolerances_by_dotted_names_end_to_end() {
    let s = ur5_origin_study("");
    let v = json(&[
        "analyze",
        s.to_str().unwrap(),
        "--q",
        "10,-60,80,-20,90,30",
        "--method",
        "mcs,form",
        "--samples",
        "100000",
        "--json",
    ]);
    let r = 3.0f64;
    // P(χ²₃ > 9), evaluated from the formula above in double precision (Python's math.erfc)
    let closed = 0.029_290_886_534_888_233_f64;
    let results = v["results"].as_array().unwrap();
    let mcs = results.iter().find(|m| m["method"] == "mcs").unwrap();
    let pf = mcs["pf"].as_f64().unwrap();
    let se = (closed * (1.0 - closed) / 1e5).sqrt();
    assert!((pf - closed).abs() <= 4.0 * se, "MCS {pf} vs closed form {closed} (se {se})");
    assert_eq!(mcs["model"], "exact");
    let form = results.iter().find(|m| m["method"] == "form").unwrap();
    assert!((form["beta"].as_f64().unwrap() - r).abs() < 1e-6, "{form}");
}

// Reference: definitions. At zero nominal error contributions are column norms (σ times the
// column's norm); a translation of an origin moves the tool point by its own length, so each
// link contribution is its σ (to 1e-12 mm). Joints named by URDF name and by number in
// [joint_error.joint] and [clearance.joint.K] appear under the joint's name.
#[test]
fn error_contributions_name_urdf_joints_and_origins() {
    let s = ur5_origin_study(
        "[joint_error.joint]\nelbow_joint = { normal = { mean = 0, std = 0.01 } }\n2 = { normal = { mean = 0, std = 0.01 } \
         }\n[clearance]\n[clearance.joint.wrist_1_joint]\nb_xy = { triangular = [0, 0, 0.002] }\n",
    );
    let v = json(&["error", s.to_str().unwrap(), "--q", "10,-60,80,-20,90,30", "--json"]);
    assert_eq!(v["contribution_basis"], "column-norm");
    let c: Vec<(String, f64)> = v["contributions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["name"].as_str().unwrap().to_owned(), c["contribution"].as_f64().unwrap()))
        .collect();
    let names: Vec<&str> = c.iter().map(|(n, _)| n.as_str()).collect();
    for n in [
        "joint shoulder_lift_joint error",
        "joint elbow_joint error",
        "joint wrist_1_joint b_xy",
        "link shoulder_pan_joint.xyz.x",
        "link wrist_3_link-tool0_fixed_joint.xyz.z",
    ] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
    for (n, sigma) in [("link shoulder_pan_joint.xyz.y", 0.06), ("link wrist_3_link-tool0_fixed_joint.xyz.x", 0.08)] {
        let got = c.iter().find(|(m, _)| m == n).unwrap().1;
        assert!((got - sigma).abs() < 1e-12, "{n}: {got}");
    }
}
