//! Subset simulation (Au & Beck 2001, "Estimation of small failure probabilities in high
//! dimensions by subset simulation", Probabilistic Engineering Mechanics 16(4), 263–277) in
//! standard normal space.
//!
//! `P_f = P(F₁) Π P(F_{j+1} | F_j)` with `F_j = {Y > b_j}`: level 0 draws `N` independent
//! samples; each intermediate threshold `b_j` is the sample `1 − p₀` quantile of the level's
//! responses, and the `N p₀` samples above it seed Markov chains of `1/p₀` states each, which
//! sample the next level conditionally on `F_j` — by the modified Metropolis algorithm
//! (component-wise, Au & Beck §4.2, Gaussian proposals) or by the preconditioned Crank–Nicolson
//! proposal (Cotter et al. 2013, Statistical Science 28; for subset simulation Papaioannou et al.
//! 2015, Probabilistic Engineering Mechanics 41), both reversible with respect to `N(0, I)`.
//! The proposal's spread adapts between levels towards an acceptance rate of 0.44 (Papaioannou
//! et al. 2015, §4), so every level is sampled by a fixed kernel.
//!
//! The coefficient of variation is Au & Beck's Eq. 29 per level — the chains' correlation
//! `γ_j = 2 Σ_{k=1}^{N_s−1} (1 − k/N_s) ρ_j(k)` from the indicator autocovariances `R_j(k)` —
//! combined over the levels by the sampler's behaviour on separate failure lobes (±δp). A
//! modified-Metropolis chain moves one coordinate at a time and never crosses from one lobe to
//! the other, so the share of seeds each lobe got at the first level carries through every later
//! level and the level estimates are strongly correlated: its stated CoV is Au & Beck's bound for
//! fully correlated levels, `δ = Σ_j δ_j`. A pCN proposal moves every coordinate at once and its
//! chains do cross, so the levels are nearly independent and its stated CoV is
//! `δ = √(Σ_j δ_j²)`. Measured over 20 seeds (docs/benchmarks.md): on `|x| > 4.89` (Pf = 1e-6)
//! modified Metropolis spreads 0.83 against a stated 0.86 (`√(Σ δ_j²)` would claim 0.35), pCN
//! 0.28 against 0.30; at point A of the SOFM arm (Pf = 1.0e-6, 10⁴ samples a level) 0.25 against
//! 0.32 and 0.09 against 0.12. Both are reported (`cov_correlated`, `cov_uncorrelated`).
//!
//! Level 0's block `k` uses stream `k` of the seed, level `j`'s chain `c` stream
//! `j·2³² + c`; chains run in parallel and are collected in order: the same seed gives the same
//! bits whatever the number of threads.

use super::context::RunContext;
use super::importance::ResponseU;
use crate::error::{Error, Result, invalid};
use crate::par::prelude::*;
use crate::random::{Stream, standard_normal, standard_normal_block, unit_block};

/// The Markov-chain sampler of the conditional levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Sampler {
    /// The modified (component-wise) Metropolis algorithm of Au & Beck (2001).
    Mma,
    /// The preconditioned Crank–Nicolson proposal (the default: its chains cross between the
    /// lobes of a two-lobed failure set, so its levels are nearly independent and its estimate
    /// 2–3 times less variable than the modified Metropolis algorithm's at the same cost).
    #[default]
    Pcn,
}

impl Sampler {
    /// The sampler in words, as in results.
    pub fn description(self) -> &'static str {
        match self {
            Self::Mma => "modified Metropolis (component-wise)",
            Self::Pcn => "preconditioned Crank–Nicolson",
        }
    }
}

impl std::str::FromStr for Sampler {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "mma" => Ok(Self::Mma),
            "pcn" => Ok(Self::Pcn),
            _ => Err(invalid("subset.sampler", format!("unknown sampler `{s}`: choose mma or pcn"))),
        }
    }
}

/// Settings of subset simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SubsetOptions {
    /// Samples per level `N` (default 2000); `N p₀` must be a whole number dividing `N`.
    pub samples_per_level: usize,
    /// The conditional probability of each level `p₀` (default 0.1).
    pub p0: f64,
    /// The conditional sampler (default the preconditioned Crank–Nicolson proposal).
    pub sampler: Sampler,
    /// The most levels before the run counts as not converged (default 30: `p₀³⁰ = 1e-30`).
    pub max_levels: usize,
    /// Seed of the random streams.
    pub seed: u64,
}

impl Default for SubsetOptions {
    fn default() -> Self {
        Self { samples_per_level: 2000, p0: 0.1, sampler: Sampler::Pcn, max_levels: 30, seed: 1 }
    }
}

/// One level of a subset simulation.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Level {
    /// The level's threshold `b_j` (the failure threshold at the last level).
    pub threshold: f64,
    /// The conditional probability `P(F_{j+1} | F_j)` estimated at this level.
    pub probability: f64,
    /// Its coefficient of variation (Au & Beck Eq. 29).
    pub cov: f64,
    /// The chain correlation factor `γ_j` (0 at level 0).
    pub gamma: f64,
    /// The acceptance rate of the chains that sampled this level (none at level 0).
    pub acceptance: Option<f64>,
}

/// The result of a subset simulation.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SubsetEstimate {
    /// `P̂_f`.
    pub pf: f64,
    /// The stated coefficient of variation (it sets the interval): `√(Σ δ_j²)` for the
    /// preconditioned Crank–Nicolson sampler, `Σ δ_j` for the modified Metropolis algorithm (see
    /// the module's notes).
    pub cov: f64,
    /// The coefficient of variation with uncorrelated levels, `√(Σ δ_j²)`.
    pub cov_uncorrelated: f64,
    /// The coefficient of variation with fully correlated levels, `Σ δ_j` (Au & Beck's bound).
    pub cov_correlated: f64,
    /// 95 % interval `P̂_f·exp(±1.96 δ)` (lognormal: the product of the levels' estimates).
    pub pf_ci95: [f64; 2],
    /// The levels, the first at the unconditional samples.
    pub levels: Vec<Level>,
    /// Model evaluations.
    pub evaluations: u64,
    /// Set when the run ended at `max_levels` short of the limit: the estimate's last level is
    /// then the limit itself from the last intermediate one, and where no sample of it fails the
    /// result is the bound `P_f ≤ p₀^levels` (the interval's upper end).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub note: Option<String>,
}

/// Block size of level 0.
const BLOCK: usize = 256;

/// Estimates `P(Y(U) > threshold)`, `U ~ N(0, I)`, by subset simulation.
///
/// # Errors
/// Bad settings, a non-finite response, no progress between levels (a response that is flat),
/// or a cancelled run. A run that ends at `max_levels` short of the limit returns its estimate
/// (or the bound `P_f ≤ p₀^levels` where nothing fails) with [`SubsetEstimate::note`].
pub fn subset(g: &dyn ResponseU, threshold: f64, opts: &SubsetOptions, ctx: &RunContext) -> Result<SubsetEstimate> {
    let n = g.dim();
    let big_n = opts.samples_per_level;
    if !(opts.p0 > 0.0 && opts.p0 <= 0.5) {
        return Err(invalid("subset.p0", format!("{} must be in (0, 0.5], e.g. 0.1", opts.p0)));
    }
    let seeds = (big_n as f64 * opts.p0).round() as usize;
    if seeds == 0 || !big_n.is_multiple_of(seeds) || (seeds as f64 - big_n as f64 * opts.p0).abs() > 1e-9 {
        return Err(invalid(
            "subset.samples_per_level",
            format!(
                "{big_n} samples a level with p0 = {}: N·p0 must be a whole number that divides N (e.g. 1000, 2000 \
                 or 10000 with p0 = 0.1)",
                opts.p0
            ),
        ));
    }
    if big_n < 100 {
        return Err(invalid(
            "subset.samples_per_level",
            format!("{big_n} is too few: give at least 100 (default 2000)"),
        ));
    }
    let chain_len = big_n / seeds;
    // Level 0: independent samples.
    let blocks = big_n.div_ceil(BLOCK);
    let parts: Vec<(Vec<f64>, Vec<f64>)> = (0..blocks as u64)
        .into_par_iter()
        .map(|k| {
            let cnt = (big_n - k as usize * BLOCK).min(BLOCK);
            let mut rng = Stream::new(opts.seed, k);
            let mut us = vec![0.0; n * cnt];
            standard_normal_block(&mut rng, &mut us);
            let mut x = vec![0.0; n];
            let ys = (0..cnt).map(|i| g.response(&us[i * n..(i + 1) * n], &mut x)).collect();
            (us, ys)
        })
        .collect();
    let mut us: Vec<f64> = parts.iter().flat_map(|p| p.0.iter().copied()).collect();
    let mut ys: Vec<f64> = parts.iter().flat_map(|p| p.1.iter().copied()).collect();
    check_finite(&ys, 0)?;
    let mut evaluations = big_n as u64;
    let mut levels: Vec<Level> = Vec::new();
    // The chain structure of the current population: `None` at level 0 (independent).
    let mut chained = false;
    let mut acceptance: Option<f64> = None;
    let mut spread = match opts.sampler {
        Sampler::Mma => 1.0,
        Sampler::Pcn => 0.6,
    };
    let mut pf = 1.0;
    let mut note = None;
    for level in 0..=opts.max_levels {
        ctx.check("subset simulation")?;
        let mut order: Vec<usize> = (0..big_n).collect();
        order.sort_by(|&a, &b| ys[b].total_cmp(&ys[a]).then(a.cmp(&b)));
        let b = 0.5 * (ys[order[seeds - 1]] + ys[order[seeds]]);
        let last = b >= threshold || level == opts.max_levels;
        let t = if last { threshold } else { b };
        let indicator: Vec<bool> = ys.iter().map(|&y| y > t).collect();
        let p = indicator.iter().filter(|&&f| f).count() as f64 / big_n as f64;
        let (cov, gamma) = level_cov(&indicator, p, chained, seeds, chain_len);
        levels.push(Level { threshold: t, probability: p, cov, gamma, acceptance });
        let reached = pf;
        pf *= p;
        if last {
            if b < threshold {
                note = Some(if p > 0.0 {
                    format!(
                        "subset simulation reached its {} levels short of the limit (last threshold {b:e} of \
                         {threshold:e}, P = {reached:e}): its last level estimates the limit from there in one step, \
                         so the estimate and its CoV are rough; raise subset.max_levels for a proper one",
                        opts.max_levels
                    )
                } else {
                    format!(
                        "subset simulation reached its {} levels short of the limit (last threshold {b:e} of \
                         {threshold:e}) and no sample of the last level fails: P_f ≤ {reached:e} (the upper end \
                         of the interval), a bound, not an estimate; raise subset.max_levels for an estimate",
                        opts.max_levels
                    )
                });
            }
            break;
        }
        if let Some(prev) = levels.len().checked_sub(2).map(|i| levels[i].threshold)
            && b <= prev
        {
            return Err(Error::NotApplicable {
                method: "subset".into(),
                message: format!(
                    "subset simulation's threshold did not rise at level {level} ({b:e} after {prev:e}): the \
                     response is flat in the tail; give more samples a level"
                ),
            });
        }
        // Seeds: the N p₀ samples above b, in order of their response (ties by index).
        let seed_rows: Vec<usize> = order[..seeds].to_vec();
        let spread_now = spread;
        let chains: Vec<(Vec<f64>, Vec<f64>, usize)> = (0..seed_rows.len())
            .into_par_iter()
            .map(|c| {
                let row = seed_rows[c];
                let mut rng = Stream::new(opts.seed, ((level as u64 + 1) << 32) + c as u64);
                run_chain(g, &us[row * n..(row + 1) * n], ys[row], b, chain_len, opts.sampler, spread_now, &mut rng)
            })
            .collect();
        let mut accepted = 0usize;
        us.clear();
        ys.clear();
        for (cu, cy, a) in chains {
            us.extend_from_slice(&cu);
            ys.extend_from_slice(&cy);
            accepted += a;
        }
        check_finite(&ys, level + 1)?;
        evaluations += (seeds * (chain_len - 1)) as u64;
        let rate = accepted as f64 / (seeds * (chain_len - 1)).max(1) as f64;
        acceptance = Some(rate);
        // Adapt the spread for the next level towards 44 % acceptance.
        spread =
            (spread * ((rate - 0.44) * 1.5).exp()).clamp(0.05, if opts.sampler == Sampler::Pcn { 1.0 } else { 3.0 });
        chained = true;
        ctx.progress(level as u64 + 1, opts.max_levels as u64);
    }
    let cov_uncorrelated = levels.iter().map(|l| l.cov * l.cov).sum::<f64>().sqrt();
    let cov_correlated = levels.iter().map(|l| l.cov).sum::<f64>();
    let cov = match opts.sampler {
        Sampler::Pcn => cov_uncorrelated,
        Sampler::Mma => cov_correlated,
    };
    let pf_ci95 = if pf > 0.0 {
        [pf * (-super::mcs::Z975 * cov).exp(), (pf * (super::mcs::Z975 * cov).exp()).min(1.0)]
    } else {
        // No failure at the last level: the bound is the probability of the level before.
        [0.0, levels[..levels.len() - 1].iter().map(|l| l.probability).product()]
    };
    Ok(SubsetEstimate { pf, cov, cov_uncorrelated, cov_correlated, pf_ci95, levels, evaluations, note })
}

fn check_finite(ys: &[f64], level: usize) -> Result<()> {
    match ys.iter().position(|y| !y.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::NotApplicable {
            method: "subset".into(),
            message: format!(
                "sample {i} of level {level} gave a non-finite error: the inputs reach a singular or undefined \
                 pose; narrow the input distributions"
            ),
        }),
    }
}

/// Au & Beck's Eq. 29: `δ_j² = (1 − p)/(N p)·(1 + γ_j)` with
/// `γ_j = 2 Σ_{k=1}^{N_s−1} (1 − k/N_s) ρ(k)`, `ρ(k) = R(k)/R(0)`,
/// `R(k) = (Σ_c Σ_{l ≤ N_s − k} I_{c,l} I_{c,l+k})/(N − k N_c) − p²`; `γ = 0` for independent
/// samples. The population lies chain after chain, each `chain_len` long.
fn level_cov(ind: &[bool], p: f64, chained: bool, chains: usize, chain_len: usize) -> (f64, f64) {
    let n = ind.len() as f64;
    if p <= 0.0 {
        return (f64::INFINITY, 0.0);
    }
    let mut gamma = 0.0;
    let r0 = p * (1.0 - p);
    if chained && r0 > 0.0 {
        for k in 1..chain_len {
            let mut s = 0usize;
            for c in 0..chains {
                let chain = &ind[c * chain_len..(c + 1) * chain_len];
                s += (0..chain_len - k).filter(|&l| chain[l] && chain[l + k]).count();
            }
            let r = s as f64 / (n - (k * chains) as f64) - p * p;
            gamma += 2.0 * (1.0 - k as f64 / chain_len as f64) * r / r0;
        }
    }
    (((1.0 - p) / (n * p) * (1.0 + gamma)).sqrt(), gamma)
}

/// One Markov chain of `len` states from a seed inside `{Y > b}`; returns the states, their
/// responses, and the number of accepted moves.
#[allow(clippy::too_many_arguments)]
fn run_chain(
    g: &dyn ResponseU,
    start: &[f64],
    y0: f64,
    b: f64,
    len: usize,
    sampler: Sampler,
    spread: f64,
    rng: &mut Stream,
) -> (Vec<f64>, Vec<f64>, usize) {
    let n = start.len();
    let mut states = Vec::with_capacity(n * len);
    let mut ys = Vec::with_capacity(len);
    let mut cur = start.to_vec();
    let mut y = y0;
    let mut cand = vec![0.0; n];
    let mut x = vec![0.0; n];
    let mut accepted = 0;
    states.extend_from_slice(&cur);
    ys.push(y);
    let mut u01 = vec![0.0; n];
    let lambda = spread;
    let rho = (1.0 - lambda * lambda).max(0.0).sqrt();
    for _ in 1..len {
        let moved = match sampler {
            Sampler::Mma => {
                unit_block(rng, &mut u01);
                let mut any = false;
                for k in 0..n {
                    let xi = cur[k] + spread * standard_normal(rng);
                    // Accept component-wise with the ratio of the standard normal densities.
                    let ratio = (0.5 * (cur[k] * cur[k] - xi * xi)).exp();
                    if u01[k] < ratio {
                        cand[k] = xi;
                        any = true;
                    } else {
                        cand[k] = cur[k];
                    }
                }
                any
            }
            Sampler::Pcn => {
                for k in 0..n {
                    cand[k] = rho * cur[k] + lambda * standard_normal(rng);
                }
                true
            }
        };
        if moved {
            let yc = g.response(&cand, &mut x);
            if yc > b || yc.is_nan() {
                cur.copy_from_slice(&cand);
                y = yc;
                accepted += 1;
            }
        }
        states.extend_from_slice(&cur);
        ys.push(y);
    }
    (states, ys, accepted)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Line;
    impl ResponseU for Line {
        fn dim(&self) -> usize {
            2
        }
        fn response(&self, u: &[f64], _: &mut [f64]) -> f64 {
            u[0]
        }
    }

    #[test]
    fn recovers_a_normal_tail() {
        // Reference Φ(−4.5) = 3.3976731247300535e-6 (closed form); tolerance: 3 stated CoVs.
        for sampler in [Sampler::Mma, Sampler::Pcn] {
            let opts = SubsetOptions { samples_per_level: 4000, sampler, ..SubsetOptions::default() };
            let r = subset(&Line, 4.5, &opts, &RunContext::new()).unwrap();
            let exact = 3.3976731247300535e-6;
            assert!((r.pf / exact - 1.0).abs() < 3.0 * r.cov, "{sampler:?}: {r:?}");
            assert!(r.levels.len() == 6, "{r:?}");
        }
    }
}
