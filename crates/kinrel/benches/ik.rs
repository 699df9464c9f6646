//! Benchmarks of the inverse kinematics: full-pose IK of the SOFM paper's 6-joint arm and
//! position-only IK of the fuzzy paper's 3R arm, one start (the cost per start) and the default
//! multi-start search; the unreachability proof; one row of the crisp error map's grid (Fig. 6,
//! 5 mm), the configurations it needs.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinrel::mechanism::Chain;
use kinrel::mechanism::ik::{self, IkOptions, IkTarget};
use kinrel::study::Study;
use nalgebra::Vector3;

fn example(file: &str) -> Chain {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(file);
    Study::load(&path).expect("example loads").scenario.chain().clone()
}

fn inverse_kinematics(c: &mut Criterion) {
    let arm = example("sofm-6dof-normal.toml");
    let q = arm.q_from_file(&[15.94, -87.43, -2.62, 10.0, 90.06, 61.68]).unwrap();
    let pose = IkTarget::pose(&arm.pose(&q));
    // one start from a warm start 3° per joint away: a converging run
    let near: Vec<f64> = q.iter().map(|v| v + 3f64.to_radians()).collect();
    let one = IkOptions { starts: 1, from: Some(near), ..IkOptions::default() };
    c.bench_function("ik 6-joint full pose, 1 start (warm)", |b| {
        b.iter(|| ik::solve(&arm, black_box(&pose), &one));
    });
    // the default multi-start search: the cost per start is the time divided by the starts
    let defaults = IkOptions::default();
    c.bench_function(&format!("ik 6-joint full pose, {} starts", defaults.starts), |b| {
        b.iter(|| ik::solve(&arm, black_box(&pose), &defaults));
    });

    let three = example("fuzzy-3r.toml");
    let point = IkTarget::at([0.2, 0.0, 0.0]);
    c.bench_function(&format!("ik 3R position, {} starts", defaults.starts), |b| {
        b.iter(|| ik::solve(&three, black_box(&point), &defaults));
    });
    let unreachable = IkTarget::at([-0.2, 0.0, 0.0]);
    c.bench_function(&format!("ik 3R unreachable within limits, {} starts", defaults.starts), |b| {
        b.iter(|| ik::solve(&three, black_box(&unreachable), &defaults));
    });
    c.bench_function("ik 3R unreachability proof, behind the arm", |b| {
        b.iter(|| ik::unreachable_bound(&three, black_box(&unreachable.position), ik::PROOF_BOXES));
    });
    // the row z = 0.05 m of the map grid: 109 nodes, reachable, unreachable and out of reach
    let home = vec![0.0; three.dof()];
    let row: Vec<IkTarget> =
        (0..109).map(|i| IkTarget::position(Vector3::new(-0.27 + 0.005 * f64::from(i), 0.0, 0.05))).collect();
    let warm = IkOptions { from: Some(home), ..IkOptions::default() };
    c.bench_function("ik 3R map row z = 0.05 m (109 nodes, warm start home)", |b| {
        b.iter(|| row.iter().filter(|t| ik::solve(&three, black_box(t), &warm).is_ok()).count());
    });
}

criterion_group!(benches, inverse_kinematics);
criterion_main!(benches);
