//! A reliability problem at one pose: the error model at that pose, the response, the limit and
//! the uncertain inputs.

use std::borrow::Cow;

use nalgebra::{Matrix6xX, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, input, invalid};
use crate::propagation::exact::ExactModel;
use crate::propagation::inputs::InputParameter;
use crate::propagation::linear::LinearModel;
use crate::propagation::parallel::ParallelModel;
use crate::propagation::{ErrorKind, ModelKind, PoseErrorModel};
use crate::se3::Twist;
use crate::uncertainty::Uncertain;
use crate::uncertainty::distribution::{Distribution, MomentFamily};

/// The pose-error model of a problem at one pose.
#[derive(Debug, Clone)]
pub enum PointModel {
    /// The linear model of a serial chain.
    Linear(LinearModel),
    /// The exact model of a serial chain.
    Exact(ExactModel),
    /// A parallel manipulator (either model; Eq. 11's combination).
    Parallel(ParallelModel),
}

impl PoseErrorModel for PointModel {
    fn dim(&self) -> usize {
        match self {
            Self::Linear(m) => m.dim(),
            Self::Exact(m) => m.dim(),
            Self::Parallel(m) => m.dim(),
        }
    }

    #[inline]
    fn pose_error(&self, x: &[f64]) -> Twist {
        match self {
            Self::Linear(m) => m.pose_error(x),
            Self::Exact(m) => m.pose_error(x),
            Self::Parallel(m) => m.pose_error(x),
        }
    }
}

/// The relative step of central differences where a model has no analytic derivative (the
/// piecewise combination of a parallel manipulator's limbs, Eq. 11).
pub const DIFFERENCE_STEP: f64 = 1e-6;

impl PointModel {
    /// `∂δp/∂x` (6 × dim) at `x`: analytic for serial chains (the adjoint columns of the linear
    /// model, the exact model's derivative); central differences with steps
    /// [`DIFFERENCE_STEP`] × `scales` for a parallel manipulator.
    pub fn jacobian_x(&self, x: &[f64], scales: &[f64]) -> Matrix6xX<f64> {
        match self {
            Self::Linear(m) => m.jacobian_x(x),
            Self::Exact(m) => m.jacobian_x(x),
            Self::Parallel(m) => {
                let mut j = Matrix6xX::zeros(x.len());
                let mut xp = x.to_vec();
                for k in 0..x.len() {
                    let h = DIFFERENCE_STEP * scales[k].max(f64::MIN_POSITIVE);
                    xp[k] = x[k] + h;
                    let a = m.pose_error(&xp);
                    xp[k] = x[k] - h;
                    let b = m.pose_error(&xp);
                    xp[k] = x[k];
                    j.set_column(k, &((a - b) / (2.0 * h)));
                }
                j
            }
        }
    }

    /// The response `‖δp_t‖` or `‖δp_r‖` at `x`; the exact model computes only the part asked for.
    #[inline]
    pub fn response(&self, kind: ErrorKind, x: &[f64]) -> f64 {
        match (self, kind) {
            (Self::Exact(m), ErrorKind::Translation) => m.translation_error(x).norm(),
            (Self::Exact(m), ErrorKind::Rotation) => m.rotation_error(x).norm(),
            _ => kind.of(&self.pose_error(x)),
        }
    }

    /// The model kind.
    pub fn kind(&self) -> ModelKind {
        match self {
            Self::Linear(_) => ModelKind::Linear,
            Self::Exact(_) => ModelKind::Exact,
            Self::Parallel(m) => m.kind(),
        }
    }
}

/// Scratch for block Monte Carlo: inputs drawn column by column (one distribution dispatch per
/// input and block), assembled into rows, and evaluated on the block.
#[derive(Debug, Clone)]
pub struct SampleBlock {
    /// Input k's draws for the block at `columns[k·CHUNK ..]`.
    columns: Vec<f64>,
    /// The samples, one row of `dim` inputs each.
    xs: Vec<f64>,
    /// Translation errors of the exact model's batch path.
    t: Vec<Vector3<f64>>,
    dim: usize,
    /// Rows assembled for the first `assembled` samples of the current draw.
    assembled: usize,
}

impl SampleBlock {
    /// Scratch for blocks of up to [`crate::reliability::mcs::CHUNK`] samples of `dim` inputs.
    pub fn new(dim: usize) -> Self {
        let c = crate::reliability::mcs::CHUNK;
        Self { columns: vec![0.0; dim * c], xs: vec![0.0; dim * c], t: vec![Vector3::zeros(); c], dim, assembled: 0 }
    }

    /// Draws `n` values of every input `k` with `redraw(k)` (the others keep their previous
    /// draws); the sample rows are assembled when a model needs them.
    pub fn draw<R: rand::Rng + ?Sized>(
        &mut self,
        rng: &mut R,
        marginals: &[Distribution],
        n: usize,
        redraw: impl Fn(usize) -> bool,
    ) {
        let c = crate::reliability::mcs::CHUNK;
        for (k, m) in marginals.iter().enumerate() {
            if redraw(k) {
                m.sample_into(rng, &mut self.columns[k * c..k * c + n]);
            }
        }
        self.assembled = 0;
    }

    /// Assembles the first `n` sample rows from the columns (once per draw).
    fn assemble(&mut self, n: usize) {
        let (c, d) = (crate::reliability::mcs::CHUNK, self.dim);
        if self.assembled >= n {
            return;
        }
        for i in 0..n {
            for k in 0..d {
                self.xs[i * d + k] = self.columns[k * c + i];
            }
        }
        self.assembled = n;
    }

    /// The response of each of the first `out.len()` drawn samples under `model` (the exact
    /// model's translation error two samples at a time from the columns where the chain allows).
    pub fn responses(&mut self, model: &PointModel, kind: ErrorKind, out: &mut [f64]) {
        let (n, d) = (out.len(), self.dim);
        match (model, kind) {
            (PointModel::Exact(m), ErrorKind::Translation) if d > 0 => {
                m.translation_error_columns(&self.columns, crate::reliability::mcs::CHUNK, &mut self.t[..n]);
                for (e, t) in out.iter_mut().zip(&self.t) {
                    *e = t.norm();
                }
            }
            _ => {
                self.assemble(n);
                let xs = &self.xs[..n * d];
                for (i, e) in out.iter_mut().enumerate() {
                    *e = model.response(kind, &xs[i * d..(i + 1) * d]);
                }
            }
        }
    }
}

/// How probabilistic methods treat a fuzzy input (CONVENTIONS: the paper does not say).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SampleFuzzyAs {
    /// Its triangular or trapezoidal distribution (an interval: uniform).
    #[default]
    Triangular,
    /// Uniform on its α = 0 support.
    Uniform,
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

/// A reliability problem at one pose.
pub struct Problem<'a> {
    /// The error model at the pose.
    pub model: &'a PointModel,
    /// The uncertain parameters (names, values, units).
    pub parameters: &'a [InputParameter],
    /// Their distributions (probabilistic methods), fitted by [`Problem::new`] or shared.
    pub marginals: Cow<'a, [Distribution]>,
    /// The response.
    pub response: ErrorKind,
    /// The limit: failure when the response exceeds it.
    pub e_max: f64,
}

impl<'a> Problem<'a> {
    /// Builds the problem; the marginals follow `fuzzy_as` for fuzzy inputs.
    pub fn new(
        model: &'a PointModel,
        parameters: &'a [InputParameter],
        response: ErrorKind,
        e_max: f64,
        fuzzy_as: SampleFuzzyAs,
    ) -> Result<Self> {
        Self::check(model, parameters, e_max)?;
        // Inputs that share a value share its distribution: a moment fit (Johnson SB near the
        // lognormal line, max-entropy) runs once per distinct value.
        let mut marginals: Vec<Distribution> = Vec::with_capacity(parameters.len());
        for (k, p) in parameters.iter().enumerate() {
            let d = match parameters[..k].iter().position(|q| q.value == p.value) {
                Some(j) => marginals[j].clone(),
                None => distribution_of(&p.value, &p.name, fuzzy_as)?,
            };
            marginals.push(d);
        }
        Ok(Self { model, parameters, marginals: Cow::Owned(marginals), response, e_max })
    }

    /// Builds the problem with marginals fitted before (one per parameter, in `x` order): a map
    /// or a path fits them once for all its poses.
    ///
    /// # Errors
    /// As [`Problem::new`], and a marginal count that is not the parameter count.
    pub fn with_marginals(
        model: &'a PointModel,
        parameters: &'a [InputParameter],
        marginals: &'a [Distribution],
        response: ErrorKind,
        e_max: f64,
    ) -> Result<Self> {
        Self::check(model, parameters, e_max)?;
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
        Ok(Self { model, parameters, marginals: Cow::Borrowed(marginals), response, e_max })
    }

    /// The checks every problem passes: a positive limit, uncertain inputs, as many as the model
    /// takes.
    fn check(model: &PointModel, parameters: &[InputParameter], e_max: f64) -> Result<()> {
        if !(e_max > 0.0 && e_max.is_finite()) {
            return Err(input("e_max", format!("e_max = {e_max} must be a positive number")));
        }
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

    /// The response at `x`.
    #[inline]
    pub fn response_at(&self, x: &[f64]) -> f64 {
        self.model.response(self.response, x)
    }

    /// The part of δp the response measures.
    pub fn part(&self, dp: &Twist) -> Vector3<f64> {
        let o = match self.response {
            ErrorKind::Translation => 3,
            ErrorKind::Rotation => 0,
        };
        Vector3::new(dp[o], dp[o + 1], dp[o + 2])
    }

    /// The rows of `∂δp/∂x` for the response's part (3 × dim).
    pub fn part_jacobian(&self, x: &[f64]) -> nalgebra::Matrix3xX<f64> {
        let j = self.model.jacobian_x(x, &self.scales());
        let o = match self.response {
            ErrorKind::Translation => 3,
            ErrorKind::Rotation => 0,
        };
        j.fixed_rows::<3>(o).into_owned()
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
