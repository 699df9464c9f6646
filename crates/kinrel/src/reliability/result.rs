//! The typed results of the probabilistic methods (Monte Carlo's is [`super::mcs::McsResult`],
//! the fuzzy method's [`super::fuzzy::FuzzyResult`]), in internal units.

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
    /// Starts tried.
    pub starts: usize,
    /// Limit-state evaluations.
    pub evaluations: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// SOFM: the second-order surrogate's four moments and the density fitted to them.
#[derive(Debug, Clone, PartialEq)]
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
    /// Remarks (a fallback density, …).
    pub notes: Vec<String>,
    /// Model evaluations (a gradient counts as one).
    pub evaluations: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}
