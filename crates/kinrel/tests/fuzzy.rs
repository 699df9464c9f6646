//! The fuzzy method against independent references: dense brute-force grids over α-cut boxes
//! (for fixed clearance angles the error is convex in the magnitudes, so its maximum over them
//! sits at a vertex), hand-made membership functions, and the paper's 3R and CPM cases.
#![allow(clippy::too_many_lines, clippy::cast_precision_loss)]

use std::path::{Path, PathBuf};

use kinrel::analysis::pose::configuration_for;
use kinrel::optimize::Goal;
use kinrel::optimize::de::{DeSettings, differential_evolution};
use kinrel::optimize::local::{CompassSettings, compass_search};
use kinrel::optimize::support::{CertifiedSettings, SupportSet};
use kinrel::propagation::inputs::Inputs;
use kinrel::propagation::linear::LinearModel;
use kinrel::propagation::{ErrorKind, ModelKind, PoseErrorModel};
use kinrel::reliability::fuzzy::{
    FuzzyOptions, OptimizerKind, alpha_box, alpha_f_crossing, alpha_f_linear, fuzzy_general, fuzzy_inputs,
    fuzzy_serial_linear,
};
use kinrel::study::Study;
use kinrel::uncertainty::Uncertain;
use kinrel::uncertainty::fuzzy::CutReading;
use nalgebra::Vector3;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)
}

fn load(name: &str) -> Study {
    Study::load(&example(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The 3R study, its IK configuration at [0.2, 0, 0] m.
fn three_r() -> (Study, Vec<f64>) {
    let s = load("fuzzy-3r.toml");
    let (q, res) = configuration_for(&s.robot.chain, &s.robot.home, &Vector3::new(0.2, 0.0, 0.0)).unwrap();
    assert!(res < 1e-9);
    (s, q)
}

/// The paper's triangular clearance on the given joints (internal units: rad, m).
fn paper_clearance(joints: &[usize]) -> Inputs {
    let d = 1f64.to_radians();
    let mut inputs = Inputs::default();
    for &j in joints {
        inputs.add_clearance(
            "",
            j,
            [
                Uncertain::Triangular([0.0, 0.025 * d, 0.05 * d]),
                Uncertain::Triangular([0.0, 0.05 * d, 0.1 * d]),
                Uncertain::Triangular([0.0, 180.0 * d, 360.0 * d]),
                Uncertain::Triangular([0.0, 0.5e-4, 1e-4]),
                Uncertain::Triangular([0.0, 0.5e-4, 1e-4]),
            ],
        );
    }
    inputs
}

/// Brute force: every vertex of the magnitudes × a γ grid of `n` points per joint. Returns the
/// grid maximum.
fn brute_max(f: &dyn Fn(&[f64]) -> f64, lo: &[f64], hi: &[f64], angle: &[bool], n: usize) -> f64 {
    let mags: Vec<usize> = (0..lo.len()).filter(|&k| !angle[k]).collect();
    let angs: Vec<usize> = (0..lo.len()).filter(|&k| angle[k]).collect();
    let mut x = lo.to_vec();
    let mut best = f64::NEG_INFINITY;
    let total_g = n.pow(angs.len() as u32);
    for v in 0..(1usize << mags.len()) {
        for (b, &k) in mags.iter().enumerate() {
            x[k] = if v >> b & 1 == 1 { hi[k] } else { lo[k] };
        }
        for g in 0..total_g {
            let mut r = g;
            for &k in &angs {
                x[k] = lo[k] + (hi[k] - lo[k]) * (r % n) as f64 / (n - 1) as f64;
                r /= n;
            }
            best = best.max(f(&x));
        }
    }
    best
}

/// A hand-made branch `e_right(α)`.
type Curve = fn(f64) -> f64;

/// The model's translation error as a function of x.
fn error_fn(model: &LinearModel, response: ErrorKind) -> impl Fn(&[f64]) -> f64 + Sync + '_ {
    move |x: &[f64]| response.of(&model.pose_error(x))
}

/// Checks the certified maximum on `inputs` at α levels against a vertex × γ-grid search with
/// `n` γ values per joint: grid ≤ attained (the attained value is a true max up to its gap),
/// attained ≤ grid + L·Δγ/2 per joint (L: the set's radius bound, a Lipschitz constant in each
/// γ), grid ≤ upper bound, the gap within the 1e-7 relative tolerance, and every de-paper result
/// below the bound.
fn check_certified(inputs: &Inputs, q: &[f64], chain: &kinrel::mechanism::Chain, n: usize, response: ErrorKind) {
    let model = LinearModel::new(chain, inputs, q);
    let (numbers, magnitude) = fuzzy_inputs(&inputs.parameters).unwrap();
    let angle: Vec<bool> = magnitude.iter().map(|m| !m).collect();
    let f = error_fn(&model, response);
    for alpha in [0.0, 0.5] {
        let (lo, hi) = alpha_box(&numbers, &magnitude, alpha, CutReading::Literal).unwrap();
        let set = SupportSet::from_linear(&model, response, &lo, &hi).unwrap().expect("separable");
        let c = set.maximum_norm(&CertifiedSettings::default());
        assert!(c.converged);
        let grid = brute_max(&f, &lo, &hi, &angle, n);
        let joints = angle.iter().filter(|a| **a).count() as f64;
        let dgamma = (hi[2] - lo[2]) / (n - 1) as f64;
        let slack = joints * set.radius_bound() * dgamma / 2.0;
        // The realised value at the returned x (model evaluation, 1e-14 relative).
        assert!(c.x.iter().zip(&lo).zip(&hi).all(|((v, l), h)| l <= v && v <= h));
        assert!((f(&c.x) - c.value).abs() <= 1e-14 * c.value);
        assert!(c.value >= grid * (1.0 - 1e-13), "α {alpha}: certified {} < grid {grid}", c.value);
        assert!(c.value <= grid + slack, "α {alpha}: certified {} > grid {grid} + {slack}", c.value);
        assert!(c.upper_bound >= grid && c.upper_bound >= c.value);
        assert!(c.upper_bound - c.value <= 1e-7 * c.value + 1e-12 * set.radius_bound(), "{c:?}");
        for seed in 0..5 {
            let d =
                differential_evolution(&f, &lo, &hi, Goal::Maximize, &DeSettings::paper(lo.len()), &[], seed).unwrap();
            assert!(d.value <= c.upper_bound, "de-paper {} above the bound {}", d.value, c.upper_bound);
        }
    }
}

#[test]
fn certified_maximum_equals_brute_force_on_one_joint() {
    // One joint of the 3R at a time (5 parameters): 16 vertices × 2001 γ values.
    let (s, q) = three_r();
    for j in 0..3 {
        check_certified(&paper_clearance(&[j]), &q, &s.robot.chain, 2001, ErrorKind::Translation);
        check_certified(&paper_clearance(&[j]), &q, &s.robot.chain, 2001, ErrorKind::Rotation);
    }
}

#[test]
fn certified_maximum_equals_brute_force_on_two_joints() {
    // Joints 2 and 3 of the 3R (10 parameters): 256 vertices × 121² γ pairs.
    let (s, q) = three_r();
    check_certified(&paper_clearance(&[1, 2]), &q, &s.robot.chain, 121, ErrorKind::Translation);
}

#[test]
fn de_paper_falls_short_of_the_certified_maximum_on_the_3r() {
    // The 3R at [0.2, 0, 0] m with the study's 15 fuzzy clearances. Reference: the certified
    // maximum, cross-checked against the robust search (1e-9 relative). CONVENTIONS: the paper's
    // DE settings find a maximum 20–50 % too low; here 10–30 % for every seed, which turns
    // α_f_linear > 0 into 0.
    let (s, q) = three_r();
    let model = LinearModel::new(&s.robot.chain, &s.inputs, &q);
    let opts = FuzzyOptions::new(1e-3, ErrorKind::Translation);
    let cert = fuzzy_serial_linear(&model, &s.inputs, &opts).unwrap();
    assert_eq!(cert.optimizer, "certified");
    let gap = cert.gap.unwrap();
    assert!(gap >= 0.0 && gap <= 1e-7 * cert.e_alpha0, "{cert:?}");
    assert!(cert.alpha_f_linear > 0.1 && cert.alpha_f > cert.alpha_f_linear, "{cert:?}");
    let robust =
        fuzzy_serial_linear(&model, &s.inputs, &FuzzyOptions { optimizer: OptimizerKind::De, ..opts.clone() }).unwrap();
    assert!((robust.e_alpha0 - cert.e_alpha0).abs() <= 1e-9 * cert.e_alpha0);
    assert!(robust.e_alpha0 <= cert.upper_bound.unwrap());
    let mut zero = 0;
    for seed in 0..8 {
        let o = FuzzyOptions { optimizer: OptimizerKind::DePaper, seed, ..opts.clone() };
        let r = fuzzy_serial_linear(&model, &s.inputs, &o).unwrap();
        assert_eq!(r.optimizer, "de-paper");
        assert_eq!(r.evaluations, 75 * 41);
        let ratio = r.e_alpha0 / cert.e_alpha0;
        assert!((0.5..0.9).contains(&ratio), "seed {seed}: de-paper / certified = {ratio}");
        if r.alpha_f_linear == 0.0 {
            zero += 1;
        }
        assert!(r.upper_bound.is_none() && r.gap.is_none());
    }
    assert!(zero >= 6, "de-paper gave α_f_linear = 0 for only {zero} of 8 seeds");
}

#[test]
fn membership_is_nested_and_alpha_f_matches_its_crossing() {
    // Nesting (e_right non-increasing, e_left non-decreasing, e_left ≤ e_right) for every
    // optimiser and both readings; α_f lies where e_right crosses e_max between two levels;
    // Eq. 17 from e_α0; null-core: the core is the zero error (e_right(1) = e_left = 0).
    let (s, q) = three_r();
    let model = LinearModel::new(&s.robot.chain, &s.inputs, &q);
    for optimizer in [OptimizerKind::Auto, OptimizerKind::DePaper] {
        for cut in [CutReading::Literal, CutReading::NullCore] {
            let o = FuzzyOptions { optimizer, cut, ..FuzzyOptions::new(1e-3, ErrorKind::Translation) };
            let r = fuzzy_serial_linear(&model, &s.inputs, &o).unwrap();
            assert_eq!(r.membership.len(), 11);
            for w in r.membership.windows(2) {
                assert!(w[1][2] <= w[0][2] && w[1][1] >= w[0][1], "{optimizer} {cut}: {:?}", r.membership);
            }
            assert!(r.membership.iter().all(|m| m[1] <= m[2]));
            assert_eq!(r.e_alpha0, r.membership[0][2]);
            if r.e_alpha0 > 1e-3 {
                assert!((r.alpha_f_linear - (r.e_alpha0 - 1e-3) / r.e_alpha0).abs() < 1e-15);
                let k = r.membership.iter().rposition(|m| m[2] > 1e-3).unwrap();
                assert!(r.membership[k][0] <= r.alpha_f && r.alpha_f <= r.membership[k + 1][0], "{r:?}");
            } else {
                assert_eq!((r.alpha_f, r.alpha_f_linear), (0.0, 0.0));
            }
            if cut == CutReading::NullCore {
                assert_eq!(r.membership[10][2], 0.0);
                if optimizer == OptimizerKind::Auto {
                    assert!(r.membership.iter().all(|m| m[1] == 0.0));
                }
            }
        }
    }
    // Seeded runs repeat exactly.
    let o =
        FuzzyOptions { optimizer: OptimizerKind::DePaper, seed: 3, ..FuzzyOptions::new(1e-3, ErrorKind::Translation) };
    assert_eq!(
        fuzzy_serial_linear(&model, &s.inputs, &o).unwrap(),
        fuzzy_serial_linear(&model, &s.inputs, &o).unwrap()
    );
}

#[test]
fn alpha_f_formulas_on_hand_made_membership_functions() {
    // Hand-made e_right(α): linear 2(1 − α) crosses 1 at α = 1/2; 2(1 − α²) at 1/√2; to 1e-6.
    let levels: Vec<f64> = (0..=10).map(|k| f64::from(k) / 10.0).collect();
    let curves: [(Curve, f64); 2] = [(|a| 2.0 * (1.0 - a), 0.5), (|a| 2.0 * (1.0 - a * a), 0.5f64.sqrt())];
    for (e, want) in curves {
        let m: Vec<[f64; 3]> = levels.iter().map(|&a| [a, 0.0, e(a)]).collect();
        let got = alpha_f_crossing(&m, 1.0, &mut |a| Ok(e(a))).unwrap();
        assert!((got - want).abs() <= 1e-6, "{got} vs {want}");
    }
    // Below the limit everywhere: 0; above it even at α = 1: 1.
    let low: Vec<[f64; 3]> = levels.iter().map(|&a| [a, 0.0, 0.9 * (1.0 - a)]).collect();
    assert_eq!(alpha_f_crossing(&low, 1.0, &mut |_| unreachable!()).unwrap(), 0.0);
    let high: Vec<[f64; 3]> = levels.iter().map(|&a| [a, 0.0, 3.0 - a]).collect();
    assert_eq!(alpha_f_crossing(&high, 1.0, &mut |_| unreachable!()).unwrap(), 1.0);
    // Eq. 17.
    assert_eq!(alpha_f_linear(2.0, 1.0), 0.5);
    assert_eq!(alpha_f_linear(0.8, 1.0), 0.0);
    assert!((alpha_f_linear(1.25, 1.0) - 0.2).abs() < 1e-15);
}

#[test]
fn cpm_global_search_against_a_vertex_gamma_grid() {
    // CPM at the paper's reference pose (shared clearances, signed min). Reference: every
    // vertex of the 12 magnitudes (9 clearance sizes, 3 actuator errors) × 8 values of each of
    // the 3 γ, then the 4 best grid points polished in γ with magnitudes fixed. The global
    // search must reach the grid's best (1e-12) and agree with the polished vertex maximum to
    // 1e-9 relative; the paper's DE stays below it.
    let cpm = load("fuzzy-cpm.toml");
    let par = cpm.parallel.as_ref().unwrap();
    let m = par.model(&Vector3::new(0.069, 0.089, 0.089), ModelKind::Linear).unwrap();
    let (numbers, magnitude) = fuzzy_inputs(&par.parameters).unwrap();
    assert_eq!(numbers.len(), 15);
    let f = |x: &[f64]| ErrorKind::Translation.of(&m.pose_error(x));
    let opts = FuzzyOptions { alpha_levels: vec![0.0, 1.0], ..FuzzyOptions::new(2.5e-4, ErrorKind::Translation) };
    let r = fuzzy_general(&f, &numbers, &magnitude, &opts).unwrap();
    assert_eq!(r.optimizer, "de");
    assert!((f(&r.argmax) - r.e_alpha0).abs() == 0.0);

    let (lo, hi) = alpha_box(&numbers, &magnitude, 0.0, CutReading::Literal).unwrap();
    let mags: Vec<usize> = (0..15).filter(|&k| magnitude[k]).collect();
    let angs: Vec<usize> = (0..15).filter(|&k| !magnitude[k]).collect();
    let n: usize = 8;
    let mut top: Vec<(f64, Vec<f64>)> = Vec::new();
    let mut x = lo.clone();
    for v in 0..(1usize << mags.len()) {
        for (b, &k) in mags.iter().enumerate() {
            x[k] = if v >> b & 1 == 1 { hi[k] } else { lo[k] };
        }
        for g in 0..n * n * n {
            let mut r = g;
            for &k in &angs {
                x[k] = lo[k] + (hi[k] - lo[k]) * (r % n) as f64 / n as f64;
                r /= n;
            }
            let e = f(&x);
            if top.len() < 4 || e > top[3].0 {
                top.push((e, x.clone()));
                top.sort_by(|a, b| b.0.total_cmp(&a.0));
                top.truncate(4);
            }
        }
    }
    let grid = top[0].0;
    let mut polished = grid;
    for (e, x) in &top {
        let (mut plo, mut phi) = (x.clone(), x.clone());
        for &k in &angs {
            plo[k] = lo[k];
            phi[k] = hi[k];
        }
        let p = compass_search(&f, &plo, &phi, Goal::Maximize, x, *e, &CompassSettings::default()).unwrap();
        polished = polished.max(p.value);
    }
    assert!(r.e_alpha0 >= grid * (1.0 - 1e-12), "global {} < grid {grid}", r.e_alpha0);
    assert!((r.e_alpha0 - polished).abs() <= 1e-9 * polished, "global {} vs polished vertex {polished}", r.e_alpha0);
    let p =
        fuzzy_general(&f, &numbers, &magnitude, &FuzzyOptions { optimizer: OptimizerKind::DePaper, ..opts }).unwrap();
    assert!(p.e_alpha0 < r.e_alpha0);
}

#[test]
fn bad_inputs_are_refused_with_clear_messages() {
    let (s, q) = three_r();
    let model = LinearModel::new(&s.robot.chain, &s.inputs, &q);
    let base = FuzzyOptions::new(1e-3, ErrorKind::Translation);
    for levels in [vec![-0.1, 0.5], vec![0.0, 1.5], vec![f64::NAN]] {
        let o = FuzzyOptions { alpha_levels: levels, ..base.clone() };
        let e = fuzzy_serial_linear(&model, &s.inputs, &o).unwrap_err().to_string();
        assert!(e.contains("[0, 1]"), "{e}");
    }
    for e_max in [f64::NAN, 0.0, -1.0] {
        let o = FuzzyOptions { e_max, ..base.clone() };
        assert!(fuzzy_serial_linear(&model, &s.inputs, &o).unwrap_err().to_string().contains("e_max"));
    }
    let e = "simplex".parse::<OptimizerKind>().unwrap_err().to_string();
    assert!(e.contains("auto") && e.contains("de-paper") && e.contains("`de`"), "{e}");
    assert_eq!("de-paper".parse::<OptimizerKind>().unwrap(), OptimizerKind::DePaper);
    // A normal input.
    let mut inputs = Inputs::default();
    inputs.add_clearance(
        "",
        2,
        [
            Uncertain::Normal { mean: 0.0, std: 1e-4 },
            Uncertain::Crisp(0.0),
            Uncertain::Crisp(0.0),
            Uncertain::Crisp(0.0),
            Uncertain::Crisp(0.0),
        ],
    );
    let m = LinearModel::new(&s.robot.chain, &inputs, &q);
    let e = fuzzy_serial_linear(&m, &inputs, &base).unwrap_err().to_string();
    assert!(e.contains("fuzzy methods take triangular, trapezoidal, interval or uniform inputs"), "{e}");
    // l > m in a study file.
    let text = std::fs::read_to_string(example("fuzzy-3r.toml")).unwrap().replace("[0, 0.05, 0.1]", "[0.2, 0.05, 0.1]");
    let path = example("inline.toml");
    let e = Study::from_spec(kinrel::study::parse_spec(&text, &path).unwrap(), &path).unwrap_err().to_string();
    assert!(e.contains("l ≤ m ≤ r"), "{e}");
    // A model returning NaN.
    let numbers = vec![kinrel::uncertainty::fuzzy::FuzzyNumber::interval(0.0, 1.0, "x").unwrap()];
    let nan = |_: &[f64]| f64::NAN;
    assert!(fuzzy_general(&nan, &numbers, &[true], &base).unwrap_err().to_string().contains("NaN"));
    assert!(fuzzy_general(&nan, &numbers, &[true, false], &base).is_err());
}
