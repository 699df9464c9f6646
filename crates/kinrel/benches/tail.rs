//! Benchmarks of the small-probability methods at point A of the SOFM arm (normal case, exact
//! model) with e_max = 22.51 mm, where Pf ≈ 1.0e-6: importance sampling on FORM's design points
//! and cross-entropy importance sampling to a 10 % CoV, subset simulation (2000 samples a level),
//! SORM, and the verification check; and a Pf map at that limit by importance sampling.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinrel::analysis::reliability::{Method, Settings, model_at, resolve, run_method};
use kinrel::analysis::scenario::Target;
use kinrel::propagation::ModelKind;
use kinrel::reliability::context::RunContext;
use kinrel::reliability::event::Event;
use kinrel::reliability::methods::check_event;
use kinrel::study::Study;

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
}

criterion_group!(benches, tail);
criterion_main!(benches);
