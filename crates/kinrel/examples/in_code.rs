//! A robot built in code, analysed at a pose and over a small map: a SCARA arm (standard DH, mm
//! and degrees) with radial clearances in its two shoulder joints, actuator errors on every
//! joint and machining tolerances of its two link lengths.
//!
//! `cargo run --release -p kinrel --example in_code`

use kinrel::prelude::*;

fn main() -> kinrel::Result<()> {
    // The arm: two revolute joints in the horizontal plane, a vertical prismatic quill, a wrist.
    let chain = DhBuilder::new(DhConvention::Standard, Units::MM_DEG)
        .name("SCARA")
        .revolute(DhRow { a: 350.0, d: 400.0, ..DhRow::ZERO })
        .limits(-150.0, 150.0)
        .revolute(DhRow { a: 300.0, alpha: 180.0, ..DhRow::ZERO })
        .limits(-145.0, 145.0)
        .prismatic(DhRow::ZERO)
        .limits(0.0, 200.0)
        .revolute(DhRow { d: 50.0, ..DhRow::ZERO })
        .build()?;
    // Inputs in internal units (radians, millimetres): a radial play of up to 20 µm in any direction
    // at the shoulder and the elbow, 0.005° actuator errors, 10 µm link-length tolerances.
    let play = Clearance {
        b_xy: Uncertain::triangular(0.0, 0.01, 0.02)?,
        gamma: Uncertain::uniform(0.0, std::f64::consts::TAU)?,
        ..Clearance::NONE
    };
    let inputs = Inputs::builder(&chain)
        .clearance(0, play)?
        .clearance(1, play)?
        .joint_error_all(Uncertain::normal(0.0, 0.005f64.to_radians())?)?
        .joint_error(2, Uncertain::normal(0.0, 0.02)?)? // the quill's error is a length
        .link_error("a1", Uncertain::normal(0.0, 0.01)?)?
        .link_error("a2", Uncertain::normal(0.0, 0.01)?)?
        .build();
    let scenario = Scenario::serial(Robot::new(chain, None)?, inputs)?.with_limit(Limit::translation(0.08)?);

    // One pose, each probabilistic method (the exact model by default); a method that cannot
    // answer here says why.
    let settings = Settings::default();
    let at = Target::Position(nalgebra::Vector3::new(450.0, 200.0, 300.0));
    for m in [Method::Mcs, Method::Fosm, Method::Form, Method::Sofm] {
        match analyze(&scenario, &at, &[m], &settings, &RunContext::new()) {
            Ok(r) => {
                let res = &r.results[0];
                println!("{:<5} pf = {:.4}  ({} evaluations)", res.method, res.pf.unwrap_or(f64::NAN), res.evaluations);
            }
            Err(e) => println!("{:<5} {e}", m.name()),
        }
    }

    // A Pf map of the xy plane at z = 300 mm: the marginals are fitted once for every node.
    let grid = Grid::new(Plane::Xy, 300.0, &[200.0, 600.0, -200.0, 200.0], 100.0, false)?;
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
        println!("  x = {:4} mm, y = {:4} mm: pf = {:.4}", node.coordinates[0], node.coordinates[1], node.values[0]);
    }
    Ok(())
}
