//! A bounded compass search: the coordinate pattern search of T. G. Kolda, R. M. Lewis,
//! V. Torczon, "Optimization by direct search: new perspectives on some classical and modern
//! methods", SIAM Review 45 (2003), Algorithm 3.2, with trial points projected onto the box
//! (R. M. Lewis, V. Torczon, "Pattern search algorithms for bound constrained minimization",
//! SIAM J. Optim. 9, 1999).
//!
//! From `x`, each coordinate is tried at `x ± s_k e_k` (projected onto the box; `s_k = step ×
//! width_k`); a better point is taken at once. After a sweep without improvement the step is
//! halved. It stops when the step falls below `min_step` or the evaluation budget is spent.
//! It needs no derivatives and tolerates kinks, but like every local method it ends at a local
//! optimum (or, on a kink, possibly short of one).

use super::{Goal, Optimum, check_box, clip, eval};
use crate::error::{Result, invalid};

/// Settings of the compass search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompassSettings {
    /// The initial step, as a fraction of each coordinate's width.
    pub step: f64,
    /// The final step, as a fraction of each coordinate's width.
    pub min_step: f64,
    /// The most points evaluated.
    pub max_evaluations: usize,
}

impl Default for CompassSettings {
    fn default() -> Self {
        Self { step: 0.1, min_step: 1e-10, max_evaluations: 20_000 }
    }
}

/// Polishes `x0` (value `v0` already known) by compass search over `[lo, hi]`
/// (Kolda, Lewis & Torczon 2003, Algorithm 3.2). The returned count excludes `x0`'s evaluation.
pub fn compass_search(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    lo: &[f64],
    hi: &[f64],
    goal: Goal,
    x0: &[f64],
    v0: f64,
    settings: &CompassSettings,
) -> Result<Optimum> {
    check_box(lo, hi)?;
    if x0.len() != lo.len() {
        return Err(invalid("compass.x0", format!("the start has {} values, the box {}", x0.len(), lo.len())));
    }
    if !(settings.step > 0.0 && settings.min_step > 0.0 && settings.min_step <= settings.step) {
        return Err(invalid("compass.step", "need 0 < min_step ≤ step"));
    }
    let mut x = x0.to_vec();
    clip(&mut x, lo, hi);
    let mut best = goal.internal(v0);
    let mut evaluations = 0;
    let mut step = settings.step;
    let mut trial = x.clone();
    'outer: while step >= settings.min_step {
        let mut improved = false;
        for k in 0..x.len() {
            let width = hi[k] - lo[k];
            if width <= 0.0 {
                continue;
            }
            for sign in [1.0, -1.0] {
                if evaluations >= settings.max_evaluations {
                    break 'outer;
                }
                let t = (x[k] + sign * step * width).clamp(lo[k], hi[k]);
                if t == x[k] {
                    continue;
                }
                trial[k] = t;
                let c = goal.internal(eval(f, &trial, &mut evaluations)?);
                if c < best {
                    best = c;
                    x[k] = t;
                    improved = true;
                    break;
                }
                trial[k] = x[k];
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    Ok(Optimum { x, value: goal.internal(best), evaluations })
}
