//! The `[methods]` and `[[map]]` sections: what `kinrel run` computes, with which settings.

use serde::{Deserialize, Serialize};

use crate::error::{Result, invalid};

/// `[methods]`: the methods `kinrel run` uses at every `[[analysis]]` and along the `[path]`, and
/// their settings (each can be overridden on the command line of `analyze`, `path` and `map`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct MethodsSpec {
    /// Methods by name (`mcs`, `fosm`, `fosm-scalar`, `form`, `sofm`, `sofm-paper`, `fuzzy`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub methods: Option<Vec<String>>,
    /// Monte Carlo samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// Seed of every random stream.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// `linear` or `exact` (default: exact for probabilistic methods, linear for fuzzy).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<crate::propagation::ModelKind>,
    /// `triangular` or `uniform`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_fuzzy_as: Option<crate::reliability::problem::SampleFuzzyAs>,
    /// Fuzzy optimiser: `auto`, `de-paper`, `de`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimizer: Option<String>,
    /// Fuzzy α levels in [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_levels: Option<Vec<f64>>,
    /// α-cut reading: `literal` or `null-core`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_cut: Option<String>,
    /// Monte Carlo target coefficient of variation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_cov: Option<f64>,
}

/// `[[map]]`: one workspace map of `kinrel run`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// A name, used for the file names (`<name>.csv`, `<name>-<column>.png`).
    pub name: String,
    /// Metrics: `error`, `dexterity`, `pf`, `alpha_f`.
    pub metrics: Vec<String>,
    /// `xy`, `xz`, `yz` or `xyz`.
    pub plane: String,
    /// The fixed coordinate of the plane.
    #[serde(default)]
    pub offset: f64,
    /// `[lo, hi]` or one pair per axis.
    pub range: Vec<f64>,
    /// Node spacing.
    pub step: f64,
    /// Monte Carlo samples per node (overrides `[methods] samples`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// Colour scale of the figures: logarithmic (for small probabilities).
    #[serde(default)]
    pub log_scale: bool,
}

impl MapSpec {
    /// Checks the map: a usable file name, known metrics, a valid plane and grid.
    pub fn validate(&self, i: usize) -> Result<()> {
        use crate::analysis::workspace::{Grid, Metric, Plane};
        let field = |f: &str| format!("map[{i}].{f}");
        let wrap = |f: &str, e: crate::error::Error| invalid(field(f), e.to_string());
        if self.metrics.is_empty() {
            return Err(invalid(field("metrics"), "name at least one metric: error, dexterity, pf, alpha_f"));
        }
        for m in &self.metrics {
            m.parse::<Metric>().map_err(|e| wrap("metrics", e))?;
        }
        let plane: Plane = self.plane.parse().map_err(|e| wrap("plane", e))?;
        Grid::new(plane, self.offset, &self.range, self.step, false).map_err(|e| wrap("range", e))?;
        let ok = !self.name.is_empty() && self.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !ok {
            return Err(invalid(
                format!("map[{i}].name"),
                format!("`{}` must be a non-empty file name of letters, digits, - and _", self.name),
            ));
        }
        Ok(())
    }
}
