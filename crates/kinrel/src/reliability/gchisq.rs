//! The generalized chi-square distribution and `P(‖y‖ > t)` for a Gaussian vector, by numerical
//! inversion of the moment generating function; no sampling.
//!
//! `Q = Σ_j w_j χ'²(1, δ_j) + offset` has the cumulant generating function
//! `K(s) = Σ_j [−½ ln(1 − 2w_j s) + δ_j w_j s/(1 − 2w_j s)]` (Imhof 1961, Eq. 2.3). For `x > offset`,
//! `P(Q > x) = (1/2πi) ∫_Γ exp(K(s) − s x) ds/s` over any contour Γ from `c − i∞` to `c + i∞` with
//! `0 < c < 1/(2 w_max)` (the Gil-Pelaez / Imhof inversion with the contour moved off the imaginary
//! axis). We take `c` at the saddlepoint of the integrand, `K'(c) − 1/c = x` (so the integrand has
//! no cancellation and small upper tails keep their relative accuracy, as in Rice 1980,
//! "Distribution of quadratic forms in normal random variables — evaluation by numerical
//! integration", SIAM J. Sci. Stat. Comput. 1(4)), and bend Γ into the parabola
//! `s(v) = c + a v² + i v`, which crosses the real axis only at `c` (so it passes no branch point)
//! and along which `|exp(−s x)|` decays like `exp(−a x v²)`: the integral
//! `P = (1/π) ∫₀^∞ Im[exp(K(s) − s x) s'(v)/s] dv` then needs no oscillatory-tail truncation. The
//! integral is taken by adaptive Gauss–Kronrod (7–15) quadrature on panels until the integrand is
//! below 1e-17 of its peak.
//!
//! Accuracy (checked in `tests/gchisq.rs` against closed forms): absolute error ≤ 1e-13 everywhere,
//! and relative error ≤ 1e-9 in the upper tail down to `P ≈ 1e-15`. A lower tail `P(Q ≤ x)` far
//! below the mean is obtained as `1 − P(Q > x)`, i.e. with absolute (not relative) accuracy.

use nalgebra::{Complex, DMatrix, SymmetricEigen};

use crate::error::{Result, invalid};

/// Adaptive Gauss–Kronrod quadrature of a scalar integrand on [a, b] to
/// `max(abs_tol, rel_tol·|I|)`: [`crate::special::integrate`] with one component and at most 1000
/// subintervals.
pub(crate) fn integrate(f: &dyn Fn(f64) -> f64, a: f64, b: f64, abs_tol: f64, rel_tol: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    crate::special::integrate::<1, _>(|x| [f(x)], a, b, rel_tol, abs_tol, 1000).value[0]
}

/// Terms with positive weights, after scaling; the core of [`gchisq_sf`] for `x > 0`.
struct Form<'a> {
    w: &'a [f64],
    d: &'a [f64],
}

impl Form<'_> {
    fn k1(&self, s: f64) -> f64 {
        self.w.iter().zip(self.d).map(|(w, d)| w / (1.0 - 2.0 * w * s) + d * w / (1.0 - 2.0 * w * s).powi(2)).sum()
    }

    fn k2(&self, s: f64) -> f64 {
        self.w
            .iter()
            .zip(self.d)
            .map(|(w, d)| {
                let r = 1.0 - 2.0 * w * s;
                2.0 * w * w / (r * r) + 4.0 * d * w * w / (r * r * r)
            })
            .sum()
    }

    fn k(&self, s: Complex<f64>) -> Complex<f64> {
        let one = Complex::new(1.0, 0.0);
        self.w.iter().zip(self.d).fold(Complex::new(0.0, 0.0), |acc, (&w, &d)| {
            let r = one - s * (2.0 * w);
            acc - r.ln() * 0.5 + s * (d * w) / r
        })
    }

    /// `P(Q > x)` for `x > 0` and at least one positive weight.
    fn upper(&self, x: f64) -> f64 {
        let wmax = self.w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if wmax <= 0.0 {
            return 0.0;
        }
        let s_hi = 0.5 / wmax;
        // Saddlepoint of the whole integrand exp(K(s) − s x)/s on (0, s_hi): K'(c) − 1/c = x. It
        // exists (the left side runs from −∞ to +∞) and minimises the integrand's peak, so the
        // quadrature sees no cancellation in the upper tail.
        let (mut lo, mut hi) = (0.0, s_hi);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.k1(mid) - 1.0 / mid < x {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let c = 0.5 * (lo + hi);
        let width = 1.0 / (self.k2(c) + 1.0 / (c * c)).sqrt();
        // Parabola curvature: bends towards the decay of exp(−s x) on the scale of the saddle's width,
        // but no faster than a ≤ 1/(2(s_hi − c)), which keeps every factor |1 − 2w s|^{−1/2} and
        // |exp(δ w s/(1 − 2w s))| non-increasing along the contour (the peak stays at v = 0).
        let d = s_hi - c;
        let a = (0.5 * d / (width * width)).min(0.5 / d);
        let log_peak = {
            let s0 = Complex::new(c, 0.0);
            (self.k(s0) - s0 * x - s0.ln()).re
        };
        let integrand = |v: f64| {
            let s = Complex::new(c + a * v * v, v);
            let ds = Complex::new(2.0 * a * v, 1.0);
            let l = self.k(s) - s * x - s.ln() - log_peak;
            (l.exp() * ds).im
        };
        // Panels of growing width until the integrand is negligible against its peak (1 at v = 0).
        let mut total = 0.0_f64;
        let mut v0 = 0.0;
        let mut h = width;
        for _ in 0..200 {
            let part = integrate(&integrand, v0, v0 + h, 1e-16 * (width + total.abs()), 1e-14);
            total += part;
            v0 += h;
            let tail = integrand(v0).abs().max(integrand(v0 + 0.5 * h).abs());
            let envelope = {
                let s = Complex::new(c + a * v0 * v0, v0);
                (self.k(s) - s * x - s.ln() - log_peak).re.exp() * (2.0 * a * v0).hypot(1.0)
            };
            if tail.max(envelope) < 1e-17 && part.abs() <= 1e-16 * total.abs().max(1e-300) {
                break;
            }
            h *= 1.5;
        }
        (total * log_peak.exp() / std::f64::consts::PI).clamp(0.0, 1.0)
    }
}

/// `P(Σ_j w_j χ'²(1, δ_j) + offset > x)`: the survival function of a generalized chi-square with one
/// degree of freedom per term, weights `w_j` (any sign), noncentralities `δ_j ≥ 0` and a constant
/// `offset`, by inversion of its moment generating function along a saddlepoint contour (Imhof 1961,
/// Biometrika 48, Eq. 3.2, with the contour of Rice 1980; see the module docs for the method and its
/// accuracy). Zero weights drop out; with no weight left the result is 1 if `offset > x`, else 0.
///
/// # Errors
/// Lengths differ, a value is not finite, or a noncentrality is negative.
pub fn gchisq_sf(weights: &[f64], noncentralities: &[f64], offset: f64, x: f64) -> Result<f64> {
    if weights.len() != noncentralities.len() {
        return Err(invalid(
            "gchisq",
            format!(
                "{} weights but {} noncentralities: give one of each per term",
                weights.len(),
                noncentralities.len()
            ),
        ));
    }
    if !offset.is_finite() || !x.is_finite() || weights.iter().chain(noncentralities).any(|v| !v.is_finite()) {
        return Err(invalid("gchisq", "a weight, noncentrality, offset or threshold is not finite"));
    }
    if noncentralities.iter().any(|&d| d < 0.0) {
        return Err(invalid("gchisq", "noncentralities are squared means over variances and must be ≥ 0"));
    }
    let mut w = Vec::with_capacity(weights.len());
    let mut d = Vec::with_capacity(weights.len());
    for (&wj, &dj) in weights.iter().zip(noncentralities) {
        if wj != 0.0 {
            w.push(wj);
            d.push(dj);
        }
    }
    let xr = x - offset;
    if w.is_empty() {
        return Ok(if xr < 0.0 { 1.0 } else { 0.0 });
    }
    // Scale so that Σ|w|(1 + δ) = 1: the probability does not change.
    let scale: f64 = w.iter().zip(&d).map(|(w, d)| w.abs() * (1.0 + d)).sum();
    for v in &mut w {
        *v /= scale;
    }
    let xr = xr / scale;
    let any_pos = w.iter().any(|&v| v > 0.0);
    let any_neg = w.iter().any(|&v| v < 0.0);
    if !any_neg && xr <= 0.0 {
        return Ok(1.0);
    }
    if !any_pos && xr >= 0.0 {
        return Ok(0.0);
    }
    let neg: Vec<f64> = w.iter().map(|v| -v).collect();
    let plus = Form { w: &w, d: &d };
    let minus = Form { w: &neg, d: &d };
    let p = if xr > 0.0 {
        plus.upper(xr)
    } else if xr < 0.0 {
        1.0 - minus.upper(-xr)
    } else {
        // Mixed signs at x = offset: the mean of the two sides at ±1e-7 (error O(1e-12)).
        let h = 1e-7;
        0.5 * (plus.upper(h) + 1.0 - minus.upper(h))
    };
    if p.is_finite() {
        Ok(p.clamp(0.0, 1.0))
    } else {
        Err(invalid(
            "gchisq",
            "FOSM's probability P(‖d‖ > e_max) of a Gaussian error d (a generalized chi-square, Imhof's \
             inversion integral) did not come out a finite number: the covariance of d spans too many orders of \
             magnitude (many inputs, or inputs of very different sizes). Use mcs, which needs no integral, or \
             fosm-scalar; check that every input's size is in the file's units",
        ))
    }
}

/// `P(‖y‖ > t)` for a Gaussian vector `y ~ N(mean, cov)` (cov may be singular, or zero): with
/// `cov = QΛQᵀ` and `b = Qᵀ mean`, `‖y‖² = Σ_{λ_j>0} λ_j χ'²(1, b_j²/λ_j) + Σ_{λ_j=0} b_j²`, a
/// generalized chi-square evaluated by [`gchisq_sf`] at `t²` (Imhof 1961, §2). Eigenvalues below
/// `1e-14·k·λ_max` count as zero. Units: `mean` and `t` in one length unit, `cov` in its square.
///
/// # Errors
/// Size mismatch, non-finite values, `t ≤ 0`, or `cov` not symmetric positive semidefinite.
pub fn prob_norm_exceeds(mean: &[f64], cov: &DMatrix<f64>, threshold: f64) -> Result<f64> {
    let k = mean.len();
    if k == 0 || cov.nrows() != k || cov.ncols() != k {
        return Err(invalid(
            "covariance",
            format!("mean has {k} entries but the covariance is {}×{}: give a k×k matrix", cov.nrows(), cov.ncols()),
        ));
    }
    if !(threshold.is_finite() && threshold > 0.0) {
        return Err(invalid("threshold", format!("{threshold} is not a positive distance: give t > 0")));
    }
    if mean.iter().chain(cov.iter()).any(|v| !v.is_finite()) {
        return Err(invalid("covariance", "the mean or covariance has a value that is not finite"));
    }
    let big = cov.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for i in 0..k {
        for j in 0..i {
            if (cov[(i, j)] - cov[(j, i)]).abs() > 1e-12 * big {
                return Err(invalid("covariance", format!("not symmetric at ({i}, {j}): give a symmetric matrix")));
            }
        }
    }
    let norm2: f64 = mean.iter().map(|v| v * v).sum();
    let t2 = threshold * threshold;
    if big == 0.0 {
        return Ok(if norm2 > t2 { 1.0 } else { 0.0 });
    }
    let eig = SymmetricEigen::new(cov.clone());
    let lmax = eig.eigenvalues.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lmin = eig.eigenvalues.iter().copied().fold(f64::INFINITY, f64::min);
    if lmin < -1e-10 * lmax {
        return Err(invalid(
            "covariance",
            format!("not positive semidefinite (eigenvalue {lmin:e} against {lmax:e}): check the model's covariance"),
        ));
    }
    let mut weights = Vec::with_capacity(k);
    let mut nc = Vec::with_capacity(k);
    let mut offset = 0.0;
    for j in 0..k {
        let q = eig.eigenvectors.column(j);
        let b: f64 = q.iter().zip(mean).map(|(a, m)| a * m).sum();
        let l = eig.eigenvalues[j];
        if l > 1e-14 * k as f64 * lmax {
            weights.push(l);
            nc.push(b * b / l);
        } else {
            offset += b * b;
        }
    }
    gchisq_sf(&weights, &nc, offset, t2)
}
