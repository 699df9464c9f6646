//! `kinrel run`: everything a study asks for, written to a folder.

use std::path::{Path, PathBuf};

use anyhow::Context;
use kinrel::mechanism::JacobianKind;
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
        let value = match &an.target {
            Target::Configuration(q) => {
                serde_json::json!({ "name": an.name, "pose": pose_report(chain, q), "dexterity": dexterity_report(chain, q) })
            }
            Target::Position(p) => serde_json::json!({ "name": an.name, "position": [p.x, p.y, p.z] }),
        };
        analyses.push(value);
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
    println!("wrote {}", file.display());
    Ok(())
}
