//! Differential evolution, strategy DE/rand/1/bin (R. Storn, K. Price, "Differential evolution —
//! a simple and efficient heuristic for global optimization over continuous spaces", J. Global
//! Optimization 11, 341–359, 1997).
//!
//! One generation: for every member `x_i`, three distinct other members `r1, r2, r3` give the
//! mutant `v = x_r1 + F·(x_r2 − x_r3)`; binomial crossover takes each coordinate from `v` with
//! probability CR (and at least one, at a random index `j_rand`), else from `x_i`; the trial
//! replaces `x_i` in the next generation if it is at least as good. A mutant coordinate outside
//! the box is either bounced back between the bound and the base vector's coordinate (K. Price,
//! R. Storn, J. Lampinen, *Differential Evolution*, Springer 2005, §4.4.2) or redrawn in the
//! whole range ([`BoundHandling`]).
//!
//! The run evaluates exactly `NP·(G + 1)` points (the initial population and `G` generations);
//! it never polishes or restarts, and is reproducible bit for bit from its seed
//! (`ChaCha8Rng::seed_from_u64`).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Goal, Optimum, check_box, clip, eval};
use crate::error::{Result, invalid};

/// The control parameters of a DE run.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DeSettings {
    /// Population size NP (≥ 4).
    pub population: usize,
    /// Number of generations G.
    pub generations: usize,
    /// Differential weight F (in (0, 2]).
    pub f: f64,
    /// Crossover probability CR (in [0, 1]).
    pub cr: f64,
    /// What happens to a mutant coordinate outside the box.
    pub bounds: BoundHandling,
}

/// The treatment of mutant coordinates outside the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum BoundHandling {
    /// Drawn uniformly between the bound and the base vector's coordinate (Price, Storn &
    /// Lampinen 2005, §4.4.2).
    #[default]
    BounceBack,
    /// Drawn uniformly in the whole range (as SciPy's `differential_evolution` does).
    Reinitialize,
}

impl DeSettings {
    /// The fuzzy paper's settings (§4): 5 members per variable, 40 generations, F = CR = 0.8.
    /// The paper does not say how it keeps mutants in the box; out-of-range coordinates are
    /// redrawn in the whole range (the common default, e.g. SciPy's), which reproduces the
    /// shortfall of its maxima noted in CONVENTIONS.
    pub fn paper(dim: usize) -> Self {
        Self { population: (5 * dim).max(4), generations: 40, f: 0.8, cr: 0.8, bounds: BoundHandling::Reinitialize }
    }

    /// Checks NP ≥ 4, 0 < F ≤ 2, 0 ≤ CR ≤ 1 (Storn & Price 1997, §2).
    pub fn validate(&self) -> Result<()> {
        if self.population < 4 {
            return Err(invalid(
                "de.population",
                format!("NP = {} must be ≥ 4 (DE/rand/1 draws three others)", self.population),
            ));
        }
        if !(self.f > 0.0 && self.f <= 2.0) {
            return Err(invalid("de.f", format!("F = {} must lie in (0, 2]", self.f)));
        }
        if !(0.0..=1.0).contains(&self.cr) {
            return Err(invalid("de.cr", format!("CR = {} must lie in [0, 1]", self.cr)));
        }
        Ok(())
    }

    /// The number of points a run evaluates: `NP·(G + 1)`.
    pub fn evaluations(&self) -> usize {
        self.population * (self.generations + 1)
    }
}

/// Runs DE/rand/1/bin on `f` over the box `[lo, hi]` (Storn & Price 1997), seeded by `seed`.
///
/// `initial` points (clipped into the box) replace the first members of the random initial
/// population; pass none to reproduce the plain algorithm. A box of dimension 0 evaluates `f`
/// once.
pub fn differential_evolution(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    lo: &[f64],
    hi: &[f64],
    goal: Goal,
    settings: &DeSettings,
    initial: &[Vec<f64>],
    seed: u64,
) -> Result<Optimum> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    run(f, lo, hi, goal, settings, initial, &mut rng, None)
}

/// DE/rand/1/bin with a caller's generator (used by the restarts of the robust search). With a
/// `target` the run ends after the first generation (or the initial population) whose best
/// value reaches it (maximum ≥ target, minimum ≤ target), e.g. an exact zero of a norm.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    lo: &[f64],
    hi: &[f64],
    goal: Goal,
    settings: &DeSettings,
    initial: &[Vec<f64>],
    rng: &mut ChaCha8Rng,
    target: Option<f64>,
) -> Result<Optimum> {
    check_box(lo, hi)?;
    settings.validate()?;
    let dim = lo.len();
    let mut evaluations = 0;
    if dim == 0 {
        let value = eval(f, &[], &mut evaluations)?;
        return Ok(Optimum { x: Vec::new(), value, evaluations });
    }
    let np = settings.population;
    let mut pop = vec![0.0; np * dim];
    let mut cost = vec![0.0; np];
    for i in 0..np {
        let x = &mut pop[i * dim..(i + 1) * dim];
        if let Some(p) = initial.get(i) {
            if p.len() != dim {
                return Err(invalid("de.initial", format!("an initial point has {} values, the box {dim}", p.len())));
            }
            x.copy_from_slice(p);
            clip(x, lo, hi);
        } else {
            for ((v, &l), &h) in x.iter_mut().zip(lo).zip(hi) {
                *v = l + (h - l) * rng.random::<f64>();
            }
        }
        cost[i] = goal.internal(eval(f, x, &mut evaluations)?);
    }
    let mut next = pop.clone();
    let mut trial = vec![0.0; dim];
    let reached = |cost: &[f64]| target.is_some_and(|t| cost.iter().any(|&c| c <= goal.internal(t)));
    for _ in 0..settings.generations {
        if reached(&cost) {
            break;
        }
        for i in 0..np {
            let r1 = pick(rng, np, &[i]);
            let r2 = pick(rng, np, &[i, r1]);
            let r3 = pick(rng, np, &[i, r1, r2]);
            let j_rand = rng.random_range(0..dim);
            for j in 0..dim {
                let xi = pop[i * dim + j];
                let base = pop[r1 * dim + j];
                trial[j] = if j == j_rand || rng.random::<f64>() < settings.cr {
                    let v = base + settings.f * (pop[r2 * dim + j] - pop[r3 * dim + j]);
                    if v >= lo[j] && v <= hi[j] {
                        v
                    } else {
                        match settings.bounds {
                            BoundHandling::BounceBack if v < lo[j] => lo[j] + rng.random::<f64>() * (base - lo[j]),
                            BoundHandling::BounceBack => hi[j] - rng.random::<f64>() * (hi[j] - base),
                            BoundHandling::Reinitialize => lo[j] + rng.random::<f64>() * (hi[j] - lo[j]),
                        }
                    }
                } else {
                    xi
                };
            }
            let c = goal.internal(eval(f, &trial, &mut evaluations)?);
            let dst = &mut next[i * dim..(i + 1) * dim];
            if c <= cost[i] {
                dst.copy_from_slice(&trial);
                cost[i] = c;
            } else {
                dst.copy_from_slice(&pop[i * dim..(i + 1) * dim]);
            }
        }
        std::mem::swap(&mut pop, &mut next);
    }
    let best = (0..np).min_by(|&a, &b| cost[a].total_cmp(&cost[b])).unwrap_or(0);
    Ok(Optimum { x: pop[best * dim..(best + 1) * dim].to_vec(), value: goal.internal(cost[best]), evaluations })
}

/// A uniformly drawn index in `0..n` different from every index in `not`.
fn pick(rng: &mut ChaCha8Rng, n: usize, not: &[usize]) -> usize {
    loop {
        let r = rng.random_range(0..n);
        if !not.contains(&r) {
            return r;
        }
    }
}
