//! A robot built in code, analysed at a pose and over a small map: the fuzzy paper's 3R arm
//! (Table I) with a triangular radial clearance at every joint and N(0, 0.01°) actuator errors.
//!
//! `cargo run --release -p kinrel --example in_code`

use kinrel::prelude::*;

fn main() -> kinrel::Result<()> {
    // The arm: modified DH, metres and degrees; the last row is the tool (no joint variable).
    let chain = DhBuilder::new(DhConvention::Modified, Units::M_DEG)
        .name("3R arm")
        .revolute(DhRow::ZERO)
        .limits(-100.0, 90.0)
        .revolute(DhRow { alpha: -90.0, ..DhRow::ZERO })
        .limits(-90.0, 45.0)
        .revolute(DhRow { a: 0.15, d: 0.01, ..DhRow::ZERO })
        .limits(-90.0, 90.0)
        .tool(DhRow { alpha: -90.0, d: 0.10, ..DhRow::ZERO })
        .build()?;
    // Inputs in internal units: radians and the chain's length unit.
    let clearance = Clearance {
        b_xy: Uncertain::triangular(0.0, 0.5e-4, 1e-4)?,
        gamma: Uncertain::uniform(0.0, std::f64::consts::TAU)?,
        ..Clearance::NONE
    };
    let inputs = Inputs::builder(&chain)
        .clearance_all(clearance)?
        .joint_error_all(Uncertain::normal(0.0, 0.01f64.to_radians())?)?
        .build();
    let scenario = Scenario::serial(Robot::new(chain, None)?, inputs)?.with_limit(Limit::translation(1e-4)?);

    // One pose, every probabilistic method (the exact model by default).
    let settings = Settings::default();
    let methods = [Method::Mcs, Method::Fosm, Method::Form, Method::Sofm];
    let at = Target::Position(nalgebra::Vector3::new(0.2, 0.0, 0.0));
    let r = analyze(&scenario, &at, &methods, &settings, &RunContext::new())?;
    println!("at {:?} (q = {:?} rad):", at, r.pose.q.as_deref().unwrap_or_default());
    for m in &r.results {
        println!("  {:<5} pf = {:.4}  ({} evaluations)", m.method, m.pf.unwrap_or(f64::NAN), m.evaluations);
    }

    // A 5 × 5 Pf map in the xz plane: the marginals are fitted once for every node.
    let grid = Grid::new(Plane::Xz, 0.0, &[0.12, 0.24, -0.06, 0.06], 0.03, false)?;
    let mut s = settings;
    s.mcs.samples = 20_000;
    let map = kinrel::analysis::workspace::evaluate(
        &grid,
        Shard::WHOLE,
        |k, p| metrics_at(&scenario, k, p, &[Metric::Pf], &s),
        &|_, _| {},
    )?;
    println!("Pf map, {} of {} nodes reachable:", map.len(), grid.len());
    for node in &map {
        println!("  x = {:5.2} m, z = {:5.2} m: pf = {:.4}", node.coordinates[0], node.coordinates[1], node.values[0]);
    }
    Ok(())
}
