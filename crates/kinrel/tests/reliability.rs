//! The reliability methods at a pose, end to end from study files: exact Gaussian cases (the
//! linear model with normal joint errors), the SOFM paper's arm at point A against Monte Carlo,
//! and reproducibility of the random methods.

mod common;

use kinrel::analysis::reliability::{Method, PoseReliability, Settings, analyze};
use kinrel::analysis::report::MethodResult;
use kinrel::analysis::scenario::Target;
use kinrel::propagation::ModelKind;
use kinrel::reliability::context::RunContext;
use kinrel::study::Study;

use common::{data, example, one_r, phi};

fn result<'a>(r: &'a PoseReliability, method: &str) -> &'a MethodResult {
    r.results.iter().find(|m| m.method == method).unwrap_or_else(|| panic!("no {method} result"))
}

fn settings(model: Option<ModelKind>, samples: u64, seed: u64) -> Settings {
    let mut s = Settings { model, ..Settings::default() };
    s.mcs.samples = samples;
    s.mcs.seed = seed;
    s.form.seed = seed;
    s.fuzzy.seed = seed;
    s
}

/// Three binomial standard errors of a Monte Carlo estimate of `p` from `n` samples.
fn three_se(p: f64, n: u64) -> f64 {
    3.0 * (p * (1.0 - p) / n as f64).sqrt()
}

/// The SOFM paper's θ̄ (point A), degrees.
const THETA_A: [f64; 6] = [15.94, -87.43, -2.62, 0.0, 90.06, 61.68];

// Reference: closed form. The 1R arm (a = 0.5 m) with δθ ~ N(μ, σ²) under the linear model has
// δt = a δθ along one direction, so ε = a|δθ| and P(ε > e) = Φ(−(e/a − μ)/σ) + Φ(−(e/a + μ)/σ).
// FOSM (Gaussian δp, generalized chi-square) is exact here: tolerance 1e-8. The failure set is
// the union of two half-spaces of u, so FORM's two design points are exact: β of the most likely
// one is (e/a − μ)/σ and pf_series is the exact Pf: with the convergence tolerance set to 1e-11
// (the default 1e-6 leaves β off by ~1e-7), β to 1e-9 and pf_series to 1e-8.
// MCS (2e5 samples): within 3 binomial standard errors.
#[test]
fn one_dimensional_linear_normal_case_is_exact() {
    let (a, sigma, e) = (0.5, 0.01, 0.01);
    // the study file and the builders give the same scenario
    let file = Study::load(&data("rel-1r.toml")).unwrap();
    assert_eq!(file.scenario.inputs(), one_r(0.004, sigma, e).inputs());
    assert_eq!(file.scenario.chain().joints, one_r(0.004, sigma, e).chain().joints);
    for mu in [0.004, 0.0] {
        let scenario = one_r(mu, sigma, e);
        let exact = phi(-(e / a - mu) / sigma) + phi(-(e / a + mu) / sigma);
        let mut s = settings(Some(ModelKind::Linear), 200_000, 11);
        s.form.tolerance = 1e-11;
        let r = analyze(
            &scenario,
            &Target::Configuration(vec![0.3]),
            &[Method::Mcs, Method::Fosm, Method::Form],
            &s,
            &RunContext::new(),
        )
        .unwrap();
        let fosm = result(&r, "fosm").pf.unwrap();
        assert!((fosm - exact).abs() < 1e-8, "μ = {mu}: fosm {fosm} vs exact {exact}");
        let form = result(&r, "form");
        let beta = form.beta.unwrap();
        assert!((beta - (e / a - mu) / sigma).abs() < 1e-9, "μ = {mu}: β = {beta}");
        let pf_series = form.pf_series.unwrap();
        assert!((pf_series - exact).abs() < 1e-8, "μ = {mu}: pf_series {pf_series} vs exact {exact}");
        let dps = form.design_points.as_ref().unwrap();
        assert_eq!(dps.len(), 2, "μ = {mu}: {dps:?}");
        assert!(dps.iter().all(|d| (d.importance[0].value - 1.0).abs() < 1e-12));
        let mcs = result(&r, "mcs");
        let pf = mcs.pf.unwrap();
        assert_eq!(mcs.samples, Some(200_000));
        assert!((pf - exact).abs() < three_se(exact, 200_000), "μ = {mu}: mcs {pf} vs exact {exact}");
    }
}

// Reference: closed form. The PPP robot's axes are z, y, x (checked below by forward
// kinematics), so with equal normal joint errors δt ~ N(0, σ² I₃) exactly and
// ‖δt‖²/σ² ~ χ²₃: P(ε > e) = 2Φ(−t) + √(2/π) t e^{−t²/2}, t = e/σ = 2.5. FOSM: 1e-8; MCS (2e5
// samples): 3 binomial standard errors.
#[test]
fn three_dimensional_isotropic_case_is_chi_square() {
    let study = Study::load(&data("rel-cartesian.toml")).unwrap();
    let chain = study.scenario.chain();
    let q0 = vec![0.0; 3];
    let p0 = chain.pose(&q0).translation.vector;
    let axes: Vec<_> = (0..3)
        .map(|i| {
            let mut q = q0.clone();
            q[i] = 1.0;
            chain.pose(&q).translation.vector - p0
        })
        .collect();
    for i in 0..3 {
        for j in 0..3 {
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((axes[i].dot(&axes[j]) - want).abs() < 1e-12, "axes {axes:?}");
        }
    }
    let t: f64 = 0.05 / 0.02;
    let exact = 2.0 * phi(-t) + (2.0 / std::f64::consts::PI).sqrt() * t * (-0.5 * t * t).exp();
    let s = settings(Some(ModelKind::Linear), 200_000, 5);
    let r = analyze(&study.scenario, &Target::Configuration(q0), &[Method::Mcs, Method::Fosm], &s, &RunContext::new())
        .unwrap();
    let fosm = result(&r, "fosm").pf.unwrap();
    assert!((fosm - exact).abs() < 1e-8, "fosm {fosm} vs exact {exact}");
    let pf = result(&r, "mcs").pf.unwrap();
    assert!((pf - exact).abs() < three_se(exact, 200_000), "mcs {pf} vs exact {exact}");
}

// Reference: closed forms. A rotation limit in degrees (e = 1°, σ = 0.5°): δr = δθ about z, so
// FOSM's Pf is 2Φ(−e/σ) = 2Φ(−2) (1e-8). Z₂ = e² − δθ² is exactly quadratic in the input, so
// SOFM's surrogate moments are those of e² − σ²χ²₁ (internal units, rad²): mean e² − σ², std
// √2 σ², skewness −√8, kurtosis 15 (relative 1e-9; the Hessian is a difference of a constant
// Jacobian). Its Pf comes from a density fitted to four moments, which does not pin the tail
// down: the max-entropy density's P(W ≤ −3/√2) is 0.030986657562 by an independent fit
// (quasi-Newton and Newton on the dual, trapezoidal grid 5e-4 on [−150, 150], adaptive
// quadrature of the cdf), to 1e-9, 0.0145 below the exact 0.0455; the Johnson density on the
// same moments (`pf_johnson`) is within 0.005 of the exact value (measured 0.002).
#[test]
fn rotation_limit_in_degrees_and_exact_sofm_moments() {
    let study = Study::load(&data("rel-1r-rotation.toml")).unwrap();
    let (e, sigma) = (1f64.to_radians(), 0.5f64.to_radians());
    let exact = 2.0 * phi(-2.0);
    let s = settings(Some(ModelKind::Linear), 1000, 1);
    let q = study.scenario.chain().q_from_file(&[10.0]).unwrap();
    let r = analyze(&study.scenario, &Target::Configuration(q), &[Method::Fosm, Method::Sofm], &s, &RunContext::new())
        .unwrap();
    assert!((r.e_max - e).abs() < 1e-15, "e_max {} rad", r.e_max);
    let fosm = result(&r, "fosm").pf.unwrap();
    assert!((fosm - exact).abs() < 1e-8, "fosm {fosm} vs {exact}");
    let sofm = result(&r, "sofm");
    let m = sofm.moments.unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let s2 = sigma * sigma;
    assert!(rel(m.mean, e * e - s2) < 1e-9, "mean {} vs {}", m.mean, e * e - s2);
    assert!(rel(m.std, std::f64::consts::SQRT_2 * s2) < 1e-9, "std {}", m.std);
    assert!(rel(m.skewness, -8f64.sqrt()) < 1e-9, "skewness {}", m.skewness);
    assert!(rel(m.kurtosis, 15.0) < 1e-9, "kurtosis {}", m.kurtosis);
    let pf = sofm.pf.unwrap();
    assert_eq!(sofm.density.as_deref(), Some("max-entropy"));
    assert!((pf - 0.030_986_657_562).abs() < 1e-9, "sofm {pf} vs the independent max-entropy fit");
    let pf_johnson = sofm.pf_johnson.unwrap();
    assert!((pf_johnson - exact).abs() < 0.005, "sofm's Johnson Pf {pf_johnson} vs {exact}");
}

/// Mean and standard deviation of `Z₂ = e_max² − ε²` over Monte Carlo responses.
fn z2_mean_std(values: &[f64], e_max: f64) -> (f64, f64) {
    let n = values.len() as f64;
    let z: Vec<f64> = values.iter().map(|e| e_max * e_max - e * e).collect();
    let m = z.iter().sum::<f64>() / n;
    let v = z.iter().map(|z| (z - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, v.sqrt())
}

// Reference: Monte Carlo with the exact model, 2e5 samples (standard error of Pf ≤ 8e-4) at point
// A of the SOFM paper's arm for its three joint-error distributions. Measured (seed 2; SOFM by
// its max-entropy density, and by the Johnson density on the same moments):
//   normal:    MCS 0.8373, SOFM 0.8432 (+0.006), Johnson 0.8400 (+0.003), FOSM 0.8388 (+0.002)
//   uniform:   MCS 0.9514, SOFM 0.9437 (−0.008), Johnson 0.9596 (+0.008), FOSM 0.9098 (−0.042)
//   arbitrary: MCS 0.8788, SOFM 0.8030 (−0.076), Johnson 0.8731 (−0.006), FOSM 0.9010 (+0.022)
// The arbitrary case's surrogate (skewness −4.3, kurtosis 50.9) has a bimodal max-entropy density
// (0.25 % of the mass at ≈ −12 σ); the shortfall comes from the shape of its main mode: an error
// of the method (four moments and the max-entropy choice), not of the fit, which is checked
// against an independent one in tests/distributions.rs. Tolerances: SOFM 0.02 (normal, uniform) and 0.1 (arbitrary), its
// Johnson Pf 0.02 for all three; FOSM 0.01 for normal inputs (δp nearly Gaussian)
// and 0.05 for the uniform and four-moment inputs (δp is not Gaussian there: a model error of
// FOSM, not sampling noise). FORM's single design point gives Φ(−β) ≤ 0.5 while Pf ≈ 0.85, so
// only its structure is checked: two design points (±u along the dominant direction of the
// zero-mean error), β > 0, importance factors summing to 1 (1e-9). SOFM's surrogate moments of
// Z₂ = e_max² − ε² against the sample moments of the true Z₂: mean within 1 % and std within 2 %
// (measured: at most 0.2 % and 0.7 %; the sample mean's standard error is about 0.3 %).
#[test]
fn sofm_fosm_form_against_mcs_at_point_a() {
    for (file, e_max, fosm_tol, sofm_tol) in [
        ("sofm-6dof-normal.toml", 2.80, 0.01, 0.02),
        ("sofm-6dof-uniform.toml", 1.30, 0.05, 0.02),
        ("sofm-6dof-arbitrary.toml", 2.30, 0.05, 0.1),
    ] {
        let study = Study::load(&example(file)).unwrap();
        let q = study.scenario.chain().q_from_file(&THETA_A).unwrap();
        let mut s = settings(None, 200_000, 2);
        s.mcs.keep_samples = true;
        let methods = [Method::Mcs, Method::Fosm, Method::Form, Method::Sofm];
        let r = analyze(&study.scenario, &Target::Configuration(q), &methods, &s, &RunContext::new()).unwrap();
        assert!((r.e_max - e_max).abs() < 1e-12);
        let mcs = result(&r, "mcs").pf.unwrap();
        let fosm = result(&r, "fosm").pf.unwrap();
        let sofm = result(&r, "sofm");
        let sofm_pf = sofm.pf.unwrap();
        assert!(mcs > 0.5 && mcs < 0.99, "{file}: mcs {mcs}");
        assert_eq!(sofm.density.as_deref(), Some("max-entropy"), "{file}");
        assert!((sofm_pf - mcs).abs() < sofm_tol, "{file}: sofm {sofm_pf} vs mcs {mcs}");
        let johnson = sofm.pf_johnson.unwrap();
        assert!((johnson - mcs).abs() < 0.02, "{file}: sofm's Johnson Pf {johnson} vs mcs {mcs}");
        assert!((fosm - mcs).abs() < fosm_tol, "{file}: fosm {fosm} vs mcs {mcs}");

        let form = result(&r, "form");
        let dps = form.design_points.as_ref().unwrap();
        assert_eq!(dps.len(), 2, "{file}: {dps:?}");
        for d in dps {
            assert!(d.beta > 0.0 && d.pf <= 0.5, "{file}: β = {}", d.beta);
            let sum: f64 = d.importance.iter().map(|i| i.value).sum();
            assert!((sum - 1.0).abs() < 1e-9, "{file}: importance sums to {sum}");
        }

        let (zm, zs) = z2_mean_std(r.samples.as_ref().unwrap(), e_max);
        let m = sofm.moments.unwrap();
        assert!((m.mean - zm).abs() < 0.01 * zm.abs(), "{file}: SOFM mean {} vs MCS {zm}", m.mean);
        assert!((m.std - zs).abs() < 0.02 * zs, "{file}: SOFM std {} vs MCS {zs}", m.std);
    }
}

// Reference: the MCS design (one random stream per chunk of samples): the same seed gives the
// same counts, bit for bit, with 1 and 2 threads; another seed gives other counts.
#[test]
fn mcs_is_identical_with_one_and_two_threads() {
    let study = Study::load(&example("sofm-6dof-normal.toml")).unwrap();
    let q = study.scenario.chain().q_from_file(&THETA_A).unwrap();
    let at = Target::Configuration(q);
    let run = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let r = analyze(&study.scenario, &at, &[Method::Mcs], &settings(None, 300_000, seed), &RunContext::new())
                .unwrap();
            let m = r.results[0].clone();
            (m.pf.unwrap().to_bits(), m.failures, m.pf_ci95.map(|c| c.map(f64::to_bits)))
        })
    };
    let one = run(1, 9);
    assert_eq!(one, run(2, 9));
    assert_ne!(one.1, run(2, 10).1);
}

// Reference: the fuzzy method's seeded optimiser: de-paper on the fuzzy paper's 3R arm at
// p = [0.2, 0, 0] m gives the same membership function (bits) on every run and with 1 or 2
// threads.
#[test]
fn fuzzy_de_paper_is_reproducible() {
    let study = Study::load(&example("fuzzy-3r.toml")).unwrap();
    let at = Target::Position(nalgebra::Vector3::new(0.2, 0.0, 0.0));
    let mut s = settings(None, 1000, 4);
    s.fuzzy.optimizer = "de-paper".parse().unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let r = analyze(&study.scenario, &at, &[Method::Fuzzy], &s, &RunContext::new()).unwrap();
            let m = r.results[0].clone();
            assert_eq!(m.optimizer.as_deref(), Some("de-paper"));
            let bits: Vec<[u64; 3]> = m.membership.unwrap().iter().map(|row| row.map(f64::to_bits)).collect::<Vec<_>>();
            (bits, m.alpha_f.unwrap().to_bits(), m.e_alpha0.unwrap().to_bits())
        })
    };
    let first = run(1);
    assert!(!first.0.is_empty());
    assert_eq!(first, run(1));
    assert_eq!(first, run(2));
}
