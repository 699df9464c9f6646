//! The designer's inverse questions at the analysis level: the tolerance scale a pose, a set of
//! poses or a path allows ([`scale()`]).
//!
//! A tolerance scale is the largest common factor `s` on a group of inputs
//! ([`crate::propagation::scaled`]) such that the pose stays reliable: `Pf(s) ≤ P` by a
//! probabilistic method, `α_f(s) ≤ A` or the certified worst case `e_α0(s) ≤ e_max` by the fuzzy
//! method. Every answer is checked by an independent Monte Carlo run at `s` with another seed.

use super::path::Path;
use super::reliability::{Method, Pose, Settings, model_at};
use super::scenario::Scenario;
use crate::error::{Error, Result, input};
use crate::par::prelude::*;
use crate::propagation::scaled::{ScaleGroup, ScaledModel, Scaling};
use crate::propagation::{ModelKind, PointModel, PoseErrorModel};
use crate::reliability::context::RunContext;
use crate::reliability::event::{Event, Limit};
use crate::reliability::mcs::{self, McsOptions};
use crate::reliability::methods::{Form, Fosm, FosmScalar, ReliabilityMethod, Sofm, Sorm};
use crate::reliability::scale::{self, PoseSampler, ScaleSampler, SeriesSampler};
use crate::uncertainty::Uncertain;

/// What the scaled inputs must keep.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Criterion {
    /// A probability of failure `Pf ≤ P` (probabilistic methods).
    TargetPf(f64),
    /// A failure possibility `α_f ≤ A` (the fuzzy method).
    TargetAlpha(f64),
    /// The certified worst case over the supports, `e_α0 ≤ e_max` (the fuzzy method).
    WorstCase,
}

/// A tolerance-scale question.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleRequest {
    /// The inputs scaled together.
    pub group: ScaleGroup,
    /// The method that decides (MCS, FOSM, FOSM-scalar, FORM, SOFM or fuzzy).
    pub method: Method,
    /// What must hold at the answer.
    pub criterion: Criterion,
    /// Samples of the verifying Monte Carlo (default: the settings' sample count).
    pub verify_samples: Option<u64>,
}

/// One input at the answer, in file units.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ScaledInput {
    /// As `kinrel error` names it.
    pub name: String,
    /// Whether the scale acts on it.
    pub scaled: bool,
    /// The value at the answer, as a study file writes it.
    pub value: Uncertain,
    /// Its tolerance at the answer: σ, or the half-width of a bounded value.
    pub tolerance: f64,
    /// Its tolerance as given.
    pub tolerance_given: f64,
}

/// The independent Monte Carlo check of an answer.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Verification {
    /// Its seed (the settings' seed + 1).
    pub seed: u64,
    /// Its samples.
    pub samples: u64,
    /// Pf at the answer.
    pub pf: f64,
    /// Its 95 % Wilson interval.
    pub pf_ci95: [f64; 2],
    /// Whether the check agrees with the target: `|pf − P| ≤ 1.96 √(P(1 − P)(1/N + 1/N_d))`,
    /// `N` its samples and `N_d` the deciding Monte Carlo's (infinite for the other methods: their
    /// answer carries no sampling error). `None` for the fuzzy criteria: a possibility is not a
    /// probability.
    pub agrees: Option<bool>,
}

/// The scale at one pose (or the path's series system).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PointScale {
    /// The position (length unit).
    pub position: [f64; 3],
    /// The factor.
    pub s: f64,
    /// Its 95 % interval (MCS).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub s_ci95: Option<[f64; 2]>,
    /// The deciding method's value at `s`: Pf (probabilistic), α_f or `e_α0` (fuzzy).
    pub value_at_s: f64,
    /// Model evaluations (MCS) or method runs (the others).
    pub evaluations: u64,
}

/// The answer to a [`ScaleRequest`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ScaleReport {
    /// The group's name.
    pub group: String,
    /// The deciding method.
    pub method: Method,
    /// The criterion.
    pub criterion: Criterion,
    /// The error model.
    pub model: ModelKind,
    /// The limit (file units).
    pub e_max: f64,
    /// Where: `pose`, `poses` (the worst of several), `region` (a map's worst node), `path`
    /// (every point) or `path-series` (the whole path as a series system).
    pub over: String,
    /// The factor: the smallest over the points.
    pub s: f64,
    /// Its 95 % interval (MCS at a single pose or the series system).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub s_ci95: Option<[f64; 2]>,
    /// The point that limits `s` (0-based).
    pub limiting: usize,
    /// Every point's answer.
    pub points: Vec<PointScale>,
    /// The inputs at `s`.
    pub inputs: Vec<ScaledInput>,
    /// The independent Monte Carlo at `s` (at the limiting point, or over the path).
    pub verification: Verification,
    /// Remarks on the answer.
    pub notes: Vec<String>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Where a scale is asked.
#[derive(Debug, Clone, Copy)]
pub enum Over<'a> {
    /// At resolved poses; the answer is the smallest over them.
    Poses(&'a [Pose]),
    /// At every reachable node of a workspace grid (the smallest: the region's worst node;
    /// unreachable nodes are left out, as a map leaves them out).
    Region(&'a super::workspace::Grid),
    /// At every point of a path (the smallest), or `series`: the probability that the tool fails
    /// anywhere on the path (MCS only).
    Path {
        /// The path.
        path: &'a Path,
        /// The whole path as a series system.
        series: bool,
    },
}

/// The tolerance scale of `request` over `over` (module docs).
///
/// # Errors
/// A group with no scalable input, a criterion that does not fit the method, a scale that does
/// not exist (the other inputs fail alone, or the group cannot make the pose fail), a method that
/// fails at some scale, or a cancelled run.
pub fn scale(
    scenario: &Scenario,
    over: Over,
    request: &ScaleRequest,
    settings: &Settings,
    ctx: &RunContext,
) -> Result<ScaleReport> {
    let t0 = std::time::Instant::now();
    check_request(request)?;
    let limit = scenario.limit_or(settings.e_max)?;
    let params = scenario.parameters();
    if params.is_empty() {
        return Err(input("inputs", "the study has no uncertain inputs to scale"));
    }
    let scaling = Scaling::select(params, &request.group)?;
    let kind = settings.model.unwrap_or(request.method.default_model());
    let mut notes = Vec::new();
    let (points, over_name, verification) = match over {
        Over::Poses(poses) => {
            if poses.is_empty() {
                return Err(input("poses", "give at least one pose"));
            }
            let models = poses.iter().map(|p| model_at(scenario, p, kind)).collect::<Result<Vec<_>>>()?;
            let (points, v) =
                each_point(scenario, poses, &models, &scaling, limit, request, settings, ctx, &mut notes)?;
            (points, if poses.len() == 1 { "pose" } else { "poses" }, v)
        }
        Over::Region(grid) => {
            let mut poses = Vec::new();
            for k in 0..grid.len() {
                match super::reliability::resolve(scenario, &super::scenario::Target::Position(grid.position(k))) {
                    Ok(p) => poses.push(p),
                    Err(Error::Unreachable { .. }) => {}
                    Err(e) => return Err(e),
                }
            }
            if poses.is_empty() {
                return Err(input("map", format!("none of the region's {} nodes is reachable", grid.len())));
            }
            let models = poses.iter().map(|p| model_at(scenario, p, kind)).collect::<Result<Vec<_>>>()?;
            let (points, v) =
                each_point(scenario, &poses, &models, &scaling, limit, request, settings, ctx, &mut notes)?;
            notes.push(format!("{} of the region's {} nodes are reachable", poses.len(), grid.len()));
            (points, "region", v)
        }
        Over::Path { path, series } => {
            let poses = super::reliability::path_poses(scenario, path)?;
            let models = poses.iter().map(|p| model_at(scenario, p, kind)).collect::<Result<Vec<_>>>()?;
            if series {
                if request.method != Method::Mcs {
                    return Err(input(
                        "method",
                        "the whole path as a series system is solved by Monte Carlo only: use --method mcs, or drop \
                         --series for every point's own scale",
                    ));
                }
                let marginals = scenario.marginals(settings.sample_fuzzy_as)?;
                let redraw: Vec<bool> =
                    params.iter().map(|p| super::reliability::drawn_per_point(p, path.clearances)).collect();
                let refs: Vec<&dyn PoseErrorModel> = models.iter().map(|m| m as &dyn PoseErrorModel).collect();
                let sampler = SeriesSampler::new(refs, marginals, redraw, &scaling, limit.error)?;
                let target = target_pf(request)?;
                // The first guess: the smallest point's FOSM scale (the series system's is smaller).
                let fosm = ScaleRequest { method: Method::Fosm, ..request.clone() };
                let guess = poses
                    .iter()
                    .zip(&models)
                    .filter_map(|(pose, model)| {
                        scale_at(scenario, pose, model, &scaling, limit, &fosm, settings, ctx, &mut Vec::new()).ok()
                    })
                    .map(|p| p.s)
                    .fold(f64::INFINITY, f64::min);
                let r = scale::mcs_scale(&sampler, limit.e_max, target, &settings.mcs, guess, ctx)?;
                mcs_notes(&r, &mut notes);
                let v = verify(&sampler, r.s, limit.e_max, Some(target), request, settings, ctx)?;
                let point = PointScale {
                    position: [f64::NAN; 3],
                    s: r.s,
                    s_ci95: r.s_ci95,
                    value_at_s: mcs_pf_at(&r, target),
                    evaluations: r.evaluations,
                };
                notes.push(format!(
                    "the path as a series system: a sample fails where its largest error over the {} points exceeds \
                     e_max; link errors drawn once per path, joint clearances and errors {}",
                    poses.len(),
                    if path.clearances == super::path::Draw::PerPoint { "at each point" } else { "once per path" }
                ));
                (vec![point], "path-series", v)
            } else {
                let (points, v) =
                    each_point(scenario, &poses, &models, &scaling, limit, request, settings, ctx, &mut notes)?;
                (points, "path", v)
            }
        }
    };
    let k = limiting(&points);
    let s = points[k].s;
    let units = scenario.chain().units;
    let inputs = params
        .iter()
        .enumerate()
        .map(|(i, par)| {
            let f = units.to_file(par.dimension, 1.0);
            let at = scaling.scaled_value(i, par, s);
            ScaledInput {
                name: par.name.clone(),
                scaled: scaling.is_scaled(i),
                value: at.scaled(f),
                tolerance: at.scale() * f,
                tolerance_given: par.value.scale() * f,
            }
        })
        .collect();
    notes.dedup();
    Ok(ScaleReport {
        group: request.group.name(),
        method: request.method,
        criterion: request.criterion,
        model: kind,
        e_max: units.to_file(limit.error.dimension(), limit.e_max),
        over: over_name.into(),
        s,
        s_ci95: if points.len() == 1 { points[0].s_ci95 } else { None },
        limiting: k,
        points,
        inputs,
        verification,
        notes,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The criterion fits the method.
fn check_request(r: &ScaleRequest) -> Result<()> {
    match (r.method, r.criterion) {
        (Method::Fuzzy, Criterion::TargetPf(_)) => Err(input(
            "target_pf",
            "the fuzzy method gives a failure possibility, not a probability: ask --target-alpha A or --worst-case, or \
             choose a probabilistic method",
        )),
        (Method::Fuzzy, Criterion::TargetAlpha(a)) if !(a > 0.0 && a < 1.0) => {
            Err(input("target_alpha", format!("{a} must be a possibility in (0, 1)")))
        }
        (Method::Fuzzy, _) => Ok(()),
        (m @ (Method::Is | Method::IsCe | Method::Subset), _) => Err(input(
            "method",
            format!(
                "the tolerance scale is solved with mcs (common random numbers, exact for its sample set) or a \
                 deterministic method (fosm, fosm-scalar, form, sorm, sofm); {} draws new samples at every scale, so \
                 its root would be noise: use mcs with --target-cov or sorm",
                m.name()
            ),
        )),
        (_, Criterion::TargetPf(p)) => crate::reliability::result::check_target(p).map(|_| ()),
        (m, _) => Err(input(
            "target_alpha",
            format!(
                "--target-alpha and --worst-case are fuzzy criteria; {} decides by a probability: give --target-pf P",
                m.name()
            ),
        )),
    }
}

fn target_pf(r: &ScaleRequest) -> Result<f64> {
    match r.criterion {
        Criterion::TargetPf(p) => Ok(p),
        _ => Err(input("target_pf", "give the target probability of failure: --target-pf P")),
    }
}

/// The point with the smallest scale (the first of equals).
fn limiting(points: &[PointScale]) -> usize {
    points.iter().enumerate().fold(0, |b, (i, p)| if p.s < points[b].s { i } else { b })
}

/// Pf of the sample set at the MCS answer: at most `⌊N P⌋` failures.
fn mcs_pf_at(r: &scale::McsScale, target: f64) -> f64 {
    ((r.samples as f64 * target).floor()) / r.samples as f64
}

fn mcs_notes(r: &scale::McsScale, notes: &mut Vec<String>) {
    if r.s_ci95.is_none() {
        notes.push(
            "too few samples beyond the target for a 95 % interval of s: raise --samples (N·P should be 10 or more)"
                .into(),
        );
    }
    if r.non_monotone > 0 {
        notes.push(format!(
            "{} samples fail at the bracket's lower scale and not at its upper (their error is not increasing in s there); \
             they count as failing, which errs towards a smaller s",
            r.non_monotone
        ));
    }
}

/// Every pose's own scale, and the independent check at the limiting one.
#[allow(clippy::too_many_arguments)]
fn each_point(
    scenario: &Scenario,
    poses: &[Pose],
    models: &[PointModel],
    scaling: &Scaling,
    limit: Limit,
    request: &ScaleRequest,
    settings: &Settings,
    ctx: &RunContext,
    notes: &mut Vec<String>,
) -> Result<(Vec<PointScale>, Verification)> {
    // Every pose alone, in parallel (each from its own streams: the same bits whatever the
    // threads), the notes gathered in pose order.
    let each: Vec<Result<(PointScale, Vec<String>)>> = (0..poses.len())
        .into_par_iter()
        .map(|i| {
            let mut own = Vec::new();
            scale_at(scenario, &poses[i], &models[i], scaling, limit, request, settings, ctx, &mut own)
                .map(|p| (p, own))
        })
        .collect();
    let mut points = Vec::with_capacity(poses.len());
    for r in each {
        let (p, own) = r?;
        points.push(p);
        for n in own {
            if !notes.contains(&n) {
                notes.push(n);
            }
        }
    }
    let k = limiting(&points);
    let v = verify_pose(scenario, &models[k], scaling, limit, points[k].s, request, settings, ctx)?;
    Ok((points, v))
}

/// The scale at one pose by the request's method.
#[allow(clippy::too_many_arguments)]
fn scale_at(
    scenario: &Scenario,
    pose: &Pose,
    model: &PointModel,
    scaling: &Scaling,
    limit: Limit,
    request: &ScaleRequest,
    settings: &Settings,
    ctx: &RunContext,
    notes: &mut Vec<String>,
) -> Result<PointScale> {
    ctx.check("scale")?;
    let position = [pose.position.x, pose.position.y, pose.position.z];
    let params = scenario.parameters();
    if request.method == Method::Fuzzy {
        return fuzzy_scale(scenario, model, scaling, limit, request, settings, position);
    }
    let marginals = scenario.marginals(settings.sample_fuzzy_as)?;
    let target = target_pf(request)?;
    // Pf(s) by a deterministic method on the scaled model with the given marginals.
    let pf_by = |method: Method, s: f64| -> Result<f64> {
        let scaled = ScaledModel::new(model, scaling, s)?;
        let e = Event::with_marginals(&scaled, params, marginals, limit)?;
        Ok(match method {
            Method::Fosm => Fosm.run(&e, ctx)?.pf,
            Method::FosmScalar => FosmScalar.run(&e, ctx)?.pf,
            Method::Form => Form { options: settings.form.clone() }.run(&e, ctx)?.pf_series,
            Method::Sofm | Method::SofmPaper => Sofm { paper: method == Method::SofmPaper }.run(&e, ctx)?.pf,
            Method::Sorm => Sorm { form: settings.form.clone() }.run(&e, ctx)?.pf,
            Method::Mcs | Method::Fuzzy | Method::Is | Method::IsCe | Method::Subset => {
                unreachable!("solved apart or refused by check_request")
            }
        })
    };
    if request.method == Method::Mcs {
        // The first guess from FOSM (cheap, and right where the error is near Gaussian).
        let guess = scale::solve_increasing(|s| pf_by(Method::Fosm, s), target, 1.0).map_or(1.0, |r| r.s);
        let event = Event::with_marginals(model, params, marginals, limit)?;
        let sampler = PoseSampler::new(&event, scaling)?;
        let r = scale::mcs_scale(&sampler, limit.e_max, target, &settings.mcs, guess, ctx)?;
        mcs_notes(&r, notes);
        return Ok(PointScale {
            position,
            s: r.s,
            s_ci95: r.s_ci95,
            value_at_s: mcs_pf_at(&r, target),
            evaluations: r.evaluations,
        });
    }
    if request.method == Method::Form {
        notes.push("FORM decides by its series-system estimate over the design points it finds (pf_series)".into());
    }
    let r = scale::solve_increasing(|s| pf_by(request.method, s), target, 1.0)?;
    Ok(PointScale { position, s: r.s, s_ci95: None, value_at_s: r.pf, evaluations: r.runs as u64 })
}

/// The fuzzy method's scale: the scaled fuzzy inputs' `α_f ≤ A` or `e_α0 ≤ e_max`.
fn fuzzy_scale(
    scenario: &Scenario,
    model: &PointModel,
    scaling: &Scaling,
    limit: Limit,
    request: &ScaleRequest,
    settings: &Settings,
    position: [f64; 3],
) -> Result<PointScale> {
    let (m, opts) = fuzzy_setup(scenario, model, limit, settings)?;
    let base = scenario.inputs();
    let run = |s: f64| -> Result<crate::reliability::fuzzy::FuzzyResult> {
        let mut inputs = base.clone();
        for (k, par) in inputs.parameters.iter_mut().enumerate() {
            par.value = scaling.scaled_value(k, par, s);
        }
        crate::reliability::fuzzy::fuzzy_serial_linear(m, &inputs, &opts)
    };
    let (r, value) = match request.criterion {
        Criterion::TargetAlpha(a) => {
            let r = scale::solve_increasing(|s| run(s).map(|f| f.alpha_f), a, 1.0)?;
            (r, r.pf)
        }
        Criterion::WorstCase => {
            // e_α0(s) / (2 e_max) = 1/2 at the answer: the same increasing root.
            let r = scale::solve_increasing(|s| run(s).map(|f| f.e_alpha0 / (2.0 * limit.e_max)), 0.5, 1.0)?;
            (r, 2.0 * r.pf * limit.e_max)
        }
        Criterion::TargetPf(_) => unreachable!("checked"),
    };
    Ok(PointScale { position, s: r.s, s_ci95: None, value_at_s: value, evaluations: r.runs as u64 })
}

/// The verifying Monte Carlo at one pose: the exact model (whatever decided), seed + 1.
#[allow(clippy::too_many_arguments)]
fn verify_pose(
    scenario: &Scenario,
    model: &PointModel,
    scaling: &Scaling,
    limit: Limit,
    s: f64,
    request: &ScaleRequest,
    settings: &Settings,
    ctx: &RunContext,
) -> Result<Verification> {
    let marginals = scenario.marginals(settings.sample_fuzzy_as)?;
    let event = Event::with_marginals(model, scenario.parameters(), marginals, limit)?;
    let sampler = PoseSampler::new(&event, scaling)?;
    let target = match request.criterion {
        Criterion::TargetPf(p) => Some(p),
        _ => None,
    };
    verify(&sampler, s, limit.e_max, target, request, settings, ctx)
}

/// Monte Carlo of `sampler` at scale `s` with the seed after the settings' one.
fn verify<S: ScaleSampler>(
    sampler: &S,
    s: f64,
    e_max: f64,
    target: Option<f64>,
    request: &ScaleRequest,
    settings: &Settings,
    ctx: &RunContext,
) -> Result<Verification> {
    let seed = settings.mcs.seed.wrapping_add(1);
    let samples = request.verify_samples.unwrap_or(settings.mcs.samples);
    let opts = McsOptions { samples, seed, target_cov: None, keep_samples: false };
    let w = sampler.width();
    let init = || (vec![0.0; w * mcs::CHUNK], sampler.scratch());
    let block = |rng: &mut crate::random::Stream, st: &mut (Vec<f64>, S::Scratch), out: &mut [f64]| {
        sampler.draw(rng, &mut st.0, out.len());
        sampler.responses(&st.0, s, &mut st.1, out);
    };
    let r = mcs::run_blocks(&opts, e_max, init, block, ctx).map_err(|e| match e {
        Error::NotApplicable { message, .. } => {
            input("scale", format!("the verifying Monte Carlo at s = {s}: {message}"))
        }
        e => e,
    })?;
    let decided = if request.method == Method::Mcs { settings.mcs.samples as f64 } else { f64::INFINITY };
    let agrees = target.map(|p| {
        let sd = (p * (1.0 - p) * (1.0 / r.samples as f64 + 1.0 / decided)).sqrt();
        (r.pf - p).abs() <= mcs::Z975 * sd
    });
    Ok(Verification { seed, samples: r.samples, pf: r.pf, pf_ci95: r.pf_ci95, agrees })
}

/// How the inputs are grouped for an allocation: one factor per group.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Grouping {
    /// A joint's clearance magnitudes and joint error together (`joint 2`); each link deviation
    /// alone.
    #[default]
    Joint,
    /// Every input alone.
    Input,
}

/// A tolerance-allocation question: factors `t_k` on the given tolerances of each group that
/// minimise `Σ k·w_k / t_k^p` with the criterion at every pose (docs/theory.md, "Tolerance
/// allocation").
#[derive(Debug, Clone, PartialEq)]
pub struct AllocationRequest {
    /// The grouping.
    pub grouping: Grouping,
    /// The cost coefficient `k`.
    pub k: f64,
    /// The exponent `p`.
    pub exponent: f64,
    /// Weights by group name (`joint 2`, `link a2`); 1 for the others.
    pub weights: Vec<(String, f64)>,
    /// Bounds on every factor.
    pub bounds: [f64; 2],
    /// What must hold at every pose: `Pf ≤ P` (inverse FORM, calibrated by Monte Carlo), or on
    /// the linear model of a serial robot `α_f ≤ A` or the certified worst case `e_α0 ≤ e_max`.
    pub criterion: Criterion,
}

/// One group of an allocation.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct AllocatedGroup {
    /// `joint 2`, or an input's name.
    pub name: String,
    /// Its inputs.
    pub inputs: Vec<String>,
    /// Its weight `w_k`.
    pub weight: f64,
    /// The factor on its given tolerances.
    pub t: f64,
    /// Its part of the cost, `k w_k t^(−p)`.
    pub cost: f64,
}

/// A Monte Carlo check at one pose.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PoseCheck {
    /// The position (length unit).
    pub position: [f64; 3],
    /// Pf.
    pub pf: f64,
    /// Its 95 % interval.
    pub pf_ci95: [f64; 2],
}

/// The answer to an [`AllocationRequest`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct AllocationReport {
    /// The grouping.
    pub grouping: Grouping,
    /// The criterion.
    pub criterion: Criterion,
    /// The error model.
    pub model: ModelKind,
    /// The limit (file units).
    pub e_max: f64,
    /// The cost model: `k`, `exponent`.
    pub cost_model: [f64; 2],
    /// The bounds on the factors.
    pub bounds: [f64; 2],
    /// The groups at the optimum.
    pub groups: Vec<AllocatedGroup>,
    /// The optimum's cost.
    pub cost: f64,
    /// The uniform-scale design (every tolerance by one factor: the Monte Carlo scale of `all`
    /// for the same target, or the fuzzy scale for a fuzzy criterion): its factor and cost.
    pub uniform: UniformDesign,
    /// The inputs at the optimum.
    pub inputs: Vec<ScaledInput>,
    /// The probability FORM was held to (`Φ(−β)`): the target, lowered in calibration rounds
    /// until the Monte Carlo check (seed + 1) meets the target (probabilistic criterion only).
    pub form_target: Option<f64>,
    /// Calibration rounds.
    pub rounds: usize,
    /// SORA cycles of the last round (inverse FORM at the optimum, new most probable points).
    pub sora_cycles: usize,
    /// The largest relative KKT stationarity residual at the optimum (groups off their bounds).
    pub kkt_residual: f64,
    /// The multipliers of the poses' constraints.
    pub multipliers: Vec<f64>,
    /// The independent Monte Carlo check at the optimum (seed + 2), per pose.
    pub verification: Vec<PoseCheck>,
    /// Verification seed and samples.
    pub verification_seed: u64,
    /// Samples of each check.
    pub verification_samples: u64,
    /// Remarks.
    pub notes: Vec<String>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// The uniform-scale design beside an allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct UniformDesign {
    /// The common factor.
    pub s: f64,
    /// Its cost.
    pub cost: f64,
    /// The largest Pf over the poses by the independent check.
    pub pf: f64,
}

/// The groups of `params` under `grouping`: names and, per input, its group (`None` for γ). A
/// joint's group is named as the sensitivity's per-joint groups name it (`joint 2`, `limb 1
/// joint 2`).
fn groups_of(
    params: &[crate::propagation::inputs::InputParameter],
    grouping: Grouping,
) -> (Vec<String>, Vec<Option<usize>>) {
    let mut names: Vec<String> = Vec::new();
    let mut of = Vec::with_capacity(params.len());
    for p in params {
        if p.scale_centre().is_none() {
            of.push(None);
            continue;
        }
        let key = match grouping {
            Grouping::Joint => {
                crate::reliability::sensitivity::groups::joint_label(p).unwrap_or_else(|| p.name.clone())
            }
            Grouping::Input => p.name.clone(),
        };
        let k = names.iter().position(|n| *n == key).unwrap_or_else(|| {
            names.push(key);
            names.len() - 1
        });
        of.push(Some(k));
    }
    (names, of)
}

/// The tolerance allocation of `request` at `poses` (docs/theory.md, "Tolerance allocation").
///
/// # Errors
/// Bad cost, bounds or weights (a weight naming no group), no scalable input, a pose where FORM
/// fails, constraints that the bounds cannot meet, or a cancelled run.
pub fn allocate(
    scenario: &Scenario,
    poses: &[Pose],
    request: &AllocationRequest,
    settings: &Settings,
    ctx: &RunContext,
) -> Result<AllocationReport> {
    use crate::reliability::allocate::{Allocation, ConstraintValue, Cost, minimise};
    let t0 = std::time::Instant::now();
    let fuzzy = match request.criterion {
        Criterion::TargetPf(p) => {
            crate::reliability::result::check_target(p)?;
            None
        }
        Criterion::TargetAlpha(a) if a > 0.0 && a < 1.0 => Some(a),
        Criterion::TargetAlpha(a) => return Err(input("target_alpha", format!("{a} must be a possibility in (0, 1)"))),
        Criterion::WorstCase => Some(0.0),
    };
    if poses.is_empty() {
        return Err(input("poses", "give at least one pose"));
    }
    if !(request.k > 0.0 && request.k.is_finite()) {
        return Err(input("cost.k", format!("{} must be a positive number", request.k)));
    }
    let limit = scenario.limit_or(settings.e_max)?;
    let params = scenario.parameters();
    let scaling = Scaling::select(params, &ScaleGroup::All)?;
    let (names, group_of) = groups_of(params, request.grouping);
    let mut weights = vec![request.k; names.len()];
    for (name, w) in &request.weights {
        let k = names.iter().position(|n| n == name).ok_or_else(|| {
            input("weights", format!("no group is named `{name}`; the groups are: {}", names.join(", ")))
        })?;
        weights[k] = request.k * w;
    }
    let cost = Cost { weights, exponent: request.exponent };
    cost.check()?;
    let [lo, hi] = request.bounds;
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Err(input("bounds", format!("[{lo}, {hi}] must be [t_min, t_max] with 0 < t_min < t_max")));
    }
    let kind = settings.model.unwrap_or(if fuzzy.is_some() { ModelKind::Linear } else { ModelKind::Exact });
    let models = poses.iter().map(|p| model_at(scenario, p, kind)).collect::<Result<Vec<_>>>()?;
    let marginals = scenario.marginals(settings.sample_fuzzy_as)?;
    let factors_of = |t: &[f64]| -> Vec<f64> { group_of.iter().map(|g| g.map_or(1.0, |k| t[k])).collect() };
    let e_max = limit.e_max;
    // The worst points at the factors t, every pose: for a probability, inverse FORM's local
    // most probable points (MPP) at the FORM target; for a fuzzy criterion, the certified maximum
    // of the linear model over the scaled α-cut box (α = A, or 0 for the worst case). Each point
    // `x` is in the given inputs' space (the scaling acts inside the model), with its error.
    let worst_points = |t: &[f64], p_form: f64| -> Result<Vec<(usize, f64, Vec<f64>)>> {
        ctx.check("allocation")?;
        let f = factors_of(t);
        let mut out = Vec::new();
        for (i, m) in models.iter().enumerate() {
            match fuzzy {
                None => {
                    let scaled = ScaledModel::with_factors(m, &scaling, &f)?;
                    let e = Event::with_marginals(&scaled, params, marginals, limit)?;
                    for (e_star, x) in crate::reliability::methods::form_pma_points(&e, &settings.form, p_form)? {
                        out.push((i, e_star, x));
                    }
                }
                Some(level) => {
                    let (e, x) = fuzzy_worst_point(scenario, m, &scaling, &f, level, limit, settings)?;
                    out.push((i, e, x));
                }
            }
        }
        Ok(out)
    };
    // One piece of the constraint: the error at a fixed MPP x* of pose i, ε(c + t∘(x* − c)) ≤
    // e_max, a lower bound of that pose's e*(t) and smooth in t; its gradient
    // ∂ε/∂t_g = Σ_{k∈g} ∂ε/∂x'_k (x*_k − c_k) (SORA, Du & Chen 2004, with the MPPs of every
    // cycle kept: where the largest error's direction switches, both directions bind).
    let piece = |t: &[f64], i: usize, x: &[f64]| -> ConstraintValue {
        let m = &models[i];
        let f = factors_of(t);
        let mut xm = vec![0.0; x.len()];
        scaling.apply(|k| f[k], x, &mut xm);
        let r = limit.error.part(&m.pose_error(&xm));
        let e = r.norm().max(f64::MIN_POSITIVE);
        let j = m.input_jacobian(&xm, &vec![1.0; x.len()]);
        let o = limit.error.offset();
        // A = ∂r/∂t (3 × groups): column g = Σ_{k∈g} ∂r/∂x'_k (x*_k − c_k).
        let n = names.len();
        let mut a = nalgebra::Matrix3xX::zeros(n);
        for (k, g) in group_of.iter().enumerate() {
            if let (Some(g), Some(c)) = (g, scaling.centres()[k]) {
                for row in 0..3 {
                    a[(row, *g)] += j[(o + row, k)] * (x[k] - c);
                }
            }
        }
        // ε = ‖r‖: ∇ε = Aᵀr/ε, Gauss–Newton ∇²ε = (AᵀA − ∇ε∇εᵀ)/ε (positive semidefinite).
        let grad = a.transpose() * r / e;
        let hess = (a.transpose() * &a - &grad * grad.transpose()) / e;
        ConstraintValue {
            value: e / e_max - 1.0,
            gradient: grad.iter().map(|v| v / e_max).collect(),
            hessian: (0..n * n).map(|rc| hess[(rc / n, rc % n)] / e_max).collect(),
        }
    };
    let uniform_at = |p_form: f64| -> Result<f64> {
        let worst = |s: f64| -> Result<f64> {
            let e = worst_points(&vec![s; names.len()], p_form)?.iter().map(|m| m.1).fold(0.0, f64::max);
            Ok(0.5 * e / e_max)
        };
        Ok(scale::solve_increasing(worst, 0.5, 1.0)?.s.clamp(lo, hi))
    };
    // SORA cycles: optimise against the pieces found so far (within a factor 10 of the last
    // factors, so that the pieces stay meaningful), find the worst points at the optimum, add the
    // new ones, until the error there is within 1e-7 of e_max and the optimum within the bounds
    // alone does not move.
    let n_groups = names.len();
    let sora = |p_form: f64, t0: Vec<f64>, pieces: &mut Vec<(usize, Vec<f64>)>| -> Result<(Allocation, usize)> {
        let (global_lo, global_hi) = (vec![lo; n_groups], vec![hi; n_groups]);
        let mut t = t0;
        for cycle in 1..=60 {
            let found = worst_points(&t, p_form)?;
            let worst = found.iter().map(|m| m.1).fold(0.0, f64::max) / e_max - 1.0;
            for (i, _, x) in found {
                let near = |(j, y): &(usize, Vec<f64>)| {
                    *j == i && y.iter().zip(&x).all(|(a, b)| (a - b).abs() <= 1e-9 * (1.0 + b.abs()))
                };
                if !pieces.iter().any(near) {
                    pieces.push((i, x));
                }
            }
            // Back inside every piece by a common factor (the new pieces may cut the last optimum off).
            for _ in 0..400 {
                if pieces.iter().all(|(i, x)| piece(&t, *i, x).value < 0.0) {
                    break;
                }
                for v in &mut t {
                    *v = (*v * 0.95).max(lo);
                }
            }
            let last = worst <= 1e-7 && cycle > 1;
            let (l, u) = if last {
                (global_lo.clone(), global_hi.clone())
            } else {
                (t.iter().map(|v| (v / 10.0).max(lo)).collect(), t.iter().map(|v| (v * 10.0).min(hi)).collect())
            };
            let a = minimise(&cost, &l, &u, &t, |t| Ok(pieces.iter().map(|(i, x)| piece(t, *i, x)).collect()))?;
            if last && a.t.iter().zip(&t).all(|(a, b)| (a / b).ln().abs() <= 1e-6) {
                return Ok((a, cycle));
            }
            t = a.t;
        }
        Err(Error::NotConverged {
            what: "tolerance allocation".into(),
            message: "the worst points kept moving after 60 cycles: narrow [t_min, t_max] or check the model".into(),
        })
    };
    // An MPP found at one FORM target, moved to another: the same direction in standard normal
    // space on the other sphere (the pieces carry over between calibration rounds).
    let rescale = |x: &[f64], from: f64, to: f64| -> Vec<f64> {
        let ratio = crate::special::norm_quantile(to) / crate::special::norm_quantile(from);
        x.iter().zip(marginals).map(|(x, m)| m.from_standard_normal(m.to_standard_normal(*x) * ratio)).collect()
    };
    let check = |t: &[f64], seed: u64, samples: u64| -> Result<Vec<PoseCheck>> {
        let f = factors_of(t);
        let opts = McsOptions { samples, seed, target_cov: None, keep_samples: false };
        poses
            .iter()
            .zip(&models)
            .map(|(pose, m)| {
                let scaled = ScaledModel::with_factors(m, &scaling, &f)?;
                let e = Event::with_marginals(&scaled, params, marginals, limit)?;
                let r = crate::reliability::methods::Mcs { options: opts }.run(&e, ctx)?;
                Ok(PoseCheck {
                    position: [pose.position.x, pose.position.y, pose.position.z],
                    pf: r.pf,
                    pf_ci95: r.pf_ci95,
                })
            })
            .collect()
    };
    let samples = settings.mcs.samples;
    let mut rounds = 0;
    let mut notes = Vec::new();
    let mut pieces = Vec::new();
    let v_seed = settings.mcs.seed.wrapping_add(2);
    #[allow(clippy::single_match_else)]
    let (alloc, sora_cycles, form_target) = match request.criterion {
        Criterion::TargetPf(target) => {
            let mut p_form = target;
            let mut start = vec![uniform_at(p_form)?; n_groups];
            loop {
                rounds += 1;
                let (a, cycles) = sora(p_form, start.clone(), &mut pieces)?;
                let worst =
                    check(&a.t, settings.mcs.seed.wrapping_add(1), samples)?.iter().map(|c| c.pf).fold(0.0, f64::max);
                if worst <= target || rounds == 6 {
                    if worst > target {
                        notes.push(format!(
                            "after {rounds} calibration rounds the Monte Carlo check still gives Pf = {worst:e} > {target:e}"
                        ));
                    }
                    break (a, cycles, Some(p_form));
                }
                // FORM is low on these two-sided failure sets: hold it to a lower probability, in
                // the ratio the check found (at least a tenth per round), from the last optimum,
                // the kept MPPs moved to the new sphere.
                let next = (p_form * (target / worst).max(0.1)).max(1e-15);
                for (_, x) in &mut pieces {
                    *x = rescale(x, p_form, next);
                }
                p_form = next;
                start = a.t;
            }
        }
        _ => {
            rounds = 1;
            let (a, cycles) = sora(0.5, vec![uniform_at(0.5)?; n_groups], &mut pieces)?;
            notes.push(
                "a fuzzy criterion: the constraint is the certified maximum of the linear model over the scaled α-cut \
                 box; the Monte Carlo check samples the fuzzy inputs as distributions and has no target to agree with"
                    .into(),
            );
            (a, cycles, None)
        }
    };
    let verification = check(&alloc.t, v_seed, samples)?;
    // The uniform design beside it: every tolerance by one factor — the Monte Carlo scale of
    // `all` (common random numbers) for a probability, the fuzzy scale for a fuzzy criterion.
    let uniform_request = ScaleRequest {
        group: ScaleGroup::All,
        method: if fuzzy.is_some() { Method::Fuzzy } else { Method::Mcs },
        criterion: request.criterion,
        verify_samples: Some(samples),
    };
    let uniform = scale(scenario, Over::Poses(poses), &uniform_request, settings, ctx)?;
    let s_uniform = uniform.s.clamp(lo, hi);
    let uniform_pf = check(&vec![s_uniform; names.len()], v_seed, samples)?.iter().map(|c| c.pf).fold(0.0, f64::max);
    let units = scenario.chain().units;
    let f = factors_of(&alloc.t);
    let inputs = params
        .iter()
        .enumerate()
        .map(|(i, par)| {
            let u = units.to_file(par.dimension, 1.0);
            let at = match scaling.centres()[i] {
                Some(c) => par.value.scaled_about(c, f[i]),
                None => par.value,
            };
            ScaledInput {
                name: par.name.clone(),
                scaled: scaling.is_scaled(i),
                value: at.scaled(u),
                tolerance: at.scale() * u,
                tolerance_given: par.value.scale() * u,
            }
        })
        .collect();
    let groups = names
        .iter()
        .enumerate()
        .map(|(k, n)| AllocatedGroup {
            name: n.clone(),
            inputs: params.iter().zip(&group_of).filter(|(_, g)| **g == Some(k)).map(|(p, _)| p.name.clone()).collect(),
            weight: cost.weights[k] / request.k,
            t: alloc.t[k],
            cost: cost.weights[k] * alloc.t[k].powf(-request.exponent),
        })
        .collect();
    Ok(AllocationReport {
        grouping: request.grouping,
        criterion: request.criterion,
        model: kind,
        e_max: units.to_file(limit.error.dimension(), e_max),
        cost_model: [request.k, request.exponent],
        bounds: request.bounds,
        groups,
        cost: alloc.cost,
        uniform: UniformDesign { s: s_uniform, cost: cost.of(&vec![s_uniform; names.len()]), pf: uniform_pf },
        inputs,
        form_target,
        rounds,
        sora_cycles,
        kkt_residual: alloc.kkt_residual,
        multipliers: alloc.multipliers,
        verification,
        verification_seed: v_seed,
        verification_samples: samples,
        notes,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The certified maximum of `model` (a serial robot's linear model) over the α-cut box at
/// `level` of the scenario's fuzzy inputs, the scaled ones scaled by `factors` about their
/// centres, and where it is attained, moved back to the given inputs' space.
fn fuzzy_worst_point(
    scenario: &Scenario,
    model: &PointModel,
    scaling: &Scaling,
    factors: &[f64],
    level: f64,
    limit: Limit,
    settings: &Settings,
) -> Result<(f64, Vec<f64>)> {
    let (m, opts) = fuzzy_setup(scenario, model, limit, settings)?;
    let mut inputs = scenario.inputs().clone();
    for (k, par) in inputs.parameters.iter_mut().enumerate() {
        let number = crate::uncertainty::fuzzy::FuzzyNumber::from_uncertain(&par.value, &par.name)?;
        let [a, b] = number.alpha_cut(level, opts.cut, par.is_magnitude())?;
        let [a, b] = match scaling.centres()[k] {
            Some(c) => [c + factors[k] * (a - c), c + factors[k] * (b - c)],
            None => [a, b],
        };
        par.value = Uncertain::Interval([a, b]);
    }
    let r = crate::reliability::fuzzy::fuzzy_serial_linear(m, &inputs, &opts)?;
    let x = r
        .argmax
        .iter()
        .enumerate()
        .map(|(k, &v)| match scaling.centres()[k] {
            Some(c) => c + (v - c) / factors[k],
            None => v,
        })
        .collect();
    Ok((r.e_alpha0, x))
}

/// The linear model and the fuzzy options of a fuzzy design criterion: only e_α0 and α_f decide
/// (no membership levels between 0 and 1, no left branch).
fn fuzzy_setup<'m>(
    scenario: &Scenario,
    model: &'m PointModel,
    limit: Limit,
    settings: &Settings,
) -> Result<(&'m crate::propagation::linear::LinearModel, crate::reliability::fuzzy::FuzzyOptions)> {
    let PointModel::Linear(m) = model else {
        return Err(input(
            "model",
            "a fuzzy design criterion runs on a serial robot's linear model (its certified maxima): use --model linear",
        ));
    };
    if scenario.parallel_manipulator().is_some() {
        return Err(input("method", "a fuzzy design criterion is for serial robots"));
    }
    let mut opts = settings.fuzzy.clone();
    (opts.e_max, opts.response, opts.left_branch) = (limit.e_max, limit.error, false);
    opts.alpha_levels.clear();
    Ok((m, opts))
}
