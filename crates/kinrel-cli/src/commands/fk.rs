//! `kinrel fk`: forward kinematics.

use anyhow::Context;
use kinrel::study::Study;
use serde::Serialize;

use crate::args::FkArgs;
use crate::output::{fmt_list, print_json};

/// The JSON document of `kinrel fk`.
#[derive(Debug, Serialize)]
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

/// Builds the pose report of a chain at `q` (internal units).
pub fn pose_report(chain: &kinrel::mechanism::Chain, q: &[f64]) -> PoseReport {
    let t = chain.pose(q);
    let r = t.rotation.to_rotation_matrix();
    let m = r.matrix();
    let p = t.translation.vector;
    PoseReport {
        q: chain.q_to_file(q),
        position: [p.x, p.y, p.z],
        rotation: [
            [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
            [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
            [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
        ],
        length_unit: chain.units.length.symbol(),
        angle_unit: chain.units.angle.symbol(),
    }
}

/// Prints a pose report as a table.
pub fn print_pose(r: &PoseReport) {
    crate::outln!("q        = {} ({} / {})", fmt_list(&r.q), r.angle_unit, r.length_unit);
    crate::outln!("position = {} {}", fmt_list(&r.position), r.length_unit);
    for (i, row) in r.rotation.iter().enumerate() {
        crate::outln!("{} {}", if i == 0 { "rotation =" } else { "          " }, fmt_list(row));
    }
}

/// Runs `kinrel fk`.
pub fn run(a: &FkArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.robot)?;
    let chain = study.scenario.chain();
    let q = chain.q_from_file(&a.q.0).context("--q")?;
    let report = pose_report(chain, &q);
    if a.common.json {
        print_json(&report)
    } else {
        print_pose(&report);
        Ok(())
    }
}
