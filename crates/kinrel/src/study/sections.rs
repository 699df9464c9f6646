//! The `[methods]`, `[[map]]` and `[sensitivity]` sections: what `kinrel run` computes, with
//! which settings.

use serde::{Deserialize, Serialize};

use crate::analysis::reliability::{Method, Settings};
use crate::analysis::sensitivity::SensitivityRequest;
use crate::analysis::workspace::{Grid, MapRequest, Metric, Plane};
use crate::error::{Error, Result, invalid};

/// `[methods]`: the methods `kinrel run` uses at every `[[analysis]]` and along the `[path]`, and
/// their settings (each can be overridden on the command line of `analyze`, `path` and `map`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct MethodsSpec {
    /// Methods by name (`mcs`, `is`, `is-ce`, `subset`, `fosm`, `fosm-scalar`, `form`, `sorm`, `sofm`,
    /// `sofm-paper`, `fuzzy`).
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
    pub sample_fuzzy_as: Option<crate::reliability::event::SampleFuzzyAs>,
    /// Fuzzy optimiser: `auto`, `de-paper`, `de`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimizer: Option<String>,
    /// Fuzzy α levels in [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_levels: Option<Vec<f64>>,
    /// α-cut reading: `literal` or `null-core`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_cut: Option<String>,
    /// Monte Carlo target coefficient of variation (also importance sampling's, default 0.05).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_cov: Option<f64>,
    /// Check every approximate method (FOSM, FORM, SORM, SOFM) by an unbiased estimate on a
    /// small budget (default: on in `kinrel run`, off elsewhere unless `--verify`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verify: Option<bool>,
    /// Subset simulation: samples per level (default 2000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subset_samples: Option<usize>,
    /// Subset simulation: the conditional sampler, `pcn` (default) or `mma`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subset_sampler: Option<String>,
}

impl MethodsSpec {
    /// The settings this section sets (defaults elsewhere).
    pub fn settings(&self) -> Result<Settings> {
        let mut s = Settings::default();
        if let Some(n) = self.samples {
            crate::reliability::mcs::check_samples(n).map_err(|e| e.at_field("methods.samples", ""))?;
            s.mcs.samples = n;
        }
        if let Some(seed) = self.seed {
            s.mcs.seed = seed;
            s.form.seed = seed;
            s.fuzzy.seed = seed;
        }
        s.mcs.target_cov = self.target_cov;
        if let Some(c) = self.target_cov {
            s.is.target_cov = c;
        }
        s.verify = self.verify.unwrap_or(false);
        if let Some(n) = self.subset_samples {
            s.subset.samples_per_level = n;
        }
        if let Some(m) = &self.subset_sampler {
            s.subset.sampler = m.parse().map_err(|e: Error| invalid("methods.subset_sampler", e.to_string()))?;
        }
        s.model = self.model;
        if let Some(f) = self.sample_fuzzy_as {
            s.sample_fuzzy_as = f;
        }
        if let Some(o) = &self.optimizer {
            s.fuzzy.optimizer = o.parse().map_err(|e: Error| invalid("methods.optimizer", e.to_string()))?;
        }
        if let Some(l) = &self.alpha_levels {
            if l.is_empty() {
                return Err(invalid(
                    "methods.alpha_levels",
                    "the list is empty: give the α levels in [0, 1] to solve, e.g. [0, 0.5, 1], or leave \
                     `alpha_levels` out for the defaults",
                ));
            }
            if let Some((i, a)) = l.iter().enumerate().find(|(_, a)| !(0.0..=1.0).contains(*a)) {
                return Err(invalid(
                    format!("methods.alpha_levels[{i}]"),
                    format!("{a} is not an α level: give levels in [0, 1], e.g. [0, 0.5, 1]"),
                ));
            }
            s.fuzzy.alpha_levels.clone_from(l);
        }
        if let Some(c) = &self.alpha_cut {
            s.fuzzy.cut = c.parse().map_err(|e: Error| invalid("methods.alpha_cut", e.to_string()))?;
        }
        Ok(s)
    }

    /// The methods the section names (repeats dropped), if it names any.
    pub fn method_list(&self) -> Result<Option<Vec<Method>>> {
        let Some(list) = &self.methods else { return Ok(None) };
        if list.is_empty() {
            return Err(invalid(
                "methods.methods",
                "the list is empty: name at least one method (mcs, is, is-ce, subset, fosm, fosm-scalar, form, sorm, sofm, \
                 sofm-paper, fuzzy), \
                 or leave `methods` out for the defaults",
            ));
        }
        let mut out = Vec::new();
        for name in list {
            let m: Method = name.parse().map_err(|e: Error| invalid("methods.methods", e.to_string()))?;
            if !out.contains(&m) {
                out.push(m);
            }
        }
        Ok(Some(out))
    }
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
    /// A closed chain that commands platform angles: the orientation (roll, pitch, yaw in the
    /// angle unit, URDF order) the platform holds at every node; home's when absent.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::study::value::exact_array_opt::<_, 3>"
    )]
    pub orientation: Option<[f64; 3]>,
}

impl MapSpec {
    /// Validates the map (`i`: its index in the file): a usable file name, known metrics, a
    /// valid plane and grid, a finite orientation (converted from the `angle` unit) where the
    /// mechanism takes one (`takes_orientation`: a closed chain commanding platform angles).
    pub fn validate(&self, i: usize, angle: crate::units::AngleUnit, takes_orientation: bool) -> Result<MapRequest> {
        let field = |f: &str| format!("map[{i}].{f}");
        let wrap = |f: &str, e: crate::error::Error| invalid(field(f), e.to_string());
        if self.metrics.is_empty() {
            return Err(invalid(field("metrics"), "name at least one metric: error, dexterity, pf, alpha_f, e_at_pf"));
        }
        let metrics =
            self.metrics.iter().map(|m| m.parse::<Metric>().map_err(|e| wrap("metrics", e))).collect::<Result<_>>()?;
        let plane: Plane = self.plane.parse().map_err(|e| wrap("plane", e))?;
        let grid = Grid::new(plane, self.offset, &self.range, self.step, false).map_err(|e| wrap("range", e))?;
        let ok = !self.name.is_empty() && self.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !ok {
            return Err(invalid(
                format!("map[{i}].name"),
                format!("`{}` must be a non-empty file name of letters, digits, - and _", self.name),
            ));
        }
        let orientation = match self.orientation {
            None => None,
            Some(_) if !takes_orientation => {
                return Err(invalid(
                    field("orientation"),
                    "a map's orientation is the platform orientation of a closed chain that commands platform \
                     angles (`[parallel] commanded`); leave it out",
                ));
            }
            Some(o) if o.iter().any(|v| !v.is_finite()) => {
                return Err(invalid(field("orientation"), format!("roll, pitch, yaw must be finite, found {o:?}")));
            }
            Some(o) => Some(o.map(|v| angle.to_rad(v))),
        };
        Ok(MapRequest {
            name: self.name.clone(),
            grid,
            metrics,
            samples: self.samples,
            log_scale: self.log_scale,
            orientation,
        })
    }
}

/// `[sensitivity]`: `kinrel run` also writes the sensitivities of every `[[analysis]]` pose
/// (`sensitivity.json` and bar charts); each field can be overridden on the command line of
/// `kinrel sensitivity`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(deny_unknown_fields)]
pub struct SensitivitySpec {
    /// Methods by name (`sobol`, `score`, `form`); default: all three (Sobol' alone without a
    /// `[limit]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub methods: Option<Vec<String>>,
    /// Sobol' base samples and the score's Monte Carlo samples (default: `[methods] samples`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// Bootstrap replicates of the Sobol' intervals (default 200; 0: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap: Option<usize>,
    /// Seed (default: `[methods] seed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

impl SensitivitySpec {
    /// Validates the section; `has_limit` says whether the study has a `[limit]` (the score and
    /// FORM need one).
    ///
    /// # Errors
    /// An unknown or empty method list, the score or FORM without a limit, or Sobol' settings
    /// that cannot run (fewer than 2 samples, too few bootstrap replicates).
    pub fn validate(&self, has_limit: bool) -> Result<SensitivityRequest> {
        use crate::reliability::sensitivity::SensitivityMethod;
        use crate::reliability::sensitivity::sobol::{DEFAULT_BOOTSTRAP, SobolOptions};
        let methods = match &self.methods {
            None => None,
            Some(list) if list.is_empty() => {
                return Err(invalid(
                    "sensitivity.methods",
                    "the list is empty: name at least one of sobol, score, form, or leave `methods` out for all three",
                ));
            }
            Some(list) => {
                let mut out: Vec<SensitivityMethod> = Vec::new();
                for name in list {
                    let m: SensitivityMethod =
                        name.parse().map_err(|e: Error| invalid("sensitivity.methods", e.to_string()))?;
                    if m.needs_limit() && !has_limit {
                        return Err(invalid(
                            "sensitivity.methods",
                            format!("`{name}` differentiates the probability of failure: add a [limit] with e_max"),
                        ));
                    }
                    if !out.contains(&m) {
                        out.push(m);
                    }
                }
                Some(out)
            }
        };
        // The checks of the Sobol' options, on the fields the section gives.
        let defaults = SobolOptions::default();
        let given = SobolOptions {
            samples: self.samples.unwrap_or(defaults.samples),
            seed: 0,
            bootstrap: self.bootstrap.unwrap_or(DEFAULT_BOOTSTRAP),
        };
        given.check().map_err(|e| match e {
            Error::Invalid { field, message } => invalid(format!("sensitivity.{field}"), message),
            other => other,
        })?;
        Ok(SensitivityRequest { methods, samples: self.samples, seed: self.seed, bootstrap: self.bootstrap })
    }
}

/// `[design]`: the tolerance allocation of `kinrel design` (and `kinrel run`): the cost model
/// `Σ k·w_g / t_g^p` over the groups, their bounds and the target.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// `{ k = …, exponent = … }` (default k = 1, exponent = 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost: Option<CostSpec>,
    /// Weights by group name (`"joint 2" = 3`, `"link a2" = 0.5`); 1 for the others.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub weights: std::collections::BTreeMap<String, f64>,
    /// `joint` (default: a joint's clearance and joint error together) or `input`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub groups: Option<String>,
    /// `[t_min, t_max]`: bounds on the factors on the given tolerances (default [0.001, 1000]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<[f64; 2]>,
    /// The target probability of failure at every pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_pf: Option<f64>,
    /// Or a fuzzy criterion: the failure possibility to keep, `α_f ≤ A` (linear model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_alpha: Option<f64>,
    /// Or the certified worst case `e_α0 ≤ e_max` (linear model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst_case: Option<bool>,
}

impl DesignSpec {
    /// Whether the section names its criterion (`kinrel run` allocates only then).
    pub fn has_criterion(&self) -> bool {
        self.target_pf.is_some() || self.target_alpha.is_some() || self.worst_case == Some(true)
    }
}

/// `cost = { k = …, exponent = … }`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    /// The coefficient.
    pub k: f64,
    /// The exponent `p`.
    pub exponent: f64,
}

impl DesignSpec {
    /// The allocation request (the target from the section, else `target_pf`).
    ///
    /// # Errors
    /// No target, a target outside (0, 0.5), an unknown grouping, bounds not `0 < t_min < t_max`,
    /// or a cost or weight that is not a positive number.
    pub fn request(
        &self,
        criterion: Option<crate::analysis::design::Criterion>,
    ) -> Result<crate::analysis::design::AllocationRequest> {
        use crate::analysis::design::{AllocationRequest, Criterion, Grouping};
        let criterion = match (criterion, self.target_pf, self.target_alpha, self.worst_case == Some(true)) {
            (Some(c), ..) => c,
            (None, Some(p), None, false) => Criterion::TargetPf(p),
            (None, None, Some(a), false) => Criterion::TargetAlpha(a),
            (None, None, None, true) => Criterion::WorstCase,
            (None, None, None, false) => {
                return Err(invalid(
                    "design.target_pf",
                    "say what must hold: `target_pf = 1e-3` (or --target-pf), `target_alpha = 0.1` or `worst_case = true`",
                ));
            }
            _ => return Err(invalid("design", "give one of target_pf, target_alpha and worst_case")),
        };
        match criterion {
            Criterion::TargetPf(p) => {
                crate::reliability::result::check_target(p).map_err(|e| e.at_field("design.target_pf", ""))?;
            }
            Criterion::TargetAlpha(a) if !(a > 0.0 && a < 1.0) => {
                return Err(invalid("design.target_alpha", format!("{a} must be a possibility in (0, 1)")));
            }
            _ => {}
        }
        let grouping = match self.groups.as_deref() {
            None | Some("joint") => Grouping::Joint,
            Some("input") => Grouping::Input,
            Some(g) => return Err(invalid("design.groups", format!("`{g}` is not a grouping: choose joint or input"))),
        };
        let cost = self.cost.unwrap_or(CostSpec { k: 1.0, exponent: 1.0 });
        for (f, v) in [("design.cost.k", cost.k), ("design.cost.exponent", cost.exponent)] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(invalid(f, format!("{v} must be a positive number")));
            }
        }
        for (name, w) in &self.weights {
            if !(*w > 0.0 && w.is_finite()) {
                return Err(invalid(format!("design.weights.\"{name}\""), format!("{w} must be a positive number")));
            }
        }
        let bounds = self.bounds.unwrap_or([1e-3, 1e3]);
        if !(bounds[0] > 0.0 && bounds[1] > bounds[0] && bounds[1].is_finite()) {
            return Err(invalid("design.bounds", format!("{bounds:?} must be [t_min, t_max] with 0 < t_min < t_max")));
        }
        Ok(AllocationRequest {
            grouping,
            k: cost.k,
            exponent: cost.exponent,
            weights: self.weights.iter().map(|(n, w)| (n.clone(), *w)).collect(),
            bounds,
            criterion,
        })
    }
}
