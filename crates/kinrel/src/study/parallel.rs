//! The `[parallel]` section: an identical-limb parallel manipulator whose limb is `[robot]`
//! (fuzzy paper §3.2.2), validated into [`Parallel`].

use serde::{Deserialize, Serialize};

use super::TransformSpec;
use super::inputs::{ClearanceSpec, clearance_values, joint_key};
use super::value::{UncertainSpec, exact_array, exact_array_opt};
use crate::error::{Error, Result, invalid};
use crate::mechanism::chain::{Chain, JointKind};
use crate::mechanism::closed::{ClosedChain, Coordinate};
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

/// The commanded coordinates as written: `"translation"`, `"pose"`, or a list of `x`, `y`, `z`,
/// `roll`, `pitch`, `yaw`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum CommandedSpec {
    /// `"translation"` (x, y, z) or `"pose"` (all six).
    Named(String),
    /// The coordinates one by one.
    List(Vec<String>),
}

/// The `[parallel]` section: the fuzzy paper's identical limbs (`limbs`, `model = "paper"`), or a
/// closed chain (`platform`, `model = "closure"`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParallelSpec {
    /// `paper` (identical limbs, Eqs. 10–11; the default with `limbs`) or `closure` (the loop
    /// closure of any exactly constrained mechanism; the default with `platform`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// Closure model: the tip links rigidly joined to the platform (a URDF robot's links); the
    /// platform frame is the first tip's frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform: Option<Vec<String>>,
    /// Closure model: the actuated joints by name (a URDF robot's joints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuated: Option<Vec<String>>,
    /// Closure model: the commanded platform coordinates (default `translation`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commanded: Option<CommandedSpec>,
    /// Closure model: each tip's frame in the platform frame (length and angle units); default:
    /// the offsets at the home configuration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offsets: Option<Vec<TransformSpec>>,
    /// The actuated joint of the limb chain (from 1).
    #[serde(default = "one")]
    pub active_joint: usize,
    /// The limbs (the paper's model, or DH limbs of a closure model).
    #[serde(default)]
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

impl ParallelSpec {
    /// Whether the section asks for the closure model (`model = "closure"`, or `platform` given).
    ///
    /// # Errors
    /// An unknown model name.
    pub fn is_closure(&self) -> Result<bool> {
        match self.model.as_deref() {
            None => Ok(self.platform.is_some()),
            Some("closure") => Ok(true),
            Some("paper") => Ok(false),
            Some(m) => Err(invalid(
                "parallel.model",
                format!("`{m}` is not a parallel model: choose `paper` (identical limbs, Eqs. 10–11) or `closure`"),
            )),
        }
    }
}

/// The commanded coordinates of a closure model.
fn commanded(spec: Option<&CommandedSpec>) -> Result<Vec<Coordinate>> {
    use Coordinate::{Pitch, Roll, X, Y, Yaw, Z};
    let field = "parallel.commanded";
    match spec {
        None => Ok(vec![X, Y, Z]),
        Some(CommandedSpec::Named(n)) => match n.as_str() {
            "translation" => Ok(vec![X, Y, Z]),
            "pose" => Ok(vec![X, Y, Z, Roll, Pitch, Yaw]),
            other => Err(invalid(
                field,
                format!(
                    "`{other}` is not a set of coordinates: write \"translation\", \"pose\" or a list such as [\"x\", \"y\", \"z\", \"yaw\"]"
                ),
            )),
        },
        Some(CommandedSpec::List(l)) => {
            l.iter().map(|c| c.parse::<Coordinate>().map_err(|e| e.at_field(field, ""))).collect()
        }
    }
}

/// Validates a closure-model `[parallel]` section: the limbs (URDF tips or DH limbs placed by
/// their frames), the actuated joints, the commanded coordinates and offsets, into a
/// [`ClosedChain`]. `urdf` is the robot's URDF file with its base link; `chain` the `[robot]`
/// chain for DH limbs; `home` the `[robot] home` values in file units (every mechanism joint).
///
/// # Errors
/// A field of the section out of its domain, or a mechanism [`ClosedChain::new`] refuses (named).
pub fn validate_closed(
    spec: &ParallelSpec,
    name: &str,
    limbs: Vec<(String, Chain)>,
    home: Option<&[f64]>,
) -> Result<ClosedChain> {
    let units = limbs.first().map(|l| l.1.units).unwrap_or_default();
    let actuated: Vec<String> = match (&spec.actuated, spec.platform.is_some()) {
        (Some(a), _) => a.clone(),
        (None, false) => {
            limbs.iter().map(|(_, c)| c.joints[spec.active_joint.clamp(1, c.dof()) - 1].name.clone()).collect()
        }
        (None, true) => {
            return Err(invalid("parallel.actuated", "name the actuated joints: actuated = [\"limb1_act\", …]"));
        }
    };
    let commanded = commanded(spec.commanded.as_ref())?;
    let offsets = match &spec.offsets {
        None => None,
        Some(o) => Some(
            o.iter()
                .enumerate()
                .map(|(i, t)| super::transform_from_spec(&format!("parallel.offsets[{i}]"), t, units.angle))
                .collect::<Result<Vec<_>>>()?,
        ),
    };
    let place = |e: Error| match &e {
        Error::Input { input, .. } if input.starts_with("actuated") => e.at_field("parallel.actuated", ""),
        Error::Input { input, .. } if input == "commanded" => e.at_field("parallel.commanded", ""),
        Error::Input { input, .. } if input == "offsets" => e.at_field("parallel.offsets", ""),
        Error::Input { input, .. } if input == "home" || input.starts_with("joint `") && home.is_some() => {
            e.at_field("robot.home", "")
        }
        Error::Input { .. } => e.at_field("parallel", ""),
        _ => e,
    };
    let mech =
        ClosedChain::new(name, limbs.clone(), &actuated, commanded.clone(), offsets.clone(), None).map_err(place)?;
    let Some(h) = home else { return Ok(mech) };
    let table = mech.joint_table();
    let h = table.q_from_file(h).map_err(|e| invalid("robot.home", e.to_string()))?;
    ClosedChain::new(name, limbs, &actuated, commanded, offsets, Some(h)).map_err(place)
}

/// The DH limbs of a closure model written in the paper's form: `[robot]`'s chain placed at each
/// limb's frame, its joints named `limbN joint K`.
///
/// # Errors
/// A limb frame that is not finite.
pub fn dh_limbs(spec: &ParallelSpec, limb: &Chain) -> Result<Vec<(String, Chain)>> {
    if spec.limbs.is_empty() {
        return Err(invalid("parallel.limbs", "give at least one limb"));
    }
    let mut out = Vec::new();
    for (i, l) in spec.limbs.iter().enumerate() {
        let field = format!("parallel.limbs[{i}]");
        let t = TransformSpec { xyz: l.origin, rpy: l.rotation };
        let frame = super::transform_from_spec(&field, &t, limb.units.angle)?;
        let mut c = limb.clone();
        c.base = frame * c.base;
        for j in &mut c.joints {
            j.name = format!("limb{} {}", i + 1, j.name);
        }
        out.push((format!("limb {}", i + 1), c));
    }
    Ok(out)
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
