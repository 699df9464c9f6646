//! Exact pose error: the uncertain inputs applied to the forward kinematics.
//!
//! The perturbed chain is `T′ = B · Π_j (F_j · P_j^B · M_j(q_j) · P_j^A · D_j) · T_tool · P^T`
//! where `D_j = exp(δe_j^)` is joint j's clearance screw in its frame (CONVENTIONS: right after
//! `S_j`), `P^A`, `P^B`, `P^T` are the exact displacements of joint errors and DH deviations at
//! their sites (exp of the summed unit twists; the twists of one site commute), and the pose
//! error is `[log(R′Rᵀ); p′ − p]` in the base frame.

use super::PoseErrorModel;
use super::inputs::{Inputs, JointClearance, SiteTerm};
use crate::mechanism::chain::{Chain, Site};
use crate::se3::{Iso3, Twist, exp_twist, pose_difference};

#[derive(Debug, Clone)]
struct JointStep {
    fixed: Iso3,
    motion: Iso3,
    /// `fixed · motion`, used when nothing acts before the motion.
    fixed_motion: Iso3,
    before: Vec<SiteTerm>,
    after: Vec<SiteTerm>,
    clearance: Option<JointClearance>,
}

/// The exact pose-error model of a serial chain at one configuration.
#[derive(Debug, Clone)]
pub struct ExactModel {
    dim: usize,
    base: Iso3,
    steps: Vec<JointStep>,
    tool: Iso3,
    tool_terms: Vec<SiteTerm>,
    nominal: Iso3,
}

fn sum_twist(terms: &[SiteTerm], x: &[f64]) -> Option<Twist> {
    if terms.is_empty() {
        return None;
    }
    let mut xi = Twist::zeros();
    for t in terms {
        xi += t.twist * t.slot.get(x);
    }
    Some(xi)
}

impl ExactModel {
    /// Builds the model of `chain` with `inputs` at configuration `q` (internal units).
    pub fn new(chain: &Chain, inputs: &Inputs, q: &[f64]) -> Self {
        Self::with_outer(chain, inputs, q, &Iso3::identity())
    }

    /// As [`ExactModel::new`], with results in the frame `outer` maps the chain's base into.
    pub fn with_outer(chain: &Chain, inputs: &Inputs, q: &[f64], outer: &Iso3) -> Self {
        let mut steps: Vec<JointStep> = chain
            .joints
            .iter()
            .zip(q)
            .map(|(j, &v)| JointStep {
                fixed: j.fixed,
                motion: j.motion(v),
                fixed_motion: j.fixed * j.motion(v),
                before: vec![],
                after: vec![],
                clearance: None,
            })
            .collect();
        let mut tool_terms = Vec::new();
        for t in &inputs.terms {
            match t.site {
                Site::BeforeMotion(j) => steps[j].before.push(*t),
                Site::AfterMotion(j) => steps[j].after.push(*t),
                Site::Tool => tool_terms.push(*t),
            }
        }
        for c in &inputs.clearances {
            steps[c.joint].clearance = Some(*c);
        }
        let base = outer * chain.base;
        let nominal = outer * chain.pose(q);
        Self { dim: inputs.dim(), base, steps, tool: chain.tool, tool_terms, nominal }
    }

    /// The perturbed end-effector pose for the parameter vector `x`.
    pub fn perturbed_pose(&self, x: &[f64]) -> Iso3 {
        let mut t = self.base;
        for s in &self.steps {
            if let Some(xi) = sum_twist(&s.before, x) {
                t *= s.fixed * exp_twist(&xi) * s.motion;
            } else {
                t *= s.fixed_motion;
            }
            if let Some(xi) = sum_twist(&s.after, x) {
                t *= exp_twist(&xi);
            }
            if let Some(c) = &s.clearance {
                t *= exp_twist(&c.screw(x));
            }
        }
        t *= self.tool;
        if let Some(xi) = sum_twist(&self.tool_terms, x) {
            t *= exp_twist(&xi);
        }
        t
    }

    /// The nominal end-effector pose.
    pub fn nominal_pose(&self) -> &Iso3 {
        &self.nominal
    }
}

impl PoseErrorModel for ExactModel {
    fn dim(&self) -> usize {
        self.dim
    }

    fn pose_error(&self, x: &[f64]) -> Twist {
        pose_difference(&self.perturbed_pose(x), &self.nominal)
    }
}
