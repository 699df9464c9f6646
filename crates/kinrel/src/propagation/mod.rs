//! Pose-error models: how clearances, joint errors and link deviations move the end effector.
//!
//! - [`linear::LinearModel`]: first-order propagation by adjoint maps (fuzzy paper Eqs. 6–9),
//!   precomputed at one configuration; the fast path.
//! - [`exact::ExactModel`]: the same inputs applied to the forward kinematics (clearance screws
//!   as `exp(δe^)` in the joint frames); the reference.
//! - [`parallel::ParallelModel`]: identical-limb parallel manipulators (fuzzy paper Eqs. 10–11).
//!
//! Every model maps the parameter vector `x` to `δp = [δp_r; δp_t]` in the base frame, at the
//! end-effector origin.

pub mod exact;
pub mod inputs;
pub mod linear;
pub mod parallel;

use serde::{Deserialize, Serialize};

use crate::se3::Twist;

/// A map from uncertain parameter values to the end-effector pose error `[δr; δt]` (base frame).
pub trait PoseErrorModel: Sync {
    /// Number of uncertain parameters.
    fn dim(&self) -> usize;
    /// The pose error for the parameter vector `x` (internal units).
    fn pose_error(&self, x: &[f64]) -> Twist;
    /// Pose errors of many parameter vectors stored one after another in `xs`.
    fn pose_error_batch(&self, xs: &[f64], out: &mut [Twist]) {
        let d = self.dim();
        for (x, o) in xs.chunks_exact(d.max(1)).zip(out.iter_mut()) {
            *o = self.pose_error(if d == 0 { &[] } else { x });
        }
    }
}

/// Which error model to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// First-order adjoint propagation (the papers' model).
    #[default]
    Linear,
    /// Exact perturbed forward kinematics.
    Exact,
}

/// Which part of the pose error a response measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ErrorKind {
    /// `e_t = ‖δp_t‖`, in the length unit.
    #[default]
    Translation,
    /// `e_r = ‖δp_r‖`, an angle.
    Rotation,
}

impl ErrorKind {
    /// The response of a pose error.
    #[inline]
    pub fn of(self, dp: &Twist) -> f64 {
        match self {
            Self::Translation => dp.fixed_rows::<3>(3).norm(),
            Self::Rotation => dp.fixed_rows::<3>(0).norm(),
        }
    }
}
