//! The failure event at a pose: a pose-error model (any [`PoseErrorModel`], a user's own too),
//! the marginal distributions of its inputs, and the limit `e > e_max` — what every
//! probabilistic method takes (OpenTURNS' `ThresholdEvent` over a composed random vector).

use std::borrow::Cow;

use nalgebra::{Matrix3xX, Vector3};

use crate::error::{Error, Result, input, invalid};
use crate::propagation::inputs::InputParameter;
use crate::propagation::{ErrorKind, PoseErrorModel};
use crate::se3::Twist;
use crate::uncertainty::Uncertain;
use crate::uncertainty::distribution::{Distribution, MomentFamily};

/// The failure limit: the response (`e_t = ‖δp_t‖` or `e_r = ‖δp_r‖`) and the admissible error
/// `e_max`, internal units (the length unit, or radians). Failure is `e > e_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Which error.
    pub error: ErrorKind,
    /// Admissible error, internal units (> 0).
    pub e_max: f64,
}

impl Limit {
    /// A limit on `error` at `e_max` (internal units: the length unit, or radians).
    ///
    /// # Errors
    /// [`crate::Error::Input`] when `e_max` is not a positive finite number.
    pub fn new(error: ErrorKind, e_max: f64) -> Result<Self> {
        if !(e_max.is_finite() && e_max > 0.0) {
            return Err(input("e_max", format!("e_max = {e_max} must be a positive number")));
        }
        Ok(Self { error, e_max })
    }

    /// A limit on the translation error `e_t` (length unit).
    ///
    /// # Errors
    /// As [`Limit::new`].
    pub fn translation(e_max: f64) -> Result<Self> {
        Self::new(ErrorKind::Translation, e_max)
    }

    /// A limit on the rotation error `e_r` (radians).
    ///
    /// # Errors
    /// As [`Limit::new`].
    pub fn rotation(e_max: f64) -> Result<Self> {
        Self::new(ErrorKind::Rotation, e_max)
    }
}

/// How probabilistic methods treat a fuzzy input (CONVENTIONS: the paper does not say).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum SampleFuzzyAs {
    /// Its triangular or trapezoidal distribution (an interval: uniform).
    #[default]
    Triangular,
    /// Uniform on its α = 0 support.
    Uniform,
}

impl SampleFuzzyAs {
    /// The name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Triangular => "triangular",
            Self::Uniform => "uniform",
        }
    }
}

impl std::str::FromStr for SampleFuzzyAs {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "triangular" => Ok(Self::Triangular),
            "uniform" => Ok(Self::Uniform),
            _ => Err(invalid("sample-fuzzy-as", format!("unknown choice `{s}`: use triangular or uniform"))),
        }
    }
}

/// The distribution a probabilistic method gives an uncertain value (internal units).
pub fn distribution_of(value: &Uncertain, field: &str, fuzzy_as: SampleFuzzyAs) -> Result<Distribution> {
    let d = match (*value, fuzzy_as) {
        (Uncertain::Crisp(v), _) => {
            return Err(invalid(field, format!("the crisp value {v} has no distribution (it is a constant)")));
        }
        (Uncertain::Triangular([l, _, r]) | Uncertain::Trapezoidal([l, _, _, r]), SampleFuzzyAs::Uniform)
        | (Uncertain::Interval([l, r]) | Uncertain::Uniform([l, r]), _) => Distribution::uniform(l, r),
        (Uncertain::Triangular([l, m, r]), SampleFuzzyAs::Triangular) => Distribution::triangular(l, m, r),
        (Uncertain::Trapezoidal([a, b, c, d]), SampleFuzzyAs::Triangular) => Distribution::trapezoidal(a, b, c, d),
        (Uncertain::Normal { mean, std }, _) => Distribution::normal(mean, std),
        (Uncertain::TruncatedNormal { mean, std, lo, hi }, _) => Distribution::truncated_normal(mean, std, lo, hi),
        (Uncertain::Moments { mean, std, skewness, kurtosis, family }, _) => {
            Distribution::from_moments(mean, std, skewness, kurtosis, family.unwrap_or(MomentFamily::Johnson))
        }
    };
    d.map_err(|e| invalid(field, e.to_string()))
}

/// The distributions of `parameters` (fuzzy inputs sampled as `fuzzy_as`), in `x` order. Inputs
/// that share a value share its distribution: a moment fit (Johnson SB near the lognormal line,
/// max-entropy) runs once per distinct value.
///
/// # Errors
/// A crisp value (it has no distribution) or a four-moment fit that fails.
pub fn fit_marginals(parameters: &[InputParameter], fuzzy_as: SampleFuzzyAs) -> Result<Vec<Distribution>> {
    let mut marginals: Vec<Distribution> = Vec::with_capacity(parameters.len());
    for (k, p) in parameters.iter().enumerate() {
        let d = match parameters[..k].iter().position(|q| q.value == p.value) {
            Some(j) => marginals[j].clone(),
            None => distribution_of(&p.value, &p.name, fuzzy_as)?,
        };
        marginals.push(d);
    }
    Ok(marginals)
}

/// The failure event `e > e_max` at one pose: the model, its uncertain inputs and their
/// marginals, and the limit.
pub struct Event<'a> {
    /// The error model at the pose.
    pub(crate) model: &'a dyn PoseErrorModel,
    /// The uncertain parameters (names, values, units).
    pub(crate) parameters: &'a [InputParameter],
    /// Their distributions (probabilistic methods), fitted by [`Event::new`] or shared; one per
    /// parameter (the constructors check it, so the fields are not public).
    pub(crate) marginals: Cow<'a, [Distribution]>,
    /// The response and the limit: failure when the response exceeds `e_max`.
    pub(crate) limit: Limit,
}

impl<'a> Event<'a> {
    /// The event of `model` with `parameters` (their marginals fitted here; fuzzy inputs
    /// sampled as `fuzzy_as`) failing beyond `limit`.
    ///
    /// # Errors
    /// No uncertain input, a model of another dimension, or a marginal that cannot be fitted.
    pub fn new(
        model: &'a dyn PoseErrorModel,
        parameters: &'a [InputParameter],
        limit: Limit,
        fuzzy_as: SampleFuzzyAs,
    ) -> Result<Self> {
        Self::check(model, parameters)?;
        let marginals = fit_marginals(parameters, fuzzy_as)?;
        Ok(Self { model, parameters, marginals: Cow::Owned(marginals), limit })
    }

    /// The event with marginals fitted before (one per parameter, in `x` order): a map or a
    /// path fits them once for all its poses.
    ///
    /// # Errors
    /// As [`Event::new`], and a marginal count that is not the parameter count.
    pub fn with_marginals(
        model: &'a dyn PoseErrorModel,
        parameters: &'a [InputParameter],
        marginals: &'a [Distribution],
        limit: Limit,
    ) -> Result<Self> {
        Self::check(model, parameters)?;
        if marginals.len() != parameters.len() {
            return Err(input(
                "marginals",
                format!(
                    "{} marginals given for {} parameters: give one per parameter",
                    marginals.len(),
                    parameters.len()
                ),
            ));
        }
        Ok(Self { model, parameters, marginals: Cow::Borrowed(marginals), limit })
    }

    /// The checks every event passes: uncertain inputs, as many as the model takes.
    fn check(model: &dyn PoseErrorModel, parameters: &[InputParameter]) -> Result<()> {
        if parameters.is_empty() {
            return Err(input(
                "inputs",
                "there are no uncertain inputs: give clearances, joint errors or link errors that are not crisp",
            ));
        }
        if model.dim() != parameters.len() {
            return Err(input(
                "inputs",
                format!("the model takes {} parameters, {} given", model.dim(), parameters.len()),
            ));
        }
        Ok(())
    }

    /// Number of inputs.
    pub fn dim(&self) -> usize {
        self.parameters.len()
    }

    /// The error model.
    pub fn model(&self) -> &dyn PoseErrorModel {
        self.model
    }

    /// The uncertain parameters, in `x` order.
    pub fn parameters(&self) -> &[InputParameter] {
        self.parameters
    }

    /// Their marginal distributions, one per parameter.
    pub fn marginals(&self) -> &[Distribution] {
        &self.marginals
    }

    /// The response and the limit.
    pub fn limit(&self) -> Limit {
        self.limit
    }

    /// The response at `x`.
    #[inline]
    pub fn response_at(&self, x: &[f64]) -> f64 {
        self.model.response(self.limit.error, x)
    }

    /// The part of δp the response measures.
    pub fn part(&self, dp: &Twist) -> Vector3<f64> {
        self.limit.error.part(dp)
    }

    /// The rows of `∂δp/∂x` for the response's part (3 × dim).
    pub fn part_jacobian(&self, x: &[f64]) -> Matrix3xX<f64> {
        let j = self.model.input_jacobian(x, &self.scales());
        j.fixed_rows::<3>(self.limit.error.offset()).into_owned()
    }

    /// The input means.
    pub fn means(&self) -> Vec<f64> {
        self.marginals.iter().map(Distribution::mean).collect()
    }

    /// The input standard deviations.
    pub fn stds(&self) -> Vec<f64> {
        self.marginals.iter().map(Distribution::std).collect()
    }

    /// Scales of the inputs for difference steps (their standard deviations).
    pub fn scales(&self) -> Vec<f64> {
        self.stds()
    }
}
