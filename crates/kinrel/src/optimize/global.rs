//! The robust global search for non-smooth, non-convex problems over a box, where no
//! certificate is available (parallel manipulators, the exact model).
//!
//! 1. The caller's seed points (e.g. box vertices with a grid of clearance angles) are evaluated;
//!    the best of them enter the first restart's population.
//! 2. Restarts of DE/rand/1/bin (Storn & Price 1997) with a larger population and more
//!    generations than the paper's; every restart but the first starts from a fresh random
//!    population of its own seed.
//! 3. Each restart's best point is polished by the bounded compass search
//!    ([`super::local::compass_search`], Kolda, Lewis & Torczon 2003).
//!
//! Stopping rule: after at least `min_restarts` restarts, stop as soon as two restarts' polished
//! values agree with the best value to `agree` (relative), or when `max_restarts` restarts or
//! `max_evaluations` points are spent; with a `target` (a value known to be optimal, e.g. a
//! certified bound), as soon as a restart reaches it; with `stop_at_target` also within a DE run
//! (at the generation that reaches it; no polish if it attains it exactly) or before any
//! restart (a seed reaching it, polished). The result says which rule ended the search. The search is a heuristic: it gives no
//! bound.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::de::{self, DeSettings};
use super::local::{CompassSettings, compass_search};
use super::{Goal, Optimum, check_box, clip, eval};
use crate::error::{Result, invalid};

/// Settings of the robust search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustSettings {
    /// Population per variable of each DE restart (NP = max(20, this × dim)).
    pub population_per_variable: usize,
    /// Generations per restart.
    pub generations: usize,
    /// DE differential weight.
    pub f: f64,
    /// DE crossover probability.
    pub cr: f64,
    /// Restarts always run.
    pub min_restarts: usize,
    /// Restarts at most.
    pub max_restarts: usize,
    /// Relative agreement of two restarts that ends the search.
    pub agree: f64,
    /// Evaluation budget (checked between restarts).
    pub max_evaluations: usize,
    /// The polish.
    pub polish: CompassSettings,
    /// A value known to be optimal if reached (default none): stop after the first restart
    /// whose best value reaches it (minimum ≤ target, maximum ≥ target), e.g. a certified lower
    /// bound of a minimum with its tolerance.
    pub target: Option<f64>,
    /// With a `target`, also end a DE run at the generation that reaches it, and skip the
    /// restarts when a seed reaches it (default false: every restart runs all its generations).
    pub stop_at_target: bool,
}

impl Default for RobustSettings {
    fn default() -> Self {
        Self {
            population_per_variable: 4,
            generations: 150,
            f: 0.7,
            cr: 0.9,
            min_restarts: 2,
            max_restarts: 6,
            agree: 1e-9,
            max_evaluations: 200_000,
            polish: CompassSettings::default(),
            target: None,
            stop_at_target: false,
        }
    }
}

/// Why the robust search stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Stop {
    /// Two restarts agreed with the best value.
    Agreement,
    /// `max_restarts` were run.
    Restarts,
    /// The evaluation budget was spent.
    Budget,
    /// A restart reached the target value.
    Target,
}

/// The result of a robust search.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustOptimum {
    /// The best point, its value and every point evaluated.
    pub optimum: Optimum,
    /// The restarts run.
    pub restarts: usize,
    /// What ended the search.
    pub stop: Stop,
}

/// Searches the box `[lo, hi]` for the largest or smallest value of `f`, starting from the
/// `seeds` (clipped into the box); see the module documentation for the method and stopping rule.
pub fn robust_search(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    lo: &[f64],
    hi: &[f64],
    goal: Goal,
    seeds: &[Vec<f64>],
    settings: &RobustSettings,
    seed: u64,
) -> Result<RobustOptimum> {
    check_box(lo, hi)?;
    if settings.max_restarts == 0 || settings.min_restarts > settings.max_restarts {
        return Err(invalid("search.restarts", "need 1 ≤ min_restarts ≤ max_restarts"));
    }
    let dim = lo.len();
    let mut evaluations = 0;
    if dim == 0 || lo == hi {
        let value = eval(f, lo, &mut evaluations)?;
        return Ok(RobustOptimum {
            optimum: Optimum { x: lo.to_vec(), value, evaluations },
            restarts: 0,
            stop: Stop::Agreement,
        });
    }
    let de = DeSettings {
        population: (settings.population_per_variable * dim).max(20),
        generations: settings.generations,
        f: settings.f,
        cr: settings.cr,
        bounds: de::BoundHandling::BounceBack,
    };
    // Seeds, best first (internal cost ascending).
    let mut scored: Vec<(f64, Vec<f64>)> = Vec::with_capacity(seeds.len());
    for s in seeds {
        if s.len() != dim {
            return Err(invalid("search.seeds", format!("a seed has {} values, the box {dim}", s.len())));
        }
        let mut x = s.clone();
        clip(&mut x, lo, hi);
        let v = eval(f, &x, &mut evaluations)?;
        scored.push((goal.internal(v), x));
    }
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best: Option<Optimum> =
        scored.first().map(|(c, x)| Optimum { x: x.clone(), value: goal.internal(*c), evaluations: 0 });
    let initial: Vec<Vec<f64>> = scored.iter().take(de.population / 2).map(|(_, x)| x.clone()).collect();
    let mut finals: Vec<f64> = Vec::new();
    let mut restarts = 0;
    let early = settings.target.filter(|_| settings.stop_at_target);
    if let (Some(t), Some(b)) = (early, best.as_ref())
        && goal.internal(b.value) <= goal.internal(t)
    {
        let mut optimum =
            if b.value == t { b.clone() } else { compass_search(f, lo, hi, goal, &b.x, b.value, &settings.polish)? };
        optimum.evaluations += evaluations;
        return Ok(RobustOptimum { optimum, restarts: 0, stop: Stop::Target });
    }
    let stop = loop {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (restarts as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let start = if restarts == 0 { &initial[..] } else { &[] };
        let r = de::run(f, lo, hi, goal, &de, start, &mut rng, early)?;
        evaluations += r.evaluations;
        // A run that attained the target exactly needs no polish (a norm's zero cannot improve).
        let p = if early.is_some_and(|t| r.value == t) {
            Optimum { evaluations: 0, ..r }
        } else {
            compass_search(f, lo, hi, goal, &r.x, r.value, &settings.polish)?
        };
        evaluations += p.evaluations;
        restarts += 1;
        finals.push(p.value);
        if best.as_ref().is_none_or(|b| goal.internal(p.value) < goal.internal(b.value)) {
            best = Some(Optimum { x: p.x, value: p.value, evaluations: 0 });
        }
        let b = best.as_ref().map_or(0.0, |b| b.value);
        if let Some(t) = settings.target
            && goal.internal(b) <= goal.internal(t)
        {
            break Stop::Target;
        }
        let agreeing =
            finals.iter().filter(|&&v| (v - b).abs() <= settings.agree * b.abs().max(f64::MIN_POSITIVE)).count();
        if restarts >= settings.min_restarts && agreeing >= 2 {
            break Stop::Agreement;
        }
        if restarts >= settings.max_restarts {
            break Stop::Restarts;
        }
        if evaluations >= settings.max_evaluations {
            break Stop::Budget;
        }
    };
    let mut optimum = best.unwrap_or(Optimum { x: lo.to_vec(), value: f64::NAN, evaluations: 0 });
    optimum.evaluations = evaluations;
    Ok(RobustOptimum { optimum, restarts, stop })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reached_target_ends_the_search() {
        // Reference: the sphere Σ x² has its minimum 0 at the origin (inside the box); with the
        // target 1e-12 the first restart that reaches it ends the search, and never later than
        // the agreement rule.
        let f = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
        let (lo, hi) = ([-1.0; 4], [2.0; 4]);
        let plain = robust_search(&f, &lo, &hi, Goal::Minimize, &[], &RobustSettings::default(), 4).unwrap();
        let st = RobustSettings { target: Some(1e-12), ..RobustSettings::default() };
        let r = robust_search(&f, &lo, &hi, Goal::Minimize, &[], &st, 4).unwrap();
        assert_eq!(r.stop, Stop::Target, "{r:?}");
        assert_eq!(r.restarts, 1);
        assert!(r.optimum.value <= 1e-12 && r.optimum.evaluations < plain.optimum.evaluations, "{r:?} {plain:?}");
    }
}
