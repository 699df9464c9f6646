//! `kinrel fk`: forward kinematics.

use anyhow::Context;
use kinrel::study::Study;

use crate::args::FkArgs;
use crate::output::{fmt_list, fmt_num, print_json};

pub use kinrel::analysis::output::PoseReport;

/// Prints a pose report as a table.
pub fn print_pose(r: &PoseReport) {
    crate::outln!("q        = {} ({} / {})", fmt_list(&r.q), r.angle_unit, r.length_unit);
    for m in &r.mimic {
        crate::outln!(
            "mimic    {} = {} (derived: {} · {} + {})",
            m.joint,
            fmt_num(m.value),
            fmt_num(m.multiplier),
            m.master,
            fmt_num(m.offset)
        );
    }
    crate::outln!("position = {} {}", fmt_list(&r.position), r.length_unit);
    for (i, row) in r.rotation.iter().enumerate() {
        crate::outln!("{} {}", if i == 0 { "rotation =" } else { "          " }, fmt_list(row));
    }
}

/// Runs `kinrel fk`.
pub fn run(a: &FkArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.robot)?;
    let chain = study.scenario.chain();
    if let Some(mech) = study.scenario.closed_chain() {
        // A closed chain's joint values are its actuators': direct kinematics by the closure.
        if a.q.0.len() != mech.actuated.len() {
            anyhow::bail!(
                "--q: a closed chain takes its {} actuated joints' values ({:?}), found {}",
                mech.actuated.len(),
                mech.actuated.iter().map(|&g| mech.joints[g].name.as_str()).collect::<Vec<_>>(),
                a.q.0.len()
            );
        }
        let act: Vec<f64> = mech.actuated.iter().zip(&a.q.0).map(|(&g, &v)| chain.value_from_file(g, v)).collect();
        let theta = mech.direct(&act, None).context("--q")?;
        let report = PoseReport::closed(mech, chain, &theta);
        return if a.common.json {
            print_json(&report)
        } else {
            print_pose(&report);
            Ok(())
        };
    }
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
