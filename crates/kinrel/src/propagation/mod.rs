//! Pose-error models: how clearances, joint errors and link deviations move the end effector.
//!
//! - [`linear::LinearModel`]: first-order propagation by adjoint maps (fuzzy paper Eqs. 6–9),
//!   precomputed at one configuration; the fast path.
//! - [`exact::ExactModel`]: the same inputs applied to the forward kinematics (clearance screws
//!   as `exp(δe^)` in the joint frames); the reference.
//! - [`closure`]: closed-chain mechanisms by their loop closure, linear and exact.
//! - [`parallel::ParallelModel`]: identical-limb parallel manipulators (fuzzy paper Eqs. 10–11).
//!
//! Every model maps the parameter vector `x` to `δp = [δp_r; δp_t]` in the base frame, at the
//! end-effector origin.

pub mod closure;
pub mod exact;
pub mod inputs;
pub mod linear;
pub mod papers;
pub mod parallel;
pub mod point;
pub mod scaled;

pub use point::PointModel;

use nalgebra::{Matrix6xX, Vector3};

use crate::se3::Twist;

/// The relative step of central differences where a model has no analytic derivative (the
/// default of [`PoseErrorModel::input_jacobian`]; the piecewise combination of a parallel
/// manipulator's limbs, Eq. 11).
pub const DIFFERENCE_STEP: f64 = 1e-6;

/// A map from uncertain parameter values to the end-effector pose error `[δr; δt]` (base frame).
///
/// Every reliability method works on this trait, so a model of one's own (another robot
/// description, a surrogate) can be analysed: implement [`PoseErrorModel::dim`] and
/// [`PoseErrorModel::pose_error`]; the derivatives default to central differences and the
/// responses to norms of the pose error.
pub trait PoseErrorModel: Sync {
    /// Number of uncertain parameters.
    fn dim(&self) -> usize;
    /// The pose error for the parameter vector `x` (internal units).
    fn pose_error(&self, x: &[f64]) -> Twist;

    /// `∂δp/∂x` (6 × dim) at `x`; `scales` are the inputs' scales (their standard deviations),
    /// for the steps of the default central differences ([`DIFFERENCE_STEP`] × scale).
    fn input_jacobian(&self, x: &[f64], scales: &[f64]) -> Matrix6xX<f64> {
        let mut j = Matrix6xX::zeros(x.len());
        let mut xp = x.to_vec();
        for k in 0..x.len() {
            let h = DIFFERENCE_STEP * scales[k].max(f64::MIN_POSITIVE);
            xp[k] = x[k] + h;
            let a = self.pose_error(&xp);
            xp[k] = x[k] - h;
            let b = self.pose_error(&xp);
            xp[k] = x[k];
            j.set_column(k, &((a - b) / (2.0 * h)));
        }
        j
    }

    /// The exact second derivatives of the pose error contracted with `w`,
    /// `Σ_k w_k ∂²δp_k/∂x∂xᵀ` (dim × dim), when the model has them (the serial chains' exact
    /// and linear models do); `None` otherwise, and callers then difference
    /// [`PoseErrorModel::input_jacobian`] and say so.
    fn pose_error_hessian(&self, x: &[f64], w: &Twist) -> Option<nalgebra::DMatrix<f64>> {
        let _ = (x, w);
        None
    }

    /// The response `‖δp_t‖` or `‖δp_r‖` at `x`.
    #[inline]
    fn response(&self, kind: ErrorKind, x: &[f64]) -> f64 {
        kind.of(&self.pose_error(x))
    }

    /// The translation errors of `out.len()` samples stored by input (input `i` of sample `j`
    /// at `columns[i · stride + j]`), when the model has a batched path for them; `false` (and
    /// `out` untouched) otherwise.
    fn translation_error_columns(&self, columns: &[f64], stride: usize, out: &mut [Vector3<f64>]) -> bool {
        let _ = (columns, stride, out);
        false
    }

    /// Pose errors of many parameter vectors stored one after another in `xs`.
    fn pose_error_batch(&self, xs: &[f64], out: &mut [Twist]) {
        let d = self.dim();
        for (x, o) in xs.chunks_exact(d.max(1)).zip(out.iter_mut()) {
            *o = self.pose_error(if d == 0 { &[] } else { x });
        }
    }
}

/// Which error model to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum ModelKind {
    /// First-order adjoint propagation (the papers' model).
    #[default]
    Linear,
    /// Exact perturbed forward kinematics.
    Exact,
}

/// Which part of the pose error a response measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum ErrorKind {
    /// `e_t = ‖δp_t‖`, in the length unit.
    #[default]
    Translation,
    /// `e_r = ‖δp_r‖`, an angle.
    Rotation,
}

impl ErrorKind {
    /// Whether the response is a length (translation) or an angle (rotation).
    pub fn dimension(self) -> crate::units::Dimension {
        match self {
            Self::Translation => crate::units::Dimension::Length,
            Self::Rotation => crate::units::Dimension::Angle,
        }
    }

    /// The index in `δp = [δr; δt]` of the first of the three rows the response measures.
    #[inline]
    pub fn offset(self) -> usize {
        match self {
            Self::Translation => 3,
            Self::Rotation => 0,
        }
    }

    /// The part of a pose error the response measures (`δp_t` or `δp_r`).
    #[inline]
    pub fn part(self, dp: &Twist) -> Vector3<f64> {
        let o = self.offset();
        Vector3::new(dp[o], dp[o + 1], dp[o + 2])
    }

    /// The response of a pose error.
    #[inline]
    pub fn of(self, dp: &Twist) -> f64 {
        match self {
            Self::Translation => dp.fixed_rows::<3>(3).norm(),
            Self::Rotation => dp.fixed_rows::<3>(0).norm(),
        }
    }
}
