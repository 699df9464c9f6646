//! `kinrel fk`: forward kinematics.

use anyhow::Context;
use kinrel::study::Study;

use crate::args::FkArgs;
use crate::output::{fmt_list, print_json};

pub use kinrel::analysis::output::PoseReport;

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
    if let Err(e) = chain.check_limits(&q) {
        if a.strict {
            return Err(e).context("--q (--strict)");
        }
        eprintln!("warning: --q: {e}; computed anyway (--strict refuses it)");
    }
    let mut report = PoseReport::new(chain, &q);
    // The values as given, not converted there and back.
    report.q.clone_from(&a.q.0);
    if a.common.json {
        print_json(&report)
    } else {
        print_pose(&report);
        Ok(())
    }
}
