//! Benchmarks of closed chains by their loop closure, on the Delta of examples/delta.toml at the
//! platform position (100, 50, −900) mm (69 inputs: clearances of its 15 joints, 3 actuator errors,
//! 6 arm-length tolerances) and the Stewart platform of examples/stewart.toml at (80, −40, 760) mm:
//! the linear closure model's error of one sample, the exact closure solved for one sample (one
//! core, and 65536 samples on all cores: the throughput a sample), Monte
//! Carlo of 1e5 exact samples (both cores), and an error map of 101 × 101 nodes over the Delta's
//! picking plane (all reachable).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinrel::analysis::reliability::{Method, analyze, model_at, resolve};
use kinrel::analysis::scenario::Target;
use kinrel::analysis::workspace::{Grid, Metric, Plane, Shard, evaluate, metrics_at};
use kinrel::propagation::{ModelKind, PoseErrorModel};
use kinrel::reliability::context::RunContext;
use kinrel::study::Study;
use nalgebra::Vector3;

fn load(name: &str) -> Study {
    Study::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)).expect("example loads")
}

fn closure(c: &mut Criterion) {
    let mut g = c.benchmark_group("closure");
    for (name, p) in [("delta", Vector3::new(100.0, 50.0, -900.0)), ("stewart", Vector3::new(80.0, -40.0, 760.0))] {
        let s = load(&format!("{name}.toml"));
        let pose = resolve(&s.scenario, &Target::Position(p)).expect("pose");
        let lin = model_at(&s.scenario, &pose, ModelKind::Linear).expect("model");
        let ex = model_at(&s.scenario, &pose, ModelKind::Exact).expect("model");
        // 64 samples inside the inputs' supports, cycled.
        let marginals = s.scenario.marginals(s.settings.sample_fuzzy_as).expect("marginals");
        let xs: Vec<Vec<f64>> = (0..64)
            .map(|k| {
                marginals
                    .iter()
                    .enumerate()
                    .map(|(i, m)| m.quantile(((k * 7 + i * 13) % 61) as f64 / 61.0 + 0.008))
                    .collect()
            })
            .collect();
        let mut k = 0;
        g.bench_function(format!("{name}: linear error, one sample"), |b| {
            b.iter(|| {
                k = (k + 1) % xs.len();
                black_box(lin.pose_error(&xs[k]))
            });
        });
        g.bench_function(format!("{name}: exact closure solve, one sample"), |b| {
            b.iter(|| {
                k = (k + 1) % xs.len();
                black_box(ex.pose_error(&xs[k]))
            });
        });
        // The same evaluations on both cores (the goals are per sample on 2 cores): 65536
        // samples a pass, one part a core (the spawns amortised); the figure divided by 65536 is the
        // time a sample.
        let many: Vec<&Vec<f64>> = (0..65536).map(|k| &xs[k % xs.len()]).collect();
        for (what, m) in [("linear error", &lin), ("exact closure solve", &ex)] {
            g.bench_function(format!("{name}: {what}, 65536 samples on all cores"), |b| {
                let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
                b.iter(|| {
                    std::thread::scope(|sc| {
                        let parts: Vec<_> = many
                            .chunks(many.len().div_ceil(cores))
                            .map(|part| sc.spawn(move || part.iter().map(|x| m.pose_error(x)[5]).sum::<f64>()))
                            .collect();
                        black_box(parts.into_iter().map(|h| h.join().expect("joins")).sum::<f64>())
                    })
                });
            });
        }
        g.bench_function(format!("{name}: IK and both models at one pose"), |b| {
            b.iter(|| {
                let pose = resolve(&s.scenario, &Target::Position(p)).expect("pose");
                black_box((
                    model_at(&s.scenario, &pose, ModelKind::Linear),
                    model_at(&s.scenario, &pose, ModelKind::Exact),
                ))
            });
        });
    }
    g.sample_size(10);
    let s = load("delta.toml");
    let mut settings = s.settings.clone();
    settings.mcs.samples = 100_000;
    let at = Target::Position(Vector3::new(100.0, 50.0, -900.0));
    g.bench_function("delta: MCS 1e5 exact samples", |b| {
        b.iter(|| black_box(analyze(&s.scenario, &at, &[Method::Mcs], &settings, &RunContext::new()).expect("runs")));
    });
    let grid = Grid::new(Plane::Xy, -900.0, &[-350.0, 350.0], 7.0, false).expect("grid");
    g.bench_function("delta: error map 101 x 101 nodes", |b| {
        b.iter(|| {
            let f = |k, p: &Vector3<f64>| metrics_at(&s.scenario, k, p, &[Metric::Error], &s.settings);
            black_box(evaluate(&grid, Shard::WHOLE, f, &|_, _| {}).expect("map"))
        });
    });
    g.finish();
}

criterion_group!(benches, closure);
criterion_main!(benches);
