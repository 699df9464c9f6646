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

/// A joint whose value follows another joint's (a URDF `<mimic>`, ROS's joint coupling):
/// `q_joint = multiplier · q_master + offset`, internal units (radians, the chain's length unit).
///
/// The joint is physical — it has its own frame, clearance and origin — but no variable of its
/// own: one value of the master drives both. Configurations given by a user hold the
/// independent joints' values only ([`Chain::q_from_file`]); the chain's functions of `q`
/// ([`Chain::pose`], [`Chain::frames`], the error models) take every joint's value, the derived
/// ones included ([`Chain::expand`] builds them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// The coupled joint (0-based index into [`Chain::joints`]).
    pub joint: usize,
    /// The joint it follows (0-based), an independent joint of the chain.
    pub master: usize,
    /// `∂q_joint / ∂q_master` (its unit is the joint's unit over the master's).
    pub multiplier: f64,
    /// `q_joint` at `q_master = 0`, in the joint's unit.
    pub offset: f64,
}

impl Mimic {
    /// The coupled joint's value for the master's value `master`.
    #[inline]
    pub fn value(&self, master: f64) -> f64 {
        self.multiplier * master + self.offset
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
    /// The joints whose value follows another's ([`Mimic`]), by ascending joint; empty when every
    /// joint is independent (always for DH chains).
    pub mimics: Vec<Mimic>,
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
    /// Number of joints, coupled ones included: the length of the configurations the chain's
    /// functions of `q` take ([`Chain::pose`], [`Chain::frames`], the error models). Without
    /// [`Chain::mimics`] it is the number of degrees of freedom; with them,
    /// [`Chain::independent_dof`] is.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The coupling of joint `j` (0-based) to its master, if it mimics one.
    pub fn mimic_of(&self, j: usize) -> Option<&Mimic> {
        self.mimics.iter().find(|m| m.joint == j)
    }

    /// The independent joints (0-based, base to tip): every joint that mimics no other. A
    /// configuration given by a user has one value for each of them.
    pub fn independent_joints(&self) -> Vec<usize> {
        (0..self.joints.len()).filter(|&j| self.mimic_of(j).is_none()).collect()
    }

    /// Number of independent joints: the degrees of freedom, the length of a configuration in
    /// files and on the command line, the columns of [`Chain::jacobian`].
    pub fn independent_dof(&self) -> usize {
        self.joints.len() - self.mimics.len()
    }

    /// Every joint's value from the independent joints' values `qi` (internal units), each
    /// coupled joint at `multiplier · q_master + offset` ([`Mimic`]).
    ///
    /// # Panics
    /// If `qi` has not one value per independent joint.
    pub fn expand(&self, qi: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; self.joints.len()];
        self.expand_into(qi, &mut q);
        q
    }

    /// [`Chain::expand`] into `q` (one value per joint), without allocating.
    ///
    /// # Panics
    /// If `qi` has not one value per independent joint or `q` not one per joint.
    pub fn expand_into(&self, qi: &[f64], q: &mut [f64]) {
        assert_eq!(qi.len(), self.independent_dof(), "one value per independent joint");
        assert_eq!(q.len(), self.joints.len(), "one value per joint");
        if self.mimics.is_empty() {
            q.copy_from_slice(qi);
            return;
        }
        let mut k = 0;
        for (j, v) in q.iter_mut().enumerate() {
            if self.mimic_of(j).is_none() {
                *v = qi[k];
                k += 1;
            }
        }
        for m in &self.mimics {
            q[m.joint] = m.value(q[m.master]);
        }
    }

    /// The independent joints' values of a configuration `q` of every joint (the inverse of
    /// [`Chain::expand`]).
    ///
    /// # Panics
    /// If `q` has not one value per joint.
    pub fn independent_q(&self, q: &[f64]) -> Vec<f64> {
        assert_eq!(q.len(), self.joints.len(), "one value per joint");
        q.iter().enumerate().filter(|(j, _)| self.mimic_of(*j).is_none()).map(|(_, &v)| v).collect()
    }

    /// The columns of a Jacobian with one column per joint (`full`, 6×[`Chain::dof`]) combined into
    /// one per independent joint (`out`, 6×[`Chain::independent_dof`]) by the chain rule: a
    /// coupled joint's column, times its multiplier, adds to its master's,
    /// `J_master += multiplier · J_mimic` (`∂p/∂q_master = J_master + Σ multiplier · J_mimic`).
    ///
    /// # Panics
    /// If the matrices have not those numbers of columns.
    pub fn combine_columns(&self, full: &Matrix6xX<f64>, out: &mut Matrix6xX<f64>) {
        assert_eq!(full.ncols(), self.joints.len(), "one column per joint");
        assert_eq!(out.ncols(), self.independent_dof(), "one column per independent joint");
        if self.mimics.is_empty() {
            out.copy_from(full);
            return;
        }
        let mut column = vec![0; self.joints.len()];
        let mut k = 0;
        for (j, c) in column.iter_mut().enumerate() {
            if self.mimic_of(j).is_none() {
                *c = k;
                out.column_mut(k).copy_from(&full.column(j));
                k += 1;
            }
        }
        for m in &self.mimics {
            out.column_mut(column[m.master]).axpy(m.multiplier, &full.column(m.joint), 1.0);
        }
    }

    /// The range of values of independent joint `j` (0-based joint index) that keeps it and every
    /// joint coupled to it within their limits: its own limits intersected with those of each
    /// mimic mapped back through `(q − offset) / multiplier`; `None` when nothing limits it.
    /// An empty range (lower > upper) means no value does.
    pub fn independent_limits(&self, j: usize) -> Option<(f64, f64)> {
        let mut range = self.joints[j].limits;
        for m in self.mimics.iter().filter(|m| m.master == j) {
            let Some((lo, hi)) = self.joints[m.joint].limits else { continue };
            let (a, b) = ((lo - m.offset) / m.multiplier, (hi - m.offset) / m.multiplier);
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            range = Some(match range {
                Some((l, h)) => (l.max(a), h.min(b)),
                None => (a, b),
            });
        }
        range
    }

    /// Whether turning independent joint `j` by a whole turn leaves every pose as it is: a
    /// revolute joint all of whose mimics are revolute with integer multipliers.
    pub fn is_periodic(&self, j: usize) -> bool {
        self.joints[j].kind == JointKind::Revolute
            && self
                .mimics
                .iter()
                .filter(|m| m.master == j)
                .all(|m| self.joints[m.joint].kind == JointKind::Revolute && m.multiplier.fract() == 0.0)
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

    /// Checks a configuration of every joint (internal units): its length, that every value is
    /// finite, and that each coupled joint has its derived value ([`Mimic`], to 1e-9 relative).
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::JointCount { expected: self.dof(), found: q.len() });
        }
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(crate::error::invalid(format!("q[{}]", i + 1), "joint values must be finite numbers"));
        }
        for m in &self.mimics {
            let want = m.value(q[m.master]);
            if (q[m.joint] - want).abs() > 1e-9 * (1.0 + want.abs()) {
                return Err(crate::error::invalid(
                    format!("q[{}]", m.joint + 1),
                    format!(
                        "joint `{}` mimics joint `{}`: its value is {} · q_master + {} = {want}, not {} (build a \
                         configuration from the independent joints' values with `Chain::expand`)",
                        self.joints[m.joint].name, self.joints[m.master].name, m.multiplier, m.offset, q[m.joint]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Checks a configuration against the joint limits (internal units); a coupled joint's
    /// derived value is checked against its own limits too, naming it and its master.
    pub fn check_limits(&self, q: &[f64]) -> Result<()> {
        self.check_q(q)?;
        for (i, (j, &v)) in self.joints.iter().zip(q).enumerate() {
            if let Some((lo, hi)) = j.limits {
                let tol = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
                if v < lo - tol || v > hi + tol {
                    let (value, lower, upper) =
                        (self.value_to_file(i, v), self.value_to_file(i, lo), self.value_to_file(i, hi));
                    if let Some(m) = self.mimic_of(i) {
                        let master = &self.joints[m.master].name;
                        return Err(crate::error::input(
                            format!("joint `{}`", j.name),
                            format!(
                                "it mimics joint `{master}`, whose value {} makes it {value}, outside its limits \
                                 [{lower}, {upper}] (file units): give `{master}` a value that keeps both within \
                                 their limits",
                                self.value_to_file(m.master, q[m.master])
                            ),
                        ));
                    }
                    if !self.mimics.is_empty() {
                        // joint numbers of the chain are not positions in a configuration here
                        return Err(crate::error::input(
                            format!("joint `{}`", j.name),
                            format!("value {value} is outside its limits [{lower}, {upper}] (file units)"),
                        ));
                    }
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

    /// Converts a configuration as files and the command line give it — one value per
    /// independent joint ([`Chain::independent_joints`]), file units — into every joint's value in
    /// internal units, the coupled joints' derived ([`Chain::expand`]).
    pub fn q_from_file(&self, q: &[f64]) -> Result<Vec<f64>> {
        let ind = self.independent_joints();
        if q.len() != ind.len() && !self.mimics.is_empty() {
            let names: Vec<&str> = ind.iter().map(|&j| self.joints[j].name.as_str()).collect();
            let coupled: Vec<&str> = self.mimics.iter().map(|m| self.joints[m.joint].name.as_str()).collect();
            return Err(crate::error::input(
                "q",
                format!(
                    "expected {} joint values, one per independent joint {names:?}, found {}: the joints {coupled:?} \
                     mimic others and take their derived values",
                    ind.len(),
                    q.len()
                ),
            ));
        }
        if q.len() != ind.len() {
            return Err(Error::JointCount { expected: ind.len(), found: q.len() });
        }
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(crate::error::invalid(format!("q[{}]", i + 1), "joint values must be finite numbers"));
        }
        let qi: Vec<f64> = ind.iter().zip(q).map(|(&i, &v)| self.value_from_file(i, v)).collect();
        let full = self.expand(&qi);
        if let Some(j) = full.iter().position(|v| !v.is_finite()) {
            return Err(crate::error::invalid(
                format!("joint `{}`", self.joints[j].name),
                "its derived value (multiplier × its master's value + offset) is not finite",
            ));
        }
        Ok(full)
    }

    /// Converts a configuration of every joint (internal units) into the values files and the
    /// command line give — the independent joints' ([`Chain::independent_joints`]), file units —
    /// for echoing it: each value is the shortest decimal (at most 15 significant digits) whose
    /// conversion back is exactly the internal value, so that 30° read from a file comes back as
    /// 30, not as 29.999999999999996; a value no such decimal gives is converted as is.
    pub fn q_to_file(&self, q: &[f64]) -> Vec<f64> {
        q.iter().enumerate().filter(|(i, _)| self.mimic_of(*i).is_none()).map(|(i, &v)| self.echo(i, v)).collect()
    }

    /// Every joint's value in file units, the coupled joints' included (for listing the derived
    /// values next to [`Chain::q_to_file`]'s), each echoed as there.
    pub fn all_q_to_file(&self, q: &[f64]) -> Vec<f64> {
        q.iter().enumerate().map(|(i, &v)| self.echo(i, v)).collect()
    }

    /// Joint `i`'s value `v` in file units, as the shortest decimal that converts back to `v`.
    fn echo(&self, i: usize, v: f64) -> f64 {
        let d = self.value_to_file(i, v);
        if d == 0.0 || !d.is_finite() {
            return d;
        }
        (1..=15)
            .filter_map(|digits| format!("{d:.*e}", digits - 1).parse::<f64>().ok())
            .find(|&r| self.value_from_file(i, r) == v)
            .unwrap_or(d)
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

    /// The geometric Jacobian with respect to the independent joints' values (6×n with n =
    /// [`Chain::independent_dof`], rows `[ω; v]`, v of the end-effector origin, world frame), at
    /// the configuration `q` of every joint.
    ///
    /// Column j: revolute `[z_j; z_j × (p_e − p_j)]`, prismatic `[0; z_j]`, with `z_j`, `p_j`
    /// the axis and origin of joint j's frame; a coupled joint's column adds to its master's
    /// times the multiplier ([`Chain::combine_columns`]).
    pub fn jacobian(&self, q: &[f64]) -> Matrix6xX<f64> {
        let mut jac = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, &mut jac);
        if self.mimics.is_empty() {
            return jac;
        }
        let mut out = Matrix6xX::zeros(self.independent_dof());
        self.combine_columns(&jac, &mut out);
        out
    }

    /// The geometric Jacobian with one column per joint, coupled joints included (6×[`Chain::dof`]),
    /// written into `jac` without allocating; [`Chain::combine_columns`] turns it into
    /// [`Chain::jacobian`].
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

    /// The translational Jacobian (3×n): the last three rows of [`Chain::jacobian`].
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
    /// Condition number κ(J), local dexterity 1/κ(J) and manipulability of the chosen Jacobian
    /// (with respect to the independent joints, [`Chain::jacobian`]).
    pub fn dexterity(&self, q: &[f64], kind: JacobianKind) -> Dexterity {
        let j6 = self.jacobian(q);
        let m = match kind {
            JacobianKind::Translational => nalgebra::DMatrix::from_fn(3, j6.ncols(), |r, c| j6[(r + 3, c)]),
            JacobianKind::Geometric => nalgebra::DMatrix::from_fn(6, j6.ncols(), |r, c| j6[(r, c)]),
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
