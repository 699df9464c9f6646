//! Tolerance scale: the largest common factor `s` on a group of inputs such that `Pf(s) ≤ P`
//! (the inverse question the fuzzy paper names as its future work, §6).
//!
//! - [`solve_increasing`]: a deterministic method's `Pf(s)` (FOSM, FORM, SOFM, or a fuzzy bound),
//!   root of `ln Pf(s) = ln P` bracketed by doubling and refined by the Illinois variant of
//!   regula falsi on `ln s` (Dowell & Jarratt 1971), to `10⁻¹⁰` relative in `s`.
//! - [`mcs_scale`]: Monte Carlo with common random numbers. Sample `j` fails at scale `s` when
//!   its error exceeds `e_max`; with its error increasing in `s` it has a critical scale `S_j`
//!   (where its error reaches `e_max`), the `S_j` are independent draws of a variable `S` with
//!   `Pf(s) = P(S < s)`, and the answer is the `P`-quantile of `S`. One pass over the samples at
//!   two scales `s_lo < s_hi` bracketing that quantile decides every sample but those failing at
//!   `s_hi` and not at `s_lo`; their `S_j` are solved one by one, and the quantile and its
//!   distribution-free 95 % interval are order statistics of them (David & Nagaraja, *Order
//!   Statistics*, §7.1). Exact for the sample set, whatever the root tolerance asked.

use nalgebra::Vector3;

use super::context::RunContext;
use super::event::Event;
use super::mcs::{CHUNK, McsOptions, Z975, chunk_rng};
use crate::error::{Error, Result, input};
use crate::par::prelude::*;
use crate::propagation::scaled::Scaling;
use crate::propagation::{ErrorKind, PoseErrorModel};
use crate::random::Stream;
use crate::uncertainty::distribution::Distribution;

/// A solved scale of a deterministic method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaleRoot {
    /// The factor `s` with `Pf(s) = P` (the largest with `Pf ≤ P` on the bracket found).
    pub s: f64,
    /// `Pf(s)` by the method.
    pub pf: f64,
    /// Runs of the method.
    pub runs: usize,
}

/// The largest `s` with `pf(s) ≤ target` for an increasing `pf`, from the first guess `s0`.
///
/// # Errors
/// `pf` failing, a target outside (0, 1), or no crossing within `s0 · 2^±40` (the group does
/// not move the error, or the other inputs fail alone).
pub fn solve_increasing(mut pf: impl FnMut(f64) -> Result<f64>, target: f64, s0: f64) -> Result<ScaleRoot> {
    if !(target > 0.0 && target < 1.0) {
        return Err(input("target_pf", format!("{target} must be a probability in (0, 1)")));
    }
    let s0 = if s0 > 0.0 && s0.is_finite() { s0 } else { 1.0 };
    let ln_p = target.ln();
    let mut runs = 0;
    let mut g = |t: f64| -> Result<(f64, f64)> {
        runs += 1;
        let p = pf(t.exp())?;
        if p.is_nan() || p < 0.0 {
            return Err(input("scale", format!("the method gave Pf = {p} at s = {}", t.exp())));
        }
        Ok((if p > 0.0 { p.ln() - ln_p } else { f64::NEG_INFINITY }, p))
    };
    // Bracket by doubling (or halving) s from s0 until the sign of g changes: ga < 0 ≤ gb.
    let step = std::f64::consts::LN_2;
    let (mut near, (mut g_near, mut p_near)) = (s0.ln(), g(s0.ln())?);
    let up = g_near < 0.0;
    let mut bracket = None;
    for _ in 0..40 {
        let t = if up { near + step } else { near - step };
        let (gt, pt) = g(t)?;
        if (gt >= 0.0) == up {
            bracket = Some(if up { (near, g_near, p_near, t, gt) } else { (t, gt, pt, near, g_near) });
            break;
        }
        (near, g_near, p_near) = (t, gt, pt);
    }
    let Some((mut a, mut ga, mut pa, mut b, mut gb)) = bracket else {
        let s = near.exp();
        return Err(input(
            "scale",
            if up {
                format!(
                    "Pf stays below {target} (Pf = {p_near:e}) even with the group's tolerances {s:e} times their \
                     values: the group does not move the error enough to fail"
                )
            } else {
                format!(
                    "Pf stays above {target} (Pf = {p_near:e}) even with the group's tolerances {s:e} times their \
                     values: the other inputs fail alone; scale a larger group or relax e_max"
                )
            },
        ));
    };
    // Illinois on t = ln s: ga < 0 ≤ gb.
    let mut side = 0i8;
    for _ in 0..200 {
        if b - a <= 1e-10 {
            break;
        }
        let t = if ga.is_finite() && gb.is_finite() && gb > ga { (a * gb - b * ga) / (gb - ga) } else { 0.5 * (a + b) };
        let t = if t > a && t < b { t } else { 0.5 * (a + b) };
        let (gt, pt) = g(t)?;
        if gt == 0.0 {
            (a, pa) = (t, pt);
            break;
        }
        if gt < 0.0 {
            (a, ga, pa) = (t, gt, pt);
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = t;
            gb = gt;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    Ok(ScaleRoot { s: a.exp(), pf: pa, runs })
}

/// Draws Monte Carlo samples and evaluates their response at a scale; [`mcs_scale`] runs on it.
/// The samples of a chunk are drawn from [`chunk_rng`]`(seed, k)`, so every scale sees the same
/// samples (common random numbers).
pub trait ScaleSampler: Sync {
    /// Scratch of one chunk.
    type Scratch: Send;
    /// Numbers per sample.
    fn width(&self) -> usize;
    /// New scratch.
    fn scratch(&self) -> Self::Scratch;
    /// Draws `n ≤ CHUNK` samples into `columns` (number `k` of sample `i` at `k · CHUNK + i`).
    fn draw(&self, rng: &mut Stream, columns: &mut [f64], n: usize);
    /// The responses of the first `out.len()` drawn samples at scale `s`.
    fn responses(&self, columns: &[f64], s: f64, scratch: &mut Self::Scratch, out: &mut [f64]);
    /// The response of one sample (its numbers in `row`) at scale `s`.
    fn response(&self, row: &[f64], s: f64) -> f64;
}

/// The Monte Carlo scale: `s` and what it rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct McsScale {
    /// The largest `s` at which at most `⌊N P⌋` of the `N` samples fail: the order statistic
    /// `S_(⌊NP⌋+1)` of the samples' critical scales.
    pub s: f64,
    /// The distribution-free 95 % interval of the true scale, `[S_(k_lo), S_(k_hi)]`,
    /// `k = N P ∓ 1.96 √(N P (1 − P))` (`None` where it reaches past the samples).
    pub s_ci95: Option<[f64; 2]>,
    /// Samples.
    pub samples: u64,
    /// Samples whose critical scale was solved (those undecided by the bracket).
    pub solved: u64,
    /// Samples failing at the bracket's lower end and not at its upper (error not increasing in
    /// `s` there); counted as failing throughout, which errs towards a smaller `s`.
    pub non_monotone: u64,
    /// Model evaluations.
    pub evaluations: u64,
    /// The bracket of the last pass.
    pub bracket: [f64; 2],
}

/// What one pass at two scales found.
struct Pass {
    fail_lo: u64,
    fail_hi: u64,
    non_monotone: u64,
    non_finite: u64,
    undecided: Vec<f64>,
}

/// [`McsScale`] of `sampler` for `P(response > e_max) ≤ target`, with `opts.samples` samples from
/// `opts.seed` (its stopping rule is not used: the sample set must be fixed), from the guess
/// `s0` (e.g. a FOSM scale).
///
/// # Errors
/// No samples, a target outside (0, 0.5], non-finite responses, a cancelled run, or no bracket
/// within `s0 · 10^±9`.
pub fn mcs_scale<S: ScaleSampler>(
    sampler: &S,
    e_max: f64,
    target: f64,
    opts: &McsOptions,
    s0: f64,
    ctx: &RunContext,
) -> Result<McsScale> {
    if opts.samples == 0 {
        return Err(input("samples", "the number of Monte Carlo samples must be at least 1"));
    }
    crate::reliability::mcs::check_samples(opts.samples)?;
    if !(target > 0.0 && target <= 0.5) {
        return Err(input("target_pf", format!("{target} must be a probability in (0, 0.5]")));
    }
    let n = opts.samples;
    let nf = n as f64;
    let centre = nf * target;
    let half = Z975 * (nf * target * (1.0 - target)).sqrt();
    let k_est = (centre.floor() as u64 + 1).min(n);
    let k_lo = (centre - half).ceil();
    let k_hi = (centre + half + 1.0).ceil();
    let k_lo = (k_lo >= 1.0).then_some(k_lo as u64);
    let k_hi = (k_hi <= nf).then_some(k_hi as u64);
    // Ranks the bracket must hold: fail_lo < lowest, fail_hi ≥ highest.
    let lowest = k_lo.unwrap_or(k_est).min(k_est);
    let highest = k_hi.unwrap_or(k_est).max(k_est);
    let s0 = if s0 > 0.0 && s0.is_finite() { s0 } else { 1.0 };
    let (mut lo, mut hi) = (s0 / 1.1, s0 * 1.1);
    let (mut widen_lo, mut widen_hi) = (1.1f64, 1.1f64);
    let mut evaluations = 0u64;
    let w = sampler.width();
    let pass = loop {
        let p = run_pass(sampler, e_max, lo, hi, opts, ctx)?;
        evaluations += 2 * n;
        if p.non_finite > 0 {
            return Err(Error::NotApplicable {
                method: "mcs".into(),
                message: format!(
                    "{} of {n} samples gave a non-finite error at scale {lo:e}…{hi:e}: the scaled inputs reach a \
                     singular or undefined pose",
                    p.non_finite
                ),
            });
        }
        let ok_lo = p.fail_lo < lowest;
        let ok_hi = p.fail_hi >= highest;
        if ok_lo && ok_hi {
            break p;
        }
        if !ok_lo {
            widen_lo *= widen_lo;
            lo /= widen_lo;
        }
        if !ok_hi {
            widen_hi *= widen_hi;
            hi *= widen_hi;
        }
        if lo < s0 * 1e-9 {
            return Err(input(
                "scale",
                format!(
                    "{} of {n} samples fail even with the group's tolerances {lo:e} times their values: the other \
                     inputs alone exceed the target {target}; scale a larger group or relax e_max",
                    p.fail_lo
                ),
            ));
        }
        if hi > s0 * 1e9 {
            return Err(input(
                "scale",
                format!(
                    "only {} of {n} samples fail with the group's tolerances {hi:e} times their values: the group does \
                     not move the error enough to reach Pf = {target}",
                    p.fail_hi
                ),
            ));
        }
    };
    // Critical scales of the undecided samples, each in (lo, hi].
    let rows: Vec<&[f64]> = pass.undecided.chunks_exact(w.max(1)).collect();
    let roots: Vec<(f64, u64)> = rows.par_iter().map(|row| critical_scale(sampler, row, e_max, lo, hi)).collect();
    evaluations += roots.iter().map(|r| r.1).sum::<u64>();
    ctx.check("Monte Carlo scale")?;
    let mut crit: Vec<f64> = roots.iter().map(|r| r.0).collect();
    crit.sort_by(f64::total_cmp);
    let at = |k: u64| crit[(k - pass.fail_lo - 1) as usize];
    let s = at(k_est);
    let s_ci95 = match (k_lo, k_hi) {
        (Some(a), Some(b)) => Some([at(a), at(b)]),
        _ => None,
    };
    Ok(McsScale {
        s,
        s_ci95,
        samples: n,
        solved: crit.len() as u64,
        non_monotone: pass.non_monotone,
        evaluations,
        bracket: [lo, hi],
    })
}

/// Every sample at the scales `lo` and `hi`: the failure counts and the undecided samples'
/// numbers, in sample order.
fn run_pass<S: ScaleSampler>(
    sampler: &S,
    e_max: f64,
    lo: f64,
    hi: f64,
    opts: &McsOptions,
    ctx: &RunContext,
) -> Result<Pass> {
    let total = opts.samples;
    let chunks = total.div_ceil(CHUNK as u64);
    let w = sampler.width();
    let pool = std::sync::Mutex::new(Vec::new());
    let parts: Vec<Pass> = (0..chunks)
        .into_par_iter()
        .map(|k| {
            let mut out = Pass { fail_lo: 0, fail_hi: 0, non_monotone: 0, non_finite: 0, undecided: Vec::new() };
            if ctx.is_cancelled() {
                return out;
            }
            let (mut cols, mut scratch, mut e_lo, mut e_hi) = pool
                .lock()
                .ok()
                .and_then(|mut p| p.pop())
                .unwrap_or_else(|| (vec![0.0; w * CHUNK], sampler.scratch(), vec![0.0; CHUNK], vec![0.0; CHUNK]));
            let m = (total - k * CHUNK as u64).min(CHUNK as u64) as usize;
            let mut rng = chunk_rng(opts.seed, k);
            sampler.draw(&mut rng, &mut cols, m);
            sampler.responses(&cols, lo, &mut scratch, &mut e_lo[..m]);
            sampler.responses(&cols, hi, &mut scratch, &mut e_hi[..m]);
            for i in 0..m {
                let (a, b) = (e_lo[i], e_hi[i]);
                if !a.is_finite() || !b.is_finite() {
                    out.non_finite += 1;
                    continue;
                }
                let (fa, fb) = (a > e_max, b > e_max);
                if fa {
                    out.fail_lo += 1;
                    if !fb {
                        out.non_monotone += 1;
                    }
                }
                if fb {
                    out.fail_hi += 1;
                    if !fa {
                        out.undecided.extend((0..w).map(|c| cols[c * CHUNK + i]));
                    }
                }
            }
            if let Ok(mut p) = pool.lock() {
                p.push((cols, scratch, e_lo, e_hi));
            }
            out
        })
        .collect();
    ctx.check("Monte Carlo scale")?;
    let mut all = Pass { fail_lo: 0, fail_hi: 0, non_monotone: 0, non_finite: 0, undecided: Vec::new() };
    for p in parts {
        all.fail_lo += p.fail_lo;
        all.fail_hi += p.fail_hi;
        all.non_monotone += p.non_monotone;
        all.non_finite += p.non_finite;
        all.undecided.extend_from_slice(&p.undecided);
    }
    Ok(all)
}

/// The scale in `(lo, hi]` where one sample's response reaches `e_max` (Illinois on `ln s`, to
/// `10⁻¹²` relative), and the evaluations it took.
fn critical_scale<S: ScaleSampler>(sampler: &S, row: &[f64], e_max: f64, lo: f64, hi: f64) -> (f64, u64) {
    let f = |t: f64| sampler.response(row, t.exp()) - e_max;
    let (mut a, mut b) = (lo.ln(), hi.ln());
    let (mut fa, mut fb) = (f(a), f(b));
    let mut evaluations = 2;
    if fa > 0.0 {
        return (lo, evaluations);
    }
    if fb <= 0.0 {
        return (hi, evaluations);
    }
    let mut side = 0i8;
    while b - a > 1e-12 && evaluations < 200 {
        let t = (a * fb - b * fa) / (fb - fa);
        let t = if t > a && t < b { t } else { 0.5 * (a + b) };
        let ft = f(t);
        evaluations += 1;
        if ft <= 0.0 {
            (a, fa) = (t, ft);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (t, ft);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    // The sample fails for every s above its critical scale: b is the first failing end.
    (b.exp(), evaluations)
}

/// The samples of one pose: the event's inputs drawn as [`super::methods::Mcs`] draws them (the
/// same streams, so at `s = 1` the samples are the analysis's), the group scaled by `s`.
pub struct PoseSampler<'a> {
    event: &'a Event<'a>,
    scaling: &'a Scaling,
}

impl<'a> PoseSampler<'a> {
    /// The samples of `event` with `scaling`'s group scaled.
    ///
    /// # Errors
    /// A scaling for another number of inputs.
    pub fn new(event: &'a Event<'a>, scaling: &'a Scaling) -> Result<Self> {
        if scaling.centres().len() != event.dim() {
            return Err(input("scale", "the scaling is for another number of inputs than the event's"));
        }
        Ok(Self { event, scaling })
    }
}

/// Scratch of the samplers: the scaled columns, rows, translation errors.
pub struct SamplerScratch {
    moved: Vec<f64>,
    row: Vec<f64>,
    t: Vec<Vector3<f64>>,
    e: Vec<f64>,
}

impl SamplerScratch {
    fn new(width: usize, dim: usize) -> Self {
        Self {
            moved: vec![0.0; width * CHUNK],
            row: vec![0.0; dim],
            t: vec![Vector3::zeros(); CHUNK],
            e: vec![0.0; CHUNK],
        }
    }
}

/// Writes the responses of the samples in `columns` (stride [`CHUNK`]) at scale `s` to `out`:
/// the scaled columns go to `moved` (column `src[k]` of `columns` becomes column `k`).
#[allow(clippy::too_many_arguments)]
fn scaled_responses(
    model: &dyn PoseErrorModel,
    kind: ErrorKind,
    scaling: &Scaling,
    columns: &[f64],
    src: impl Fn(usize) -> usize,
    s: f64,
    scratch: &mut SamplerScratch,
    out: &mut [f64],
) {
    let n = out.len();
    let d = scaling.centres().len();
    scaling.apply_columns(|_| s, columns, CHUNK, n, src, &mut scratch.moved);
    if kind == ErrorKind::Translation
        && d > 0
        && model.translation_error_columns(&scratch.moved, CHUNK, &mut scratch.t[..n])
    {
        for (e, t) in out.iter_mut().zip(&scratch.t) {
            *e = t.norm();
        }
        return;
    }
    for (i, e) in out.iter_mut().enumerate() {
        for k in 0..d {
            scratch.row[k] = scratch.moved[k * CHUNK + i];
        }
        *e = model.response(kind, &scratch.row);
    }
}

/// Draws `n` values of each marginal `k` with `which(k)` into the next columns of `columns`,
/// starting at column `first`; returns the next free column.
fn draw_columns(
    rng: &mut Stream,
    marginals: &[Distribution],
    which: impl Fn(usize) -> bool,
    columns: &mut [f64],
    first: usize,
    n: usize,
) -> usize {
    let mut c = first;
    for (k, m) in marginals.iter().enumerate() {
        if which(k) {
            m.sample_into(rng, &mut columns[c * CHUNK..c * CHUNK + n]);
            c += 1;
        }
    }
    c
}

impl ScaleSampler for PoseSampler<'_> {
    type Scratch = SamplerScratch;

    fn width(&self) -> usize {
        self.event.dim()
    }

    fn scratch(&self) -> SamplerScratch {
        SamplerScratch::new(self.width(), self.width())
    }

    fn draw(&self, rng: &mut Stream, columns: &mut [f64], n: usize) {
        draw_columns(rng, self.event.marginals(), |_| true, columns, 0, n);
    }

    fn responses(&self, columns: &[f64], s: f64, scratch: &mut SamplerScratch, out: &mut [f64]) {
        scaled_responses(self.event.model(), self.event.limit().error, self.scaling, columns, |k| k, s, scratch, out);
    }

    fn response(&self, row: &[f64], s: f64) -> f64 {
        let mut x = vec![0.0; row.len()];
        self.scaling.apply(|_| s, row, &mut x);
        self.event.response_at(&x)
    }
}

/// The samples of a path as a series system: the inputs drawn as the path-wide Monte Carlo draws
/// them (link errors once per path; inputs with `redraw` again at each point), the response the
/// largest error over the points.
pub struct SeriesSampler<'a> {
    models: Vec<&'a dyn PoseErrorModel>,
    marginals: &'a [Distribution],
    redraw: Vec<bool>,
    scaling: &'a Scaling,
    kind: ErrorKind,
    /// Per point, per input: the column of the sample that holds it.
    source: Vec<Vec<usize>>,
}

impl<'a> SeriesSampler<'a> {
    /// The path of `models` (one per point) with `marginals`, inputs `k` with `redraw[k]` drawn
    /// again at every point, `scaling`'s group scaled, the response of `kind`.
    ///
    /// # Errors
    /// No point, or models, marginals, flags and scaling of different dimensions.
    pub fn new(
        models: Vec<&'a dyn PoseErrorModel>,
        marginals: &'a [Distribution],
        redraw: Vec<bool>,
        scaling: &'a Scaling,
        kind: ErrorKind,
    ) -> Result<Self> {
        let d = marginals.len();
        if models.is_empty() {
            return Err(input("path", "the path has no point"));
        }
        if models.iter().any(|m| m.dim() != d) || redraw.len() != d || scaling.centres().len() != d {
            return Err(input("scale", "the path's models, marginals and scaling have different dimensions"));
        }
        let mut source = Vec::with_capacity(models.len());
        let mut next = d;
        let mut current: Vec<usize> = (0..d).collect();
        source.push(current.clone());
        for _ in 1..models.len() {
            for (k, c) in current.iter_mut().enumerate() {
                if redraw[k] {
                    *c = next;
                    next += 1;
                }
            }
            source.push(current.clone());
        }
        Ok(Self { models, marginals, redraw, scaling, kind, source })
    }
}

impl ScaleSampler for SeriesSampler<'_> {
    type Scratch = SamplerScratch;

    fn width(&self) -> usize {
        let r = self.redraw.iter().filter(|&&b| b).count();
        self.marginals.len() + (self.models.len() - 1) * r
    }

    fn scratch(&self) -> SamplerScratch {
        SamplerScratch::new(self.marginals.len(), self.marginals.len())
    }

    fn draw(&self, rng: &mut Stream, columns: &mut [f64], n: usize) {
        let mut c = draw_columns(rng, self.marginals, |_| true, columns, 0, n);
        for _ in 1..self.models.len() {
            c = draw_columns(rng, self.marginals, |k| self.redraw[k], columns, c, n);
        }
    }

    fn responses(&self, columns: &[f64], s: f64, scratch: &mut SamplerScratch, out: &mut [f64]) {
        let n = out.len();
        out.fill(0.0);
        for (m, src) in self.models.iter().zip(&self.source) {
            let mut e = std::mem::take(&mut scratch.e);
            scaled_responses(*m, self.kind, self.scaling, columns, |k| src[k], s, scratch, &mut e[..n]);
            for (o, &v) in out.iter_mut().zip(&e[..n]) {
                *o = if v.is_nan() || o.is_nan() { f64::NAN } else { o.max(v) };
            }
            scratch.e = e;
        }
    }

    fn response(&self, row: &[f64], s: f64) -> f64 {
        let d = self.marginals.len();
        let (mut x, mut y) = (vec![0.0; d], vec![0.0; d]);
        let mut worst = 0.0f64;
        for (m, src) in self.models.iter().zip(&self.source) {
            for (k, xk) in x.iter_mut().enumerate() {
                *xk = row[src[k]];
            }
            self.scaling.apply(|_| s, &x, &mut y);
            let e = m.response(self.kind, &y);
            if e.is_nan() {
                return f64::NAN;
            }
            worst = worst.max(e);
        }
        worst
    }
}
