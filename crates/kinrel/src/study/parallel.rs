//! The `[parallel]` section: an identical-limb parallel manipulator whose limb is `[robot]`
//! (fuzzy paper §3.2.2), validated into [`Parallel`].

use serde::{Deserialize, Serialize};

use super::TransformSpec;
use super::inputs::{ClearanceSpec, clearance_values, joint_key};
use super::value::{UncertainSpec, exact_array, exact_array_opt};
use crate::error::{Error, Result, invalid};
use crate::mechanism::chain::{Chain, JointKind};
use crate::propagation::parallel::{ActuatorJacobian, Combine, Elbow, Limb, Parallel, Readings, Rotate, Sharing};

/// One limb as written: its frame in the base, and optionally its platform angle and elbow.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LimbSpec {
    /// Roll, pitch, yaw of the limb frame (angle unit, URDF order).
    #[serde(default, deserialize_with = "exact_array::<_, 3>")]
    pub rotation: [f64; 3],
    /// Origin of the limb frame (length unit).
    #[serde(default, deserialize_with = "exact_array::<_, 3>")]
    pub origin: [f64; 3],
    /// φ_i = θ1 + θ2 + θ3 (angle unit); from `reference` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi: Option<f64>,
    /// Elbow branch.
    #[serde(default)]
    pub elbow: Elbow,
}

/// The `[parallel]` section.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParallelSpec {
    /// The actuated joint of the limb chain (from 1).
    #[serde(default = "one")]
    pub active_joint: usize,
    /// The limbs.
    pub limbs: Vec<LimbSpec>,
    /// A platform position (length unit) that fixes each limb's φ_i as the direction of the
    /// platform point in the limb's xy plane.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact_array_opt::<_, 3>")]
    pub reference: Option<[f64; 3]>,
    /// The error of every actuator Δq (length unit for prismatic actuators).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator_error: Option<UncertainSpec>,
    /// Where limb errors are rotated into the base.
    #[serde(default)]
    pub rotate: Rotate,
    /// How limb errors combine.
    #[serde(default)]
    pub combine: Combine,
    /// Shared or independent passive clearances.
    #[serde(default)]
    pub clearances: Sharing,
    /// The actuator Jacobian of Eq. 10.
    #[serde(default)]
    pub actuator_jacobian: ActuatorJacobian,
}

fn one() -> usize {
    1
}

/// Validates `[parallel]` with the limb chain and the `[clearance]` section.
pub fn validate(spec: &ParallelSpec, limb: &Chain, clearance: Option<&ClearanceSpec>) -> Result<Parallel> {
    let units = limb.units;
    if spec.limbs.is_empty() {
        return Err(invalid("parallel.limbs", "give at least one limb"));
    }
    if spec.active_joint == 0 || spec.active_joint > limb.dof() {
        return Err(invalid("parallel.active_joint", format!("the limb has joints 1 to {}", limb.dof())));
    }
    let active = spec.active_joint - 1;
    Parallel::check_limb(limb, active).map_err(|e| e.at_field("parallel", ""))?;
    let readings = Readings {
        rotate: spec.rotate,
        combine: spec.combine,
        clearances: spec.clearances,
        actuator_jacobian: spec.actuator_jacobian,
    };
    let mut limbs = Vec::new();
    for (i, l) in spec.limbs.iter().enumerate() {
        let field = format!("parallel.limbs[{i}]");
        let t = TransformSpec { xyz: l.origin, rpy: l.rotation };
        let frame = super::transform_from_spec(&field, &t, units.angle)?;
        let phi = match (l.phi, spec.reference) {
            (Some(phi), _) if phi.is_finite() => units.angle.to_rad(phi),
            (Some(phi), _) => return Err(invalid(format!("{field}.phi"), format!("{phi} is not a finite number"))),
            (None, Some(r)) => {
                let local = frame.inverse_transform_point(&nalgebra::Point3::new(r[0], r[1], r[2]));
                if local.x.hypot(local.y) < 1e-12 {
                    return Err(invalid(
                        "parallel.reference",
                        format!("the reference lies on limb {}'s axis: give its `phi`", i + 1),
                    ));
                }
                local.y.atan2(local.x)
            }
            (None, None) => {
                return Err(invalid(
                    format!("{field}.phi"),
                    "give each limb's `phi` or a platform `reference` position",
                ));
            }
        };
        limbs.push(Limb { frame, phi, elbow: l.elbow });
    }
    readings
        .check_limbs(limbs.len(), spec.actuator_error.is_some())
        .map_err(|e| e.at_field("parallel.actuator_jacobian", ""))?;
    let mut clearances = vec![None; limb.dof()];
    if let Some(c) = clearance {
        for key in c.joint.keys() {
            joint_key("clearance.joint", key, limb.dof())?;
        }
        for (j, slot) in clearances.iter_mut().enumerate() {
            *slot = clearance_values(c, j, units)?;
        }
    }
    let actuator_error = match spec.actuator_error {
        None => None,
        Some(v) => {
            let v = v.0.validate("parallel.actuator_error")?;
            Some(match limb.joints[active].kind {
                JointKind::Prismatic => v,
                JointKind::Revolute => v.scaled(units.angle.to_rad(1.0)),
            })
        }
    };
    Parallel::new(limb, limbs, active, readings, &clearances, actuator_error).map_err(|e| match &e {
        Error::Input { input, .. } if input == "actuator_jacobian" => e.at_field("parallel.actuator_jacobian", ""),
        Error::Input { input, .. } if input.ends_with("actuator error") => e.at_field("parallel.actuator_error", ""),
        Error::Input { .. } => e.at_field("parallel", ""),
        _ => e,
    })
}
