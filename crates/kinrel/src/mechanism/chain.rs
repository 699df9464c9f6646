//! Serial chains: one representation for every source (DH standard, DH modified, URDF).
//!
//! A chain is a fixed base transform, a list of joints, and a fixed tool transform:
//! `T(q) = B · Π_j (F_j · M_j(q_j)) · T_tool`, where `F_j` is the joint's fixed transform and
//! `M_j` its motion about (revolute) or along (prismatic) the local z axis. The frame right after
//! `M_j` — z along joint j's axis, moving with the joint — is the joint frame in which its
//! clearance screw acts (see CONVENTIONS: "Where the screw lives").

use nalgebra::{Matrix3xX, Matrix6xX, Point3, Vector3};

use crate::error::{Error, Result};
use crate::se3::{Iso3, Twist, rot_z, trans_z};
pub use crate::units::Dimension;
use crate::units::Units;

/// The largest magnitude of a link length or offset, in any unit: beyond it the poses and the
/// error models (which multiply and square lengths) overflow to non-finite numbers.
pub const MAX_LENGTH: f64 = 1e100;

/// The most joint variables a chain may have. The analyses are sized for manipulators (a
/// humanoid's longest chain has about 20): a chain of hundreds of joints makes the fuzzy search
/// run for hours over thousands of clearance variables. Longer chains are refused, naming it.
pub const MAX_JOINTS: usize = 64;

/// The kind of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum JointKind {
    /// Rotation about the joint's z axis; its value is an angle.
    Revolute,
    /// Translation along the joint's z axis; its value is a length.
    Prismatic,
}

impl JointKind {
    /// Whether the joint's value is an angle (revolute) or a length (prismatic).
    pub fn dimension(self) -> Dimension {
        match self {
            Self::Revolute => Dimension::Angle,
            Self::Prismatic => Dimension::Length,
        }
    }
}

/// One joint of a chain, in internal units (radians, the study's length unit).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// A name for messages and results (`joint 2`, or the URDF joint name).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The fixed transform from the previous joint frame to this joint's frame at zero joint value.
    pub fixed: Iso3,
    /// Lower and upper limits of the joint value, if any.
    pub limits: Option<(f64, f64)>,
}

impl Joint {
    /// The joint's motion `M(q)`: `Rz(q)` or `Tz(q)`.
    #[inline]
    pub fn motion(&self, q: f64) -> Iso3 {
        match self.kind {
            JointKind::Revolute => rot_z(q),
            JointKind::Prismatic => trans_z(q),
        }
    }

    /// `F · M(q)`, the joint's fixed transform followed by its motion, composed without a full
    /// isometry product (the motion is about or along the local z axis).
    #[inline]
    pub fn transform(&self, q: f64) -> Iso3 {
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = (0.5 * q).sin_cos();
                let rz = nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(c, 0.0, 0.0, s));
                Iso3::from_parts(self.fixed.translation, self.fixed.rotation * rz)
            }
            JointKind::Prismatic => {
                let t = self.fixed.translation.vector + self.fixed.rotation * Vector3::new(0.0, 0.0, q);
                Iso3::from_parts(nalgebra::Translation3::from(t), self.fixed.rotation)
            }
        }
    }

    /// The unit twist of the joint's motion in its own frame: `[e_z; 0]` or `[0; e_z]`.
    pub fn unit_twist(&self) -> Twist {
        match self.kind {
            JointKind::Revolute => Twist::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
            JointKind::Prismatic => Twist::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        }
    }
}

/// A place in the chain where a small displacement can be inserted exactly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Site {
    /// After joint j's fixed transform, before its motion (0-based j).
    BeforeMotion(usize),
    /// After joint j's motion: joint j's frame (0-based j).
    AfterMotion(usize),
    /// After the tool transform: the end-effector frame.
    Tool,
}

/// A geometric parameter of the chain (a DH parameter, or a coordinate of a URDF joint's origin)
/// whose deviation is an exact elementary displacement at a site: deviating it by `δ` inserts
/// `exp(δ · twist)` at `site`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkParameter {
    /// The name as in the DH table (`a2`, `d4`, `alpha1`, `theta3`), or a URDF joint's origin
    /// coordinate (`shoulder_pan_joint.xyz.z`, `elbow_joint.rpy.pitch`).
    pub name: String,
    /// Where the deviation acts.
    pub site: Site,
    /// The unit twist of the deviation, in the site's frame.
    pub twist: Twist,
    /// The nominal value (internal units).
    pub nominal: f64,
    /// Length or angle.
    pub dimension: Dimension,
}

/// A serial chain, the one kinematic model of kinrel.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// A name for results.
    pub name: String,
    /// Units of the chain's lengths and of its files.
    pub units: Units,
    /// Fixed transform of the first frame in the world.
    pub base: Iso3,
    /// The joints, base to tip.
    pub joints: Vec<Joint>,
    /// Fixed transform from the last joint frame to the end effector.
    pub tool: Iso3,
    /// Geometric parameters whose deviations can be studied: the DH parameters of a DH chain,
    /// the six origin coordinates of every joint on a URDF chain's base→tip path.
    pub link_parameters: Vec<LinkParameter>,
}

/// Frames of a chain at one configuration: every joint frame and the end effector, base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frames {
    /// Joint frames (after each joint's motion), in the base frame.
    pub joints: Vec<Iso3>,
    /// Frames right before each joint's motion, in the base frame.
    pub before: Vec<Iso3>,
    /// The end-effector pose.
    pub end_effector: Iso3,
}

impl Frames {
    /// The frame of a site, in the base frame.
    pub fn site(&self, site: Site) -> &Iso3 {
        match site {
            Site::BeforeMotion(j) => &self.before[j],
            Site::AfterMotion(j) => &self.joints[j],
            Site::Tool => &self.end_effector,
        }
    }
}

impl Chain {
    /// Number of joints (degrees of freedom of the chain).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The label of joint `j` (0-based) in input names and results: the joint's name after
    /// `joint ` (`joint shoulder_pan_joint` for a URDF joint), or `joint N` (N from 1) for a joint
    /// named by its number as DH joints are.
    ///
    /// # Panics
    /// If `j` is not a joint of the chain.
    pub fn joint_label(&self, j: usize) -> String {
        let name = &self.joints[j].name;
        let numbered = format!("joint {}", j + 1);
        if *name == numbered { numbered } else { format!("joint {name}") }
    }

    /// Checks a configuration: its length and that every value is finite.
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::JointCount { expected: self.dof(), found: q.len() });
        }
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(crate::error::invalid(format!("q[{}]", i + 1), "joint values must be finite numbers"));
        }
        Ok(())
    }

    /// Checks a configuration against the joint limits (internal units).
    pub fn check_limits(&self, q: &[f64]) -> Result<()> {
        self.check_q(q)?;
        for (i, (j, &v)) in self.joints.iter().zip(q).enumerate() {
            if let Some((lo, hi)) = j.limits {
                let tol = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
                if v < lo - tol || v > hi + tol {
                    let (value, lower, upper) =
                        (self.value_to_file(i, v), self.value_to_file(i, lo), self.value_to_file(i, hi));
                    return Err(Error::OutsideLimits { joint: i + 1, value, lower, upper });
                }
            }
        }
        Ok(())
    }

    /// Converts joint `i`'s value from the file's unit to internal units.
    pub fn value_from_file(&self, i: usize, v: f64) -> f64 {
        match self.joints[i].kind {
            JointKind::Revolute => self.units.angle.to_rad(v),
            JointKind::Prismatic => v,
        }
    }

    /// Converts joint `i`'s value from internal units to the file's unit.
    pub fn value_to_file(&self, i: usize, v: f64) -> f64 {
        match self.joints[i].kind {
            JointKind::Revolute => self.units.angle.from_rad(v),
            JointKind::Prismatic => v,
        }
    }

    /// Converts a whole configuration from file units to internal units.
    pub fn q_from_file(&self, q: &[f64]) -> Result<Vec<f64>> {
        self.check_q(q)?;
        Ok(q.iter().enumerate().map(|(i, &v)| self.value_from_file(i, v)).collect())
    }

    /// Converts a whole configuration from internal units to file units, for echoing it: each
    /// value is the shortest decimal (at most 15 significant digits) whose conversion back is
    /// exactly the internal value, so that 30° read from a file comes back as 30, not as
    /// 29.999999999999996; a value no such decimal gives is converted as is.
    pub fn q_to_file(&self, q: &[f64]) -> Vec<f64> {
        q.iter()
            .enumerate()
            .map(|(i, &v)| {
                let d = self.value_to_file(i, v);
                if d == 0.0 || !d.is_finite() {
                    return d;
                }
                (1..=15)
                    .filter_map(|digits| format!("{d:.*e}", digits - 1).parse::<f64>().ok())
                    .find(|&r| self.value_from_file(i, r) == v)
                    .unwrap_or(d)
            })
            .collect()
    }

    /// Forward kinematics: the end-effector pose in the world frame. A pure function of `q`.
    ///
    /// # Panics
    /// If `q.len()` differs from [`Chain::dof`]; use [`Chain::check_q`] on untrusted input.
    #[inline]
    pub fn pose(&self, q: &[f64]) -> Iso3 {
        assert_eq!(q.len(), self.joints.len(), "one joint value per joint");
        let mut t = self.base;
        for (j, &v) in self.joints.iter().zip(q) {
            t *= j.transform(v);
        }
        t * self.tool
    }

    /// The frames of every joint and of the end effector, in the world frame.
    ///
    /// # Panics
    /// If `q` does not hold one value per joint ([`Chain::check_q`] says so as an error).
    pub fn frames(&self, q: &[f64]) -> Frames {
        assert_eq!(q.len(), self.joints.len(), "one joint value per joint");
        let mut t = self.base;
        let mut joints = Vec::with_capacity(q.len());
        let mut before = Vec::with_capacity(q.len());
        for (j, &v) in self.joints.iter().zip(q) {
            t *= j.fixed;
            before.push(t);
            t *= j.motion(v);
            joints.push(t);
        }
        Frames { joints, before, end_effector: t * self.tool }
    }

    /// The geometric Jacobian (6×n, rows `[ω; v]`, v of the end-effector origin, world frame).
    ///
    /// Column j: revolute `[z_j; z_j × (p_e − p_j)]`, prismatic `[0; z_j]`, with `z_j`, `p_j`
    /// the axis and origin of joint j's frame.
    pub fn jacobian(&self, q: &[f64]) -> Matrix6xX<f64> {
        let mut jac = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, &mut jac);
        jac
    }

    /// The geometric Jacobian written into `jac` (6×n), without allocating.
    ///
    /// # Panics
    /// If `q` does not hold one value per joint ([`Chain::check_q`]) or `jac` has not one column
    /// per joint.
    pub fn jacobian_into(&self, q: &[f64], jac: &mut Matrix6xX<f64>) {
        assert_eq!(q.len(), self.joints.len(), "one joint value per joint");
        assert_eq!(jac.ncols(), self.joints.len(), "one Jacobian column per joint");
        // First pass: joint axes and origins; store them in the columns, finish once p_e is known.
        let mut t = self.base;
        for (c, (j, &v)) in self.joints.iter().zip(q).enumerate() {
            t *= j.transform(v);
            let z = t.rotation * Vector3::z();
            let p = t.translation.vector;
            let mut col = jac.column_mut(c);
            col.fixed_rows_mut::<3>(0).copy_from(&z);
            col.fixed_rows_mut::<3>(3).copy_from(&p);
        }
        let pe = (t * self.tool).translation.vector;
        for (c, j) in self.joints.iter().enumerate() {
            let mut col = jac.column_mut(c);
            let z = Vector3::new(col[0], col[1], col[2]);
            let p = Vector3::new(col[3], col[4], col[5]);
            match j.kind {
                JointKind::Revolute => {
                    let v = z.cross(&(pe - p));
                    col.fixed_rows_mut::<3>(3).copy_from(&v);
                }
                JointKind::Prismatic => {
                    col.fixed_rows_mut::<3>(3).copy_from(&z);
                    col.fixed_rows_mut::<3>(0).fill(0.0);
                }
            }
        }
    }

    /// The translational Jacobian (3×n): the last three rows of the geometric Jacobian.
    pub fn translational_jacobian(&self, q: &[f64]) -> Matrix3xX<f64> {
        self.jacobian(q).fixed_rows::<3>(3).into_owned()
    }

    /// Position of the end-effector origin.
    pub fn position(&self, q: &[f64]) -> Point3<f64> {
        Point3::from(self.pose(q).translation.vector)
    }

    /// An upper bound of the chain's reach: the sum of the lengths of every fixed offset and the
    /// largest travel of every prismatic joint. Used to scale tolerances.
    pub fn reach(&self) -> f64 {
        let mut r: f64 = self.joints.iter().map(|j| j.fixed.translation.vector.norm()).sum();
        r += self.tool.translation.vector.norm();
        for j in &self.joints {
            if j.kind == JointKind::Prismatic {
                r += j.limits.map_or(0.0, |(lo, hi)| lo.abs().max(hi.abs()));
            }
        }
        r.max(f64::MIN_POSITIVE)
    }
}

/// Singular values of a matrix with more columns than rows or square, largest first.
fn singular_values(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let mut s: Vec<f64> = m.singular_values().iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    s
}

/// Which Jacobian a dexterity measure is computed from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum JacobianKind {
    /// The 3×n translational Jacobian (default: its entries share one unit).
    #[default]
    Translational,
    /// The 6×n geometric Jacobian (mixes angle and length units: depends on the length unit).
    Geometric,
}

/// Condition number, local dexterity and manipulability at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dexterity {
    /// The Jacobian used.
    pub jacobian: JacobianKind,
    /// κ = σ_max/σ_min over the min(rows, n) singular values (∞ when singular).
    pub condition_number: f64,
    /// Local dexterity 1/κ ∈ [0, 1] (fuzzy paper Fig. 8); 0 at a singular configuration.
    pub dexterity: f64,
    /// Yoshikawa's manipulability √det(J Jᵀ) (the product of the singular values).
    pub manipulability: f64,
}

impl Chain {
    /// Condition number κ(J), local dexterity 1/κ(J) and manipulability of the chosen Jacobian.
    pub fn dexterity(&self, q: &[f64], kind: JacobianKind) -> Dexterity {
        let j6 = self.jacobian(q);
        let m = match kind {
            JacobianKind::Translational => nalgebra::DMatrix::from_fn(3, self.dof(), |r, c| j6[(r + 3, c)]),
            JacobianKind::Geometric => nalgebra::DMatrix::from_fn(6, self.dof(), |r, c| j6[(r, c)]),
        };
        let rows = m.nrows();
        let mut s = singular_values(&m);
        s.resize(rows, 0.0); // fewer joints than rows: the missing singular values are zero
        let (max, min) = (s[0], s[rows - 1]);
        let manipulability = s.iter().product();
        let (condition_number, dexterity) =
            if max <= 0.0 || min <= max * 1e-14 { (f64::INFINITY, 0.0) } else { (max / min, min / max) };
        Dexterity { jacobian: kind, condition_number, dexterity, manipulability }
    }
}
