//! Chains from Denavit–Hartenberg tables, standard or modified (Craig).
//!
//! - Standard: `T_i = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)`; joint i turns about z_{i−1}.
//! - Modified: `S_k = Rx(α_{k−1}) · Tx(a_{k−1}) · Rz(θ_k) · Tz(d_k)`; frame {k}'s z is joint k's axis.
//!
//! The joint value adds to `θ` (revolute) or `d` (prismatic); the row's own `θ`/`d` is the
//! constant offset. A row without a joint variable is the fixed tool transform. Every DH
//! parameter becomes a [`LinkParameter`]: its deviation is an exact elementary displacement
//! (about/along x or z) at a site of the chain, found by the identities
//! `Rz(θ+δ)Tz(d+ε) = Rz(θ)Tz(d)·Rz(δ)Tz(ε)` and `Tx(a+ε)Rx(α+δ) = Tx(a)Rx(α)·Tx(ε)Rx(δ)`,
//! moved to the end of a fixed transform `L·R` by the adjoint of `R⁻¹`.

use super::chain::{Chain, Dimension, Joint, JointKind, LinkParameter, Site};
use crate::error::{Result, input};
use crate::se3::{Iso3, Twist, adjoint, rot_x, rot_z, trans_x, trans_z};
use crate::units::Units;

/// The DH convention of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum DhConvention {
    /// Standard (distal) DH: `Rz(θ) Tz(d) Tx(a) Rx(α)`.
    Standard,
    /// Modified (proximal, Craig) DH: `Rx(α) Tx(a) Rz(θ) Tz(d)`.
    Modified,
}

/// One DH row, in internal units (angles in radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhRow {
    /// Twist angle α (standard: α_i; modified: α_{k−1}).
    pub alpha: f64,
    /// Link length a (standard: a_i; modified: a_{k−1}).
    pub a: f64,
    /// Offset d (prismatic: the constant added to the joint value).
    pub d: f64,
    /// Angle θ (revolute: the constant added to the joint value).
    pub theta: f64,
}

impl DhRow {
    /// Every parameter zero (for struct-update syntax: `DhRow { a: 0.3, ..DhRow::ZERO }`).
    pub const ZERO: Self = Self { alpha: 0.0, a: 0.0, d: 0.0, theta: 0.0 };
}

/// A joint row of a DH table.
#[derive(Debug, Clone, PartialEq)]
pub struct DhJoint {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The row's parameters.
    pub row: DhRow,
    /// Joint limits, internal units.
    pub limits: Option<(f64, f64)>,
}

const EX_ROT: Twist = Twist::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
const EX_TRANS: Twist = Twist::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
const EZ_ROT: Twist = Twist::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
const EZ_TRANS: Twist = Twist::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0);

fn z_part(r: &DhRow) -> Iso3 {
    rot_z(r.theta) * trans_z(r.d)
}

fn x_part_standard(r: &DhRow) -> Iso3 {
    trans_x(r.a) * rot_x(r.alpha)
}

fn x_part_modified(r: &DhRow) -> Iso3 {
    rot_x(r.alpha) * trans_x(r.a)
}

/// A link parameter whose elementary twist acts between `L` and `R` of a fixed product `L·R`
/// that ends at `site`: the twist moved to the end is `adj(R⁻¹) ξ`.
fn param(name: String, site: Site, right: &Iso3, twist: Twist, nominal: f64, dimension: Dimension) -> LinkParameter {
    LinkParameter { name, site, twist: adjoint(&right.inverse()) * twist, nominal, dimension }
}

/// A joint row of [`DhBuilder`]: its kind, parameters and limits, in the builder's units.
type BuilderRow = (JointKind, DhRow, Option<(f64, f64)>);

/// A checked builder of a chain from DH rows given in the builder's units: angles (`alpha`,
/// `theta`, revolute limits) in `units.angle`, lengths (`a`, `d`, prismatic limits) in
/// `units.length`. The study parser builds its DH robots with it.
///
/// # Examples
/// The SOFM paper's 6-DOF arm (Table 1, standard DH, mm and degrees):
/// ```
/// use kinrel::mechanism::{DhBuilder, DhConvention, DhRow};
/// use kinrel::units::Units;
///
/// let mut b = DhBuilder::new(DhConvention::Standard, Units::MM_DEG).name("sofm arm");
/// for (a, d, alpha) in [(40.0, 330.0, -90.0), (315.0, 0.0, 0.0), (70.0, 0.0, -90.0),
///                       (0.0, 310.0, 90.0), (0.0, 0.0, -90.0), (0.0, 70.0, 0.0)] {
///     b = b.revolute(DhRow { a, d, alpha, theta: 0.0 }).limits(-180.0, 180.0);
/// }
/// let chain = b.build()?;
/// assert_eq!(chain.dof(), 6);
/// # Ok::<(), kinrel::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DhBuilder {
    name: String,
    units: Units,
    convention: DhConvention,
    joints: Vec<BuilderRow>,
    tool: Option<DhRow>,
    base: Iso3,
    limits_without_joint: bool,
}

impl DhBuilder {
    /// An empty table in `convention`, with its values in `units`.
    pub fn new(convention: DhConvention, units: Units) -> Self {
        Self {
            name: "robot".to_owned(),
            units,
            convention,
            joints: Vec::new(),
            tool: None,
            base: Iso3::identity(),
            limits_without_joint: false,
        }
    }

    /// The chain's name (`robot` by default).
    pub fn name(mut self, name: &str) -> Self {
        name.clone_into(&mut self.name);
        self
    }

    /// Adds a revolute joint; its value adds to the row's `theta`.
    pub fn revolute(mut self, row: DhRow) -> Self {
        self.joints.push((JointKind::Revolute, row, None));
        self
    }

    /// Adds a prismatic joint; its value adds to the row's `d`.
    pub fn prismatic(mut self, row: DhRow) -> Self {
        self.joints.push((JointKind::Prismatic, row, None));
        self
    }

    /// Adds a joint of `kind`.
    pub fn joint(mut self, kind: JointKind, row: DhRow) -> Self {
        self.joints.push((kind, row, None));
        self
    }

    /// Limits `[lower, upper]` of the last joint added (an angle or a length as the joint is);
    /// with no joint yet, [`DhBuilder::build`] refuses them.
    pub fn limits(mut self, lower: f64, upper: f64) -> Self {
        match self.joints.last_mut() {
            Some(j) => j.2 = Some((lower, upper)),
            None => self.limits_without_joint = true,
        }
        self
    }

    /// The fixed last row, without a joint variable.
    pub fn tool(mut self, row: DhRow) -> Self {
        self.tool = Some(row);
        self
    }

    /// The fixed transform of the first frame in the world (internal units).
    pub fn base(mut self, base: Iso3) -> Self {
        self.base = base;
        self
    }

    /// The chain, in internal units (radians).
    ///
    /// # Errors
    /// [`crate::Error::Input`] naming the row and parameter (`joint 3 alpha`, `tool d`,
    /// `joint 2 limits`): no joint, a number that is not finite, or limits with lower > upper.
    pub fn build(self) -> Result<Chain> {
        if self.limits_without_joint {
            return Err(input("limits", "limits were given before any joint: call `limits` after the joint's row"));
        }
        if self.joints.is_empty() {
            return Err(input("joints", "the robot has no joints: give at least one DH row with a joint variable"));
        }
        if self.joints.len() > super::chain::MAX_JOINTS {
            return Err(input(
                "joints",
                format!(
                    "the robot has {} joints, more than the {} kinrel analyses: model the arm of interest (fixed \
                     rows can be folded into the tool or the base)",
                    self.joints.len(),
                    super::chain::MAX_JOINTS
                ),
            ));
        }
        let angle = self.units.angle;
        let row = |label: &str, r: &DhRow| -> Result<DhRow> {
            for (name, v) in [("alpha", r.alpha), ("a", r.a), ("d", r.d), ("theta", r.theta)] {
                if !v.is_finite() {
                    return Err(input(format!("{label} {name}"), format!("{v} is not a finite number")));
                }
                if matches!(name, "a" | "d") && v.abs() > super::chain::MAX_LENGTH {
                    return Err(input(
                        format!("{label} {name}"),
                        format!(
                            "{v:e} is larger than {:e}: poses and their errors (which multiply lengths) would overflow \
                             to non-finite numbers; check the length and the length unit",
                            super::chain::MAX_LENGTH
                        ),
                    ));
                }
            }
            Ok(DhRow { alpha: angle.to_rad(r.alpha), a: r.a, d: r.d, theta: angle.to_rad(r.theta) })
        };
        let mut joints = Vec::with_capacity(self.joints.len());
        for (i, (kind, r, limits)) in self.joints.iter().enumerate() {
            let label = format!("joint {}", i + 1);
            let r = row(&label, r)?;
            let limits = match *limits {
                None => None,
                Some((lo, hi)) => {
                    let name = format!("{label} limits");
                    if let Some(v) = [lo, hi].into_iter().find(|v| !v.is_finite()) {
                        return Err(input(name, format!("{v} is not a finite number")));
                    }
                    if lo > hi {
                        return Err(input(
                            name,
                            format!("lower limit {lo} is above upper limit {hi}: write [lower, upper]"),
                        ));
                    }
                    Some(match kind {
                        JointKind::Revolute => (angle.to_rad(lo), angle.to_rad(hi)),
                        JointKind::Prismatic => (lo, hi),
                    })
                }
            };
            joints.push(DhJoint { kind: *kind, row: r, limits });
        }
        let tool = self.tool.as_ref().map(|t| row("tool", t)).transpose()?;
        Ok(chain_from_dh(&self.name, self.units, self.convention, &joints, tool, self.base))
    }
}

/// Builds a chain from a DH table.
///
/// `joints` are the rows with a joint variable, `tool` the optional last row without one, `base`
/// the fixed transform of the first frame in the world.
pub fn chain_from_dh(
    name: &str,
    units: Units,
    convention: DhConvention,
    joints: &[DhJoint],
    tool: Option<DhRow>,
    base: Iso3,
) -> Chain {
    let n = joints.len();
    let mut out = Vec::with_capacity(n);
    let mut params = Vec::new();
    let id = Iso3::identity();
    let tail = match convention {
        DhConvention::Standard => {
            // F_i = X_{i−1} · Z_i, X_0 = I; tail = X_n · (tool row).
            for (i, jr) in joints.iter().enumerate() {
                let z = z_part(&jr.row);
                let xprev = if i == 0 { id } else { x_part_standard(&joints[i - 1].row) };
                out.push(Joint {
                    name: format!("joint {}", i + 1),
                    kind: jr.kind,
                    fixed: xprev * z,
                    limits: jr.limits,
                });
                let k = i + 1;
                let r = &jr.row;
                params.push(param(format!("theta{k}"), Site::AfterMotion(i), &id, EZ_ROT, r.theta, Dimension::Angle));
                params.push(param(format!("d{k}"), Site::AfterMotion(i), &id, EZ_TRANS, r.d, Dimension::Length));
                // X_i ends where F_{i+1}'s Z part begins, or where the tail's tool row begins.
                let (site, right) = if i + 1 < n {
                    (Site::BeforeMotion(i + 1), z_part(&joints[i + 1].row))
                } else {
                    (Site::Tool, tool.map_or(id, |t| z_part(&t) * x_part_standard(&t)))
                };
                params.push(param(format!("a{k}"), site, &right, EX_TRANS, r.a, Dimension::Length));
                params.push(param(format!("alpha{k}"), site, &right, EX_ROT, r.alpha, Dimension::Angle));
            }
            let last_x = joints.last().map_or(id, |j| x_part_standard(&j.row));
            match tool {
                Some(t) => {
                    let k = n + 1;
                    let xt = x_part_standard(&t);
                    params.push(param(format!("theta{k}"), Site::Tool, &xt, EZ_ROT, t.theta, Dimension::Angle));
                    params.push(param(format!("d{k}"), Site::Tool, &xt, EZ_TRANS, t.d, Dimension::Length));
                    params.push(param(format!("a{k}"), Site::Tool, &id, EX_TRANS, t.a, Dimension::Length));
                    params.push(param(format!("alpha{k}"), Site::Tool, &id, EX_ROT, t.alpha, Dimension::Angle));
                    last_x * z_part(&t) * xt
                }
                None => last_x,
            }
        }
        DhConvention::Modified => {
            // F_k = X_k · Z_k with the row's own α_{k−1}, a_{k−1}; tail = tool row.
            for (i, jr) in joints.iter().enumerate() {
                let r = &jr.row;
                let z = z_part(r);
                out.push(Joint {
                    name: format!("joint {}", i + 1),
                    kind: jr.kind,
                    fixed: x_part_modified(r) * z,
                    limits: jr.limits,
                });
                let k = i + 1;
                params.push(param(
                    format!("alpha{}", k - 1),
                    Site::BeforeMotion(i),
                    &z,
                    EX_ROT,
                    r.alpha,
                    Dimension::Angle,
                ));
                params.push(param(format!("a{}", k - 1), Site::BeforeMotion(i), &z, EX_TRANS, r.a, Dimension::Length));
                params.push(param(format!("theta{k}"), Site::AfterMotion(i), &id, EZ_ROT, r.theta, Dimension::Angle));
                params.push(param(format!("d{k}"), Site::AfterMotion(i), &id, EZ_TRANS, r.d, Dimension::Length));
            }
            match tool {
                Some(t) => {
                    let k = n + 1;
                    let z = z_part(&t);
                    params.push(param(format!("alpha{}", k - 1), Site::Tool, &z, EX_ROT, t.alpha, Dimension::Angle));
                    params.push(param(format!("a{}", k - 1), Site::Tool, &z, EX_TRANS, t.a, Dimension::Length));
                    params.push(param(format!("theta{k}"), Site::Tool, &id, EZ_ROT, t.theta, Dimension::Angle));
                    params.push(param(format!("d{k}"), Site::Tool, &id, EZ_TRANS, t.d, Dimension::Length));
                    x_part_modified(&t) * z
                }
                None => id,
            }
        }
    };
    Chain { name: name.to_owned(), units, base, joints: out, tool: tail, link_parameters: params, mimics: Vec::new() }
}

/// The homogeneous transform of one DH row at joint value `q` (added to θ or d), written out by
/// hand from the textbook matrices: an independent reference for tests.
pub fn dh_matrix(convention: DhConvention, kind: Option<JointKind>, row: &DhRow, q: f64) -> nalgebra::Matrix4<f64> {
    let (theta, d) = match kind {
        Some(JointKind::Revolute) => (row.theta + q, row.d),
        Some(JointKind::Prismatic) => (row.theta, row.d + q),
        None => (row.theta, row.d),
    };
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = row.alpha.sin_cos();
    let a = row.a;
    match convention {
        DhConvention::Standard => nalgebra::Matrix4::new(
            ct,
            -st * ca,
            st * sa,
            a * ct, //
            st,
            ct * ca,
            -ct * sa,
            a * st, //
            0.0,
            sa,
            ca,
            d, //
            0.0,
            0.0,
            0.0,
            1.0,
        ),
        DhConvention::Modified => nalgebra::Matrix4::new(
            ct,
            -st,
            0.0,
            a, //
            st * ca,
            ct * ca,
            -sa,
            -sa * d, //
            st * sa,
            ct * sa,
            ca,
            ca * d, //
            0.0,
            0.0,
            0.0,
            1.0,
        ),
    }
}
