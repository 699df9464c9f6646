//! The pose-error model of one pose: serial (linear or exact) or parallel, behind one type.

use nalgebra::{Matrix6xX, Vector3};

use super::closure::ClosureExact;
use super::exact::ExactModel;
use super::linear::LinearModel;
use super::parallel::ParallelModel;
use super::{ErrorKind, ModelKind, PoseErrorModel};
use crate::se3::Twist;

/// The pose-error model at one pose.
#[derive(Debug, Clone)]
pub enum PointModel {
    /// The linear model of a serial chain.
    Linear(LinearModel),
    /// The exact model of a serial chain.
    Exact(ExactModel),
    /// A parallel manipulator (either model; Eq. 11's combination).
    Parallel(ParallelModel),
    /// The exact model of a closed-chain mechanism (its perturbed loop closure solved per
    /// sample); its linear model is a [`PointModel::Linear`].
    Closure(Box<ClosureExact>),
}

impl PoseErrorModel for PointModel {
    fn dim(&self) -> usize {
        match self {
            Self::Linear(m) => m.dim(),
            Self::Exact(m) => m.dim(),
            Self::Parallel(m) => m.dim(),
            Self::Closure(m) => m.dim(),
        }
    }

    #[inline]
    fn pose_error(&self, x: &[f64]) -> Twist {
        match self {
            Self::Linear(m) => m.pose_error(x),
            Self::Exact(m) => m.pose_error(x),
            Self::Parallel(m) => m.pose_error(x),
            Self::Closure(m) => m.pose_error(x),
        }
    }

    fn pose_error_batch(&self, xs: &[f64], out: &mut [Twist]) {
        match self {
            Self::Linear(m) => m.pose_error_batch(xs, out),
            Self::Exact(m) => m.pose_error_batch(xs, out),
            Self::Parallel(m) => m.pose_error_batch(xs, out),
            Self::Closure(m) => m.pose_error_batch(xs, out),
        }
    }

    /// Analytic for serial chains (the adjoint columns of the linear model, the exact model's
    /// derivative); central differences with steps [`super::DIFFERENCE_STEP`] × `scales` for a
    /// parallel manipulator (Eq. 11 is piecewise).
    fn input_jacobian(&self, x: &[f64], scales: &[f64]) -> Matrix6xX<f64> {
        match self {
            Self::Linear(m) => m.input_jacobian(x, scales),
            Self::Exact(m) => m.input_jacobian(x, scales),
            Self::Parallel(m) => m.input_jacobian(x, scales),
            Self::Closure(m) => m.input_jacobian(x, scales),
        }
    }

    /// Exact for serial chains and for the linear model of a closed chain; `None` (the caller
    /// differences the Jacobian) for a parallel manipulator's piecewise Eq. 11 and for the
    /// loop closure solved per sample.
    fn pose_error_hessian(&self, x: &[f64], w: &Twist) -> Option<nalgebra::DMatrix<f64>> {
        match self {
            Self::Linear(m) => m.pose_error_hessian(x, w),
            Self::Exact(m) => PoseErrorModel::pose_error_hessian(m, x, w),
            Self::Parallel(_) | Self::Closure(_) => None,
        }
    }

    /// The exact model computes only the part asked for.
    #[inline]
    fn response(&self, kind: ErrorKind, x: &[f64]) -> f64 {
        match self {
            Self::Exact(m) => m.response(kind, x),
            _ => kind.of(&self.pose_error(x)),
        }
    }

    fn translation_error_columns(&self, columns: &[f64], stride: usize, out: &mut [Vector3<f64>]) -> bool {
        match self {
            Self::Exact(m) => PoseErrorModel::translation_error_columns(m, columns, stride, out),
            _ => false,
        }
    }
}

impl PointModel {
    /// The model kind.
    pub fn kind(&self) -> ModelKind {
        match self {
            Self::Linear(_) => ModelKind::Linear,
            Self::Exact(_) | Self::Closure(_) => ModelKind::Exact,
            Self::Parallel(m) => m.kind(),
        }
    }
}
