//! `kinrel run` end to end: the folder's files, re-running, and folders kinrel did not make.

mod common;

use std::path::Path;

use common::{data, kinrel, kinrel_env, ok, png_size, tmp};

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

// Reference: the run folder's documented contents (crates/kinrel-cli/src/commands/run.rs): the
// study's analysis (fuzzy and MCS with 2000 samples, seed 3) and its 4 × 4 map of error and
// dexterity. results.json parses and has the keys; the CSV has 4 × 4 nodes at most and the header
// of the metrics; every PNG is 800 × 600; study.toml parses as TOML with a [methods] table that
// names the methods and the samples; index.md names every figure.
#[test]
fn run_writes_the_folder() {
    let d = tmp("folder");
    let out = d.join("out");
    let s = data("run-3r.toml");
    ok(&["run", s.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let files = names(&out);
    for f in ["results.json", "study.toml", "index.md", "tiny.csv", ".kinrel-run"] {
        assert!(files.iter().any(|n| n == f), "{f} missing from {files:?}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    for key in ["study", "robot", "home", "methods", "analyses", "maps"] {
        assert!(v.get(key).is_some(), "results.json has no `{key}`");
    }
    assert_eq!(v["robot"]["dof"], 3);
    assert_eq!(v["methods"], serde_json::json!(["fuzzy", "mcs"]));
    let an = &v["analyses"][0];
    let methods: Vec<&str> = an["results"].as_array().unwrap().iter().map(|r| r["method"].as_str().unwrap()).collect();
    // MCS of a fuzzy study runs under both samplings (fuzzy paper Table III leaves it open).
    assert_eq!(methods, ["fuzzy", "mcs", "mcs"]);
    assert_eq!(an["results"][1]["sample_fuzzy_as"], "triangular");
    assert_eq!(an["results"][2]["sample_fuzzy_as"], "uniform");
    assert_eq!(an["results"][1]["samples"], 2000);
    let alpha_f = an["results"][0]["alpha_f"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&alpha_f));
    let map = &v["maps"][0];
    assert_eq!(map["name"], "tiny");
    assert_eq!(map["nodes"], 16);
    let csv = std::fs::read_to_string(out.join("tiny.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "x,z,e_t,e_r,dexterity");
    assert_eq!(csv.lines().count() - 1, map["reachable"].as_u64().unwrap() as usize);

    let figs: Vec<&String> = files.iter().filter(|f| Path::new(f).extension().is_some_and(|e| e == "png")).collect();
    for f in
        ["tiny-e_t.png", "tiny-e_r.png", "tiny-dexterity.png", "analysis1-membership.png", "analysis1-histogram.png"]
    {
        assert!(figs.iter().any(|n| *n == f), "{f} missing from {figs:?}");
    }
    let index = std::fs::read_to_string(out.join("index.md")).unwrap();
    for f in &figs {
        // The end-position scatter has three panels side by side (1500×520), the rest 800×600.
        let size = if f.ends_with("-scatter.png") { (1500, 520) } else { (800, 600) };
        assert_eq!(png_size(&std::fs::read(out.join(f)).unwrap()), size, "{f}");
        assert!(index.contains(&format!("]({f})")), "index.md does not show {f}");
    }
    let echo: toml::Table = std::fs::read_to_string(out.join("study.toml")).unwrap().parse().unwrap();
    let m = echo["methods"].as_table().expect("a [methods] table");
    assert_eq!(m["samples"].as_integer(), Some(2000));
    assert_eq!(m["seed"].as_integer(), Some(3));
    assert_eq!(m["methods"].as_array().unwrap().len(), 2);
    assert!(echo.contains_key("robot") && echo.contains_key("map"));
    // The echoed study runs and reproduces every number but the timings.
    let again = d.join("again");
    ok(&["run", out.join("study.toml").to_str().unwrap(), "-o", again.to_str().unwrap()]);
    let w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(again.join("results.json")).unwrap()).unwrap();
    let strip = |v: &serde_json::Value| {
        let mut r = v["analyses"][0]["results"].clone();
        for m in r.as_array_mut().unwrap() {
            m.as_object_mut().unwrap().remove("seconds");
        }
        r
    };
    assert_eq!(strip(&v), strip(&w));
    assert_eq!(std::fs::read_to_string(again.join("tiny.csv")).unwrap(), csv);
    std::fs::remove_dir_all(&d).ok();
}

// Reference: the folder rules of `kinrel run`: a folder it made (marker `.kinrel-run`) is replaced
// on a re-run (a file added in between is gone); a non-empty folder without the marker is refused
// without --force, left untouched, and replaced with --force.
#[test]
fn rerun_replaces_and_foreign_folders_need_force() {
    let d = tmp("force");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let s = data("run-3r.toml");
    let sp = s.to_str().unwrap();
    ok(&["run", sp, "-o", o]);
    let first = names(&out);
    std::fs::write(out.join("note.txt"), "left from before").unwrap();
    ok(&["run", sp, "-o", o]);
    assert_eq!(names(&out), first, "re-running replaces the whole folder");

    let foreign = d.join("mine");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("thesis.tex"), "precious").unwrap();
    let f = foreign.to_str().unwrap();
    let r = kinrel(&["run", sp, "-o", f]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success() && err.contains("not made by kinrel") && err.contains("--force"), "{err}");
    assert_eq!(names(&foreign), ["thesis.tex"]);
    ok(&["run", sp, "-o", f, "--force"]);
    let after = names(&foreign);
    assert!(!after.contains(&"thesis.tex".to_owned()) && after.contains(&"results.json".to_owned()), "{after:?}");
    // No temporary folder is left beside the results.
    assert_eq!(names(&d), ["mine", "out"]);
    std::fs::remove_dir_all(&d).ok();
}

/// The names in `dir` that are leftovers of a run of `out` (`.out.partial-…`, `.out.old-…`).
fn leftover_names(dir: &Path) -> Vec<String> {
    names(dir).into_iter().filter(|n| n.starts_with(".out.")).collect()
}

/// Whether `dir` is a complete run folder: its marker, results.json that parses, index.md.
fn complete(dir: &Path) -> bool {
    dir.join(".kinrel-run").exists()
        && dir.join("index.md").exists()
        && std::fs::read_to_string(dir.join("results.json"))
            .is_ok_and(|t| serde_json::from_str::<serde_json::Value>(&t).is_ok())
}

// The swap of the run folder killed at exact points (the hidden hook `KINREL_ABORT_AT` aborts
// the process there), on the atomic-exchange path and on the two-rename path. Reference: the
// contract of crates/kinrel-cli/src/commands/outdir.rs — after any kill a complete folder is on
// disk (at `out`, or for a kill between the two renames under `.out.old-…`), and the next run
// succeeds, restores or replaces it and leaves no `.out.partial-…`/`.out.old-…` behind. Before
// the fix the kill between the renames left no `out`, and a kill during the removal left
// `.out.partial-<pid>.old` so that every later run failed with "Directory not empty".
#[test]
fn killed_swaps_leave_a_complete_folder_and_the_next_run_recovers() {
    let s = data("run-3r.toml");
    let s = s.to_str().unwrap();
    for exchange in [true, false] {
        for step in ["before-swap", "after-first-rename", "after-swap", "during-remove"] {
            let d = tmp(&format!("kill-{step}-{exchange}"));
            let out = d.join("out");
            let o = out.to_str().unwrap();
            ok(&["run", s, "-o", o]);
            let mut env = vec![("KINREL_ABORT_AT", step)];
            if !exchange {
                env.push(("KINREL_NO_EXCHANGE", "1"));
            }
            let killed = kinrel_env(&["run", s, "-o", o], &env);
            let hook_reached = exchange && step == "after-first-rename";
            assert_eq!(killed.status.success(), hook_reached, "{step} {exchange}: the hook aborts the run");
            if complete(&out) {
                assert!(step != "after-first-rename" || exchange, "{step}: the target was moved aside");
            } else {
                // Only between the two renames is `out` missing; the previous results are whole.
                assert!(step == "after-first-rename" && !exchange, "{step} {exchange}: no complete folder");
                let old: Vec<String> = leftover_names(&d).into_iter().filter(|n| n.starts_with(".out.old-")).collect();
                assert_eq!(old.len(), 1, "{:?}", names(&d));
                assert!(complete(&d.join(&old[0])));
            }
            ok(&["run", s, "-o", o]);
            assert!(complete(&out), "{step} {exchange}");
            assert_eq!(leftover_names(&d), Vec::<String>::new(), "{step} {exchange}");
        }
    }
    // A leftover of the earlier naming (one name for every run's old folder) is removed too.
    let d = tmp("kill-legacy");
    let out = d.join("out");
    std::fs::create_dir_all(d.join(".out.partial-4000000.old")).unwrap();
    std::fs::write(d.join(".out.partial-4000000.old/results.json"), "{").unwrap();
    ok(&["run", s, "-o", out.to_str().unwrap()]);
    assert!(complete(&out));
    assert_eq!(leftover_names(&d), Vec::<String>::new());
}

// A `[[map]]` that misses the workspace was found only after every analysis ran. Reference: the
// 3R arm of run-3r.toml reaches at most about 0.27 m (the sum of its offsets); an xz plane at
// y = 5 m over x, z ∈ [0.1, 0.25] has its nearest node √(5² + 0.1² + 0.1²) = 5.0020 m from the
// base. Refused before any analysis, naming the map, and no folder is
// written.
#[test]
fn a_map_that_misses_the_workspace_is_refused_first() {
    let d = tmp("miss");
    let study = d.join("miss.toml");
    let text = std::fs::read_to_string(data("run-3r.toml")).unwrap().replace("offset = 0", "offset = 5");
    std::fs::write(&study, text).unwrap();
    let out = d.join("out");
    let r = kinrel(&["run", study.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("[[map]] `tiny` misses the workspace") && err.contains("5.0020 m"), "{err}");
    // Nothing ran: the analyses print their results before the maps.
    assert!(String::from_utf8_lossy(&r.stdout).is_empty());
    assert!(!out.exists());
}

// `mcs pf = 0` was printed twice for a fuzzy study, saying neither which sampling each line is
// nor what a zero means. Reference: with no failure in n = 2000 samples the Wilson 95 % interval
// is [0, z²/(n + z²)] (z = 1.959964), 1.9170e-3; both lines name their sampling, on stdout and in
// index.md.
#[test]
fn mcs_lines_of_a_fuzzy_study_name_the_sampling_and_the_bound() {
    let d = tmp("mcs-text");
    let out = d.join("out");
    let r = ok(&["run", data("run-3r.toml").to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&r.stdout).into_owned();
    let index = std::fs::read_to_string(out.join("index.md")).unwrap();
    let z = 1.959_963_984_540_054f64;
    let hi = z * z / (2000.0 + z * z);
    for sampling in ["triangular", "uniform"] {
        for text in [&stdout, &index] {
            let line = text
                .lines()
                .find(|l| l.contains(&format!("mcs ({sampling} sampling)")))
                .unwrap_or_else(|| panic!("no {sampling} line in {text}"));
            let bound: f64 = line.split("p_f < ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
            assert!((bound - hi).abs() < 1e-3 * hi, "{line}: {bound} vs {hi}");
            assert!(line.contains("at 95 %, no failure in 2000 samples"), "{line}");
        }
    }
}

// `kinrel run` checks the approximate methods (verify is on by default) and now says so where it
// is read, not only in results.json. Reference: tests/data/rel-ppp-one.toml, where FOSM and FORM's
// series estimate are exact (2Φ(−4) = 6.334e-5, tests/reliability_cli.rs): both `agrees`, on
// stdout as `analyze` prints it and in index.md, with the message of results.json.
#[test]
fn run_shows_each_approximate_methods_verdict() {
    let d = tmp("verdicts");
    let study = d.join("study.toml");
    let text = std::fs::read_to_string(data("rel-ppp-one.toml")).unwrap().replace(
        "[methods]\n",
        "[[analysis]]\nname = \"one pose\"\nq = [10, 20, 30]\n\n[methods]\nmethods = [\"fosm\", \"form\"]\n",
    );
    std::fs::write(&study, text).unwrap();
    let out = d.join("out");
    let r = ok(&["run", study.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&r.stdout).into_owned();
    let index = std::fs::read_to_string(out.join("index.md")).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    for (k, m) in ["fosm", "form"].iter().enumerate() {
        let ver = &v["analyses"][0]["results"][k]["verification"];
        assert_eq!(ver["trust"], "agrees", "{m}: {ver}");
        let message = ver["message"].as_str().unwrap();
        let line = format!("check (is): agrees: {message}");
        assert!(stdout.lines().any(|l| l.trim() == line), "{m}: no `{line}` in {stdout}");
        let md = format!("check (is): **agrees**: {message}");
        assert!(index.lines().any(|l| l.starts_with("- ") && l.ends_with(&md)), "{m}: no `{md}` in {index}");
    }
}
