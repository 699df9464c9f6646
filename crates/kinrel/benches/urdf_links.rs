//! Benchmarks of the pose-error models of a URDF robot with link tolerances on its joint
//! origins: the UR5 of examples/ur5-urdf-tolerances.toml (24 inputs: 12 clearance magnitudes, 6
//! joint errors, 6 origin tolerances), linear and exact δp at one pose, against which the same
//! arm's DH study (`propagation` benches) can be read.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinrel::propagation::exact::ExactModel;
use kinrel::propagation::linear::LinearModel;
use kinrel::propagation::{ErrorKind, PoseErrorModel};
use kinrel::study::Study;

fn urdf_links(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/ur5-urdf-tolerances.toml");
    let s = Study::load(&path).expect("example loads");
    let q: Vec<f64> = [10f64, -60.0, 80.0, -20.0, 90.0, 30.0].iter().map(|v| v.to_radians()).collect();
    let x: Vec<f64> =
        s.scenario.inputs().parameters.iter().map(|p| p.value.nominal() + 0.5 * p.value.scale()).collect();
    assert_eq!(x.len(), 24);
    let lin = LinearModel::new(s.scenario.chain(), s.scenario.inputs(), &q).unwrap();
    c.bench_function("linear dp UR5 URDF 24 inputs with origin tolerances (e_t)", |b| {
        b.iter(|| ErrorKind::Translation.of(&lin.pose_error(black_box(&x))));
    });
    let ex = ExactModel::new(s.scenario.chain(), s.scenario.inputs(), &q).unwrap();
    c.bench_function("exact perturbed FK UR5 URDF 24 inputs with origin tolerances (dp)", |b| {
        b.iter(|| ex.pose_error(black_box(&x)));
    });
}

criterion_group!(benches, urdf_links);
criterion_main!(benches);
