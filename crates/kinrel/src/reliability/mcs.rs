//! Crude Monte Carlo simulation (SOFM paper Eq. 10: `P_f = N_f / N`), parallel and deterministic.
//!
//! Samples are drawn in chunks of [`CHUNK`]; chunk `k` uses its own stream
//! [`Stream::new(seed, k)`](Stream::new) (two xoshiro256++ lanes seeded from ChaCha8 stream `k`),
//! so the same seed gives the same bits
//! whatever the number of threads: chunks are independent and their counts (integers) and
//! exported samples (in chunk order) are combined in order. Chunks run in waves so that running
//! estimates, a target coefficient of variation and progress reporting are possible. The failure
//! counter starts at 0 (the fuzzy paper's counter starts at 1, a `+1/N` bias; CONVENTIONS.md).

use nalgebra::Vector3;

use super::context::RunContext;
use crate::error::{Result, invalid};
use crate::par::prelude::*;
use crate::propagation::{ErrorKind, PoseErrorModel};
use crate::random::Stream;
use crate::uncertainty::distribution::Distribution;

/// Samples per chunk (one random stream each).
pub const CHUNK: usize = 4096;

/// Chunks per wave: running estimates are updated and the stopping rule checked once a wave.
pub const WAVE: usize = 64;

/// The most samples one run takes (10¹¹, about an hour on a workstation at ~100 ns a sample a
/// core; P_f down to ~10⁻⁹ at a CoV of 0.1): more is refused up front, naming the limit.
pub const MAX_SAMPLES: u64 = 100_000_000_000;

/// The most samples whose responses a run keeps (`keep_samples`): 2²⁸ responses are 2 GiB.
pub const MAX_KEPT_SAMPLES: u64 = 1 << 28;

/// Chunks run in one parallel pass without a stopping rule are taken in segments of this many
/// (a whole number of waves), so the per-chunk counts held at once stay bounded (streamed):
/// the order of the counts, hence every result bit, is the same as one pass over all chunks.
pub(crate) const SEGMENT: u64 = 256 * WAVE as u64;

/// The 97.5 % standard normal quantile, for 95 % intervals.
pub const Z975: f64 = 1.959_963_984_540_054;

/// Monte Carlo settings.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct McsOptions {
    /// Number of samples (exactly, unless `target_cov` is set).
    pub samples: u64,
    /// Seed of the random streams.
    pub seed: u64,
    /// With a target: stop after the first wave whose CoV of `P_f` is ≤ this (needs failures),
    /// or at `samples`, whichever comes first.
    pub target_cov: Option<f64>,
    /// Keep the response of every sample (for histograms).
    pub keep_samples: bool,
}

impl Default for McsOptions {
    fn default() -> Self {
        Self { samples: 100_000, seed: 1, target_cov: None, keep_samples: false }
    }
}

/// A Monte Carlo estimate of a failure probability. Two estimates are equal when their numbers
/// are: the time a run took is not part of its estimate.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct McsResult {
    /// `N_f / N`.
    pub pf: f64,
    /// Wilson score 95 % interval of `P_f`.
    pub pf_ci95: [f64; 2],
    /// Coefficient of variation of the estimate, `√((1 − p)/(N p))` (infinite when no failure).
    pub cov: f64,
    /// Samples drawn, N.
    pub samples: u64,
    /// Failed samples, N_f.
    pub failures: u64,
    /// `(N, P_f)` after each wave: the running estimate.
    pub running: Vec<(u64, f64)>,
    /// The response of every sample, in sample order, when asked for.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub values: Option<Vec<f64>>,
    /// Wall-clock seconds of the run.
    pub seconds: f64,
}

impl PartialEq for McsResult {
    fn eq(&self, o: &Self) -> bool {
        (self.pf, self.pf_ci95, self.cov, self.samples, self.failures, &self.running, &self.values)
            == (o.pf, o.pf_ci95, o.cov, o.samples, o.failures, &o.running, &o.values)
    }
}

impl McsResult {
    /// The estimate from `failures` of `samples` (no running estimates, no kept responses).
    pub fn from_counts(failures: u64, samples: u64) -> Self {
        Self {
            pf: failures as f64 / samples as f64,
            pf_ci95: wilson_interval(failures, samples, Z975),
            cov: cov(failures, samples),
            samples,
            failures,
            running: Vec::new(),
            values: None,
            seconds: 0.0,
        }
    }
}

/// The Wilson score interval of a binomial proportion (Wilson 1927), at `z` standard deviations.
pub fn wilson_interval(failures: u64, n: u64, z: f64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let n = n as f64;
    let p = failures as f64 / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let lo = if failures == 0 { 0.0 } else { (centre - half).max(0.0) };
    let hi = if p == 1.0 { 1.0 } else { (centre + half).min(1.0) };
    [lo, hi]
}

/// The random stream of chunk `k`.
pub fn chunk_rng(seed: u64, k: u64) -> Stream {
    Stream::new(seed, k)
}

/// Runs a Monte Carlo simulation of `fails`.
///
/// `init` makes one scratch state per chunk (e.g. a buffer for x); `sample(rng, state)` draws one
/// sample and returns its response `e`; a sample fails when `e > e_max`. `ctx` hears the progress
/// after each wave and may cancel between chunks.
pub fn run<S: Send, I, F>(opts: &McsOptions, e_max: f64, init: I, sample: F, ctx: &RunContext) -> Result<McsResult>
where
    I: Fn() -> S + Sync,
    F: Fn(&mut Stream, &mut S) -> f64 + Sync,
{
    let block = |rng: &mut Stream, state: &mut S, out: &mut [f64]| {
        for e in out.iter_mut() {
            *e = sample(rng, state);
        }
    };
    run_blocks(opts, e_max, init, block, ctx)
}

/// Runs a Monte Carlo simulation chunk by chunk: `block(rng, state, out)` draws `out.len()`
/// (≤ [`CHUNK`]) samples from the chunk's stream and writes their responses to `out`, in
/// sample order. This lets a caller draw each input for the whole block at once (one
/// distribution dispatch per block, transforms in tight loops: see
/// [`crate::uncertainty::distribution::Distribution::sample_into`]) and evaluate the model on the
/// block. Same streams, counting, stopping rule and determinism as [`run`] (which is this with
/// one sample at a time).
pub fn run_blocks<S: Send, I, F>(
    opts: &McsOptions,
    e_max: f64,
    init: I,
    block: F,
    ctx: &RunContext,
) -> Result<McsResult>
where
    I: Fn() -> S + Sync,
    F: Fn(&mut Stream, &mut S, &mut [f64]) + Sync,
{
    if opts.samples == 0 {
        return Err(invalid("samples", "the number of Monte Carlo samples must be at least 1"));
    }
    check_samples(opts.samples)?;
    if opts.keep_samples && opts.samples > MAX_KEPT_SAMPLES {
        return Err(invalid(
            "samples",
            format!(
                "keeping the responses of {} samples needs {:.1} GiB, more than the {MAX_KEPT_SAMPLES} samples \
                 ({} GiB) a run keeps: give fewer samples, or drop the option that keeps them \
                 (--export-samples, a histogram, target_pf)",
                opts.samples,
                opts.samples as f64 * 8.0 / f64::from(1u32 << 30),
                (MAX_KEPT_SAMPLES * 8) >> 30
            ),
        ));
    }
    if let Some(c) = opts.target_cov
        && !(c > 0.0 && c.is_finite())
    {
        return Err(invalid("target_cov", format!("{c} must be a positive number, e.g. 0.05")));
    }
    let t0 = std::time::Instant::now();
    let total = opts.samples;
    let chunks = total.div_ceil(CHUNK as u64);
    let (mut failures, mut done, mut next) = (0u64, 0u64, 0u64);
    let mut running = Vec::new();
    let mut values = opts.keep_samples.then(Vec::new);
    let mut non_finite = 0u64;
    let pool: std::sync::Mutex<Vec<(S, Vec<f64>)>> = std::sync::Mutex::new(Vec::new());
    let chunk = |k: u64| {
        if ctx.is_cancelled() {
            return (0, 0, 0, Vec::new());
        }
        // Scratch (the caller's state and the response buffer) comes from the pool and goes
        // back after the chunk: made about once per thread and run, not per split of the
        // parallel iterator. It carries no randomness, so results stay the same bits.
        let (mut state, mut buf) =
            pool.lock().ok().and_then(|mut p| p.pop()).unwrap_or_else(|| (init(), vec![0.0; CHUNK]));
        let n = (total - k * CHUNK as u64).min(CHUNK as u64);
        let mut rng = chunk_rng(opts.seed, k);
        let (mut nf, mut bad) = (0u64, 0u64);
        let out = &mut buf[..n as usize];
        block(&mut rng, &mut state, out);
        for &e in out.iter() {
            if e > e_max {
                nf += 1;
            } else if e.is_nan() {
                bad += 1;
            }
        }
        let kept = if opts.keep_samples { out.to_vec() } else { Vec::new() };
        if let Ok(mut p) = pool.lock() {
            p.push((state, buf));
        }
        (n, nf, bad, kept)
    };
    // Without a stopping rule every chunk runs in one parallel pass (no barrier between waves);
    // progress is reported as whole waves complete, and the running estimates after each wave
    // are formed afterwards from the chunks' counts in order — the same numbers as wave by wave.
    let pass = opts.target_cov.is_none();
    let finished = std::sync::atomic::AtomicU64::new(0);
    while next < chunks {
        let end = (next + if pass { SEGMENT } else { WAVE as u64 }).min(chunks);
        let results: Vec<(u64, u64, u64, Vec<f64>)> = (next..end)
            .into_par_iter()
            .map(|k| {
                let r = chunk(k);
                if pass {
                    let f = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    // (a segment's end is reported once, after its counts are in)
                    if f.is_multiple_of(WAVE as u64) && !f.is_multiple_of(SEGMENT) && f < chunks {
                        ctx.progress((f * CHUNK as u64).min(total), total);
                    }
                }
                r
            })
            .collect();
        for (w, (n, nf, bad, kept)) in results.into_iter().enumerate() {
            done += n;
            failures += nf;
            non_finite += bad;
            if let Some(v) = values.as_mut() {
                // An allocation failure is an error, never an abort of the process.
                v.try_reserve(kept.len()).map_err(|_| {
                    invalid(
                        "samples",
                        format!(
                            "no memory to keep the responses of {total} samples ({:.1} GiB): give fewer samples",
                            total as f64 * 8.0 / f64::from(1u32 << 30)
                        ),
                    )
                })?;
                v.extend_from_slice(&kept);
            }
            if pass && (w + 1).is_multiple_of(WAVE) && next + (w as u64) + 1 < end {
                running.push((done, failures as f64 / done as f64));
            }
        }
        ctx.check("Monte Carlo")?;
        next = end;
        running.push((done, failures as f64 / done as f64));
        ctx.progress(done, total);
        if let Some(target) = opts.target_cov
            && failures > 0
            && cov(failures, done) <= target
        {
            break;
        }
    }
    if non_finite > 0 {
        return Err(crate::error::Error::NotApplicable {
            method: "mcs".into(),
            message: format!(
                "{non_finite} of {done} samples gave a non-finite error: the inputs reach a singular or \
                 undefined pose; narrow the input distributions"
            ),
        });
    }
    Ok(McsResult { running, values, seconds: t0.elapsed().as_secs_f64(), ..McsResult::from_counts(failures, done) })
}

/// Refuses a sample count over [`MAX_SAMPLES`], naming both (every sampling method calls it
/// before it draws).
pub fn check_samples(samples: u64) -> Result<()> {
    if samples > MAX_SAMPLES {
        return Err(invalid(
            "samples",
            format!(
                "{samples} Monte Carlo samples are more than the {MAX_SAMPLES} one run takes: give fewer samples, \
                 or `target_cov` to stop once the estimate is precise enough"
            ),
        ));
    }
    Ok(())
}

/// The coefficient of variation of a crude Monte Carlo estimate.
pub fn cov(failures: u64, n: u64) -> f64 {
    if failures == 0 {
        return f64::INFINITY;
    }
    let p = failures as f64 / n as f64;
    ((1.0 - p) / (n as f64 * p)).sqrt()
}

/// Scratch for block Monte Carlo: inputs drawn column by column (one distribution dispatch per
/// input and block), assembled into rows, and evaluated on the block.
#[derive(Debug, Clone)]
pub struct SampleBlock {
    /// Input k's draws for the block at `columns[k·CHUNK ..]`.
    columns: Vec<f64>,
    /// The samples, one row of `dim` inputs each.
    xs: Vec<f64>,
    /// Translation errors of the exact model's batch path.
    t: Vec<Vector3<f64>>,
    dim: usize,
    /// Rows assembled for the first `assembled` samples of the current draw.
    assembled: usize,
}

impl SampleBlock {
    /// Scratch for blocks of up to [`CHUNK`] samples of `dim` inputs.
    pub fn new(dim: usize) -> Self {
        let c = CHUNK;
        Self { columns: vec![0.0; dim * c], xs: vec![0.0; dim * c], t: vec![Vector3::zeros(); c], dim, assembled: 0 }
    }

    /// Draws `n` values of every input `k` with `redraw(k)` (the others keep their previous
    /// draws); the sample rows are assembled when a model needs them.
    pub fn draw<R: rand::Rng + ?Sized>(
        &mut self,
        rng: &mut R,
        marginals: &[Distribution],
        n: usize,
        redraw: impl Fn(usize) -> bool,
    ) {
        let c = CHUNK;
        for (k, m) in marginals.iter().enumerate() {
            if redraw(k) {
                m.sample_into(rng, &mut self.columns[k * c..k * c + n]);
            }
        }
        self.assembled = 0;
    }

    /// Input `k`'s column of the current block: its first `n` values are the last draw of `n`.
    pub fn column(&self, k: usize) -> &[f64] {
        &self.columns[k * CHUNK..(k + 1) * CHUNK]
    }

    /// Assembles the first `n` sample rows from the columns (once per draw).
    fn assemble(&mut self, n: usize) {
        let (c, d) = (CHUNK, self.dim);
        if self.assembled >= n {
            return;
        }
        for i in 0..n {
            for k in 0..d {
                self.xs[i * d + k] = self.columns[k * c + i];
            }
        }
        self.assembled = n;
    }

    /// The response of each of the first `out.len()` drawn samples under `model` (the exact
    /// model's translation error two samples at a time from the columns where the chain allows).
    pub fn responses(&mut self, model: &dyn PoseErrorModel, kind: ErrorKind, out: &mut [f64]) {
        let (n, d) = (out.len(), self.dim);
        if kind == ErrorKind::Translation
            && d > 0
            && model.translation_error_columns(&self.columns, CHUNK, &mut self.t[..n])
        {
            for (e, t) in out.iter_mut().zip(&self.t) {
                *e = t.norm();
            }
            return;
        }
        self.assemble(n);
        let xs = &self.xs[..n * d];
        for (i, e) in out.iter_mut().enumerate() {
            *e = model.response(kind, &xs[i * d..(i + 1) * d]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    fn uniform_run(samples: u64, seed: u64, target_cov: Option<f64>) -> McsResult {
        let opts = McsOptions { samples, seed, target_cov, keep_samples: false };
        run(&opts, 0.9, || (), |rng, ()| rng.random::<f64>(), &RunContext::new()).unwrap()
    }

    #[test]
    fn exact_sample_count_and_binomial_estimate() {
        // P(U > 0.9) = 0.1 for U ~ U(0, 1); 4σ binomial tolerance.
        let r = uniform_run(100_003, 7, None);
        assert_eq!(r.samples, 100_003);
        let sd = (0.1f64 * 0.9 / 100_003.0).sqrt();
        assert!((r.pf - 0.1).abs() < 4.0 * sd, "{}", r.pf);
        assert!(r.pf_ci95[0] < 0.1 && 0.1 < r.pf_ci95[1]);
    }

    #[cfg(feature = "parallel")]
    #[test]
    fn same_seed_same_bits_whatever_the_threads() {
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let a = one.install(|| uniform_run(300_000, 3, None));
        let b = two.install(|| uniform_run(300_000, 3, None));
        assert_eq!(a, b);
        assert_ne!(a.failures, uniform_run(300_000, 4, None).failures);
    }

    // One pass (no stopping rule) against waves (a target CoV never reached): the same counts,
    // running estimates after every wave and progress reports (4 waves of 64 chunks and a
    // partial fifth).
    #[test]
    fn one_pass_equals_waves() {
        let n = (4 * WAVE * CHUNK + 1000) as u64;
        let calls = std::sync::Mutex::new(Vec::new());
        let progress = |d: u64, t: u64| calls.lock().unwrap().push((d, t));
        let opts = McsOptions { samples: n, seed: 3, target_cov: None, keep_samples: false };
        let a =
            run(&opts, 0.9, || (), |rng, ()| rng.random::<f64>(), &RunContext::new().with_progress(&progress)).unwrap();
        let mut pass_calls = std::mem::take(&mut *calls.lock().unwrap());
        pass_calls.sort_unstable();
        let waves = McsOptions { target_cov: Some(1e-300), ..opts };
        let b = run(&waves, 0.9, || (), |rng, ()| rng.random::<f64>(), &RunContext::new().with_progress(&progress))
            .unwrap();
        assert_eq!((a.failures, a.samples, &a.running), (b.failures, b.samples, &b.running));
        assert_eq!(a.running.len(), 5);
        assert_eq!(pass_calls, *calls.lock().unwrap());
    }

    // Reproducer of the allocation abort: 10¹⁵ samples collected one count per chunk
    // (2.4·10¹¹ chunks, 11.7 TB) before running. Past the limit a run is refused up front,
    // naming the numbers; kept responses past their limit too.
    #[test]
    fn too_many_samples_are_refused_naming_the_limit() {
        let opts = McsOptions { samples: 1_000_000_000_000_000, ..McsOptions::default() };
        const { assert!(1_000_000_000_000_000 > MAX_SAMPLES) };
        let e = run(&opts, 1.0, || (), |_, ()| 0.0, &RunContext::new()).unwrap_err().to_string();
        assert!(
            e.contains("`samples`") && e.contains("1000000000000000") && e.contains(&MAX_SAMPLES.to_string()),
            "{e}"
        );
        let opts = McsOptions { samples: MAX_KEPT_SAMPLES + 1, keep_samples: true, ..McsOptions::default() };
        let e = run(&opts, 1.0, || (), |_, ()| 0.0, &RunContext::new()).unwrap_err().to_string();
        assert!(e.contains("`samples`") && e.contains("2.0 GiB") && e.contains(&MAX_KEPT_SAMPLES.to_string()), "{e}");
    }

    // One pass over more than one segment (so the counts are streamed segment by segment)
    // against waves: the same counts and running estimates, bit for bit.
    #[test]
    fn segments_of_one_pass_equal_waves() {
        let n = (SEGMENT + 3 * WAVE as u64) * CHUNK as u64 + 17;
        let opts = McsOptions { samples: n, seed: 5, target_cov: None, keep_samples: false };
        let f = |rng: &mut Stream, (): &mut ()| rng.random::<f64>();
        let a = run(&opts, 0.999, || (), f, &RunContext::new()).unwrap();
        let b = run(&McsOptions { target_cov: Some(1e-300), ..opts }, 0.999, || (), f, &RunContext::new()).unwrap();
        assert_eq!((a.failures, a.samples, &a.running), (b.failures, b.samples, &b.running));
        assert_eq!(a.running.len() as u64, n.div_ceil((WAVE * CHUNK) as u64));
    }

    #[test]
    fn target_cov_stops_early() {
        let r = uniform_run(10_000_000, 1, Some(0.05));
        assert!(r.samples < 10_000_000 && r.cov <= 0.05);
        assert_eq!(r.samples % (CHUNK * WAVE) as u64, 0);
    }

    #[test]
    fn wilson_closed_form() {
        // Wilson interval for 0 of 100 at z = 1.96: [0, z²/(n + z²)] = [0, 0.036994].
        let [lo, hi] = wilson_interval(0, 100, Z975);
        assert_eq!(lo, 0.0);
        assert!((hi - Z975 * Z975 / (100.0 + Z975 * Z975)).abs() < 1e-15);
        // 50 of 100: centre 0.5, half-width z·√(0.25/100 + z²/40000)/(1 + z²/100).
        let [lo, hi] = wilson_interval(50, 100, Z975);
        assert!((0.5 * (lo + hi) - 0.5).abs() < 1e-15 && (hi - 0.596_168_469_634).abs() < 1e-11, "{hi}");
    }

    #[test]
    fn refuses_nan_and_zero_samples() {
        let opts = McsOptions { samples: 10, ..McsOptions::default() };
        assert!(run(&opts, 1.0, || (), |_, ()| f64::NAN, &RunContext::new()).is_err());
        let opts = McsOptions { samples: 0, ..McsOptions::default() };
        assert!(run(&opts, 1.0, || (), |_, ()| 0.0, &RunContext::new()).is_err());
    }

    #[test]
    fn blocks_give_the_bits_of_single_samples() {
        // Reference: `run` on the same streams; a block sampler that draws the same numbers in the
        // same order must give an identical result (counts, running estimates, kept values).
        let opts = McsOptions { samples: 20_001, seed: 9, target_cov: None, keep_samples: true };
        let a = run(&opts, 0.7, || (), |rng, ()| rng.random::<f64>(), &RunContext::new()).unwrap();
        let block = |rng: &mut Stream, (): &mut (), out: &mut [f64]| {
            for e in out.iter_mut() {
                *e = rng.random::<f64>();
            }
        };
        let b = run_blocks(&opts, 0.7, || (), block, &RunContext::new()).unwrap();
        assert_eq!(a, b);
        assert_eq!(b.values.as_ref().map(Vec::len), Some(20_001));
    }

    // The bits of one run pinned: the build with rayon and the sequential build (without the
    // `parallel` feature) must both give them. Two waves and a partial chunk; the kept samples
    // are hashed in order, so a chunk out of place or a changed bit fails.
    #[test]
    fn pinned_bits_with_or_without_parallel() {
        let samples = (2 * WAVE * CHUNK + 17) as u64;
        let opts = McsOptions { samples, seed: 11, target_cov: None, keep_samples: true };
        let r = run(&opts, 0.9, || (), |rng, ()| rng.random::<f64>(), &RunContext::new()).unwrap();
        let values = r.values.as_ref().unwrap();
        let hash = values.iter().fold(0u64, |h, v| h.rotate_left(5) ^ v.to_bits());
        let running: Vec<(u64, u64)> = r.running.iter().map(|&(n, p)| (n, p.to_bits())).collect();
        assert_eq!(values.len() as u64, samples);
        assert_eq!((r.failures, hash, r.pf.to_bits()), (52520, 0xba64_217b_73fc_f3eb, 0x3fb9_a4c9_81d3_cc1e));
        assert_eq!(
            running,
            [(262_144, 0x3fb9_9ec0_0000_0000), (524_288, 0x3fb9_a4a0_0000_0000), (524_305, 0x3fb9_a4c9_81d3_cc1e)]
        );
    }
}
