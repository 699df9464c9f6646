//! Results as reported: one shape for every method ([`MethodResult`], the rows of the JSON
//! `results`), built from the methods' typed results here and nowhere else, and the one place
//! where results are converted from internal units (radians) to the file units of a robot.

use crate::propagation::ErrorKind;
use crate::propagation::inputs::InputParameter;
use crate::reliability::fuzzy::FuzzyResult;
use crate::reliability::mcs::McsResult;
use crate::reliability::result::{
    DesignPointReport, FormResult, FosmResult, FosmScalarResult, IsResult, Moments, SofmResult, SormResult,
    SubsetResult, ZUnit,
};
use crate::units::{Dimension, Units};

/// The result of one method at one pose. Fields a method does not produce are `None` (left out
/// of JSON).
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MethodResult {
    /// The method, exactly as named on the command line.
    pub method: String,
    /// Probability of failure.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pf: Option<f64>,
    /// 95 % interval of `pf` (MCS: Wilson score).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pf_ci95: Option<[f64; 2]>,
    /// Coefficient of variation of the MCS estimate.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub cov: Option<f64>,
    /// MCS samples.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub samples: Option<u64>,
    /// MCS failed samples.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub failures: Option<u64>,
    /// Reliability index: FORM's most likely design point; `−Φ⁻¹(pf)` for FOSM.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub beta: Option<f64>,
    /// FORM: every distinct design point found, most likely first.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub design_points: Option<Vec<DesignPointReport>>,
    /// FORM: the series-system estimate over the design points.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pf_series: Option<f64>,
    /// FORM: bounds of the series-system probability.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pf_series_bounds: Option<[f64; 2]>,
    /// SOFM / FOSM-scalar: the moments of the performance function.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub moments: Option<Moments>,
    /// SOFM: the max-entropy multipliers λ0…λ4 of the standardized performance function
    /// (ascending powers; the SOFM paper prints them in descending order).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub lambdas: Option<[f64; 5]>,
    /// SOFM: the density fitted to the four moments (`max-entropy`, or a Johnson type where no
    /// maximum-entropy density has them).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub density: Option<String>,
    /// SOFM: Pf from the Johnson density with the same four moments, beside the max-entropy
    /// `pf` (four moments do not pin a tail down: the spread of the two is part of the answer).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pf_johnson: Option<f64>,
    /// SOFM: the density of the error implied by the fitted density, `(e, f(e))` (internal
    /// units), for figures.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub error_density: Option<Vec<(f64, f64)>>,
    /// FOSM: mean of the response's part of δp (Gaussian approximation).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub dp_mean: Option<[f64; 3]>,
    /// FOSM: covariance of the response's part of δp, rows.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub dp_cov: Option<[[f64; 3]; 3]>,
    /// The error the method puts at the target probability of failure: `P(ε > e_at_pf) = P`
    /// (MCS: the sample quantile; FOSM: the inverse chi-square; FORM: the performance-measure
    /// approach; SOFM: the fitted density's quantile).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub e_at_pf: Option<f64>,
    /// MCS: the distribution-free 95 % interval of `e_at_pf` (order statistics).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub e_at_pf_ci95: Option<[f64; 2]>,
    /// Fuzzy: the largest error at α = 0.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub e_alpha0: Option<f64>,
    /// Fuzzy: the failure possibility, exact crossing `sup{α : e_right(α) > e_max}`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub alpha_f: Option<f64>,
    /// Fuzzy: the failure possibility by the fuzzy paper's Eq. 17.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub alpha_f_linear: Option<f64>,
    /// Fuzzy: the membership function of the error, `[alpha, e_left, e_right]`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub membership: Option<Vec<[f64; 3]>>,
    /// Fuzzy: which optimiser ran.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub optimizer: Option<String>,
    /// Fuzzy, certified optimiser: the rigorous upper bound of `e_alpha0`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub upper_bound: Option<f64>,
    /// Fuzzy, certified optimiser: upper bound minus attained value.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub gap: Option<f64>,
    /// Fuzzy: evaluations of the whole membership function (`evaluations` is the α = 0 search's).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub evaluations_total: Option<u64>,
    /// MCS with fuzzy inputs: how they were sampled.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub sample_fuzzy_as: Option<crate::reliability::event::SampleFuzzyAs>,
    /// The error model used.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub model: Option<crate::propagation::ModelKind>,
    /// The performance function the method used.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub performance: Option<String>,
    /// How the performance function Z (and its moments) scales with the response's unit.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub z_unit: ZUnit,
    /// Model evaluations (pose errors, and gradients counted as one each).
    pub evaluations: u64,
    /// Wall-clock seconds of the method.
    pub seconds: f64,
    /// Importance sampling: Kish's effective sample size of the failed samples' weights.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub effective_failures: Option<f64>,
    /// `is-ce`: the adaptation's intermediate thresholds (the response's unit).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub thresholds: Option<Vec<f64>>,
    /// Subset simulation: the levels (threshold, conditional probability, CoV, chain correlation).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub levels: Option<Vec<crate::reliability::subset::Level>>,
    /// Subset simulation: the CoV with uncorrelated levels, `√(Σ δ_j²)`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub cov_uncorrelated: Option<f64>,
    /// Subset simulation: the CoV with fully correlated levels, `Σ δ_j`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub cov_correlated: Option<f64>,
    /// SORM: the second-order estimates at every design point.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub sorm: Option<Vec<crate::reliability::sorm::SormPoint>>,
    /// SORM: the formula of `pf` (`tvedt`, `hohenbichler-rackwitz` or `breitung`).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub formula: Option<String>,
    /// SORM: the series-system estimate with Breitung's formula.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pf_breitung: Option<f64>,
    /// An approximate method's check by an unbiased estimate, and the verdict.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub verification: Option<crate::reliability::verify::Verification>,
    /// Remarks on the result.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Vec::is_empty"))]
    pub notes: Vec<String>,
}

impl MethodResult {
    /// The first result that is not a number where one is promised (NaN anywhere; ±∞ in a
    /// probability, a possibility or an error), by its JSON name; `None` when all are numbers.
    /// An unbounded `cov` (no failure) and a reliability index of ±∞ are results, not failures.
    pub fn non_finite(&self) -> Option<&'static str> {
        let nan = |v: Option<f64>| v.is_some_and(f64::is_nan);
        let bad = |v: Option<f64>| v.is_some_and(|x| !x.is_finite());
        let pair = |v: Option<[f64; 2]>| v.is_some_and(|[a, b]| !(a.is_finite() && b.is_finite()));
        [
            ("pf", bad(self.pf)),
            ("pf_ci95", pair(self.pf_ci95)),
            ("cov", nan(self.cov)),
            ("beta", nan(self.beta)),
            ("pf_series", bad(self.pf_series)),
            ("e_at_pf", bad(self.e_at_pf)),
            ("e_alpha0", bad(self.e_alpha0)),
            ("alpha_f", bad(self.alpha_f)),
            ("alpha_f_linear", nan(self.alpha_f_linear)),
        ]
        .into_iter()
        .find_map(|(name, b)| b.then_some(name))
    }

    /// The report of a Monte Carlo run that evaluated the model `evaluations` times.
    pub fn from_mcs(r: &McsResult, evaluations: u64) -> Self {
        Self {
            method: "mcs".into(),
            pf: Some(r.pf),
            pf_ci95: Some(r.pf_ci95),
            cov: Some(r.cov),
            samples: Some(r.samples),
            failures: Some(r.failures),
            evaluations,
            seconds: r.seconds,
            ..Self::default()
        }
    }

    /// The report of the fuzzy method (fuzzy paper §3.3, Eqs. 15–17).
    pub fn from_fuzzy(r: FuzzyResult, seconds: f64) -> Self {
        Self {
            method: "fuzzy".into(),
            e_alpha0: Some(r.e_alpha0),
            alpha_f: Some(r.alpha_f),
            alpha_f_linear: Some(r.alpha_f_linear),
            membership: Some(r.membership),
            optimizer: Some(r.optimizer),
            upper_bound: r.upper_bound,
            gap: r.gap,
            evaluations: r.evaluations as u64,
            evaluations_total: Some(r.evaluations_total as u64),
            seconds,
            ..Self::default()
        }
    }

    /// Converts the result from internal units (radians) to the study's file units: design points
    /// per input dimension; for a rotation response, errors and their moments to the angle unit.
    pub fn to_file_units(&mut self, units: Units, response: ErrorKind, parameters: &[InputParameter]) {
        if let Some(dps) = self.design_points.as_mut() {
            for d in dps {
                for (x, p) in d.x.iter_mut().zip(parameters) {
                    *x = units.to_file(p.dimension, *x);
                }
            }
        }
        if response != ErrorKind::Rotation {
            return;
        }
        let f = units.to_file(Dimension::Angle, 1.0);
        let squared = self.z_unit == ZUnit::ResponseSquared;
        let fz = if squared { f * f } else { f };
        for v in [&mut self.e_alpha0, &mut self.upper_bound, &mut self.gap, &mut self.e_at_pf].into_iter().flatten() {
            *v *= f;
        }
        if let Some(ci) = self.e_at_pf_ci95.as_mut() {
            for v in ci.iter_mut() {
                *v *= f;
            }
        }
        if let Some(c) = self.error_density.as_mut() {
            for (e, d) in c.iter_mut() {
                *e *= f;
                *d /= f;
            }
        }
        if let Some(m) = self.membership.as_mut() {
            for row in m {
                row[1] *= f;
                row[2] *= f;
            }
        }
        if let Some(m) = self.dp_mean.as_mut() {
            for v in m.iter_mut() {
                *v *= f;
            }
        }
        if let Some(c) = self.dp_cov.as_mut() {
            c.iter_mut().flatten().for_each(|v| *v *= f * f);
        }
        if let Some(m) = self.moments.as_mut() {
            m.mean *= fz;
            m.std *= fz;
        }
        if let Some(t) = self.thresholds.as_mut() {
            for v in t.iter_mut() {
                *v *= f;
            }
        }
        if let Some(l) = self.levels.as_mut() {
            for v in l.iter_mut() {
                v.threshold *= f;
            }
        }
    }

    /// The `pf` an approximate method's verification checks: FORM's series-system estimate (the
    /// union of its design points), every other method's `pf`.
    pub fn checked_pf(&self) -> Option<f64> {
        self.pf_series.or(self.pf)
    }
}

impl From<&IsResult> for MethodResult {
    fn from(r: &IsResult) -> Self {
        let e = &r.estimate;
        // `is` falls back to the cross-entropy density where FORM finds no design point.
        let performance = if r.adaptive || r.design_points == 0 {
            "ε > e_max; importance sampling from the cross-entropy adapted Gaussian".to_owned()
        } else {
            format!("ε > e_max; importance sampling from the mixture on FORM's {} design points", r.design_points)
        };
        Self {
            method: if r.adaptive { "is-ce" } else { "is" }.into(),
            pf: Some(e.pf),
            pf_ci95: Some(e.pf_ci95),
            cov: Some(e.cov),
            samples: Some(e.samples),
            failures: Some(e.failures),
            effective_failures: Some(e.effective_failures),
            thresholds: r.adaptive.then(|| r.thresholds.clone()),
            performance: Some(performance),
            evaluations: r.evaluations,
            seconds: r.seconds,
            notes: r.notes.clone(),
            ..Self::default()
        }
    }
}

impl From<&SubsetResult> for MethodResult {
    fn from(r: &SubsetResult) -> Self {
        let e = &r.estimate;
        Self {
            method: "subset".into(),
            pf: Some(e.pf),
            pf_ci95: Some(e.pf_ci95),
            cov: Some(e.cov),
            cov_uncorrelated: Some(e.cov_uncorrelated),
            cov_correlated: Some(e.cov_correlated),
            levels: Some(e.levels.clone()),
            performance: Some(format!("ε > e_max; subset simulation, {} chains", r.sampler)),
            evaluations: e.evaluations,
            seconds: r.seconds,
            notes: e.note.iter().cloned().collect(),
            ..Self::default()
        }
    }
}

impl From<&SormResult> for MethodResult {
    fn from(r: &SormResult) -> Self {
        Self {
            method: "sorm".into(),
            pf: Some(r.pf),
            beta: r.points.first().map(|p| p.beta),
            formula: Some(r.formula.into()),
            pf_breitung: Some(r.pf_breitung),
            sorm: Some(r.points.clone()),
            performance: Some(format!("Z = e_max² − ε², second order at every design point; {}", r.hessian.describe())),
            z_unit: ZUnit::ResponseSquared,
            evaluations: r.evaluations,
            seconds: r.seconds,
            notes: vec![format!(
                "pf is the series system over {} design points with {}'s formula; FORM's series estimate is {:.4e}",
                r.points.len(),
                r.formula,
                r.pf_form
            )],
            ..Self::default()
        }
    }
}

impl From<&FosmResult> for MethodResult {
    fn from(r: &FosmResult) -> Self {
        Self {
            method: "fosm".into(),
            pf: Some(r.pf),
            beta: Some(r.beta),
            dp_mean: Some(r.dp_mean),
            dp_cov: Some(r.dp_cov),
            performance: Some("P(‖δp‖ > e_max), δp Gaussian to first order".into()),
            evaluations: r.evaluations,
            seconds: r.seconds,
            ..Self::default()
        }
    }
}

impl From<&FosmScalarResult> for MethodResult {
    fn from(r: &FosmScalarResult) -> Self {
        Self {
            method: "fosm-scalar".into(),
            pf: Some(r.pf),
            beta: Some(r.beta),
            moments: Some(r.moments),
            performance: Some("Z = e_max − ε (SOFM paper Eqs. 4, 6–7)".into()),
            evaluations: r.evaluations,
            seconds: r.seconds,
            ..Self::default()
        }
    }
}

impl From<&FormResult> for MethodResult {
    fn from(r: &FormResult) -> Self {
        let mut notes = Vec::new();
        if r.design_points.len() > 1 {
            notes.push(format!(
                "{} design points found; pf is the most likely one's, pf_series the union of all",
                r.design_points.len()
            ));
        }
        notes.push(format!("{} of {} starts converged", r.starts_converged, r.starts));
        if r.starts_at_noise_floor > 0 {
            notes.push(format!(
                "{} of them at the limit state's noise floor (within {}× the tolerance: an iteratively solved \
                 model is smooth only to its residual; β is stationary there)",
                r.starts_at_noise_floor,
                crate::reliability::form::NOISE_FLOOR_FACTOR
            ));
        }
        Self {
            method: "form".into(),
            pf: Some(r.pf),
            beta: r.beta,
            pf_series: Some(r.pf_series),
            pf_series_bounds: Some(r.pf_series_bounds),
            design_points: Some(r.design_points.clone()),
            performance: Some("Z = e_max² − ε²".into()),
            z_unit: ZUnit::ResponseSquared,
            evaluations: r.evaluations,
            seconds: r.seconds,
            notes,
            ..Self::default()
        }
    }
}

impl From<&SofmResult> for MethodResult {
    fn from(r: &SofmResult) -> Self {
        Self {
            method: if r.paper { "sofm-paper" } else { "sofm" }.into(),
            pf: Some(r.pf),
            moments: Some(r.moments),
            lambdas: r.lambdas,
            density: Some(r.density.clone()),
            pf_johnson: r.pf_johnson,
            error_density: Some(r.error_density.clone()),
            performance: Some(r.performance.into()),
            z_unit: if r.paper { ZUnit::Response } else { ZUnit::ResponseSquared },
            notes: r.notes.clone(),
            evaluations: r.evaluations,
            seconds: r.seconds,
            ..Self::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: the definition of `non_finite` — a NaN or overflowed result is named by its JSON
    // key; the unbounded CoV of a run without failure is a result (Wilson's interval is finite).
    #[test]
    fn non_finite_results_are_named() {
        let mcs = MethodResult::from_mcs(&McsResult::from_counts(0, 1000), 1000);
        assert_eq!(mcs.cov, Some(f64::INFINITY));
        assert_eq!(mcs.non_finite(), None);
        let nan = MethodResult { pf: Some(f64::NAN), ..mcs.clone() };
        assert_eq!(nan.non_finite(), Some("pf"));
        let e = MethodResult { e_alpha0: Some(f64::INFINITY), ..MethodResult::default() };
        assert_eq!(e.non_finite(), Some("e_alpha0"));
        let b = MethodResult { beta: Some(f64::NAN), ..MethodResult::default() };
        assert_eq!(b.non_finite(), Some("beta"));
    }
}
