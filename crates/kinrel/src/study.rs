//! Study files (TOML): the serde model of the file, and its validation into domain types.
//!
//! Parse, then validate once: the numerics only ever see validated objects (a [`crate::mechanism::Chain`] in
//! internal units, checked uncertain inputs, …). Unknown keys are errors everywhere.

pub mod expr;
pub mod inputs;
pub mod iso9283;
pub mod parallel;
pub mod path;
pub mod sections;
pub mod value;

use std::path::{Path, PathBuf};

use nalgebra::{Translation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::analysis::iso9283::Iso9283Request;
use crate::analysis::path::Path as ToolPath;
use crate::analysis::reliability::{Method, Settings};
use crate::analysis::scenario::{Robot, Scenario, Target};
use crate::analysis::sensitivity::SensitivityRequest;
use crate::analysis::workspace::MapRequest;
use crate::error::{Error, Result, invalid};
use crate::mechanism::chain::{Chain, JointKind};
use crate::mechanism::dh::{DhBuilder, DhConvention, DhRow};
use crate::se3::{Iso3, rpy};
use crate::units::{AngleUnit, LengthUnit, Units};
use inputs::{ClearanceSpec, JointErrorSpec, LimitSpec};
use value::{exact_array, exact_array_opt};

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
    /// `m` or `mm` (required with DH `joints`; a URDF robot defaults to the URDF's metres).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_unit: Option<LengthUnit>,
    /// `deg` or `rad` (required with DH `joints`; a URDF robot defaults to the URDF's radians).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_unit: Option<AngleUnit>,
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
    /// With `position`, for a closed chain that commands platform angles: the platform's roll,
    /// pitch, yaw in the angle unit (URDF order); the home orientation when absent.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact_array_opt::<_, 3>")]
    pub orientation: Option<[f64; 3]>,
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
    /// Deviations of link parameters, keyed by parameter name: DH (`a2`, `d4`, `alpha1`, …) or
    /// URDF origin coordinates (`elbow_joint.xyz.z`, dotted keys).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_error: Option<inputs::LinkErrorSpec>,
    /// The failure limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit: Option<LimitSpec>,
    /// An identical-limb parallel manipulator whose limb is `[robot]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parallel: Option<parallel::ParallelSpec>,
    /// A tool path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<path::PathSpec>,
    /// Workspace maps for `kinrel run`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub map: Vec<sections::MapSpec>,
    /// Methods and their settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub methods: Option<sections::MethodsSpec>,
    /// ISO 9283 pose accuracy and repeatability from simulation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iso9283: Option<iso9283::Iso9283Spec>,
    /// Sensitivities at the analysed poses for `kinrel run`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<sections::SensitivitySpec>,
    /// Tolerance allocation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design: Option<sections::DesignSpec>,
}

/// A validated analysis entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// A name for results.
    pub name: String,
    /// Where.
    pub target: Target,
}

/// A validated study: the [`Scenario`] it describes, the poses, path and maps it asks about,
/// and the method settings of its `[methods]` section.
#[derive(Debug, Clone)]
pub struct Study {
    /// The file it came from.
    pub path: PathBuf,
    /// The robot, its uncertain inputs and the limit.
    pub scenario: Scenario,
    /// Poses named by the study.
    pub analyses: Vec<Analysis>,
    /// The tool path, if the study has one.
    pub tool_path: Option<ToolPath>,
    /// The methods `[methods]` names, if it names any.
    pub methods: Option<Vec<Method>>,
    /// The settings of `[methods]` (defaults elsewhere).
    pub settings: Settings,
    /// The `[[map]]`s, validated.
    pub maps: Vec<MapRequest>,
    /// The `[iso9283]` section, validated.
    pub iso9283: Option<Iso9283Request>,
    /// The `[sensitivity]` section, validated, if the study has one.
    pub sensitivity: Option<SensitivityRequest>,
    /// The file as parsed, for echoing.
    pub spec: StudySpec,
}

/// Validates every `[[map]]` ([`sections::MapSpec::validate`]) and that no two share a name (their files
/// would overwrite each other).
fn validate_maps(
    specs: &[sections::MapSpec],
    angle: crate::units::AngleUnit,
    takes_orientation: bool,
) -> Result<Vec<crate::analysis::workspace::MapRequest>> {
    let maps =
        specs.iter().enumerate().map(|(i, m)| m.validate(i, angle, takes_orientation)).collect::<Result<Vec<_>>>()?;
    for (i, m) in maps.iter().enumerate() {
        if let Some(j) = maps[..i].iter().position(|o| o.name == m.name) {
            return Err(invalid(
                format!("map[{i}].name"),
                format!(
                    "`{}` is also the name of map[{j}]: their files would overwrite each other; rename one",
                    m.name
                ),
            ));
        }
    }
    Ok(maps)
}

/// A value error (it names the field) placed in `path`; other errors unchanged (an
/// [`Error::InFile`] already says its file).
fn in_file(path: &Path, e: Error) -> Error {
    match e {
        Error::Invalid { .. } | Error::Input { .. } | Error::JointCount { .. } | Error::OutsideLimits { .. } => {
            Error::InFile { path: path.to_owned(), error: Box::new(e) }
        }
        other => other,
    }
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
    /// An admissible error given in file units (the length unit, or the angle unit for a
    /// rotation limit), in internal units, as [`crate::analysis::reliability::Settings::e_max`]
    /// takes it.
    ///
    /// # Errors
    /// A value that is not a positive number (`e_max` named in the message).
    pub fn e_max_from_file(&self, e_max: f64) -> Result<f64> {
        let response = self.scenario.limit().map_or(crate::propagation::ErrorKind::Translation, |l| l.error);
        crate::reliability::event::Limit::new(response, e_max).map_err(|e| e.at_field("e_max", ""))?;
        Ok(match response {
            crate::propagation::ErrorKind::Translation => e_max,
            crate::propagation::ErrorKind::Rotation => self.scenario.chain().units.angle.to_rad(e_max),
        })
    }

    /// The methods `[methods]` names, or [`Method::defaults_for`] the study's inputs.
    pub fn methods_or_default(&self) -> Vec<Method> {
        self.methods.clone().unwrap_or_else(|| Method::defaults_for(self.scenario.parameters()))
    }

    /// Reads, parses and validates a study or robot file.
    ///
    /// # Errors
    /// A file that cannot be read, is not TOML of the study's shape (unknown keys included), or
    /// has a value out of its domain: the error names the file's field and how to fix it.
    ///
    /// # Examples
    /// ```
    /// # let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sofm-6dof-normal.toml");
    /// let study = kinrel::study::Study::load(&path)?; // examples/sofm-6dof-normal.toml
    /// assert_eq!(study.scenario.chain().dof(), 6);
    /// assert_eq!(study.scenario.parameters().len(), 12); // 6 joint errors, 6 link tolerances
    /// assert_eq!(study.tool_path.as_ref().map(|p| p.points.len()), Some(10));
    /// # Ok::<(), kinrel::Error>(())
    /// ```
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_toml(&read(path)?, path)
    }

    /// Parses and validates a study's TOML text as [`Study::load`] does the file's: `path`
    /// names it in errors and results and resolves its relative file names (`include`,
    /// `urdf`).
    ///
    /// # Errors
    /// As [`Study::load`], but for reading the file.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self> {
        let spec = parse_spec(text, path)?;
        Self::from_spec(spec, path).map_err(|e| in_file(path, e))
    }

    /// Validates a parsed study; `path` resolves relative file names.
    pub fn from_spec(spec: StudySpec, path: &Path) -> Result<Self> {
        let dir = path.parent().unwrap_or(Path::new("."));
        let (robot_spec, robot_dir, included) = match (&spec.robot, &spec.include) {
            (Some(_), Some(_)) => {
                return Err(invalid("include", "a study has either `include` or a `[robot]` section, not both"));
            }
            (Some(r), None) => (r.clone(), dir.to_owned(), None),
            (None, Some(inc)) => {
                let p = dir.join(inc);
                let inc_spec = parse_spec(&read(&p)?, &p)?;
                let r = inc_spec
                    .robot
                    .ok_or_else(|| invalid("include", format!("{} has no [robot] section", p.display())))?;
                (r, p.parent().unwrap_or(Path::new(".")).to_owned(), Some(p))
            }
            (None, None) => {
                return Err(invalid(
                    "robot",
                    "the file has no [robot] section: add one (or `include = \"robot.toml\"`)",
                ));
            }
        };
        let closure = match &spec.parallel {
            Some(p) if p.is_closure()? => Some(p),
            _ => None,
        };
        if let Some(p) = closure {
            return Self::from_closed(&spec, p, &robot_spec, &robot_dir, path).map_err(|e| match included {
                Some(p) => in_file(&p, e),
                None => e,
            });
        }
        // a value error of an included robot is in the included file: say so
        let robot = validate_robot(&robot_spec, &robot_dir).map_err(|e| match included {
            Some(p) => in_file(&p, e),
            None => e,
        })?;
        let mut analyses = Vec::new();
        for (i, a) in spec.analysis.iter().enumerate() {
            let field = format!("analysis[{i}]");
            if a.orientation.is_some() {
                return Err(invalid(
                    format!("{field}.orientation"),
                    "an analysis orientation is a closed chain's commanded platform orientation; a serial robot's \
                     pose is given by `position` (the tool's orientation follows) or `q`",
                ));
            }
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
        let parallel =
            spec.parallel.as_ref().map(|p| parallel::validate(p, &robot.chain, spec.clearance.as_ref())).transpose()?;
        let is_parallel = parallel.is_some();
        let mut scenario = if let Some(par) = parallel {
            if spec.joint_error.is_some() || spec.link_error.is_some() {
                return Err(invalid(
                    "parallel",
                    "a parallel study takes its actuator errors in `parallel.actuator_error`; [joint_error] and [link_error] are for serial robots",
                ));
            }
            Scenario::parallel(robot, par)?
        } else {
            let inputs = inputs::validate_inputs(
                &robot.chain,
                spec.clearance.as_ref(),
                spec.joint_error.as_ref(),
                spec.link_error.as_ref().map(|l| &l.0),
            )?;
            Scenario::serial(robot, inputs)?
        };
        if let Some(l) = limit {
            scenario = scenario.with_limit(l);
        }
        let maps = validate_maps(&spec.map, scenario.chain().units.angle, false)?;
        let robot = scenario.robot();
        let tool_path = spec.path.as_ref().map(|p| path::validate_path(p, &robot.chain, &robot.home)).transpose()?;
        if tool_path.is_some() && is_parallel {
            return Err(invalid(
                "path",
                "paths are supported for serial robots; give the platform positions as [[analysis]] entries",
            ));
        }
        Self::finish(spec, path, scenario, analyses, tool_path, maps, is_parallel)
    }

    /// The sections every kind of study validates alike — `[methods]`, `[iso9283]` (against the
    /// named poses), `[design]` and `[sensitivity]` — and the study.
    fn finish(
        spec: StudySpec,
        path: &Path,
        scenario: Scenario,
        analyses: Vec<Analysis>,
        tool_path: Option<ToolPath>,
        maps: Vec<crate::analysis::workspace::MapRequest>,
        is_parallel: bool,
    ) -> Result<Self> {
        let methods_spec = spec.methods.clone().unwrap_or_default();
        let settings = methods_spec.settings()?;
        let methods = methods_spec.method_list()?;
        let named: Vec<(String, Target)> = analyses.iter().map(|a| (a.name.clone(), a.target.clone())).collect();
        let iso9283 = spec
            .iso9283
            .as_ref()
            .map(|s| iso9283::validate(s, scenario.chain(), &named, &settings, is_parallel))
            .transpose()?;
        if let Some(d) = &spec.design {
            // Checked now (bad values named at load), the target may come later from the command line.
            let fallback = (!d.has_criterion()).then_some(crate::analysis::design::Criterion::TargetPf(0.01));
            d.request(fallback)?;
        }
        let has_limit = scenario.limit().is_some();
        let sensitivity = spec.sensitivity.as_ref().map(|s| s.validate(has_limit)).transpose()?;
        Ok(Self {
            path: path.to_owned(),
            scenario,
            analyses,
            tool_path,
            methods,
            settings,
            maps,
            iso9283,
            sensitivity,
            spec,
        })
    }

    /// Validates a closed-chain study (`[parallel]` of the closure model).
    fn from_closed(
        spec: &StudySpec,
        par: &parallel::ParallelSpec,
        robot_spec: &RobotSpec,
        robot_dir: &Path,
        path: &Path,
    ) -> Result<Self> {
        let name = robot_spec.name.clone().unwrap_or_else(|| "robot".to_owned());
        let limbs = match (&robot_spec.urdf, &par.platform) {
            (Some(file), Some(tips)) => {
                if robot_spec.tip_link.is_some() {
                    return Err(invalid(
                        "robot.tip_link",
                        "a closed chain ends at the platform's tips, `parallel.platform`: leave `tip_link` out",
                    ));
                }
                if robot_spec.dh.is_some() || robot_spec.tool.is_some() || robot_spec.joints.is_some() {
                    return Err(invalid("robot.urdf", "a URDF robot takes no DH `dh`, `joints` or `tool`"));
                }
                if !par.limbs.is_empty() {
                    return Err(invalid(
                        "parallel.limbs",
                        "a URDF closed chain's limbs are its branches to `platform`: leave `limbs` out",
                    ));
                }
                let units = robot_units(robot_spec)?;
                let base = match &robot_spec.base {
                    Some(b) => transform_from_spec("robot.base", b, units.angle)?,
                    None => Iso3::identity(),
                };
                let mut limbs = Vec::with_capacity(tips.len());
                for tip in tips {
                    let mut c =
                        chain_from_urdf(&robot_dir.join(file), robot_spec.base_link.as_deref(), Some(tip), units)?;
                    c.name.clone_from(&name);
                    c.base = base * c.base;
                    limbs.push((tip.clone(), c));
                }
                limbs
            }
            (None, Some(_)) => {
                return Err(invalid(
                    "parallel.platform",
                    "`platform` names the tip links of a URDF tree: give `[robot] urdf = \"…\"`, or DH `limbs` placed by \
                     their frames",
                ));
            }
            (_, None) => {
                let robot = validate_robot(robot_spec, robot_dir)?;
                parallel::dh_limbs(par, &robot.chain)?
            }
        };
        let home = if par.platform.is_some() { robot_spec.home.as_deref() } else { None };
        let mech = parallel::validate_closed(par, &name, limbs, home)?;
        let table = mech.joint_table();
        let mut joint_error = spec.joint_error.clone();
        if let Some(v) = par.actuator_error {
            if joint_error.is_some() {
                return Err(invalid(
                    "parallel.actuator_error",
                    "give the actuator errors either here or in [joint_error], not both",
                ));
            }
            let mut je = inputs::JointErrorSpec::default();
            for &g in &mech.actuated {
                je.joint.insert((g + 1).to_string(), v);
            }
            joint_error = Some(je);
        }
        let inputs = inputs::validate_inputs(
            &table,
            spec.clearance.as_ref(),
            joint_error.as_ref(),
            spec.link_error.as_ref().map(|l| &l.0),
        )?;
        let mut analyses = Vec::new();
        for (i, a) in spec.analysis.iter().enumerate() {
            let field = format!("analysis[{i}]");
            let target = match (&a.position, &a.q) {
                (Some(p), None) => {
                    for (k, &v) in p.iter().enumerate() {
                        finite(&format!("{field}.position[{k}]"), v)?;
                    }
                    let position = Vector3::new(p[0], p[1], p[2]);
                    match a.orientation {
                        None => Target::Position(position),
                        Some(o) => {
                            let field = format!("{field}.orientation");
                            for (k, &v) in o.iter().enumerate() {
                                finite(&format!("{field}[{k}]"), v)?;
                            }
                            if !mech.commands_orientation() {
                                return Err(invalid(
                                    field,
                                    "the mechanism commands no platform angle (`[parallel] commanded`): its \
                                     orientation is what the mechanism makes it; leave `orientation` out",
                                ));
                            }
                            Target::Pose { position, rpy: o.map(|v| mech.units.angle.to_rad(v)) }
                        }
                    }
                }
                _ => return Err(invalid(&field, "a closed-chain study is analysed at a platform `position`")),
            };
            analyses.push(Analysis { name: a.name.clone().unwrap_or_else(|| format!("analysis {}", i + 1)), target });
        }
        let limit = spec.limit.as_ref().map(|l| inputs::validate_limit(l, mech.units)).transpose()?;
        let mech_commands_orientation = mech.commands_orientation();
        let mut scenario = Scenario::closed(mech, inputs)?;
        if let Some(l) = limit {
            scenario = scenario.with_limit(l);
        }
        let tool_path = match &spec.path {
            None => None,
            Some(p) if p.start.is_some() || p.orientation.as_ref().is_some_and(|o| o.q.is_some()) => {
                return Err(invalid(
                    "path",
                    "a closed chain's path is a list of platform positions (`points` or `curve`), continued from the \
                     home configuration, with the platform orientation `{ rpy = [...] }` where the mechanism \
                     commands angles: leave `start` and `orientation.q` out",
                ));
            }
            Some(p) if p.orientation.is_some() && !mech_commands_orientation => {
                return Err(invalid(
                    "path.orientation",
                    "the mechanism commands no platform angle (`[parallel] commanded`): its orientation is what \
                     the mechanism makes it; leave `orientation` out",
                ));
            }
            Some(p) => Some(path::validate_path(p, scenario.chain(), &scenario.robot().home)?),
        };
        let maps = validate_maps(&spec.map, scenario.chain().units.angle, mech_commands_orientation)?;
        Self::finish(spec.clone(), path, scenario, analyses, tool_path, maps, false)
    }

    /// The `[[analysis]]` poses with their names.
    pub fn named_analyses(&self) -> Vec<(String, Target)> {
        self.analyses.iter().map(|a| (a.name.clone(), a.target.clone())).collect()
    }

    /// The study's `[iso9283]` request, or without the section the defaults (100 robots, 30
    /// cycles, the `[methods]` seed and sampling of fuzzy inputs) at every `[[analysis]]` pose.
    ///
    /// # Errors
    /// No section and no `[[analysis]]` pose (nothing to test), or a parallel study.
    pub fn iso9283_or_default(&self) -> Result<Iso9283Request> {
        match &self.iso9283 {
            Some(r) => Ok(r.clone()),
            None => iso9283::validate(
                &iso9283::Iso9283Spec::default(),
                self.scenario.chain(),
                &self.named_analyses(),
                &self.settings,
                self.scenario.parallel_manipulator().is_some(),
            )
            .map_err(|e| in_file(&self.path, e)),
        }
    }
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

/// The units of a `[robot]` section (a URDF robot defaults to the URDF's metres and radians).
fn robot_units(spec: &RobotSpec) -> Result<Units> {
    Ok(match (spec.length_unit, spec.angle_unit) {
        (Some(length), Some(angle)) => Units { length, angle },
        // A URDF is in metres and radians (its specification), so a URDF robot needs no units.
        (length, angle) if spec.urdf.is_some() => {
            Units { length: length.unwrap_or(LengthUnit::Metre), angle: angle.unwrap_or(AngleUnit::Radian) }
        }
        (None, _) => {
            return Err(invalid(
                "robot.length_unit",
                "say which unit the DH lengths are in: length_unit = \"m\" or \"mm\"",
            ));
        }
        (_, None) => {
            return Err(invalid(
                "robot.angle_unit",
                "say which unit the DH angles are in: angle_unit = \"deg\" or \"rad\"",
            ));
        }
    })
}

/// Validates a `[robot]` section into a [`Robot`]; `dir` resolves a relative `urdf` path.
pub fn validate_robot(spec: &RobotSpec, dir: &Path) -> Result<Robot> {
    let units = robot_units(spec)?;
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
            let mut b = DhBuilder::new(convention, units).name(&name).base(base);
            for r in rows {
                b = b.joint(r.kind, DhRow { alpha: r.alpha, a: r.a, d: r.d, theta: r.theta });
                if let Some([lo, hi]) = r.limits {
                    b = b.limits(lo, hi);
                }
            }
            if let Some(t) = &spec.tool {
                b = b.tool(DhRow { alpha: t.alpha, a: t.a, d: t.d, theta: t.theta });
            }
            b.build().map_err(dh_field)?
        }
        (None, Some(file)) => {
            if spec.dh.is_some() || spec.tool.is_some() {
                return Err(invalid(
                    "robot.urdf",
                    "`dh` and `tool` describe DH rows; a URDF robot takes `base_link` and `tip_link`",
                ));
            }
            // Without `base_link`/`tip_link`: the tree's root and its single leaf.
            let mut chain =
                chain_from_urdf(&dir.join(file), spec.base_link.as_deref(), spec.tip_link.as_deref(), units)?;
            chain.name = name;
            chain.base = base * chain.base;
            chain
        }
    };
    let home = match &spec.home {
        Some(h) => Some(chain.q_from_file(h).map_err(|e| invalid("robot.home", e.to_string()))?),
        None => None,
    };
    Robot::new(chain, home).map_err(|e| invalid("robot.home", e.to_string()))
}

/// A study's `urdf = "file"` robot: the chain between `base_link` and `tip_link`.
#[cfg(feature = "urdf")]
fn chain_from_urdf(file: &Path, base_link: Option<&str>, tip_link: Option<&str>, units: Units) -> Result<Chain> {
    crate::mechanism::urdf::chain_from_urdf_defaults(file, base_link, tip_link, units)
}

/// Without the `urdf` feature a study's `urdf = "file"` robot cannot be read; the error says so.
#[cfg(not(feature = "urdf"))]
fn chain_from_urdf(file: &Path, _base_link: Option<&str>, _tip_link: Option<&str>, _units: Units) -> Result<Chain> {
    Err(Error::Urdf {
        path: file.to_owned(),
        message: "this build of kinrel has no URDF support: enable the `urdf` feature".to_owned(),
    })
}

/// Places an error of the DH builder (`joint N <parameter>`, `tool <parameter>`) at its field
/// of `[robot]`.
fn dh_field(e: Error) -> Error {
    let Error::Input { input, .. } = &e else { return e };
    let field = match input.split_once(' ') {
        Some(("joint", rest)) => match rest.split_once(' ') {
            Some((n, what)) => format!("robot.joints[{}].{what}", n.parse::<usize>().map_or(0, |n| n - 1)),
            None => "robot.joints".to_owned(),
        },
        Some(("tool", what)) => format!("robot.tool.{what}"),
        _ => "robot.joints".to_owned(),
    };
    e.at_field(field, "")
}

// Without the `urdf` feature a URDF robot is refused with an error that names the feature.
#[cfg(all(test, not(feature = "urdf")))]
mod tests {
    use super::*;

    #[test]
    fn urdf_robot_needs_the_feature() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/ur5-urdf.toml");
        let e = Study::load(&path).unwrap_err();
        assert!(matches!(e, Error::Urdf { .. }), "{e:?}");
        assert!(e.to_string().contains("enable the `urdf` feature"), "{e}");
    }
}
