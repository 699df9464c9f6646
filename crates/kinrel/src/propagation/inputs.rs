//! The ordered vector `x` of uncertain parameters of a study, and where each acts in the chain.
//!
//! Three sources feed it, in this order:
//! 1. joint clearances (fuzzy paper §3.1, Eq. 1): per joint `λ_j = [β_z, β_xy, γ, b_xy, b_z]`,
//!    the error screw `δe_j = [β_xy cos γ, β_xy sin γ, β_z, b_xy cos γ, b_xy sin γ, b_z]` acting in
//!    joint j's frame (right after its motion);
//! 2. joint errors added to joint values (actuator errors; the SOFM paper's Eq. 28 `θ = θ̄ + χ`);
//! 3. deviations of DH parameters (the SOFM paper's Table 2).
//!
//! Crisp values are constants, not parameters: `x` holds only what is uncertain.

use crate::mechanism::chain::{Chain, Dimension, JointKind, Site};
use crate::se3::Twist;
use crate::uncertainty::value::Uncertain;

/// The five clearance parameters of a joint, in the fuzzy paper's order (Eq. 2).
pub const CLEARANCE_NAMES: [&str; 5] = ["beta_z", "beta_xy", "gamma", "b_xy", "b_z"];

/// Whether each clearance parameter is an angle (β_z, β_xy, γ) or a length (b_xy, b_z).
pub const CLEARANCE_DIMENSIONS: [Dimension; 5] =
    [Dimension::Angle, Dimension::Angle, Dimension::Angle, Dimension::Length, Dimension::Length];

/// The value of one slot of the model: an uncertain parameter of `x`, or a constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Slot {
    /// Index into `x`.
    Param(usize),
    /// A crisp value (internal units).
    Const(f64),
}

impl Slot {
    /// The slot's value for the parameter vector `x`.
    #[inline]
    pub fn get(self, x: &[f64]) -> f64 {
        match self {
            Self::Param(i) => x[i],
            Self::Const(v) => v,
        }
    }
}

/// Where an uncertain parameter acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Clearance parameter `component` (index into [`CLEARANCE_NAMES`]) of a joint (0-based).
    Clearance {
        /// The joint.
        joint: usize,
        /// Which of the five parameters.
        component: usize,
    },
    /// An error added to a joint value.
    JointError {
        /// The joint (0-based).
        joint: usize,
    },
    /// A deviation of a DH parameter (index into [`Chain::link_parameters`]).
    LinkError {
        /// The parameter.
        parameter: usize,
    },
}

/// One uncertain parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct InputParameter {
    /// Name in results: `joint 2 beta_xy`, `joint 3 error`, `link a2`.
    pub name: String,
    /// The value, internal units (radians, the study's length unit).
    pub value: Uncertain,
    /// Length or angle (for unit conversion on output).
    pub dimension: Dimension,
    /// Where it acts.
    pub role: Role,
}

/// The clearance of one joint: five slots in the order of [`CLEARANCE_NAMES`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointClearance {
    /// The joint (0-based).
    pub joint: usize,
    /// `[β_z, β_xy, γ, b_xy, b_z]`.
    pub slots: [Slot; 5],
}

impl JointClearance {
    /// The error screw `δe_j` (Eq. 1) for the parameter vector `x`, in the joint frame (`sin γ`,
    /// `cos γ` by [`crate::se3::sin_cos`]).
    #[inline]
    pub fn screw(&self, x: &[f64]) -> Twist {
        let v = &self.slots;
        let (bz, bxy, g, txy, tz) = (v[0].get(x), v[1].get(x), v[2].get(x), v[3].get(x), v[4].get(x));
        let (s, c) = crate::se3::sin_cos(g);
        Twist::new(bxy * c, bxy * s, bz, txy * c, txy * s, tz)
    }

    /// Derivatives of the screw with respect to the five parameters, in slot order (Eq. 1
    /// differentiated).
    pub fn screw_derivatives(&self, x: &[f64]) -> [Twist; 5] {
        let v = &self.slots;
        let (bxy, g, txy) = (v[1].get(x), v[2].get(x), v[3].get(x));
        let (s, c) = crate::se3::sin_cos(g);
        [
            Twist::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
            Twist::new(c, s, 0.0, 0.0, 0.0, 0.0),
            Twist::new(-bxy * s, bxy * c, 0.0, -txy * s, txy * c, 0.0),
            Twist::new(0.0, 0.0, 0.0, c, s, 0.0),
            Twist::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        ]
    }
}

/// A linear (in its value) displacement: `value · twist` inserted exactly as `exp(value·twist)`
/// at `site`. Joint errors and DH parameter deviations are of this kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteTerm {
    /// Where it acts.
    pub site: Site,
    /// Unit twist in the site's frame.
    pub twist: Twist,
    /// Its value.
    pub slot: Slot,
}

/// The validated uncertain inputs of a serial chain.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Inputs {
    /// The uncertain parameters, in `x` order.
    pub parameters: Vec<InputParameter>,
    /// Joints with a clearance (at least one non-zero slot).
    pub clearances: Vec<JointClearance>,
    /// Joint errors and link deviations.
    pub terms: Vec<SiteTerm>,
}

impl Inputs {
    /// Number of uncertain parameters.
    pub fn dim(&self) -> usize {
        self.parameters.len()
    }

    /// The nominal parameter vector (modes, means, centres), internal units.
    pub fn nominal(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.value.nominal()).collect()
    }

    /// Adds one value to the set: a constant slot if crisp, else a new parameter.
    fn slot(&mut self, name: String, value: Uncertain, dimension: Dimension, role: Role) -> Slot {
        if let Uncertain::Crisp(v) = value {
            return Slot::Const(v);
        }
        self.parameters.push(InputParameter { name, value, dimension, role });
        Slot::Param(self.parameters.len() - 1)
    }

    /// Adds joint `joint`'s clearance, values in internal units and [`CLEARANCE_NAMES`] order.
    pub fn add_clearance(&mut self, prefix: &str, joint: usize, values: [Uncertain; 5]) {
        if values.iter().all(|v| *v == Uncertain::Crisp(0.0)) {
            return;
        }
        let mut slots = [Slot::Const(0.0); 5];
        for (k, v) in values.into_iter().enumerate() {
            let name = format!("{prefix}joint {} {}", joint + 1, CLEARANCE_NAMES[k]);
            slots[k] = self.slot(name, v, CLEARANCE_DIMENSIONS[k], Role::Clearance { joint, component: k });
        }
        self.clearances.push(JointClearance { joint, slots });
    }

    /// Adds an error on joint `joint`'s value (internal units).
    pub fn add_joint_error(&mut self, prefix: &str, chain: &Chain, joint: usize, value: Uncertain) {
        let j = &chain.joints[joint];
        let dimension = match j.kind {
            JointKind::Revolute => Dimension::Angle,
            JointKind::Prismatic => Dimension::Length,
        };
        let slot =
            self.slot(format!("{prefix}joint {} error", joint + 1), value, dimension, Role::JointError { joint });
        self.terms.push(SiteTerm { site: Site::AfterMotion(joint), twist: j.unit_twist(), slot });
    }

    /// Adds a deviation of DH parameter `parameter` (index into the chain's link parameters).
    pub fn add_link_error(&mut self, prefix: &str, chain: &Chain, parameter: usize, value: Uncertain) {
        let p = &chain.link_parameters[parameter];
        let slot = self.slot(format!("{prefix}link {}", p.name), value, p.dimension, Role::LinkError { parameter });
        self.terms.push(SiteTerm { site: p.site, twist: p.twist, slot });
    }
}
