//! The typed results of the probabilistic methods (Monte Carlo's is [`super::mcs::McsResult`],
//! the fuzzy method's [`super::fuzzy::FuzzyResult`]), in internal units.

use crate::error::{Result, input};
use crate::uncertainty::distribution::Distribution;

/// A named value (an importance factor, a contribution).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Named {
    /// The input's name.
    pub name: String,
    /// The value.
    pub value: f64,
}

/// A FORM design point, in the results.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DesignPointReport {
    /// Reliability index β = ‖u*‖ (signed: negative when the mean fails).
    pub beta: f64,
    /// `Φ(−β)`.
    pub pf: f64,
    /// The design point in standard normal space.
    pub u: Vec<f64>,
    /// The design point in the inputs' space (internal units).
    pub x: Vec<f64>,
    /// Importance factors α_i² (they sum to 1), per input.
    pub importance: Vec<Named>,
}

/// The four moments of a performance function.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Moments {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// Skewness.
    pub skewness: f64,
    /// Kurtosis (3 for a normal).
    pub kurtosis: f64,
}

/// How a performance function Z scales with the response's unit: `Z = e_max − ε` is in the
/// response's unit, `Z = e_max² − ε²` in its square.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ZUnit {
    /// Z in the response's unit.
    #[default]
    Response,
    /// Z in the square of the response's unit.
    ResponseSquared,
}

/// FOSM: the pose error's part Gaussian to first order, `P(‖δp‖ > e_max)` by the generalized
/// chi-square.
#[derive(Debug, Clone, PartialEq)]
pub struct FosmResult {
    /// Probability of failure.
    pub pf: f64,
    /// `−Φ⁻¹(pf)`.
    pub beta: f64,
    /// Mean of the response's part of δp.
    pub dp_mean: [f64; 3],
    /// Its covariance, rows.
    pub dp_cov: [[f64; 3]; 3],
    /// Model evaluations (a gradient counts as one).
    pub evaluations: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// The SOFM paper's scalar FOSM (Eqs. 6–7) on `Z = e_max − ε`.
#[derive(Debug, Clone, PartialEq)]
pub struct FosmScalarResult {
    /// Probability of failure `Φ(−β)`.
    pub pf: f64,
    /// `μ_Z / σ_Z`.
    pub beta: f64,
    /// The moments of Z (normal: skewness 0, kurtosis 3).
    pub moments: Moments,
    /// Model evaluations (a gradient counts as one).
    pub evaluations: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// FORM on `Z₂ = e_max² − ε²`: every distinct design point, most likely first.
#[derive(Debug, Clone, PartialEq)]
pub struct FormResult {
    /// `Φ(−β)` of the most likely design point.
    pub pf: f64,
    /// The most likely design point's β (none when no design point was found).
    pub beta: Option<f64>,
    /// The series-system estimate over the design points.
    pub pf_series: f64,
    /// Ditlevsen's bounds of the series-system probability.
    pub pf_series_bounds: [f64; 2],
    /// The design points, with their inputs and importance factors.
    pub design_points: Vec<DesignPointReport>,
    /// Starts that converged.
    pub starts_converged: usize,
    /// Of those, starts that converged at the limit state's noise floor.
    pub starts_at_noise_floor: usize,
    /// Starts tried.
    pub starts: usize,
    /// Limit-state evaluations.
    pub evaluations: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// SOFM: the second-order surrogate's four moments and the density fitted to them.
#[derive(Debug, Clone)]
pub struct SofmResult {
    /// The paper's literal variant on `Z = e_max − ε` (else `Z₂ = e_max² − ε²`).
    pub paper: bool,
    /// Probability of failure `P(Z ≤ 0)` under the fitted density.
    pub pf: f64,
    /// The four moments of Z.
    pub moments: Moments,
    /// The max-entropy multipliers λ0…λ4 of the standardized Z (ascending powers), when the
    /// max-entropy density was fitted.
    pub lambdas: Option<[f64; 5]>,
    /// The density fitted (`max-entropy`, or a Johnson type where none has the moments).
    pub density: String,
    /// Pf from the Johnson density on the same moments, beside the max-entropy one.
    pub pf_johnson: Option<f64>,
    /// The density of the error implied by the fitted density, `(e, f(e))`.
    pub error_density: Vec<(f64, f64)>,
    /// The performance function, in words.
    pub performance: &'static str,
    /// The density fitted to Z's four moments.
    pub fitted: Distribution,
    /// The limit Z was formed with (internal units).
    pub e_max: f64,
    /// Remarks (a fallback density, …).
    pub notes: Vec<String>,
    /// Model evaluations (a gradient counts as one).
    pub evaluations: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Importance sampling (`is`: the mixture on FORM's design points; `is-ce`: the cross-entropy
/// adapted Gaussian).
#[derive(Debug, Clone, PartialEq)]
pub struct IsResult {
    /// The cross-entropy variant.
    pub adaptive: bool,
    /// The estimate.
    pub estimate: super::importance::IsEstimate,
    /// `is`: the design points the density was centred on; `is-ce`: 0.
    pub design_points: usize,
    /// `is-ce`: the adaptation's intermediate thresholds (internal units).
    pub thresholds: Vec<f64>,
    /// Model evaluations, FORM's or the adaptation's included.
    pub evaluations: u64,
    /// Remarks (a weak estimate, …).
    pub notes: Vec<String>,
    /// `is`: at a design point the failure domain wraps round the origin (`βκ` below
    /// `WRAP_LIMIT` of the methods module), so the mixture may miss mass without its weights showing it.
    pub wraps: bool,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Subset simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SubsetResult {
    /// The estimate with its levels.
    pub estimate: super::subset::SubsetEstimate,
    /// The sampler's name.
    pub sampler: &'static str,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// SORM at FORM's design points.
#[derive(Debug, Clone, PartialEq)]
pub struct SormResult {
    /// The series-system estimate with the preferred formula ([`SormResult::formula`]).
    pub pf: f64,
    /// The formula of `pf`: `tvedt` where it is defined at every design point, else
    /// `hohenbichler-rackwitz`, else `breitung`.
    pub formula: &'static str,
    /// The series-system estimate with Breitung's formula at every point.
    pub pf_breitung: f64,
    /// FORM's series-system estimate, for comparison.
    pub pf_form: f64,
    /// The second-order estimates at every design point, most likely first.
    pub points: Vec<super::sorm::SormPoint>,
    /// Model evaluations (FORM's, and the Hessians').
    pub evaluations: u64,
    /// Where the Hessians came from (exact second derivatives where the model has them).
    pub hessian: HessianSource,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Checks a target probability of failure for the quantile questions: in (0, 0.5), where the
/// error with `P(ε > e*) = P` lies above the median.
///
/// # Errors
/// [`crate::Error::Input`] naming `target_pf`.
pub fn check_target(p: f64) -> Result<f64> {
    if p.is_finite() && p > 0.0 && p < 0.5 {
        Ok(p)
    } else {
        Err(input(
            "target_pf",
            format!("{p} must be a probability of failure in (0, 0.5), e.g. 1e-3 (a reliability of 0.999)"),
        ))
    }
}

impl SofmResult {
    /// The error `e*` with `P(ε > e*) = p` under the fitted density: its `p`-quantile `z_p` of Z
    /// gives `e* = √(e_max² − z_p)` for `Z₂ = e_max² − ε²` (`e_max − z_p` for the paper's
    /// `Z = e_max − ε`).
    ///
    /// # Errors
    /// A target outside (0, 0.5) ([`check_target`]), or a quantile with no error (`e_max² < z_p`).
    pub fn e_at_pf(&self, p: f64) -> Result<f64> {
        let z = self.fitted.quantile(check_target(p)?);
        let e = if self.paper { self.e_max - z } else { (self.e_max * self.e_max - z).sqrt() };
        if e.is_finite() && e >= 0.0 {
            Ok(e)
        } else {
            Err(input("target_pf", format!("the fitted density of Z has no error at P = {p} (quantile z = {z})")))
        }
    }
}

impl FosmResult {
    /// The error `e*` with `P(‖δp‖ > e*) = p` for the first-order Gaussian δp: the inverse of
    /// the generalized chi-square (Imhof 1961), by Brent's method on `P(e) − p` (decreasing in e)
    /// to 1e-12 relative.
    ///
    /// # Errors
    /// A target outside (0, 0.5), or a chi-square that cannot be inverted.
    pub fn e_at_pf(&self, p: f64) -> Result<f64> {
        let p = check_target(p)?;
        let cov = nalgebra::DMatrix::from_fn(3, 3, |r, c| self.dp_cov[r][c]);
        let pf = |e: f64| crate::reliability::gchisq::prob_norm_exceeds(&self.dp_mean, &cov, e);
        let scale = self.dp_mean.iter().map(|m| m * m).sum::<f64>().sqrt() + cov.trace().sqrt();
        if !(scale > 0.0 && scale.is_finite()) {
            return Err(input("target_pf", "the first-order error has no spread: every error is the nominal one"));
        }
        let mut hi = scale;
        let mut doublings = 0;
        while pf(hi)? > p {
            hi *= 2.0;
            doublings += 1;
            if doublings > 200 {
                return Err(input("target_pf", format!("no error has P(ε > e) = {p} below {hi}")));
            }
        }
        let mut failure = None;
        let root = crate::special::brent_root(
            |e| match pf(e) {
                Ok(v) => v - p,
                Err(err) => {
                    failure.get_or_insert(err);
                    f64::NAN
                }
            },
            1e-9 * scale, // P(ε > e) → 1 as e → 0; the chi-square takes positive thresholds
            hi,
            1e-12 * hi,
            200,
        );
        if let Some(err) = failure {
            return Err(err);
        }
        root.ok_or_else(|| input("target_pf", format!("the chi-square could not be inverted at P = {p}")))
    }
}

/// The Monte Carlo estimate of the error `e*` with `P(ε > e*) = p`: the order statistic
/// `e_(⌈N(1 − p)⌉)` of the N responses, with the distribution-free 95 % interval
/// `[e_(k_lo), e_(k_hi)]`, `k = N(1 − p) ∓ 1.96 √(N p (1 − p))` (the binomial count of samples below
/// the true quantile, normal approximation; David & Nagaraja, *Order Statistics*, §7.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleQuantile {
    /// The estimate.
    pub e: f64,
    /// The 95 % interval (`None` where it reaches past the samples: too few for the target).
    pub ci95: Option<[f64; 2]>,
}

/// [`SampleQuantile`] of `values` (sorted here).
///
/// # Errors
/// A target outside (0, 0.5), no sample, or a non-finite response.
pub fn sample_quantile(values: &[f64], p: f64) -> Result<SampleQuantile> {
    let p = check_target(p)?;
    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
        return Err(input("samples", "the quantile needs finite Monte Carlo responses: keep the samples"));
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let at = |k: f64| -> Option<f64> {
        let k = k.ceil();
        (k >= 1.0 && k <= n).then(|| v[k as usize - 1])
    };
    let centre = n * (1.0 - p);
    let half = crate::reliability::mcs::Z975 * (n * p * (1.0 - p)).sqrt();
    let e = at(centre.max(1.0)).unwrap_or(v[v.len() - 1]);
    let ci95 = match (at(centre - half), at(centre + half + 1.0)) {
        (Some(lo), Some(hi)) => Some([lo, hi]),
        _ => None,
    };
    Ok(SampleQuantile { e, ci95 })
}

/// Where a Hessian of the model came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HessianSource {
    /// The model's own exact second derivatives
    /// ([`crate::propagation::PoseErrorModel::pose_error_hessian`]: one
    /// second-order forward-mode pass for a serial chain's exact model, closed form for the
    /// linear model).
    Exact,
    /// Central differences of the analytic Jacobian with one Richardson extrapolation (error
    /// O(h⁴), h = 10⁻³σ: about 1e-12 relative), for models without second derivatives of their
    /// own (a parallel manipulator's piecewise Eq. 11, a loop closure solved per sample).
    JacobianDifferences,
}

impl HessianSource {
    /// Model evaluations one Hessian costs, a Jacobian or a second-order pass counted as one:
    /// the pose error and Jacobian at the point and the pass, or the `4n` differenced
    /// Jacobians.
    pub fn cost(self, n: usize) -> u64 {
        match self {
            Self::Exact => 2,
            Self::JacobianDifferences => 4 * n as u64,
        }
    }

    /// In words, for reports.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Exact => "exact second derivatives (second-order forward mode)",
            Self::JacobianDifferences => "second derivatives by central differences of the analytic Jacobian",
        }
    }
}
