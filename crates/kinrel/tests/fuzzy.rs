//! The fuzzy method against independent references: dense brute-force grids over α-cut boxes
//! (for fixed clearance angles the error is convex in the magnitudes, so its maximum over them
//! sits at a vertex), hand-made membership functions, and the paper's 3R and CPM cases.
#![allow(clippy::too_many_lines, clippy::cast_precision_loss)]

mod common;

use kinrel::analysis::pose::configuration_for;
use kinrel::optimize::Goal;
use kinrel::optimize::de::{DeSettings, differential_evolution};
use kinrel::optimize::local::{CompassSettings, compass_search};
use kinrel::propagation::inputs::Inputs;
use kinrel::propagation::linear::LinearModel;
use kinrel::propagation::parallel::{Combine, Readings};
use kinrel::propagation::{ErrorKind, ModelKind, PoseErrorModel, papers};
use kinrel::reliability::fuzzy::certified::{CertifiedSettings, LimbsMinSet, SupportSet};
use kinrel::reliability::fuzzy::{
    FuzzyOptions, OptimizerKind, alpha_box, alpha_f_crossing, alpha_f_linear, fuzzy_general, fuzzy_inputs,
    fuzzy_parallel, fuzzy_serial_linear,
};
use kinrel::study::Study;
use kinrel::uncertainty::Uncertain;
use kinrel::uncertainty::fuzzy::CutReading;
use nalgebra::Vector3;

use common::{example, load_example};

/// The 3R study, its IK configuration at [0.2, 0, 0] m.
fn three_r() -> (Study, Vec<f64>) {
    let s = load_example("fuzzy-3r.toml");
    let (q, res) =
        configuration_for(s.scenario.chain(), &s.scenario.robot().home, &Vector3::new(0.2, 0.0, 0.0)).unwrap();
    assert!(res < 1e-9);
    (s, q)
}

/// The paper's triangular clearance on the given joints (internal units: rad, m).
fn paper_clearance(joints: &[usize]) -> Inputs {
    let d = 1f64.to_radians();
    let mut inputs = Inputs::default();
    for &j in joints {
        inputs.add_clearance_unchecked(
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
    let model = LinearModel::new(chain, inputs, q).unwrap();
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
        check_certified(&paper_clearance(&[j]), &q, s.scenario.chain(), 2001, ErrorKind::Translation);
        check_certified(&paper_clearance(&[j]), &q, s.scenario.chain(), 2001, ErrorKind::Rotation);
    }
}

#[test]
fn certified_maximum_equals_brute_force_on_two_joints() {
    // Joints 2 and 3 of the 3R (10 parameters): 256 vertices × 121² γ pairs.
    let (s, q) = three_r();
    check_certified(&paper_clearance(&[1, 2]), &q, s.scenario.chain(), 121, ErrorKind::Translation);
}

#[test]
fn de_paper_falls_short_of_the_certified_maximum_on_the_3r() {
    // The 3R at [0.2, 0, 0] m with the study's 15 fuzzy clearances. Reference: the certified
    // maximum, cross-checked against the robust search (1e-9 relative). CONVENTIONS: the paper's
    // DE settings find a maximum 20–50 % too low; here 10–30 % for every seed, which turns
    // α_f_linear > 0 into 0.
    let (s, q) = three_r();
    let model = LinearModel::new(s.scenario.chain(), s.scenario.inputs(), &q).unwrap();
    let opts = FuzzyOptions::new(1e-3, ErrorKind::Translation);
    let cert = fuzzy_serial_linear(&model, s.scenario.inputs(), &opts).unwrap();
    assert_eq!(cert.optimizer, "certified");
    let gap = cert.gap.unwrap();
    assert!(gap >= 0.0 && gap <= 1e-7 * cert.e_alpha0, "{cert:?}");
    assert!(cert.alpha_f_linear > 0.1 && cert.alpha_f > cert.alpha_f_linear, "{cert:?}");
    let robust = fuzzy_serial_linear(
        &model,
        s.scenario.inputs(),
        &FuzzyOptions { optimizer: OptimizerKind::De, ..opts.clone() },
    )
    .unwrap();
    assert!((robust.e_alpha0 - cert.e_alpha0).abs() <= 1e-9 * cert.e_alpha0);
    assert!(robust.e_alpha0 <= cert.upper_bound.unwrap());
    let mut zero = 0;
    for seed in 0..8 {
        let o = FuzzyOptions { optimizer: OptimizerKind::DePaper, seed, ..opts.clone() };
        let r = fuzzy_serial_linear(&model, s.scenario.inputs(), &o).unwrap();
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
    let model = LinearModel::new(s.scenario.chain(), s.scenario.inputs(), &q).unwrap();
    for optimizer in [OptimizerKind::Auto, OptimizerKind::DePaper] {
        for cut in [CutReading::Literal, CutReading::NullCore] {
            let o = FuzzyOptions { optimizer, cut, ..FuzzyOptions::new(1e-3, ErrorKind::Translation) };
            let r = fuzzy_serial_linear(&model, s.scenario.inputs(), &o).unwrap();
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
        fuzzy_serial_linear(&model, s.scenario.inputs(), &o).unwrap(),
        fuzzy_serial_linear(&model, s.scenario.inputs(), &o).unwrap()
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
    let cpm = load_example("fuzzy-cpm.toml");
    let par = cpm.scenario.parallel_manipulator().unwrap();
    let m = par.model(&Vector3::new(0.069, 0.089, 0.089), ModelKind::Linear).unwrap();
    let (numbers, magnitude) = fuzzy_inputs(par.parameters()).unwrap();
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
    let model = LinearModel::new(s.scenario.chain(), s.scenario.inputs(), &q).unwrap();
    let base = FuzzyOptions::new(1e-3, ErrorKind::Translation);
    for levels in [vec![-0.1, 0.5], vec![0.0, 1.5], vec![f64::NAN]] {
        let o = FuzzyOptions { alpha_levels: levels, ..base.clone() };
        let e = fuzzy_serial_linear(&model, s.scenario.inputs(), &o).unwrap_err().to_string();
        assert!(e.contains("[0, 1]"), "{e}");
    }
    for e_max in [f64::NAN, 0.0, -1.0] {
        let o = FuzzyOptions { e_max, ..base.clone() };
        assert!(fuzzy_serial_linear(&model, s.scenario.inputs(), &o).unwrap_err().to_string().contains("e_max"));
    }
    let e = "simplex".parse::<OptimizerKind>().unwrap_err().to_string();
    assert!(e.contains("auto") && e.contains("de-paper") && e.contains("`de`"), "{e}");
    assert_eq!("de-paper".parse::<OptimizerKind>().unwrap(), OptimizerKind::DePaper);
    // A normal input.
    let mut inputs = Inputs::default();
    inputs.add_clearance_unchecked(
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
    let m = LinearModel::new(s.scenario.chain(), &inputs, &q).unwrap();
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

/// The CPM's linear model at the paper's reference pose.
fn cpm_model() -> (Study, kinrel::propagation::parallel::ParallelModel) {
    let cpm = load_example("fuzzy-cpm.toml");
    let m = cpm
        .scenario
        .parallel_manipulator()
        .unwrap()
        .model(&Vector3::new(0.069, 0.089, 0.089), ModelKind::Linear)
        .unwrap();
    (cpm, m)
}

#[test]
fn cpm_certified_membership_keeps_the_previous_search_values() {
    // Reference: the membership the robust search (seeded DE restarts + compass polish over all
    // 15 inputs; `kinrel analyze examples/fuzzy-cpm.toml --position 0.069,0.089,0.089 --method
    // fuzzy --json`, before the certified route) found at the reference pose, [α, e_left,
    // e_right] in m. Every e_right must be at least that value (1e-12 relative: rounding of the
    // evaluation order) and every e_left at most it (+1e-12 of the level's e_right: the old
    // minima were zeros to the polish's resolution, now exact zeros). With null-core cuts the
    // old search fell short at α = 0.7 (1.6614e-4) and 0.9 (4.4763e-5): the certified maxima
    // are 1.66989e-4 and 4.48615e-5.
    let literal = [
        [0.0, 0.0, 0.000_798_637_232_195_304_3],
        [0.1, 8.541_905_772_682_916e-16, 0.000_753_521_048_981_586_3],
        [0.2, 8.541_905_772_682_916e-16, 0.000_707_920_964_523_460_7],
        [0.3, 8.541_905_772_682_916e-16, 0.000_650_053_054_676_943_9],
        [0.4, 8.541_905_772_682_916e-16, 0.000_578_163_504_223_832],
        [0.5, 8.541_905_772_682_916e-16, 0.000_496_967_509_797_751_2],
        [0.6, 8.541_905_772_682_916e-16, 0.000_408_822_394_153_119_25],
        [0.7, 8.541_905_772_682_916e-16, 0.000_315_900_354_561_740_3],
        [0.8, 8.541_949_262_943_445e-16, 0.000_230_048_870_621_812_74],
        [0.9, 7.382_230_553_651_804e-6, 0.000_137_617_616_224_015_64],
        [1.0, 5.363_016_293_397_518_3e-5, 5.363_016_293_397_518_3e-5],
    ];
    let null_core = [
        [0.0, 0.0, 0.000_798_637_232_195_304_3],
        [0.1, 0.0, 0.000_718_773_508_975_773_9],
        [0.2, 0.0, 0.000_638_533_105_920_491_2],
        [0.3, 0.0, 0.000_548_685_686_067_854_4],
        [0.4, 0.0, 0.000_450_295_552_597_159_1],
        [0.5, 0.0, 0.000_350_382_512_476_576_74],
        [0.6, 0.0, 0.000_254_076_665_043_839_6],
        [0.7, 0.0, 0.000_166_139_822_182_045_82],
        [0.8, 0.0, 0.000_101_207_987_413_469_82],
        [0.9, 0.0, 4.476_267_458_075_505_5e-5],
        [1.0, 0.0, 0.0],
    ];
    let (cpm, m) = cpm_model();
    let params = cpm.scenario.parallel_manipulator().unwrap().parameters();
    // (cut, old membership, old α_f, old α_f_linear)
    let cases = [
        (CutReading::Literal, literal, 0.777_648_206_225_422_2, 0.686_966_760_474_218_3),
        (CutReading::NullCore, null_core, 0.604_411_043_625_755_3, 0.686_966_760_474_218_3),
    ];
    for (cut, old, alpha_f, alpha_f_linear) in cases {
        let opts = FuzzyOptions { cut, ..FuzzyOptions::new(2.5e-4, ErrorKind::Translation) };
        let r = fuzzy_parallel(&m, params, &opts).unwrap();
        assert_eq!(r.optimizer, "certified", "{cut}");
        for (new, old) in r.membership.iter().zip(&old) {
            assert_eq!(new[0], old[0]);
            assert!(new[2] >= old[2] * (1.0 - 1e-12), "{cut} α {}: e_right {} < {}", old[0], new[2], old[2]);
            assert!(new[1] <= old[1] + 1e-12 * new[2], "{cut} α {}: e_left {} > {}", old[0], new[1], old[1]);
            assert!(new[1] <= new[2]);
        }
        // Exact zeros of the minimum where the α-cut contains one.
        let zeros = r.membership.iter().filter(|l| l[1] == 0.0).count();
        assert!(zeros >= 9, "{cut}: {:?}", r.membership);
        let ub = r.upper_bound.unwrap();
        assert!(ub >= r.e_alpha0 && r.gap.unwrap() <= 1e-9 * r.e_alpha0, "{r:?}");
        assert!((r.alpha_f_linear - alpha_f_linear).abs() <= 1e-12, "{r:?}");
        // α_f to the crossing's 1e-6 bracket: the old bisection's maxima fell short near the
        // literal crossing (0.7776482), the certified decisions give 0.7776515.
        assert!(r.alpha_f >= alpha_f - 1e-6 && r.alpha_f <= alpha_f + 1e-5, "{cut}: α_f {} vs {alpha_f}", r.alpha_f);
        // Same seed, same bits.
        assert_eq!(fuzzy_parallel(&m, params, &opts).unwrap(), r);
    }
}

#[test]
fn cpm_certified_bound_holds_against_a_grid_and_the_robust_search() {
    // Reference 1: every vertex of the 9 clearance magnitudes × 6 values of each of the 3 γ,
    // with each actuator error at the better end of its range (|m_k + q_k| is largest at an
    // end), at α = 0 and 0.5: the bound must lie above every grid value. Reference 2: the robust
    // search over all 15 inputs (`fuzzy_general`): the bound must lie above it and, converged,
    // within 1e-9 relative of the realised maximum, which equals that search's to 1e-9.
    let (cpm, m) = cpm_model();
    let par = cpm.scenario.parallel_manipulator().unwrap();
    let split = m.actuator_split().unwrap();
    let (numbers, magnitude) = fuzzy_inputs(par.parameters()).unwrap();
    let f = |x: &[f64]| ErrorKind::Translation.of(&m.pose_error(x));
    for alpha in [0.0, 0.5] {
        let (lo, hi) = alpha_box(&numbers, &magnitude, alpha, CutReading::Literal).unwrap();
        let (clo, chi): (Vec<f64>, Vec<f64>) = split.kept.iter().map(|&i| (lo[i], hi[i])).unzip();
        let q = split.actuators.map(|s| match s {
            kinrel::propagation::inputs::Slot::Param(i) => (lo[i], hi[i]),
            kinrel::propagation::inputs::Slot::Const(v) => (v, v),
        });
        let h = |c: &[f64]| {
            let mc = split.clearance_min(c);
            (0..3).map(|k| (mc[k] + q[k].0).powi(2).max((mc[k] + q[k].1).powi(2))).sum::<f64>().sqrt()
        };
        let set = LimbsMinSet::from_split(&split, q, &clo, &chi).unwrap().unwrap();
        let c = set.maximum_norm(0.0, &h, &CertifiedSettings { rel_tol: 1e-9, ..CertifiedSettings::default() });
        assert!(c.converged, "{c:?}");
        assert!((h(&c.x) - c.value).abs() == 0.0 && c.upper_bound >= c.value);
        assert!(c.upper_bound - c.value <= 1e-9 * c.value + 1e-12, "{c:?}");
        let angle: Vec<usize> = (0..clo.len()).filter(|&k| !magnitude[split.kept[k]]).collect();
        let mags: Vec<usize> = (0..clo.len()).filter(|&k| magnitude[split.kept[k]]).collect();
        let n = 6usize;
        let mut x = clo.clone();
        let mut grid = 0.0f64;
        for v in 0..(1usize << mags.len()) {
            for (b, &k) in mags.iter().enumerate() {
                x[k] = if v >> b & 1 == 1 { chi[k] } else { clo[k] };
            }
            for g in 0..n.pow(3) {
                let mut r = g;
                for &k in &angle {
                    x[k] = clo[k] + (chi[k] - clo[k]) * (r % n) as f64 / n as f64;
                    r /= n;
                }
                grid = grid.max(h(&x));
            }
        }
        assert!(grid <= c.upper_bound, "α {alpha}: grid {grid} above the bound {}", c.upper_bound);
        // The robust search over the α-cut's box of all 15 inputs.
        let r = kinrel::optimize::global::robust_search(
            &f,
            &lo,
            &hi,
            Goal::Maximize,
            &[],
            &kinrel::optimize::global::RobustSettings::default(),
            0,
        )
        .unwrap();
        assert!(r.optimum.value <= c.upper_bound, "α {alpha}: robust {} above {}", r.optimum.value, c.upper_bound);
        assert!(
            (r.optimum.value - c.value).abs() <= 1e-9 * c.value,
            "α {alpha}: robust {} vs {}",
            r.optimum.value,
            c.value
        );
    }
}

#[test]
fn cpm_readings_without_the_split_fall_back_to_the_robust_search() {
    // The absolute-minimum reading has no closed-form actuator errors: `fuzzy_parallel` must
    // equal `fuzzy_general` on the same function bit for bit (same search, same seed), with
    // no bound; `de-paper` likewise.
    let readings = Readings { combine: Combine::AbsMin, ..papers::CPM_READINGS };
    let (_, par) = papers::cpm(readings).unwrap();
    let par = &par;
    let m = par.model(&Vector3::new(0.069, 0.089, 0.089), ModelKind::Linear).unwrap();
    let (numbers, magnitude) = fuzzy_inputs(par.parameters()).unwrap();
    let f = |x: &[f64]| ErrorKind::Translation.of(&m.pose_error(x));
    let opts = FuzzyOptions { alpha_levels: vec![0.0], ..FuzzyOptions::new(2.5e-4, ErrorKind::Translation) };
    let a = fuzzy_parallel(&m, par.parameters(), &opts).unwrap();
    assert_eq!(a, fuzzy_general(&f, &numbers, &magnitude, &opts).unwrap());
    assert!(a.upper_bound.is_none() && a.optimizer == "de");
    let paper = FuzzyOptions { optimizer: OptimizerKind::DePaper, ..opts };
    assert_eq!(
        fuzzy_parallel(&m, par.parameters(), &paper).unwrap(),
        fuzzy_general(&f, &numbers, &magnitude, &paper).unwrap()
    );
}

#[test]
fn cpm_certified_bounds_hold_across_the_workspace() {
    // Reference: the robust search over all 15 inputs (seeded DE restarts + polish) at α = 0, at
    // 16 platform positions of the xy plane z = 0.089 m. Where the bound closes (`certified`)
    // the search must lie below it and the certified e_α0 within 1e-9 of the search or above;
    // where it does not (a tie between limbs at the maximiser), the bound must still hold and
    // the value come from the search. At least half of the poses must certify.
    let cpm = load_example("fuzzy-cpm.toml");
    let par = cpm.scenario.parallel_manipulator().unwrap();
    let (numbers, magnitude) = fuzzy_inputs(par.parameters()).unwrap();
    let (lo, hi) = alpha_box(&numbers, &magnitude, 0.0, CutReading::Literal).unwrap();
    let opts =
        FuzzyOptions { alpha_levels: vec![], left_branch: false, ..FuzzyOptions::new(2.5e-4, ErrorKind::Translation) };
    let mut certified = 0;
    let mut poses = 0;
    for ix in 0..4u32 {
        for iy in 0..4u32 {
            let p = Vector3::new(0.01 + 0.04 * f64::from(ix), 0.01 + 0.04 * f64::from(iy), 0.089);
            let Ok(m) = par.model(&p, ModelKind::Linear) else { continue };
            poses += 1;
            let f = |x: &[f64]| ErrorKind::Translation.of(&m.pose_error(x));
            let r = fuzzy_parallel(&m, par.parameters(), &opts).unwrap();
            let s = kinrel::optimize::global::robust_search(
                &f,
                &lo,
                &hi,
                Goal::Maximize,
                &[],
                &kinrel::optimize::global::RobustSettings::default(),
                u64::from(ix * 4 + iy),
            )
            .unwrap()
            .optimum
            .value;
            let ub = r.upper_bound.unwrap();
            assert!(s <= ub * (1.0 + 1e-12), "{p:?}: search {s} above the bound {ub}");
            assert!((f(&r.argmax) - r.e_alpha0).abs() == 0.0);
            if r.optimizer == "certified" {
                certified += 1;
                assert!(r.gap.unwrap() <= 1e-9 * r.e_alpha0, "{p:?}: {r:?}");
                assert!(r.e_alpha0 >= s * (1.0 - 1e-9), "{p:?}: certified {} below the search {s}", r.e_alpha0);
            }
        }
    }
    assert!(poses >= 12 && 2 * certified >= poses, "{certified} of {poses} certified");
}
