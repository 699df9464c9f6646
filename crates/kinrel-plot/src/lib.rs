//! Figures of kinrel results (heatmaps, membership functions, histograms, curves along a path).
//!
//! The plotting back end arrives with the workspace-map issue; this crate holds the shared
//! figure settings until then.

/// Default figure size in pixels (width, height).
pub const DEFAULT_SIZE: (u32, u32) = (800, 600);
