//! `kinrel sensitivity`: which input matters at one pose — Sobol' indices of the error and the
//! derivatives of the probability of failure in each input's tolerance.

use anyhow::Context;
use kinrel::analysis::sensitivity::{SensitivityReport, SensitivityRequest, sensitivity_at};
use kinrel::reliability::context::RunContext;
use kinrel::reliability::sensitivity::SensitivityMethod;
use kinrel::study::Study;
use serde::Serialize;

use crate::args::{MethodArgs, SensitivityArgs};
use crate::commands::analyze::{at_of, parse_names, progress_bar, settings};
use crate::output::{fmt_num, print_json};

/// The JSON document of `kinrel sensitivity`.
#[derive(Debug, Serialize)]
struct SensitivityDoc {
    study: String,
    #[serde(flatten)]
    report: SensitivityReport,
}

/// The study's `[sensitivity]` with the command line's choices over it.
fn request(study: &Study, a: &SensitivityArgs) -> anyhow::Result<SensitivityRequest> {
    let mut r = study.sensitivity.clone().unwrap_or_default();
    if let Some(m) = &a.method {
        r.methods = Some(parse_names::<SensitivityMethod>(m).context("--method")?);
    }
    if a.samples.is_some() {
        r.samples = a.samples;
    }
    if a.seed.is_some() {
        r.seed = a.seed;
    }
    if a.bootstrap.is_some() {
        r.bootstrap = a.bootstrap;
    }
    Ok(r)
}

/// `[lo, hi]` of an interval, or nothing.
fn interval(ci: Option<[f64; 2]>) -> String {
    ci.map_or_else(String::new, |[lo, hi]| format!("[{}, {}]", fmt_num(lo), fmt_num(hi)))
}

/// Prints the report as tables.
pub fn print_report(r: &SensitivityReport, unit: &str) {
    let s = &r.sensitivity;
    if let Some(sob) = &s.sobol {
        crate::outln!(
            "Sobol' indices of ε (N = {}, {} evaluations, mean {} {unit}, variance {} {unit}², {} s)",
            sob.samples,
            sob.evaluations,
            fmt_num(sob.mean),
            fmt_num(sob.variance),
            fmt_num(sob.seconds)
        );
        crate::outln!("  {:<28} {:>13}  {:<28} {:>13}  {:<28}", "input", "S_i", "95 %", "S_Ti", "95 %");
        let row = |name: &str, f: f64, fc, t: f64, tc| {
            crate::outln!(
                "  {name:<28} {:>13}  {:<28} {:>13}  {:<28}",
                fmt_num(f),
                interval(fc),
                fmt_num(t),
                interval(tc)
            );
        };
        for i in &sob.inputs {
            row(&i.name, i.first_order, i.first_order_ci95, i.total, i.total_ci95);
        }
        crate::outln!("  (Σ S_i = {}, Σ S_Ti = {})", fmt_num(sob.first_order_sum), fmt_num(sob.total_sum));
        for g in sob.joints.iter().chain(&sob.groups) {
            row(&format!("[{}]", g.name), g.first_order, g.first_order_ci95, g.total, g.total_ci95);
        }
    }
    if let Some(sc) = &s.score {
        crate::outln!(
            "dPf/dt by the score function (pf = {} [{}, {}], {} samples, {} s)",
            fmt_num(sc.pf),
            fmt_num(sc.pf_ci95[0]),
            fmt_num(sc.pf_ci95[1]),
            sc.samples,
            fmt_num(sc.seconds)
        );
        crate::outln!("  {:<28} {:>24} {:>13}  {:<28} {:>13}", "input", "tolerance", "dPf/dt", "95 %", "t·dPf/dt");
        for i in &sc.inputs {
            let t = format!("{} ({})", fmt_num(i.tolerance), i.tolerance_of);
            match i.dpf_dt {
                Some(d) => crate::outln!(
                    "  {:<28} {t:>24} {:>13}  {:<28} {:>13}",
                    i.name,
                    fmt_num(d),
                    interval(i.dpf_dt_ci95),
                    i.dpf_dlnt.map_or_else(String::new, fmt_num)
                ),
                None => crate::outln!("  {:<28} {t:>24} {:>13}", i.name, "n/a"),
            }
        }
        // One line per distinct note, with the inputs it is about.
        let mut notes: Vec<(&str, Vec<&str>)> = Vec::new();
        for i in &sc.inputs {
            let Some(n) = i.note.as_deref() else { continue };
            match notes.iter_mut().find(|(m, _)| *m == n) {
                Some((_, names)) => names.push(&i.name),
                None => notes.push((n, vec![&i.name])),
            }
        }
        for (n, names) in notes {
            crate::outln!("      note ({}): {n}", names.join(", "));
        }
        for n in &sc.notes {
            crate::outln!("      note: {n}");
        }
    }
    if let Some(f) = &s.form {
        crate::outln!(
            "FORM parametric sensitivity (β = {}, pf = {}, pf_series = {}, {} design points)",
            fmt_num(f.beta),
            fmt_num(f.pf),
            fmt_num(f.pf_series),
            f.design_points.len()
        );
        crate::outln!("  {:<28} {:>13} {:>13} {:>13}", "input", "dβ/dt", "dPf/dt", "t·dPf/dt");
        for i in &f.inputs {
            crate::outln!(
                "  {:<28} {:>13} {:>13} {:>13}",
                i.name,
                fmt_num(i.dbeta_dt),
                fmt_num(i.dpf_dt),
                fmt_num(i.dpf_dlnt)
            );
        }
        for n in &f.notes {
            crate::outln!("      note: {n}");
        }
    }
}

/// Runs `kinrel sensitivity`.
pub fn run(a: &SensitivityArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.study)?;
    let method_args = MethodArgs {
        e_max: a.e_max,
        model: a.model,
        sample_fuzzy_as: a.sample_fuzzy_as.clone(),
        form_starts: a.form_starts,
        ..MethodArgs::default()
    };
    let settings = settings(&study, &method_args)?;
    let request = request(&study, a)?;
    let at = at_of(&study, &a.at, &a.platform)?;
    let pb = progress_bar(a.quiet, "sensitivity");
    let progress = |done: u64, total: u64| {
        pb.set_length(total);
        pb.set_position(done);
    };
    let r = sensitivity_at(&study.scenario, &at, &request, &settings, &RunContext::new().with_progress(&progress))?;
    pb.finish_and_clear();
    let report = r.report(&study.scenario);
    if a.common.json {
        return print_json(&SensitivityDoc { study: study.path.display().to_string(), report });
    }
    if let Some(q) = &report.pose.q {
        crate::outln!("q        = {}", crate::output::fmt_list(q));
    }
    crate::outln!("position = {} {}", crate::output::fmt_list(&report.pose.position), report.length_unit);
    let unit = if report.response == kinrel::propagation::ErrorKind::Rotation {
        report.angle_unit
    } else {
        report.length_unit
    };
    match report.e_max {
        Some(e) => crate::outln!("limit    = {:?} error > {} {unit}", report.response, fmt_num(e)),
        None => crate::outln!("response = {:?} error (no limit)", report.response),
    }
    print_report(&report, unit);
    for n in &report.notes {
        crate::outln!("note: {n}");
    }
    Ok(())
}
