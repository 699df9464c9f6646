//! The uncertainty sections of a study: `[clearance]`, `[joint_error]`, `[link_error]`,
//! `[limit]`, and their validation into [`Inputs`] and a [`Limit`].
//!
//! Per-joint tables (`[clearance.joint.K]`, `[joint_error.joint]`) take a joint's number from 1
//! or its name (a URDF joint's name) as the key `K`. `[link_error]` takes a link parameter's name:
//! a DH parameter (`a2 = …`) or a URDF joint's origin coordinate written as TOML dotted keys
//! (`elbow_joint.xyz.z = …`, which TOML reads as nested tables and the study flattens back to
//! `elbow_joint.xyz.z`).

use std::collections::BTreeMap;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::value::UncertainSpec;
use crate::error::{Result, invalid};
use crate::mechanism::chain::{Chain, Dimension};
use crate::propagation::ErrorKind;
use crate::propagation::inputs::{
    CLEARANCE_DIMENSIONS, CLEARANCE_NAMES, Clearance, GAMMA, Inputs, unknown_link_parameter,
};
use crate::reliability::event::Limit;
use crate::uncertainty::Uncertain;
use crate::units::Units;

/// The five clearance parameters as written (any may be absent).
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClearanceOverride {
    /// `none = true`: this joint has no clearance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub none: Option<bool>,
    /// Tilt of the axis, angle unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_xy: Option<UncertainSpec>,
    /// Rotation about the axis, angle unit (0 for passive joints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_z: Option<UncertainSpec>,
    /// Direction of the radial clearance in the joint's xy plane, angle unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<UncertainSpec>,
    /// Radial clearance, length unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_xy: Option<UncertainSpec>,
    /// Axial clearance, length unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_z: Option<UncertainSpec>,
}

impl ClearanceOverride {
    fn get(&self, k: usize) -> Option<Uncertain> {
        [self.beta_z, self.beta_xy, self.gamma, self.b_xy, self.b_z][k].map(|s| s.0)
    }
}

/// The `[clearance]` section: the axisymmetric clearance of every joint (fuzzy paper §3.1),
/// overridable per joint in `[clearance.joint.N]` (N from 1).
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClearanceSpec {
    /// Tilt of the axis, angle unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_xy: Option<UncertainSpec>,
    /// Rotation about the axis, angle unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_z: Option<UncertainSpec>,
    /// Direction of the radial clearance, angle unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<UncertainSpec>,
    /// Radial clearance, length unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_xy: Option<UncertainSpec>,
    /// Axial clearance, length unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_z: Option<UncertainSpec>,
    /// Per-joint overrides, keyed by the joint number from 1 or the joint's name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub joint: BTreeMap<String, ClearanceOverride>,
}

/// The `[joint_error]` section: errors added to joint values (actuator errors, the SOFM paper's
/// `θ = θ̄ + χ`), for every joint (`all`) and per joint (`[joint_error.joint]`, keyed by the
/// joint number from 1 or the joint's name).
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct JointErrorSpec {
    /// The error of every joint (angle unit for revolute, length unit for prismatic joints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub all: Option<UncertainSpec>,
    /// Per-joint errors, keyed by the joint number from 1 or the joint's name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub joint: BTreeMap<String, UncertainSpec>,
}

/// The `[link_error]` section: deviations of link parameters keyed by the parameter's name, DH
/// (`a2`, `alpha1`) or a URDF origin coordinate (`elbow_joint.xyz.z`, `elbow_joint.rpy.roll`).
/// TOML reads a dotted key as nested tables; they are flattened back into one dotted name (a
/// table is a value when it has a distribution's key, `normal`, `triangular`, …).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinkErrorSpec(pub BTreeMap<String, UncertainSpec>);

/// The distribution keys of an uncertain value's table form (study/value.rs).
const VALUE_FORMS: [&str; 7] =
    ["triangular", "trapezoidal", "interval", "uniform", "normal", "moments", "truncated_normal"];

impl<'de> Deserialize<'de> for LinkErrorSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        fn flatten<E: serde::de::Error>(
            prefix: &str,
            table: toml::Table,
            out: &mut BTreeMap<String, UncertainSpec>,
        ) -> std::result::Result<(), E> {
            for (key, value) in table {
                let name = if prefix.is_empty() { key } else { format!("{prefix}.{key}") };
                match value {
                    toml::Value::Table(t) if !t.keys().any(|k| VALUE_FORMS.contains(&k.as_str())) => {
                        if t.is_empty() {
                            return Err(E::custom(format!(
                                "link_error.{name} is an empty table: give the values of link parameters by name, \
                                 e.g. `JOINT.xyz.x = {{ normal = {{ mean = 0, std = 0.1 }} }}` under [link_error]"
                            )));
                        }
                        flatten(&name, t, out)?;
                    }
                    v => {
                        let spec =
                            UncertainSpec::deserialize(v).map_err(|e| E::custom(format!("link_error.{name}: {e}")))?;
                        out.insert(name, spec);
                    }
                }
            }
            Ok(())
        }
        let table = toml::Table::deserialize(d)?;
        let mut out = BTreeMap::new();
        flatten::<D::Error>("", table, &mut out)?;
        Ok(Self(out))
    }
}

impl Serialize for LinkErrorSpec {
    /// The flat map: a dotted name is written as one quoted key, which reads back the same.
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

/// The `[limit]` section: which error fails and where.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LimitSpec {
    /// `translation` (e_t = ‖δp_t‖) or `rotation` (e_r = ‖δp_r‖).
    #[serde(default)]
    pub error: ErrorKind,
    /// The admissible error: length unit, or angle unit for rotation.
    pub e_max: f64,
}

/// The joint (0-based) a key of a per-joint table names: its number from 1, or its name.
///
/// # Errors
/// A key naming no joint of `chain`: the error lists the numbers and, for named joints (URDF),
/// the names.
pub(crate) fn joint_of(section: &str, key: &str, chain: &Chain) -> Result<usize> {
    let n = chain.dof();
    if let Ok(j) = key.parse::<usize>()
        && (1..=n).contains(&j)
    {
        return Ok(j - 1);
    }
    if let Some(j) = chain.joints.iter().position(|j| j.name == key) {
        return Ok(j);
    }
    let named = (0..n).any(|j| chain.joint_label(j) != format!("joint {}", j + 1));
    if !named {
        return joint_key(section, key, n);
    }
    let names: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
    Err(invalid(
        format!("{section}.{key}"),
        format!("there is no joint `{key}`: the robot's {n} joints are numbered 1 to {n} or named {names:?}"),
    ))
}

/// The entry of each joint (by index) in a per-joint table, with the key it was written under.
///
/// # Errors
/// A key naming no joint ([`joint_of`]), or one joint given under two keys (its number and its
/// name).
pub(crate) fn per_joint<'a, T>(
    section: &str,
    table: &'a BTreeMap<String, T>,
    chain: &Chain,
) -> Result<Vec<Option<(&'a str, &'a T)>>> {
    let mut out: Vec<Option<(&str, &T)>> = vec![None; chain.dof()];
    for (key, v) in table {
        let j = joint_of(section, key, chain)?;
        if let Some((first, _)) = out[j] {
            return Err(invalid(
                format!("{section}.{key}"),
                format!("{} is given twice, as `{first}` and as `{key}`: keep one", chain.joint_label(j)),
            ));
        }
        out[j] = Some((key.as_str(), v));
    }
    Ok(out)
}

/// Parses a 1-based joint key of a per-joint table.
pub(crate) fn joint_key(section: &str, key: &str, n: usize) -> Result<usize> {
    match key.parse::<usize>() {
        Ok(j) if (1..=n).contains(&j) => Ok(j - 1),
        _ => Err(invalid(
            format!("{section}.{key}"),
            format!("there is no joint `{key}`: the robot has {n} joints, numbered 1 to {n}"),
        )),
    }
}

/// Converts a file value of the given dimension to internal units, after validating it.
fn to_internal(field: &str, v: Uncertain, dim: Dimension, units: Units) -> Result<Uncertain> {
    let v = v.validate(field)?;
    Ok(match dim {
        Dimension::Angle => v.scaled(units.angle.to_rad(1.0)),
        Dimension::Length => v,
    })
}

/// The hint the study adds to a negative magnitude.
const MAGNITUDE_HINT: &str = "; write e.g. { triangular = [0, m, r] }";

/// One joint's clearance, validated, internal units, or `None` for no clearance; the joint's
/// override is the entry keyed by its number.
pub(crate) fn clearance_values(spec: &ClearanceSpec, joint: usize, units: Units) -> Result<Option<Clearance>> {
    let over =
        spec.joint.iter().find(|(k, _)| k.parse::<usize>().ok() == Some(joint + 1)).map(|(k, o)| (k.as_str(), o));
    clearance_with(spec, over, &format!("joint {}", joint + 1), units)
}

/// One joint's clearance with its override `over` (the key it was written under and the
/// table), validated, internal units, or `None` for no clearance; `label` names the joint in
/// the domain's checks.
pub(crate) fn clearance_with(
    spec: &ClearanceSpec,
    over: Option<(&str, &ClearanceOverride)>,
    label: &str,
    units: Units,
) -> Result<Option<Clearance>> {
    let (key, over) = (over.map(|o| o.0), over.map(|o| o.1));
    if over.is_some_and(|o| o.none == Some(true)) {
        return Ok(None);
    }
    let top = ClearanceOverride {
        none: None,
        beta_xy: spec.beta_xy,
        beta_z: spec.beta_z,
        gamma: spec.gamma,
        b_xy: spec.b_xy,
        b_z: spec.b_z,
    };
    let mut values = [Uncertain::Crisp(0.0); 5];
    for (k, name) in CLEARANCE_NAMES.iter().enumerate() {
        let (v, field) = match over.and_then(|o| o.get(k)) {
            Some(v) => (v, format!("clearance.joint.{}.{name}", key.unwrap_or_default())),
            None => (top.get(k).unwrap_or(Uncertain::Crisp(0.0)), format!("clearance.{name}")),
        };
        values[k] = to_internal(&field, v, CLEARANCE_DIMENSIONS[k], units)?;
        // the domain's check of this parameter, placed at the field the value came from
        Clearance::check_component_of(label, k, values[k])
            .map_err(|e| e.at_field(&field, if k == GAMMA { "" } else { MAGNITUDE_HINT }))?;
    }
    Ok(Some(Clearance::from_values(values)))
}

/// Validates the uncertainty sections of a serial study into [`Inputs`] (by
/// [`Inputs::builder`], which applies the domain's rules).
pub fn validate_inputs(
    chain: &Chain,
    clearance: Option<&ClearanceSpec>,
    joint_error: Option<&JointErrorSpec>,
    link_error: Option<&BTreeMap<String, UncertainSpec>>,
) -> Result<Inputs> {
    let n = chain.dof();
    let units = chain.units;
    let mut b = Inputs::builder(chain);
    if let Some(c) = clearance {
        let overrides = per_joint("clearance.joint", &c.joint, chain)?;
        for (j, over) in overrides.into_iter().enumerate() {
            if let Some(values) = clearance_with(c, over, &chain.joint_label(j), units)? {
                b = b.clearance(j, values)?;
            }
        }
    }
    if let Some(je) = joint_error {
        let mut per: Vec<Option<(Uncertain, String)>> = vec![None; n];
        if let Some(all) = je.all {
            // every actuated joint: one that mimics another follows its master's error
            for j in chain.independent_joints() {
                per[j] = Some((all.0, "joint_error.all".to_owned()));
            }
        }
        for (j, entry) in per_joint("joint_error.joint", &je.joint, chain)?.into_iter().enumerate() {
            if let Some((key, v)) = entry {
                per[j] = Some((v.0, format!("joint_error.joint.{key}")));
            }
        }
        for (j, p) in per.into_iter().enumerate() {
            if let Some((v, field)) = p {
                let v = to_internal(&field, v, chain.joints[j].kind.dimension(), units)?;
                b = b.joint_error(j, v).map_err(|e| e.at_field(&field, ""))?;
            }
        }
    }
    if let Some(le) = link_error {
        if chain.link_parameters.is_empty() && !le.is_empty() {
            return Err(invalid("link_error", unknown_link_parameter(chain, "")));
        }
        for key in le.keys() {
            if !chain.link_parameters.iter().any(|p| &p.name == key) {
                return Err(invalid(format!("link_error.{key}"), unknown_link_parameter(chain, key)));
            }
        }
        for p in &chain.link_parameters {
            if let Some(v) = le.get(&p.name) {
                let field = format!("link_error.{}", p.name);
                let v = to_internal(&field, v.0, p.dimension, units)?;
                b = b.link_error(&p.name, v).map_err(|e| e.at_field(&field, ""))?;
            }
        }
    }
    Ok(b.build())
}

/// Validates `[limit]` (file units) into a [`Limit`] (internal units).
pub fn validate_limit(spec: &LimitSpec, units: Units) -> Result<Limit> {
    let e = match spec.error {
        ErrorKind::Translation => spec.e_max,
        ErrorKind::Rotation => units.angle.to_rad(spec.e_max),
    };
    // the check in file units: its message quotes the value as written
    Limit::new(spec.error, spec.e_max).map_err(|e| e.at_field("limit.e_max", ""))?;
    Limit::new(spec.error, e).map_err(|e| e.at_field("limit.e_max", ""))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize, Serialize)]
    struct W {
        link_error: LinkErrorSpec,
    }

    /// Reference: the TOML specification — dotted keys and `[a.b]` headers are nested tables;
    /// the section is their flattening, and writing it (one quoted dotted key per value) reads
    /// back the same.
    #[test]
    fn dotted_keys_flatten_and_round_trip() {
        let text = "[link_error]\na2 = 0.1\nelbow.xyz.z = { normal = { mean = 0, std = 0.1 } }\n\"j.1\".rpy.roll = 2\n\
                    [link_error.elbow.rpy]\nyaw = { uniform = [-1, 1] }\n";
        let w: W = toml::from_str(text).unwrap();
        let keys: Vec<&str> = w.link_error.0.keys().map(String::as_str).collect();
        assert_eq!(keys, ["a2", "elbow.rpy.yaw", "elbow.xyz.z", "j.1.rpy.roll"]);
        assert_eq!(w.link_error.0["elbow.xyz.z"].0, Uncertain::Normal { mean: 0.0, std: 0.1 });
        assert_eq!(w.link_error.0["elbow.rpy.yaw"].0, Uncertain::Uniform([-1.0, 1.0]));
        let back: W = toml::from_str(&toml::to_string(&w).unwrap()).unwrap();
        assert_eq!(back.link_error, w.link_error);
        // a value of the wrong shape is named by its flattened key
        let e = toml::from_str::<W>("[link_error]\nelbow.xyz.z = \"big\"\n").err().unwrap().to_string();
        assert!(e.contains("link_error.elbow.xyz.z"), "{e}");
    }
}
