//! `kinrel run`: everything a study asks for, written to a folder.

use std::path::{Path, PathBuf};

use anyhow::Context;
use kinrel::analysis::pose::{parallel_error, serial_error};
use kinrel::mechanism::JacobianKind;
use kinrel::mechanism::ik::{self, IkOptions, IkTarget};
use kinrel::propagation::{ErrorKind, ModelKind};
use kinrel::study::{Study, Target};
use serde::Serialize;

use crate::args::RunArgs;
use crate::commands::fk::{PoseReport, pose_report};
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
struct Results {
    study: String,
    robot: RobotSummary,
    home: HomeReport,
    analyses: Vec<serde_json::Value>,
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

/// What `run` reports for one `[[analysis]]`: the configuration (IK of a position: every solution
/// within the limits, the one nearest the home configuration used), its pose and dexterity, and
/// the pose error at the nominal inputs when the study has uncertain inputs.
fn analysis_report(study: &Study, an: &kinrel::study::Analysis) -> anyhow::Result<serde_json::Value> {
    let chain = &study.robot.chain;
    let response = study.limit.map_or(ErrorKind::Translation, |l| l.error);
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
    if let Some(par) = &study.parallel {
        let Target::Position(p) = &an.target else {
            anyhow::bail!("a parallel study's analyses give a platform `position`, not `q`")
        };
        let (r, m) = parallel_error(par, p, ModelKind::Linear, response)?;
        let limbs: Vec<Vec<f64>> = m.configurations.iter().map(|q| par.limb.q_to_file(q)).collect();
        return Ok(
            serde_json::json!({ "name": an.name, "position": [p.x, p.y, p.z], "limbs": limbs, "error": err_json(&r) }),
        );
    }
    let (q, ik) = match &an.target {
        Target::Configuration(q) => (q.clone(), None),
        Target::Position(p) => {
            let opts = IkOptions { from: Some(study.robot.home.clone()), ..IkOptions::default() };
            let sols = ik::solve(chain, &IkTarget::position(*p), &opts)?;
            let list: Vec<serde_json::Value> = sols
                .iter()
                .map(|s| serde_json::json!({ "q": chain.q_to_file(&s.q), "residual": s.residual, "converged": s.converged }))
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
    if study.inputs.dim() > 0 || !study.inputs.clearances.is_empty() {
        v["error"] = err_json(&serial_error(chain, &study.inputs, &q, ModelKind::Linear, response));
    }
    Ok(v)
}

/// The default output folder of a study: `out/<file stem>/`.
fn default_dir(study: &Path) -> PathBuf {
    let stem = study.file_stem().map_or_else(|| "study".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("out").join(stem)
}

/// Runs `kinrel run`.
pub fn run(a: &RunArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.study)?;
    let chain = &study.robot.chain;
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
        pose: pose_report(chain, &study.robot.home),
        dexterity: dexterity_report(chain, &study.robot.home),
    };
    let mut analyses = Vec::new();
    for an in &study.analyses {
        analyses.push(analysis_report(&study, an).with_context(|| format!("[[analysis]] `{}`", an.name))?);
    }
    let results = Results { study: study.path.display().to_string(), robot, home, analyses };
    let dir = a.output.clone().unwrap_or_else(|| default_dir(&a.study));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let file = dir.join("results.json");
    std::fs::write(&file, serde_json::to_string_pretty(&results)?)
        .with_context(|| format!("cannot write {}", file.display()))?;
    if a.common.json {
        return print_json(&results);
    }
    println!(
        "{} — {} joints ({} / {})",
        results.robot.name, results.robot.dof, results.robot.length_unit, results.robot.angle_unit
    );
    println!("home q = {}", fmt_list(&results.home.pose.q));
    println!("  position = {} {}", fmt_list(&results.home.pose.position), results.robot.length_unit);
    println!("  dexterity 1/κ(J_t) = {}", fmt_num(results.home.dexterity.dexterity));
    for an in &results.analyses {
        println!("{}:", an["name"].as_str().unwrap_or("analysis"));
        if let Some(q) = an["q"].as_array() {
            let q: Vec<f64> = q.iter().filter_map(serde_json::Value::as_f64).collect();
            println!("  q = {}", fmt_list(&q));
        }
        if let Some(e) = an.get("error") {
            println!(
                "  e_t = {} {}, e_r = {} {} (nominal inputs, linear model)",
                fmt_num(e["e_t"].as_f64().unwrap_or(f64::NAN)),
                results.robot.length_unit,
                fmt_num(e["e_r"].as_f64().unwrap_or(f64::NAN)),
                results.robot.angle_unit
            );
        }
    }
    println!("wrote {}", file.display());
    Ok(())
}
