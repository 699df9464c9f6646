//! Study files (TOML): the serde model of the file, and its validation into domain types.
//!
//! Parse, then validate once: the numerics only ever see validated objects (a [`Chain`] in
//! internal units, checked uncertain inputs, …). Unknown keys are errors everywhere.

pub mod expr;
pub mod inputs;
pub mod path;
pub mod sections;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Translation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, invalid};
use crate::mechanism::chain::{Chain, JointKind};
use crate::mechanism::dh::{DhConvention, DhJoint, DhRow, chain_from_dh};
use crate::propagation::inputs::Inputs;
use crate::se3::{Iso3, rpy};
use crate::uncertainty::UncertainSpec;
use crate::units::{AngleUnit, LengthUnit, Units};
use inputs::{ClearanceSpec, JointErrorSpec, Limit, LimitSpec};

/// A DH row as written in a file (angles in the file's angle unit).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DhRowSpec {
    /// Twist angle α.
    pub alpha: f64,
    /// Link length a.
    pub a: f64,
    /// Offset d.
    pub d: f64,
    /// Angle θ (constant offset for a revolute joint).
    #[serde(default)]
    pub theta: f64,
}

/// A joint row as written in a file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// `revolute` or `prismatic`.
    pub kind: JointKind,
    /// Twist angle α.
    pub alpha: f64,
    /// Link length a.
    pub a: f64,
    /// Offset d (prismatic: added to the joint value).
    pub d: f64,
    /// Angle θ (revolute: added to the joint value).
    #[serde(default)]
    pub theta: f64,
    /// `[lower, upper]` in the file's units (angle unit for revolute, length unit for prismatic).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact_array_opt::<_, 2>")]
    pub limits: Option<[f64; 2]>,
}

/// A fixed transform as written in a file: `xyz` in the length unit, `rpy` in the angle unit,
/// applied as URDF does (`Rz(yaw) Ry(pitch) Rx(roll)`, then the translation).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TransformSpec {
    /// Translation `[x, y, z]`.
    #[serde(default, deserialize_with = "exact_array::<_, 3>")]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw.
    #[serde(default, deserialize_with = "exact_array::<_, 3>")]
    pub rpy: [f64; 3],
}

/// The `[robot]` section.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// A name for results.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `standard` or `modified`; required with `joints`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dh: Option<DhConvention>,
    /// `m` or `mm`.
    pub length_unit: LengthUnit,
    /// `deg` or `rad`.
    pub angle_unit: AngleUnit,
    /// The DH rows with a joint variable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<Vec<JointSpec>>,
    /// The fixed last DH row (no joint variable).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<DhRowSpec>,
    /// The fixed transform of the first frame in the world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<TransformSpec>,
    /// A URDF file (path relative to this file) in place of DH rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// With `urdf`: the link the chain starts from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_link: Option<String>,
    /// With `urdf`: the link the chain ends at (the end effector).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_link: Option<String>,
    /// A reference ("home") configuration in file units; zeros when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home: Option<Vec<f64>>,
}

/// A target named in a study: a position (and optionally an orientation) or a configuration.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// A name for results.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// End-effector position `[x, y, z]` in the length unit.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact_array_opt::<_, 3>")]
    pub position: Option<[f64; 3]>,
    /// Joint values in file units (in place of `position`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<f64>>,
}

/// A whole study file as written.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Another file (relative path) whose `[robot]` this study uses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub include: Option<String>,
    /// The robot (absent only with `include`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotSpec>,
    /// Poses the study asks about.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub analysis: Vec<AnalysisSpec>,
    /// Joint clearances.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<ClearanceSpec>,
    /// Errors added to joint values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_error: Option<JointErrorSpec>,
    /// Deviations of DH parameters, keyed by parameter name (`a2`, `d4`, `alpha1`, …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_error: Option<BTreeMap<String, UncertainSpec>>,
    /// The failure limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit: Option<LimitSpec>,
    /// An identical-limb parallel manipulator whose limb is `[robot]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parallel: Option<crate::propagation::parallel::ParallelSpec>,
    /// A tool path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<path::PathSpec>,
    /// Workspace maps for `kinrel run`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub map: Vec<sections::MapSpec>,
    /// Methods and their settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub methods: Option<sections::MethodsSpec>,
}

/// A validated robot: its chain and reference configuration (internal units).
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The kinematic chain.
    pub chain: Chain,
    /// The reference configuration (internal units).
    pub home: Vec<f64>,
}

/// What an analysis is about: a position, or a configuration (internal units).
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// An end-effector position in the length unit.
    Position(Vector3<f64>),
    /// A configuration, internal units.
    Configuration(Vec<f64>),
}

/// A validated analysis entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// A name for results.
    pub name: String,
    /// Where.
    pub target: Target,
}

/// A validated study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The file it came from.
    pub path: PathBuf,
    /// The robot.
    pub robot: Robot,
    /// Poses named by the study.
    pub analyses: Vec<Analysis>,
    /// The uncertain inputs of the serial chain (empty when the study has none).
    pub inputs: Inputs,
    /// The failure limit, if the study sets one.
    pub limit: Option<Limit>,
    /// The parallel manipulator, if the study describes one.
    pub parallel: Option<crate::propagation::parallel::Parallel>,
    /// The tool path, if the study has one.
    pub tool_path: Option<path::Path>,
    /// The file as parsed, for echoing.
    pub spec: StudySpec,
}

/// Deserializes exactly `N` numbers (TOML's array reader would silently drop extra entries of a
/// fixed-size array).
pub(crate) fn exact_array<'de, D: serde::Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    let n = v.len();
    v.try_into().map_err(|_| serde::de::Error::custom(format!("expected exactly {N} numbers, found {n}")))
}

/// [`exact_array`] for an optional field (use with `#[serde(default)]`).
pub(crate) fn exact_array_opt<'de, D: serde::Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    exact_array::<D, N>(d).map(Some)
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_owned(), source })
}

/// Parses a study file's text (no validation).
pub fn parse_spec(text: &str, path: &Path) -> Result<StudySpec> {
    toml::from_str(text)
        .map_err(|e| Error::Parse { path: path.to_owned(), message: e.to_string().trim_end().to_owned() })
}

fn finite(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() { Ok(v) } else { Err(invalid(field, format!("{v} is not a finite number"))) }
}

impl Study {
    /// Reads, parses and validates a study or robot file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = read(path)?;
        let spec = parse_spec(&text, path)?;
        Self::from_spec(spec, path)
    }

    /// Validates a parsed study; `path` resolves relative file names.
    pub fn from_spec(spec: StudySpec, path: &Path) -> Result<Self> {
        let dir = path.parent().unwrap_or(Path::new("."));
        let (robot_spec, robot_dir) = match (&spec.robot, &spec.include) {
            (Some(_), Some(_)) => {
                return Err(invalid("include", "a study has either `include` or a `[robot]` section, not both"));
            }
            (Some(r), None) => (r.clone(), dir.to_owned()),
            (None, Some(inc)) => {
                let p = dir.join(inc);
                let inc_spec = parse_spec(&read(&p)?, &p)?;
                let r = inc_spec
                    .robot
                    .ok_or_else(|| invalid("include", format!("{} has no [robot] section", p.display())))?;
                (r, p.parent().unwrap_or(Path::new(".")).to_owned())
            }
            (None, None) => {
                return Err(invalid(
                    "robot",
                    "the file has no [robot] section: add one (or `include = \"robot.toml\"`)",
                ));
            }
        };
        let robot = validate_robot(&robot_spec, &robot_dir)?;
        let mut analyses = Vec::new();
        for (i, a) in spec.analysis.iter().enumerate() {
            let field = format!("analysis[{i}]");
            let target = match (&a.position, &a.q) {
                (Some(p), None) => {
                    for (k, &v) in p.iter().enumerate() {
                        finite(&format!("{field}.position[{k}]"), v)?;
                    }
                    Target::Position(Vector3::new(p[0], p[1], p[2]))
                }
                (None, Some(q)) => {
                    let q = robot.chain.q_from_file(q).map_err(|e| invalid(format!("{field}.q"), e.to_string()))?;
                    Target::Configuration(q)
                }
                _ => return Err(invalid(&field, "give exactly one of `position` or `q`")),
            };
            analyses.push(Analysis { name: a.name.clone().unwrap_or_else(|| format!("analysis {}", i + 1)), target });
        }
        let limit = spec.limit.as_ref().map(|l| inputs::validate_limit(l, robot.chain.units)).transpose()?;
        let parallel = spec
            .parallel
            .as_ref()
            .map(|p| crate::propagation::parallel::validate(p, &robot.chain, spec.clearance.as_ref()))
            .transpose()?;
        let inputs = if parallel.is_some() {
            if spec.joint_error.is_some() || spec.link_error.is_some() {
                return Err(invalid(
                    "parallel",
                    "a parallel study takes its actuator errors in `parallel.actuator_error`; [joint_error] and [link_error] are for serial robots",
                ));
            }
            Inputs::default()
        } else {
            inputs::validate_inputs(
                &robot.chain,
                spec.clearance.as_ref(),
                spec.joint_error.as_ref(),
                spec.link_error.as_ref(),
            )?
        };
        for (i, m) in spec.map.iter().enumerate() {
            m.validate(i)?;
        }
        let tool_path = spec.path.as_ref().map(|p| path::validate_path(p, &robot.chain, &robot.home)).transpose()?;
        if tool_path.is_some() && parallel.is_some() {
            return Err(invalid(
                "path",
                "paths are supported for serial robots; give the platform positions as [[analysis]] entries",
            ));
        }
        Ok(Self { path: path.to_owned(), robot, analyses, inputs, limit, parallel, tool_path, spec })
    }
}

fn validate_row(field: &str, alpha: f64, a: f64, d: f64, theta: f64, angle: AngleUnit) -> Result<DhRow> {
    Ok(DhRow {
        alpha: angle.to_rad(finite(&format!("{field}.alpha"), alpha)?),
        a: finite(&format!("{field}.a"), a)?,
        d: finite(&format!("{field}.d"), d)?,
        theta: angle.to_rad(finite(&format!("{field}.theta"), theta)?),
    })
}

/// Converts a file transform into an isometry in internal units.
pub fn transform_from_spec(field: &str, t: &TransformSpec, angle: AngleUnit) -> Result<Iso3> {
    for (k, &v) in t.xyz.iter().enumerate() {
        finite(&format!("{field}.xyz[{k}]"), v)?;
    }
    for (k, &v) in t.rpy.iter().enumerate() {
        finite(&format!("{field}.rpy[{k}]"), v)?;
    }
    let r = rpy(angle.to_rad(t.rpy[0]), angle.to_rad(t.rpy[1]), angle.to_rad(t.rpy[2]));
    Ok(Iso3::from_parts(Translation3::new(t.xyz[0], t.xyz[1], t.xyz[2]), r))
}

/// Validates a `[robot]` section into a [`Robot`]; `dir` resolves a relative `urdf` path.
pub fn validate_robot(spec: &RobotSpec, dir: &Path) -> Result<Robot> {
    let units = Units { length: spec.length_unit, angle: spec.angle_unit };
    let name = spec.name.clone().unwrap_or_else(|| "robot".to_owned());
    let base = match &spec.base {
        Some(b) => transform_from_spec("robot.base", b, units.angle)?,
        None => Iso3::identity(),
    };
    let chain = match (&spec.joints, &spec.urdf) {
        (Some(_), Some(_)) => return Err(invalid("robot", "give either DH `joints` or a `urdf` file, not both")),
        (None, None) => {
            return Err(invalid(
                "robot.joints",
                "the robot has no joints: add DH `joints = [...]` or `urdf = \"file.urdf\"`",
            ));
        }
        (Some(rows), None) => {
            let convention = spec.dh.ok_or_else(|| {
                invalid("robot.dh", "say which DH convention the rows use: dh = \"standard\" or \"modified\"")
            })?;
            if rows.is_empty() {
                return Err(invalid(
                    "robot.joints",
                    "the robot has no joints: give at least one DH row with a joint variable",
                ));
            }
            if spec.base_link.is_some() || spec.tip_link.is_some() {
                return Err(invalid("robot.base_link", "`base_link`/`tip_link` go with `urdf`, not with DH rows"));
            }
            let mut joints = Vec::with_capacity(rows.len());
            for (i, r) in rows.iter().enumerate() {
                let field = format!("robot.joints[{i}]");
                let row = validate_row(&field, r.alpha, r.a, r.d, r.theta, units.angle)?;
                let limits = match r.limits {
                    None => None,
                    Some([lo, hi]) => {
                        let lf = format!("{field}.limits");
                        finite(&lf, lo)?;
                        finite(&lf, hi)?;
                        if lo > hi {
                            return Err(invalid(
                                lf,
                                format!("lower limit {lo} is above upper limit {hi}: write [lower, upper]"),
                            ));
                        }
                        Some(match r.kind {
                            JointKind::Revolute => (units.angle.to_rad(lo), units.angle.to_rad(hi)),
                            JointKind::Prismatic => (lo, hi),
                        })
                    }
                };
                joints.push(DhJoint { kind: r.kind, row, limits });
            }
            let tool = match &spec.tool {
                Some(t) => Some(validate_row("robot.tool", t.alpha, t.a, t.d, t.theta, units.angle)?),
                None => None,
            };
            chain_from_dh(&name, units, convention, &joints, tool, base)
        }
        (None, Some(file)) => {
            if spec.dh.is_some() || spec.tool.is_some() {
                return Err(invalid(
                    "robot.urdf",
                    "`dh` and `tool` describe DH rows; a URDF robot takes `base_link` and `tip_link`",
                ));
            }
            let base_link = spec
                .base_link
                .as_deref()
                .ok_or_else(|| invalid("robot.base_link", "name the URDF link the chain starts from"))?;
            let tip_link = spec
                .tip_link
                .as_deref()
                .ok_or_else(|| invalid("robot.tip_link", "name the URDF link the chain ends at"))?;
            let mut chain = crate::mechanism::urdf::chain_from_urdf(&dir.join(file), base_link, tip_link, units)?;
            chain.name = name;
            chain.base = base * chain.base;
            chain
        }
    };
    let home = match &spec.home {
        Some(h) => {
            let q = chain.q_from_file(h).map_err(|e| invalid("robot.home", e.to_string()))?;
            chain.check_limits(&q).map_err(|e| invalid("robot.home", e.to_string()))?;
            q
        }
        None => {
            // zero, moved into the limits where zero is outside them
            chain.joints.iter().map(|j| j.limits.map_or(0.0, |(lo, hi)| 0.0f64.clamp(lo, hi))).collect()
        }
    };
    Ok(Robot { chain, home })
}
