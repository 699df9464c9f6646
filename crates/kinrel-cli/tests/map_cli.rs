//! `kinrel map` and `kinrel merge` end to end: map values equal the single-pose commands at the
//! same nodes, shards merge into the unsharded CSV byte for byte, figure files, bad input.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use kinrel::analysis::reliability::resolve;
use kinrel::analysis::scenario::Target;
use kinrel::analysis::workspace::node_seed;
use kinrel::mechanism::JacobianKind;
use kinrel::study::Study;

use common::{example, fails_with, json, ok, png_size, tmp};

/// The rows of a map CSV: the header, then numbers.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_owned).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

/// Relative closeness, for numbers computed by the same code through two commands.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) || a == b
}

/// The 3R grid of these tests: x, z ∈ {0.1, 0.15, 0.2, 0.25} m on the xz plane (y = 0).
const RANGE: &str = "0.1,0.25";
const STEP: f64 = 0.05;
const LO: f64 = 0.1;
const N_AXIS: usize = 4;

/// Node index of grid coordinates (first axis fastest).
fn node_index(x: f64, z: f64) -> usize {
    let i = ((x - LO) / STEP).round() as usize;
    let j = ((z - LO) / STEP).round() as usize;
    i + N_AXIS * j
}

// Reference: the single-pose commands at the same positions. `kinrel error --position` (linear
// model, the same IK) gives e_t and e_r; the library's `chain.dexterity` at the resolved
// configuration gives 1/κ. Same computation by two routes: relative tolerance 1e-12.
#[test]
fn error_and_dexterity_maps_equal_single_pose_values() {
    let s = example("fuzzy-3r.toml");
    let sp = s.to_str().unwrap();
    let d = tmp("error");
    let csv = d.join("m.csv");
    let step = STEP.to_string();
    ok(&[
        "map",
        sp,
        "--metric",
        "error,dexterity",
        "--plane",
        "xz",
        "--offset",
        "0",
        "--range",
        RANGE,
        "--step",
        &step,
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let (header, rows) = read_csv(&csv);
    assert_eq!(header, ["x", "z", "e_t", "e_r", "dexterity"]);
    assert!(rows.len() >= 4, "{rows:?}");
    let study = Study::load(&s).unwrap();
    for row in rows.iter().step_by(3) {
        let pos = format!("{},0,{}", row[0], row[1]);
        let v = json(&["error", sp, "--position", &pos, "--json"]);
        assert_eq!(v["model"], "linear");
        let (et, er) = (v["e_t"].as_f64().unwrap(), v["e_r"].as_f64().unwrap());
        assert!(close(row[2], et) && close(row[3], er), "{pos}: map {row:?} vs error e_t {et} e_r {er}");
        let pose = resolve(&study.scenario, &Target::Position(nalgebra::Vector3::new(row[0], 0.0, row[1]))).unwrap();
        let dex = study.scenario.chain().dexterity(pose.q.as_ref().unwrap(), JacobianKind::Translational).dexterity;
        assert!(close(row[4], dex), "{pos}: map {} vs chain {dex}", row[4]);
    }
    std::fs::remove_dir_all(&d).ok();
}

// Reference: `kinrel analyze` at the same position with the map's node seed `node_seed(seed, k)`:
// `--method mcs` (same samples) gives the node's pf and `--method fuzzy` its alpha_f,
// alpha_f_linear and e_alpha0. Same computation, same random streams: relative tolerance 1e-12.
// e_max = 0.5 mm makes pf non-zero at these nodes; with the run's seed instead of the node's, pf
// differs at some node (the seeds matter, so the comparison can fail).
#[test]
fn pf_and_alpha_f_maps_equal_analyze_with_the_node_seed() {
    let s = example("fuzzy-3r.toml");
    let sp = s.to_str().unwrap();
    let d = tmp("pf");
    let csv = d.join("m.csv");
    let (seed, samples) = (8u64, "2000");
    let step = STEP.to_string();
    ok(&[
        "map",
        sp,
        "--metric",
        "pf,alpha_f",
        "--plane",
        "xz",
        "--range",
        RANGE,
        "--step",
        &step,
        "--samples",
        samples,
        "--seed",
        &seed.to_string(),
        "--e-max",
        "0.0005",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let (header, rows) = read_csv(&csv);
    assert_eq!(header, ["x", "z", "pf", "alpha_f", "alpha_f_linear", "e_alpha0"]);
    assert!(rows.len() >= 3, "{rows:?}");
    assert!(rows.iter().all(|r| r[2] > 0.0 && r[2] < 1.0), "{rows:?}");
    let mut seed_matters = false;
    for row in rows.iter().step_by(3) {
        let k = node_index(row[0], row[1]);
        let node = node_seed(seed, k).to_string();
        let pos = format!("{},0,{}", row[0], row[1]);
        let base =
            ["analyze", sp, "--position", &pos, "--seed", &node, "--samples", samples, "--e-max", "0.0005", "--json"];
        let mut a = base.to_vec();
        a.extend(["--method", "mcs"]);
        let pf = json(&a)["results"][0]["pf"].as_f64().unwrap();
        assert!(close(row[2], pf), "{pos} (k = {k}): map pf {} vs analyze {pf}", row[2]);
        let run_seed = seed.to_string();
        a[5] = &run_seed;
        seed_matters |= json(&a)["results"][0]["pf"].as_f64().unwrap() != pf;
        let mut a = base.to_vec();
        a.extend(["--method", "fuzzy"]);
        let r = json(&a)["results"][0].clone();
        for (c, key) in [(3, "alpha_f"), (4, "alpha_f_linear"), (5, "e_alpha0")] {
            let v = r[key].as_f64().unwrap();
            // A map brackets the crossing from levels 0 and 1 only (analyze: 0, 0.1, …, 1), so
            // alpha_f agrees to the crossing's tolerance in α (1e-6); the maxima agree exactly.
            let ok = if key == "alpha_f" { (row[c] - v).abs() <= 2e-6 } else { close(row[c], v) };
            assert!(ok, "{pos} (k = {k}): map {key} {} vs analyze {v}", row[c]);
        }
    }
    assert!(seed_matters, "pf did not depend on the seed at any compared node");
    std::fs::remove_dir_all(&d).ok();
}

/// Writes the unsharded map and the merge of its three shards; returns both texts.
fn sharded_and_whole(sp: &str, d: &Path, extra: &[&str]) -> (String, String) {
    let whole = d.join("whole.csv");
    let mut a = vec!["map", sp, "--plane", "xz"];
    a.extend_from_slice(extra);
    let mut w = a.clone();
    w.extend(["--csv", whole.to_str().unwrap()]);
    ok(&w);
    let parts: Vec<PathBuf> = (1..=3).map(|i| d.join(format!("part{i}.csv"))).collect();
    for (i, p) in parts.iter().enumerate() {
        let shard = format!("{}/3", i + 1);
        let mut s = a.clone();
        s.extend(["--shard", &shard, "--csv", p.to_str().unwrap()]);
        ok(&s);
    }
    let merged = d.join("merged.csv");
    let mut m = vec!["merge"];
    // Parts given out of order: merge sorts rows into grid order.
    for p in parts.iter().rev() {
        m.push(p.to_str().unwrap());
    }
    m.extend(["-o", merged.to_str().unwrap()]);
    ok(&m);
    (std::fs::read_to_string(&whole).unwrap(), std::fs::read_to_string(&merged).unwrap())
}

// Reference: the unsharded CSV. Three interleaved shards merged equal it byte for byte, for a
// 11 × 11 error/dexterity grid (with unreachable nodes) and a 4 × 4 pf grid (per-node seeds).
#[test]
fn shards_merge_into_the_unsharded_csv() {
    let s = example("fuzzy-3r.toml");
    let sp = s.to_str().unwrap();
    let d = tmp("shards");
    let (whole, merged) =
        sharded_and_whole(sp, &d, &["--metric", "error,dexterity", "--range", "-0.25,0.25", "--step", "0.05"]);
    let rows = whole.lines().count() - 1;
    assert!(rows > 10 && rows < 121, "{rows} reachable of 121");
    assert_eq!(whole, merged);
    // A part merged twice is refused, as is a part of another map.
    let p1 = d.join("part1.csv");
    let p = p1.to_str().unwrap();
    let out = d.join("dup.csv");
    fails_with(&["merge", p, p, "-o", out.to_str().unwrap()], &["both part 1/3", "each shard once"]);
    let other = d.join("other.csv");
    std::fs::write(&other, "x,z,pf\n0.1,0.1,0\n").unwrap();
    fails_with(&["merge", p, other.to_str().unwrap(), "-o", out.to_str().unwrap()], &["header", "share"]);
    assert!(!out.exists());
    let step = STEP.to_string();
    let (whole, merged) =
        sharded_and_whole(sp, &d, &["--metric", "pf", "--range", RANGE, "--step", &step, "--samples", "500"]);
    assert!(whole.lines().count() > 2);
    assert_eq!(whole, merged);
    std::fs::remove_dir_all(&d).ok();
}

// Merges that were accepted silently: 2 of 3 parts (a part missing), parts of two different
// grids, and a row shorter than the header (a truncated part). Reference: the shards of one
// 11 × 11 grid written by `kinrel map --shard i/3`; each bad merge is refused naming the part
// and writes nothing.
#[test]
fn incomplete_mixed_or_truncated_merges_are_refused() {
    let s = example("fuzzy-3r.toml");
    let sp = s.to_str().unwrap();
    let d = tmp("badmerge");
    let part = |i: usize, step: &str, name: &str| -> String {
        let p = d.join(name);
        let shard = format!("{i}/3");
        ok(&[
            "map",
            sp,
            "--plane",
            "xz",
            "--metric",
            "error",
            "--range",
            "-0.25,0.25",
            "--step",
            step,
            "--shard",
            &shard,
            "--csv",
            p.to_str().unwrap(),
        ]);
        p.to_str().unwrap().to_owned()
    };
    let (p1, p2, p3) = (part(1, "0.05", "p1.csv"), part(2, "0.05", "p2.csv"), part(3, "0.05", "p3.csv"));
    let q2 = part(2, "0.1", "q2.csv");
    let out = d.join("m.csv");
    let o = out.to_str().unwrap();
    fails_with(&["merge", &p1, &p3, "-o", o], &["part 2/3 is missing", "2 of 3 parts"]);
    fails_with(&["merge", &p1, &q2, &p3, "-o", o], &["q2.csv", "step=0.1", "step=0.05", "one grid"]);
    let text = std::fs::read_to_string(&p2).unwrap();
    let cut = text.trim_end().rsplit_once(',').unwrap().0.to_owned() + "\n";
    std::fs::write(&p2, cut).unwrap();
    fails_with(&["merge", &p1, &p2, &p3, "-o", o], &["p2.csv line", "3 values", "4 columns", "truncated"]);
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_map_input_is_refused() {
    let s = example("fuzzy-3r.toml");
    let sp = s.to_str().unwrap();
    let d = tmp("bad");
    let csv = d.join("m.csv");
    let c = csv.to_str().unwrap();
    let map = |extra: &[&'static str]| -> Vec<&str> {
        let mut a = vec!["map", sp, "--metric", "error", "--plane", "xz"];
        a.extend_from_slice(extra);
        a
    };
    let with_csv = |extra: &[&'static str]| -> Vec<&str> {
        let mut a = map(extra);
        a.extend(["--csv", c]);
        a
    };
    fails_with(&with_csv(&["--range", RANGE, "--step", "0"]), &["step", "positive"]);
    fails_with(&with_csv(&["--range", RANGE, "--step=-0.05"]), &["step", "positive"]);
    for shard in ["0/3", "4/3"] {
        let mut a = with_csv(&["--range", RANGE, "--step", "0.05"]);
        a.extend(["--shard", shard]);
        fails_with(&a, &[shard, "i/N"]);
    }
    // The xz plane at y = 5 m misses the 3R's workspace (reach about 0.27 m).
    fails_with(&with_csv(&["--offset", "5", "--range", RANGE, "--step", "0.05"]), &["no node", "misses the workspace"]);
    assert!(!csv.exists());
    ok(&with_csv(&["--offset", "5", "--range", RANGE, "--step", "0.05", "--allow-empty"]));
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "x,z,e_t,e_r\n");
    // 201³ nodes > 10⁶: refused before any evaluation.
    let mut a = vec!["map", sp, "--metric", "error", "--plane", "xyz", "--range", "0,1", "--step", "0.005", "--csv", c];
    fails_with(&a, &["more than 1000000", "--force"]);
    a.truncate(a.len() - 2);
    fails_with(&a, &["-o", "--csv"]);
    std::fs::remove_dir_all(&d).ok();
}

// `--step -0.05` (a separate negative value, as `--offset -1` and `--e-max -1` accept) should be
// refused by the step check, not by the argument parser as an unknown option `-0`.
#[test]
fn negative_step_as_a_separate_value_names_the_step() {
    let s = example("fuzzy-3r.toml");
    let d = tmp("negstep");
    let csv = d.join("m.csv");
    fails_with(
        &[
            "map",
            s.to_str().unwrap(),
            "--metric",
            "error",
            "--range",
            RANGE,
            "--step",
            "-0.05",
            "--csv",
            csv.to_str().unwrap(),
        ],
        &["step", "positive"],
    );
    std::fs::remove_dir_all(&d).ok();
}

// Reference: the PNG specification (signature, IHDR width and height) and SVG's root element:
// the default figure size is 800 × 600; two metric columns give FILE-<column>.ext.
#[test]
fn figures_are_png_and_svg_of_the_default_size() {
    let s = example("fuzzy-3r.toml");
    let sp = s.to_str().unwrap();
    let d = tmp("fig");
    let png = d.join("m.png");
    ok(&["map", sp, "--metric", "dexterity", "--range", RANGE, "--step", "0.05", "-o", png.to_str().unwrap()]);
    assert_eq!(png_size(&std::fs::read(&png).unwrap()), (800, 600));
    let two = d.join("e.png");
    ok(&["map", sp, "--metric", "error", "--range", RANGE, "--step", "0.05", "-o", two.to_str().unwrap()]);
    for col in ["e_t", "e_r"] {
        assert_eq!(png_size(&std::fs::read(d.join(format!("e-{col}.png"))).unwrap()), (800, 600), "{col}");
    }
    let svg = d.join("m.svg");
    ok(&["map", sp, "--metric", "dexterity", "--range", RANGE, "--step", "0.05", "-o", svg.to_str().unwrap()]);
    let text = std::fs::read_to_string(&svg).unwrap();
    let root = &text[text.find("<svg").expect("an <svg> element")..];
    let root = &root[..root.find('>').unwrap()];
    assert!(root.contains("width=\"800\"") && root.contains("height=\"600\""), "{root}");
    assert!(text.trim_end().ends_with("</svg>"));
    std::fs::remove_dir_all(&d).ok();
}

// Reference: the fig6-error map of the 16-start solver before the unreachability proof and the
// duplicate stop (commit b36c93d, the same command): 2808 reachable nodes of 11881, and at the
// four nodes reached only exactly at the elbow limit and a singularity (x = ±0.01 m, z = 0.05
// and 0.25 m) and at the paper's pose [0.2, 0, 0] m the same e_t (m) and e_r (deg), printed with
// 17 significant digits then: relative 1e-12. Whole command, 2 threads and 1 thread: the same
// bytes (nodes are independent of the thread count).
#[test]
fn fig6_error_map_keeps_its_nodes_and_values() {
    let s = example("fuzzy-3r.toml");
    let sp = s.to_str().unwrap();
    let d = tmp("fig6");
    let run = |threads: &str, name: &str| {
        let csv = d.join(name);
        let out = Command::new(env!("CARGO_BIN_EXE_kinrel"))
            .env("RAYON_NUM_THREADS", threads)
            .args(["map", sp, "--metric", "error", "--plane", "xz", "--range", "-0.27,0.27", "--step", "0.005"])
            .arg("--csv")
            .arg(&csv)
            .output()
            .expect("the binary runs");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        csv
    };
    let two = run("2", "two.csv");
    let one = run("1", "one.csv");
    assert_eq!(std::fs::read(&two).unwrap(), std::fs::read(&one).unwrap());
    let (header, rows) = read_csv(&two);
    assert_eq!(header, ["x", "z", "e_t", "e_r"]);
    assert_eq!(rows.len(), 2808);
    let before = [
        [-0.01, 0.05, 0.000_130_570_451_835_081_44, 0.114_564_392_373_896_03],
        [-0.01, 0.25, 0.000_279_400_848_246_005_5, 0.055_901_699_437_494_76],
        [0.01, 0.05, 0.000_130_570_455_317_890_2, 0.114_564_399_980_121_38],
        [0.01, 0.25, 0.000_279_400_848_246_005_46, 0.055_901_699_437_494_76],
        [0.2, 0.0, 0.000_215_957_161_767_994_88, 0.143_365_887_234_552_3],
    ];
    for [x, z, e_t, e_r] in before {
        let row = rows.iter().find(|r| r[0] == x && r[1] == z).unwrap_or_else(|| panic!("({x}, {z}) missing"));
        assert!(close_to(row[2], e_t) && close_to(row[3], e_r), "({x}, {z}): {row:?}");
    }
}

/// Relative closeness 1e-12.
fn close_to(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs()
}

// `map -o m.jpg --csv m.csv` and `-o` of a figure for an `xyz` box failed after the CSV was
// written. Every output is checked first: the command fails naming the output and writes
// nothing.
#[test]
fn outputs_are_checked_before_computing() {
    let s = example("fuzzy-3r.toml");
    let sp = s.to_str().unwrap();
    let d = tmp("outputs");
    let csv = d.join("m.csv");
    let (c, jpg, png) = (csv.to_str().unwrap(), d.join("m.jpg"), d.join("m.png"));
    let base = ["map", sp, "--metric", "error", "--range", RANGE, "--step", "0.05", "--csv", c];
    let mut a = base.to_vec();
    a.extend(["--plane", "xz", "-o", jpg.to_str().unwrap()]);
    fails_with(&a, &["m.jpg", "-o"]);
    assert!(!csv.exists());
    let mut a = base.to_vec();
    a.extend(["--plane", "xyz", "-o", png.to_str().unwrap()]);
    fails_with(&a, &["m.png", "3-D xyz box", "--csv"]);
    assert!(!csv.exists() && !png.exists());
    std::fs::remove_dir_all(&d).ok();
}
