//! `kinrel analyze` (one pose) and `kinrel path` (the study's path): reliability by every
//! requested method.

use std::io::{IsTerminal, Write};

use anyhow::{Context, bail};
use kinrel::analysis::reliability::{self, Method, PoseReliability, Settings};
use kinrel::analysis::report::MethodResult;
use kinrel::analysis::scenario::Target;
use kinrel::propagation::ErrorKind;
use kinrel::reliability::context::RunContext;
use kinrel::study::Study;
use nalgebra::Vector3;
use serde::Serialize;

use crate::args::{AnalyzeArgs, MethodArgs, PathArgs, Where};
use crate::output::{fmt_list, fmt_num, print_json};

/// Parses a comma-separated list of names (`--method a,b`, `--metric a,b`), dropping repeats.
pub fn parse_names<T>(s: &str) -> anyhow::Result<Vec<T>>
where
    T: std::str::FromStr<Err = kinrel::Error> + PartialEq,
{
    let mut out = Vec::new();
    for item in s.split(',') {
        let m: T = item.trim().parse()?;
        if !out.contains(&m) {
            out.push(m);
        }
    }
    Ok(out)
}

/// Parses `--method a,b,c`.
pub fn parse_methods(s: &str) -> anyhow::Result<Vec<Method>> {
    parse_names(s)
}

/// The methods' settings: the study's `[methods]`, then the command line.
pub fn settings(study: &Study, a: &MethodArgs) -> anyhow::Result<Settings> {
    let mut s = study.settings.clone();
    if let Some(n) = a.samples {
        s.mcs.samples = n;
    }
    if a.target_cov.is_some() {
        s.mcs.target_cov = a.target_cov;
    }
    if let Some(seed) = a.seed {
        s.mcs.seed = seed;
        s.fuzzy.seed = seed;
        s.form.seed = seed;
    }
    s.e_max = a.e_max.map(|e| study.e_max_from_file(e)).transpose()?;
    if let Some(m) = a.model {
        s.model = Some(m.into());
    }
    if let Some(f) = &a.sample_fuzzy_as {
        s.sample_fuzzy_as = f.parse()?;
    }
    if let Some(o) = &a.optimizer {
        s.fuzzy.optimizer = o.parse()?;
    }
    if let Some(l) = &a.alpha_levels {
        s.fuzzy.alpha_levels.clone_from(&l.0);
    }
    if let Some(c) = &a.alpha_cut {
        s.fuzzy.cut = c.parse()?;
    }
    if let Some(n) = a.form_starts {
        s.form.starts = n;
    }
    Ok(s)
}

/// A progress bar on stderr for long Monte Carlo runs (hidden when stderr is not a terminal or
/// with `--quiet`).
pub fn progress_bar(quiet: bool, what: &str) -> indicatif::ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(0);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb.set_message(what.to_owned());
    pb
}

/// The pose of one analysis, file units.
#[derive(Debug, Serialize)]
pub struct PoseOut {
    position: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    q: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ik_residual: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    limbs: Option<Vec<Vec<f64>>>,
}

/// Converts a resolved pose and its results to file units.
pub fn pose_out(study: &Study, r: &PoseReliability) -> (PoseOut, Vec<MethodResult>) {
    let chain = study.scenario.chain();
    let p = &r.pose;
    let limb_chain = study.scenario.parallel_manipulator().map_or(chain, |par| &par.limb);
    let pose = PoseOut {
        position: [p.position.x, p.position.y, p.position.z],
        q: p.q.as_ref().map(|q| chain.q_to_file(q)),
        ik_residual: p.ik_residual,
        limbs: p.limbs.as_ref().map(|ls| ls.iter().map(|q| limb_chain.q_to_file(q)).collect()),
    };
    let params = study.scenario.parameters();
    let results = r
        .results
        .iter()
        .map(|m| {
            let mut m = m.clone();
            m.to_file_units(chain.units, r.response, params);
            m
        })
        .collect();
    (pose, results)
}

/// The limit in file units.
pub fn e_max_file(study: &Study, response: ErrorKind, e_max: f64) -> f64 {
    match response {
        ErrorKind::Translation => e_max,
        ErrorKind::Rotation => study.scenario.chain().units.angle.from_rad(e_max),
    }
}

#[derive(Debug, Serialize)]
struct AnalyzeOut {
    study: String,
    #[serde(flatten)]
    pose: PoseOut,
    response: ErrorKind,
    e_max: f64,
    sample_fuzzy_as: kinrel::reliability::event::SampleFuzzyAs,
    #[serde(skip_serializing_if = "Option::is_none")]
    readings: Option<kinrel::propagation::parallel::Readings>,
    length_unit: &'static str,
    angle_unit: &'static str,
    results: Vec<MethodResult>,
}

fn at_of(study: &Study, w: &Where) -> anyhow::Result<Target> {
    match (&w.position, &w.q) {
        (Some(p), _) => {
            if p.0.len() != 3 {
                bail!("--position takes three numbers x,y,z, found {}", p.0.len());
            }
            Ok(Target::Position(Vector3::new(p.0[0], p.0[1], p.0[2])))
        }
        (None, Some(q)) => Ok(Target::Configuration(study.scenario.chain().q_from_file(&q.0).context("--q")?)),
        (None, None) => bail!("give --position x,y,z or --q"),
    }
}

/// Prints one method's result as a table row block.
pub fn print_result(r: &MethodResult, unit: &str) {
    let mut line = format!("  {:<12}", r.method);
    if let Some(pf) = r.pf {
        line += &format!(" pf = {}", fmt_num(pf));
    }
    if let Some([lo, hi]) = r.pf_ci95 {
        line += &format!(" [{}, {}]", fmt_num(lo), fmt_num(hi));
    }
    if let Some(b) = r.beta {
        line += &format!("  β = {}", fmt_num(b));
    }
    if let Some(a) = r.alpha_f {
        line += &format!(" alpha_f = {}", fmt_num(a));
    }
    if let Some(a) = r.alpha_f_linear {
        line += &format!("  alpha_f_linear = {}", fmt_num(a));
    }
    if let Some(e) = r.e_alpha0 {
        line += &format!("  e_alpha0 = {} {unit}", fmt_num(e));
    }
    if let Some(g) = r.gap {
        line += &format!(" (certified, gap {})", fmt_num(g));
    }
    line += &format!("  ({} evaluations, {} s)", r.evaluations, fmt_num(r.seconds));
    crate::outln!("{line}");
    if let Some(dps) = &r.design_points {
        for (i, d) in dps.iter().enumerate() {
            crate::outln!("      design point {}: β = {}, u = {}", i + 1, fmt_num(d.beta), fmt_list(&d.u));
        }
    }
    if let Some(m) = &r.moments {
        crate::outln!(
            "      moments of Z: mean {}, std {}, skewness {}, kurtosis {}",
            fmt_num(m.mean),
            fmt_num(m.std),
            fmt_num(m.skewness),
            fmt_num(m.kurtosis)
        );
    }
    for n in &r.notes {
        crate::outln!("      note: {n}");
    }
}

/// Runs `kinrel analyze`.
pub fn run(a: &AnalyzeArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.study)?;
    let methods = a.method.as_deref().map_or_else(|| Ok(study.methods_or_default()), parse_methods)?;
    let mut settings = settings(&study, &a.methods)?;
    settings.mcs.keep_samples = a.export_samples.is_some();
    let at = at_of(&study, &a.at)?;
    let pb = progress_bar(a.methods.quiet || settings.mcs.samples < 1_000_000, "Monte Carlo");
    let progress = |done: u64, total: u64| {
        pb.set_length(total);
        pb.set_position(done);
    };
    let r =
        reliability::analyze(&study.scenario, &at, &methods, &settings, &RunContext::new().with_progress(&progress))?;
    pb.finish_and_clear();
    if let (Some(file), Some(values)) = (&a.export_samples, &r.samples) {
        write_samples(file, values, &study, r.response)?;
    }
    let (pose, results) = pose_out(&study, &r);
    let units = study.scenario.chain().units;
    let out = AnalyzeOut {
        study: study.path.display().to_string(),
        pose,
        response: r.response,
        e_max: e_max_file(&study, r.response, r.e_max),
        sample_fuzzy_as: settings.sample_fuzzy_as,
        readings: study.scenario.parallel_manipulator().map(|p| p.readings),
        length_unit: units.length.symbol(),
        angle_unit: units.angle.symbol(),
        results,
    };
    if a.common.json {
        return print_json(&out);
    }
    if let Some(q) = &out.pose.q {
        crate::outln!("q        = {}", fmt_list(q));
    }
    crate::outln!("position = {} {}", fmt_list(&out.pose.position), out.length_unit);
    let unit = if out.response == ErrorKind::Rotation { out.angle_unit } else { out.length_unit };
    crate::outln!("limit    = {:?} error > {} {unit}", out.response, fmt_num(out.e_max));
    for r in &out.results {
        print_result(r, unit);
    }
    Ok(())
}

fn write_samples(file: &std::path::Path, values: &[f64], study: &Study, response: ErrorKind) -> anyhow::Result<()> {
    let f = std::fs::File::create(file).with_context(|| format!("cannot write {}", file.display()))?;
    let mut w = std::io::BufWriter::new(f);
    for &v in values {
        writeln!(w, "{}", e_max_file(study, response, v))?;
    }
    w.flush()?;
    Ok(())
}

#[derive(Debug, Serialize)]
struct PathPointOut {
    index: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    t: Option<f64>,
    #[serde(flatten)]
    pose: PoseOut,
    results: Vec<MethodResult>,
}

/// One method's summary along the path (the SOFM paper's Tables 3–6 and Eq. 31).
#[derive(Debug, Serialize)]
struct MethodSummary {
    method: String,
    pf: Vec<Option<f64>>,
    seconds_total: f64,
    /// Eq. 31: mean |Pf − Pf_MCS| over the points (absent without MCS or for MCS itself).
    #[serde(skip_serializing_if = "Option::is_none")]
    a_err: Option<f64>,
    /// Eq. 31: mean seconds per point.
    a_time: f64,
}

#[derive(Debug, Serialize)]
struct PathOut {
    study: String,
    path: String,
    response: ErrorKind,
    e_max: f64,
    length_unit: &'static str,
    angle_unit: &'static str,
    points: Vec<PathPointOut>,
    table: Vec<MethodSummary>,
    /// The probability that the tool fails anywhere along the path (series system, MCS).
    #[serde(skip_serializing_if = "Option::is_none")]
    path_mcs: Option<MethodResult>,
}

/// The JSON document of a path analysis (`kinrel path --json`, `results.json` of `kinrel run`).
pub fn path_json(
    study: &Study,
    path: &kinrel::analysis::path::Path,
    methods: &[Method],
    r: &reliability::PathReliability,
) -> anyhow::Result<serde_json::Value> {
    let response = r.points.first().map_or(ErrorKind::Translation, |p| p.response);
    let e_max = r.points.first().map_or(0.0, |p| e_max_file(study, p.response, p.e_max));
    let points: Vec<PathPointOut> = r
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (pose, results) = pose_out(study, p);
            PathPointOut { index: i + 1, t: path.t.as_ref().map(|t| t[i]), pose, results }
        })
        .collect();
    let table = summary(&points, methods);
    let units = study.scenario.chain().units;
    let out = PathOut {
        study: study.path.display().to_string(),
        path: path.name.clone(),
        response,
        e_max,
        length_unit: units.length.symbol(),
        angle_unit: units.angle.symbol(),
        points,
        table,
        path_mcs: r.series.clone(),
    };
    Ok(serde_json::to_value(&out)?)
}

/// The study's `[path]`, or the error that it has none.
pub fn study_path(study: &Study) -> kinrel::Result<&kinrel::analysis::path::Path> {
    study.tool_path.as_ref().ok_or_else(|| kinrel::Error::Invalid {
        field: "path".into(),
        message: "the study has no [path]: add one with `points = [[x, y, z], …]` or a `curve`".into(),
    })
}

/// Runs `kinrel path`.
pub fn run_path(a: &PathArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.study)?;
    let methods = match a.method.as_deref() {
        Some(m) => parse_methods(m)?,
        None => study.methods_or_default().into_iter().filter(|m| *m != Method::Fuzzy).collect(),
    };
    if methods.contains(&Method::Fuzzy) {
        bail!("`kinrel path` runs probabilistic methods; run the fuzzy method at a pose with `kinrel analyze`");
    }
    let settings = settings(&study, &a.methods)?;
    let pb = progress_bar(a.methods.quiet, "path Monte Carlo");
    let progress = |done: u64, total: u64| {
        pb.set_length(total);
        pb.set_position(done);
    };
    let path = study_path(&study)?;
    let r = reliability::analyze_path(
        &study.scenario,
        path,
        &methods,
        &settings,
        &RunContext::new().with_progress(&progress),
    )?;
    pb.finish_and_clear();
    let out = path_json(&study, path, &methods, &r)?;
    if a.common.json {
        return print_json(&out);
    }
    crate::out!("{:<6}", "point");
    for m in &methods {
        crate::out!(" {:>14}", m.name());
    }
    crate::outln!();
    for p in out["points"].as_array().into_iter().flatten() {
        crate::out!("{:<6}", p["index"]);
        for r in p["results"].as_array().into_iter().flatten() {
            crate::out!(" {:>14}", r["pf"].as_f64().map_or_else(|| "-".into(), fmt_num));
        }
        crate::outln!();
    }
    for s in out["table"].as_array().into_iter().flatten() {
        crate::outln!(
            "{:<12} A_time = {} s{}",
            s["method"].as_str().unwrap_or(""),
            fmt_num(s["a_time"].as_f64().unwrap_or(f64::NAN)),
            s["a_err"].as_f64().map_or_else(String::new, |e| format!(", A_err = {}", fmt_num(e)))
        );
    }
    if let Some(pf) = out["path_mcs"]["pf"].as_f64() {
        crate::outln!("whole path (series system, MCS): pf = {}", fmt_num(pf));
    }
    Ok(())
}

fn summary(points: &[PathPointOut], methods: &[Method]) -> Vec<MethodSummary> {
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
