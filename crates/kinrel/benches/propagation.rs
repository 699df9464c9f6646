//! Benchmarks of the pose-error models: the linear (adjoint) model of the fuzzy paper's 3R arm
//! with its 15 clearance parameters and of the SOFM arm with 12 inputs; exact perturbed FK of the
//! SOFM arm (pose error, translation or rotation alone, a batch, the analytic gradient) and of
//! the 3R arm; the polynomial sin_cos against the standard library's.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinrel::propagation::exact::ExactModel;
use kinrel::propagation::linear::LinearModel;
use kinrel::propagation::{ErrorKind, PoseErrorModel};
use kinrel::study::Study;

fn load(name: &str) -> Study {
    Study::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)).expect("example loads")
}

fn propagation(c: &mut Criterion) {
    let s3 = load("fuzzy-3r.toml");
    let q3: Vec<f64> = [-2.866f64, -29.023, -14.280].iter().map(|v| v.to_radians()).collect();
    let lin3 = LinearModel::new(s3.scenario.chain(), s3.scenario.inputs(), &q3).unwrap();
    let x3 = s3.scenario.inputs().nominal();
    assert_eq!(x3.len(), 15);
    c.bench_function("linear dp 3R 15 clearance params (e_t)", |b| {
        b.iter(|| ErrorKind::Translation.of(&lin3.pose_error(black_box(&x3))));
    });

    let s6 = load("sofm-6dof-normal.toml");
    let q6: Vec<f64> = [15.94f64, -87.43, -2.62, 0.0, 90.06, 61.68].iter().map(|v| v.to_radians()).collect();
    let x6: Vec<f64> =
        s6.scenario.inputs().parameters.iter().map(|p| p.value.nominal() + 0.5 * p.value.scale()).collect();
    assert_eq!(x6.len(), 12);
    let lin6 = LinearModel::new(s6.scenario.chain(), s6.scenario.inputs(), &q6).unwrap();
    c.bench_function("linear dp 6-DOF 12 inputs (e_t)", |b| {
        b.iter(|| ErrorKind::Translation.of(&lin6.pose_error(black_box(&x6))));
    });
    let ex6 = ExactModel::new(s6.scenario.chain(), s6.scenario.inputs(), &q6).unwrap();
    c.bench_function("exact perturbed FK 6-DOF 12 inputs (dp)", |b| b.iter(|| ex6.pose_error(black_box(&x6))));
    c.bench_function("exact perturbed pose 6-DOF 12 inputs", |b| b.iter(|| ex6.perturbed_pose(black_box(&x6))));
    c.bench_function("exact translation error 6-DOF 12 inputs (e_t)", |b| {
        b.iter(|| ex6.translation_error(black_box(&x6)).norm());
    });
    c.bench_function("exact rotation error 6-DOF 12 inputs", |b| b.iter(|| ex6.rotation_error(black_box(&x6))));
    c.bench_function("exact dp and jacobian 6-DOF 12 inputs", |b| {
        b.iter(|| ex6.pose_error_and_jacobian(black_box(&x6)));
    });
    // The exact Hessian (one second-order pass) against the 4n = 48 Jacobians of the
    // Richardson-extrapolated differences it replaced.
    let w = kinrel::se3::Twist::new(0.0, 0.0, 0.0, 1.0, -0.5, 0.25);
    c.bench_function("exact hessian 6-DOF 12 inputs (second-order pass)", |b| {
        b.iter(|| ex6.pose_error_hessian(black_box(&x6), &w));
    });
    let s6a = load("sofm-6dof-arbitrary.toml");
    let x6a = s6a.scenario.inputs().nominal();
    let ex6a = ExactModel::new(s6a.scenario.chain(), s6a.scenario.inputs(), &q6).unwrap();
    c.bench_function("exact hessian 6-DOF arbitrary case (second-order pass)", |b| {
        b.iter(|| ex6a.pose_error_hessian(black_box(&x6a), &w));
    });
    let s3x = ExactModel::new(s3.scenario.chain(), s3.scenario.inputs(), &q3).unwrap();
    c.bench_function("exact hessian 3R 15 clearance params (second-order pass)", |b| {
        b.iter(|| s3x.pose_error_hessian(black_box(&x3), &w));
    });

    // A batch of 1024 samples spread over the inputs' scales: the per-sample cost of a Monte
    // Carlo run without the sampling.
    let n = 1024;
    let xs: Vec<f64> = (0..n)
        .flat_map(|k| {
            let t = k as f64 / n as f64;
            s6.scenario.inputs().parameters.iter().enumerate().map(move |(i, p)| {
                let u = ((i as f64 + 1.0) * 7.31 * (t + 0.1)).sin();
                p.value.nominal() + 2.0 * u * p.value.scale()
            })
        })
        .collect();
    let mut out = vec![kinrel::se3::Twist::zeros(); n];
    c.bench_function("exact dp batch of 1024, 6-DOF 12 inputs (per batch)", |b| {
        b.iter(|| ex6.pose_error_batch(black_box(&xs), &mut out));
    });
    let mut out_t = vec![nalgebra::Vector3::zeros(); n];
    c.bench_function("exact translation error batch of 1024, 6-DOF 12 inputs (per batch)", |b| {
        b.iter(|| ex6.translation_error_batch(black_box(&xs), &mut out_t));
    });

    let ex3 = ExactModel::new(s3.scenario.chain(), s3.scenario.inputs(), &q3).unwrap();
    let x3f: Vec<f64> =
        s3.scenario.inputs().parameters.iter().map(|p| p.value.nominal() + 0.5 * p.value.scale()).collect();
    c.bench_function("exact perturbed FK 3R 15 clearance params (dp)", |b| b.iter(|| ex3.pose_error(black_box(&x3f))));
    c.bench_function("exact dp and jacobian 3R 15 clearance params", |b| {
        b.iter(|| ex3.pose_error_and_jacobian(black_box(&x3f)));
    });

    c.bench_function("sin_cos (polynomial, kinrel::se3)", |b| b.iter(|| kinrel::se3::sin_cos(black_box(2.345))));
    c.bench_function("sin_cos (std)", |b| b.iter(|| black_box(2.345f64).sin_cos()));
}

criterion_group!(benches, propagation);
criterion_main!(benches);
