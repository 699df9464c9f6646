//! Chains from URDF files (urdf-rs): revolute, continuous, prismatic and fixed joints between a
//! named base link and a named tip link.
//!
//! The URDF is in metres and radians, as its specification says; lengths are scaled into the
//! study's length unit. Each movable joint's motion is put about the local z axis: its fixed
//! transform is `origin · A`, where `A` is the smallest rotation taking z onto the joint axis
//! (a half turn about x for an axis along −z), and `A⁻¹` starts the next fixed transform. The
//! joint frame — where a clearance screw acts — is therefore the child frame turned by `A`: its
//! z is the joint axis and its x (γ = 0 of the clearance model) is `A · e_x`.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use super::chain::{Chain, Joint, JointKind};
use crate::error::{Error, Result};
use crate::se3::{Iso3, rpy};
use crate::units::Units;

fn urdf_error(path: &Path, message: impl Into<String>) -> Error {
    Error::Urdf { path: path.to_owned(), message: message.into() }
}

/// The smallest rotation taking `e_z` onto the unit vector `axis`.
fn align_z(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::z(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
}

/// Reads a URDF file and builds the chain from `base_link` to `tip_link`.
pub fn chain_from_urdf(path: &Path, base_link: &str, tip_link: &str, units: Units) -> Result<Chain> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_owned(), source })?;
    let robot = urdf_rs::read_from_string(&text).map_err(|e| urdf_error(path, e.to_string()))?;
    chain_from_urdf_robot(&robot, path, base_link, tip_link, units)
}

/// Builds the chain from `base_link` to `tip_link` of a parsed URDF robot.
pub fn chain_from_urdf_robot(
    robot: &urdf_rs::Robot,
    path: &Path,
    base_link: &str,
    tip_link: &str,
    units: Units,
) -> Result<Chain> {
    let has_link = |name: &str| robot.links.iter().any(|l| l.name == name);
    for (what, name) in [("base_link", base_link), ("tip_link", tip_link)] {
        if !has_link(name) {
            let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
            return Err(urdf_error(
                path,
                format!("{what} `{name}` is not a link of the file; its links are {names:?}"),
            ));
        }
    }
    let by_child: HashMap<&str, &urdf_rs::Joint> = robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    // Walk up from the tip to the base.
    let mut path_joints = Vec::new();
    let mut link = tip_link;
    while link != base_link {
        let Some(j) = by_child.get(link) else {
            return Err(urdf_error(
                path,
                format!("link `{tip_link}` does not descend from `{base_link}`: pick a base link above the tip"),
            ));
        };
        path_joints.push(*j);
        link = j.parent.link.as_str();
        if path_joints.len() > robot.joints.len() {
            return Err(urdf_error(path, "the joints form a loop"));
        }
    }
    path_joints.reverse();
    let scale = units.length.per_metre();
    let mut pending = Iso3::identity();
    let mut joints = Vec::new();
    for j in path_joints {
        let o = &j.origin;
        if o.xyz.iter().chain(o.rpy.iter()).any(|v| !v.is_finite()) {
            return Err(urdf_error(path, format!("joint `{}` has a non-finite origin", j.name)));
        }
        let origin = Iso3::from_parts(
            Translation3::new(o.xyz[0] * scale, o.xyz[1] * scale, o.xyz[2] * scale),
            rpy(o.rpy[0], o.rpy[1], o.rpy[2]),
        );
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                pending *= origin;
                continue;
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            ref other => {
                return Err(urdf_error(
                    path,
                    format!(
                        "joint `{}` is of type {other:?}; kinrel takes revolute, continuous, prismatic and fixed joints",
                        j.name
                    ),
                ));
            }
        };
        let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        let norm = axis.norm();
        if !norm.is_finite() || norm < 1e-12 {
            return Err(urdf_error(path, format!("joint `{}` has a zero or non-finite axis", j.name)));
        }
        let align = align_z(&(axis / norm));
        let limits = if j.joint_type == urdf_rs::JointType::Continuous {
            None
        } else {
            let (lo, hi) = (j.limit.lower, j.limit.upper);
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(urdf_error(
                    path,
                    format!("joint `{}` has limits [{lo}, {hi}]: write lower ≤ upper", j.name),
                ));
            }
            if lo == hi {
                return Err(urdf_error(
                    path,
                    format!(
                        "joint `{}` is {:?} but its limits are [{lo}, {hi}] (no <limit lower=… upper=…> given?): \
                         give its limits, or make it `continuous` or `fixed`",
                        j.name, j.joint_type
                    ),
                ));
            }
            let s = if kind == JointKind::Prismatic { scale } else { 1.0 };
            // URDF 1.2: an omitted lower/upper is no limit on that side (read as ∓∞). kinrel's
            // limits are two-sided: a joint open on either side is taken as unlimited.
            if lo.is_infinite() || hi.is_infinite() { None } else { Some((lo * s, hi * s)) }
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            fixed: pending * origin * Iso3::from_parts(Translation3::identity(), align),
            limits,
        });
        pending = Iso3::from_parts(Translation3::identity(), align.inverse());
    }
    if joints.is_empty() {
        return Err(urdf_error(path, format!("no movable joint between `{base_link}` and `{tip_link}`")));
    }
    Ok(Chain {
        name: robot.name.clone(),
        units,
        base: Iso3::identity(),
        joints,
        tool: pending,
        link_parameters: Vec::new(),
    })
}
