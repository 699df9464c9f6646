//! Benchmarks of the kinematic hot paths: forward kinematics and the geometric Jacobian of the
//! SOFM paper's 6-joint arm.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinrel::study::Study;

fn sofm_arm() -> kinrel::mechanism::Chain {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sofm-6dof-normal.toml");
    Study::load(&path).expect("example loads").scenario.chain().clone()
}

fn kinematics(c: &mut Criterion) {
    let chain = sofm_arm();
    let q: Vec<f64> = [15.94f64, -87.43, -2.62, 0.0, 90.06, 61.68].iter().map(|v| v.to_radians()).collect();
    c.bench_function("fk 6-joint", |b| b.iter(|| chain.pose(black_box(&q))));
    let mut jac = nalgebra::Matrix6xX::zeros(6);
    c.bench_function("jacobian 6-joint", |b| b.iter(|| chain.jacobian_into(black_box(&q), &mut jac)));
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
