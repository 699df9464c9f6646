//! Reliability sensitivities `∂P_f/∂t_k` by the score function on the Monte Carlo samples (no
//! extra model runs): `∂P_f/∂t_k = E[1_fail(X)·∂ ln f_k(X_k; t_k)/∂t_k]` (Rubinstein & Shapiro
//! 1993, the likelihood-ratio derivative; Wu 1994, "Computational methods for efficient
//! structural reliability and reliability sensitivity analysis", AIAA Journal 32, Eq. 5), with
//! the tolerances and scores of [`super::tolerance`].
//!
//! The samples are Monte Carlo's own: chunk k draws from [`chunk_rng`]`(seed, k)` by the block
//! rule of [`SampleBlock`] and is evaluated the same way, so the failure count and `P_f` are Monte
//! Carlo's (`Mcs`) bit for bit, and the same seed gives the same bits whatever the threads. The
//! scores of the failed samples are summed per chunk and the chunks combined in order; the 95 %
//! interval is the normal one, `± 1.96·s/√N`, `s` the standard deviation of `1_fail·score`.

use std::sync::Mutex;
use std::time::Instant;

use super::tolerance::{ScoreValidity, Tolerance};
use crate::error::{Error, Result, invalid};
use crate::par::prelude::*;
use crate::reliability::context::RunContext;
use crate::reliability::event::Event;
use crate::reliability::mcs::{CHUNK, McsOptions, SampleBlock, Z975, chunk_rng, wilson_interval};

/// One input's score-function sensitivity.
#[derive(Debug, Clone, PartialEq)]
pub struct ScoreInput {
    /// The input's name.
    pub name: String,
    /// Its tolerance (internal units).
    pub tolerance: Tolerance,
    /// `∂P_f/∂t` (per internal unit of the tolerance); none where the score-function estimator
    /// does not hold ([`ScoreValidity::Invalid`]).
    pub dpf_dt: Option<f64>,
    /// Its 95 % interval.
    pub dpf_dt_ci95: Option<[f64; 2]>,
    /// Why it is absent, or why its interval is indicative only.
    pub note: Option<String>,
}

/// The score-function sensitivities of `P_f` at a pose.
#[derive(Debug, Clone, PartialEq)]
pub struct ScoreResult {
    /// Samples N (exactly the options' `samples`; a target coefficient of variation does not
    /// apply).
    pub samples: u64,
    /// Seed.
    pub seed: u64,
    /// Failed samples.
    pub failures: u64,
    /// `P_f = N_f/N`, Monte Carlo's.
    pub pf: f64,
    /// Its Wilson 95 % interval.
    pub pf_ci95: [f64; 2],
    /// Per input, in `x` order.
    pub inputs: Vec<ScoreInput>,
    /// What the numbers cannot tell (no failed sample).
    pub notes: Vec<String>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// What one chunk returns: failures, non-finite responses, and per input Σ score and Σ score²
/// over the failed samples.
type ChunkSums = (u64, u64, Vec<f64>);

/// The score-function estimates of `∂P_f/∂t_k` for every input of `event` on the Monte Carlo
/// samples of `options` (samples and seed; `target_cov` and `keep_samples` do not apply).
///
/// # Errors
/// No samples, a non-finite response, or a cancelled run.
pub fn score_sensitivities(event: &Event, options: &McsOptions, ctx: &RunContext) -> Result<ScoreResult> {
    let t0 = Instant::now();
    if options.samples == 0 {
        return Err(invalid("samples", "the number of Monte Carlo samples must be at least 1"));
    }
    crate::reliability::mcs::check_samples(options.samples)?;
    let (d, marginals, params) = (event.dim(), event.marginals(), event.parameters());
    let tolerances: Vec<Tolerance> = marginals.iter().zip(params).map(|(m, p)| Tolerance::of(m, p.role)).collect();
    let validity: Vec<ScoreValidity> = tolerances.iter().zip(marginals).map(|(t, m)| t.score_validity(m)).collect();
    let active: Vec<bool> = validity.iter().map(|v| !matches!(v, ScoreValidity::Invalid(_))).collect();
    let (total, e_max) = (options.samples, event.limit.e_max);
    let chunks = total.div_ceil(CHUNK as u64);
    let pool: Mutex<Vec<(SampleBlock, Vec<f64>)>> = Mutex::new(Vec::new());
    let chunk = |k: u64| -> ChunkSums {
        if ctx.is_cancelled() {
            return (0, 0, Vec::new());
        }
        let (mut block, mut out) =
            pool.lock().ok().and_then(|mut p| p.pop()).unwrap_or_else(|| (SampleBlock::new(d), vec![0.0; CHUNK]));
        let n = (total - k * CHUNK as u64).min(CHUNK as u64) as usize;
        let mut rng = chunk_rng(options.seed, k);
        block.draw(&mut rng, marginals, n, |_| true);
        let e = &mut out[..n];
        block.responses(event.model, event.limit.error, e);
        let failed: Vec<usize> = (0..n).filter(|&j| e[j] > e_max).collect();
        let bad = e.iter().filter(|v| v.is_nan()).count() as u64;
        let mut sums = vec![0.0; 2 * d];
        for i in (0..d).filter(|&i| active[i]) {
            let (col, tol, m) = (block.column(i), &tolerances[i], &marginals[i]);
            for &j in &failed {
                let s = tol.score(m, col[j]);
                sums[2 * i] += s;
                sums[2 * i + 1] += s * s;
            }
        }
        if let Ok(mut p) = pool.lock() {
            p.push((block, out));
        }
        if (k + 1).is_multiple_of(64) {
            ctx.progress(((k + 1) * CHUNK as u64).min(total), total);
        }
        (failed.len() as u64, bad, sums)
    };
    // The chunks' sums are gathered segment by segment (bounded memory), added in chunk order.
    let (mut failures, mut bad, mut sums) = (0u64, 0u64, vec![0.0; 2 * d]);
    let mut next = 0;
    while next < chunks {
        let end = (next + crate::reliability::mcs::SEGMENT).min(chunks);
        let results: Vec<ChunkSums> = (next..end).into_par_iter().map(chunk).collect();
        ctx.check("score-function sensitivities")?;
        for (nf, b, s) in results {
            failures += nf;
            bad += b;
            for (a, v) in sums.iter_mut().zip(&s) {
                *a += v;
            }
        }
        next = end;
    }
    if bad > 0 {
        return Err(Error::NotApplicable {
            method: "score".into(),
            message: format!(
                "{bad} of {total} samples gave a non-finite error: the inputs reach a singular or undefined pose; \
                 narrow the input distributions"
            ),
        });
    }
    let n = total as f64;
    let inputs = params
        .iter()
        .zip(tolerances)
        .zip(validity)
        .enumerate()
        .map(|(i, ((p, tolerance), v))| {
            let (dpf_dt, dpf_dt_ci95, note) = match v {
                ScoreValidity::Invalid(why) => (None, None, Some(why)),
                v => {
                    let mean = sums[2 * i] / n;
                    let var = ((sums[2 * i + 1] / n - mean * mean) * n / (n - 1.0).max(1.0)).max(0.0);
                    let half = Z975 * (var / n).sqrt();
                    let note = if let ScoreValidity::HeavyTailed(why) = v { Some(why) } else { None };
                    (Some(mean), Some([mean - half, mean + half]), note)
                }
            };
            ScoreInput { name: p.name.clone(), tolerance, dpf_dt, dpf_dt_ci95, note }
        })
        .collect();
    ctx.progress(total, total);
    let mut notes = Vec::new();
    if failures == 0 {
        notes.push(format!(
            "no sample of {total} failed: every dpf_dt is 0 with no information; raise the samples or lower e_max"
        ));
    }
    Ok(ScoreResult {
        samples: total,
        seed: options.seed,
        failures,
        pf: failures as f64 / n,
        pf_ci95: wilson_interval(failures, total, Z975),
        inputs,
        notes,
        seconds: t0.elapsed().as_secs_f64(),
    })
}
