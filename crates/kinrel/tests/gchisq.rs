//! The generalized chi-square survival function and `P(‖y‖ > t)` against closed forms, series and
//! Monte Carlo.

mod common;

use kinrel::reliability::gchisq::{gchisq_sf, prob_norm_exceeds};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use common::phi;

fn erfc(x: f64) -> f64 {
    libm::erfc(x)
}

/// Central χ²_ν survival function by the recurrence Q_{ν+2}(x) = Q_ν(x) + (x/2)^{ν/2} e^{−x/2}/Γ(ν/2 + 1)
/// from Q_1 = erfc(√(x/2)) and Q_2 = e^{−x/2} (Abramowitz & Stegun 26.4.4–26.4.5).
fn chi2_sf(nu: usize, x: f64) -> f64 {
    let mut q = if nu % 2 == 1 { erfc((x / 2.0).sqrt()) } else { (-x / 2.0).exp() };
    let mut v = if nu % 2 == 1 { 1.0 } else { 2.0 };
    while (v as usize) < nu {
        q += (v / 2.0 * (x / 2.0).ln() - x / 2.0 - libm::lgamma(v / 2.0 + 1.0)).exp();
        v += 2.0;
    }
    q
}

/// Noncentral χ'²_k(λ) survival function as the Poisson mixture Σ_j e^{−λ/2}(λ/2)^j/j! Q_{k+2j}(x)
/// (equivalently the generalized Marcum Q_{k/2}(√λ, √x); Johnson, Kotz & Balakrishnan 1995, Eq. 29.2).
fn ncx2_sf(k: usize, lambda: f64, x: f64) -> f64 {
    let mut sum = 0.0;
    for j in 0..2000 {
        let weight = if lambda == 0.0 {
            if j == 0 { 1.0 } else { 0.0 }
        } else {
            (-lambda / 2.0 + j as f64 * (lambda / 2.0).ln() - libm::lgamma(j as f64 + 1.0)).exp()
        };
        let term = weight * chi2_sf(k + 2 * j, x);
        sum += term;
        if j as f64 > lambda / 2.0 && term < 1e-18 * sum {
            break;
        }
    }
    sum
}

fn rel_close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

#[test]
fn central_chi_square_closed_forms() {
    // Reference: χ²_1 sf = erfc(√(x/2)), χ²_2 sf = e^{−x/2}, χ²_3 sf = erfc(√(x/2)) + √(2x/π) e^{−x/2}.
    // Tolerance: 1e-13 absolute everywhere and 1e-9 relative in the upper tail.
    for &x in &[1e-6, 0.01, 0.3, 1.0, 2.0, 5.0, 10.0, 20.0, 40.0, 60.0] {
        let c1 = erfc((x / 2.0_f64).sqrt());
        let c2 = (-x / 2.0_f64).exp();
        let c3 = c1 + (2.0 * x / std::f64::consts::PI).sqrt() * (-x / 2.0_f64).exp();
        let p1 = gchisq_sf(&[1.0], &[0.0], 0.0, x).unwrap();
        let p2 = gchisq_sf(&[1.0, 1.0], &[0.0, 0.0], 0.0, x).unwrap();
        let p3 = gchisq_sf(&[1.0; 3], &[0.0; 3], 0.0, x).unwrap();
        for (p, c, k) in [(p1, c1, 1), (p2, c2, 2), (p3, c3, 3)] {
            assert!((p - c).abs() < 1e-13, "χ²_{k} at {x}: {p} vs {c}");
            if c < 0.5 {
                assert!(rel_close(p, c, 1e-9), "χ²_{k} at {x}: {p} vs {c} (relative)");
            }
        }
    }
}

#[test]
fn deep_upper_tail_keeps_relative_accuracy() {
    // Reference: χ²_3 closed form; P from 1e-8 to ~1e-15 with relative error ≤ 1e-9.
    for &x in &[40.0, 50.0, 60.0, 70.0] {
        let c = erfc((x / 2.0_f64).sqrt()) + (2.0 * x / std::f64::consts::PI).sqrt() * (-x / 2.0_f64).exp();
        let p = gchisq_sf(&[2.0; 3], &[0.0; 3], 0.0, 2.0 * x).unwrap();
        assert!(rel_close(p, c, 1e-9), "x = {x}: {p:e} vs {c:e}");
    }
}

#[test]
fn noncentral_one_term_is_a_difference_of_normal_tails() {
    // Reference: P((z + a)² > x) = Φ(a − √x) + Φ(−a − √x); weight w scales x. Tolerance 1e-13
    // absolute, 1e-9 relative below 0.5.
    for &(a, x) in &[(0.5_f64, 0.2_f64), (1.0, 1.0), (2.0, 3.0), (3.0, 40.0), (0.1, 30.0), (4.0, 1.0)] {
        let w: f64 = 0.7;
        let c = phi(a - x.sqrt()) + phi(-a - x.sqrt());
        let p = gchisq_sf(&[w], &[a * a], 0.0, w * x).unwrap();
        assert!((p - c).abs() < 1e-13, "a={a} x={x}: {p} vs {c}");
        if c < 0.5 {
            assert!(rel_close(p, c, 1e-9), "a={a} x={x}: {p:e} vs {c:e}");
        }
    }
}

#[test]
fn isotropic_noncentral_against_the_poisson_series() {
    // Reference: y ~ N(μ, σ²I₃): ‖y‖²/σ² ~ χ'²_3(‖μ‖²/σ²), Poisson-mixture (Marcum-Q) series.
    // Tolerance 1e-12 absolute and 1e-8 relative.
    let sigma: f64 = 0.4;
    let cov = DMatrix::from_diagonal_element(3, 3, sigma * sigma);
    for (mean, t) in [([0.3, -0.2, 0.5], 1.0), ([1.0, 0.0, 0.0], 2.5), ([0.0, 0.0, 0.0], 2.0), ([0.5, 0.5, 0.5], 3.5)] {
        let lambda = mean.iter().map(|m: &f64| m * m).sum::<f64>() / (sigma * sigma);
        let c = ncx2_sf(3, lambda, t * t / (sigma * sigma));
        let p = prob_norm_exceeds(&mean, &cov, t).unwrap();
        assert!((p - c).abs() < 1e-12 && rel_close(p, c, 1e-8), "μ={mean:?} t={t}: {p:e} vs {c:e}");
    }
}

#[test]
fn anisotropic_covariance_against_monte_carlo() {
    // Reference: Monte Carlo with 10⁶ samples (ChaCha8, seed 99, Box–Muller normals); tolerance
    // 5 binomial standard errors √(p(1−p)/N).
    let l = DMatrix::from_row_slice(3, 3, &[0.5, 0.0, 0.0, 0.2, 0.3, 0.0, -0.1, 0.15, 0.08]);
    let cov = &l * l.transpose();
    let mean = [0.2, -0.1, 0.3];
    let t = 0.9;
    let p = prob_norm_exceeds(&mean, &cov, t).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let n = 1_000_000;
    let mut hits = 0usize;
    let mut normal = || {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    for _ in 0..n {
        let z = [normal(), normal(), normal()];
        let mut r2 = 0.0;
        for i in 0..3 {
            let yi = mean[i] + (0..3).map(|j| l[(i, j)] * z[j]).sum::<f64>();
            r2 += yi * yi;
        }
        if r2 > t * t {
            hits += 1;
        }
    }
    let mc = hits as f64 / f64::from(n);
    let se = (mc * (1.0 - mc) / f64::from(n)).sqrt();
    assert!((p - mc).abs() < 5.0 * se, "exact {p} vs MC {mc} ± {se}");
    assert!(p > 0.05 && p < 0.95, "the case should be away from the tails: {p}");
}

#[test]
fn singular_and_zero_covariance() {
    // Reference: rank 1: cov = vvᵀ (unit v), mean = m∥ v + m⊥ with m⊥ ⊥ v:
    // ‖y‖² = (m∥ + z)² + ‖m⊥‖², so P = Φ(m∥ − r) + Φ(−m∥ − r), r = √(t² − ‖m⊥‖²). Tolerance 1e-12.
    let v = nalgebra::Vector3::new(1.0, 2.0, 2.0) / 3.0;
    let w = nalgebra::Vector3::new(2.0, -1.0, 0.0) / 5.0_f64.sqrt();
    let (m_par, m_perp) = (0.4, 0.6);
    let mean_v = v * m_par + w * m_perp;
    let cov = DMatrix::from_fn(3, 3, |i, j| v[i] * v[j]);
    let t: f64 = 1.5;
    let r = (t * t - m_perp * m_perp).sqrt();
    let c = phi(m_par - r) + phi(-m_par - r);
    let p = prob_norm_exceeds(mean_v.as_slice(), &cov, t).unwrap();
    assert!((p - c).abs() < 1e-12, "rank 1: {p} vs {c}");
    // Zero covariance: deterministic.
    let zero = DMatrix::zeros(3, 3);
    assert_eq!(prob_norm_exceeds(&[1.0, 1.0, 0.0], &zero, 1.0).unwrap(), 1.0);
    assert_eq!(prob_norm_exceeds(&[0.5, 0.5, 0.0], &zero, 1.0).unwrap(), 0.0);
    // Threshold inside the null-space offset: the norm always exceeds it.
    assert_eq!(prob_norm_exceeds(mean_v.as_slice(), &cov, 0.5).unwrap(), 1.0);
}

#[test]
fn mixed_sign_weights_against_a_one_dimensional_integral() {
    // Reference: Q = z₁² − 0.5 z₂²: P(Q > x) = E[erfc(√((x + 0.5 z₂²)/2))] for x ≥ 0, and
    // P(Q > x) = 1 − E[erfc(√((0.5 z₂² − x)... ))] handled through symmetry below; the expectation is a
    // composite Simpson rule over z₂ ∈ [−12, 12] (40 000 panels, error < 1e-13). Tolerance 1e-11.
    let simpson = |f: &dyn Fn(f64) -> f64| {
        let (a, b, n) = (-12.0, 12.0, 40_000);
        let h = (b - a) / f64::from(n);
        let mut s = f(a) + f(b);
        for i in 1..n {
            s += f(a + f64::from(i) * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    };
    let pdf = |z: f64| (-0.5 * z * z).exp() / (std::f64::consts::TAU).sqrt();
    for &x in &[0.0, 0.3, 1.0, 4.0] {
        let reference = simpson(&|z| pdf(z) * erfc(f64::midpoint(x, 0.5 * z * z).sqrt()));
        let p = gchisq_sf(&[1.0, -0.5], &[0.0, 0.0], 0.0, x).unwrap();
        assert!((p - reference).abs() < 1e-11, "x={x}: {p} vs {reference}");
    }
    // Below zero: P(Q > −x) = 1 − P(0.5 z₂² − z₁² ≥ x) = 1 − E[erfc(√((x + z₁²)/(2·0.5)))].
    for &x in &[0.3, 2.0] {
        let reference = 1.0 - simpson(&|z| pdf(z) * erfc(((x + z * z) / 1.0_f64).sqrt()));
        let p = gchisq_sf(&[1.0, -0.5], &[0.0, 0.0], 0.0, -x).unwrap();
        assert!((p - reference).abs() < 1e-11, "x=−{x}: {p} vs {reference}");
    }
}

#[test]
fn bad_inputs_are_errors() {
    let cov = DMatrix::identity(3, 3);
    assert!(prob_norm_exceeds(&[0.0; 3], &cov, 0.0).is_err());
    assert!(prob_norm_exceeds(&[0.0; 3], &cov, -1.0).is_err());
    assert!(prob_norm_exceeds(&[0.0; 2], &cov, 1.0).is_err());
    let mut not_psd = DMatrix::identity(3, 3);
    not_psd[(2, 2)] = -0.5;
    assert!(prob_norm_exceeds(&[0.0; 3], &not_psd, 1.0).is_err());
    let mut asym = DMatrix::identity(3, 3);
    asym[(0, 1)] = 0.3;
    assert!(prob_norm_exceeds(&[0.0; 3], &asym, 1.0).is_err());
    assert!(gchisq_sf(&[1.0], &[-1.0], 0.0, 1.0).is_err());
    assert!(gchisq_sf(&[1.0, 2.0], &[0.0], 0.0, 1.0).is_err());
    assert!(gchisq_sf(&[f64::NAN], &[0.0], 0.0, 1.0).is_err());
}
