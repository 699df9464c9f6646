//! The failure event at a pose: which error fails ([`ErrorKind`]) and where ([`Limit`]).

use crate::error::{Result, input};
use crate::propagation::ErrorKind;

/// The failure limit: the response (`e_t = ‖δp_t‖` or `e_r = ‖δp_r‖`) and the admissible error
/// `e_max`, internal units (the length unit, or radians). Failure is `e > e_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Which error.
    pub error: ErrorKind,
    /// Admissible error, internal units (> 0).
    pub e_max: f64,
}

impl Limit {
    /// A limit on `error` at `e_max` (internal units: the length unit, or radians).
    ///
    /// # Errors
    /// [`crate::Error::Input`] when `e_max` is not a positive finite number.
    pub fn new(error: ErrorKind, e_max: f64) -> Result<Self> {
        if !(e_max.is_finite() && e_max > 0.0) {
            return Err(input("e_max", format!("e_max = {e_max} must be a positive number")));
        }
        Ok(Self { error, e_max })
    }

    /// A limit on the translation error `e_t` (length unit).
    ///
    /// # Errors
    /// As [`Limit::new`].
    pub fn translation(e_max: f64) -> Result<Self> {
        Self::new(ErrorKind::Translation, e_max)
    }

    /// A limit on the rotation error `e_r` (radians).
    ///
    /// # Errors
    /// As [`Limit::new`].
    pub fn rotation(e_max: f64) -> Result<Self> {
        Self::new(ErrorKind::Rotation, e_max)
    }
}
