//! `kinrel run`: everything a study asks for, written to a folder: `results.json`, one CSV per
//! `[[map]]`, figures, the study echoed with every default filled in, and `index.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use kinrel::analysis::pose::{parallel_error, serial_error};
use kinrel::analysis::reliability::{self, Method, Settings};
use kinrel::analysis::scenario::Target;
use kinrel::analysis::workspace::{Grid, Metric, Plane, Shard};
use kinrel::mechanism::JacobianKind;
use kinrel::mechanism::ik::{self, IkOptions, IkTarget};
use kinrel::propagation::{ErrorKind, ModelKind};
use kinrel::reliability::context::RunContext;
use kinrel::reliability::event::SampleFuzzyAs;
use kinrel::study::Study;
use kinrel::study::sections::MethodsSpec;
use serde::Serialize;

use crate::args::{MethodArgs, RunArgs};
use crate::commands::analyze::{e_max_file, pose_out, settings};
use crate::commands::fk::{PoseReport, pose_report};
use crate::commands::map::{compute, csv_text, figures, write_atomic};
use crate::commands::outdir::OutDir;
use crate::output::{fmt_list, fmt_num, print_json};

/// Robot summary in `results.json`.
#[derive(Debug, Serialize)]
struct RobotSummary {
    name: String,
    dof: usize,
    joints: Vec<JointSummary>,
    length_unit: &'static str,
    angle_unit: &'static str,
}

#[derive(Debug, Serialize)]
struct JointSummary {
    name: String,
    kind: kinrel::mechanism::JointKind,
    limits: Option<[f64; 2]>,
}

#[derive(Debug, Serialize)]
struct DexterityReport {
    jacobian: JacobianKind,
    condition_number: Option<f64>,
    dexterity: f64,
    manipulability: f64,
}

#[derive(Debug, Serialize)]
struct HomeReport {
    #[serde(flatten)]
    pose: PoseReport,
    dexterity: DexterityReport,
}

#[derive(Debug, Serialize)]
struct MapReport {
    name: String,
    metrics: Vec<Metric>,
    plane: Plane,
    offset: f64,
    nodes: usize,
    reachable: usize,
    csv: String,
    figures: Vec<String>,
    seconds: f64,
}

#[derive(Debug, Serialize)]
struct Results {
    study: String,
    robot: RobotSummary,
    home: HomeReport,
    methods: Vec<&'static str>,
    analyses: Vec<serde_json::Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    path: Option<serde_json::Value>,
    maps: Vec<MapReport>,
}

fn dexterity_report(chain: &kinrel::mechanism::Chain, q: &[f64]) -> DexterityReport {
    let d = chain.dexterity(q, JacobianKind::Translational);
    DexterityReport {
        jacobian: d.jacobian,
        condition_number: d.condition_number.is_finite().then_some(d.condition_number),
        dexterity: d.dexterity,
        manipulability: d.manipulability,
    }
}

/// A figure written by the run, for the index.
struct Figure {
    file: String,
    caption: String,
}

/// What `run` reports for one `[[analysis]]`: the configuration (IK of a position: every solution
/// within the limits, the one nearest the home configuration used), its pose and dexterity, the
/// pose error at the nominal inputs, and every method's result.
fn analysis_report(
    study: &Study,
    an: &kinrel::study::Analysis,
    index: usize,
    methods: &[Method],
    settings: &Settings,
    dir: &OutDir,
    figs: &mut Vec<Figure>,
) -> anyhow::Result<serde_json::Value> {
    let chain = study.scenario.chain();
    let response = study.scenario.limit().map_or(ErrorKind::Translation, |l| l.error);
    let units = chain.units;
    let err_json = |r: &kinrel::analysis::pose::PoseErrorReport| {
        let a = |v: f64| units.angle.from_rad(v);
        serde_json::json!({
            "model": r.model,
            "dp": [a(r.dp[0]), a(r.dp[1]), a(r.dp[2]), r.dp[3], r.dp[4], r.dp[5]],
            "e_t": r.e_t,
            "e_r": a(r.e_r),
        })
    };
    let (mut v, at) = if let Some(par) = study.scenario.parallel_manipulator() {
        let Target::Position(p) = &an.target else {
            anyhow::bail!("a parallel study's analyses give a platform `position`, not `q`")
        };
        let (r, m) = parallel_error(par, p, ModelKind::Linear, response)?;
        let limbs: Vec<Vec<f64>> = m.configurations.iter().map(|q| par.limb.q_to_file(q)).collect();
        (
            serde_json::json!({ "name": an.name, "position": [p.x, p.y, p.z], "limbs": limbs, "error": err_json(&r) }),
            Target::Position(*p),
        )
    } else {
        let (q, ik) = match &an.target {
            Target::Configuration(q) => (q.clone(), None),
            Target::Position(p) => {
                let opts = IkOptions { from: Some(study.scenario.robot().home.clone()), ..IkOptions::default() };
                let sols = ik::solve(chain, &IkTarget::position(*p), &opts)?;
                let list: Vec<serde_json::Value> = sols
                    .iter()
                    .map(|s| {
                        serde_json::json!({ "q": chain.q_to_file(&s.q), "residual": s.residual, "converged": s.converged })
                    })
                    .collect();
                (sols[0].q.clone(), Some(list))
            }
        };
        let mut v = serde_json::json!({
            "name": an.name,
            "q": chain.q_to_file(&q),
            "pose": pose_report(chain, &q),
            "dexterity": dexterity_report(chain, &q),
        });
        if let Some(list) = ik {
            v["solutions"] = serde_json::Value::Array(list);
        }
        if study.scenario.inputs().dim() > 0 || !study.scenario.inputs().clearances.is_empty() {
            v["error"] = err_json(&serial_error(chain, study.scenario.inputs(), &q, ModelKind::Linear, response)?);
        }
        (v, Target::Configuration(q))
    };
    if !methods.is_empty() && !study.scenario.parameters().is_empty() && study.scenario.limit().is_some() {
        let mut s = settings.clone();
        s.mcs.keep_samples = true;
        let r = reliability::analyze(&study.scenario, &at, methods, &s, &RunContext::new())?;
        let (_, mut results) = pose_out(study, &r);
        // The fuzzy paper's Table III compares the fuzzy method with MCS; the paper does not say
        // how it sampled fuzzy inputs, so a fuzzy study gets MCS under both readings.
        if methods.contains(&Method::Fuzzy) && methods.contains(&Method::Mcs) {
            let mut other = settings.clone();
            other.sample_fuzzy_as = match settings.sample_fuzzy_as {
                SampleFuzzyAs::Triangular => SampleFuzzyAs::Uniform,
                SampleFuzzyAs::Uniform => SampleFuzzyAs::Triangular,
            };
            let r2 =
                reliability::analyze_pose(&study.scenario, r.pose.clone(), &[Method::Mcs], &other, &RunContext::new())?;
            results.extend(pose_out(study, &r2).1);
        }
        let e_max = e_max_file(study, r.response, r.e_max);
        let unit = if r.response == ErrorKind::Rotation { units.angle.symbol() } else { units.length.symbol() };
        for res in &results {
            if let Some(m) = &res.membership {
                let file = format!("analysis{}-membership.png", index + 1);
                crate::commands::figures::membership(m, e_max, res, unit, &dir.file(&file))?;
                figs.push(Figure { file, caption: format!("{}: membership function of the error (fuzzy)", an.name) });
            }
        }
        if let Some(values) = &r.samples {
            let file = format!("analysis{}-histogram.png", index + 1);
            let scaled: Vec<f64> = values.iter().map(|&e| e_max_file(study, r.response, e)).collect();
            let curves: Vec<(String, Vec<(f64, f64)>)> = results
                .iter()
                .filter_map(|m| Some((format!("{} density", m.method), m.error_density.clone()?)))
                .collect();
            crate::commands::figures::histogram(&scaled, e_max, unit, &curves, &dir.file(&file))?;
            figs.push(Figure { file, caption: format!("{}: Monte Carlo histogram of the error", an.name) });
        }
        if study.scenario.parallel_manipulator().is_none() {
            let cloud = reliability::sample_positions(&study.scenario, &r.pose, 5000, s.mcs.seed, s.sample_fuzzy_as)?;
            let file = format!("analysis{}-scatter.png", index + 1);
            let p = r.pose.position;
            crate::commands::figures::scatter(cloud, [p.x, p.y, p.z], units.length.symbol(), &dir.file(&file))?;
            figs.push(Figure { file, caption: format!("{}: end positions in three planes (Monte Carlo)", an.name) });
        }
        v["e_max"] = e_max.into();
        v["results"] = serde_json::to_value(&results)?;
    }
    Ok(v)
}

/// The default output folder of a study: `out/<file stem>/`.
fn default_dir(study: &Path) -> PathBuf {
    let stem = study.file_stem().map_or_else(|| "study".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("out").join(stem)
}

/// The study with every method setting filled in.
fn echo(study: &Study, methods: &[Method], s: &Settings) -> anyhow::Result<String> {
    let mut spec = study.spec.clone();
    spec.methods = Some(MethodsSpec {
        methods: Some(methods.iter().map(|m| m.name().to_owned()).collect()),
        samples: Some(s.mcs.samples),
        seed: Some(s.mcs.seed),
        model: s.model,
        sample_fuzzy_as: Some(s.sample_fuzzy_as),
        optimizer: Some(s.fuzzy.optimizer.to_string()),
        alpha_levels: Some(s.fuzzy.alpha_levels.clone()),
        alpha_cut: Some(s.fuzzy.cut.to_string()),
        target_cov: s.mcs.target_cov,
    });
    let body = toml::to_string(&spec).context("cannot echo the study")?;
    Ok(format!(
        "# The study as run, with every method setting filled in (model absent: each method's default,\n\
         # exact for probabilistic methods and linear for fuzzy).\n{body}"
    ))
}

/// Runs `kinrel run`.
pub fn run(a: &RunArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.study)?;
    let chain = study.scenario.chain();
    let target = a.output.clone().unwrap_or_else(|| default_dir(&a.study));
    let dir = OutDir::create(&target, a.force)?;
    let settings = settings(&study, &MethodArgs::default())?;
    let methods = if study.scenario.limit().is_some() && !study.scenario.parameters().is_empty() {
        study.methods_or_default()
    } else {
        Vec::new()
    };
    let robot = RobotSummary {
        name: chain.name.clone(),
        dof: chain.dof(),
        joints: chain
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| JointSummary {
                name: j.name.clone(),
                kind: j.kind,
                limits: j.limits.map(|(lo, hi)| [chain.value_to_file(i, lo), chain.value_to_file(i, hi)]),
            })
            .collect(),
        length_unit: chain.units.length.symbol(),
        angle_unit: chain.units.angle.symbol(),
    };
    let home = HomeReport {
        pose: pose_report(chain, &study.scenario.robot().home),
        dexterity: dexterity_report(chain, &study.scenario.robot().home),
    };
    let mut figs = Vec::new();
    let mut analyses = Vec::new();
    for (i, an) in study.analyses.iter().enumerate() {
        analyses.push(
            analysis_report(&study, an, i, &methods, &settings, &dir, &mut figs)
                .with_context(|| format!("[[analysis]] `{}`", an.name))?,
        );
    }
    let path = match &study.tool_path {
        Some(p) if !methods.is_empty() => {
            let path_methods: Vec<Method> = methods.iter().copied().filter(|m| *m != Method::Fuzzy).collect();
            let r = reliability::analyze_path(&study.scenario, p, &path_methods, &settings, &RunContext::new())
                .context("[path]")?;
            let v = crate::commands::analyze::path_json(&study, p, &path_methods, &r)?;
            let file = "path-pf.png".to_owned();
            crate::commands::figures::path_pf(&v, &dir.file(&file))?;
            figs.push(Figure {
                file,
                caption: format!("{}: probability of failure at each point, per method", p.name),
            });
            Some(v)
        }
        _ => None,
    };
    let mut maps = Vec::new();
    for m in &study.spec.map {
        let t0 = std::time::Instant::now();
        let metrics: Vec<Metric> = m.metrics.iter().map(|s| s.parse()).collect::<kinrel::Result<_>>()?;
        let plane: Plane = m.plane.parse()?;
        let grid = Grid::new(plane, m.offset, &m.range, m.step, false)?;
        let mut s = settings.clone();
        if let Some(n) = m.samples {
            s.mcs.samples = n;
        }
        let result = compute(&study, grid, metrics.clone(), Shard::WHOLE, &s, true)
            .with_context(|| format!("[[map]] `{}`", m.name))?;
        let csv = format!("{}.csv", m.name);
        write_atomic(&dir.file(&csv), csv_text(plane, &metrics, &result.values).as_bytes())?;
        let mut files = Vec::new();
        if plane != Plane::Xyz && !result.values.is_empty() {
            for f in figures(&study, &result, &dir.file(&format!("{}.png", m.name)), m.log_scale)? {
                let name = f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                figs.push(Figure { file: name.clone(), caption: format!("map `{}`: {}", m.name, name) });
                files.push(name);
            }
        }
        maps.push(MapReport {
            name: m.name.clone(),
            metrics,
            plane,
            offset: m.offset,
            nodes: result.grid.len(),
            reachable: result.values.len(),
            csv,
            figures: files,
            seconds: t0.elapsed().as_secs_f64(),
        });
    }
    let results = Results {
        study: study.path.display().to_string(),
        robot,
        home,
        methods: methods.iter().map(|m| m.name()).collect(),
        analyses,
        path,
        maps,
    };
    write_atomic(&dir.file("results.json"), serde_json::to_string_pretty(&results)?.as_bytes())?;
    write_atomic(&dir.file("study.toml"), echo(&study, &methods, &settings)?.as_bytes())?;
    write_atomic(&dir.file("index.md"), index(&results, &figs).as_bytes())?;
    let target = dir.commit()?;
    if a.common.json {
        return print_json(&results);
    }
    print_summary(&results);
    crate::outln!("wrote {}/ (results.json, index.md, study.toml, {} figures)", target.display(), figs.len());
    Ok(())
}

fn index(r: &Results, figs: &[Figure]) -> String {
    let mut s = format!("# {}\n\nStudy: `{}`\n\n", r.robot.name, r.study);
    let _ = writeln!(s, "- `results.json`: every number of this run");
    let _ = writeln!(s, "- `study.toml`: the study as run, every method setting filled in");
    for m in &r.maps {
        let _ = writeln!(
            s,
            "- `{}`: map `{}` ({} of {} nodes reachable, {:.2} s)",
            m.csv, m.name, m.reachable, m.nodes, m.seconds
        );
    }
    if !r.methods.is_empty() {
        let _ = writeln!(s, "\nMethods: {}", r.methods.join(", "));
    }
    for an in &r.analyses {
        let name = an["name"].as_str().unwrap_or("analysis");
        let _ = writeln!(s, "\n## {name}\n");
        if let Some(results) = an["results"].as_array() {
            let _ = writeln!(s, "| method | pf | alpha_f | alpha_f_linear | e_alpha0 | evaluations | seconds |");
            let _ = writeln!(s, "|---|---|---|---|---|---|---|");
            for res in results {
                let f = |k: &str| res[k].as_f64().map_or_else(String::new, fmt_num);
                let _ = writeln!(
                    s,
                    "| {}{} | {} | {} | {} | {} | {} | {} |",
                    res["method"].as_str().unwrap_or(""),
                    res["sample_fuzzy_as"].as_str().map_or_else(String::new, |s| format!(" ({s})")),
                    f("pf"),
                    f("alpha_f"),
                    f("alpha_f_linear"),
                    f("e_alpha0"),
                    f("evaluations"),
                    f("seconds")
                );
            }
        }
    }
    if !figs.is_empty() {
        let _ = writeln!(s, "\n## Figures\n");
        for f in figs {
            let _ = writeln!(s, "### {}\n\n![{}]({})\n", f.caption, f.caption, f.file);
        }
    }
    s
}

fn print_summary(results: &Results) {
    crate::outln!(
        "{} — {} joints ({} / {})",
        results.robot.name,
        results.robot.dof,
        results.robot.length_unit,
        results.robot.angle_unit
    );
    crate::outln!("home q = {}", fmt_list(&results.home.pose.q));
    crate::outln!("  position = {} {}", fmt_list(&results.home.pose.position), results.robot.length_unit);
    crate::outln!("  dexterity 1/κ(J_t) = {}", fmt_num(results.home.dexterity.dexterity));
    for an in &results.analyses {
        crate::outln!("{}:", an["name"].as_str().unwrap_or("analysis"));
        if let Some(q) = an["q"].as_array() {
            let q: Vec<f64> = q.iter().filter_map(serde_json::Value::as_f64).collect();
            crate::outln!("  q = {}", fmt_list(&q));
        }
        if let Some(e) = an.get("error") {
            crate::outln!(
                "  e_t = {} {}, e_r = {} {} (nominal inputs, linear model)",
                fmt_num(e["e_t"].as_f64().unwrap_or(f64::NAN)),
                results.robot.length_unit,
                fmt_num(e["e_r"].as_f64().unwrap_or(f64::NAN)),
                results.robot.angle_unit
            );
        }
        if let Some(rs) = an["results"].as_array() {
            for r in rs {
                let f = |k: &str| r[k].as_f64().map(fmt_num);
                let mut line = format!("  {:<12}", r["method"].as_str().unwrap_or(""));
                if let Some(v) = f("pf") {
                    line += &format!(" pf = {v}");
                }
                if let Some(v) = f("alpha_f") {
                    line += &format!(" alpha_f = {v}");
                }
                if let Some(v) = f("alpha_f_linear") {
                    line += &format!(" alpha_f_linear = {v}");
                }
                if let Some(v) = f("e_alpha0") {
                    line += &format!(" e_alpha0 = {v}");
                }
                crate::outln!("{line}");
            }
        }
    }
    for m in &results.maps {
        crate::outln!("map {}: {} of {} nodes reachable ({:.2} s)", m.name, m.reachable, m.nodes, m.seconds);
    }
}
