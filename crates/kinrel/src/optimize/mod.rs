//! Optimisers over boxes, each counting the points it evaluates.
//!
//! - [`de`]: differential evolution, DE/rand/1/bin (Storn & Price 1997), with the fuzzy paper's
//!   settings as [`de::DeSettings::paper`];
//! - [`local`]: a bounded compass (coordinate pattern) search used to polish a point;
//! - [`global`]: the robust global search (seeded DE with restarts and a polish) for
//!   non-smooth, non-convex problems where no certificate is available.
//!
//! Objectives are plain functions `x ↦ f(x)`; a NaN value is an error, never a silent number.

pub mod de;
pub mod global;
pub mod local;

use crate::error::{Result, invalid};

/// The best point an optimiser found.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimum {
    /// The point (inside the box).
    pub x: Vec<f64>,
    /// The objective at `x`.
    pub value: f64,
    /// How many points were evaluated.
    pub evaluations: usize,
}

/// Whether an optimiser looks for the largest or the smallest value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Goal {
    /// Maximise.
    Maximize,
    /// Minimise.
    Minimize,
}

impl Goal {
    /// The value to minimise internally (`−f` for a maximum).
    #[inline]
    pub(crate) fn internal(self, v: f64) -> f64 {
        match self {
            Self::Maximize => -v,
            Self::Minimize => v,
        }
    }
}

/// Checks a box `lo ≤ hi`, finite, of equal lengths.
pub(crate) fn check_box(lo: &[f64], hi: &[f64]) -> Result<()> {
    if lo.len() != hi.len() {
        return Err(invalid(
            "bounds",
            format!("{} lower and {} upper bounds: give one pair per variable", lo.len(), hi.len()),
        ));
    }
    for (k, (&l, &h)) in lo.iter().zip(hi).enumerate() {
        if !l.is_finite() || !h.is_finite() || l > h {
            return Err(invalid(
                "bounds",
                format!("variable {k} has bounds [{l}, {h}]: they must be finite with lower ≤ upper"),
            ));
        }
    }
    Ok(())
}

/// Evaluates `f` and turns a NaN into an error naming the point.
#[inline]
pub(crate) fn eval(f: &(dyn Fn(&[f64]) -> f64 + Sync), x: &[f64], count: &mut usize) -> Result<f64> {
    *count += 1;
    let v = f(x);
    if v.is_nan() {
        return Err(invalid("objective", format!("the objective is NaN at x = {x:?}: check the model inputs")));
    }
    Ok(v)
}

/// Projects `x` into the box.
pub(crate) fn clip(x: &mut [f64], lo: &[f64], hi: &[f64]) {
    for ((v, &l), &h) in x.iter_mut().zip(lo).zip(hi) {
        *v = v.clamp(l, h);
    }
}
