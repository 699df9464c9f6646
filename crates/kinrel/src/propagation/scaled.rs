//! A group of inputs scaled by a common factor `s`: the tolerance-scale question ("how much play
//! can the joints have") asks for the largest `s` that keeps the pose reliable.
//!
//! Scaling input `k` by `s` about its centre `c_k` replaces the random value `X_k` by
//! `c_k + s (X_k − c_k)`: an affine image, so every distribution keeps its shape (a normal keeps its
//! mean and multiplies σ, a bounded value multiplies its half-widths about the nominal, a moments
//! value its deviation from the mean, skewness and kurtosis kept). The centre is
//! - zero for a clearance's magnitudes (`beta_z`, `beta_xy`, `b_xy`, `b_z`): a clearance is a size
//!   of play, and `s` times the play is the whole value times `s` (about its nominal, a triangular
//!   `⟨0, m, r⟩` would go negative for `s > 1`);
//! - the nominal for joint errors and link deviations (mean, mode, middle of the core or of the
//!   interval): a tolerance band about the nominal dimension.
//!
//! A clearance's direction γ is not a tolerance and is never scaled.
//!
//! [`ScaledModel`] applies the factor inside the model, so a method run with the *unscaled*
//! marginals on the scaled model answers for the scaled inputs exactly (the event
//! `‖δp(c + s(X − c))‖ > e_max` is the same), and Monte Carlo at every `s` can use one sample set
//! (common random numbers).

use nalgebra::{Matrix6xX, Vector3};

use super::inputs::{InputParameter, Role};
use super::{ErrorKind, PoseErrorModel};
use crate::error::{Result, input};
use crate::se3::Twist;
use crate::uncertainty::Uncertain;

/// Which inputs a tolerance scale acts on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ScaleGroup {
    /// Every clearance magnitude (`beta_z`, `beta_xy`, `b_xy`, `b_z` of every joint).
    Clearance,
    /// Every joint (actuator) error.
    JointError,
    /// Every link (DH or origin) deviation.
    LinkError,
    /// Every scalable input.
    All,
    /// Inputs by name, as `kinrel error` names them (`joint 2 b_xy`), or every input of a name's
    /// group (`joint 2` is all of joint 2's inputs, its clearance and its joint error).
    Named(Vec<String>),
}

impl ScaleGroup {
    /// The group's name for reports: `clearance`, `joint_error`, `link_error`, `all`, or the
    /// names joined by commas.
    pub fn name(&self) -> String {
        match self {
            Self::Clearance => "clearance".into(),
            Self::JointError => "joint_error".into(),
            Self::LinkError => "link_error".into(),
            Self::All => "all".into(),
            Self::Named(n) => n.join(","),
        }
    }
}

impl std::str::FromStr for ScaleGroup {
    type Err = crate::Error;

    /// `clearance`, `joint_error` (or `joint-error`), `link_error`, `all`, or input names
    /// separated by commas.
    fn from_str(s: &str) -> Result<Self> {
        let t = s.trim();
        Ok(match t {
            "clearance" | "clearances" => Self::Clearance,
            "joint_error" | "joint-error" | "joint_errors" => Self::JointError,
            "link_error" | "link-error" | "link_errors" => Self::LinkError,
            "all" => Self::All,
            _ => {
                let names: Vec<String> = t.split(',').map(|n| n.trim().to_owned()).filter(|n| !n.is_empty()).collect();
                if names.is_empty() {
                    return Err(input(
                        "scale",
                        "name the inputs to scale: clearance, joint_error, link_error, all, or input names such as `joint 2 b_xy`",
                    ));
                }
                Self::Named(names)
            }
        })
    }
}

impl InputParameter {
    /// The centre a tolerance scale keeps fixed (module docs): zero for a clearance magnitude,
    /// the nominal for joint errors and link deviations; `None` for a clearance's direction γ,
    /// which is not scaled.
    pub fn scale_centre(&self) -> Option<f64> {
        match self.role {
            Role::Clearance { component: super::inputs::GAMMA, .. } => None,
            Role::Clearance { .. } => Some(0.0),
            Role::JointError { .. } | Role::LinkError { .. } => Some(self.value.nominal()),
        }
    }
}

/// Which inputs are scaled, and about which centres.
#[derive(Debug, Clone, PartialEq)]
pub struct Scaling {
    /// Per input (in `x` order): its centre when scaled, `None` when it keeps its value.
    centres: Vec<Option<f64>>,
}

impl Scaling {
    /// The inputs of `group` among `parameters`.
    ///
    /// # Errors
    /// A group with no scalable input among the parameters, or a name that matches no input
    /// (the error lists the names there are).
    pub fn select(parameters: &[InputParameter], group: &ScaleGroup) -> Result<Self> {
        let chosen = |p: &InputParameter| -> bool {
            match group {
                ScaleGroup::Clearance => matches!(p.role, Role::Clearance { .. }),
                ScaleGroup::JointError => matches!(p.role, Role::JointError { .. }),
                ScaleGroup::LinkError => matches!(p.role, Role::LinkError { .. }),
                ScaleGroup::All => true,
                ScaleGroup::Named(names) => names.iter().any(|n| name_matches(&p.name, n)),
            }
        };
        if let ScaleGroup::Named(names) = group {
            for n in names {
                if !parameters.iter().any(|p| name_matches(&p.name, n)) {
                    let known: Vec<&str> = parameters.iter().map(|p| p.name.as_str()).collect();
                    return Err(input(
                        "scale",
                        format!("no uncertain input is named `{n}`; the inputs are: {}", known.join(", ")),
                    ));
                }
            }
        }
        let centres: Vec<Option<f64>> =
            parameters.iter().map(|p| if chosen(p) { p.scale_centre() } else { None }).collect();
        if centres.iter().all(Option::is_none) {
            return Err(input(
                "scale",
                format!(
                    "the group `{}` has no uncertain input to scale (a clearance's direction gamma is never scaled): \
                     choose clearance, joint_error, link_error, all or input names that the study makes uncertain",
                    group.name()
                ),
            ));
        }
        Ok(Self { centres })
    }

    /// Per input: its centre when it is scaled.
    pub fn centres(&self) -> &[Option<f64>] {
        &self.centres
    }

    /// Whether input `k` is scaled.
    pub fn is_scaled(&self, k: usize) -> bool {
        self.centres.get(k).is_some_and(Option::is_some)
    }

    /// `x` with each scaled input `k` moved to `c_k + f_k (x_k − c_k)`, `f_k = factor(k)`
    /// (a common scale `s`: `|_| s`), written to `out`.
    #[inline]
    pub fn apply(&self, factor: impl Fn(usize) -> f64, x: &[f64], out: &mut [f64]) {
        for (k, ((o, &v), c)) in out.iter_mut().zip(x).zip(&self.centres).enumerate() {
            *o = match c {
                Some(c) => c + factor(k) * (v - c),
                None => v,
            };
        }
    }

    /// Samples stored by input (input `k` of sample `i` at `columns[k · stride + i]`, the layout
    /// of [`PoseErrorModel::translation_error_columns`]) moved as [`Scaling::apply`] moves one,
    /// the first `n` of each input: input `k` is read from column `src(k)` of `columns` and
    /// written to column `k` of `out`.
    pub fn apply_columns(
        &self,
        factor: impl Fn(usize) -> f64,
        columns: &[f64],
        stride: usize,
        n: usize,
        src: impl Fn(usize) -> usize,
        out: &mut [f64],
    ) {
        for (k, c) in self.centres.iter().enumerate() {
            let j = src(k);
            let (from, to) = (&columns[j * stride..j * stride + n], &mut out[k * stride..k * stride + n]);
            match c {
                Some(c) => {
                    let s = factor(k);
                    for (t, &v) in to.iter_mut().zip(from) {
                        *t = c + s * (v - c);
                    }
                }
                None => to.copy_from_slice(from),
            }
        }
    }

    /// The value of input `par` (number `k`) at scale `s`, for reports (internal units).
    pub fn scaled_value(&self, k: usize, par: &InputParameter, s: f64) -> Uncertain {
        match self.centres.get(k).copied().flatten() {
            Some(c) => par.value.scaled_about(c, s),
            None => par.value,
        }
    }
}

/// Whether an input's name is `pattern`, or in the group `pattern` (`joint 2` holds
/// `joint 2 b_xy` and `joint 2 error`).
fn name_matches(name: &str, pattern: &str) -> bool {
    name == pattern || name.strip_prefix(pattern).is_some_and(|rest| rest.starts_with(' '))
}

/// A model with some of its inputs scaled ([`Scaling`]): `x ↦ inner(x')`, `x'_k = c_k + f_k (x_k − c_k)`
/// for a scaled input `k` (centre `c_k`, factor `f_k`), `x'_k = x_k` for the others.
pub struct ScaledModel<'a> {
    inner: &'a dyn PoseErrorModel,
    scaling: &'a Scaling,
    /// Per input: its factor (not used for inputs that are not scaled).
    factors: Vec<f64>,
}

impl<'a> ScaledModel<'a> {
    /// `inner` with the inputs of `scaling` scaled by the common factor `s`.
    ///
    /// # Errors
    /// A scaling for another number of inputs, or `s` not positive and finite.
    pub fn new(inner: &'a dyn PoseErrorModel, scaling: &'a Scaling, s: f64) -> Result<Self> {
        Self::with_factors(inner, scaling, &vec![s; scaling.centres.len()])
    }

    /// `inner` with scaled input `k` of `scaling` scaled by its own `factors[k]` (tolerance
    /// allocation; the factors of unscaled inputs are not used).
    ///
    /// # Errors
    /// A scaling or factors for another number of inputs, or a factor of a scaled input that is
    /// not positive and finite.
    pub fn with_factors(inner: &'a dyn PoseErrorModel, scaling: &'a Scaling, factors: &[f64]) -> Result<Self> {
        if scaling.centres.len() != inner.dim() || factors.len() != inner.dim() {
            return Err(input(
                "scale",
                format!(
                    "the scaling is for {} inputs and {} factors are given, the model takes {}",
                    scaling.centres.len(),
                    factors.len(),
                    inner.dim()
                ),
            ));
        }
        if let Some(f) = factors
            .iter()
            .enumerate()
            .filter(|(k, _)| scaling.is_scaled(*k))
            .map(|(_, f)| *f)
            .find(|f| !(*f > 0.0 && f.is_finite()))
        {
            return Err(input("scale", format!("the scale factor {f} must be a positive number")));
        }
        Ok(Self { inner, scaling, factors: factors.to_vec() })
    }

    /// `x'`, the inputs the inner model sees.
    pub fn moved(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        self.scaling.apply(|k| self.factors[k], x, &mut y);
        y
    }
}

impl PoseErrorModel for ScaledModel<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    fn pose_error(&self, x: &[f64]) -> Twist {
        self.inner.pose_error(&self.moved(x))
    }

    /// The chain rule: the inner Jacobian at the moved point, scaled columns multiplied by
    /// their factors.
    fn input_jacobian(&self, x: &[f64], scales: &[f64]) -> Matrix6xX<f64> {
        let f = |k: usize| if self.scaling.is_scaled(k) { self.factors[k] } else { 1.0 };
        let inner_scales: Vec<f64> = scales.iter().enumerate().map(|(k, &h)| h * f(k)).collect();
        let mut j = self.inner.input_jacobian(&self.moved(x), &inner_scales);
        for k in 0..j.ncols() {
            if self.scaling.is_scaled(k) {
                j.column_mut(k).scale_mut(self.factors[k]);
            }
        }
        j
    }

    /// The chain rule: the inner Hessian at the moved point, entry `(a, b)` multiplied by the
    /// factors of inputs `a` and `b` (the map is affine).
    fn pose_error_hessian(&self, x: &[f64], w: &Twist) -> Option<nalgebra::DMatrix<f64>> {
        let f = |k: usize| if self.scaling.is_scaled(k) { self.factors[k] } else { 1.0 };
        let mut h = self.inner.pose_error_hessian(&self.moved(x), w)?;
        for a in 0..h.nrows() {
            for b in 0..h.ncols() {
                h[(a, b)] *= f(a) * f(b);
            }
        }
        Some(h)
    }

    fn response(&self, kind: ErrorKind, x: &[f64]) -> f64 {
        self.inner.response(kind, &self.moved(x))
    }

    fn translation_error_columns(&self, columns: &[f64], stride: usize, out: &mut [Vector3<f64>]) -> bool {
        let mut moved = vec![0.0; columns.len()];
        self.scaling.apply_columns(|k| self.factors[k], columns, stride, out.len(), |k| k, &mut moved);
        self.inner.translation_error_columns(&moved, stride, out)
    }
}
