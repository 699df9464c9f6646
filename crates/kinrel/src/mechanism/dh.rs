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

use serde::{Deserialize, Serialize};

use super::chain::{Chain, Dimension, Joint, JointKind, LinkParameter, Site};
use crate::se3::{Iso3, Twist, adjoint, rot_x, rot_z, trans_x, trans_z};
use crate::units::Units;

/// The DH convention of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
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
    match convention {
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
            let tail = match tool {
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
            };
            Chain { name: name.to_owned(), units, base, joints: out, tool: tail, link_parameters: params }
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
            let tail = match tool {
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
            };
            Chain { name: name.to_owned(), units, base, joints: out, tool: tail, link_parameters: params }
        }
    }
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
