//! The small-probability methods end to end: `--method is`, `is-ce`, `subset` and `sorm`, the
//! `verification` block of `--verify`, and the `pf_is` / `pf_subset` map metrics with
//! `--log-scale`, on a study whose probability of failure is known in closed form.
//!
//! Reference throughout: tests/data/rel-ppp-one.toml, a Cartesian robot with a normal error
//! (σ = 1 mm) on one prismatic joint, so that at every pose ε = |δd₁| and
//! `P(ε > 4 mm) = 2Φ(−4) = erfc(4/√2)`.

mod common;

use common::{data, json, ok, tmp};
use serde_json::Value;

/// `2Φ(−4) = erfc(4/√2)`, evaluated in double precision (Python's `math.erfc`).
const EXACT: f64 = 6.334_248_366_623_993e-5;

fn study() -> String {
    data("rel-ppp-one.toml").to_str().unwrap().to_owned()
}

fn results(extra: &[&str]) -> Vec<Value> {
    let s = study();
    let mut a = vec!["analyze", s.as_str(), "--q", "10,20,30", "--json"];
    a.extend_from_slice(extra);
    json(&a)["results"].as_array().unwrap().clone()
}

fn by<'a>(r: &'a [Value], m: &str) -> &'a Value {
    r.iter().find(|x| x["method"] == m).unwrap_or_else(|| panic!("no {m} in {r:?}"))
}

fn pair(v: &Value) -> [f64; 2] {
    let n = common::numbers(v);
    [n[0], n[1]]
}

// Reference: the closed form 2Φ(−4). Tolerance: each sampling estimate's own 95 % interval holds
// it (fixed seed 1, so deterministic: is 6.53e-5 [5.91, 7.16]e-5, is-ce 5.78e-5 [5.22, 6.34]e-5,
// subset 7.71e-5 [5.10, 11.7]e-5), `is` and `is-ce` stop at their target CoV 0.05, and their
// evaluations include FORM's or the adaptation's (more than the samples).
#[test]
fn is_is_ce_and_subset_cover_the_closed_form() {
    let r = results(&["--method", "is,is-ce,subset"]);
    for m in ["is", "is-ce", "subset"] {
        let x = by(&r, m);
        let pf = x["pf"].as_f64().unwrap();
        let [a, b] = pair(&x["pf_ci95"]);
        assert!(a <= EXACT && EXACT <= b, "{m}: {pf:e} [{a:e}, {b:e}] misses {EXACT:e}");
        assert!(a <= pf && pf <= b, "{m}: {x}");
        assert!(x["evaluations"].as_u64().unwrap() > 0, "{m}: {x}");
        if m == "subset" {
            assert!(!x["levels"].as_array().unwrap().is_empty(), "{x}");
        } else {
            assert!(x["cov"].as_f64().unwrap() <= 0.05 + 1e-12, "{m}: {x}");
            assert!(x["evaluations"].as_u64().unwrap() > x["samples"].as_u64().unwrap(), "{m}: {x}");
        }
    }
}

// Reference: the closed form. In one dimension the failure set is two half-lines, so FORM's
// series estimate over its two design points (β = 4 each) and SORM's (no curvature) are exact:
// tolerance 1e-6 relative.
#[test]
fn sorm_is_exact_on_two_half_lines() {
    let r = results(&["--method", "sorm"]);
    let x = by(&r, "sorm");
    let pf = x["pf"].as_f64().unwrap();
    assert!((pf / EXACT - 1.0).abs() < 1e-6, "{pf:e} vs {EXACT:e}");
    assert!((x["beta"].as_f64().unwrap() - 4.0).abs() < 1e-6, "{x}");
    assert_eq!(x["sorm"].as_array().unwrap().len(), 2, "{x}");
}

// Reference: the closed form, which FOSM (a Gaussian error vector: the generalized chi-square is
// exact), FORM's series estimate and SORM all give (1e-6 relative, as above). `--verify` attaches
// to each the same check (`is`, run once for the pose) and the verdict `agrees`; the check's band
// (its 95 % interval widened by 10 %) holds the closed form. Without `--verify`, no block.
#[test]
fn verify_attaches_the_verdict_to_every_approximate_method() {
    let r = results(&["--method", "fosm,form,sorm,is", "--verify"]);
    let first = by(&r, "fosm")["verification"].clone();
    for m in ["fosm", "form", "sorm"] {
        let x = by(&r, m);
        let pf = x.get("pf_series").and_then(Value::as_f64).unwrap_or_else(|| x["pf"].as_f64().unwrap());
        assert!((pf / EXACT - 1.0).abs() < 1e-6, "{m}: {pf:e}");
        let v = &x["verification"];
        assert_eq!(v["trust"], "agrees", "{m}: {v}");
        assert_eq!(v["method"], "is", "{m}: {v}");
        let [lo, hi] = pair(&v["pf_band"]);
        assert!(lo <= EXACT && EXACT <= hi, "{m}: band [{lo:e}, {hi:e}]");
        assert!(v["message"].as_str().unwrap().starts_with(&format!("{m}'s Pf")), "{v}");
        // One check for the pose, shared.
        for k in ["pf", "pf_ci95", "evaluations"] {
            assert_eq!(v[k], first[k], "{m}: {k}");
        }
    }
    // An unbiased method carries its own interval, no check.
    assert!(by(&r, "is").get("verification").is_none());
    let r = results(&["--method", "fosm"]);
    assert!(by(&r, "fosm").get("verification").is_none(), "no --verify, no block");
}

// Reference: the closed form, the same at every node (ε = |δd₁| wherever the tool is). A 2 × 2 map
// (x ∈ {10, 20}, y ∈ {20, 30} mm at z = 10 mm) of pf_is and pf_subset: columns pf_is, pf_is_cov, pf_subset, pf_subset_cov; tolerance: at every
// node each estimate within 3 of its stated standard deviations (cov·pf) of 2Φ(−4) (8 estimates:
// a 3σ miss would be chance at 2 %). `--log-scale` draws the probability figures on a log10
// scale: same size, different picture from the linear one.
#[test]
fn pf_is_and_pf_subset_maps_recover_the_closed_form_at_every_node() {
    let d = tmp("pf-is-map");
    let (csv, lin, log) = (d.join("map.csv"), d.join("lin.png"), d.join("log.png"));
    let s = study();
    let base = ["map", s.as_str(), "--metric", "pf_is,pf_subset", "--plane", "xy", "--offset", "10"];
    let grid = ["--range", "10,20,20,30", "--step", "10", "--quiet"];
    let run = |extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(&grid);
        a.extend_from_slice(extra);
        ok(&a);
    };
    run(&["--csv", csv.to_str().unwrap(), "-o", lin.to_str().unwrap()]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "x,y,pf_is,pf_is_cov,pf_subset,pf_subset_cov");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 4, "{text}");
    for row in &rows {
        for (pf, cov) in [(row[2], row[3]), (row[4], row[5])] {
            assert!((pf - EXACT).abs() <= 3.0 * cov * pf, "{row:?}: {pf:e} ± {cov} vs {EXACT:e}");
        }
    }
    run(&["-o", log.to_str().unwrap(), "--log-scale"]);
    for col in ["pf_is", "pf_subset"] {
        let name =
            |p: &std::path::Path| p.with_file_name(format!("{}-{col}.png", p.file_stem().unwrap().to_str().unwrap()));
        let (a, b) = (std::fs::read(name(&lin)).unwrap(), std::fs::read(name(&log)).unwrap());
        assert_eq!(common::png_size(&a), common::png_size(&b));
        assert_ne!(a, b, "{col}: --log-scale drew the linear figure");
    }
}
