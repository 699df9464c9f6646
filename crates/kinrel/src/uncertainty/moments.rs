//! The moment inequality: which (mean, σ, skewness, kurtosis) a distribution can have. Shared by
//! the four-moment fits (Johnson system, maximum entropy) and the family that dispatches to them.

use crate::error::{Result, invalid};

/// Check four moments: all finite, σ > 0 and kurtosis ≥ 1 + skewness² (the moment inequality
/// β₂ ≥ 1 + β₁, Pearson 1916; equality only for two-point distributions).
///
/// # Errors
/// `Error::Invalid` naming the offending moment and its admissible range.
pub fn check_moments(mean: f64, std: f64, skewness: f64, kurtosis: f64) -> Result<()> {
    for (name, v) in [("mean", mean), ("std", std), ("skewness", skewness), ("kurtosis", kurtosis)] {
        if !v.is_finite() {
            return Err(invalid(format!("moments.{name}"), format!("{name} must be a finite number, got {v}")));
        }
    }
    if std <= 0.0 {
        return Err(invalid("moments.std", format!("the standard deviation must be > 0, got {std}")));
    }
    let bound = 1.0 + skewness * skewness;
    if kurtosis < bound {
        return Err(invalid(
            "moments.kurtosis",
            format!(
                "no distribution has skewness {skewness} and kurtosis {kurtosis}: kurtosis (the 4th standardized \
                 moment, 3 for a normal, not the excess) must be ≥ 1 + skewness² = {bound}"
            ),
        ));
    }
    Ok(())
}
