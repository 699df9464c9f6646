//! Sobol' indices of the error ε by pick-freeze sampling (Saltelli et al. 2010, "Variance based
//! sensitivity analysis of model output. Design and estimator for the total sensitivity index",
//! Computer Physics Communications 181, 259–270): first-order indices by their estimator of
//! Table 2, `S_i = mean(f_B·(f_{A_B^i} − f_A))/V`, total indices by Jansen's (1999, Computer
//! Physics Communications 117, 35–43) estimator of the same table,
//! `S_Ti = mean((f_A − f_{A_B^i})²)/(2V)`; `A_B^i` is the sample A with column i
//! taken from B, `V` the variance of f over A and B together. A set of inputs switched together
//! gives the closed first-order and the total index of the group the same way (Saltelli et al.
//! 2008, *Global Sensitivity Analysis. The Primer*, §4.6). Cost: `N·(2 + m)` evaluations for N
//! base samples and m switched sets.
//!
//! Confidence intervals are bootstrap percentile intervals (Efron & Tibshirani 1993, ch. 13;
//! Archer, Saltelli & Sobol' 1997 for Sobol' indices): the N rows are independent, so their
//! per-row terms are summed in consecutive batches (at most [`MAX_BATCHES`]; one row a batch for
//! N ≤ [`MAX_BATCHES`]), the batches are resampled with replacement, and each replicate's
//! indices are formed from its sums; the interval holds the 2.5 % and 97.5 % quantiles of the
//! replicates. Resampling batches is resampling the rows in groups: for N ≤ 1000 it is the row
//! bootstrap, beyond it the same first-order distribution at a fraction of the cost.
//!
//! Determinism: chunk k of [`CHUNK`] rows draws A then B, input by input, from
//! [`chunk_rng`]`(seed, k)` (the Monte Carlo streams and block sampling rule, so A is the Monte
//! Carlo sample of the same seed), and replicate r from stream `2⁶² + r`; sums are formed in row
//! order within a chunk and combined in chunk order. The responses are centred on the mean of
//! the first chunk's f_A and f_B (any constant leaves the estimators unbiased; one near the mean
//! keeps the first-order estimator's variance small and the variance free of cancellation). Same
//! seed, same bits, whatever the number of threads.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use nalgebra::Vector3;
use rand::Rng;

use super::groups;
use crate::error::{Error, Result, invalid};
use crate::par::prelude::*;
use crate::propagation::{ErrorKind, PoseErrorModel};
use crate::random::Stream;
use crate::reliability::context::RunContext;
use crate::reliability::event::Event;
use crate::reliability::mcs::{CHUNK, chunk_rng};
use crate::uncertainty::distribution::Distribution;

/// Bootstrap replicates unless told otherwise.
pub const DEFAULT_BOOTSTRAP: usize = 200;

/// The fewest replicates for a 95 % percentile interval (then one replicate lies beyond each end).
pub const MIN_BOOTSTRAP: usize = 40;

/// The most batches the rows are summed in for the bootstrap.
pub const MAX_BATCHES: usize = 1000;

/// The first random stream of the bootstrap replicates (the sample chunks use streams from 0).
const BOOTSTRAP_STREAMS: u64 = 1 << 62;

/// Settings of the Sobol' estimators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SobolOptions {
    /// Base samples N (rows of A and of B; default 100 000).
    pub samples: u64,
    /// Seed of the sample and bootstrap streams (default 1).
    pub seed: u64,
    /// Bootstrap replicates for the 95 % intervals (default [`DEFAULT_BOOTSTRAP`]; 0: none).
    pub bootstrap: usize,
}

impl Default for SobolOptions {
    fn default() -> Self {
        Self { samples: 100_000, seed: 1, bootstrap: DEFAULT_BOOTSTRAP }
    }
}

impl SobolOptions {
    /// Checks the settings.
    ///
    /// # Errors
    /// Fewer than 2 samples, or between 1 and [`MIN_BOOTSTRAP`] − 1 replicates.
    pub fn check(&self) -> Result<()> {
        if self.samples < 2 {
            return Err(invalid("samples", "Sobol' indices need at least 2 base samples (e.g. 10000)"));
        }
        if self.bootstrap != 0 && self.bootstrap < MIN_BOOTSTRAP {
            return Err(invalid(
                "bootstrap",
                format!(
                    "{} replicates cannot place a 95 % interval: give 0 (no intervals) or at least {MIN_BOOTSTRAP} \
                     (default {DEFAULT_BOOTSTRAP})",
                    self.bootstrap
                ),
            ));
        }
        Ok(())
    }
}

/// The first-order and total Sobol' indices of one input or set of inputs, with their bootstrap
/// 95 % intervals (absent without bootstrap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolIndex {
    /// First-order (closed, for a set) index `S`.
    pub first_order: f64,
    /// Its 95 % interval.
    pub first_order_ci95: Option<[f64; 2]>,
    /// Total index `S_T`.
    pub total: f64,
    /// Its 95 % interval.
    pub total_ci95: Option<[f64; 2]>,
}

/// The indices of [`sobol_indices`]: one per switched set, in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolEstimate {
    /// Base samples N.
    pub samples: u64,
    /// Evaluations of the response, `N·(2 + m)` less the sets equal to all inputs (their
    /// `f_{A_B}` is `f_B`).
    pub evaluations: u64,
    /// Mean of f over A and B.
    pub mean: f64,
    /// Variance of f over A and B, V.
    pub variance: f64,
    /// One index per set.
    pub indices: Vec<SobolIndex>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Scratch of one chunk: the A and B columns, the responses, the caller's state.
struct Scratch<S> {
    a: Vec<f64>,
    b: Vec<f64>,
    fa: Vec<f64>,
    fb: Vec<f64>,
    fc: Vec<f64>,
    state: S,
}

/// The batch size: the smallest power of two with at most [`MAX_BATCHES`] batches, at most one
/// chunk (so that batches never straddle chunks).
fn batch_size(n: u64) -> usize {
    let mut b = 1usize;
    while b < CHUNK && n.div_ceil(b as u64) > MAX_BATCHES as u64 {
        b *= 2;
    }
    b
}

/// Mean (of f − centre), variance, and one (S, S_T) pair a set.
type Point = (f64, f64, Vec<(f64, f64)>);

/// The [`Point`] of summed terms `[n, Σa, Σa², Σb, Σb², then per set Σ b(c − a), Σ (a − c)²]`;
/// none when the variance is not positive.
fn indices_of(row: &[f64], m: usize) -> Option<Point> {
    let n = row[0];
    let mean = (row[1] + row[3]) / (2.0 * n);
    let v = (row[2] + row[4]) / (2.0 * n) - mean * mean;
    if !(v > 0.0 && v.is_finite()) {
        return None;
    }
    let s = (0..m).map(|j| (row[5 + 2 * j] / n / v, row[6 + 2 * j] / (2.0 * n) / v)).collect();
    Some((mean, v, s))
}

/// The `p`-quantile of sorted values, linear interpolation between order statistics (Hyndman &
/// Fan 1996, type 7).
fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let k = h.floor() as usize;
    let next = sorted[(k + 1).min(sorted.len() - 1)];
    sorted[k] + (h - k as f64) * (next - sorted[k])
}

/// The 95 % percentile interval of replicate values (non-finite ones left out).
fn percentile_interval(values: impl Iterator<Item = f64>) -> Option<[f64; 2]> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.len() < 2 {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some([quantile_sorted(&v, 0.025), quantile_sorted(&v, 0.975)])
}

/// Sobol' first-order and total indices of a response of independent inputs with `marginals`,
/// for each set of inputs in `sets` switched together (a set of one input: that input's
/// indices), by the estimators of the module docs.
///
/// `init` makes one scratch state per worker; `response(state, columns, out)` writes the
/// response of `out.len()` (≤ [`CHUNK`]) samples stored by column — input i of sample j at
/// `columns[i·CHUNK + j]` — to `out`.
///
/// # Examples
/// A linear function `f = Σ a_i x_i` of independent inputs: `S_i = S_Ti = a_i² σ_i² / Σ_j a_j² σ_j²`.
/// ```
/// use kinrel::reliability::context::RunContext;
/// use kinrel::reliability::mcs::CHUNK;
/// use kinrel::reliability::sensitivity::sobol::{SobolOptions, sobol_indices};
/// use kinrel::uncertainty::distribution::Distribution;
///
/// let marginals = [Distribution::normal(0.0, 1.0)?, Distribution::uniform(-1.0, 1.0)?];
/// let a = [1.0, 3.0]; // variances 1 and 9·(1/3) = 3: S = 0.25 and 0.75
/// let f = |(): &mut (), cols: &[f64], out: &mut [f64]| {
///     for (j, o) in out.iter_mut().enumerate() {
///         *o = a[0] * cols[j] + a[1] * cols[CHUNK + j];
///     }
/// };
/// let opts = SobolOptions { samples: 20_000, ..SobolOptions::default() };
/// let r = sobol_indices(&marginals, &[vec![0], vec![1]], &opts, || (), f, &RunContext::new())?;
/// assert!((r.indices[1].first_order - 0.75).abs() < 0.03 && (r.indices[1].total - 0.75).abs() < 0.03);
/// # Ok::<(), kinrel::Error>(())
/// ```
///
/// # Errors
/// Bad options ([`SobolOptions::check`]), no inputs, a set that is empty, repeats an input or
/// names one that does not exist, a non-finite response, a response that does not vary, or a
/// cancelled run.
pub fn sobol_indices<S, I, F>(
    marginals: &[Distribution],
    sets: &[Vec<usize>],
    options: &SobolOptions,
    init: I,
    response: F,
    ctx: &RunContext,
) -> Result<SobolEstimate>
where
    S: Send,
    I: Fn() -> S + Sync,
    F: Fn(&mut S, &[f64], &mut [f64]) + Sync,
{
    options.check()?;
    let t0 = Instant::now();
    let d = marginals.len();
    if d == 0 {
        return Err(invalid("inputs", "Sobol' indices need at least one random input"));
    }
    for (j, set) in sets.iter().enumerate() {
        let distinct = set.iter().enumerate().all(|(k, i)| !set[..k].contains(i));
        if set.is_empty() || !distinct || set.iter().any(|&i| i >= d) {
            return Err(invalid(
                "sets",
                format!("set {j} ({set:?}) must name distinct inputs among the {d}, at least one"),
            ));
        }
    }
    let m = sets.len();
    let everything: Vec<bool> = sets.iter().map(|s| s.len() == d).collect();
    crate::reliability::mcs::check_samples(options.samples)?;
    let total = options.samples;
    let chunks = total.div_ceil(CHUNK as u64);
    let batch = batch_size(total);
    let width = 5 + 2 * m;
    let c = CHUNK;
    let make = || Scratch {
        a: vec![0.0; d * c],
        b: vec![0.0; d * c],
        fa: vec![0.0; c],
        fb: vec![0.0; c],
        fc: vec![0.0; m * c],
        state: init(),
    };
    // Draws chunk k's A and B and evaluates f_A, f_B and f_{A_B} of every set; returns its rows.
    let evaluate = |k: u64, sc: &mut Scratch<S>| -> usize {
        let n = (total - k * c as u64).min(c as u64) as usize;
        let mut rng = chunk_rng(options.seed, k);
        for cols in [&mut sc.a, &mut sc.b] {
            for (i, mg) in marginals.iter().enumerate() {
                mg.sample_into(&mut rng, &mut cols[i * c..i * c + n]);
            }
        }
        let Scratch { a, b, fa, fb, fc, state } = sc;
        response(state, a, &mut fa[..n]);
        response(state, b, &mut fb[..n]);
        for (j, set) in sets.iter().enumerate() {
            let out = &mut fc[j * c..j * c + n];
            if everything[j] {
                out.copy_from_slice(&fb[..n]);
                continue;
            }
            for &i in set {
                a[i * c..i * c + n].swap_with_slice(&mut b[i * c..i * c + n]);
            }
            response(state, a, out);
            for &i in set {
                a[i * c..i * c + n].swap_with_slice(&mut b[i * c..i * c + n]);
            }
        }
        n
    };
    // The summed terms of each batch of the chunk's rows, and the count of non-finite responses.
    let terms = |sc: &Scratch<S>, n: usize, centre: f64, out: &mut Vec<f64>| -> u64 {
        let mut bad = 0;
        for start in (0..n).step_by(batch) {
            let end = (start + batch).min(n);
            let mut row = vec![0.0; width];
            row[0] = (end - start) as f64;
            for r in start..end {
                let (fa, fb) = (sc.fa[r], sc.fb[r]);
                if !(fa.is_finite() && fb.is_finite()) {
                    bad += 1;
                }
                let (a, b) = (fa - centre, fb - centre);
                row[1] += a;
                row[2] += a * a;
                row[3] += b;
                row[4] += b * b;
                for j in 0..m {
                    let fc = sc.fc[j * c + r];
                    if !fc.is_finite() {
                        bad += 1;
                    }
                    let cc = fc - centre;
                    row[5 + 2 * j] += b * (cc - a);
                    row[6 + 2 * j] += (a - cc) * (a - cc);
                }
            }
            out.extend_from_slice(&row);
        }
        bad
    };
    // Chunk 0 first: its responses fix the centre.
    let mut first = make();
    let n0 = evaluate(0, &mut first);
    let centre = (first.fa[..n0].iter().sum::<f64>() + first.fb[..n0].iter().sum::<f64>()) / (2 * n0) as f64;
    let mut rows = Vec::new();
    let mut bad = terms(&first, n0, centre, &mut rows);
    let pool = Mutex::new(vec![first]);
    let done = AtomicU64::new(n0 as u64);
    ctx.progress(n0 as u64, total);
    let rest: Vec<(Vec<f64>, u64)> = (1..chunks)
        .into_par_iter()
        .map(|k| {
            if ctx.is_cancelled() {
                return (Vec::new(), 0);
            }
            let mut sc = pool.lock().ok().and_then(|mut p| p.pop()).unwrap_or_else(make);
            let n = evaluate(k, &mut sc);
            let mut out = Vec::with_capacity(n.div_ceil(batch) * width);
            let bad = terms(&sc, n, centre, &mut out);
            if let Ok(mut p) = pool.lock() {
                p.push(sc);
            }
            let d = done.fetch_add(n as u64, Ordering::Relaxed) + n as u64;
            if (k + 1).is_multiple_of(16) {
                ctx.progress(d, total);
            }
            (out, bad)
        })
        .collect();
    ctx.check("Sobol' indices")?;
    for (r, b) in rest {
        rows.extend_from_slice(&r);
        bad += b;
    }
    if bad > 0 {
        return Err(Error::NotApplicable {
            method: "sobol".into(),
            message: format!(
                "{bad} responses were not finite: the inputs reach a singular or undefined pose; narrow the input \
                 distributions"
            ),
        });
    }
    let batches = rows.len() / width;
    let mut sums = vec![0.0; width];
    for row in rows.chunks_exact(width) {
        for (s, v) in sums.iter_mut().zip(row) {
            *s += v;
        }
    }
    let Some((mean, variance, point)) = indices_of(&sums, m) else {
        return Err(Error::NotApplicable {
            method: "sobol".into(),
            message: "the response has the same value at every sample (variance 0): its Sobol' indices are undefined"
                .into(),
        });
    };
    let replicates: Vec<Vec<(f64, f64)>> = (0..options.bootstrap as u64)
        .into_par_iter()
        .map(|r| {
            let mut rng = Stream::new(options.seed, BOOTSTRAP_STREAMS + r);
            let mut acc = vec![0.0; width];
            for _ in 0..batches {
                let i = ((u128::from(rng.next_u64()) * batches as u128) >> 64) as usize;
                for (s, v) in acc.iter_mut().zip(&rows[i * width..(i + 1) * width]) {
                    *s += v;
                }
            }
            indices_of(&acc, m).map_or_else(|| vec![(f64::NAN, f64::NAN); m], |(_, _, s)| s)
        })
        .collect();
    let indices = point
        .iter()
        .enumerate()
        .map(|(j, &(first_order, total))| SobolIndex {
            first_order,
            first_order_ci95: percentile_interval(replicates.iter().map(|r| r[j].0)),
            total,
            total_ci95: percentile_interval(replicates.iter().map(|r| r[j].1)),
        })
        .collect();
    ctx.progress(total, total);
    let evaluations = total * (2 + everything.iter().filter(|e| !**e).count() as u64);
    Ok(SobolEstimate {
        samples: total,
        evaluations,
        mean: centre + mean,
        variance,
        indices,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// An index of one input, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedIndex {
    /// The input's name (as `kinrel error` names it).
    pub name: String,
    /// Its indices.
    pub index: SobolIndex,
}

/// The indices of a group of inputs switched together.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupIndex {
    /// The group: `joint J`, or `clearance`, `joint_error`, `link_error`.
    pub name: String,
    /// Its inputs' names.
    pub members: Vec<String>,
    /// The group's closed first-order and total indices.
    pub index: SobolIndex,
}

/// The Sobol' indices of the error ε at a pose, per input, per joint and per kind of input.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolResult {
    /// Base samples N.
    pub samples: u64,
    /// Model evaluations.
    pub evaluations: u64,
    /// Seed.
    pub seed: u64,
    /// Bootstrap replicates.
    pub bootstrap: usize,
    /// Mean of ε (internal units).
    pub mean: f64,
    /// Variance of ε (internal units, squared).
    pub variance: f64,
    /// Per input, in `x` order.
    pub inputs: Vec<NamedIndex>,
    /// Per joint: the clearance parameters and the joint error of each joint switched together.
    pub joints: Vec<GroupIndex>,
    /// Per kind: every clearance, every joint error, every link error.
    pub groups: Vec<GroupIndex>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// The responses of `out.len()` samples stored by column (stride [`CHUNK`]): the model's batched
/// translation path where it has one, otherwise row by row.
fn column_responses(
    model: &dyn PoseErrorModel,
    kind: ErrorKind,
    columns: &[f64],
    (x, t): &mut (Vec<f64>, Vec<Vector3<f64>>),
    out: &mut [f64],
) {
    let n = out.len();
    if kind == ErrorKind::Translation && model.translation_error_columns(columns, CHUNK, &mut t[..n]) {
        for (e, t) in out.iter_mut().zip(t.iter()) {
            *e = t.norm();
        }
        return;
    }
    for (j, e) in out.iter_mut().enumerate() {
        for (i, v) in x.iter_mut().enumerate() {
            *v = columns[i * CHUNK + j];
        }
        *e = model.response(kind, x);
    }
}

/// The position of `members` among `sets`, added if new.
fn set_index(sets: &mut Vec<Vec<usize>>, members: &[usize]) -> usize {
    sets.iter().position(|s| s == members).unwrap_or_else(|| {
        sets.push(members.to_vec());
        sets.len() - 1
    })
}

/// Sobol' indices of the event's response ε (`‖δp_t‖` or `‖δp_r‖`; the limit's `e_max` plays
/// no part) over its marginals: every input, every joint ([`groups::by_joint`]) and every kind
/// of input ([`groups::by_kind`]) as group indices, a group equal to one input or to another
/// group evaluated once. The exact model's translation error runs on its batched lane kernel.
///
/// # Errors
/// As [`sobol_indices`].
pub fn sobol(event: &Event, options: &SobolOptions, ctx: &RunContext) -> Result<SobolResult> {
    let params = event.parameters();
    let d = params.len();
    let joints = groups::by_joint(params);
    let kinds = groups::by_kind(params);
    let mut sets: Vec<Vec<usize>> = (0..d).map(|i| vec![i]).collect();
    let joint_sets: Vec<usize> = joints.iter().map(|g| set_index(&mut sets, &g.members)).collect();
    let kind_sets: Vec<usize> = kinds.iter().map(|g| set_index(&mut sets, &g.members)).collect();
    let (model, kind) = (event.model, event.limit.error);
    let init = || (vec![0.0; d], vec![Vector3::zeros(); CHUNK]);
    let response = |st: &mut (Vec<f64>, Vec<Vector3<f64>>), cols: &[f64], out: &mut [f64]| {
        column_responses(model, kind, cols, st, out);
    };
    let est = sobol_indices(event.marginals(), &sets, options, init, response, ctx)?;
    let group = |g: &groups::InputGroup, j: usize| GroupIndex {
        name: g.name.clone(),
        members: g.members.iter().map(|&k| params[k].name.clone()).collect(),
        index: est.indices[j],
    };
    Ok(SobolResult {
        samples: est.samples,
        evaluations: est.evaluations,
        seed: options.seed,
        bootstrap: options.bootstrap,
        mean: est.mean,
        variance: est.variance,
        inputs: params.iter().zip(&est.indices).map(|(p, i)| NamedIndex { name: p.name.clone(), index: *i }).collect(),
        joints: joints.iter().zip(joint_sets).map(|(g, j)| group(g, j)).collect(),
        groups: kinds.iter().zip(kind_sets).map(|(g, j)| group(g, j)).collect(),
        seconds: est.seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(marginals: &[Distribution], a: &[f64], samples: u64, seed: u64) -> SobolEstimate {
        let sets: Vec<Vec<usize>> = (0..a.len()).map(|i| vec![i]).chain([vec![0, 1]]).collect();
        let f = |(): &mut (), cols: &[f64], out: &mut [f64]| {
            for (j, o) in out.iter_mut().enumerate() {
                *o = a.iter().enumerate().map(|(i, ai)| ai * cols[i * CHUNK + j]).sum();
            }
        };
        let opts = SobolOptions { samples, seed, bootstrap: 100 };
        sobol_indices(marginals, &sets, &opts, || (), f, &RunContext::new()).unwrap()
    }

    // Reference: the determinism rule of the module docs; one and two worker threads must give
    // the same bits (30 chunks of samples, 100 bootstrap replicates).
    #[cfg(feature = "parallel")]
    #[test]
    fn same_bits_whatever_the_threads() {
        let m = [Distribution::normal(0.0, 1.0).unwrap(), Distribution::triangular(0.0, 0.5, 2.0).unwrap()];
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| linear(&m, &[1.0, 2.0], 30 * CHUNK as u64 + 7, 5))
        };
        let (one, two) = (run(1), run(2));
        assert_eq!((one.indices, one.mean, one.variance), (two.indices.clone(), two.mean, two.variance));
        assert_ne!(two.indices, linear(&m, &[1.0, 2.0], 30 * CHUNK as u64 + 7, 6).indices);
    }

    #[test]
    fn batches_stay_within_the_limit() {
        for n in [2u64, 999, 1000, 1001, 100_000, 4_096_000, 10_000_000] {
            let b = batch_size(n);
            assert!(b.is_power_of_two() && b <= CHUNK);
            assert!(n.div_ceil(b as u64) <= MAX_BATCHES as u64 || b == CHUNK, "{n}: {b}");
            assert!(b == 1 || n.div_ceil(b as u64 / 2) > MAX_BATCHES as u64, "{n}: {b} is not the smallest");
        }
    }

    #[test]
    fn bad_sets_and_options_are_refused() {
        let m = [Distribution::normal(0.0, 1.0).unwrap()];
        let f = |(): &mut (), cols: &[f64], out: &mut [f64]| out.copy_from_slice(&cols[..out.len()]);
        let ok = SobolOptions { samples: 100, seed: 1, bootstrap: 0 };
        for sets in [vec![vec![]], vec![vec![1]], vec![vec![0, 0]]] {
            assert!(sobol_indices(&m, &sets, &ok, || (), f, &RunContext::new()).is_err(), "{sets:?}");
        }
        for opts in [SobolOptions { samples: 1, ..ok }, SobolOptions { bootstrap: 5, ..ok }] {
            assert!(sobol_indices(&m, &[vec![0]], &opts, || (), f, &RunContext::new()).is_err());
        }
        let constant = |(): &mut (), _: &[f64], out: &mut [f64]| out.fill(2.0);
        let e = sobol_indices(&m, &[vec![0]], &ok, || (), constant, &RunContext::new()).unwrap_err();
        assert!(e.to_string().contains("variance 0"), "{e}");
        let nan = |(): &mut (), _: &[f64], out: &mut [f64]| out.fill(f64::NAN);
        assert!(sobol_indices(&m, &[vec![0]], &ok, || (), nan, &RunContext::new()).is_err());
    }
}
