//! The one error type of the figures crate.

use std::path::PathBuf;

/// Why a figure could not be drawn or written.
///
/// Every variant names the offending input and how to fix it; no figure is written (and no
/// existing file is touched) when any of them is returned.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The output path does not end in `.png` or `.svg`.
    #[error("cannot tell the figure format of {path:?}: give the file name the extension .png or .svg")]
    UnknownExtension {
        /// The path as given.
        path: PathBuf,
    },
    /// The requested size is too small to lay out labels, or absurdly large.
    #[error(
        "figure size {width}×{height} px is out of range: both sides must lie in {min}..={max} px (800×600 is a good default)"
    )]
    Size {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// Smallest accepted side in pixels.
        min: u32,
        /// Largest accepted side in pixels.
        max: u32,
    },
    /// A required list is empty (or holds nothing that can be drawn).
    #[error("nothing to draw: {what} is empty; {hint}")]
    EmptyData {
        /// Which input is empty, e.g. `"heatmap x nodes"`.
        what: &'static str,
        /// How to fix it.
        hint: &'static str,
    },
    /// A value is NaN or infinite.
    #[error("{what}[{index}] = {value} is not a finite number; remove or replace it before plotting")]
    NonFinite {
        /// Which input holds the value.
        what: &'static str,
        /// Position of the value in that input.
        index: usize,
        /// The value itself (NaN or ±∞).
        value: f64,
    },
    /// The data are finite and non-empty but inconsistent (lengths, ordering, ranges).
    #[error("invalid {what}: {message}")]
    Invalid {
        /// Which input is wrong.
        what: &'static str,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// Reading or writing the output file failed.
    #[error("cannot write figure {path:?}: {source}")]
    Io {
        /// The file that could not be written (the final path or its temporary sibling).
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The plotting back end failed while drawing or encoding.
    #[error("drawing the figure failed: {0}")]
    Render(String),
}

/// Shorthand for results of this crate.
pub type Result<T, E = PlotError> = std::result::Result<T, E>;

/// Builds [`PlotError::Invalid`].
pub(crate) fn invalid(what: &'static str, message: impl Into<String>) -> PlotError {
    PlotError::Invalid { what, message: message.into() }
}
