//! The pose error at one configuration: δp at the nominal inputs, e_t, e_r, and which inputs
//! move the tool most.

use nalgebra::Vector3;

use crate::error::Result;
use crate::mechanism::Chain;
use crate::mechanism::ik::{IkOptions, IkTarget, solve};
use crate::propagation::exact::ExactModel;
use crate::propagation::inputs::{InputParameter, Inputs};
use crate::propagation::linear::LinearModel;
use crate::propagation::parallel::{Parallel, ParallelModel};
use crate::propagation::{ErrorKind, ModelKind, PoseErrorModel};
use crate::se3::Twist;

/// The configuration that reaches a position, by the documented branch rule: of every distinct
/// inverse-kinematics solution within the limits, the one closest to `home` (Euclidean distance
/// in internal units). Returns the configuration and the position residual.
pub fn configuration_for(chain: &Chain, home: &[f64], position: &Vector3<f64>) -> Result<(Vec<f64>, f64)> {
    let opts = IkOptions { from: Some(home.to_vec()), ..IkOptions::default() };
    let mut sols = solve(chain, &IkTarget::position(*position), &opts)?;
    let s = sols.swap_remove(0);
    Ok((s.q, s.residual))
}

/// How an input's contribution was measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ContributionBasis {
    /// `|∂e/∂x_k| × scale_k` (e > 0 at the nominal inputs).
    Gradient,
    /// `‖∂δp/∂x_k‖ × scale_k` of the response's part of δp: used where e = 0 at the nominal
    /// inputs, where the norm e has no gradient (a cusp).
    ColumnNorm,
}

/// One input's contribution to the error.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Contribution {
    /// The input's name.
    pub name: String,
    /// Its contribution, in the response's unit (internal: length unit or radians).
    pub value: f64,
}

/// The pose error at the nominal inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseErrorReport {
    /// The model used.
    pub model: ModelKind,
    /// δp = [δr; δt], base frame, internal units.
    pub dp: Twist,
    /// ‖δp_t‖, length unit.
    pub e_t: f64,
    /// ‖δp_r‖, radians.
    pub e_r: f64,
    /// The response the contributions refer to.
    pub response: ErrorKind,
    /// How contributions were measured.
    pub basis: ContributionBasis,
    /// Contributions, largest first.
    pub contributions: Vec<Contribution>,
}

/// The part of δp a response measures.
fn part(response: ErrorKind, v: &Twist) -> Vector3<f64> {
    match response {
        ErrorKind::Translation => Vector3::new(v[3], v[4], v[5]),
        ErrorKind::Rotation => Vector3::new(v[0], v[1], v[2]),
    }
}

fn contributions(
    parameters: &[InputParameter],
    dp: &Twist,
    response: ErrorKind,
    column: impl Fn(usize) -> Twist,
) -> (ContributionBasis, Vec<Contribution>) {
    let d = part(response, dp);
    let e = d.norm();
    let scale_of_error = 1e-12
        * parameters
            .iter()
            .enumerate()
            .map(|(k, p)| part(response, &column(k)).norm() * p.value.scale())
            .fold(0.0, f64::max);
    let basis = if e > scale_of_error && e > 0.0 { ContributionBasis::Gradient } else { ContributionBasis::ColumnNorm };
    let mut out: Vec<Contribution> = parameters
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let c = part(response, &column(k));
            let g = match basis {
                ContributionBasis::Gradient => (d.dot(&c) / e).abs(),
                ContributionBasis::ColumnNorm => c.norm(),
            };
            Contribution { name: p.name.clone(), value: g * p.value.scale() }
        })
        .collect();
    out.sort_by(|a, b| b.value.total_cmp(&a.value).then_with(|| a.name.cmp(&b.name)));
    (basis, out)
}

/// The pose error of a serial chain at configuration `q` with the nominal inputs.
///
/// Contributions use the analytic derivatives of the linear model (fuzzy paper Eqs. 6–9).
///
/// # Errors
/// `q` without one value per joint, or inputs the chain does not have.
pub fn serial_error(
    chain: &Chain,
    inputs: &Inputs,
    q: &[f64],
    model: ModelKind,
    response: ErrorKind,
) -> Result<PoseErrorReport> {
    let x = inputs.nominal();
    let linear = LinearModel::new(chain, inputs, q)?;
    let dp = match model {
        ModelKind::Linear => linear.pose_error(&x),
        ModelKind::Exact => ExactModel::new(chain, inputs, q)?.pose_error(&x),
    };
    let jac = linear.jacobian_x(&x);
    Ok(report(model, dp, response, &inputs.parameters, |k| jac.column(k).into_owned()))
}

/// The pose error of a closed-chain mechanism at its assembled configuration `theta` with the
/// nominal inputs (the loop-closure models of [`crate::propagation::closure`]); contributions from
/// the linear closure map.
///
/// # Errors
/// A configuration or inputs not of the mechanism, a singular closure, or (exact) a mechanism
/// that cannot be assembled with the nominal inputs.
pub fn closed_error(
    mech: &crate::mechanism::closed::ClosedChain,
    inputs: &Inputs,
    theta: &[f64],
    model: ModelKind,
    response: ErrorKind,
) -> Result<PoseErrorReport> {
    let x = inputs.nominal();
    let (linear, _) = crate::propagation::closure::linear_model(mech, inputs, theta)?;
    let dp = match model {
        ModelKind::Linear => linear.pose_error(&x),
        ModelKind::Exact => {
            let exact = crate::propagation::closure::ClosureExact::new(mech, inputs, theta)?;
            let dp = exact.pose_error(&x);
            if exact.assembly_failures() > 0 {
                return Err(crate::error::Error::NotConverged {
                    what: "the perturbed loop closure".into(),
                    message: "the mechanism cannot be assembled with the nominal inputs: check their sizes".into(),
                });
            }
            dp
        }
    };
    let jac = linear.jacobian_x(&x);
    Ok(report(model, dp, response, &inputs.parameters, |k| jac.column(k).into_owned()))
}

/// Assembles a report: the errors of `dp` and the contributions from the derivative columns.
fn report(
    model: ModelKind,
    dp: Twist,
    response: ErrorKind,
    parameters: &[InputParameter],
    column: impl Fn(usize) -> Twist,
) -> PoseErrorReport {
    let (basis, contributions) = contributions(parameters, &dp, response, column);
    PoseErrorReport {
        model,
        dp,
        e_t: ErrorKind::Translation.of(&dp),
        e_r: ErrorKind::Rotation.of(&dp),
        response,
        basis,
        contributions,
    }
}

/// The pose error of a parallel manipulator at platform position `p` with the nominal inputs.
///
/// The combined error (Eq. 11) is piecewise smooth; contributions use central differences of the
/// model with a step of 1e-6 × each input's scale.
pub fn parallel_error(
    par: &Parallel,
    p: &Vector3<f64>,
    model: ModelKind,
    response: ErrorKind,
) -> Result<(PoseErrorReport, ParallelModel)> {
    let m = par.model(p, model)?;
    let x = par.nominal();
    let dp = m.pose_error(&x);
    let column = |k: usize| {
        let h = 1e-6 * par.parameters[k].value.scale().max(f64::MIN_POSITIVE);
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[k] += h;
        xm[k] -= h;
        (m.pose_error(&xp) - m.pose_error(&xm)) / (2.0 * h)
    };
    Ok((report(model, dp, response, &par.parameters, column), m))
}
