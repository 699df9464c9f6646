//! Benchmarks of the reliability methods at the papers' poses: Monte Carlo of the SOFM 6-DOF arm
//! (exact model, 10⁶ samples, both cores), FORM and SOFM there, and their building blocks (the
//! inputs' sampling, Johnson fits and central moments, the maximum-entropy fit); the fuzzy method
//! on the 3R arm at [0.2, 0, 0] (certified e_α0 alone, the whole membership, the paper's DE,
//! the α_f-only run of maps) and on the CPM at its reference pose.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinrel::analysis::reliability::{Method, Settings, model_at, resolve, run_method};
use kinrel::analysis::scenario::Target;
use kinrel::optimize::Goal;
use kinrel::optimize::de::{DeSettings, differential_evolution};
use kinrel::propagation::ModelKind;
use kinrel::propagation::PointModel;
use kinrel::propagation::PoseErrorModel;
use kinrel::random::Stream;
use kinrel::reliability::context::RunContext;
use kinrel::reliability::event::{Event, SampleFuzzyAs};
use kinrel::reliability::fuzzy::{OptimizerKind, alpha_box, fuzzy_inputs};
use kinrel::reliability::mcs::{self, CHUNK, chunk_rng};
use kinrel::study::Study;
use kinrel::uncertainty::distribution::{Distribution, MomentFamily};
use kinrel::uncertainty::fuzzy::CutReading;
use kinrel::uncertainty::johnson::Johnson;
use kinrel::uncertainty::maxent::MaxEntropy;
use nalgebra::Vector3;

fn load(name: &str) -> Study {
    Study::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)).expect("example loads")
}

fn model(study: &Study, at: &Target, kind: ModelKind) -> PointModel {
    let pose = resolve(&study.scenario, at).expect("pose resolves");
    model_at(&study.scenario, &pose, kind).expect("model builds")
}

fn run(method: Method, study: &Study, m: &PointModel, settings: &Settings) -> f64 {
    let limit = study.scenario.limit_or(None).expect("limit");
    let (r, _) = run_method(method, &study.scenario, m, limit, settings, &RunContext::new()).expect("method runs");
    r.pf.or(r.alpha_f).unwrap_or(f64::NAN)
}

fn sofm_arm(c: &mut Criterion) {
    let s = load("sofm-6dof-arbitrary.toml");
    let q: Vec<f64> = [15.94f64, -87.43, -2.62, 0.0, 90.06, 61.68].iter().map(|v| v.to_radians()).collect();
    let at = Target::Configuration(q);
    let exact = model(&s, &at, ModelKind::Exact);
    let mut settings = s.settings.clone();
    settings.mcs.samples = 1_000_000;
    let mut g = c.benchmark_group("sofm-6dof");
    g.sample_size(10);
    g.bench_function("mcs exact 1e6 samples", |b| b.iter(|| run(Method::Mcs, &s, &exact, &settings)));
    g.finish();
    c.bench_function("sofm-6dof form", |b| b.iter(|| run(Method::Form, &s, &exact, &settings)));
    c.bench_function("sofm-6dof sofm", |b| b.iter(|| run(Method::Sofm, &s, &exact, &settings)));

    let limit = s.scenario.limit_or(None).expect("limit");
    let p = Event::new(&exact, s.scenario.parameters(), limit, SampleFuzzyAs::Triangular).expect("event");
    let mut x = vec![0.0; p.dim()];
    let mut rng = chunk_rng(1, 0);
    c.bench_function("sofm-6dof sample 12 inputs", |b| {
        b.iter(|| {
            for (xi, m) in x.iter_mut().zip(p.marginals().iter()) {
                *xi = m.sample(&mut rng);
            }
            black_box(x[0])
        });
    });
    c.bench_function("sofm-6dof sample and exact e_t", |b| {
        b.iter(|| {
            for (xi, m) in x.iter_mut().zip(p.marginals().iter()) {
                *xi = m.sample(&mut rng);
            }
            p.response_at(black_box(&x))
        });
    });
    // The block form of the same simulation (what `methods::run_mcs` can use): each input drawn
    // for the whole chunk with `sample_into`, then the model per sample.
    let d = p.dim();
    let opts = settings.mcs;
    // Sub-blocks of 256 samples keep the columns (12 × 2 KiB) in the first-level cache.
    let block = |rng: &mut Stream, st: &mut (Vec<f64>, Vec<f64>), out: &mut [f64]| {
        let (cols, x) = st;
        for part in out.chunks_mut(256) {
            let n = part.len();
            cols.resize(d * n, 0.0);
            for (k, m) in p.marginals().iter().enumerate() {
                m.sample_into(rng, &mut cols[k * n..(k + 1) * n]);
            }
            for (i, e) in part.iter_mut().enumerate() {
                for (k, xk) in x.iter_mut().enumerate() {
                    *xk = cols[k * n + i];
                }
                *e = p.response_at(x);
            }
        }
    };
    let mut g = c.benchmark_group("sofm-6dof");
    g.sample_size(10);
    g.bench_function("mcs exact 1e6 samples, block sampling", |b| {
        b.iter(|| {
            mcs::run_blocks(&opts, limit.e_max, || (Vec::new(), vec![0.0; d]), block, &RunContext::new())
                .expect("runs")
                .pf
        });
    });
    g.finish();
    let mut cols = vec![0.0; d * CHUNK];
    c.bench_function("sofm-6dof sample 12 inputs x 4096, block", |b| {
        b.iter(|| {
            for (k, m) in p.marginals().iter().enumerate() {
                m.sample_into(&mut rng, &mut cols[k * CHUNK..(k + 1) * CHUNK]);
            }
            black_box(cols[0])
        });
    });
    let sd = 0.5f64.to_radians();
    c.bench_function("johnson fit + central moments (joint error)", |b| {
        b.iter(|| {
            Distribution::from_moments(0.0, black_box(sd), 0.45, 4.36, MomentFamily::Johnson)
                .expect("fit")
                .central_moments()
        });
    });
    // The normal case's surrogate at point A lies in the SB region (`pf_johnson`).
    c.bench_function("johnson SB fit (skewness -2.206, kurtosis 10.754)", |b| {
        b.iter(|| Johnson::fit(0.0, 1.0, black_box(-2.206), 10.754).map_or(f64::NAN, |j| j.cdf(0.7)));
    });
    c.bench_function("max-entropy fit (skewness 0.5, kurtosis 3.5)", |b| {
        b.iter(|| MaxEntropy::fit(0.0, 1.0, black_box(0.5), 3.5).map_or(f64::NAN, |m| m.cdf(-1.0)));
    });
    // The SOFM arm's surrogate at point A (bimodal solution, found by continuation).
    c.bench_function("max-entropy fit (skewness -4.3, kurtosis 50.9)", |b| {
        b.iter(|| MaxEntropy::fit(0.0, 1.0, black_box(-4.3), 50.9).map_or(f64::NAN, |m| m.cdf(0.7)));
    });
}

fn fuzzy(c: &mut Criterion) {
    let s = load("fuzzy-3r.toml");
    let at = Target::Position(Vector3::new(0.2, 0.0, 0.0));
    let lin = model(&s, &at, ModelKind::Linear);
    let settings = s.settings.clone();
    c.bench_function("fuzzy-3r certified full membership", |b| b.iter(|| run(Method::Fuzzy, &s, &lin, &settings)));
    let mut only0 = settings.clone();
    only0.fuzzy.alpha_levels = vec![0.0];
    c.bench_function("fuzzy-3r certified levels 0 and 1", |b| b.iter(|| run(Method::Fuzzy, &s, &lin, &only0)));
    let mut right = settings.clone();
    right.fuzzy.left_branch = false;
    c.bench_function("fuzzy-3r certified right branch only (alpha_f maps)", |b| {
        b.iter(|| run(Method::Fuzzy, &s, &lin, &right));
    });
    let mut map = right.clone();
    map.fuzzy.alpha_levels = vec![0.0];
    c.bench_function("fuzzy-3r certified right branch, levels 0 and 1 (alpha_f maps)", |b| {
        b.iter(|| run(Method::Fuzzy, &s, &lin, &map));
    });
    let mut paper = settings.clone();
    paper.fuzzy.optimizer = OptimizerKind::DePaper;
    paper.fuzzy.alpha_levels = vec![0.0];
    c.bench_function("fuzzy-3r de-paper levels 0 and 1", |b| b.iter(|| run(Method::Fuzzy, &s, &lin, &paper)));
    // One DE run with the paper's settings (NP = 5·15 = 75, 40 generations: 3075 evaluations),
    // the α = 0 maximum of the error over the literal cut box.
    let PointModel::Linear(linear) = &lin else { unreachable!("the 3R is serial") };
    let (numbers, magnitude) = fuzzy_inputs(s.scenario.parameters()).expect("fuzzy inputs");
    let (lo, hi) = alpha_box(&numbers, &magnitude, 0.0, CutReading::Literal).expect("cut");
    let response = s.scenario.limit_or(None).expect("limit").error;
    let f = |x: &[f64]| response.of(&linear.pose_error(x));
    let de = DeSettings::paper(lo.len());
    c.bench_function("fuzzy-3r one DE run, the paper's settings (alpha = 0 maximum)", |b| {
        b.iter(|| differential_evolution(&f, &lo, &hi, Goal::Maximize, &de, &[], black_box(1)).expect("de").value);
    });

    let cpm = load("fuzzy-cpm.toml");
    let at = Target::Position(Vector3::new(0.069, 0.089, 0.089));
    let m = model(&cpm, &at, ModelKind::Linear);
    let settings = cpm.settings.clone();
    let mut g = c.benchmark_group("fuzzy-cpm");
    g.sample_size(10);
    g.bench_function("default search full membership", |b| b.iter(|| run(Method::Fuzzy, &cpm, &m, &settings)));
    // The certified route of the linear parallel model, called directly (the same options as
    // the default command: 11 levels, both branches, the α_f crossing).
    let PointModel::Parallel(pm) = &m else { unreachable!("the CPM is a parallel study") };
    let kinrel::reliability::event::Limit { error: response, e_max } = cpm.scenario.limit_or(None).expect("limit");
    let opts = kinrel::reliability::fuzzy::FuzzyOptions { e_max, response, ..settings.fuzzy.clone() };
    g.bench_function("certified full membership (fuzzy_parallel)", |b| {
        b.iter(|| {
            kinrel::reliability::fuzzy::fuzzy_parallel(pm, cpm.scenario.parameters(), &opts)
                .expect("fuzzy runs")
                .alpha_f
        });
    });
    g.finish();
}

criterion_group!(benches, sofm_arm, fuzzy);
criterion_main!(benches);
