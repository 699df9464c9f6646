//! The reports of analyses in file units, as the command line prints and writes them: a pose
//! ([`PoseReport`], [`DexterityReport`]), a named analysis with its policy ([`AnalysisReport`]),
//! a path with the SOFM paper's Eq. 31 table ([`PathReport`]).

use super::path::Path;
use super::pose::{PoseErrorReport, parallel_error, serial_error};
use super::reliability::{
    Method, PathReliability, Pose, PoseReliability, Settings, analyze, analyze_pose, sample_positions,
};
use super::report::MethodResult;
use super::scenario::{Scenario, Target};
use crate::error::Result;
use crate::mechanism::ik::{self, IkOptions, IkTarget};
use crate::mechanism::{Chain, JacobianKind};
use crate::propagation::{ErrorKind, ModelKind};
use crate::reliability::context::RunContext;
use crate::reliability::event::SampleFuzzyAs;
use crate::units::Units;

/// The derived value of a joint that mimics another (URDF `<mimic>`), in file units.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MimicValue {
    /// The coupled joint's name.
    pub joint: String,
    /// The name of the joint it follows.
    pub master: String,
    /// `q_joint = multiplier · q_master + offset`, in file units (joint's unit per master's).
    pub multiplier: f64,
    /// The offset, in the joint's file unit.
    pub offset: f64,
    /// The joint's derived value, file units.
    pub value: f64,
}

impl MimicValue {
    /// The derived values of every coupled joint of `chain` at `q` (every joint's values,
    /// internal units), base to tip; empty for a chain without mimics.
    pub fn list(chain: &Chain, q: &[f64]) -> Vec<Self> {
        let all = chain.all_q_to_file(q);
        chain
            .mimics
            .iter()
            .map(|m| Self {
                joint: chain.joints[m.joint].name.clone(),
                master: chain.joints[m.master].name.clone(),
                multiplier: chain.value_to_file(m.joint, m.multiplier * chain.value_from_file(m.master, 1.0)),
                offset: chain.value_to_file(m.joint, m.offset),
                value: all[m.joint],
            })
            .collect()
    }
}

/// A pose of a chain, in file units.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PoseReport {
    /// Joint values, file units: one per independent joint (the configuration as given).
    pub q: Vec<f64>,
    /// The joints that mimic others, with their derived values (absent from JSON when none).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Vec::is_empty"))]
    pub mimic: Vec<MimicValue>,
    /// End-effector position, length unit.
    pub position: [f64; 3],
    /// End-effector rotation matrix, a list of rows.
    pub rotation: [[f64; 3]; 3],
    /// Length unit.
    pub length_unit: &'static str,
    /// Angle unit.
    pub angle_unit: &'static str,
}

impl PoseReport {
    /// The pose of `chain` at `q` (internal units).
    ///
    /// # Panics
    /// If `q` does not hold one value per joint ([`Chain::check_q`]).
    pub fn new(chain: &Chain, q: &[f64]) -> Self {
        let t = chain.pose(q);
        let r = t.rotation.to_rotation_matrix();
        let m = r.matrix();
        let p = t.translation.vector;
        Self {
            q: chain.q_to_file(q),
            mimic: MimicValue::list(chain, q),
            position: [p.x, p.y, p.z],
            rotation: [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]),
            length_unit: chain.units.length.symbol(),
            angle_unit: chain.units.angle.symbol(),
        }
    }
}

impl PoseReport {
    /// The platform pose of the closed chain `mech` at its configuration `theta` (echoed in the
    /// units of the mechanism's joint table `table`).
    pub fn closed(mech: &crate::mechanism::closed::ClosedChain, table: &Chain, theta: &[f64]) -> Self {
        let t = mech.platform_pose(theta);
        let m = *t.rotation.to_rotation_matrix().matrix();
        let p = t.translation.vector;
        Self {
            q: table.q_to_file(theta),
            mimic: Vec::new(),
            position: [p.x, p.y, p.z],
            rotation: [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]),
            length_unit: table.units.length.symbol(),
            angle_unit: table.units.angle.symbol(),
        }
    }
}

impl From<crate::mechanism::Dexterity> for DexterityReport {
    fn from(d: crate::mechanism::Dexterity) -> Self {
        Self {
            jacobian: d.jacobian,
            condition_number: d.condition_number.is_finite().then_some(d.condition_number),
            dexterity: d.dexterity,
            manipulability: d.manipulability,
        }
    }
}

/// The dexterity of a configuration (fuzzy paper Fig. 8).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DexterityReport {
    /// Which Jacobian.
    pub jacobian: JacobianKind,
    /// κ(J), absent where J is singular.
    pub condition_number: Option<f64>,
    /// 1/κ(J).
    pub dexterity: f64,
    /// Yoshikawa's manipulability √det(J Jᵀ).
    pub manipulability: f64,
}

impl DexterityReport {
    /// The translational dexterity of `chain` at `q`.
    ///
    /// # Panics
    /// If `q` does not hold one value per joint ([`Chain::check_q`]).
    pub fn new(chain: &Chain, q: &[f64]) -> Self {
        chain.dexterity(q, JacobianKind::Translational).into()
    }
}

/// The pose of one analysis, in file units.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PoseOut {
    /// End-effector (platform) position.
    pub position: [f64; 3],
    /// Serial: the configuration.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub q: Option<Vec<f64>>,
    /// Serial from a position: the inverse-kinematics residual.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub ik_residual: Option<f64>,
    /// Parallel: each limb's configuration.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub limbs: Option<Vec<Vec<f64>>>,
}

impl PoseOut {
    /// A resolved pose of a scenario whose chain (or limb) is `chain`, in its file units.
    pub fn new(p: &Pose, chain: &Chain) -> Self {
        Self {
            position: [p.position.x, p.position.y, p.position.z],
            q: p.q.as_ref().map(|q| chain.q_to_file(q)),
            ik_residual: p.ik_residual,
            limbs: p.limbs.as_ref().map(|ls| ls.iter().map(|q| chain.q_to_file(q)).collect()),
        }
    }
}

impl PoseReliability {
    /// The pose and the results in the file units of `scenario`.
    pub fn in_file_units(&self, scenario: &Scenario) -> (PoseOut, Vec<MethodResult>) {
        let chain = scenario.chain();
        let pose = PoseOut::new(&self.pose, chain);
        let results = self
            .results
            .iter()
            .map(|m| {
                let mut m = m.clone();
                m.to_file_units(chain.units, self.response, scenario.parameters());
                m
            })
            .collect();
        (pose, results)
    }

    /// The limit in file units.
    pub fn e_max_in_file_units(&self, scenario: &Scenario) -> f64 {
        scenario.chain().units.to_file(self.response.dimension(), self.e_max)
    }
}

/// The reliability of one pose in file units, as `kinrel analyze --json` prints it and the
/// Python module's `Study.analyze(…).to_dict()` returns it: the study's file, the pose, the
/// limit, the parallel readings and every method's result (one type, so the two agree).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PoseAnalysisReport {
    /// The study's file, as given.
    pub study: String,
    /// The pose analysed.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub pose: PoseOut,
    /// The response the limit bounds.
    pub response: ErrorKind,
    /// The admissible error, file units.
    pub e_max: f64,
    /// How probabilistic methods sampled fuzzy inputs.
    pub sample_fuzzy_as: SampleFuzzyAs,
    /// A parallel manipulator's readings.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub readings: Option<crate::propagation::parallel::Readings>,
    /// Length unit.
    pub length_unit: &'static str,
    /// Angle unit.
    pub angle_unit: &'static str,
    /// Every method's result, file units.
    pub results: Vec<MethodResult>,
}

impl PoseAnalysisReport {
    /// The report of `r` (from [`analyze`] on `scenario` with `sample_fuzzy_as`), the study's
    /// file named `study`.
    pub fn new(study: &str, scenario: &Scenario, r: &PoseReliability, sample_fuzzy_as: SampleFuzzyAs) -> Self {
        let (pose, results) = r.in_file_units(scenario);
        let units = scenario.chain().units;
        Self {
            study: study.to_owned(),
            pose,
            response: r.response,
            e_max: r.e_max_in_file_units(scenario),
            sample_fuzzy_as,
            readings: scenario.parallel_manipulator().map(crate::propagation::parallel::Parallel::readings),
            length_unit: units.length.symbol(),
            angle_unit: units.angle.symbol(),
            results,
        }
    }
}

/// One point of a path analysis.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PathPointReport {
    /// The point's number, from 1.
    pub index: usize,
    /// The curve parameter of the point.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub t: Option<f64>,
    /// The pose.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub pose: PoseOut,
    /// One result per method.
    pub results: Vec<MethodResult>,
}

/// One method's summary along a path (the SOFM paper's Tables 3–6 and Eq. 31).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MethodSummary {
    /// The method.
    pub method: String,
    /// Its Pf at every point.
    pub pf: Vec<Option<f64>>,
    /// Seconds over the points.
    pub seconds_total: f64,
    /// Eq. 31: mean |Pf − Pf_MCS| over the points (absent without MCS or for MCS itself).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub a_err: Option<f64>,
    /// Eq. 31: mean seconds per point.
    pub a_time: f64,
}

/// A path analysis in file units: every point, the per-method summary, and the path as a
/// series system.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PathReport {
    /// The study (or another name of the scenario).
    pub study: String,
    /// The path's name.
    pub path: String,
    /// The response.
    pub response: ErrorKind,
    /// The limit, file units.
    pub e_max: f64,
    /// Length unit.
    pub length_unit: &'static str,
    /// Angle unit.
    pub angle_unit: &'static str,
    /// Every point.
    pub points: Vec<PathPointReport>,
    /// Per method.
    pub table: Vec<MethodSummary>,
    /// The probability that the tool fails anywhere along the path (series system, MCS).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub path_mcs: Option<MethodResult>,
    /// The path as a series system by subset simulation, when `subset` was asked.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub path_subset: Option<MethodResult>,
    /// The path as a series system by importance sampling (`is`, `is-ce`), when asked.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Vec::is_empty"))]
    pub path_is: Vec<MethodResult>,
}

impl PathReport {
    /// The report of `r`, the analysis of `path` by `methods` (in that order) on `scenario`.
    pub fn new(study: &str, scenario: &Scenario, path: &Path, methods: &[Method], r: &PathReliability) -> Self {
        let response = r.points.first().map_or(ErrorKind::Translation, |p| p.response);
        let e_max = r.points.first().map_or(0.0, |p| p.e_max_in_file_units(scenario));
        let points: Vec<PathPointReport> = r
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let (pose, results) = p.in_file_units(scenario);
                PathPointReport { index: i + 1, t: path.t.as_ref().and_then(|t| t.get(i).copied()), pose, results }
            })
            .collect();
        let table = summary(&points, methods);
        let units = scenario.chain().units;
        Self {
            study: study.to_owned(),
            path: path.name.clone(),
            response,
            e_max,
            length_unit: units.length.symbol(),
            angle_unit: units.angle.symbol(),
            points,
            table,
            path_mcs: r.series.clone(),
            path_subset: r.series_subset.clone(),
            path_is: r.series_is.clone(),
        }
    }
}

/// The `k`-th result of a point if it is `method`'s (the analysis keeps the methods' order).
fn result_of(p: &PathPointReport, k: usize, method: Method) -> Option<&MethodResult> {
    p.results.get(k).filter(|r| r.method == method.name())
}

fn summary(points: &[PathPointReport], methods: &[Method]) -> Vec<MethodSummary> {
    let n = points.len().max(1) as f64;
    let mcs: Option<Vec<Option<f64>>> = methods
        .contains(&Method::Mcs)
        .then(|| points.iter().map(|p| p.results.iter().find(|r| r.method == "mcs").and_then(|r| r.pf)).collect());
    methods
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let pf: Vec<Option<f64>> = points.iter().map(|p| result_of(p, k, *m).and_then(|r| r.pf)).collect();
            let seconds_total: f64 = points.iter().filter_map(|p| result_of(p, k, *m)).map(|r| r.seconds).sum();
            let a_err = match (&mcs, *m == Method::Mcs) {
                (Some(ref_pf), false) => {
                    let diffs: Option<Vec<f64>> =
                        pf.iter().zip(ref_pf).map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).abs())).collect();
                    diffs.map(|d| d.iter().sum::<f64>() / n)
                }
                _ => None,
            };
            MethodSummary { method: m.name().into(), pf, seconds_total, a_err, a_time: seconds_total / n }
        })
        .collect()
}

/// The pose error at the nominal inputs, in file units.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ErrorReport {
    /// The model.
    pub model: ModelKind,
    /// δp = [δr; δt]: angles in the angle unit, lengths in the length unit.
    pub dp: [f64; 6],
    /// ‖δp_t‖, length unit.
    pub e_t: f64,
    /// ‖δp_r‖, angle unit.
    pub e_r: f64,
}

impl ErrorReport {
    /// The report of `r` in `units`.
    pub fn new(r: &PoseErrorReport, units: Units) -> Self {
        let a = |v: f64| units.angle.from_rad(v);
        Self {
            model: r.model,
            dp: [a(r.dp[0]), a(r.dp[1]), a(r.dp[2]), r.dp[3], r.dp[4], r.dp[5]],
            e_t: r.e_t,
            e_r: a(r.e_r),
        }
    }
}

/// One inverse-kinematics solution, file units.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SolutionReport {
    /// The configuration.
    pub q: Vec<f64>,
    /// The position residual.
    pub residual: f64,
    /// Whether the solver converged.
    pub converged: bool,
}

/// Everything reported about one named pose of a scenario: its configuration (for a position:
/// every inverse-kinematics solution within the limits, the one nearest the home configuration
/// used), pose and dexterity, the pose error at the nominal inputs (linear model), and every
/// method's result; the Monte Carlo responses and end positions for figures.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct AnalysisReport {
    /// The analysis's name.
    pub name: String,
    /// Parallel: the platform position.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub position: Option<[f64; 3]>,
    /// Parallel: each limb's configuration, file units.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub limbs: Option<Vec<Vec<f64>>>,
    /// Serial: the configuration, file units.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub q: Option<Vec<f64>>,
    /// Serial: the pose.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pose: Option<PoseReport>,
    /// Serial: the dexterity.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub dexterity: Option<DexterityReport>,
    /// Serial from a position: every solution within the limits.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub solutions: Option<Vec<SolutionReport>>,
    /// The pose error at the nominal inputs (linear model).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub error: Option<ErrorReport>,
    /// The limit, file units (with results).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub e_max: Option<f64>,
    /// One result per method, file units.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub results: Option<Vec<MethodResult>>,
    /// The Monte Carlo responses, file units (for a histogram).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub samples: Option<Vec<f64>>,
    /// End positions drawn with the inputs' distributions (serial robots; for a scatter plot).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub cloud: Option<Vec<[f64; 3]>>,
    /// The resolved position.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub nominal_position: [f64; 3],
}

/// How many end positions [`AnalysisReport::new`] draws for the scatter figures.
pub const CLOUD_POINTS: usize = 5000;

impl AnalysisReport {
    /// Everything about the pose `target` of `scenario` named `name`, with `methods` (none: the
    /// pose and its error only). The fuzzy paper's Table III compares the fuzzy method with MCS
    /// and does not say how it sampled the fuzzy inputs, so with both methods asked MCS runs
    /// under both readings (triangular and uniform), the setting's first.
    ///
    /// # Errors
    /// An unreachable or invalid target, or a method that fails.
    pub fn new(
        scenario: &Scenario,
        name: &str,
        target: &Target,
        methods: &[Method],
        settings: &Settings,
    ) -> Result<Self> {
        let chain = scenario.chain();
        let units = chain.units;
        let response = scenario.limit().map_or(ErrorKind::Translation, |l| l.error);
        let mut report = Self { name: name.to_owned(), ..Self::default() };
        let at = if let Some(mech) = scenario.closed_chain() {
            if target.platform().is_none() {
                return Err(crate::error::invalid(
                    "analysis",
                    "a closed-chain study's analyses give a platform `position`, not `q`",
                ));
            }
            let theta = super::reliability::resolve(scenario, target)?
                .q
                .ok_or_else(|| crate::error::invalid("analysis", "the closed chain's pose has no configuration"))?;
            report.q = Some(chain.q_to_file(&theta));
            report.pose = Some(PoseReport::closed(mech, chain, &theta));
            report.dexterity = Some(mech.dexterity(&theta).into());
            let inputs = scenario.inputs();
            if inputs.dim() > 0 || !inputs.clearances.is_empty() {
                let e = super::pose::closed_error(mech, inputs, &theta, ModelKind::Linear, response)?;
                report.error = Some(ErrorReport::new(&e, units));
            }
            target.clone()
        } else if let Some(par) = scenario.parallel_manipulator() {
            let Target::Position(p) = target else {
                return Err(crate::error::invalid(
                    "analysis",
                    "a parallel study's analyses give a platform `position` (neither `q` nor an orientation)",
                ));
            };
            let (r, m) = parallel_error(par, p, ModelKind::Linear, response)?;
            report.position = Some([p.x, p.y, p.z]);
            report.limbs = Some(m.configurations.iter().map(|q| par.limb.q_to_file(q)).collect());
            report.error = Some(ErrorReport::new(&r, units));
            Target::Position(*p)
        } else {
            let q = match target {
                Target::Configuration(q) => q.clone(),
                Target::Pose { .. } => return Err(super::reliability::orientation_refused()),
                Target::Position(p) => {
                    let opts = IkOptions { from: Some(scenario.robot().home.clone()), ..IkOptions::default() };
                    let sols = ik::solve(chain, &IkTarget::position(*p), &opts)?;
                    report.solutions = Some(
                        sols.iter()
                            .map(|s| SolutionReport {
                                q: chain.q_to_file(&s.q),
                                residual: s.residual,
                                converged: s.converged,
                            })
                            .collect(),
                    );
                    sols[0].q.clone()
                }
            };
            report.q = Some(chain.q_to_file(&q));
            report.pose = Some(PoseReport::new(chain, &q));
            report.dexterity = Some(DexterityReport::new(chain, &q));
            let inputs = scenario.inputs();
            if inputs.dim() > 0 || !inputs.clearances.is_empty() {
                report.error =
                    Some(ErrorReport::new(&serial_error(chain, inputs, &q, ModelKind::Linear, response)?, units));
            }
            Target::Configuration(q)
        };
        if methods.is_empty() || scenario.parameters().is_empty() || scenario.limit().is_none() {
            return Ok(report);
        }
        let mut s = settings.clone();
        s.mcs.keep_samples = true;
        let ctx = RunContext::new();
        let r = analyze(scenario, &at, methods, &s, &ctx)?;
        let (_, mut results) = r.in_file_units(scenario);
        if methods.contains(&Method::Fuzzy) && methods.contains(&Method::Mcs) {
            let mut other = settings.clone();
            other.sample_fuzzy_as = match settings.sample_fuzzy_as {
                SampleFuzzyAs::Triangular => SampleFuzzyAs::Uniform,
                SampleFuzzyAs::Uniform => SampleFuzzyAs::Triangular,
            };
            let r2 = analyze_pose(scenario, r.pose.clone(), &[Method::Mcs], &other, &ctx)?;
            results.extend(r2.in_file_units(scenario).1);
        }
        let dim = r.response.dimension();
        report.samples = r.samples.as_ref().map(|v| v.iter().map(|&e| units.to_file(dim, e)).collect());
        if scenario.parallel_manipulator().is_none() {
            report.cloud = Some(sample_positions(scenario, &r.pose, CLOUD_POINTS, s.mcs.seed, s.sample_fuzzy_as)?);
        }
        let p = r.pose.position;
        report.nominal_position = [p.x, p.y, p.z];
        report.e_max = Some(r.e_max_in_file_units(scenario));
        report.results = Some(results);
        Ok(report)
    }
}
