//! Second-order reliability method at FORM's design points: the main curvatures of the limit
//! state from its Hessian in standard normal space, and the asymptotic formulas of Breitung
//! (1984, J. Eng. Mech. 110(3)), Hohenbichler & Rackwitz (1988, J. Eng. Mech. 114(12)) and Tvedt
//! (1990, J. Eng. Mech. 116(6), the three-term formula), combined over the design points as a
//! series system.
//!
//! At a design point `u*` with `β = α·u*`, `α = −∇G/‖∇G‖`, the main curvatures `κᵢ` are the
//! eigenvalues of `Pᵀ ∇²G P / ‖∇G‖` with `P` an orthonormal basis of the tangent plane `α⊥`
//! (the paraboloid `G = β − u_n + ½ Σ κᵢ uᵢ²` has exactly these). `κ > 0` bends the limit state
//! away from the origin (a smaller failure domain than FORM's half-space).
//!
//! - Breitung: `P ≈ Φ(−β) Π (1 + βκᵢ)^{−½}`;
//! - Hohenbichler–Rackwitz: `P ≈ Φ(−β) Π (1 + ψκᵢ)^{−½}`, `ψ = φ(β)/Φ(−β)`;
//! - Tvedt: `A₁ + A₂ + A₃`, `A₁` Breitung's, `A₂ = [βΦ(−β) − φ(β)]{Π(1 + βκ)^{−½} − Π(1 + (β + 1)κ)^{−½}}`,
//!   `A₃ = (β + 1)[βΦ(−β) − φ(β)]{Π(1 + βκ)^{−½} − Re Π(1 + (β + i)κ)^{−½}}`.
//!
//! A formula is defined only where each of its factors is positive; Breitung's needs
//! `βκᵢ > −1` for every i, which is where the asymptotic argument holds at all: a design point
//! with `βκᵢ ≤ −1` (the limit state curving round the origin faster than the β-sphere, e.g. the
//! cylinder `‖δp‖ = e` with two equal principal errors) is refused.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};
use crate::special::{norm_cdf, norm_pdf, norm_quantile};

/// The second-order estimates at one design point.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SormPoint {
    /// β of the design point.
    pub beta: f64,
    /// The main curvatures, ascending.
    pub curvatures: Vec<f64>,
    /// Breitung's estimate.
    pub breitung: f64,
    /// Hohenbichler and Rackwitz's, where defined.
    pub hohenbichler_rackwitz: Option<f64>,
    /// Tvedt's three-term estimate, where defined.
    pub tvedt: Option<f64>,
}

impl SormPoint {
    /// The preferred estimate: Tvedt's where defined, else Hohenbichler–Rackwitz's, else Breitung's,
    /// and the formula's name.
    pub fn best(&self) -> (f64, &'static str) {
        match (self.tvedt, self.hohenbichler_rackwitz) {
            (Some(t), _) => (t, "tvedt"),
            (None, Some(h)) => (h, "hohenbichler-rackwitz"),
            _ => (self.breitung, "breitung"),
        }
    }
}

/// The main curvatures at a design point: eigenvalues of the Hessian projected on the tangent
/// plane of `grad`, divided by `‖grad‖`, ascending.
pub fn curvatures(grad: &[f64], hessian: &DMatrix<f64>) -> Vec<f64> {
    if grad.len() < 2 {
        return Vec::new();
    }
    let (_, b) = curvature_matrix(grad, hessian);
    let mut k: Vec<f64> = b.symmetric_eigen().eigenvalues.iter().copied().collect();
    k.sort_by(f64::total_cmp);
    k
}

/// The covariance of the failure domain's probability near a design point `u*` with index
/// `beta`, to second order: on the paraboloid `G = β − u_n + ½ yᵀBy` the density `φ` restricted
/// to the limit state is `∝ exp(−½ yᵀ(I + βB)y)` in the tangent coordinates `y` (the Laplace
/// approximation behind Breitung's formula, Breitung 1984), so the tangent covariance is
/// `(I + βB)⁻¹`; along `α` it is 1. Each eigenvalue `1 + βκ` of `I + βB` is clipped to
/// `[floor, 1]`: never narrower than the unit Gaussian (a density narrower than the failure mass
/// gives heavy weights), never wider than `1/floor`.
///
/// Importance sampling centres a component with this covariance on each design point: where the
/// limit state curves round the origin (`κ < 0`, the exterior of the error ellipsoid
/// `‖δp‖ > e`), the failure mass spreads `1/√(1 + βκ)` wider along the tangent than a unit
/// component covers.
pub fn tangent_covariance(grad: &[f64], hessian: &DMatrix<f64>, beta: f64, floor: f64) -> DMatrix<f64> {
    let n = grad.len();
    let gn = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
    let alpha = DVector::from_iterator(n, grad.iter().map(|g| g / gn));
    let mut cov = &alpha * alpha.transpose();
    if n < 2 {
        return cov;
    }
    let (p, b) = curvature_matrix(grad, hessian);
    let e = (DMatrix::identity(n - 1, n - 1) + b * beta).symmetric_eigen();
    let v = &e.eigenvectors;
    let inv = DMatrix::from_diagonal(&e.eigenvalues.map(|l| 1.0 / l.clamp(floor, 1.0)));
    let t = &p * v;
    cov += &t * inv * t.transpose();
    (&cov + cov.transpose()) * 0.5
}

/// An orthonormal basis `P` (n × (n − 1)) of the tangent plane `α⊥` of `grad`, and the curvature
/// matrix `B = Pᵀ ∇²G P / ‖∇G‖` (symmetrised).
fn curvature_matrix(grad: &[f64], hessian: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = grad.len();
    let gn = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
    let alpha = DVector::from_iterator(n, grad.iter().map(|g| g / gn));
    // An orthonormal basis of α⊥: Gram–Schmidt on the unit vectors, skipping the one most
    // aligned with α.
    let skip = (0..n).max_by(|&a, &b| alpha[a].abs().total_cmp(&alpha[b].abs())).unwrap_or(0);
    let mut basis: Vec<DVector<f64>> = vec![alpha.clone()];
    for i in (0..n).filter(|&i| i != skip) {
        let mut v = DVector::zeros(n);
        v[i] = 1.0;
        for b in &basis {
            let d = b.dot(&v);
            v -= b * d;
        }
        let norm = v.norm();
        basis.push(v / norm);
    }
    let p = DMatrix::from_columns(&basis[1..]);
    let b = p.transpose() * hessian * &p / gn;
    let b = (&b + b.transpose()) * 0.5;
    (p, b)
}

/// `Π (1 + c κᵢ)^{−½}` if every factor is positive.
fn product(c: f64, kappa: &[f64]) -> Option<f64> {
    let mut p = 1.0;
    for k in kappa {
        let f = 1.0 + c * k;
        if f <= 0.0 {
            return None;
        }
        p /= f.sqrt();
    }
    Some(p)
}

/// `Re Π (1 + (β + i) κⱼ)^{−½}` (principal square roots).
fn product_complex(beta: f64, kappa: &[f64]) -> f64 {
    // Each factor in polar form: 1 + βκ + iκ = r e^{iθ}; its −½ power is r^{−½} e^{−iθ/2}.
    let (mut modulus, mut angle) = (1.0, 0.0);
    for k in kappa {
        let (re, im) = (1.0 + beta * k, *k);
        modulus /= (re * re + im * im).sqrt().sqrt();
        angle -= 0.5 * im.atan2(re);
    }
    modulus * angle.cos()
}

/// The three estimates at a design point with reliability index `beta` and main `curvatures`.
///
/// # Errors
/// A curvature with `βκ ≤ −1`, where the second-order approximation has no meaning, or a
/// Breitung estimate of 1 or more (a small β with curvatures towards the origin: the formulas are
/// asymptotic in β).
pub fn sorm_point(beta: f64, curvatures: &[f64]) -> Result<SormPoint> {
    let Some(b1) = product(beta, curvatures) else {
        let k = curvatures.iter().copied().fold(f64::INFINITY, f64::min);
        return Err(Error::NotApplicable {
            method: "sorm".into(),
            message: format!(
                "at the design point with β = {beta:.4} a main curvature is {k:.4e}, so βκ = {:.4} ≤ −1: the limit \
                 state curves round the origin at least as fast as the sphere ‖u‖ = β and the second-order formulas \
                 have no meaning; use is, is-ce or subset",
                beta * k
            ),
        });
    };
    let pb = norm_cdf(-beta);
    let phi_b = norm_pdf(beta);
    let breitung = pb * b1;
    if !(breitung.is_finite() && breitung < 1.0) {
        // Asymptotic in β: at a small β with curvatures towards the origin the product exceeds
        // the probability's range.
        let k = curvatures.iter().copied().fold(f64::INFINITY, f64::min);
        return Err(Error::NotApplicable {
            method: "sorm".into(),
            message: format!(
                "at the design point with β = {beta:.4} (smallest main curvature {k:.4e}) Breitung's formula gives \
                 Pf = {breitung:.4}, not a probability: the second-order formulas are asymptotic in β and do not \
                 hold this close to the mean; use mcs, is or subset"
            ),
        });
    }
    let psi = phi_b / pb;
    let hohenbichler_rackwitz = product(psi, curvatures).map(|p| pb * p);
    let c = beta * pb - phi_b;
    let tvedt = product(beta + 1.0, curvatures).map(|b2| {
        let a1 = breitung;
        let a2 = c * (b1 - b2);
        let a3 = (beta + 1.0) * c * (b1 - product_complex(beta, curvatures));
        a1 + a2 + a3
    });
    Ok(SormPoint {
        beta,
        curvatures: curvatures.to_vec(),
        breitung,
        hohenbichler_rackwitz,
        tvedt: tvedt.filter(|t| t.is_finite() && *t > 0.0),
    })
}

/// The generalized reliability index `−Φ⁻¹(P)` of a second-order estimate, for the series
/// system of FORM's correlation structure with second-order marginals (Hohenbichler & Rackwitz
/// 1988's equivalent linearisation).
pub fn equivalent_beta(p: f64) -> f64 {
    -norm_quantile(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: the paraboloid G = β − u₃ + ½(κ₁u₁² + κ₂u₂²) at its design point (0, 0, β),
    // whose tangent covariance is diag(1/(1 + βκᵢ)) in closed form, clipped to [1, 1/floor];
    // along α = e₃ it is 1. Tolerance 1e-12 (the eigen-decomposition's rounding). The basis is
    // rotated by a random orthogonal Q (G(Qᵀu)) so that the tangent plane is not a coordinate one.
    #[test]
    fn tangent_covariance_of_a_paraboloid_is_the_closed_form() {
        let beta = 3.0;
        for (k, expect) in [([-0.1, 0.05], [1.0 / 0.7, 1.0]), ([-0.5, -0.2], [5.0, 1.0 / 0.4])] {
            let q = DMatrix::from_row_slice(3, 3, &[0.6, 0.8, 0.0, -0.48, 0.36, 0.8, 0.64, -0.48, 0.6]);
            let grad = &q * DVector::from_row_slice(&[0.0, 0.0, -1.0]);
            let hess = &q * DMatrix::from_diagonal(&DVector::from_row_slice(&[k[0], k[1], 0.0])) * q.transpose();
            let cov = tangent_covariance(grad.as_slice(), &hess, beta, 0.2);
            let exact =
                &q * DMatrix::from_diagonal(&DVector::from_row_slice(&[expect[0], expect[1], 1.0])) * q.transpose();
            assert!((&cov - &exact).amax() < 1e-12, "{cov} vs {exact}");
        }
    }

    #[test]
    fn zero_curvature_is_form() {
        // Reference: FORM's Φ(−β) (closed form); every formula reduces to it at κ = 0.
        let p = sorm_point(3.0, &[0.0, 0.0]).unwrap();
        let f = norm_cdf(-3.0);
        assert!((p.breitung - f).abs() < 1e-18);
        assert!((p.hohenbichler_rackwitz.unwrap() - f).abs() < 1e-18);
        assert!((p.tvedt.unwrap() - f).abs() < 1e-17, "{p:?}");
    }

    #[test]
    fn curvatures_of_a_paraboloid() {
        // G = β − u₃ + ½(κ₁u₁² + κ₂u₂²) at u* = (0, 0, β): gradient (0, 0, −1), Hessian diag(κ₁, κ₂, 0).
        let h = DMatrix::from_diagonal(&DVector::from_vec(vec![0.3, -0.1, 0.0]));
        let k = curvatures(&[0.0, 0.0, -1.0], &h);
        assert!((k[0] + 0.1).abs() < 1e-14 && (k[1] - 0.3).abs() < 1e-14, "{k:?}");
    }

    #[test]
    fn refuses_beta_kappa_below_minus_one() {
        assert!(sorm_point(2.0, &[-0.5]).is_err());
        assert!(sorm_point(2.0, &[-0.49]).is_ok());
    }

    // Reproducer: the Delta's design point at β = 0.82 with curvatures down to −1.11 (βκ = −0.92,
    // valid) gave Breitung's Pf = 1.05, whose generalized index is NaN, and the series system a
    // non-finite Pf. Reference: Φ(−0.82)·Π(1 + βκ)^(−½) = 0.206 × 18.6 = 3.8 > 1 by hand.
    #[test]
    fn refuses_a_breitung_estimate_that_is_no_probability() {
        let e = sorm_point(0.82, &[-1.11, -1.01, -0.99]).unwrap_err().to_string();
        assert!(e.contains("not a probability") && e.contains("asymptotic"), "{e}");
        assert!(sorm_point(3.0, &[-0.1, -0.1]).is_ok());
    }
}
