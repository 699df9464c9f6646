//! Input checks shared by the figures.

use crate::error::{PlotError, Result, invalid};

/// Every value of `values` is finite, else [`PlotError::NonFinite`] naming `what` and the index.
pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(PlotError::NonFinite { what, index, value: values[index] }),
        None => Ok(()),
    }
}

/// `values` rises strictly, else [`PlotError::Invalid`] naming the first offending pair.
pub(crate) fn check_increasing(what: &'static str, values: &[f64]) -> Result<()> {
    match values.windows(2).position(|w| w[1] <= w[0]) {
        Some(k) => Err(invalid(
            what,
            format!(
                "nodes must rise strictly, but [{k}] = {} is followed by [{}] = {}; sort them (and the values with them)",
                values[k],
                k + 1,
                values[k + 1]
            ),
        )),
        None => Ok(()),
    }
}
