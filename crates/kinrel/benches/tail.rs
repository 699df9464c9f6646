//! Benchmarks of the small-probability methods at point A of the SOFM arm (normal case, exact
//! model) with e_max = 22.51 mm, where Pf ≈ 1.0e-6: importance sampling on FORM's design points
//! and cross-entropy importance sampling to a 10 % CoV, subset simulation (2000 samples a level),
//! SORM, and the verification check (`is` to a 5 % CoV); and a 5 × 5 Pf map round point A at that
//! limit by importance sampling (the `pf_is` metric, 10 % CoV a node).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinrel::analysis::reliability::{Method, Settings, model_at, resolve, run_method};
use kinrel::analysis::scenario::Target;
use kinrel::analysis::workspace::{Grid, Metric, Plane, Shard, evaluate, metrics_at};
use kinrel::propagation::ModelKind;
use kinrel::reliability::context::RunContext;
use kinrel::reliability::event::Event;
use kinrel::reliability::methods::check_event;
use kinrel::study::Study;
use nalgebra::Vector3;

fn load(name: &str) -> Study {
    Study::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)).expect("example loads")
}

fn tail(c: &mut Criterion) {
    let s = load("sofm-6dof-normal.toml");
    let q: Vec<f64> = [15.94f64, -87.43, -2.62, 0.0, 90.06, 61.68].iter().map(|v| v.to_radians()).collect();
    let pose = resolve(&s.scenario, &Target::Configuration(q)).expect("pose");
    let exact = model_at(&s.scenario, &pose, ModelKind::Exact).expect("model");
    let e_max = s.e_max_from_file(22.51).expect("limit");
    let limit = s.scenario.limit_or(Some(e_max)).expect("limit");
    let mut settings = Settings { e_max: Some(e_max), ..s.settings.clone() };
    settings.is.target_cov = 0.1;
    let run = |m: Method| {
        let (r, _) = run_method(m, &s.scenario, &exact, limit, &settings, &RunContext::new()).expect("runs");
        black_box(r.pf)
    };
    let mut g = c.benchmark_group("tail at Pf 1e-6");
    g.sample_size(20);
    g.bench_function("is (FORM mixture) to CoV 0.1", |b| b.iter(|| run(Method::Is)));
    g.bench_function("is-ce to CoV 0.1", |b| b.iter(|| run(Method::IsCe)));
    g.bench_function("subset 2000 a level", |b| b.iter(|| run(Method::Subset)));
    g.bench_function("sorm", |b| b.iter(|| run(Method::Sorm)));
    g.bench_function("form", |b| b.iter(|| run(Method::Form)));
    let marginals = s.scenario.marginals(settings.sample_fuzzy_as).expect("marginals");
    let event = Event::with_marginals(&exact, s.scenario.parameters(), marginals, limit).expect("event");
    g.bench_function("verification check", |b| b.iter(|| black_box(check_event(&event, 1, &RunContext::new()))));
    g.finish();
    // Point A is [350, 100, 645] mm: the xz plane through it, ±20 mm, 10 mm apart.
    let grid = Grid::new(Plane::Xz, 100.0, &[330.0, 370.0, 625.0, 665.0], 10.0, false).expect("grid");
    let mut g = c.benchmark_group("tail map");
    g.sample_size(10);
    g.bench_function("pf_is map 5 x 5 nodes", |b| {
        b.iter(|| {
            let f = |k, p: &Vector3<f64>| metrics_at(&s.scenario, k, p, &[Metric::PfIs], &settings);
            let nodes = evaluate(&grid, Shard::WHOLE, f, &|_, _| {}).expect("map");
            assert_eq!(nodes.len(), 25, "every node is reachable");
            black_box(nodes)
        });
    });
    g.finish();
}

criterion_group!(benches, tail);
criterion_main!(benches);
