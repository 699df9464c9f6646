//! Importance sampling in standard normal space: a Gaussian mixture centred on FORM's design
//! points, and the cross-entropy adaptive Gaussian (Rubinstein & Kroese 2004, *The Cross-Entropy
//! Method*, §3; for reliability: Kurtz & Song 2013, Structural Safety 42) for when the design
//! points are poor.
//!
//! The estimator is `P̂_f = (1/N) Σ 1[Y(uᵢ) > y_max] φ(uᵢ)/h(uᵢ)`, `uᵢ ~ h`, unbiased for any
//! density `h` that is positive where φ is (every Gaussian is); its variance is estimated from the
//! same samples, `Var P̂_f = (⟨w²1_F⟩ − P̂_f²)/N`, the 95 % interval is `P̂_f ± 1.96 √Var` (normal
//! approximation, lower end clipped at 0). Samples are drawn in blocks of [`BLOCK`]; block `k`
//! uses stream `k` of the seed, and the blocks' sums are added in block order, so the same seed
//! gives the same bits whatever the number of threads.
//!
//! # When it fails, and how it says so
//! The estimate and its variance come from the same weights: when `h` misses part of the failure
//! domain (a design point FORM did not find, failure mass spread over a ring), the rare sample
//! that lands there carries a huge weight, and until one does, both the estimate and its
//! variance are too low. [`IsEstimate::effective_failures`] (Kish's effective sample size of the
//! failed samples' weights, `(Σw)²/Σw²`) exposes it: a well-matched density has it near the
//! failure count, a missed region makes it small. Fewer than [`MIN_EFFECTIVE`] effective failures
//! make the result carry a note, and [`super::verify`] does not trust it.

use nalgebra::DMatrix;

use super::context::RunContext;
use super::mcs::Z975;
use crate::error::{Error, Result, invalid};
use crate::par::prelude::*;
use crate::random::{Stream, standard_normal_block, unit_block};

/// Samples per block (one random stream each).
pub const BLOCK: usize = 256;

/// Effective failed samples below which an importance-sampling estimate is flagged.
pub const MIN_EFFECTIVE: f64 = 10.0;

/// A response in standard normal space; failure is `response > threshold`.
pub trait ResponseU: Sync {
    /// The number of standard normal inputs.
    fn dim(&self) -> usize;
    /// The response at `u`, with `x` (length [`Self::dim`]) as scratch for the physical inputs.
    fn response(&self, u: &[f64], x: &mut [f64]) -> f64;
}

/// A multivariate normal density `N(μ, Σ)` in standard normal space, by its Cholesky factor
/// (`None` for the identity).
#[derive(Debug, Clone, PartialEq)]
pub struct Gaussian {
    mean: Vec<f64>,
    /// Lower Cholesky factor `L` of `Σ = L Lᵀ`, row-major `n × n`, or `None` for `Σ = I`.
    chol: Option<Vec<f64>>,
    /// `Σ ln Lᵢᵢ = ½ ln det Σ`.
    half_log_det: f64,
}

impl Gaussian {
    /// `N(μ, I)`.
    pub fn shifted(mean: Vec<f64>) -> Self {
        Self { mean, chol: None, half_log_det: 0.0 }
    }

    /// `N(μ, Σ)`.
    ///
    /// # Errors
    /// A covariance that is not symmetric positive definite, or of another size than the mean.
    pub fn new(mean: Vec<f64>, cov: &DMatrix<f64>) -> Result<Self> {
        let n = mean.len();
        if cov.nrows() != n || cov.ncols() != n {
            return Err(invalid("covariance", format!("a {}×{} covariance for {n} inputs", cov.nrows(), cov.ncols())));
        }
        let l = cov.clone().cholesky().ok_or_else(|| {
            invalid("covariance", "the sampling density's covariance is not positive definite".to_owned())
        })?;
        let l = l.l();
        let half_log_det = (0..n).map(|i| l[(i, i)].ln()).sum();
        let chol = (0..n * n).map(|k| l[(k / n, k % n)]).collect();
        Ok(Self { mean, chol: Some(chol), half_log_det })
    }

    /// The mean.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// `ln N(u; μ, Σ) + (n/2) ln 2π`, with `z` (length n) as scratch.
    fn log_density(&self, u: &[f64], z: &mut [f64]) -> f64 {
        let n = self.mean.len();
        match &self.chol {
            None => -0.5 * u.iter().zip(&self.mean).map(|(a, m)| (a - m) * (a - m)).sum::<f64>(),
            Some(l) => {
                // Forward substitution L z = u − μ.
                for i in 0..n {
                    let mut s = u[i] - self.mean[i];
                    for j in 0..i {
                        s -= l[i * n + j] * z[j];
                    }
                    z[i] = s / l[i * n + i];
                }
                -0.5 * z[..n].iter().map(|v| v * v).sum::<f64>() - self.half_log_det
            }
        }
    }

    /// `u = μ + L z` for a standard normal `z`.
    fn transform(&self, z: &[f64], u: &mut [f64]) {
        let n = self.mean.len();
        match &self.chol {
            None => {
                for ((u, z), m) in u.iter_mut().zip(z).zip(&self.mean) {
                    *u = m + z;
                }
            }
            Some(l) => {
                for i in 0..n {
                    u[i] = self.mean[i] + (0..=i).map(|j| l[i * n + j] * z[j]).sum::<f64>();
                }
            }
        }
    }
}

/// A mixture of Gaussians `h(u) = Σ_c w_c N(u; μ_c, Σ_c)`, the importance-sampling density.
#[derive(Debug, Clone, PartialEq)]
pub struct Mixture {
    components: Vec<Gaussian>,
    log_weights: Vec<f64>,
    cumulative: Vec<f64>,
}

impl Mixture {
    /// The mixture of `components` with `weights` (normalised here).
    ///
    /// # Errors
    /// No component, components of different sizes, or weights that are not positive and finite.
    pub fn new(components: Vec<Gaussian>, weights: &[f64]) -> Result<Self> {
        if components.is_empty() || components.len() != weights.len() {
            return Err(invalid("importance sampling", "the sampling density needs one weight per component"));
        }
        let n = components[0].mean.len();
        if components.iter().any(|c| c.mean.len() != n) {
            return Err(invalid("importance sampling", "the mixture's components have different dimensions"));
        }
        if weights.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(invalid("importance sampling", format!("the mixture's weights {weights:?} must be positive")));
        }
        let total: f64 = weights.iter().sum();
        let mut acc = 0.0;
        let cumulative = weights
            .iter()
            .map(|w| {
                acc += w / total;
                acc
            })
            .collect();
        Ok(Self { components, log_weights: weights.iter().map(|w| (w / total).ln()).collect(), cumulative })
    }

    /// One Gaussian.
    pub fn single(g: Gaussian) -> Self {
        Self { components: vec![g], log_weights: vec![0.0], cumulative: vec![1.0] }
    }

    /// The defensive mixture `(1 − a)·h + a·φ` (Hesterberg 1995, Technometrics 37(2)): the
    /// weights `φ/h` are then bounded by `1/a`, so the estimator's variance is finite whatever
    /// part of the failure domain `h` misses.
    ///
    /// # Errors
    /// `a` outside (0, 1).
    pub fn defensive(self, a: f64) -> Result<Self> {
        if !(a > 0.0 && a < 1.0) {
            return Err(invalid("is.defensive", format!("{a} must be in (0, 1), e.g. 0.1")));
        }
        let n = self.dim();
        let mut weights: Vec<f64> = self.log_weights.iter().map(|l| (1.0 - a) * l.exp()).collect();
        weights.push(a);
        let mut components = self.components;
        components.push(Gaussian::shifted(vec![0.0; n]));
        Self::new(components, &weights)
    }

    /// The components.
    pub fn components(&self) -> &[Gaussian] {
        &self.components
    }

    /// The input dimension.
    pub fn dim(&self) -> usize {
        self.components[0].mean.len()
    }

    /// `ln φ(u) − ln h(u)`: the log importance weight (log-sum-exp over the components), with
    /// `z` as scratch of the input dimension.
    pub fn log_weight(&self, u: &[f64], z: &mut [f64]) -> f64 {
        let mut terms = [0.0f64; 16];
        let mut many = Vec::new();
        let k = self.components.len();
        let t: &mut [f64] = if k <= 16 {
            &mut terms[..k]
        } else {
            many.resize(k, 0.0);
            &mut many
        };
        for ((t, c), lw) in t.iter_mut().zip(&self.components).zip(&self.log_weights) {
            *t = lw + c.log_density(u, z);
        }
        let top = t.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let log_h = top + t.iter().map(|v| (v - top).exp()).sum::<f64>().ln();
        -0.5 * u.iter().map(|v| v * v).sum::<f64>() - log_h
    }

    /// Draws `u ~ h` with a uniform `pick` choosing the component and `z` standard normals.
    fn draw(&self, pick: f64, z: &[f64], u: &mut [f64]) {
        let c = self.cumulative.iter().position(|&c| pick < c).unwrap_or(self.components.len() - 1);
        self.components[c].transform(z, u);
    }
}

/// Settings of an importance-sampling estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct IsOptions {
    /// The most samples drawn (default 1e6).
    pub max_samples: u64,
    /// Stop once the coefficient of variation is at most this (default 0.05), with at least
    /// [`IsOptions::min_failures`] failed samples and `min_samples` drawn.
    pub target_cov: f64,
    /// Samples drawn before the stopping rule is first checked (default 1024).
    pub min_samples: u64,
    /// Failed samples needed before the variance estimate is believed (default 20).
    pub min_failures: u64,
    /// Seed of the random streams.
    pub seed: u64,
}

impl Default for IsOptions {
    fn default() -> Self {
        Self { max_samples: 1_000_000, target_cov: 0.05, min_samples: 1024, min_failures: 20, seed: 1 }
    }
}

impl IsOptions {
    /// Checks the settings.
    ///
    /// # Errors
    /// A zero sample budget or a target CoV that is not a positive number.
    pub fn check(&self) -> Result<()> {
        if self.max_samples == 0 {
            return Err(invalid("samples", "the sample budget of importance sampling must be at least 1"));
        }
        if !(self.target_cov > 0.0 && self.target_cov.is_finite()) {
            return Err(invalid("target_cov", format!("{} must be a positive number, e.g. 0.05", self.target_cov)));
        }
        Ok(())
    }
}

/// An importance-sampling estimate.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct IsEstimate {
    /// `P̂_f`.
    pub pf: f64,
    /// Its coefficient of variation (infinite without a failed sample).
    pub cov: f64,
    /// The 95 % interval `P̂_f ± 1.96 σ̂` (lower end clipped at 0; `[0, 1]` without a failure).
    pub pf_ci95: [f64; 2],
    /// Samples drawn (model evaluations).
    pub samples: u64,
    /// Failed samples.
    pub failures: u64,
    /// Kish's effective sample size of the failed samples' weights, `(Σw)²/Σw²`.
    pub effective_failures: f64,
    /// The share `w_max/Σw` of the estimate that the heaviest failed sample carries.
    pub heaviest_share: f64,
    /// That sample (`u`), where the density is thinnest relative to the failure domain.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub heaviest: Vec<f64>,
}

impl IsEstimate {
    /// Why the estimate should not be believed, if it should not: no failed sample, or fewer
    /// than [`MIN_EFFECTIVE`] effective ones.
    pub fn warning(&self) -> Option<String> {
        if self.failures == 0 {
            Some(format!(
                "no sample of {} failed: the sampling density misses the failure domain, the estimate 0 is not an \
                 upper bound; use subset simulation",
                self.samples
            ))
        } else if self.effective_failures < MIN_EFFECTIVE {
            Some(format!(
                "the estimate rests on {:.1} effective failed samples (of {}): a few samples carry most of the \
                 weight, so the sampling density misses part of the failure domain and the interval is too \
                 narrow; use is-ce or subset simulation",
                self.effective_failures, self.failures
            ))
        } else {
            None
        }
    }
}

/// Sums of one block: `Σw`, `Σw²`, failures, and the heaviest failed sample.
#[derive(Clone, Default)]
struct Sums {
    w: f64,
    w2: f64,
    failures: u64,
    non_finite: u64,
    w_max: f64,
    heaviest: Vec<f64>,
}

/// Estimates `P(Y(U) > threshold)`, `U ~ N(0, I)`, by importance sampling from `density`.
///
/// # Errors
/// Bad settings, a density of another dimension, a non-finite response, or a cancelled run.
pub fn estimate(
    g: &dyn ResponseU,
    threshold: f64,
    density: &Mixture,
    opts: &IsOptions,
    ctx: &RunContext,
) -> Result<IsEstimate> {
    estimate_watching(g, threshold, density, opts, f64::INFINITY, ctx)
}

/// [`estimate`], but it returns early, before the target CoV, once one failed sample carries
/// more than `stop_share` of the estimate after at least `min_samples` samples: the density
/// is then thin where that sample lies (a design point it is not centred on), and sampling on
/// until its CoV reaches the target only spends evaluations on an estimate `is` replaces by one
/// from a density with a component there. Such an early result has
/// [`IsEstimate::heaviest_share`] above `stop_share`; its CoV is usually above the target.
///
/// # Errors
/// As [`estimate`].
pub fn estimate_watching(
    g: &dyn ResponseU,
    threshold: f64,
    density: &Mixture,
    opts: &IsOptions,
    stop_share: f64,
    ctx: &RunContext,
) -> Result<IsEstimate> {
    opts.check()?;
    let n = g.dim();
    if density.dim() != n {
        return Err(invalid("importance sampling", "the sampling density has another dimension than the inputs"));
    }
    let blocks_total = opts.max_samples.div_ceil(BLOCK as u64);
    let block = |k: u64| -> Sums {
        let m = (opts.max_samples - k * BLOCK as u64).min(BLOCK as u64) as usize;
        let mut rng = Stream::new(opts.seed, k);
        let mut z = vec![0.0; n * m];
        let mut picks = vec![0.0; m];
        standard_normal_block(&mut rng, &mut z);
        unit_block(&mut rng, &mut picks);
        let (mut u, mut x, mut work) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut s = Sums::default();
        for i in 0..m {
            density.draw(picks[i], &z[i * n..(i + 1) * n], &mut u);
            let y = g.response(&u, &mut x);
            if y > threshold {
                let w = density.log_weight(&u, &mut work).exp();
                s.w += w;
                s.w2 += w * w;
                s.failures += 1;
                if w > s.w_max {
                    s.w_max = w;
                    s.heaviest.clone_from(&u);
                }
            } else if !y.is_finite() {
                s.non_finite += 1;
            }
        }
        s
    };
    let mut total = Sums::default();
    let mut next = 0u64;
    let mut done = 0u64;
    // The first wave draws `min_samples`; each later one the blocks the CoV so far says are still
    // needed (at most as many as are drawn already). The waves depend only on the sums in block
    // order, never on the threads, so the bits do not either.
    let mut wave = opts.min_samples.div_ceil(BLOCK as u64).max(1);
    while next < blocks_total {
        let end = (next + wave).min(blocks_total);
        let sums: Vec<Sums> = (next..end).into_par_iter().map(block).collect();
        for s in sums {
            total.w += s.w;
            total.w2 += s.w2;
            total.failures += s.failures;
            total.non_finite += s.non_finite;
            if s.w_max > total.w_max {
                total.w_max = s.w_max;
                total.heaviest = s.heaviest;
            }
        }
        done = (end * BLOCK as u64).min(opts.max_samples);
        next = end;
        ctx.check("importance sampling")?;
        ctx.progress(done, opts.max_samples);
        let e = summarise(&total, done);
        if done >= opts.min_samples && total.failures >= opts.min_failures && e.cov <= opts.target_cov {
            break;
        }
        if done >= opts.min_samples && e.heaviest_share > stop_share {
            break;
        }
        wave = next_wave(&e, opts, end);
    }
    if total.non_finite > 0 {
        return Err(Error::NotApplicable {
            method: "importance sampling".into(),
            message: format!(
                "{} of {done} samples gave a non-finite error: the inputs reach a singular or undefined pose; narrow \
                 the input distributions",
                total.non_finite
            ),
        });
    }
    Ok(summarise(&total, done))
}

/// The blocks of the next wave after `blocks` blocks gave the estimate `e`: with enough failed
/// samples, the samples the CoV's `1/√N` law predicts for the target (`N·(CoV/target)²`, 10 %
/// over), else as many as are drawn; at least one block and at most as many as are drawn
/// (doubling), so that a CoV estimated too low early costs at most one wave of overshoot.
fn next_wave(e: &IsEstimate, opts: &IsOptions, blocks: u64) -> u64 {
    if e.failures < opts.min_failures || !e.cov.is_finite() {
        return blocks;
    }
    let needed = e.samples as f64 * (e.cov / opts.target_cov).powi(2) * 1.1;
    let more = ((needed - e.samples as f64) / BLOCK as f64).ceil();
    if more >= blocks as f64 { blocks } else { (more as u64).max(1) }
}

/// The estimate from the sums of `n` samples.
fn summarise(s: &Sums, n: u64) -> IsEstimate {
    let nf = n as f64;
    let pf = s.w / nf;
    let var = ((s.w2 / nf - pf * pf) / nf).max(0.0);
    let sd = var.sqrt();
    let cov = if s.failures == 0 { f64::INFINITY } else { sd / pf };
    let pf_ci95 = if s.failures == 0 { [0.0, 1.0] } else { [(pf - Z975 * sd).max(0.0), (pf + Z975 * sd).min(1.0)] };
    let effective_failures = if s.w2 > 0.0 { s.w * s.w / s.w2 } else { 0.0 };
    IsEstimate {
        pf,
        cov,
        pf_ci95,
        samples: n,
        failures: s.failures,
        effective_failures,
        heaviest_share: if s.w > 0.0 { s.w_max / s.w } else { 0.0 },
        heaviest: s.heaviest.clone(),
    }
}

/// The mixture centred on design points `u*_k` with weights `Φ(−β_k)` (unit covariances): the
/// FORM-based importance density (Melchers 1989, Structural Safety 6; multi-point form of Au &
/// Beck 1999). A point whose `Φ(−β)` underflows gets the smallest positive weight.
///
/// # Errors
/// No design point, or points of different dimensions.
pub fn design_point_mixture(points: &[(f64, Vec<f64>)]) -> Result<Mixture> {
    if points.is_empty() {
        return Err(invalid("importance sampling", "no design point to centre the sampling density on"));
    }
    let weights: Vec<f64> =
        points.iter().map(|(beta, _)| crate::special::norm_cdf(-beta).max(f64::MIN_POSITIVE)).collect();
    Mixture::new(points.iter().map(|(_, u)| Gaussian::shifted(u.clone())).collect(), &weights)
}

/// The mixture of `components` with weights `Φ(−β_k)` from their design points' `β_k`
/// ([`design_point_mixture`] with any covariances, e.g. the curvature-fitted ones of
/// [`super::sorm::tangent_covariance`]).
///
/// # Errors
/// No component, or components of different dimensions.
pub fn beta_weighted_mixture(components: Vec<(f64, Gaussian)>) -> Result<Mixture> {
    if components.is_empty() {
        return Err(invalid("importance sampling", "no design point to centre the sampling density on"));
    }
    let weights: Vec<f64> =
        components.iter().map(|(beta, _)| crate::special::norm_cdf(-beta).max(f64::MIN_POSITIVE)).collect();
    Mixture::new(components.into_iter().map(|(_, g)| g).collect(), &weights)
}

/// Settings of the cross-entropy adaptation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CeOptions {
    /// Samples per adaptation level (default 2000).
    pub samples_per_level: usize,
    /// The elite fraction ρ: each level's threshold is the `1 − ρ` quantile of the responses
    /// (default 0.1).
    pub rho: f64,
    /// The most adaptation levels before the run counts as not converged (default 40).
    pub max_levels: usize,
}

impl Default for CeOptions {
    fn default() -> Self {
        Self { samples_per_level: 2000, rho: 0.1, max_levels: 40 }
    }
}

/// The adapted density and what the adaptation cost.
#[derive(Debug, Clone, PartialEq)]
pub struct CeDensity {
    /// The final Gaussian.
    pub density: Mixture,
    /// The intermediate thresholds, the last being the failure threshold.
    pub thresholds: Vec<f64>,
    /// Model evaluations of the adaptation.
    pub evaluations: u64,
}

/// Adapts a single Gaussian `N(μ, Σ)` (full covariance) to the failure domain by the multilevel
/// cross-entropy method (Rubinstein & Kroese 2004, Algorithm 3.4.1; Kurtz & Song 2013 for
/// reliability): start from `N(0, I)`; at each level draw `samples_per_level` samples, take the
/// threshold `γ = min(threshold, q_{1−ρ}(Y))`, and refit μ and Σ to the elite samples (`Y ≥ γ`)
/// weighted by `φ/h` (the cross-entropy optimum within the Gaussian family); stop when
/// `γ = threshold`. One Gaussian with zero mean and a long axis covers both lobes of a
/// symmetric failure set `‖δp‖ > e` (±δp), which a mixture of the two design points only
/// approximates.
///
/// # Errors
/// Bad settings, a level that does not raise its threshold (a response that is flat in the
/// tail), no convergence within `max_levels`, or a cancelled run.
pub fn cross_entropy(
    g: &dyn ResponseU,
    threshold: f64,
    opts: &CeOptions,
    seed: u64,
    ctx: &RunContext,
) -> Result<CeDensity> {
    let n = g.dim();
    let m = opts.samples_per_level;
    if !(opts.rho > 0.0 && opts.rho < 0.5) {
        return Err(invalid("is.rho", format!("{} must be in (0, 0.5), e.g. 0.1", opts.rho)));
    }
    let elite = ((m as f64) * opts.rho).floor() as usize;
    if elite < 2 * n + 2 {
        return Err(invalid(
            "is.samples_per_level",
            format!("{m} samples a level leave {elite} elite samples for {n} inputs: give at least {}", {
                ((2 * n + 2) as f64 / opts.rho).ceil()
            }),
        ));
    }
    let mut density = Mixture::single(Gaussian::shifted(vec![0.0; n]));
    let mut thresholds = Vec::new();
    let mut evaluations = 0u64;
    let blocks = m.div_ceil(BLOCK);
    for level in 0..opts.max_levels {
        ctx.check("cross-entropy importance sampling")?;
        // Level ℓ's blocks use streams (ℓ + 1)·2³² + k of the seed: apart from the estimate's.
        let draws: Vec<(Vec<f64>, Vec<f64>)> = (0..blocks as u64)
            .into_par_iter()
            .map(|k| {
                let cnt = (m - k as usize * BLOCK).min(BLOCK);
                let mut rng = Stream::new(seed, ((level as u64 + 1) << 32) + k);
                let mut z = vec![0.0; n * cnt];
                let mut picks = vec![0.0; cnt];
                standard_normal_block(&mut rng, &mut z);
                unit_block(&mut rng, &mut picks);
                let mut us = vec![0.0; n * cnt];
                let mut ys = vec![0.0; cnt];
                let mut x = vec![0.0; n];
                for i in 0..cnt {
                    let u = &mut us[i * n..(i + 1) * n];
                    density.draw(picks[i], &z[i * n..(i + 1) * n], u);
                    ys[i] = g.response(u, &mut x);
                }
                (us, ys)
            })
            .collect();
        let us: Vec<f64> = draws.iter().flat_map(|d| d.0.iter().copied()).collect();
        let ys: Vec<f64> = draws.iter().flat_map(|d| d.1.iter().copied()).collect();
        evaluations += m as u64;
        if let Some(bad) = ys.iter().position(|y| !y.is_finite()) {
            return Err(Error::NotApplicable {
                method: "is-ce".into(),
                message: format!(
                    "sample {bad} of adaptation level {level} gave a non-finite error: the inputs reach a singular or \
                     undefined pose; narrow the input distributions"
                ),
            });
        }
        let mut sorted = ys.clone();
        sorted.sort_by(|a, b| b.total_cmp(a));
        let gamma = sorted[elite - 1].min(threshold);
        if let Some(&last) = thresholds.last()
            && gamma <= last
        {
            return Err(Error::NotApplicable {
                method: "is-ce".into(),
                message: format!(
                    "the cross-entropy adaptation did not raise its threshold at level {level} ({gamma:e} after \
                     {last:e}): the response is flat in the tail; use subset simulation or more samples a level"
                ),
            });
        }
        thresholds.push(gamma);
        // Refit to the elite samples, weighted by φ/h.
        let mut work = vec![0.0; n];
        let mut ws = Vec::new();
        let mut rows = Vec::new();
        for (i, &y) in ys.iter().enumerate() {
            if y >= gamma {
                let u = &us[i * n..(i + 1) * n];
                ws.push(density.log_weight(u, &mut work));
                rows.push(i);
            }
        }
        let ws = tempered_weights(&ws, (rows.len() as f64 * 0.5).max((2 * n + 2) as f64));
        let sw: f64 = ws.iter().sum();
        let mut mean = vec![0.0; n];
        for (&i, w) in rows.iter().zip(&ws) {
            for (m, u) in mean.iter_mut().zip(&us[i * n..(i + 1) * n]) {
                *m += w * u / sw;
            }
        }
        let mut cov = DMatrix::zeros(n, n);
        for (&i, w) in rows.iter().zip(&ws) {
            let u = &us[i * n..(i + 1) * n];
            for a in 0..n {
                for b in 0..=a {
                    cov[(a, b)] += w / sw * (u[a] - mean[a]) * (u[b] - mean[b]);
                }
            }
        }
        for a in 0..n {
            for b in 0..a {
                cov[(b, a)] = cov[(a, b)];
            }
            // A floor on the variances keeps the density proper when the elite set is thin in a
            // direction (1e-4 of the standard normal's).
            cov[(a, a)] += 1e-4;
        }
        density = Mixture::single(Gaussian::new(mean, &cov)?);
        ctx.progress(level as u64 + 1, opts.max_levels as u64);
        if gamma >= threshold {
            return Ok(CeDensity { density, thresholds, evaluations });
        }
    }
    Err(Error::NotApplicable {
        method: "is-ce".into(),
        message: format!(
            "the cross-entropy adaptation did not reach the limit in {} levels (last threshold {:e} of {threshold:e}); \
             raise is.max_levels or use subset simulation",
            opts.max_levels,
            thresholds.last().copied().unwrap_or(f64::NAN)
        ),
    })
}

/// The elite samples' weights `w^τ` from their logarithms, with the largest `τ ∈ [0, 1]` whose
/// effective sample size `(Σw^τ)²/Σw^{2τ}` is at least `min_ess` (bisection, 30 steps).
///
/// With `τ = 1` the refit is the cross-entropy optimum; but in many dimensions the weights
/// `φ/h` of a few elite samples dominate, and a covariance fitted to them collapses in the
/// directions the failure set does not constrain (the null space of the error map), which makes
/// the next density far too narrow there. Tempering keeps at least `min_ess` samples in the fit
/// (`τ = 0`: the elite samples' plain mean and covariance, which keep `h`'s spread in those
/// directions); the estimate stays unbiased for any density, only its efficiency depends on it.
fn tempered_weights(log_w: &[f64], min_ess: f64) -> Vec<f64> {
    let top = log_w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let at = |tau: f64| -> Vec<f64> { log_w.iter().map(|l| (tau * (l - top)).exp()).collect() };
    let ess = |w: &[f64]| {
        let (s, s2) = w.iter().fold((0.0, 0.0), |(a, b), v| (a + v, b + v * v));
        s * s / s2
    };
    let full = at(1.0);
    if ess(&full) >= min_ess {
        return full;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if ess(&at(mid)) >= min_ess {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    at(lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Y = u₁`, one input: `P(Y > b) = Φ(−b)`.
    struct Line;
    impl ResponseU for Line {
        fn dim(&self) -> usize {
            1
        }
        fn response(&self, u: &[f64], _: &mut [f64]) -> f64 {
            u[0]
        }
    }

    #[test]
    fn shifted_density_recovers_the_normal_tail() {
        // Reference: Φ(−4) = 3.167124183311992e-5 (closed form); tolerance: the stated interval.
        let d = design_point_mixture(&[(4.0, vec![4.0])]).unwrap();
        let opts = IsOptions { target_cov: 0.02, ..IsOptions::default() };
        let e = estimate(&Line, 4.0, &d, &opts, &RunContext::new()).unwrap();
        let exact = 3.167124183311992e-5;
        assert!(e.pf_ci95[0] <= exact && exact <= e.pf_ci95[1], "{e:?}");
        assert!(e.cov <= 0.02 && e.samples < 20_000, "{e:?}");
    }

    #[test]
    fn same_seed_same_bits() {
        let d = design_point_mixture(&[(3.0, vec![3.0])]).unwrap();
        let opts = IsOptions::default();
        let a = estimate(&Line, 3.0, &d, &opts, &RunContext::new()).unwrap();
        let b = estimate(&Line, 3.0, &d, &opts, &RunContext::new()).unwrap();
        assert_eq!(a, b);
    }
}
