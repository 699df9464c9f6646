//! The fuzzy kinematic reliability method (fuzzy paper §3.3): the membership function of the
//! pose error by α-cuts, and the failure possibility α_f.
//!
//! For every α level the inputs' α-cuts form a box; the error's cut is
//! `[e_left(α), e_right(α)] = [min e(x), max e(x)]` over that box (Eqs. 13–15, 18). The failure
//! possibility is reported two ways (CONVENTIONS, "Fuzzy numbers and the failure possibility"):
//! - `alpha_f_linear` by Eq. 17: `(e_α0 − e_max)/e_α0` if `e_α0 > e_max`, else 0;
//! - `alpha_f`, the exact crossing `sup{α : e_right(α) > e_max}` (Eq. 16), to a bracket of 1e-6
//!   in α by safeguarded false position ([`alpha_f_crossing`]; `e_right` is non-increasing
//!   because the cuts are nested).
//!
//! Optimisers ([`OptimizerKind`]): `auto` (default) certifies the maximum where the structure
//! allows it (the linear serial model: [`certified::SupportSet`]; the linear
//! parallel model with Eq. 11's signed minimum and `J = I`:
//! [`certified::LimbsMinSet`], see [`fuzzy_parallel`]) and otherwise runs the
//! robust global search ([`crate::optimize::global`]); `de` always runs the robust search;
//! `de-paper` runs DE/rand/1/bin with the paper's settings (5 per variable, 40 generations,
//! F = CR = 0.8; no seeds, polish or restart), which finds maxima 20–50 % too low.
//!
//! Levels are solved from α = 1 down to α = 0. The seeded searches start from the previous
//! level's maximiser and minimiser (feasible in the larger box), so the branches are nested by
//! construction; for `de-paper`, whose runs take no seeds, nesting is restored afterwards by
//! carrying each level's realised extreme point into the larger boxes (which can only raise a
//! maximum or lower a minimum, never past the true one).

pub mod certified;

use std::fmt;
use std::str::FromStr;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use self::certified::{CertifiedSettings, LimbsMinSet, SupportSet};
use crate::error::{Result, invalid};
use crate::optimize::de::{DeSettings, differential_evolution};
use crate::optimize::global::{RobustSettings, robust_search};
use crate::optimize::local::{CompassSettings, compass_search};
use crate::optimize::{Goal, Optimum};
use crate::propagation::inputs::{InputParameter, Inputs, Role, Slot};
use crate::propagation::linear::LinearModel;
use crate::propagation::parallel::{ActuatorSplit, ParallelModel};
use crate::propagation::{ErrorKind, PoseErrorModel};
use crate::uncertainty::fuzzy::{CutReading, FuzzyNumber, check_alpha};

/// Which optimiser finds the extremes of each α-cut.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum OptimizerKind {
    /// Certified where the structure allows (linear serial model; linear parallel model with
    /// the signed minimum and `J = I`), else the robust search.
    #[default]
    Auto,
    /// DE/rand/1/bin with the fuzzy paper's settings, exactly (a heuristic; no bound).
    DePaper,
    /// The robust global search (seeded DE, restarts, polish; no certificate).
    De,
}

impl OptimizerKind {
    /// The name used on the command line and in results.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::DePaper => "de-paper",
            Self::De => "de",
        }
    }
}

impl fmt::Display for OptimizerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for OptimizerKind {
    type Err = crate::Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(Self::Auto),
            "de-paper" => Ok(Self::DePaper),
            "de" => Ok(Self::De),
            other => Err(invalid(
                "optimizer",
                format!(
                    "unknown optimizer `{other}`: choose `auto` (certified where possible), `de` (robust global \
                     search) or `de-paper` (the paper's DE settings)"
                ),
            )),
        }
    }
}

/// The α levels 0, 0.1, …, 1.
pub fn default_alpha_levels() -> Vec<f64> {
    (0..=10).map(|k| f64::from(k) / 10.0).collect()
}

/// Options of the fuzzy method.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FuzzyOptions {
    /// α levels of the membership function, each in [0, 1]; 0 and 1 are always added.
    pub alpha_levels: Vec<f64>,
    /// How input α-cuts are read.
    pub cut: CutReading,
    /// Which optimiser finds the extremes.
    pub optimizer: OptimizerKind,
    /// Seed of every random choice.
    pub seed: u64,
    /// The admissible error (internal units: the length unit, or radians for rotation).
    pub e_max: f64,
    /// Which error.
    pub response: ErrorKind,
    /// Whether the left branch `e_left(α)` (the minima) is computed (default true). With
    /// `false` only the maxima run: `e_alpha0`, `alpha_f` and `alpha_f_linear` are unchanged
    /// (they depend on `e_right` alone), every `e_left` in the membership is reported as NaN, and
    /// the cost falls to the certified or searched maxima (what α_f maps need).
    #[cfg_attr(feature = "serde", serde(default = "default_left_branch"))]
    pub left_branch: bool,
}

#[cfg(feature = "serde")]
fn default_left_branch() -> bool {
    true
}

impl FuzzyOptions {
    /// The defaults (levels 0, 0.1, …, 1, literal cuts, `auto`, seed 0) with a limit.
    pub fn new(e_max: f64, response: ErrorKind) -> Self {
        Self {
            alpha_levels: default_alpha_levels(),
            cut: CutReading::Literal,
            optimizer: OptimizerKind::Auto,
            seed: 0,
            e_max,
            response,
            left_branch: true,
        }
    }

    /// Checks the options and returns the sorted, deduplicated levels with 0 and 1.
    fn levels(&self) -> Result<Vec<f64>> {
        if !(self.e_max.is_finite() && self.e_max > 0.0) {
            return Err(crate::error::input("e_max", format!("e_max = {} must be a finite number > 0", self.e_max)));
        }
        let mut levels = self.alpha_levels.clone();
        for &a in &levels {
            check_alpha(a, "alpha_levels")?;
        }
        levels.extend([0.0, 1.0]);
        levels.sort_by(f64::total_cmp);
        levels.dedup();
        Ok(levels)
    }
}

/// The result of the fuzzy method at one pose.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FuzzyResult {
    /// `e_α0 = e_right(0)`, the largest error over the supports (Eq. 18).
    pub e_alpha0: f64,
    /// The exact crossing `sup{α : e_right(α) > e_max}` (Eq. 16).
    pub alpha_f: f64,
    /// The linear estimate of Eq. 17.
    pub alpha_f_linear: f64,
    /// `[α, e_left, e_right]` for each level, α ascending (`e_left` NaN when
    /// [`FuzzyOptions::left_branch`] is false).
    pub membership: Vec<[f64; 3]>,
    /// Points evaluated by the α = 0 search of the maximum.
    pub evaluations: usize,
    /// Points evaluated for the whole result (every level, both branches, the bisection).
    pub evaluations_total: usize,
    /// The optimiser that ran: `certified`, `de` or `de-paper`.
    pub optimizer: String,
    /// The certified upper bound of `e_α0` (certified route only).
    pub upper_bound: Option<f64>,
    /// `upper_bound − e_alpha0` (certified route only).
    pub gap: Option<f64>,
    /// The parameter vector at which `e_alpha0` is attained (internal units).
    pub argmax: Vec<f64>,
    /// The α-cut reading used.
    pub cut: CutReading,
}

/// Eq. 17: `(e_α0 − e_max)/e_α0` if `e_α0 > e_max`, else 0.
pub fn alpha_f_linear(e_alpha0: f64, e_max: f64) -> f64 {
    if e_alpha0 > e_max { (e_alpha0 - e_max) / e_alpha0 } else { 0.0 }
}

/// The bracket width in α at which [`alpha_f_crossing`] stops.
const TOL: f64 = 1e-6;

/// The exact crossing `sup{α : e_right(α) > e_max}` of a non-increasing `e_right`, given its
/// values at sorted levels `membership` (`[α, e_left, e_right]`, including α = 0 and 1), to a
/// bracket of `1e-6` in α between the bracketing levels (the midpoint is returned): 0 when
/// `e_right(0) ≤ e_max`, 1 when `e_right(1) > e_max`. The bracket shrinks by the Illinois
/// variant of false position (Dowell & Jarratt 1971), every point at least 0.45·10⁻⁶ from the
/// bracket's ends, then by bisection after 12 steps; `e_right` is called at those points (about
/// 5 instead of bisection's 17 for a smooth `e_right`).
pub fn alpha_f_crossing(
    membership: &[[f64; 3]],
    e_max: f64,
    e_right: &mut dyn FnMut(f64) -> Result<f64>,
) -> Result<f64> {
    let (Some(first), Some(last)) = (membership.first(), membership.last()) else {
        return Err(invalid("membership", "needs at least the levels 0 and 1"));
    };
    if first[0] != 0.0 || last[0] != 1.0 {
        return Err(invalid("membership", "needs the levels 0 and 1"));
    }
    if first[2] <= e_max {
        return Ok(0.0);
    }
    if last[2] > e_max {
        return Ok(1.0);
    }
    let k = membership.iter().rposition(|m| m[2] > e_max).unwrap_or(0);
    let (mut lo, mut hi) = (membership[k][0], membership[k + 1][0]);
    // g(α) = e_right(α) − e_max: g(lo) > 0 ≥ g(hi).
    let (mut g_lo, mut g_hi) = (membership[k][2] - e_max, membership[k + 1][2] - e_max);
    let mut last_side = 0i8;
    let mut steps = 0;
    while hi - lo > TOL {
        let w = hi - lo;
        // Illinois false position (Dowell & Jarratt 1971) for the first steps, then bisection;
        // every point keeps 0.45·TOL from the ends, so an accurate estimate closes the bracket
        // with the next point.
        let mut m = if steps < 12 { hi - g_hi * w / (g_hi - g_lo) } else { 0.5 * (lo + hi) };
        if !m.is_finite() {
            m = 0.5 * (lo + hi);
        }
        let margin = (0.45 * TOL).min(0.5 * w);
        m = m.clamp(lo + margin, hi - margin);
        steps += 1;
        let g = e_right(m)? - e_max;
        if g > 0.0 {
            lo = m;
            g_lo = g;
            if last_side == 1 {
                g_hi *= 0.5;
            }
            last_side = 1;
        } else {
            hi = m;
            g_hi = g;
            if last_side == -1 {
                g_lo *= 0.5;
            }
            last_side = -1;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The fuzzy numbers of a model's parameters and whether each is a magnitude (everything but
/// the clearance angle γ, which keeps the literal cut in the null-core reading).
pub fn fuzzy_inputs(parameters: &[InputParameter]) -> Result<(Vec<FuzzyNumber>, Vec<bool>)> {
    let mut numbers = Vec::with_capacity(parameters.len());
    let mut magnitude = Vec::with_capacity(parameters.len());
    for p in parameters {
        numbers.push(FuzzyNumber::from_uncertain(&p.value, &p.name)?);
        magnitude.push(!matches!(p.role, Role::Clearance { component: 2, .. }));
    }
    Ok((numbers, magnitude))
}

/// The α-cut box `[lo, hi]` of the inputs.
pub fn alpha_box(
    numbers: &[FuzzyNumber],
    magnitude: &[bool],
    alpha: f64,
    cut: CutReading,
) -> Result<(Vec<f64>, Vec<f64>)> {
    if numbers.len() != magnitude.len() {
        return Err(invalid("magnitude", format!("{} numbers but {} magnitude flags", numbers.len(), magnitude.len())));
    }
    let mut lo = Vec::with_capacity(numbers.len());
    let mut hi = Vec::with_capacity(numbers.len());
    for (n, &m) in numbers.iter().zip(magnitude) {
        let [l, h] = n.alpha_cut(alpha, cut, m)?;
        lo.push(l);
        hi.push(h);
    }
    Ok((lo, hi))
}

/// The extremes found at one α level.
struct Level {
    max: Optimum,
    min: Option<Optimum>,
    upper_bound: Option<f64>,
}

/// How the extremes of one box are found.
trait LevelSolver {
    fn name(&self) -> &'static str;
    fn solve(
        &mut self,
        lo: &[f64],
        hi: &[f64],
        prev_max: Option<&[f64]>,
        prev_min: Option<&[f64]>,
        need_min: bool,
        threshold: Option<f64>,
    ) -> Result<Level>;
}

/// Seeds of the robust search: box vertices (magnitudes at a bound) with a grid of directions.
fn seeds(lo: &[f64], hi: &[f64], magnitude: &[bool], goal: Goal, seed: u64) -> Vec<Vec<f64>> {
    const GRID: usize = 12;
    let dim = lo.len();
    let far = |k: usize| if hi[k].abs() >= lo[k].abs() { hi[k] } else { lo[k] };
    let near = |k: usize| {
        if lo[k] <= 0.0 && hi[k] >= 0.0 {
            0.0
        } else if lo[k] > 0.0 {
            lo[k]
        } else {
            hi[k]
        }
    };
    let angle = |k: usize, t: f64| lo[k] + (hi[k] - lo[k]) * t;
    let mut out = Vec::new();
    for g in 0..GRID {
        let t = g as f64 / GRID as f64;
        out.push((0..dim).map(|k| if magnitude[k] { hi[k] } else { angle(k, t) }).collect());
        out.push((0..dim).map(|k| if magnitude[k] { far(k) } else { angle(k, t) }).collect());
        if goal == Goal::Minimize {
            out.push((0..dim).map(|k| if magnitude[k] { near(k) } else { angle(k, t) }).collect());
            out.push((0..dim).map(|k| if magnitude[k] { lo[k] } else { angle(k, t) }).collect());
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_5EED);
    for _ in 0..4 * dim {
        out.push(
            (0..dim)
                .map(|k| {
                    if magnitude[k] {
                        if rng.random::<bool>() { hi[k] } else { lo[k] }
                    } else {
                        angle(k, rng.random_range(0..GRID) as f64 / GRID as f64)
                    }
                })
                .collect(),
        );
    }
    out
}

/// A minimum of the (non-negative) error at most this fraction of the level's maximum counts as
/// zero and ends the robust search for it.
pub const ZERO_TOLERANCE: f64 = 1e-12;

/// Generations per restart of the robust search for a minimum on the certified route, which
/// starts from a polished dual point and stops once two restarts agree to 1e-9 or the certified
/// lower bound is met: on the 3R arm the minima equal those of 150-generation restarts to 2e-11
/// at three poses, in 40 % fewer evaluations.
pub const MINIMUM_GENERATIONS: usize = 40;

/// The robust search for both extremes.
struct Robust<'a> {
    f: &'a (dyn Fn(&[f64]) -> f64 + Sync),
    magnitude: Vec<bool>,
    settings: RobustSettings,
    seed: u64,
    calls: u64,
}

/// One robust search of `f` (seeded by [`seeds`] and the previous level's extreme `prev`); the
/// call counter `calls` makes every search's seed distinct and reproducible.
#[allow(clippy::too_many_arguments)]
fn robust_extreme(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    magnitude: &[bool],
    settings: &RobustSettings,
    seed: u64,
    calls: &mut u64,
    lo: &[f64],
    hi: &[f64],
    goal: Goal,
    prev: Option<&[f64]>,
) -> Result<Optimum> {
    let mut s = seeds(lo, hi, magnitude, goal, seed.wrapping_add(*calls));
    if let Some(p) = prev {
        s.insert(0, p.to_vec());
    }
    *calls += 1;
    let seed = seed.wrapping_add(calls.wrapping_mul(0xA076_1D64_78BD_642F));
    let r = robust_search(f, lo, hi, goal, &s, settings, seed)?;
    Ok(r.optimum)
}

impl Robust<'_> {
    /// The search for one extreme; `target`: a value known to be optimal if reached.
    fn extreme(
        &mut self,
        lo: &[f64],
        hi: &[f64],
        goal: Goal,
        prev: Option<&[f64]>,
        target: Option<f64>,
    ) -> Result<Optimum> {
        let settings = RobustSettings { target, ..self.settings };
        robust_extreme(self.f, &self.magnitude, &settings, self.seed, &mut self.calls, lo, hi, goal, prev)
    }
}

impl LevelSolver for Robust<'_> {
    fn name(&self) -> &'static str {
        "de"
    }

    fn solve(
        &mut self,
        lo: &[f64],
        hi: &[f64],
        pmax: Option<&[f64]>,
        pmin: Option<&[f64]>,
        need_min: bool,
        threshold: Option<f64>,
    ) -> Result<Level> {
        // In the bisection for α_f only `e_right(α) > e_max` matters: the first realised value
        // above it decides and ends the search.
        let max = match threshold {
            Some(t) => {
                let settings = RobustSettings { target: Some(t.next_up()), stop_at_target: true, ..self.settings };
                robust_extreme(
                    self.f,
                    &self.magnitude,
                    &settings,
                    self.seed,
                    &mut self.calls,
                    lo,
                    hi,
                    Goal::Maximize,
                    pmax,
                )?
            }
            None => self.extreme(lo, hi, Goal::Maximize, pmax, None)?,
        };
        // The error is a norm (≥ 0): a minimum within ZERO_TOLERANCE × the maximum of zero is
        // optimal to that tolerance and ends the search.
        let target = Some(ZERO_TOLERANCE * max.value.abs());
        let min = if need_min { Some(self.extreme(lo, hi, Goal::Minimize, pmin, target)?) } else { None };
        Ok(Level { max, min, upper_bound: None })
    }
}

/// The robust search on a parallel manipulator's linear model with the actuator errors split
/// off ([`ActuatorSplit`]): `Δq_k + m_k(c)` is maximised (minimised) in `Δq_k` in closed form
/// for every `c`, so the search runs over the clearances `c` alone; the extreme point is then
/// expanded and evaluated by the model itself.
struct Split<'a> {
    actuators: &'a ActuatorSplit,
    f: &'a (dyn Fn(&[f64]) -> f64 + Sync),
    magnitude: Vec<bool>,
    settings: RobustSettings,
    seed: u64,
    calls: u64,
    /// Whether each level's maximum (bisection excluded) was certified, in solving order.
    certified: Vec<bool>,
}

impl Split<'_> {
    /// The actuator errors' bounds along the three axes.
    fn actuator_bounds(&self, lo: &[f64], hi: &[f64]) -> [(f64, f64); 3] {
        self.actuators.actuators.map(|s| match s {
            Slot::Param(i) => (lo[i], hi[i]),
            Slot::Const(v) => (v, v),
        })
    }

    /// The full parameter vector for clearances `c` and actuator errors `q`.
    fn expand(&self, c: &[f64], q: [f64; 3], dim: usize) -> Vec<f64> {
        let mut x = vec![0.0; dim];
        for (&i, &v) in self.actuators.kept.iter().zip(c) {
            x[i] = v;
        }
        for (s, v) in self.actuators.actuators.iter().zip(q) {
            if let Slot::Param(i) = s {
                x[*i] = v;
            }
        }
        x
    }

    /// One extreme of `h` (the objective over the clearances, best actuator errors in closed
    /// form) by the robust search with `settings`; `best_q` picks the actuator errors for
    /// `m(c)` when the extreme point is expanded and evaluated by the model.
    #[allow(clippy::too_many_arguments)]
    fn extreme(
        &mut self,
        h: &(dyn Fn(&[f64]) -> f64 + Sync),
        lo: &[f64],
        hi: &[f64],
        goal: Goal,
        prev: Option<&[f64]>,
        settings: &RobustSettings,
        best_q: &dyn Fn(&[f64; 3]) -> [f64; 3],
    ) -> Result<Optimum> {
        let kept = &self.actuators.kept;
        let (clo, chi): (Vec<f64>, Vec<f64>) = kept.iter().map(|&i| (lo[i], hi[i])).unzip();
        let magnitude: Vec<bool> = kept.iter().map(|&i| self.magnitude[i]).collect();
        let prev: Option<Vec<f64>> = prev.map(|p| kept.iter().map(|&i| p[i]).collect());
        let r = robust_extreme(h, &magnitude, settings, self.seed, &mut self.calls, &clo, &chi, goal, prev.as_deref())?;
        let mut o = self.evaluate(&r.x, lo.len(), best_q)?;
        o.evaluations += r.evaluations;
        Ok(o)
    }

    /// The model's value at clearances `c` with the actuator errors `best_q(m(c))`.
    fn evaluate(&self, c: &[f64], dim: usize, best_q: &dyn Fn(&[f64; 3]) -> [f64; 3]) -> Result<Optimum> {
        let x = self.expand(c, best_q(&self.actuators.clearance_min(c)), dim);
        let value = (self.f)(&x);
        if value.is_nan() {
            return Err(invalid("objective", format!("the objective is NaN at x = {x:?}: check the model inputs")));
        }
        Ok(Optimum { x, value, evaluations: 1 })
    }
}

/// `sqrt(Σ_k (m_k + q_k)²)` with the actuator errors `q = best_q(m)`.
fn with_actuators(m: &[f64; 3], best_q: &dyn Fn(&[f64; 3]) -> [f64; 3]) -> f64 {
    let q = best_q(m);
    let r = [m[0] + q[0], m[1] + q[1], m[2] + q[2]];
    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
}

impl LevelSolver for Split<'_> {
    /// `certified` when the last level solved (α = 0, levels run downwards) has a converged
    /// bound, else `de`.
    fn name(&self) -> &'static str {
        if self.certified.last() == Some(&true) { "certified" } else { "de" }
    }

    fn solve(
        &mut self,
        lo: &[f64],
        hi: &[f64],
        pmax: Option<&[f64]>,
        pmin: Option<&[f64]>,
        need_min: bool,
        threshold: Option<f64>,
    ) -> Result<Level> {
        let q = self.actuator_bounds(lo, hi);
        // max_q |m + q| at an end of q's range; min_q |m + q| at the clamp of −m (an exact zero
        // when −m lies in the range).
        let far = move |m: &[f64; 3]| {
            std::array::from_fn(|k| if (m[k] + q[k].1).abs() >= (m[k] + q[k].0).abs() { q[k].1 } else { q[k].0 })
        };
        let near = move |m: &[f64; 3]| std::array::from_fn(|k| (-m[k]).clamp(q[k].0, q[k].1));
        let split = self.actuators;
        let h_max = |c: &[f64]| with_actuators(&split.clearance_min(c), &far);
        let h_min = |c: &[f64]| with_actuators(&split.clearance_min(c), &near);
        // In the bisection for α_f only `e_right(α) > e_max` matters: a realised value above it
        // decides and ends the search.
        let target = threshold.map(f64::next_up);
        let base = RobustSettings { target, stop_at_target: target.is_some(), ..self.settings };
        // The certified bound first, started from the previous level's maximiser (feasible in
        // this larger box); its realised support points converge to the maximiser where the
        // bound is tight. The robust search runs only if the bound does not close.
        let kept = &split.kept;
        let (clo, chi): (Vec<f64>, Vec<f64>) = kept.iter().map(|&i| (lo[i], hi[i])).unzip();
        let mut start: Vec<f64> = match pmax {
            Some(p) => kept.iter().map(|&i| p[i]).collect(),
            None => clo.clone(),
        };
        crate::optimize::clip(&mut start, &clo, &chi);
        let mut max = self.evaluate(&start, lo.len(), &far)?;
        let mut upper_bound = None;
        let mut settled = threshold.is_some_and(|t| max.value > t);
        if !settled && let Some(set) = LimbsMinSet::from_split(split, q, &clo, &chi)? {
            let st = CertifiedSettings { rel_tol: CERTIFIED_REL_TOL, max_directions: CERTIFIED_DIRECTIONS, threshold };
            let c = set.maximum_norm(h_max(&start), &h_max, &st);
            max.evaluations += c.evaluations;
            if !c.x.is_empty() {
                // Polish the best support point (a relaxation's maximiser, exact only in the
                // limit of the refinement) by compass search on the true objective.
                let p = compass_search(&h_max, &clo, &chi, Goal::Maximize, &c.x, c.value, &CompassSettings::default())?;
                let o = self.evaluate(&p.x, lo.len(), &far)?;
                max.evaluations += p.evaluations + 1;
                if o.value > max.value {
                    max = Optimum { evaluations: max.evaluations, ..o };
                }
            }
            upper_bound = Some(c.upper_bound.max(max.value));
            settled = c.converged || threshold.is_some_and(|t| c.upper_bound <= t || max.value > t);
            if threshold.is_none() {
                self.certified.push(c.converged);
            }
        } else if threshold.is_none() {
            self.certified.push(false);
        }
        if !settled {
            let prev = max.x.clone();
            let r = self.extreme(&h_max, lo, hi, Goal::Maximize, Some(&prev), &base, &far)?;
            let evaluations = max.evaluations + r.evaluations;
            if r.value > max.value {
                max = r;
            }
            max.evaluations = evaluations;
            upper_bound = upper_bound.map(|u: f64| u.max(max.value));
        }
        // The error is a norm: an exact zero is its minimum and ends the search.
        let min = if need_min {
            let zero = RobustSettings { target: Some(0.0), stop_at_target: true, ..self.settings };
            Some(self.extreme(&h_min, lo, hi, Goal::Minimize, pmin, &zero, &near)?)
        } else {
            None
        };
        Ok(Level { max, min, upper_bound })
    }
}

/// The relative tolerance of the certified maximum on a parallel manipulator.
pub const CERTIFIED_REL_TOL: f64 = 1e-9;

/// The direction budget of the certified maximum on a parallel manipulator per level: at the
/// CPM's poses a bound that closes does so in 180–260 directions; one that does not (a tie
/// between limbs at the maximiser, where the relaxation is not tight) hands over to the robust
/// search after this many.
pub const CERTIFIED_DIRECTIONS: usize = 600;

/// DE with the paper's settings, no seeds.
struct Paper<'a> {
    f: &'a (dyn Fn(&[f64]) -> f64 + Sync),
    seed: u64,
    calls: u64,
}

impl LevelSolver for Paper<'_> {
    fn name(&self) -> &'static str {
        "de-paper"
    }

    fn solve(
        &mut self,
        lo: &[f64],
        hi: &[f64],
        _: Option<&[f64]>,
        _: Option<&[f64]>,
        need_min: bool,
        _: Option<f64>,
    ) -> Result<Level> {
        let settings = DeSettings::paper(lo.len());
        // The α = 0 maximum of a run with seed s uses exactly seed s (reproducible on its own).
        let seed = self.seed.wrapping_add(self.calls);
        self.calls += 1;
        let max = differential_evolution(self.f, lo, hi, Goal::Maximize, &settings, &[], seed)?;
        let min = if need_min {
            let seed = self.seed.wrapping_add(self.calls).wrapping_add(0x1000_0000);
            Some(differential_evolution(self.f, lo, hi, Goal::Minimize, &settings, &[], seed)?)
        } else {
            None
        };
        Ok(Level { max, min, upper_bound: None })
    }
}

/// The certified maximum of the linear serial model (falls back to the robust search for the
/// minimum where no zero is certified).
struct Certified<'a> {
    model: &'a LinearModel,
    response: ErrorKind,
    robust: Robust<'a>,
}

impl LevelSolver for Certified<'_> {
    fn name(&self) -> &'static str {
        "certified"
    }

    fn solve(
        &mut self,
        lo: &[f64],
        hi: &[f64],
        _: Option<&[f64]>,
        pmin: Option<&[f64]>,
        need_min: bool,
        threshold: Option<f64>,
    ) -> Result<Level> {
        let Some(set) = SupportSet::from_linear(self.model, self.response, lo, hi)? else {
            return Err(invalid("optimizer", "the linear model's parameters are not separable; no certificate"));
        };
        let c = set.maximum_norm(&CertifiedSettings { threshold, ..CertifiedSettings::default() });
        let value = self.response.of(&self.model.pose_error(&c.x));
        let max = Optimum { x: c.x, value, evaluations: c.evaluations + 1 };
        let upper_bound = Some(c.upper_bound.max(value));
        let min = if need_min {
            let b = set.minimum_norm_bound(200);
            let mut evaluations = b.evaluations + 1;
            let v0 = self.response.of(&self.model.pose_error(&b.x));
            if b.exact {
                Some(Optimum { x: b.x, value: v0, evaluations })
            } else {
                // Polish the dual start (and the previous level's minimiser); accept when it
                // meets the convex-hull lower bound, else run the robust search as well.
                let f = self.robust.f;
                let polish = CompassSettings::default();
                let mut best = compass_search(f, lo, hi, Goal::Minimize, &b.x, v0, &polish)?;
                evaluations += best.evaluations;
                if let Some(p) = pmin {
                    let mut x = p.to_vec();
                    crate::optimize::clip(&mut x, lo, hi);
                    let v = f(&x);
                    let q = compass_search(f, lo, hi, Goal::Minimize, &x, v, &polish)?;
                    evaluations += q.evaluations + 1;
                    if q.value < best.value {
                        best = q;
                    }
                }
                let target = b.lower_bound * (1.0 + 1e-6) + 1e-9 * set.radius_bound();
                if best.value > target {
                    // The search may stop once it meets the certified bound (a zero minimum).
                    let full = self.robust.settings;
                    self.robust.settings.generations = MINIMUM_GENERATIONS;
                    let r = self.robust.extreme(lo, hi, Goal::Minimize, Some(&best.x), Some(target));
                    self.robust.settings = full;
                    let r = r?;
                    evaluations += r.evaluations;
                    if r.value < best.value {
                        best = r;
                    }
                }
                best.evaluations = evaluations;
                Some(best)
            }
        } else {
            None
        };
        Ok(Level { max, min, upper_bound })
    }
}

/// Runs the levels (α descending), the nesting pass and the bisection for α_f.
fn drive(
    solver: &mut dyn LevelSolver,
    numbers: &[FuzzyNumber],
    magnitude: &[bool],
    opts: &FuzzyOptions,
) -> Result<FuzzyResult> {
    let levels = opts.levels()?;
    let n = levels.len();
    let mut results: Vec<Option<Level>> = (0..n).map(|_| None).collect();
    let mut total = 0;
    for k in (0..n).rev() {
        let (lo, hi) = alpha_box(numbers, magnitude, levels[k], opts.cut)?;
        let (pmax, pmin) = match results.get(k + 1).and_then(Option::as_ref) {
            Some(l) => (Some(l.max.x.as_slice()), l.min.as_ref().map(|m| m.x.as_slice())),
            None => (None, None),
        };
        let l = solver.solve(&lo, &hi, pmax, pmin, opts.left_branch, None)?;
        total += l.max.evaluations + l.min.as_ref().map_or(0, |m| m.evaluations);
        results[k] = Some(l);
    }
    let mut results: Vec<Level> = results.into_iter().map(|l| l.expect("every level solved")).collect();
    // Nesting: a point of a smaller box (higher α) lies in every larger one.
    for k in (0..n - 1).rev() {
        let (upper, lower) = results.split_at_mut(k + 1);
        let (here, above) = (&mut upper[k], &lower[0]);
        if above.max.value > here.max.value {
            here.max.x.clone_from(&above.max.x);
            here.max.value = above.max.value;
        }
        if let (Some(m), Some(a)) = (here.min.as_mut(), above.min.as_ref())
            && a.value < m.value
        {
            m.x.clone_from(&a.x);
            m.value = a.value;
        }
    }
    let membership: Vec<[f64; 3]> = levels
        .iter()
        .zip(&results)
        .map(|(&a, l)| [a, l.min.as_ref().map_or(f64::NAN, |m| m.value), l.max.value])
        .collect();
    let e_alpha0 = results[0].max.value;
    let mut bisect_evals = 0;
    let mut seed_x: Vec<f64> = Vec::new();
    let alpha_f = alpha_f_crossing(&membership, opts.e_max, &mut |alpha| {
        let (lo, hi) = alpha_box(numbers, magnitude, alpha, opts.cut)?;
        // The upper end of the bracket's maximiser is feasible at every α below it.
        let k = levels.iter().position(|&l| l > alpha).unwrap_or(n - 1);
        let prev = if seed_x.is_empty() { results[k].max.x.clone() } else { seed_x.clone() };
        // Only `e_right(α) > e_max` matters here: the certified search stops once that is sure.
        let l = solver.solve(&lo, &hi, Some(&prev), None, false, Some(opts.e_max))?;
        bisect_evals += l.max.evaluations;
        let v = l.max.value;
        if v <= opts.e_max {
            seed_x = l.max.x;
        }
        Ok(v)
    })?;
    let r0 = &results[0];
    Ok(FuzzyResult {
        e_alpha0,
        alpha_f,
        alpha_f_linear: alpha_f_linear(e_alpha0, opts.e_max),
        membership,
        evaluations: r0.max.evaluations,
        evaluations_total: total + bisect_evals,
        optimizer: solver.name().to_owned(),
        upper_bound: r0.upper_bound.map(|u| u.max(e_alpha0)),
        gap: r0.upper_bound.map(|u| u.max(e_alpha0) - e_alpha0),
        argmax: r0.max.x.clone(),
        cut: opts.cut,
    })
}

/// The fuzzy method for any model given as a function `x ↦ e` (serial or parallel, linear or
/// exact; fuzzy paper §3.3, Eqs. 13–18): `numbers` are the inputs in `x` order, `magnitude`
/// flags which of them shrink to zero in the null-core reading (all but clearance angles).
/// `auto` and `de` run the robust global search, `de-paper` the paper's DE. `f` must be
/// non-negative (an error norm): the robust search for a minimum stops once it finds a value
/// within [`ZERO_TOLERANCE`] × the level's maximum of zero.
pub fn fuzzy_general(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    numbers: &[FuzzyNumber],
    magnitude: &[bool],
    opts: &FuzzyOptions,
) -> Result<FuzzyResult> {
    if numbers.len() != magnitude.len() {
        return Err(invalid("magnitude", format!("{} numbers but {} magnitude flags", numbers.len(), magnitude.len())));
    }
    match opts.optimizer {
        OptimizerKind::DePaper => drive(&mut Paper { f, seed: opts.seed, calls: 0 }, numbers, magnitude, opts),
        OptimizerKind::Auto | OptimizerKind::De => {
            let mut r = Robust {
                f,
                magnitude: magnitude.to_vec(),
                settings: RobustSettings::default(),
                seed: opts.seed,
                calls: 0,
            };
            drive(&mut r, numbers, magnitude, opts)
        }
    }
}

/// The fuzzy method on a parallel manipulator's model (fuzzy paper §3.3 with Eqs. 10–11):
/// where the actuator errors split off exactly ([`ParallelModel::actuator_split`]: linear
/// model, signed minimum, `J = I`, translation error), `auto` certifies every level's maximum
/// by [`LimbsMinSet`] (the robust search over the clearances runs only where the bound does not
/// close) and searches the minima over the clearances with the best actuator errors in closed
/// form (stopping at an exact zero); the result reports the α = 0 bound and `certified` when it
/// closed. Otherwise, and for `de` and `de-paper`, as [`fuzzy_general`] on `x ↦ ‖δp‖`.
/// `parameters` are the model's, in `x` order.
pub fn fuzzy_parallel(
    model: &ParallelModel,
    parameters: &[InputParameter],
    opts: &FuzzyOptions,
) -> Result<FuzzyResult> {
    let (numbers, magnitude) = fuzzy_inputs(parameters)?;
    if model.dim() != numbers.len() {
        return Err(invalid(
            "inputs",
            format!("the model has {} parameters, the inputs {}", model.dim(), numbers.len()),
        ));
    }
    let response = opts.response;
    let f = move |x: &[f64]| response.of(&model.pose_error(x));
    let split = model.actuator_split().filter(|_| response == ErrorKind::Translation);
    match (opts.optimizer, split) {
        (OptimizerKind::Auto, Some(split)) => {
            let mut s = Split {
                actuators: &split,
                f: &f,
                magnitude: magnitude.clone(),
                settings: RobustSettings::default(),
                seed: opts.seed,
                calls: 0,
                certified: Vec::new(),
            };
            drive(&mut s, &numbers, &magnitude, opts)
        }
        _ => fuzzy_general(&f, &numbers, &magnitude, opts),
    }
}

/// The fuzzy method on the linear serial model (fuzzy paper §3.3 with Eqs. 6–9): `auto`
/// certifies every level's maximum by support functions ([`certified`]) and
/// reports the bound beside the attained value; `de` and `de-paper` run those searches
/// instead. Inputs must be fuzzy (triangular, trapezoidal, interval) or uniform.
pub fn fuzzy_serial_linear(model: &LinearModel, inputs: &Inputs, opts: &FuzzyOptions) -> Result<FuzzyResult> {
    let (numbers, magnitude) = fuzzy_inputs(&inputs.parameters)?;
    if model.dim() != numbers.len() {
        return Err(invalid(
            "inputs",
            format!("the model has {} parameters, the inputs {}", model.dim(), numbers.len()),
        ));
    }
    let response = opts.response;
    let f = move |x: &[f64]| response.of(&model.pose_error(x));
    let (lo, hi) = alpha_box(&numbers, &magnitude, 0.0, opts.cut)?;
    let separable = SupportSet::from_linear(model, response, &lo, &hi)?.is_some();
    match opts.optimizer {
        OptimizerKind::Auto if separable => {
            let robust = Robust {
                f: &f,
                magnitude: magnitude.clone(),
                settings: RobustSettings::default(),
                seed: opts.seed,
                calls: 0,
            };
            drive(&mut Certified { model, response, robust }, &numbers, &magnitude, opts)
        }
        _ => fuzzy_general(&f, &numbers, &magnitude, opts),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn right_branch_alone_matches_the_full_membership() {
        // Reference: the full run (both branches) of the fuzzy paper's 3R arm with its clearances
        // (§4); the certified maxima do not depend on the minima, so e_right, e_α0 and α_f must
        // agree bit for bit, and every e_left must be NaN.
        let (chain, inputs) = crate::propagation::papers::three_r().unwrap();
        let q: Vec<f64> = [-2.866f64, -29.023, -14.280].iter().map(|v| v.to_radians()).collect();
        let model = LinearModel::new(&chain, &inputs, &q).unwrap();
        let full = FuzzyOptions::new(1e-3, ErrorKind::Translation);
        let right = FuzzyOptions { left_branch: false, ..full.clone() };
        let a = fuzzy_serial_linear(&model, &inputs, &full).unwrap();
        let b = fuzzy_serial_linear(&model, &inputs, &right).unwrap();
        assert_eq!(a.optimizer, "certified");
        assert_eq!((a.e_alpha0, a.alpha_f, a.alpha_f_linear), (b.e_alpha0, b.alpha_f, b.alpha_f_linear));
        assert!(a.alpha_f > 0.0 && a.alpha_f < 1.0, "{}", a.alpha_f);
        for (x, y) in a.membership.iter().zip(&b.membership) {
            assert_eq!((x[0], x[2]), (y[0], y[2]));
            assert!(x[1].is_finite() && y[1].is_nan());
        }
        assert!(b.evaluations_total < a.evaluations_total);
        // Levels 0 and 1 alone bracket the same crossing (e_right is non-increasing): α_f to the
        // crossing's 1e-6 bracket.
        let ends = FuzzyOptions { alpha_levels: vec![], ..right };
        let c = fuzzy_serial_linear(&model, &inputs, &ends).unwrap();
        assert_eq!(c.membership.len(), 2);
        assert_eq!(c.e_alpha0, a.e_alpha0);
        assert!((c.alpha_f - a.alpha_f).abs() <= 1e-6, "{} vs {}", c.alpha_f, a.alpha_f);
    }

    #[test]
    fn threshold_decision_agrees_with_the_full_certified_maximum() {
        // Reference: the full branch and bound (rel_tol 1e-7) over the 3R arm's α = 0 box; a
        // threshold 0.1 % below the maximum must be exceeded by a realised value, one 0.1 % above
        // must be certified out by the upper bound, each with fewer directions.
        let (chain, inputs) = crate::propagation::papers::three_r().unwrap();
        let q: Vec<f64> = [-2.866f64, -29.023, -14.280].iter().map(|v| v.to_radians()).collect();
        let model = LinearModel::new(&chain, &inputs, &q).unwrap();
        let (numbers, magnitude) = fuzzy_inputs(&inputs.parameters).unwrap();
        let (lo, hi) = alpha_box(&numbers, &magnitude, 0.0, CutReading::Literal).unwrap();
        let set = SupportSet::from_linear(&model, ErrorKind::Translation, &lo, &hi).unwrap().unwrap();
        let full = set.maximum_norm(&CertifiedSettings::default());
        assert!(full.converged);
        let below = full.value * (1.0 - 1e-3);
        let a = set.maximum_norm(&CertifiedSettings { threshold: Some(below), ..CertifiedSettings::default() });
        assert!(a.value > below && a.evaluations < full.evaluations, "{a:?}");
        let above = full.upper_bound * (1.0 + 1e-3);
        let b = set.maximum_norm(&CertifiedSettings { threshold: Some(above), ..CertifiedSettings::default() });
        assert!(b.upper_bound <= above && b.upper_bound >= full.value, "{b:?}");
        assert!(b.evaluations < full.evaluations);
    }
}
