//! `kinrel run`: everything a study asks for, written to a folder: `results.json`, one CSV per
//! `[[map]]`, `sensitivity.json` with a `[sensitivity]` section, figures, the study echoed with
//! every default filled in, and `index.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use kinrel::analysis::output::{AnalysisReport, DexterityReport, PathReport, PoseReport};
use kinrel::analysis::reliability::{self, Method, Settings};
use kinrel::analysis::sensitivity::{SensitivityReport, sensitivity_at};
use kinrel::analysis::workspace::{Metric, Plane, Shard};
use kinrel::propagation::ErrorKind;
use kinrel::reliability::context::RunContext;
use kinrel::reliability::sensitivity::SensitivityOptions;
use kinrel::study::Study;
use kinrel::study::sections::{MethodsSpec, SensitivitySpec};
use serde::Serialize;

use crate::args::{MethodArgs, RunArgs};
use crate::commands::analyze::settings;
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
    /// The joint it follows (URDF `<mimic>`): no variable of its own.
    #[serde(skip_serializing_if = "Option::is_none")]
    mimic: Option<MimicSummary>,
}

/// A coupled joint's master and coupling, file units: `q = multiplier · q_master + offset`.
#[derive(Debug, Serialize)]
struct MimicSummary {
    master: String,
    multiplier: f64,
    offset: f64,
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

/// `results.json`. The analyses and the path are written as JSON values (keys in alphabetical
/// order, as results.json has always had them).
#[derive(Debug, Serialize)]
struct Results {
    study: String,
    robot: RobotSummary,
    home: HomeReport,
    methods: Vec<&'static str>,
    #[serde(serialize_with = "as_json_value")]
    analyses: Vec<AnalysisReport>,
    #[serde(skip_serializing_if = "Option::is_none", serialize_with = "as_json_value")]
    path: Option<PathReport>,
    maps: Vec<MapReport>,
}

/// Serializes `v` as a JSON value: objects with their keys in alphabetical order.
fn as_json_value<T: Serialize, S: serde::Serializer>(v: &T, s: S) -> Result<S::Ok, S::Error> {
    serde_json::to_value(v).map_err(serde::ser::Error::custom)?.serialize(s)
}

/// The sensitivities of one `[[analysis]]` pose in `sensitivity.json`.
#[derive(Debug, Serialize)]
struct SensitivityEntry {
    name: String,
    #[serde(flatten)]
    report: SensitivityReport,
}

/// `sensitivity.json`: the sensitivities at every analysed pose.
#[derive(Debug, Serialize)]
struct SensitivityFile {
    study: String,
    analyses: Vec<SensitivityEntry>,
}

/// A figure written by the run, for the index.
pub struct Figure {
    /// Its file name in the run folder.
    pub file: String,
    /// Its caption.
    pub caption: String,
}

/// The figures of one analysis: the membership function of the fuzzy result, the Monte Carlo
/// histogram with the densities of the moment methods, the cloud of end positions.
fn analysis_figures(
    study: &Study,
    an: &AnalysisReport,
    index: usize,
    dir: &OutDir,
    figs: &mut Vec<Figure>,
) -> anyhow::Result<()> {
    let (Some(results), Some(e_max)) = (&an.results, an.e_max) else { return Ok(()) };
    let units = study.scenario.chain().units;
    let response = study.scenario.limit().map_or(ErrorKind::Translation, |l| l.error);
    let unit = if response == ErrorKind::Rotation { units.angle.symbol() } else { units.length.symbol() };
    for res in results {
        if let Some(m) = &res.membership {
            let file = format!("analysis{}-membership.png", index + 1);
            crate::commands::figures::membership(m, e_max, res, unit, &dir.file(&file))?;
            figs.push(Figure { file, caption: format!("{}: membership function of the error (fuzzy)", an.name) });
        }
    }
    if let Some(values) = &an.samples {
        let file = format!("analysis{}-histogram.png", index + 1);
        let curves: Vec<(String, Vec<(f64, f64)>)> =
            results.iter().filter_map(|m| Some((format!("{} density", m.method), m.error_density.clone()?))).collect();
        crate::commands::figures::histogram(values, e_max, unit, &curves, &dir.file(&file))?;
        figs.push(Figure { file, caption: format!("{}: Monte Carlo histogram of the error", an.name) });
    }
    if let Some(cloud) = &an.cloud {
        let file = format!("analysis{}-scatter.png", index + 1);
        crate::commands::figures::scatter(cloud.clone(), an.nominal_position, units.length.symbol(), &dir.file(&file))?;
        figs.push(Figure { file, caption: format!("{}: end positions in three planes (Monte Carlo)", an.name) });
    }
    Ok(())
}

/// The sensitivities of every analysis (with a `[sensitivity]` section), their bar charts, and
/// the options run (the same at every pose).
fn sensitivities(
    study: &Study,
    settings: &Settings,
    dir: &OutDir,
    figs: &mut Vec<Figure>,
) -> anyhow::Result<Option<(SensitivityFile, SensitivityOptions)>> {
    let Some(request) = &study.sensitivity else { return Ok(None) };
    let mut analyses = Vec::new();
    let mut options = None;
    for (i, an) in study.analyses.iter().enumerate() {
        let r = sensitivity_at(&study.scenario, &an.target, request, settings, &RunContext::new())
            .with_context(|| format!("[sensitivity] at [[analysis]] `{}`", an.name))?;
        let report = r.report(&study.scenario);
        let s = &report.sensitivity;
        if let Some(sobol) = &s.sobol {
            let file = format!("analysis{}-sobol.png", i + 1);
            crate::commands::figures::sobol_inputs(sobol, &dir.file(&file))?;
            figs.push(Figure { file, caption: format!("{}: Sobol' indices of the error per input", an.name) });
            if !sobol.joints.is_empty() || !sobol.groups.is_empty() {
                let file = format!("analysis{}-sobol-groups.png", i + 1);
                crate::commands::figures::sobol_groups(sobol, &dir.file(&file))?;
                figs.push(Figure {
                    file,
                    caption: format!("{}: Sobol' indices of the error per joint and per kind of input", an.name),
                });
            }
        }
        let file = format!("analysis{}-dpf.png", i + 1);
        if crate::commands::figures::dpf_dlnt(s.score.as_ref(), s.form.as_ref(), &dir.file(&file))? {
            figs.push(Figure {
                file,
                caption: format!("{}: change of P_f per relative change of each tolerance, t·∂P_f/∂t", an.name),
            });
        }
        options = Some(r.options);
        analyses.push(SensitivityEntry { name: an.name.clone(), report });
    }
    let file = SensitivityFile { study: study.path.display().to_string(), analyses };
    write_atomic(&dir.file("sensitivity.json"), serde_json::to_string_pretty(&file)?.as_bytes())?;
    Ok(Some((file, options.unwrap_or_else(|| request.options(settings, study.scenario.limit().is_some())))))
}

/// The default output folder of a study: `out/<file stem>/`.
fn default_dir(study: &Path) -> PathBuf {
    let stem = study.file_stem().map_or_else(|| "study".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("out").join(stem)
}

/// The study with every method setting filled in.
fn echo(study: &Study, methods: &[Method], s: &Settings, sens: Option<&SensitivityOptions>) -> anyhow::Result<String> {
    let mut spec = study.spec.clone();
    if let Some(o) = sens {
        spec.sensitivity = Some(SensitivitySpec {
            methods: Some(o.methods.iter().map(|m| m.name().to_owned()).collect()),
            samples: Some(o.sobol.samples),
            bootstrap: Some(o.sobol.bootstrap),
            seed: Some(o.sobol.seed),
        });
    }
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
        verify: Some(s.verify),
        subset_samples: Some(s.subset.samples_per_level),
        subset_sampler: Some(match s.subset.sampler {
            kinrel::reliability::subset::Sampler::Mma => "mma".into(),
            kinrel::reliability::subset::Sampler::Pcn => "pcn".into(),
        }),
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
    let mut settings = settings(&study, &MethodArgs::default())?;
    // `run` checks its approximate methods unless the study says not to.
    settings.verify = study.spec.methods.as_ref().and_then(|m| m.verify).unwrap_or(true);
    let methods = if study.scenario.limit().is_some() && !study.scenario.parameters().is_empty() {
        study.methods_or_default()
    } else {
        Vec::new()
    };
    let robot = RobotSummary {
        name: chain.name.clone(),
        dof: chain.independent_dof(),
        joints: chain
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| JointSummary {
                name: j.name.clone(),
                kind: j.kind,
                limits: j.limits.map(|(lo, hi)| [chain.value_to_file(i, lo), chain.value_to_file(i, hi)]),
                mimic: chain.mimic_of(i).map(|m| MimicSummary {
                    master: chain.joints[m.master].name.clone(),
                    multiplier: chain.value_to_file(i, m.multiplier * chain.value_from_file(m.master, 1.0)),
                    offset: chain.value_to_file(i, m.offset),
                }),
            })
            .collect(),
        length_unit: chain.units.length.symbol(),
        angle_unit: chain.units.angle.symbol(),
    };
    let home = match study.scenario.closed_chain() {
        Some(mech) => HomeReport {
            pose: PoseReport::closed(mech, chain, &mech.home),
            dexterity: mech.dexterity(&mech.home).into(),
        },
        None => HomeReport {
            pose: PoseReport::new(chain, &study.scenario.robot().home),
            dexterity: DexterityReport::new(chain, &study.scenario.robot().home),
        },
    };
    // A map that misses the workspace is refused before any analysis runs (a closed chain's
    // reach is the limbs'; its maps find the workspace node by node).
    if study.scenario.parallel_manipulator().is_none() && study.scenario.closed_chain().is_none() {
        for m in &study.maps {
            if let Some((d, r)) = m.grid.misses_reach(chain) {
                bail!(
                    "[[map]] `{}` misses the workspace: its nearest node is {d:.4} {u} from the base and the robot \
                     reaches at most {r:.4} {u}; check its `range`, `offset` and `plane`",
                    m.name,
                    u = chain.units.length.symbol()
                );
            }
        }
    }
    let mut figs = Vec::new();
    let mut analyses = Vec::new();
    for (i, an) in study.analyses.iter().enumerate() {
        let report = AnalysisReport::new(&study.scenario, &an.name, &an.target, &methods, &settings)
            .with_context(|| format!("[[analysis]] `{}`", an.name))?;
        analysis_figures(&study, &report, i, &dir, &mut figs)?;
        analyses.push(report);
    }
    let sensitivity = sensitivities(&study, &settings, &dir, &mut figs)?;
    let path = match &study.tool_path {
        Some(p) if !methods.is_empty() => {
            let path_methods: Vec<Method> = methods.iter().copied().filter(|m| *m != Method::Fuzzy).collect();
            let r = reliability::analyze_path(&study.scenario, p, &path_methods, &settings, &RunContext::new())
                .context("[path]")?;
            let v = PathReport::new(&study.path.display().to_string(), &study.scenario, p, &path_methods, &r);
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
    for m in &study.maps {
        let t0 = std::time::Instant::now();
        let (grid, metrics, plane) = (m.grid.clone(), m.metrics.clone(), m.grid.plane);
        let mut s = settings.clone();
        if let Some(n) = m.samples {
            s.mcs.samples = n;
        }
        let result = compute(&study, grid, metrics.clone(), Shard::WHOLE, &s, m.orientation, true)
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
            offset: m.grid.offset,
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
    let iso = match &study.iso9283 {
        Some(request) => {
            let out = crate::commands::iso9283::compute(&study, request, &RunContext::new()).context("[iso9283]")?;
            write_atomic(&dir.file("iso9283.json"), serde_json::to_string_pretty(&out)?.as_bytes())?;
            Some(out.report)
        }
        None => None,
    };
    let allocation = crate::commands::design::run_folder_allocation(&study, &settings, &dir, &mut figs)?;
    write_atomic(&dir.file("results.json"), serde_json::to_string_pretty(&results)?.as_bytes())?;
    let (sens_file, sens_options) = sensitivity.map_or((None, None), |(f, o)| (Some(f), Some(o)));
    write_atomic(&dir.file("study.toml"), echo(&study, &methods, &settings, sens_options.as_ref())?.as_bytes())?;
    let mut extras = Vec::new();
    if let Some(f) = &sens_file {
        let mut markdown = String::new();
        for e in &f.analyses {
            sensitivity_table(&mut markdown, e);
        }
        extras.push(Extra {
            file: "sensitivity.json",
            about: "which input matters at each analysed pose (Sobol' indices, ∂P_f/∂t per tolerance)",
            markdown,
        });
    }
    if let Some(iso) = &iso {
        extras.push(Extra {
            file: "iso9283.json",
            about: "ISO 9283 pose accuracy and repeatability from simulation",
            markdown: format!("\n## ISO 9283 from simulation\n\n{}", crate::commands::iso9283::markdown(iso)),
        });
    }
    if let Some(a) = &allocation {
        extras.push(Extra {
            file: "allocation.json",
            about: "the tolerance allocation of [design] at the analysed poses",
            markdown: crate::commands::design::markdown(a),
        });
    }
    write_atomic(&dir.file("index.md"), index(&results, &figs, &extras).as_bytes())?;
    let target = dir.commit()?;
    if a.common.json {
        return print_json(&results);
    }
    print_summary(&results, sens_file.as_ref());
    if let Some(r) = &iso {
        crate::outln!("ISO 9283 ({} robots × {} cycles), written to iso9283.json:", r.robots, r.cycles);
        for p in &r.poses {
            crate::outln!(
                "  {}: AP_P = {} {u}, RP_l = {} {u} (robot 1); population RP_l mean {}, q95 {} {u}",
                p.name,
                fmt_num(p.ap_p),
                fmt_num(p.rp_l),
                fmt_num(p.population.rp_l.mean),
                fmt_num(p.population.rp_l.q95),
                u = r.length_unit
            );
        }
    }
    crate::outln!("wrote {}/ (results.json, index.md, study.toml, {} figures)", target.display(), figs.len());
    Ok(())
}

/// A part of the run folder that a study section asks for (`[sensitivity]`, `[iso9283]`,
/// `[design]`): its file, what the file holds, and its section of `index.md`.
struct Extra {
    file: &'static str,
    about: &'static str,
    markdown: String,
}

/// One line per coupled joint: which joint it follows and how (empty without mimics).
fn mimic_lines(robot: &RobotSummary) -> Vec<String> {
    robot
        .joints
        .iter()
        .filter_map(|j| {
            j.mimic.as_ref().map(|m| {
                format!(
                    "joint `{}` mimics `{}`: q = {} · q_{} + {} (derived, not part of q)",
                    j.name,
                    m.master,
                    fmt_num(m.multiplier),
                    m.master,
                    fmt_num(m.offset)
                )
            })
        })
        .collect()
}

fn index(r: &Results, figs: &[Figure], extras: &[Extra]) -> String {
    let mut s = format!("# {}\n\nStudy: `{}`\n\n", r.robot.name, r.study);
    let mimics = mimic_lines(&r.robot);
    if !mimics.is_empty() {
        for line in &mimics {
            let _ = writeln!(s, "- {line}");
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "- `results.json`: every number of this run");
    let _ = writeln!(s, "- `study.toml`: the study as run, every method setting filled in");
    for m in &r.maps {
        let _ = writeln!(
            s,
            "- `{}`: map `{}` ({} of {} nodes reachable, {:.2} s)",
            m.csv, m.name, m.reachable, m.nodes, m.seconds
        );
    }
    for e in extras {
        let _ = writeln!(s, "- `{}`: {}", e.file, e.about);
    }
    if !r.methods.is_empty() {
        let _ = writeln!(s, "\nMethods: {}", r.methods.join(", "));
    }
    for an in &r.analyses {
        let _ = writeln!(s, "\n## {}\n", an.name);
        if let Some(results) = &an.results {
            let _ = writeln!(s, "| method | pf | alpha_f | alpha_f_linear | e_alpha0 | evaluations | seconds |");
            let _ = writeln!(s, "|---|---|---|---|---|---|---|");
            for res in results {
                let f = |v: Option<f64>| v.map_or_else(String::new, fmt_num);
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} |",
                    crate::output::method_label(res),
                    crate::output::pf_text(res).unwrap_or_default(),
                    f(res.alpha_f),
                    f(res.alpha_f_linear),
                    f(res.e_alpha0),
                    fmt_num(res.evaluations as f64),
                    fmt_num(res.seconds)
                );
            }
            // The verdicts of the approximate methods' checks, as `analyze` prints them (a list:
            // a message may hold a `|`).
            let checked: Vec<_> = results.iter().filter_map(|r| Some((r, r.verification.as_ref()?))).collect();
            if !checked.is_empty() {
                let _ = writeln!(s);
            }
            for (res, v) in checked {
                let _ = writeln!(
                    s,
                    "- {} check ({}): **{}**: {}",
                    crate::output::method_label(res),
                    v.method,
                    v.trust.name(),
                    v.message
                );
            }
        }
    }
    for e in extras {
        s += &e.markdown;
    }
    if !figs.is_empty() {
        let _ = writeln!(s, "\n## Figures\n");
        for f in figs {
            let _ = writeln!(s, "### {}\n\n![{}]({})\n", f.caption, f.caption, f.file);
        }
    }
    s
}

/// The index's table of one pose's sensitivities: per input the Sobol' indices and ∂P_f/∂t.
fn sensitivity_table(s: &mut String, e: &SensitivityEntry) {
    let out = &e.report.sensitivity;
    let _ = writeln!(s, "\n## Sensitivity: {}\n", e.name);
    let _ = writeln!(s, "| input | S_i | S_Ti | ∂P_f/∂t (score) | ∂P_f/∂t (FORM) | tolerance |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    let names: Vec<&str> = match (&out.sobol, &out.score, &out.form) {
        (Some(x), _, _) => x.inputs.iter().map(|i| i.name.as_str()).collect(),
        (None, Some(x), _) => x.inputs.iter().map(|i| i.name.as_str()).collect(),
        (None, None, Some(x)) => x.inputs.iter().map(|i| i.name.as_str()).collect(),
        (None, None, None) => Vec::new(),
    };
    let f = |v: Option<f64>| v.map_or_else(String::new, fmt_num);
    for (k, name) in names.iter().enumerate() {
        let sobol = out.sobol.as_ref().map(|x| &x.inputs[k]);
        let score = out.score.as_ref().map(|x| &x.inputs[k]);
        let form = out.form.as_ref().map(|x| &x.inputs[k]);
        let tolerance = score
            .map(|i| (i.tolerance, i.tolerance_of))
            .or_else(|| form.map(|i| (i.tolerance, i.tolerance_of)))
            .map_or_else(String::new, |(t, of)| format!("{} ({of})", fmt_num(t)));
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {tolerance} |",
            f(sobol.map(|i| i.first_order)),
            f(sobol.map(|i| i.total)),
            score.map_or_else(String::new, |i| i.dpf_dt.map_or_else(|| "n/a".into(), fmt_num)),
            f(form.map(|i| i.dpf_dt)),
        );
    }
    if let Some(x) = &out.sobol {
        let groups: Vec<String> =
            x.joints.iter().chain(&x.groups).map(|g| format!("{} {}", g.name, fmt_num(g.total))).collect();
        if !groups.is_empty() {
            let _ = writeln!(s, "\nGroup total indices: {}.", groups.join(", "));
        }
    }
}

fn print_summary(results: &Results, sens: Option<&SensitivityFile>) {
    let joints = if results.robot.joints.len() == results.robot.dof {
        format!("{} joints", results.robot.dof)
    } else {
        format!("{} joints, {} independent", results.robot.joints.len(), results.robot.dof)
    };
    crate::outln!("{} — {joints} ({} / {})", results.robot.name, results.robot.length_unit, results.robot.angle_unit);
    for line in mimic_lines(&results.robot) {
        crate::outln!("  {line}");
    }
    crate::outln!("home q = {}", fmt_list(&results.home.pose.q));
    crate::outln!("  position = {} {}", fmt_list(&results.home.pose.position), results.robot.length_unit);
    crate::outln!("  dexterity 1/κ(J_t) = {}", fmt_num(results.home.dexterity.dexterity));
    for an in &results.analyses {
        crate::outln!("{}:", an.name);
        if let Some(q) = &an.q {
            crate::outln!("  q = {}", fmt_list(q));
        }
        if let Some(e) = &an.error {
            crate::outln!(
                "  e_t = {} {}, e_r = {} {} (nominal inputs, linear model)",
                fmt_num(e.e_t),
                results.robot.length_unit,
                fmt_num(e.e_r),
                results.robot.angle_unit
            );
        }
        for r in an.results.iter().flatten() {
            let mut line = format!("  {:<12}", crate::output::method_label(r));
            if let Some(pf) = crate::output::pf_text(r) {
                line += &format!(" pf = {pf}");
            }
            for (name, v) in [("alpha_f", r.alpha_f), ("alpha_f_linear", r.alpha_f_linear), ("e_alpha0", r.e_alpha0)] {
                if let Some(v) = v {
                    line += &format!(" {name} = {}", fmt_num(v));
                }
            }
            crate::outln!("{line}");
            if let Some(v) = &r.verification {
                crate::outln!("      check ({}): {}: {}", v.method, v.trust.name(), v.message);
            }
        }
    }
    for e in sens.map(|f| f.analyses.as_slice()).unwrap_or_default() {
        if let Some(top) =
            e.report.sensitivity.sobol.as_ref().and_then(|x| {
                x.inputs.iter().max_by(|a, b| a.total.total_cmp(&b.total)).map(|i| (i.name.clone(), i.total))
            })
        {
            crate::outln!("{}: largest Sobol' total index: {} ({})", e.name, top.0, fmt_num(top.1));
        }
    }
    for m in &results.maps {
        crate::outln!("map {}: {} of {} nodes reachable ({:.2} s)", m.name, m.reachable, m.nodes, m.seconds);
    }
}
