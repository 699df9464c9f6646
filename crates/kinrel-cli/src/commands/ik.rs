//! `kinrel ik`: inverse kinematics, every distinct solution within the joint limits.

use anyhow::{Context, bail};
use kinrel::mechanism::Chain;
use kinrel::mechanism::ik::{self, IkOptions, IkSolution, IkTarget};
use kinrel::se3::rpy;
use serde::Serialize;

use super::fk::{PoseReport, print_pose};
use crate::args::IkArgs;
use crate::output::{fmt_list, fmt_num, print_json};

/// One solution in the JSON document (file units).
#[derive(Debug, Serialize)]
struct SolutionReport {
    /// Joint values, file units.
    q: Vec<f64>,
    /// Position residual, length unit.
    residual: f64,
    /// Rotation residual in the angle unit; null for a position-only target.
    rotation_residual: Option<f64>,
    /// Whether the solution meets the tolerances.
    converged: bool,
}

/// The JSON document of `kinrel ik`.
#[derive(Debug, Serialize)]
struct IkReport {
    /// The first solution's joint values, file units.
    q: Vec<f64>,
    /// Every distinct solution within the limits, the first one first.
    solutions: Vec<SolutionReport>,
    /// Whether the first solution converged.
    converged: bool,
    /// The first solution's position residual, length unit.
    residual: f64,
    /// The pose the first solution reaches, length unit.
    position: [f64; 3],
    /// Its rotation matrix, a list of rows.
    rotation: [[f64; 3]; 3],
    /// Number of starts of the search.
    starts: usize,
    /// Seed of the pseudo-random starts.
    seed: u64,
    /// Length unit.
    length_unit: &'static str,
    /// Angle unit.
    angle_unit: &'static str,
}

/// The target orientation from `--orientation`: roll, pitch, yaw in the angle unit, or a rotation
/// matrix by rows.
fn orientation(chain: &Chain, values: &[f64]) -> anyhow::Result<ik::Orientation> {
    match *values {
        [roll, pitch, yaw] => {
            let a = chain.units.angle;
            Ok(rpy(a.to_rad(roll), a.to_rad(pitch), a.to_rad(yaw)))
        }
        [a, b, c, d, e, f, g, h, i] => {
            ik::orientation_from_matrix([[a, b, c], [d, e, f], [g, h, i]]).context("--orientation")
        }
        _ => bail!(
            "--orientation takes 3 numbers roll,pitch,yaw ({}) or 9 numbers (a rotation matrix by rows), found {}",
            chain.units.angle.symbol(),
            values.len()
        ),
    }
}

fn solution_report(chain: &Chain, s: &IkSolution) -> SolutionReport {
    SolutionReport {
        q: chain.q_to_file(&s.q),
        residual: s.residual,
        rotation_residual: s.rotation_residual.map(|r| chain.units.angle.from_rad(r)),
        converged: s.converged,
    }
}

fn print_table(report: &IkReport, pose: &PoseReport) {
    let n = report.solutions.len();
    crate::outln!(
        "{n} solution{} within the joint limits (starts {}, seed {})",
        if n == 1 { "" } else { "s" },
        report.starts,
        report.seed
    );
    for (i, s) in report.solutions.iter().enumerate() {
        let rot = s
            .rotation_residual
            .map_or_else(String::new, |r| format!(", rotation residual {} {}", fmt_num(r), report.angle_unit));
        crate::outln!(
            "#{:<3} q = {}  residual {} {}{rot}{}",
            i + 1,
            fmt_list(&s.q),
            fmt_num(s.residual),
            report.length_unit,
            if s.converged { "" } else { " (not converged)" }
        );
    }
    crate::outln!("first solution:");
    print_pose(pose);
}

/// Runs `kinrel ik`.
pub fn run(a: &IkArgs) -> anyhow::Result<()> {
    let study = kinrel::study::Study::load(&a.robot)?;
    let chain = study.scenario.chain();
    let p = &a.position.0;
    if p.len() != 3 {
        bail!("--position takes 3 numbers x,y,z ({}), found {}", chain.units.length.symbol(), p.len());
    }
    if let Some(mech) = study.scenario.closed_chain() {
        // Every joint of the closed chain by continuation from home (one assembly branch).
        let rpy = crate::commands::analyze::platform_rpy(&study, a.orientation.as_ref())?;
        let target =
            kinrel::mechanism::closed::PlatformTarget { position: nalgebra::Vector3::new(p[0], p[1], p[2]), rpy };
        let theta = mech.inverse(&target, None)?;
        let pose = PoseReport::closed(mech, chain, &theta);
        return if a.common.json {
            print_json(&pose)
        } else {
            crate::outln!("closed chain: every joint, by continuation from the home configuration");
            print_pose(&pose);
            Ok(())
        };
    }
    let mut target = IkTarget::at([p[0], p[1], p[2]]);
    if let Some(o) = &a.orientation {
        target = target.with_orientation(orientation(chain, &o.0)?);
    }
    let from = a.from.as_ref().map(|f| chain.q_from_file(&f.0)).transpose().context("--from")?;
    let defaults = IkOptions::default();
    let opts = IkOptions {
        starts: a.starts.unwrap_or(defaults.starts),
        seed: a.seed.unwrap_or(defaults.seed),
        from,
        ..defaults
    };
    if opts.starts == 0 {
        bail!("--starts must be at least 1");
    }
    let solutions = ik::solve(chain, &target, &opts)?;
    let first = &solutions[0];
    let pose = PoseReport::new(chain, &first.q);
    let report = IkReport {
        q: pose.q.clone(),
        solutions: solutions.iter().map(|s| solution_report(chain, s)).collect(),
        converged: first.converged,
        residual: first.residual,
        position: pose.position,
        rotation: pose.rotation,
        starts: opts.starts,
        seed: opts.seed,
        length_unit: pose.length_unit,
        angle_unit: pose.angle_unit,
    };
    if a.common.json {
        print_json(&report)
    } else {
        print_table(&report, &pose);
        Ok(())
    }
}
