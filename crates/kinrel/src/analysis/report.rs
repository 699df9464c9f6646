//! Results as reported: one shape for every method ([`MethodResult`], the rows of the JSON
//! `results`), built from the methods' typed results here and nowhere else, and the one place
//! where results are converted from internal units (radians) to the file units of a robot.

use serde::Serialize;

use super::path::Path;
use super::pose::{PoseErrorReport, parallel_error, serial_error};
use super::reliability::{Method, PathReliability, PoseReliability, Settings, analyze, analyze_pose, sample_positions};
use super::scenario::{Scenario, Target};
use crate::error::Result;
use crate::mechanism::ik::{self, IkOptions, IkTarget};
use crate::mechanism::{Chain, JacobianKind};
use crate::propagation::inputs::InputParameter;
use crate::propagation::{ErrorKind, ModelKind};
use crate::reliability::context::RunContext;
use crate::reliability::event::SampleFuzzyAs;
use crate::reliability::fuzzy::FuzzyResult;
use crate::reliability::mcs::McsResult;
use crate::reliability::result::{
    DesignPointReport, FormResult, FosmResult, FosmScalarResult, Moments, SofmResult, ZUnit,
};
use crate::units::{Dimension, Units};

/// The result of one method at one pose. Fields a method does not produce are `None` (left out
/// of JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct MethodResult {
    /// The method, exactly as named on the command line.
    pub method: String,
    /// Probability of failure.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf: Option<f64>,
    /// 95 % interval of `pf` (MCS: Wilson score).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf_ci95: Option<[f64; 2]>,
    /// Coefficient of variation of the MCS estimate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cov: Option<f64>,
    /// MCS samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// MCS failed samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failures: Option<u64>,
    /// Reliability index: FORM's most likely design point; `−Φ⁻¹(pf)` for FOSM.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// FORM: every distinct design point found, most likely first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design_points: Option<Vec<DesignPointReport>>,
    /// FORM: the series-system estimate over the design points.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf_series: Option<f64>,
    /// FORM: bounds of the series-system probability.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf_series_bounds: Option<[f64; 2]>,
    /// SOFM / FOSM-scalar: the moments of the performance function.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moments: Option<Moments>,
    /// SOFM: the max-entropy multipliers λ0…λ4 of the standardized performance function
    /// (ascending powers; the SOFM paper prints them in descending order).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambdas: Option<[f64; 5]>,
    /// SOFM: the density fitted to the four moments (`max-entropy`, or a Johnson type where no
    /// maximum-entropy density has them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density: Option<String>,
    /// SOFM: Pf from the Johnson density with the same four moments, beside the max-entropy
    /// `pf` (four moments do not pin a tail down: the spread of the two is part of the answer).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf_johnson: Option<f64>,
    /// SOFM: the density of the error implied by the fitted density, `(e, f(e))` (internal
    /// units), for figures.
    #[serde(skip)]
    pub error_density: Option<Vec<(f64, f64)>>,
    /// FOSM: mean of the response's part of δp (Gaussian approximation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_mean: Option<[f64; 3]>,
    /// FOSM: covariance of the response's part of δp, rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_cov: Option<[[f64; 3]; 3]>,
    /// Fuzzy: the largest error at α = 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e_alpha0: Option<f64>,
    /// Fuzzy: the failure possibility, exact crossing `sup{α : e_right(α) > e_max}`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_f: Option<f64>,
    /// Fuzzy: the failure possibility by the fuzzy paper's Eq. 17.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_f_linear: Option<f64>,
    /// Fuzzy: the membership function of the error, `[alpha, e_left, e_right]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub membership: Option<Vec<[f64; 3]>>,
    /// Fuzzy: which optimiser ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimizer: Option<String>,
    /// Fuzzy, certified optimiser: the rigorous upper bound of `e_alpha0`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper_bound: Option<f64>,
    /// Fuzzy, certified optimiser: upper bound minus attained value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap: Option<f64>,
    /// Fuzzy: evaluations of the whole membership function (`evaluations` is the α = 0 search's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluations_total: Option<u64>,
    /// MCS with fuzzy inputs: how they were sampled.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_fuzzy_as: Option<crate::reliability::event::SampleFuzzyAs>,
    /// The error model used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<crate::propagation::ModelKind>,
    /// The performance function the method used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub performance: Option<String>,
    /// How the performance function Z (and its moments) scales with the response's unit.
    #[serde(skip)]
    pub z_unit: ZUnit,
    /// Model evaluations (pose errors, and gradients counted as one each).
    pub evaluations: u64,
    /// Wall-clock seconds of the method.
    pub seconds: f64,
    /// Remarks on the result.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

impl MethodResult {
    /// The report of a Monte Carlo run that evaluated the model `evaluations` times.
    pub fn from_mcs(r: &McsResult, evaluations: u64) -> Self {
        Self {
            method: "mcs".into(),
            pf: Some(r.pf),
            pf_ci95: Some(r.pf_ci95),
            cov: Some(r.cov),
            samples: Some(r.samples),
            failures: Some(r.failures),
            evaluations,
            seconds: r.seconds,
            ..Self::default()
        }
    }

    /// The report of the fuzzy method (fuzzy paper §3.3, Eqs. 15–17).
    pub fn from_fuzzy(r: FuzzyResult, seconds: f64) -> Self {
        Self {
            method: "fuzzy".into(),
            e_alpha0: Some(r.e_alpha0),
            alpha_f: Some(r.alpha_f),
            alpha_f_linear: Some(r.alpha_f_linear),
            membership: Some(r.membership),
            optimizer: Some(r.optimizer),
            upper_bound: r.upper_bound,
            gap: r.gap,
            evaluations: r.evaluations as u64,
            evaluations_total: Some(r.evaluations_total as u64),
            seconds,
            ..Self::default()
        }
    }

    /// Converts the result from internal units (radians) to the study's file units: design points
    /// per input dimension; for a rotation response, errors and their moments to the angle unit.
    pub fn to_file_units(&mut self, units: Units, response: ErrorKind, parameters: &[InputParameter]) {
        if let Some(dps) = self.design_points.as_mut() {
            for d in dps {
                for (x, p) in d.x.iter_mut().zip(parameters) {
                    *x = units.to_file(p.dimension, *x);
                }
            }
        }
        if response != ErrorKind::Rotation {
            return;
        }
        let f = units.to_file(Dimension::Angle, 1.0);
        let squared = self.z_unit == ZUnit::ResponseSquared;
        let fz = if squared { f * f } else { f };
        for v in [&mut self.e_alpha0, &mut self.upper_bound, &mut self.gap].into_iter().flatten() {
            *v *= f;
        }
        if let Some(c) = self.error_density.as_mut() {
            for (e, d) in c.iter_mut() {
                *e *= f;
                *d /= f;
            }
        }
        if let Some(m) = self.membership.as_mut() {
            for row in m {
                row[1] *= f;
                row[2] *= f;
            }
        }
        if let Some(m) = self.dp_mean.as_mut() {
            for v in m.iter_mut() {
                *v *= f;
            }
        }
        if let Some(c) = self.dp_cov.as_mut() {
            c.iter_mut().flatten().for_each(|v| *v *= f * f);
        }
        if let Some(m) = self.moments.as_mut() {
            m.mean *= fz;
            m.std *= fz;
        }
    }
}

impl From<&FosmResult> for MethodResult {
    fn from(r: &FosmResult) -> Self {
        Self {
            method: "fosm".into(),
            pf: Some(r.pf),
            beta: Some(r.beta),
            dp_mean: Some(r.dp_mean),
            dp_cov: Some(r.dp_cov),
            performance: Some("P(‖δp‖ > e_max), δp Gaussian to first order".into()),
            evaluations: r.evaluations,
            seconds: r.seconds,
            ..Self::default()
        }
    }
}

impl From<&FosmScalarResult> for MethodResult {
    fn from(r: &FosmScalarResult) -> Self {
        Self {
            method: "fosm-scalar".into(),
            pf: Some(r.pf),
            beta: Some(r.beta),
            moments: Some(r.moments),
            performance: Some("Z = e_max − ε (SOFM paper Eqs. 4, 6–7)".into()),
            evaluations: r.evaluations,
            seconds: r.seconds,
            ..Self::default()
        }
    }
}

impl From<&FormResult> for MethodResult {
    fn from(r: &FormResult) -> Self {
        let mut notes = Vec::new();
        if r.design_points.len() > 1 {
            notes.push(format!(
                "{} design points found; pf is the most likely one's, pf_series the union of all",
                r.design_points.len()
            ));
        }
        notes.push(format!("{} of {} starts converged", r.starts_converged, r.starts));
        Self {
            method: "form".into(),
            pf: Some(r.pf),
            beta: r.beta,
            pf_series: Some(r.pf_series),
            pf_series_bounds: Some(r.pf_series_bounds),
            design_points: Some(r.design_points.clone()),
            performance: Some("Z = e_max² − ε²".into()),
            z_unit: ZUnit::ResponseSquared,
            evaluations: r.evaluations,
            seconds: r.seconds,
            notes,
            ..Self::default()
        }
    }
}

impl From<&SofmResult> for MethodResult {
    fn from(r: &SofmResult) -> Self {
        Self {
            method: if r.paper { "sofm-paper" } else { "sofm" }.into(),
            pf: Some(r.pf),
            moments: Some(r.moments),
            lambdas: r.lambdas,
            density: Some(r.density.clone()),
            pf_johnson: r.pf_johnson,
            error_density: Some(r.error_density.clone()),
            performance: Some(r.performance.into()),
            z_unit: if r.paper { ZUnit::Response } else { ZUnit::ResponseSquared },
            notes: r.notes.clone(),
            evaluations: r.evaluations,
            seconds: r.seconds,
            ..Self::default()
        }
    }
}

/// A pose of a chain, in file units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseReport {
    /// Joint values, file units.
    pub q: Vec<f64>,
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
    pub fn new(chain: &Chain, q: &[f64]) -> Self {
        let t = chain.pose(q);
        let r = t.rotation.to_rotation_matrix();
        let m = r.matrix();
        let p = t.translation.vector;
        Self {
            q: chain.q_to_file(q),
            position: [p.x, p.y, p.z],
            rotation: [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]),
            length_unit: chain.units.length.symbol(),
            angle_unit: chain.units.angle.symbol(),
        }
    }
}

/// The dexterity of a configuration (fuzzy paper Fig. 8).
#[derive(Debug, Clone, PartialEq, Serialize)]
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
    pub fn new(chain: &Chain, q: &[f64]) -> Self {
        let d = chain.dexterity(q, JacobianKind::Translational);
        Self {
            jacobian: d.jacobian,
            condition_number: d.condition_number.is_finite().then_some(d.condition_number),
            dexterity: d.dexterity,
            manipulability: d.manipulability,
        }
    }
}

/// The pose of one analysis, in file units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseOut {
    /// End-effector (platform) position.
    pub position: [f64; 3],
    /// Serial: the configuration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<f64>>,
    /// Serial from a position: the inverse-kinematics residual.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ik_residual: Option<f64>,
    /// Parallel: each limb's configuration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limbs: Option<Vec<Vec<f64>>>,
}

impl PoseReliability {
    /// The pose and the results in the file units of `scenario`.
    pub fn in_file_units(&self, scenario: &Scenario) -> (PoseOut, Vec<MethodResult>) {
        let chain = scenario.chain();
        let p = &self.pose;
        let pose = PoseOut {
            position: [p.position.x, p.position.y, p.position.z],
            q: p.q.as_ref().map(|q| chain.q_to_file(q)),
            ik_residual: p.ik_residual,
            limbs: p.limbs.as_ref().map(|ls| ls.iter().map(|q| chain.q_to_file(q)).collect()),
        };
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

/// One point of a path analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathPointReport {
    /// The point's number, from 1.
    pub index: usize,
    /// The curve parameter of the point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    /// The pose.
    #[serde(flatten)]
    pub pose: PoseOut,
    /// One result per method.
    pub results: Vec<MethodResult>,
}

/// One method's summary along a path (the SOFM paper's Tables 3–6 and Eq. 31).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    /// The method.
    pub method: String,
    /// Its Pf at every point.
    pub pf: Vec<Option<f64>>,
    /// Seconds over the points.
    pub seconds_total: f64,
    /// Eq. 31: mean |Pf − Pf_MCS| over the points (absent without MCS or for MCS itself).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a_err: Option<f64>,
    /// Eq. 31: mean seconds per point.
    pub a_time: f64,
}

/// A path analysis in file units: every point, the per-method summary, and the path as a
/// series system.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_mcs: Option<MethodResult>,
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
                PathPointReport { index: i + 1, t: path.t.as_ref().map(|t| t[i]), pose, results }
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
        }
    }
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
            let pf: Vec<Option<f64>> = points.iter().map(|p| p.results[k].pf).collect();
            let seconds_total: f64 = points.iter().map(|p| p.results[k].seconds).sum();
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
#[derive(Debug, Clone, PartialEq, Serialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisReport {
    /// The analysis's name.
    pub name: String,
    /// Parallel: the platform position.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    /// Parallel: each limb's configuration, file units.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limbs: Option<Vec<Vec<f64>>>,
    /// Serial: the configuration, file units.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<f64>>,
    /// Serial: the pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pose: Option<PoseReport>,
    /// Serial: the dexterity.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dexterity: Option<DexterityReport>,
    /// Serial from a position: every solution within the limits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solutions: Option<Vec<SolutionReport>>,
    /// The pose error at the nominal inputs (linear model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<ErrorReport>,
    /// The limit, file units (with results).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e_max: Option<f64>,
    /// One result per method, file units.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub results: Option<Vec<MethodResult>>,
    /// The Monte Carlo responses, file units (for a histogram).
    #[serde(skip)]
    pub samples: Option<Vec<f64>>,
    /// End positions drawn with the inputs' distributions (serial robots; for a scatter plot).
    #[serde(skip)]
    pub cloud: Option<Vec<[f64; 3]>>,
    /// The resolved position.
    #[serde(skip)]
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
        let mut report = Self {
            name: name.to_owned(),
            position: None,
            limbs: None,
            q: None,
            pose: None,
            dexterity: None,
            solutions: None,
            error: None,
            e_max: None,
            results: None,
            samples: None,
            cloud: None,
            nominal_position: [0.0; 3],
        };
        let at = if let Some(par) = scenario.parallel_manipulator() {
            let Target::Position(p) = target else {
                return Err(crate::error::invalid(
                    "analysis",
                    "a parallel study's analyses give a platform `position`, not `q`",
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
