//! The cost of one Monte Carlo sample of the SOFM 6-DOF arm (`examples/sofm-6dof-normal.toml`)
//! at point A (θ̄ = [15.94, −87.43, −2.62, 0, 90.06, 61.68]°, exact model, 12 normal inputs,
//! translation error), split into its two parts as `methods::run_mcs` runs them on one core:
//! drawing the 12 inputs for a chunk of 4096 samples (`SampleBlock::draw`), and the exact model's
//! translation errors on that chunk (`SampleBlock::responses`); then the whole run of 10⁶ samples
//! on the machine's cores. Divide the per-chunk figures by 4096 for a sample.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinrel::analysis::reliability::{Method, model_at, resolve, run_method};
use kinrel::analysis::scenario::Target;
use kinrel::propagation::ModelKind;
use kinrel::reliability::context::RunContext;
use kinrel::reliability::event::{Event, SampleFuzzyAs};
use kinrel::reliability::mcs::{CHUNK, SampleBlock, chunk_rng};
use kinrel::study::Study;

fn mcs(c: &mut Criterion) {
    let s = Study::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sofm-6dof-normal.toml"))
        .expect("example loads");
    let q: Vec<f64> = [15.94f64, -87.43, -2.62, 0.0, 90.06, 61.68].iter().map(|v| v.to_radians()).collect();
    let pose = resolve(&s.scenario, &Target::Configuration(q)).expect("pose resolves");
    let exact = model_at(&s.scenario, &pose, ModelKind::Exact).expect("model builds");
    let limit = s.scenario.limit_or(None).expect("limit");
    let p = Event::new(&exact, s.scenario.parameters(), limit, SampleFuzzyAs::Triangular).expect("event");
    assert_eq!(p.dim(), 12);
    let mut block = SampleBlock::new(p.dim());
    let mut rng = chunk_rng(1, 0);
    let mut out = vec![0.0; CHUNK];
    let mut g = c.benchmark_group("mcs-6dof-normal");
    g.bench_function("draw 12 inputs x 4096 (a chunk)", |b| {
        b.iter(|| {
            block.draw(&mut rng, p.marginals(), CHUNK, |_| true);
            black_box(block.column(0)[0])
        });
    });
    block.draw(&mut rng, p.marginals(), CHUNK, |_| true);
    g.bench_function("exact e_t x 4096 (a chunk)", |b| {
        b.iter(|| {
            block.responses(p.model(), limit.error, &mut out);
            black_box(out[0])
        });
    });
    g.bench_function("draw and exact e_t x 4096 (a chunk)", |b| {
        b.iter(|| {
            block.draw(&mut rng, p.marginals(), CHUNK, |_| true);
            block.responses(p.model(), limit.error, &mut out);
            black_box(out[0])
        });
    });
    g.sample_size(10);
    let mut settings = s.settings.clone();
    settings.mcs.samples = 1_000_000;
    g.bench_function("mcs 1e6 samples, all cores", |b| {
        b.iter(|| {
            let (r, _) =
                run_method(Method::Mcs, &s.scenario, &exact, limit, &settings, &RunContext::new()).expect("runs");
            r.pf
        });
    });
    g.finish();
}

criterion_group!(benches, mcs);
criterion_main!(benches);
