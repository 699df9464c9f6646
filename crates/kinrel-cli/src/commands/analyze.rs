//! `kinrel analyze` (one pose) and `kinrel path` (the study's path): reliability by every
//! requested method.

use std::io::{IsTerminal, Write};

use anyhow::{Context, bail};
use kinrel::analysis::output::{PathReport, PoseAnalysisReport};
use kinrel::analysis::reliability::{self, Method, Overrides, Settings};
use kinrel::analysis::report::MethodResult;
use kinrel::analysis::scenario::Target;
use kinrel::propagation::ErrorKind;
use kinrel::reliability::context::RunContext;
use kinrel::study::Study;
use nalgebra::Vector3;

use crate::args::{AnalyzeArgs, List, MethodArgs, PathArgs, PlatformOrientation, Where};
use crate::output::{fmt_list, fmt_num, print_json, print_json_streamed};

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
    let overrides = Overrides {
        samples: a.samples,
        target_cov: a.target_cov,
        seed: a.seed,
        e_max: a.e_max.map(|e| study.e_max_from_file(e)).transpose()?,
        model: a.model.map(Into::into),
        sample_fuzzy_as: a.sample_fuzzy_as.as_deref().map(str::parse).transpose()?,
        target_pf: a.target_pf.or(a.reliability.map(|r| 1.0 - r)),
    };
    let mut s = study
        .settings
        .overridden(&overrides)
        .map_err(|e| if a.reliability.is_some() { e.at_field("reliability", " (R = 1 − P in (0.5, 1))") } else { e })?;
    s.verify |= a.verify;
    if let Some(n) = a.subset_samples {
        s.subset.samples_per_level = n;
    }
    if let Some(m) = &a.subset_sampler {
        s.subset.sampler = m.parse()?;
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

/// `--orientation` (roll, pitch, yaw in the study's angle unit) in radians, checked against the
/// mechanism: only a closed chain that commands platform angles takes one.
pub fn platform_rpy(study: &Study, orientation: Option<&List>) -> anyhow::Result<Option<[f64; 3]>> {
    let Some(list) = orientation else { return Ok(None) };
    let [r, p, y] = list.0[..] else {
        bail!("--orientation takes roll,pitch,yaw (three numbers), found {}", list.0.len())
    };
    match study.scenario.closed_chain() {
        Some(m) if m.commands_orientation() => {}
        Some(m) => bail!(
            "--orientation: the mechanism commands {} only; its platform's orientation is what the mechanism \
             makes it: leave --orientation out",
            m.commanded.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ")
        ),
        None => bail!(
            "--orientation is a closed chain's commanded platform orientation; a serial robot is analysed at \
             --position (its tool orientation follows) or --q (`kinrel ik --orientation` finds the q of a pose)"
        ),
    }
    let angle = study.scenario.chain().units.angle;
    Ok(Some([r, p, y].map(|v| angle.to_rad(v))))
}

/// The target of `--position` (with `--orientation` for a closed chain commanding platform
/// angles) or `--q`.
pub fn at_of(study: &Study, w: &Where, o: &PlatformOrientation) -> anyhow::Result<Target> {
    let rpy = platform_rpy(study, o.orientation.as_ref())?;
    if rpy.is_some() && w.position.is_none() {
        bail!("--orientation goes with --position x,y,z");
    }
    match (&w.position, &w.q) {
        (Some(p), _) => {
            if p.0.len() != 3 {
                bail!("--position takes three numbers x,y,z, found {}", p.0.len());
            }
            Ok(Target::at(Vector3::new(p.0[0], p.0[1], p.0[2]), rpy))
        }
        (None, Some(_)) if study.scenario.closed_chain().is_some() => {
            bail!("a closed-chain study is analysed at a platform --position x,y,z, not at --q")
        }
        (None, Some(q)) => Ok(Target::Configuration(study.scenario.chain().q_from_file(&q.0).context("--q")?)),
        (None, None) => bail!("give --position x,y,z or --q"),
    }
}

/// Prints one method's result as a table row block.
pub fn print_result(r: &MethodResult, unit: &str) {
    let mut line = format!("  {:<12}", crate::output::method_label(r));
    if let Some(pf) = crate::output::pf_text(r) {
        line += &format!(" pf = {pf}");
    }
    if let Some([lo, hi]) = r.pf_ci95
        && r.failures != Some(0)
    {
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
    if let Some(e) = r.e_at_pf {
        line += &format!("  e_at_pf = {} {unit}", fmt_num(e));
        if let Some([lo, hi]) = r.e_at_pf_ci95 {
            line += &format!(" [{}, {}]", fmt_num(lo), fmt_num(hi));
        }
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
    if let Some(pts) = &r.sorm {
        for (i, p) in pts.iter().enumerate() {
            crate::outln!(
                "      design point {}: curvatures {}; Breitung {}, Hohenbichler–Rackwitz {}, Tvedt {}",
                i + 1,
                fmt_list(&p.curvatures),
                fmt_num(p.breitung),
                p.hohenbichler_rackwitz.map_or_else(|| "undefined".into(), fmt_num),
                p.tvedt.map_or_else(|| "undefined".into(), fmt_num)
            );
        }
    }
    if let Some(levels) = &r.levels {
        let t: Vec<f64> = levels.iter().map(|l| l.threshold).collect();
        crate::outln!("      {} levels, thresholds {} {unit}", levels.len(), fmt_list(&t));
    }
    for n in &r.notes {
        crate::outln!("      note: {n}");
    }
    if let Some(v) = &r.verification {
        crate::outln!("      check ({}): {}: {}", v.method, v.trust.name(), v.message);
    }
}

/// Runs `kinrel analyze`.
pub fn run(a: &AnalyzeArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.study)?;
    let methods = a.method.as_deref().map_or_else(|| Ok(study.methods_or_default()), parse_methods)?;
    let mut settings = settings(&study, &a.methods)?;
    settings.mcs.keep_samples = a.export_samples.is_some();
    let at = at_of(&study, &a.at, &a.platform)?;
    let pb = progress_bar(a.methods.quiet || settings.mcs.samples < 1_000_000, "Monte Carlo");
    let progress = |done: u64, total: u64| {
        pb.set_length(total);
        pb.set_position(done);
    };
    let r =
        reliability::analyze(&study.scenario, &at, &methods, &settings, &RunContext::new().with_progress(&progress))?;
    pb.finish_and_clear();
    if let (Some(file), Some(values)) = (&a.export_samples, &r.samples) {
        let dim = r.response.dimension();
        let units = study.scenario.chain().units;
        write_samples(file, &values.iter().map(|&v| units.to_file(dim, v)).collect::<Vec<_>>())?;
    }
    let out = PoseAnalysisReport::new(&study.path.display().to_string(), &study.scenario, &r, settings.sample_fuzzy_as);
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

/// Writes the samples beside `file` under a temporary name, then renames it into place: a kill
/// leaves the previous file whole, never a truncated one. (The hidden test hook
/// `KINREL_ABORT_AT=export-samples` aborts the process half-way through the writing.)
fn write_samples(file: &std::path::Path, values: &[f64]) -> anyhow::Result<()> {
    let dir = file.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    let name = file.file_name().map_or_else(|| "samples".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let abort = std::env::var_os("KINREL_ABORT_AT").is_some_and(|v| v == "export-samples");
    let write = || -> anyhow::Result<()> {
        let f = std::fs::File::create(&tmp).with_context(|| format!("cannot write {}", tmp.display()))?;
        let mut w = std::io::BufWriter::new(f);
        for (i, &v) in values.iter().enumerate() {
            writeln!(w, "{v}")?;
            if abort && i == values.len() / 2 {
                w.flush()?;
                std::process::abort();
            }
        }
        w.into_inner().map_err(std::io::IntoInnerError::into_error)?.sync_all()?;
        std::fs::rename(&tmp, file).with_context(|| format!("cannot write {}", file.display()))
    };
    let r = write();
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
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
    let pb = progress_bar(a.methods.quiet, "path (points, then Monte Carlo samples)");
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
    let mut out = PathReport::new(&study.path.display().to_string(), &study.scenario, path, &methods, &r);
    drop(r);
    if a.common.json {
        // point by point: the whole document's value tree would hold ~30 KB a point
        let points = std::mem::take(&mut out.points);
        return print_json_streamed(&out, "points", &points);
    }
    crate::out!("{:<6}", "point");
    for m in &methods {
        crate::out!(" {:>14}", m.name());
    }
    crate::outln!();
    for p in &out.points {
        // unpadded, as the JSON value was printed before (the header's width is not applied)
        crate::out!("{}", p.index);
        for r in &p.results {
            crate::out!(" {:>14}", r.pf.map_or_else(|| "-".into(), fmt_num));
        }
        crate::outln!();
    }
    for s in &out.table {
        crate::outln!(
            "{:<12} A_time = {} s{}",
            s.method,
            fmt_num(s.a_time),
            s.a_err.map_or_else(String::new, |e| format!(", A_err = {}", fmt_num(e)))
        );
    }
    if let Some(pf) = out.path_mcs.as_ref().and_then(|m| m.pf) {
        crate::outln!("whole path (series system, MCS): pf = {}", fmt_num(pf));
    }
    let sampled = out.path_subset.iter().map(|m| (m, "subset simulation")).chain(out.path_is.iter().map(|m| {
        (
            m,
            if m.method == "is" {
                "importance sampling on the design points"
            } else {
                "cross-entropy importance sampling"
            },
        )
    }));
    for (m, how) in sampled {
        if let (Some(pf), Some([lo, hi])) = (m.pf, m.pf_ci95) {
            crate::outln!(
                "whole path (series system, {how}): pf = {} [{}, {}] ({} evaluations)",
                fmt_num(pf),
                fmt_num(lo),
                fmt_num(hi),
                m.evaluations
            );
        }
    }
    Ok(())
}
