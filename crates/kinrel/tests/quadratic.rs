//! Moments of the quadratic surrogate `Z = c + gᵀy + ½yᵀHy` against exact enumeration, the
//! Gaussian closed forms and Monte Carlo.

#![allow(clippy::cast_possible_wrap, clippy::needless_range_loop)] // small powers and index loops

use kinrel::reliability::quadratic::{paper_moments, quadratic_moments};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A discrete distribution shifted to mean zero: (points, probabilities).
fn centred(points: &[f64], probs: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mean: f64 = points.iter().zip(probs).map(|(x, p)| x * p).sum();
    (points.iter().map(|x| x - mean).collect(), probs.to_vec())
}

fn moments_of(points: &[f64], probs: &[f64]) -> [f64; 9] {
    let mut m = [0.0; 9];
    for (x, p) in points.iter().zip(probs) {
        for (k, mk) in m.iter_mut().enumerate() {
            *mk += p * x.powi(k as i32);
        }
    }
    m[1] = 0.0; // exactly central (rounding of the shift is ~1e-17)
    m
}

fn z_of(c: f64, g: &[f64], h: &DMatrix<f64>, y: &[f64]) -> f64 {
    let n = g.len();
    let mut z = c;
    for i in 0..n {
        z += g[i] * y[i];
        for j in 0..n {
            z += 0.5 * h[(i, j)] * y[i] * y[j];
        }
    }
    z
}

fn random_problem(n: usize, seed: u64) -> (f64, Vec<f64>, DMatrix<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut r = || 2.0 * rng.random::<f64>() - 1.0;
    let c = r();
    let g: Vec<f64> = (0..n).map(|_| r()).collect();
    let mut h = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in i..n {
            let v = r();
            h[(i, j)] = v;
            h[(j, i)] = v;
        }
    }
    (c, g, h)
}

/// Central moments of Z by enumerating every combination of the discrete inputs.
fn brute_force(c: f64, g: &[f64], h: &DMatrix<f64>, dists: &[(Vec<f64>, Vec<f64>)]) -> [f64; 5] {
    let n = dists.len();
    let mut outcomes = vec![(1.0, Vec::<f64>::new())];
    for (pts, ps) in dists {
        let mut next = Vec::new();
        for (w, y) in &outcomes {
            for (x, p) in pts.iter().zip(ps) {
                let mut y2 = y.clone();
                y2.push(*x);
                next.push((w * p, y2));
            }
        }
        outcomes = next;
    }
    assert_eq!(outcomes[0].1.len(), n);
    let mean: f64 = outcomes.iter().map(|(w, y)| w * z_of(c, g, h, y)).sum();
    let mut m = [0.0; 5];
    m[0] = mean;
    for (w, y) in &outcomes {
        let d = z_of(c, g, h, y) - mean;
        m[2] += w * d * d;
        m[3] += w * d * d * d;
        m[4] += w * d * d * d * d;
    }
    m
}

fn discrete_inputs(n: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    // Skewed two- and three-point laws with different scales.
    let shapes: [(&[f64], &[f64]); 4] = [
        (&[-1.0, 2.5], &[0.7, 0.3]),
        (&[-0.4, 0.1, 1.3], &[0.2, 0.5, 0.3]),
        (&[0.0, 3.0], &[0.9, 0.1]),
        (&[-2.0, 0.5, 0.7], &[0.1, 0.6, 0.3]),
    ];
    (0..n)
        .map(|i| {
            let (p, q) = shapes[i % 4];
            let s = 1.0 + 0.3 * i as f64;
            let pts: Vec<f64> = p.iter().map(|x| s * x).collect();
            centred(&pts, q)
        })
        .collect()
}

#[test]
fn exact_against_enumeration_of_discrete_inputs() {
    // Reference: exact enumeration of all 2–3^n outcomes; agreement to 1e-12 relative (rounding only).
    // n = 4 and 5 contain every index pattern (4-cycles, disjoint doubled edges, triangles).
    for (n, seed) in [(1, 1), (2, 2), (3, 3), (4, 4), (5, 5), (6, 6)] {
        let (c, g, h) = random_problem(n, seed);
        let dists = discrete_inputs(n);
        let moments: Vec<[f64; 9]> = dists.iter().map(|(x, p)| moments_of(x, p)).collect();
        let q = quadratic_moments(c, &g, &h, &moments).unwrap();
        let b = brute_force(c, &g, &h, &dists);
        let scale = [b[0].abs().max(1.0), 1.0, b[2], b[2].powf(1.5), b[2] * b[2]];
        assert!((q.mean - b[0]).abs() <= 1e-12 * scale[0], "n={n} mean {} vs {}", q.mean, b[0]);
        for r in 2..5 {
            assert!(
                (q.central[r] - b[r]).abs() <= 1e-12 * scale[r],
                "n={n} μ{r}: {} vs enumeration {}",
                q.central[r],
                b[r]
            );
        }
        assert!((q.skewness - b[3] / b[2].powf(1.5)).abs() < 1e-11);
        assert!((q.kurtosis - b[4] / (b[2] * b[2])).abs() < 1e-11);
    }
}

#[test]
fn pure_hessian_with_zero_gradient() {
    // Reference: enumeration; the paper's Eqs. 16–17 give ν3 = ν4 = 0 here, the exact moments do not.
    let n = 4;
    let (c, _, h) = random_problem(n, 11);
    let g = vec![0.0; n];
    let dists = discrete_inputs(n);
    let moments: Vec<[f64; 9]> = dists.iter().map(|(x, p)| moments_of(x, p)).collect();
    let q = quadratic_moments(c, &g, &h, &moments).unwrap();
    let b = brute_force(c, &g, &h, &dists);
    for r in 2..5 {
        assert!((q.central[r] - b[r]).abs() <= 1e-12 * b[2].powf(r as f64 / 2.0), "μ{r}");
    }
    assert!(q.central[3].abs() > 1e-3 && q.central[4] > 1e-3);
    // Eq. 17 as printed is zero here: the paper variant refuses it rather than divide by it.
    assert!(paper_moments(c, &g, &h, &moments).is_err());
}

fn gaussian_moments(s: f64) -> [f64; 9] {
    let s2 = s * s;
    [1.0, 0.0, s2, 0.0, 3.0 * s2 * s2, 0.0, 15.0 * s2.powi(3), 0.0, 105.0 * s2.powi(4)]
}

#[test]
fn gaussian_inputs_match_the_cumulant_closed_form() {
    // Reference: for y ~ N(0, Σ), κ_r = ½(r−1)! tr((HΣ)^r) + (r!/2) gᵀΣ(HΣ)^{r−2}g (r ≥ 2),
    // μ3 = κ3, μ4 = κ4 + 3κ2²; tolerance 1e-11 relative (rounding).
    let n = 12;
    let (c, g, h) = random_problem(n, 21);
    let sig: Vec<f64> = (0..n).map(|i| 0.2 + 0.1 * i as f64).collect();
    let moments: Vec<[f64; 9]> = sig.iter().map(|&s| gaussian_moments(s)).collect();
    let q = quadratic_moments(c, &g, &h, &moments).unwrap();
    let sigma = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(n, sig.iter().map(|s| s * s)));
    let gv = nalgebra::DVector::from_column_slice(&g);
    let hs = &h * &sigma;
    let hs2 = &hs * &hs;
    let kappa1 = c + 0.5 * hs.trace();
    let kappa2 = 0.5 * hs2.trace() + (gv.transpose() * &sigma * &gv)[0];
    let kappa3 = 0.5 * 2.0 * (&hs2 * &hs).trace() + 3.0 * (gv.transpose() * &sigma * &hs * &gv)[0];
    let kappa4 = 0.5 * 6.0 * (&hs2 * &hs2).trace() + 12.0 * (gv.transpose() * &sigma * &hs2 * &gv)[0];
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-11 * b.abs().max(1.0);
    assert!(close(q.mean, kappa1), "{} vs {}", q.mean, kappa1);
    assert!(close(q.variance, kappa2), "{} vs {}", q.variance, kappa2);
    assert!(close(q.central[3], kappa3), "{} vs {}", q.central[3], kappa3);
    assert!(close(q.central[4], kappa4 + 3.0 * kappa2 * kappa2), "{} vs {}", q.central[4], kappa4);
}

#[test]
fn paper_equations_as_printed() {
    // Reference: the printed Eqs. 14–17 by hand for n = 1 (g = 2, H = 0.6, normal σ = 0.5):
    // ν2 = g²σ² + ¼H²(3σ⁴ − 3σ⁴) + ½H²σ⁴, ν3 = 3g²Hσ⁴, ν4 = 3g⁴σ⁴.
    let (g, hv, s) = (2.0, 0.6, 0.5);
    let h = DMatrix::from_element(1, 1, hv);
    let q = paper_moments(1.0, &[g], &h, &[gaussian_moments(s)]).unwrap();
    let s2 = s * s;
    assert!((q.mean - (1.0 + 0.5 * hv * s2)).abs() < 1e-15);
    assert!((q.variance - (g * g * s2 + 0.5 * hv * hv * s2 * s2)).abs() < 1e-15);
    assert!((q.central[3] - 3.0 * g * g * hv * s2 * s2).abs() < 1e-14);
    assert!((q.central[4] - 3.0 * g.powi(4) * s2 * s2).abs() < 1e-14);
    // Mean and variance (Eqs. 14–15) are exact; the full third moment has the extra H³ term 8·(H/2)³σ⁶.
    let full = quadratic_moments(1.0, &[g], &h, &[gaussian_moments(s)]).unwrap();
    assert!((full.mean - q.mean).abs() < 1e-15 && (full.variance - q.variance).abs() < 1e-14);
    assert!((full.central[3] - (q.central[3] + 8.0 * (hv / 2.0).powi(3) * s2.powi(3))).abs() < 1e-14);
}

#[test]
fn non_normal_inputs_against_monte_carlo() {
    // Reference: Monte Carlo, 10⁶ samples (ChaCha8, seed 5); uniform and centred exponential inputs.
    // Tolerance: 5 standard errors of each sample moment (SE from the sample itself).
    let n = 4;
    let (c, g, h) = random_problem(n, 31);
    // Inputs: U(−a, a) and Exp(1/b) − b alternately.
    let a: f64 = 0.8;
    let b: f64 = 0.5;
    let uniform = {
        let mut m = [0.0; 9];
        for (k, mk) in m.iter_mut().enumerate() {
            *mk = if k % 2 == 0 { a.powi(k as i32) / (k as f64 + 1.0) } else { 0.0 };
        }
        m
    };
    // Central moments of Exp with mean b: E[(X − b)^k] = b^k · !k (subfactorial).
    let subfactorial = [1.0, 0.0, 1.0, 2.0, 9.0, 44.0, 265.0, 1854.0, 14833.0];
    let expo: [f64; 9] = std::array::from_fn(|k| b.powi(k as i32) * subfactorial[k]);
    let moments: Vec<[f64; 9]> = (0..n).map(|i| if i % 2 == 0 { uniform } else { expo }).collect();
    let q = quadratic_moments(c, &g, &h, &moments).unwrap();

    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let ns = 1_000_000;
    let mut zs = Vec::with_capacity(ns);
    let mut y = vec![0.0; n];
    for _ in 0..ns {
        for (i, yi) in y.iter_mut().enumerate() {
            let r: f64 = rng.random();
            *yi = if i % 2 == 0 { a * (2.0 * r - 1.0) } else { -b * (1.0 - r).ln() - b };
        }
        zs.push(z_of(c, &g, &h, &y));
    }
    let nf = ns as f64;
    // Compare raw-about-the-exact-mean moments so that the estimators are plain sample means.
    let mean_mc = zs.iter().sum::<f64>() / nf;
    let se_mean = (q.variance / nf).sqrt();
    assert!((mean_mc - q.mean).abs() < 5.0 * se_mean, "mean {mean_mc} vs {}", q.mean);
    for r in 2..5 {
        let vals: Vec<f64> = zs.iter().map(|z| (z - q.mean).powi(r as i32)).collect();
        let m = vals.iter().sum::<f64>() / nf;
        let var = vals.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / nf;
        let se = (var / nf).sqrt();
        assert!((m - q.central[r]).abs() < 5.0 * se, "μ{r}: MC {m} ± {se} vs exact {}", q.central[r]);
    }
}

#[test]
fn bad_inputs_are_errors() {
    let h = DMatrix::from_element(2, 2, 1.0);
    let m = gaussian_moments(1.0);
    assert!(quadratic_moments(0.0, &[1.0], &h, &[m]).is_err()); // size mismatch
    assert!(quadratic_moments(0.0, &[1.0, f64::NAN], &h, &[m, m]).is_err());
    let mut not_central = m;
    not_central[1] = 0.3;
    assert!(quadratic_moments(0.0, &[1.0, 1.0], &h, &[m, not_central]).is_err());
    // Zero variance: deterministic inputs.
    let zero = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert!(quadratic_moments(0.0, &[1.0, 1.0], &h, &[zero, zero]).is_err());
}

#[test]
fn twelve_inputs_off_diagonal_hessian_variance() {
    // Reference: for a Hessian with zero diagonal and zero gradient, Var Z = Σ_{i<j} H_ij² σ_i²σ_j²;
    // tolerance 1e-13 relative.
    let n = 12;
    let (_, _, mut h) = random_problem(n, 41);
    for i in 0..n {
        h[(i, i)] = 0.0;
    }
    let moments: Vec<[f64; 9]> = (0..n).map(|_| gaussian_moments(0.5)).collect();
    let q = quadratic_moments(0.0, &vec![0.0; n], &h, &moments).unwrap();
    let mut var = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            var += h[(i, j)].powi(2) * 0.0625;
        }
    }
    assert!((q.variance - var).abs() < 1e-13 * var);
}
