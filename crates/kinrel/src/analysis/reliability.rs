//! Reliability at one pose and along a path: resolve the pose (inverse kinematics for a position),
//! build the error model, run every requested method.

use nalgebra::Vector3;

use super::path::{Draw, Path, path_configurations};
use super::pose::configuration_for;
use super::report::MethodResult;
use super::scenario::{Scenario, Target};
use crate::error::{Error, Result, invalid};
use crate::mechanism::chain::JointKind;
use crate::propagation::exact::ExactModel;
use crate::propagation::inputs::{InputParameter, Role};
use crate::propagation::linear::LinearModel;
use crate::propagation::{ErrorKind, ModelKind};
use crate::propagation::{PointModel, PoseErrorModel};
use crate::reliability::context::RunContext;
use crate::reliability::event::Limit;
use crate::reliability::event::{Event, SampleFuzzyAs};
use crate::reliability::form::FormOptions;
use crate::reliability::fuzzy::{FuzzyOptions, FuzzyResult};
use crate::reliability::importance::{CeOptions, IsOptions};
use crate::reliability::mcs::SampleBlock;
use crate::reliability::mcs::{self, McsOptions};
use crate::reliability::methods::{Form, Fosm, FosmScalar, Is, Mcs, ReliabilityMethod, Sofm, Sorm, Subset};
use crate::reliability::subset::SubsetOptions;
use crate::uncertainty::distribution::Distribution;
use crate::uncertainty::fuzzy::FuzzyNumber;

/// A reliability method, named as on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Method {
    /// Monte Carlo simulation.
    Mcs,
    /// First-order propagation of the error vector with the generalized chi-square.
    Fosm,
    /// The SOFM paper's scalar mean-value FOSM (Eqs. 6–7).
    FosmScalar,
    /// First-order reliability method.
    Form,
    /// Second-order fourth-moment method on `Z = e_max² − ε²`.
    Sofm,
    /// The SOFM paper's literal variant (`Z = e_max − ε`, Eqs. 14–17).
    SofmPaper,
    /// The fuzzy paper's failure possibility by α-cuts.
    Fuzzy,
    /// Importance sampling from a mixture on FORM's design points.
    Is,
    /// Importance sampling from the cross-entropy adapted Gaussian.
    IsCe,
    /// Subset simulation (Au & Beck 2001).
    Subset,
    /// Second-order reliability method at FORM's design points.
    Sorm,
}

impl Method {
    /// Every method, in the order of results.
    pub const ALL: [Self; 11] = [
        Self::Mcs,
        Self::Fosm,
        Self::FosmScalar,
        Self::Form,
        Self::Sofm,
        Self::SofmPaper,
        Self::Fuzzy,
        Self::Is,
        Self::IsCe,
        Self::Subset,
        Self::Sorm,
    ];

    /// The name on the command line and in results.
    pub fn name(self) -> &'static str {
        match self {
            Self::Mcs => "mcs",
            Self::Fosm => "fosm",
            Self::FosmScalar => "fosm-scalar",
            Self::Form => "form",
            Self::Sofm => "sofm",
            Self::SofmPaper => "sofm-paper",
            Self::Fuzzy => "fuzzy",
            Self::Is => "is",
            Self::IsCe => "is-ce",
            Self::Subset => "subset",
            Self::Sorm => "sorm",
        }
    }

    /// Whether the method is an approximation whose `pf` a verification checks (FOSM, FORM,
    /// SORM, SOFM); the sampling methods are unbiased and carry their own intervals.
    pub fn is_approximate(self) -> bool {
        matches!(self, Self::Fosm | Self::FosmScalar | Self::Form | Self::Sorm | Self::Sofm | Self::SofmPaper)
    }

    /// The default error model: linear for fuzzy methods (certified maxima), exact otherwise.
    pub fn default_model(self) -> ModelKind {
        if self == Self::Fuzzy { ModelKind::Linear } else { ModelKind::Exact }
    }
}

impl std::str::FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|m| m.name()).collect();
            invalid("method", format!("unknown method `{s}`: choose from {}", names.join(", ")))
        })
    }
}

impl Method {
    /// The methods to run when none are named: fuzzy (and MCS on the fuzzy inputs) when every
    /// uncertain input is fuzzy, else MCS and importance sampling (unbiased, the latter right in
    /// the tail too) before FOSM, FORM and SOFM (fast approximations, each checked in
    /// `kinrel run`).
    pub fn defaults_for(parameters: &[InputParameter]) -> Vec<Self> {
        if !parameters.is_empty() && parameters.iter().all(|p| p.value.nature() == crate::uncertainty::Nature::Fuzzy) {
            vec![Self::Fuzzy, Self::Mcs]
        } else {
            vec![Self::Mcs, Self::Is, Self::Fosm, Self::Form, Self::Sofm]
        }
    }
}

/// Settings of the methods.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Monte Carlo settings.
    pub mcs: McsOptions,
    /// FORM settings.
    pub form: FormOptions,
    /// Fuzzy settings (its `e_max` and `response` are set from the problem).
    pub fuzzy: FuzzyOptions,
    /// The error model; `None` = each method's default ([`Method::default_model`]).
    pub model: Option<ModelKind>,
    /// How probabilistic methods sample fuzzy inputs.
    pub sample_fuzzy_as: SampleFuzzyAs,
    /// The limit, overriding the scenario's (internal units: the length unit, or radians).
    pub e_max: Option<f64>,
    /// A target probability of failure: each method also reports the error `e_at_pf` with
    /// `P(ε > e_at_pf)` = it (MCS, FOSM, FORM, SOFM).
    pub target_pf: Option<f64>,
    /// Importance sampling: budget and target CoV (its seed is the Monte Carlo seed).
    pub is: IsOptions,
    /// The cross-entropy adaptation of `is-ce`.
    pub ce: CeOptions,
    /// The weight of importance sampling's defensive standard normal component (default 0.1).
    pub is_defensive: f64,
    /// Subset simulation (its seed is the Monte Carlo seed).
    pub subset: SubsetOptions,
    /// Check every approximate method's `pf` by an unbiased estimate on a small budget
    /// ([`crate::reliability::methods::check_event`]) and attach the verdict.
    pub verify: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            mcs: McsOptions::default(),
            form: FormOptions::default(),
            fuzzy: FuzzyOptions::new(1.0, ErrorKind::Translation),
            model: None,
            sample_fuzzy_as: SampleFuzzyAs::default(),
            e_max: None,
            target_pf: None,
            is: IsOptions::default(),
            ce: CeOptions::default(),
            is_defensive: 0.1,
            subset: SubsetOptions::default(),
            verify: false,
        }
    }
}

/// The settings a caller overrides on a study's `[methods]`: the options the command line and the
/// Python module share, applied by [`Settings::overridden`] the same way for both.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Overrides {
    /// Monte Carlo samples.
    pub samples: Option<u64>,
    /// The target CoV of Monte Carlo and importance sampling.
    pub target_cov: Option<f64>,
    /// The seed of Monte Carlo, the fuzzy optimizer and FORM's starts alike.
    pub seed: Option<u64>,
    /// The limit, internal units.
    pub e_max: Option<f64>,
    /// The error model.
    pub model: Option<ModelKind>,
    /// How probabilistic methods sample fuzzy inputs.
    pub sample_fuzzy_as: Option<SampleFuzzyAs>,
    /// The target probability of failure of the quantile questions.
    pub target_pf: Option<f64>,
}

impl Settings {
    /// These settings with `o` applied: each override given replaces its setting(s); `e_max`
    /// and `target_pf` are the caller's (absent: none).
    ///
    /// # Errors
    /// A target probability of failure outside (0, 0.5).
    pub fn overridden(&self, o: &Overrides) -> Result<Self> {
        let mut s = self.clone();
        if let Some(n) = o.samples {
            s.mcs.samples = n;
        }
        if let Some(c) = o.target_cov {
            s.mcs.target_cov = Some(c);
            s.is.target_cov = c;
        }
        if let Some(seed) = o.seed {
            s.mcs.seed = seed;
            s.fuzzy.seed = seed;
            s.form.seed = seed;
        }
        s.e_max = o.e_max;
        if let Some(m) = o.model {
            s.model = Some(m);
        }
        if let Some(f) = o.sample_fuzzy_as {
            s.sample_fuzzy_as = f;
        }
        s.target_pf = o.target_pf.map(crate::reliability::result::check_target).transpose()?;
        Ok(s)
    }
}

/// The resolved pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// The end-effector (platform) position.
    pub position: Vector3<f64>,
    /// Serial: the configuration (internal units).
    pub q: Option<Vec<f64>>,
    /// Serial from a position: the inverse-kinematics residual.
    pub ik_residual: Option<f64>,
    /// Parallel: each limb's configuration.
    pub limbs: Option<Vec<Vec<f64>>>,
}

/// Resolves `at` for `scenario`: inverse kinematics (the solution closest to the robot's home,
/// see [`configuration_for`]) or the platform's limb configurations.
pub fn resolve(scenario: &Scenario, at: &Target) -> Result<Pose> {
    let robot = scenario.robot();
    let chain = &robot.chain;
    if let Some(mech) = scenario.closed_chain() {
        let Some(target) = at.platform() else {
            return Err(invalid("q", "a closed-chain study is evaluated at a platform position, not at joint values"));
        };
        let theta = mech.inverse(&target, None)?;
        let position = mech.platform_pose(&theta).translation.vector;
        return Ok(Pose { position, q: Some(theta), ik_residual: None, limbs: None });
    }
    if let Target::Pose { .. } = at {
        return Err(orientation_refused());
    }
    if let Some(par) = scenario.parallel_manipulator() {
        let Target::Position(p) = at else {
            return Err(invalid("q", "a parallel study is evaluated at a platform position, not at joint values"));
        };
        let limbs = par.limb_configurations(p)?;
        return Ok(Pose { position: *p, q: None, ik_residual: None, limbs: Some(limbs) });
    }
    match at {
        Target::Position(p) => {
            // Beyond the reach bound no configuration exists: skip the multi-start search (most of
            // a workspace map's cost lies in nodes out of reach).
            let bounded = chain.joints.iter().all(|j| j.kind == JointKind::Revolute || j.limits.is_some());
            let distance = (p - chain.base.translation.vector).norm();
            if bounded && distance > chain.reach() * (1.0 + 1e-9) {
                return Err(Error::Unreachable {
                    target: format!("position [{}, {}, {}]", p.x, p.y, p.z),
                    message: format!("it lies {distance} from the base, beyond the chain's reach {}", chain.reach()),
                });
            }
            let (q, res) = configuration_for(chain, &robot.home, p)?;
            Ok(Pose { position: chain.pose(&q).translation.vector, q: Some(q), ik_residual: Some(res), limbs: None })
        }
        Target::Configuration(q) => {
            chain.check_q(q)?;
            chain.check_limits(q)?;
            Ok(Pose { position: chain.pose(q).translation.vector, q: Some(q.clone()), ik_residual: None, limbs: None })
        }
        Target::Pose { .. } => Err(orientation_refused()),
    }
}

/// The refusal of a [`Target::Pose`] by a mechanism that is not a closed chain.
pub(crate) fn orientation_refused() -> Error {
    invalid(
        "orientation",
        "a platform orientation is taken by closed-chain mechanisms that command it; give a position \
         (serial robots: inverse kinematics with an orientation is `ik --orientation`, then analyse at its `q`)",
    )
}

/// The resolved pose of every point of a serial robot's `path` (inverse kinematics on one
/// branch, [`path_configurations`]).
///
/// # Errors
/// A parallel manipulator, or a point out of reach (named).
pub fn path_poses(scenario: &Scenario, path: &Path) -> Result<Vec<Pose>> {
    if scenario.parallel_manipulator().is_some() {
        return Err(invalid(
            "path",
            "paths are supported for serial robots; analyse a parallel manipulator's platform positions one by one",
        ));
    }
    Ok(path_thetas(scenario, path)?
        .into_iter()
        .map(|q| Pose { position: position_of(scenario, &q), q: Some(q), ik_residual: None, limbs: None })
        .collect())
}

/// The configuration of every point of `path`: a serial robot's inverse kinematics on one branch
/// ([`path_configurations`]), or a closed chain's continued from the previous point (the first
/// from home), so the whole path stays on one assembly branch.
///
/// # Errors
/// A point out of reach, named with its number and coordinates.
fn path_thetas(scenario: &Scenario, path: &Path) -> Result<Vec<Vec<f64>>> {
    let Some(mech) = scenario.closed_chain() else { return path_configurations(scenario.chain(), path) };
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(path.points.len());
    let rpy = path.orientation.as_ref().map(crate::se3::rpy_angles);
    for (i, p) in path.points.iter().enumerate() {
        let target = crate::mechanism::closed::PlatformTarget { position: *p, rpy };
        let theta = mech.inverse(&target, out.last().map(Vec::as_slice)).map_err(|e| match e {
            Error::Unreachable { message, .. } => Error::Unreachable {
                target: format!("path point {} of {} at [{}, {}, {}]", i + 1, path.points.len(), p.x, p.y, p.z),
                message,
            },
            other => other,
        })?;
        out.push(theta);
    }
    Ok(out)
}

/// The end-effector (platform) position at configuration `q`.
fn position_of(scenario: &Scenario, q: &[f64]) -> Vector3<f64> {
    match scenario.closed_chain() {
        Some(mech) => mech.platform_pose(q).translation.vector,
        None => scenario.chain().pose(q).translation.vector,
    }
}

/// The error model of `scenario` at a resolved pose.
pub fn model_at(scenario: &Scenario, pose: &Pose, kind: ModelKind) -> Result<PointModel> {
    if let Some(par) = scenario.parallel_manipulator() {
        return Ok(PointModel::Parallel(par.model(&pose.position, kind)?));
    }
    if let Some(mech) = scenario.closed_chain() {
        let theta = pose.q.as_ref().ok_or_else(|| invalid("q", "a closed-chain pose needs its configuration"))?;
        let inputs = scenario.inputs();
        return Ok(match kind {
            ModelKind::Linear => PointModel::Linear(crate::propagation::closure::linear_model(mech, inputs, theta)?.0),
            ModelKind::Exact => {
                PointModel::Closure(Box::new(crate::propagation::closure::ClosureExact::new(mech, inputs, theta)?))
            }
        });
    }
    let q = pose.q.as_ref().ok_or_else(|| invalid("q", "a serial pose needs its configuration"))?;
    let (chain, inputs) = (scenario.chain(), scenario.inputs());
    Ok(match kind {
        ModelKind::Linear => PointModel::Linear(LinearModel::new(chain, inputs, q)?),
        ModelKind::Exact => PointModel::Exact(ExactModel::new(chain, inputs, q)?),
    })
}

/// The event of a probabilistic method at a pose: the model, the scenario's parameters and
/// marginals (fitted once per scenario), the limit.
fn event<'a>(
    scenario: &'a Scenario,
    model: &'a PointModel,
    limit: Limit,
    fuzzy_as: SampleFuzzyAs,
) -> Result<Event<'a>> {
    let marginals = scenario.marginals(fuzzy_as)?;
    Event::with_marginals(model, scenario.parameters(), marginals, limit)
}

/// Runs one method on a problem at a pose (models built as needed by the caller).
pub fn run_method(
    method: Method,
    scenario: &Scenario,
    model: &PointModel,
    limit: Limit,
    settings: &Settings,
    ctx: &RunContext,
) -> Result<(MethodResult, Option<Vec<f64>>)> {
    run_method_sharing(method, scenario, model, limit, settings, ctx, &mut None)
}

/// The note on the perturbed mechanisms a closed chain's exact model could not assemble since
/// it was last asked (`what`: "of the samples give", "evaluations found"), if there were any.
fn assembly_failure_note(model: &PointModel, what: &str) -> Option<String> {
    let PointModel::Closure(m) = model else { return None };
    let n = m.take_assembly_failures();
    (n > 0).then(|| {
        format!(
            "{n} {what} a perturbed mechanism that cannot be assembled (its loop closure has no solution near \
             the nominal one); each is counted as a failure (an infinite error): check the inputs' sizes"
        )
    })
}

/// The verification check of one event, once run: the check or why it failed.
type SharedCheck = Option<std::result::Result<crate::reliability::verify::Check, String>>;

/// [`run_method`], with the verification check of this event kept in `shared` and reused: it
/// depends only on the event (pose, model, limit, inputs) and the seed, not on the method.
fn run_method_sharing(
    method: Method,
    scenario: &Scenario,
    model: &PointModel,
    limit: Limit,
    settings: &Settings,
    ctx: &RunContext,
    shared: &mut SharedCheck,
) -> Result<(MethodResult, Option<Vec<f64>>)> {
    let params = scenario.parameters();
    if method == Method::Fuzzy {
        return Ok((run_fuzzy(scenario, model, limit, settings)?, None));
    }
    if params.is_empty() {
        return Err(no_inputs());
    }
    let p = event(scenario, model, limit, settings.sample_fuzzy_as)?;
    let has_fuzzy = params.iter().any(|p| p.value.nature() == crate::uncertainty::Nature::Fuzzy);
    let r = match method {
        Method::Mcs => {
            let mut options = settings.mcs;
            options.keep_samples |= settings.target_pf.is_some();
            let mut r = Mcs { options }.run(&p, ctx)?;
            let values = r.values.take();
            let mut report = MethodResult::from_mcs(&r, r.samples);
            report.notes.extend(assembly_failure_note(model, "of the samples give"));
            report.sample_fuzzy_as = has_fuzzy.then_some(settings.sample_fuzzy_as);
            if let (Some(target), Some(v)) = (settings.target_pf, &values) {
                let q = crate::reliability::result::sample_quantile(v, target)?;
                (report.e_at_pf, report.e_at_pf_ci95) = (Some(q.e), q.ci95);
            }
            return Ok((report, values.filter(|_| settings.mcs.keep_samples)));
        }
        Method::Fosm => {
            let r = Fosm.run(&p, ctx)?;
            let mut report = MethodResult::from(&r);
            report.e_at_pf = settings.target_pf.map(|t| r.e_at_pf(t)).transpose()?;
            report
        }
        Method::FosmScalar => (&FosmScalar.run(&p, ctx)?).into(),
        Method::Form => {
            let form = Form { options: settings.form.clone() };
            let mut report = MethodResult::from(&form.run(&p, ctx)?);
            report.e_at_pf = settings
                .target_pf
                .map(|t| crate::reliability::methods::form_e_at_pf(&p, &form.options, t))
                .transpose()?;
            report
        }
        Method::Sofm | Method::SofmPaper => {
            let r = Sofm { paper: method == Method::SofmPaper }.run(&p, ctx)?;
            let mut report = MethodResult::from(&r);
            report.e_at_pf = settings.target_pf.map(|t| r.e_at_pf(t)).transpose()?;
            report
        }
        Method::Is | Method::IsCe => {
            let is = Is {
                adaptive: method == Method::IsCe,
                options: IsOptions { seed: settings.mcs.seed, ..settings.is },
                ce: settings.ce,
                // The mixture is only as good as its design points: at least 21 starts (on the SOFM
                // arm's arbitrary case 7 find 2 of its 4 points and the estimate is 27 % low).
                form: FormOptions { starts: settings.form.starts.max(21), ..settings.form.clone() },
                defensive: settings.is_defensive,
            };
            (&is.run(&p, ctx)?).into()
        }
        Method::Subset => {
            let s = Subset { options: SubsetOptions { seed: settings.mcs.seed, ..settings.subset } };
            (&s.run(&p, ctx)?).into()
        }
        Method::Sorm => (&Sorm { form: settings.form.clone() }.run(&p, ctx)?).into(),
        Method::Fuzzy => unreachable!("handled above"),
    };
    let mut r = r;
    r.notes.extend(assembly_failure_note(model, "evaluations found"));
    if settings.verify
        && method.is_approximate()
        && let Some(pf) = r.checked_pf()
    {
        if shared.is_none() {
            *shared = Some(match crate::reliability::methods::check_event(&p, settings.mcs.seed, ctx) {
                Ok(check) => Ok(check),
                Err(e @ Error::Cancelled { .. }) => return Err(e),
                Err(e) => Err(e.to_string()),
            });
        }
        r.verification = shared.as_ref().map(|check| match check {
            Ok(check) => crate::reliability::verify::verdict(method.name(), pf, check),
            Err(e) => crate::reliability::verify::failed("is, is-ce and subset", e),
        });
    }
    Ok((r, None))
}

/// The error of a probabilistic method on a scenario without uncertain inputs.
fn no_inputs() -> Error {
    invalid(
        "inputs",
        "the study has no uncertain inputs: give [clearance], [joint_error] or [link_error] values that are not crisp",
    )
}

/// Which inputs are magnitudes (their null-core cut is `[0, (1 − α) r]`): everything but γ.
pub fn magnitudes(params: &[InputParameter]) -> Vec<bool> {
    params.iter().map(InputParameter::is_magnitude).collect()
}

fn run_fuzzy(scenario: &Scenario, model: &PointModel, limit: Limit, settings: &Settings) -> Result<MethodResult> {
    let t0 = std::time::Instant::now();
    let params = scenario.parameters();
    let mut opts = settings.fuzzy.clone();
    opts.e_max = limit.e_max;
    opts.response = limit.error;
    // The error at a membership level: with a target P the level α = P is solved too, and
    // e_right(P) is the error whose failure possibility is P (fuzzy paper Eq. 16 inverted).
    if let Some(p) = settings.target_pf {
        opts.alpha_levels.push(p);
    }
    let r: FuzzyResult = match model {
        PointModel::Linear(m) if scenario.parallel_manipulator().is_none() => {
            crate::reliability::fuzzy::fuzzy_serial_linear(m, scenario.inputs(), &opts)?
        }
        PointModel::Parallel(m) => crate::reliability::fuzzy::fuzzy_parallel(m, params, &opts)?,
        _ => {
            let numbers =
                params.iter().map(|p| FuzzyNumber::from_uncertain(&p.value, &p.name)).collect::<Result<Vec<_>>>()?;
            let f = |x: &[f64]| model.response(limit.error, x);
            crate::reliability::fuzzy::fuzzy_general(&f, &numbers, &magnitudes(params), &opts)?
        }
    };
    let e_at_pf = settings.target_pf.and_then(|p| r.membership.iter().find(|row| row[0] == p).map(|row| row[2]));
    // A DE variant's α_f and e_α0 are heuristic maxima: checked against the certified maximum
    // where the structure allows one (the linear serial model).
    let verification = match model {
        PointModel::Linear(m)
            if settings.verify
                && opts.optimizer != crate::reliability::fuzzy::OptimizerKind::Auto
                && scenario.parallel_manipulator().is_none() =>
        {
            let certified = FuzzyOptions { optimizer: crate::reliability::fuzzy::OptimizerKind::Auto, ..opts.clone() };
            Some(match crate::reliability::fuzzy::fuzzy_serial_linear(m, scenario.inputs(), &certified) {
                Ok(c) => crate::reliability::verify::verdict_maximum(
                    &format!("fuzzy ({})", opts.optimizer),
                    (r.e_alpha0, r.alpha_f),
                    (c.e_alpha0, c.alpha_f, c.upper_bound.unwrap_or(c.e_alpha0)),
                    c.evaluations_total as u64,
                ),
                Err(e) => crate::reliability::verify::failed("certified", &e.to_string()),
            })
        }
        _ => None,
    };
    let mut report = MethodResult::from_fuzzy(r, t0.elapsed().as_secs_f64());
    report.verification = verification;
    report.e_at_pf = e_at_pf;
    if e_at_pf.is_some() {
        report.notes.push(
            "e_at_pf is the error at membership level α = P (e_right(P)): the error whose failure possibility is P"
                .into(),
        );
    }
    Ok(report)
}

/// The results of every method at one pose.
#[derive(Debug, Clone)]
pub struct PoseReliability {
    /// The pose.
    pub pose: Pose,
    /// The response and limit.
    pub response: ErrorKind,
    /// The limit (internal units).
    pub e_max: f64,
    /// One result per method, in the order asked.
    pub results: Vec<MethodResult>,
    /// The MCS responses, when kept.
    pub samples: Option<Vec<f64>>,
}

/// Runs `methods` at `at`: inverse kinematics for a position (the solution nearest the robot's
/// home), the error model each method uses (exact for the probabilistic methods, linear for the
/// fuzzy one, unless `settings.model` says otherwise), then every method in turn.
///
/// # Errors
/// An unreachable or invalid target, a scenario without a limit or uncertain inputs, a method
/// that cannot answer, or a cancelled run.
///
/// # Examples
/// The fuzzy paper's 3R arm at p = [0.2, 0, 0] m: the failure possibility and Monte Carlo.
/// ```
/// use kinrel::prelude::*;
/// # let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/fuzzy-3r.toml");
/// let study = kinrel::study::Study::load(&path)?; // examples/fuzzy-3r.toml
/// let at = Target::Position(nalgebra::Vector3::new(0.2, 0.0, 0.0));
/// let r = analyze(&study.scenario, &at, &[Method::Fuzzy], &study.settings, &RunContext::new())?;
/// let alpha_f = r.results[0].alpha_f.unwrap();
/// assert!((alpha_f - 0.2072).abs() < 1e-3, "{alpha_f}"); // docs/reproduction.md
/// # Ok::<(), kinrel::Error>(())
/// ```
pub fn analyze(
    scenario: &Scenario,
    at: &Target,
    methods: &[Method],
    settings: &Settings,
    ctx: &RunContext,
) -> Result<PoseReliability> {
    let pose = resolve(scenario, at)?;
    analyze_pose(scenario, pose, methods, settings, ctx)
}

/// Runs `methods` at a resolved pose.
pub fn analyze_pose(
    scenario: &Scenario,
    pose: Pose,
    methods: &[Method],
    settings: &Settings,
    ctx: &RunContext,
) -> Result<PoseReliability> {
    let limit = scenario.limit_or(settings.e_max)?;
    let mut models: [Option<PointModel>; 2] = [None, None];
    // One verification check per model (the event the approximate methods share).
    let mut checks: [SharedCheck; 2] = [None, None];
    let mut results = Vec::with_capacity(methods.len());
    let mut samples = None;
    for &m in methods {
        let kind = settings.model.unwrap_or_else(|| m.default_model());
        let slot = usize::from(kind == ModelKind::Exact);
        if models[slot].is_none() {
            models[slot] = Some(model_at(scenario, &pose, kind)?);
        }
        let Some(model) = models[slot].as_ref() else { continue }; // set just above
        let (mut r, s) = run_method_sharing(m, scenario, model, limit, settings, ctx, &mut checks[slot])?;
        r.model = Some(kind);
        if let Some(field) = r.non_finite() {
            // A non-finite result is an error, never a `null` in a report.
            return Err(crate::error::Error::NotApplicable {
                method: r.method.clone(),
                message: format!(
                    "its `{field}` came out non-finite: the pose or its errors overflow (lengths too large \
                     for their unit?) or the method broke down here; check the inputs, or use mcs"
                ),
            });
        }
        if s.is_some() {
            samples = s;
        }
        results.push(r);
    }
    Ok(PoseReliability { pose, response: limit.error, e_max: limit.e_max, results, samples })
}

/// The reliability of a tool path: every method at every point, and the path as a series system.
#[derive(Debug, Clone)]
pub struct PathReliability {
    /// Per point.
    pub points: Vec<PoseReliability>,
    /// The probability that the tool fails anywhere along the path (MCS), when MCS was asked.
    pub series: Option<MethodResult>,
    /// The same by subset simulation, when `subset` was asked: small path probabilities.
    pub series_subset: Option<MethodResult>,
    /// The same by importance sampling on the points' design points, when `is` was asked
    /// (`is-ce` has none: one adapted Gaussian cannot cover the points' separate failure
    /// regions).
    pub series_is: Vec<MethodResult>,
}

/// Runs `methods` at every point of `path`, and the path-wide MCS if `mcs` is among them: one
/// sample draws the link errors once for the whole path and the joint clearances and joint
/// errors at each point (or once, with [`Draw::Once`]); it fails if any point fails. `ctx`
/// hears `(points done, points)` after each point, then the Monte Carlo's samples; it may
/// cancel between points.
pub fn analyze_path(
    scenario: &Scenario,
    path: &Path,
    methods: &[Method],
    settings: &Settings,
    ctx: &RunContext,
) -> Result<PathReliability> {
    if scenario.parallel_manipulator().is_some() {
        return Err(invalid(
            "path",
            "paths are supported for serial robots; analyse a parallel manipulator's platform positions one by one",
        ));
    }
    let mut unique: Vec<Method> = Vec::with_capacity(methods.len());
    for m in methods {
        if !unique.contains(m) {
            unique.push(*m);
        }
    }
    let methods = &unique[..];
    let qs = path_thetas(scenario, path)?;
    // With a fixed sample count, one Monte Carlo pass gives every point's Pf and the path's: each
    // sample draws the link errors once and the joint clearances and errors at each point, and
    // is evaluated at every point (a point's inputs then have exactly their marginal
    // distribution; the points' estimates share the link-error draws).
    // (A target probability of failure asks each point for its own quantile, which needs that
    // point's samples: the points then run their Monte Carlo one by one.)
    let joint_mcs = methods.contains(&Method::Mcs) && settings.mcs.target_cov.is_none() && settings.target_pf.is_none();
    let per_point: Vec<Method> = methods.iter().copied().filter(|m| !(joint_mcs && *m == Method::Mcs)).collect();
    let mut points = Vec::with_capacity(qs.len());
    // Progress a point at a time, `(points done, points)`, and a cancellation check between
    // points: FORM and SOFM at each of up to 10⁵ points ran for minutes without a word.
    let total = qs.len() as u64;
    for (i, q) in qs.iter().enumerate() {
        ctx.check("path")?;
        let pose = Pose { position: position_of(scenario, q), q: Some(q.clone()), ik_residual: None, limbs: None };
        let mut point = analyze_pose(scenario, pose, &per_point, settings, &ctx.without_progress())?;
        // Kept per point is what a path's report prints: not SOFM's density curve (≈ 6 KB, for
        // a pose's figure) nor the Monte Carlo responses of a point (8 bytes a sample, kept
        // for a target Pf's quantile), so that memory grows by ~1–3 KB a point
        // (benches/path_memory.rs).
        point.samples = None;
        for r in &mut point.results {
            r.error_density = None;
        }
        points.push(point);
        ctx.progress(i as u64 + 1, total);
    }
    let series = if joint_mcs {
        let (series, each) = path_mcs_all_points(scenario, &qs, path.clearances, settings, ctx)?;
        let k = methods.iter().position(|m| *m == Method::Mcs).unwrap_or(0);
        for (pt, r) in points.iter_mut().zip(each) {
            pt.results.insert(k.min(pt.results.len()), r);
        }
        Some(series)
    } else if methods.contains(&Method::Mcs) {
        Some(path_mcs(scenario, &qs, path.clearances, settings, ctx)?)
    } else {
        None
    };
    let series_subset = if methods.contains(&Method::Subset) {
        Some(path_subset(scenario, &qs, path.clearances, settings, ctx)?)
    } else {
        None
    };
    // `is-ce` has no series estimate: its single adapted Gaussian settles on one point's failure
    // region and misses the others' without its weights showing it (on the SOFM arm's path,
    // 7.8e-5 against the Monte Carlo's 2.5e-3).
    let mut series_is = Vec::new();
    if methods.contains(&Method::Is) {
        series_is.push(path_is(scenario, &qs, path.clearances, settings, ctx)?);
    }
    Ok(PathReliability { points, series, series_subset, series_is })
}

/// The path's response in standard normal space: the worst point's error, each point with the
/// link errors of `u`'s first block and its own joint clearances and errors where they are drawn
/// per point (the path-wide Monte Carlo's sampling, [`drawn_per_point`]).
struct PathU<'a> {
    models: &'a [PointModel],
    marginals: &'a [Distribution],
    redraw: Vec<usize>,
    response: ErrorKind,
}

impl crate::reliability::importance::ResponseU for PathU<'_> {
    fn dim(&self) -> usize {
        self.marginals.len() + self.redraw.len() * self.models.len().saturating_sub(1)
    }
    fn response(&self, u: &[f64], _: &mut [f64]) -> f64 {
        let d = self.marginals.len();
        let mut x: Vec<f64> = u[..d].iter().zip(self.marginals).map(|(u, m)| m.from_standard_normal(*u)).collect();
        let mut worst = 0.0f64;
        for (i, m) in self.models.iter().enumerate() {
            if i > 0 {
                let block = &u[d + (i - 1) * self.redraw.len()..d + i * self.redraw.len()];
                for (&k, &v) in self.redraw.iter().zip(block) {
                    x[k] = self.marginals[k].from_standard_normal(v);
                }
            }
            let e = m.response(self.response, &x);
            if e.is_nan() {
                return e;
            }
            worst = worst.max(e);
        }
        worst
    }
}

/// The path as a series system by subset simulation (Au & Beck 2001) on the worst point's error.
fn path_subset(
    scenario: &Scenario,
    qs: &[Vec<f64>],
    draw: Draw,
    settings: &Settings,
    ctx: &RunContext,
) -> Result<MethodResult> {
    let t0 = std::time::Instant::now();
    let (limit, kind, models, marginals, redraw) = path_space(scenario, qs, draw, settings)?;
    let g = PathU { models: &models, marginals, redraw, response: limit.error };
    let opts = SubsetOptions { seed: settings.mcs.seed, ..settings.subset };
    let estimate = crate::reliability::subset::subset(&g, limit.e_max, &opts, ctx)?;
    let dim = crate::reliability::importance::ResponseU::dim(&g);
    let r = crate::reliability::result::SubsetResult {
        estimate,
        sampler: opts.sampler.description(),
        seconds: t0.elapsed().as_secs_f64(),
    };
    let mut m = MethodResult::from(&r);
    m.evaluations *= qs.len() as u64;
    Ok(path_series_report(m, kind, qs.len(), dim, draw, "subset simulation"))
}

/// A path's series estimate by a sampling method in the path's standard normal space
/// ([`PathU`]): its model kind, what it computed (`how`, the method in words) and the note on
/// how its evaluations count.
fn path_series_report(
    mut m: MethodResult,
    kind: ModelKind,
    points: usize,
    dim: usize,
    draw: Draw,
    how: &str,
) -> MethodResult {
    m.model = Some(kind);
    m.performance = Some(format!(
        "max over the {points} points of the path ({dim} standard normal inputs); link errors drawn once per path, \
         joint clearances and errors {}; {how}",
        if draw == Draw::PerPoint { "at each point" } else { "once per path" }
    ));
    m.notes.push("evaluations counts one model evaluation per point of every sample".into());
    m
}

/// The path as a series system by importance sampling on the worst point's error
/// ([`PathU`]): the failure set is the union of the points' failure sets, so the density is the
/// mixture on every point's FORM design points (Melchers & Beck 2018, §5.4: a component at each
/// design point of a series system, weights `Φ(−βₖ)`), each point's `u*` placed in the path's
/// standard normal space — its link errors in the shared block, its joint clearances and errors
/// in its own block where they are drawn per point — with unit covariance, and the defensive
/// standard normal component (weight [`Settings::is_defensive`], 0.1 when that is 0) that
/// covers a point where FORM finds no design point. A path where FORM finds none at any point
/// is estimated by subset simulation instead, and the result says so.
fn path_is(
    scenario: &Scenario,
    qs: &[Vec<f64>],
    draw: Draw,
    settings: &Settings,
    ctx: &RunContext,
) -> Result<MethodResult> {
    use crate::reliability::importance::{self, Gaussian, ResponseU};
    let t0 = std::time::Instant::now();
    let (limit, kind, models, marginals, redraw) = path_space(scenario, qs, draw, settings)?;
    let params = scenario.parameters();
    let g = PathU { models: &models, marginals, redraw, response: limit.error };
    let dim = g.dim();
    let d = marginals.len();
    let form = FormOptions { starts: settings.form.starts.max(21), ..settings.form.clone() };
    let mut evaluations = 0u64;
    let mut components = Vec::new();
    let mut missed = 0;
    for (i, m) in models.iter().enumerate() {
        ctx.check("is")?;
        let event = Event::with_marginals(m, params, marginals, limit)?;
        match (Form { options: form.clone() }).run(&event, &ctx.without_progress()) {
            Ok(f) => {
                evaluations += f.evaluations;
                for p in &f.design_points {
                    let mut u = vec![0.0; dim];
                    for k in 0..d {
                        match g.redraw.iter().position(|&r| r == k) {
                            Some(j) if i > 0 => u[d + (i - 1) * g.redraw.len() + j] = p.u[k],
                            _ => u[k] = p.u[k],
                        }
                    }
                    components.push((p.beta, Gaussian::shifted(u)));
                }
            }
            Err(e @ Error::Cancelled { .. }) => return Err(e),
            Err(_) => missed += 1,
        }
    }
    if components.is_empty() {
        let mut m = path_subset(scenario, qs, draw, settings, ctx)?;
        m.notes.insert(
            0,
            format!(
                "is: FORM found no design point at any of the {} points, so there is no mixture to sample from; this \
                 is the path's subset simulation estimate",
                qs.len()
            ),
        );
        return Ok(m);
    }
    let mut notes = Vec::new();
    if missed > 0 {
        notes.push(format!(
            "FORM found no design point at {missed} of the {} points: the mixture has no component there (its \
             defensive standard normal component still samples them)",
            qs.len()
        ));
    }
    let options = IsOptions { seed: settings.mcs.seed, ..settings.is };
    let defensive = if settings.is_defensive > 0.0 { settings.is_defensive } else { 0.1 };
    let density = importance::beta_weighted_mixture(components.clone())?.defensive(defensive)?;
    let estimate = importance::estimate(&g, limit.e_max, &density, &options, ctx)?;
    evaluations += estimate.samples * qs.len() as u64;
    notes.extend(estimate.warning());
    let r = crate::reliability::result::IsResult {
        adaptive: false,
        design_points: components.len(),
        estimate,
        thresholds: Vec::new(),
        evaluations,
        notes,
        wraps: false,
        seconds: t0.elapsed().as_secs_f64(),
    };
    let how = format!("importance sampling from the mixture on the points' {} FORM design points", r.design_points);
    Ok(path_series_report(MethodResult::from(&r), kind, qs.len(), dim, draw, &how))
}

/// The path's standard normal space ([`PathU`]) as [`path_setup`] gives it, and the inputs
/// drawn again at each point.
#[allow(clippy::type_complexity)]
fn path_space<'a>(
    scenario: &'a Scenario,
    qs: &[Vec<f64>],
    draw: Draw,
    settings: &Settings,
) -> Result<(Limit, ModelKind, Vec<PointModel>, &'a [Distribution], Vec<usize>)> {
    let (limit, kind, models, marginals) = path_setup(scenario, qs, settings)?;
    let params = scenario.parameters();
    let redraw = (0..params.len()).filter(|&k| drawn_per_point(&params[k], draw)).collect();
    Ok((limit, kind, models, marginals, redraw))
}

/// What both path Monte Carlos start from: the limit, the error models at every configuration
/// (and their kind), and the marginals (the event at the first point checks them).
fn path_setup<'a>(
    scenario: &'a Scenario,
    qs: &[Vec<f64>],
    settings: &Settings,
) -> Result<(Limit, ModelKind, Vec<PointModel>, &'a [Distribution])> {
    let limit = scenario.limit_or(settings.e_max)?;
    if scenario.parameters().is_empty() {
        return Err(no_inputs());
    }
    let (kind, models) = path_models(scenario, qs, settings)?;
    let marginals = scenario.marginals(settings.sample_fuzzy_as)?;
    if let Some(first) = models.first() {
        Event::with_marginals(first, scenario.parameters(), marginals, limit)?;
    }
    Ok((limit, kind, models, marginals))
}

/// The error model at every configuration of a path, and its kind.
fn path_models(scenario: &Scenario, qs: &[Vec<f64>], settings: &Settings) -> Result<(ModelKind, Vec<PointModel>)> {
    let kind = settings.model.unwrap_or(ModelKind::Exact);
    let models = qs
        .iter()
        .map(|q| {
            let pose = Pose { position: Vector3::zeros(), q: Some(q.clone()), ik_residual: None, limbs: None };
            model_at(scenario, &pose, kind)
        })
        .collect::<Result<_>>()?;
    Ok((kind, models))
}

/// Whether a path-wide Monte Carlo draws input `par` again at each point: joint clearances and
/// joint errors with `Draw::PerPoint`; link errors are drawn once per path.
pub(crate) fn drawn_per_point(par: &InputParameter, draw: Draw) -> bool {
    draw == Draw::PerPoint && !matches!(par.role, Role::LinkError { .. })
}

/// The series-system result of a path-wide Monte Carlo over `points` points.
fn series_result(
    r: &mcs::McsResult,
    points: usize,
    draw: Draw,
    kind: ModelKind,
    t0: std::time::Instant,
) -> MethodResult {
    MethodResult {
        model: Some(kind),
        performance: Some(format!(
            "max over the {points} points of the path; link errors drawn once per path, joint clearances and errors {}",
            if draw == Draw::PerPoint { "at each point" } else { "once per path" }
        )),
        seconds: t0.elapsed().as_secs_f64(),
        ..MethodResult::from_mcs(r, r.samples * points as u64)
    }
}

/// Scratch of one chunk of the path-wide Monte Carlo.
struct PathBlock {
    samples: SampleBlock,
    e: Vec<f64>,
}

/// The path-wide Monte Carlo evaluated at every point: the series-system result and one MCS
/// result per point (same samples, exactly `samples` of them at every point).
fn path_mcs_all_points(
    scenario: &Scenario,
    qs: &[Vec<f64>],
    draw: Draw,
    settings: &Settings,
    ctx: &RunContext,
) -> Result<(MethodResult, Vec<MethodResult>)> {
    use std::sync::atomic::{AtomicU64, Ordering};
    let t0 = std::time::Instant::now();
    let (limit, kind, models, marginals) = path_setup(scenario, qs, settings)?;
    let (response, e_max) = (limit.error, limit.e_max);
    let params = scenario.parameters();
    let redraw: Vec<bool> = params.iter().map(|par| drawn_per_point(par, draw)).collect();
    let counts: Vec<AtomicU64> = (0..qs.len()).map(|_| AtomicU64::new(0)).collect();
    let init = || PathBlock { samples: SampleBlock::new(params.len()), e: vec![0.0; mcs::CHUNK] };
    let block = |rng: &mut crate::random::Stream, st: &mut PathBlock, out: &mut [f64]| {
        let n = out.len();
        out.fill(0.0);
        for (i, m) in models.iter().enumerate() {
            st.samples.draw(rng, marginals, n, |k| i == 0 || redraw[k]);
            st.samples.responses(m, response, &mut st.e[..n]);
            let mut nf = 0;
            for (o, &e) in out.iter_mut().zip(&st.e[..n]) {
                if e > e_max {
                    nf += 1;
                }
                // The worst point decides the path; a NaN anywhere makes the sample NaN.
                *o = if e.is_nan() || o.is_nan() { f64::NAN } else { o.max(e) };
            }
            counts[i].fetch_add(nf, Ordering::Relaxed);
        }
    };
    let mut opts = settings.mcs;
    opts.keep_samples = false;
    let r = mcs::run_blocks(&opts, e_max, init, block, ctx)?;
    let seconds = t0.elapsed().as_secs_f64();
    let each = counts
        .iter()
        .map(|a| {
            let pt = mcs::McsResult::from_counts(a.load(Ordering::Relaxed), r.samples);
            let mut m = MethodResult::from_mcs(&pt, r.samples);
            m.seconds = seconds / qs.len() as f64;
            m.model = Some(kind);
            m.notes.push(
                "from the path-wide Monte Carlo: the same samples at every point, link errors shared along the path; \
                 seconds is the pass's time divided by the number of points"
                    .into(),
            );
            m
        })
        .collect();
    let series = series_result(&r, qs.len(), draw, kind, t0);
    Ok((series, each))
}

fn path_mcs(
    scenario: &Scenario,
    qs: &[Vec<f64>],
    draw: Draw,
    settings: &Settings,
    ctx: &RunContext,
) -> Result<MethodResult> {
    let t0 = std::time::Instant::now();
    let (limit, kind, models, marginals) = path_setup(scenario, qs, settings)?;
    let (response, e_max) = (limit.error, limit.e_max);
    let params = scenario.parameters();
    let redraw: Vec<usize> = (0..params.len()).filter(|&k| drawn_per_point(&params[k], draw)).collect();
    let d = params.len();
    let sample = |rng: &mut crate::random::Stream, x: &mut Vec<f64>| {
        for (xi, m) in x.iter_mut().zip(marginals) {
            *xi = m.sample(rng);
        }
        let mut worst = 0.0f64;
        for (i, m) in models.iter().enumerate() {
            if i > 0 {
                for &k in &redraw {
                    x[k] = marginals[k].sample(rng);
                }
            }
            let e = m.response(response, x);
            worst = worst.max(e);
            if e > e_max || e.is_nan() {
                return e;
            }
        }
        worst
    };
    let r = mcs::run(&settings.mcs, e_max, || vec![0.0; d], sample, ctx)?;
    let mut result = series_result(&r, qs.len(), draw, kind, t0);
    result
        .notes
        .push("evaluations is the upper bound samples × points: a sample stops at its first failing point".into());
    Ok(result)
}

/// `n` end-effector positions drawn with the study's input distributions at a pose (exact
/// model): the cloud of the SOFM paper's Figs. 7–9. Deterministic for a seed.
pub fn sample_positions(
    scenario: &Scenario,
    pose: &Pose,
    n: usize,
    seed: u64,
    fuzzy_as: SampleFuzzyAs,
) -> Result<Vec<[f64; 3]>> {
    let model = model_at(scenario, pose, ModelKind::Exact)?;
    let params = scenario.parameters();
    if params.is_empty() {
        return Err(no_inputs());
    }
    let p = event(scenario, &model, Limit::translation(1.0)?, fuzzy_as)?;
    let mut rng = mcs::chunk_rng(seed, 0);
    let mut x = vec![0.0; params.len()];
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        for (xi, m) in x.iter_mut().zip(p.marginals.iter()) {
            *xi = m.sample(&mut rng);
        }
        let d = crate::propagation::PoseErrorModel::pose_error(&model, &x);
        out.push([pose.position.x + d[3], pose.position.y + d[4], pose.position.z + d[5]]);
    }
    Ok(out)
}
