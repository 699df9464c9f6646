//! Uncertain values as written in study files: a crisp number, a fuzzy number (triangular,
//! trapezoidal, interval) or a random variable (uniform, normal, four moments).
//!
//! In TOML an uncertain value is a bare number or a one-key table:
//! `{ triangular = [a, m, b] }`, `{ trapezoidal = [a, b, c, d] }`, `{ interval = [lo, hi] }`,
//! `{ uniform = [lo, hi] }`, `{ normal = { mean, std } }`,
//! `{ moments = { mean, std, skewness, kurtosis } }`.

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};

use crate::error::{Result, invalid};

/// An uncertain value, validated (finite, ordered, σ > 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Uncertain {
    /// A crisp (certain) number.
    #[serde(skip)]
    Crisp(f64),
    /// Triangular fuzzy number ⟨l, m, r⟩.
    Triangular(#[serde(deserialize_with = "crate::study::exact_array::<_, 3>")] [f64; 3]),
    /// Trapezoidal fuzzy number ⟨a, b, c, d⟩ with core [b, c].
    Trapezoidal(#[serde(deserialize_with = "crate::study::exact_array::<_, 4>")] [f64; 4]),
    /// An interval (a fuzzy number whose every α-cut is the interval).
    Interval(#[serde(deserialize_with = "crate::study::exact_array::<_, 2>")] [f64; 2]),
    /// Uniform random variable on [lo, hi].
    Uniform(#[serde(deserialize_with = "crate::study::exact_array::<_, 2>")] [f64; 2]),
    /// Normal random variable.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        std: f64,
    },
    /// A random variable known by its first four moments.
    Moments {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        std: f64,
        /// Skewness (third standardized moment).
        skewness: f64,
        /// Kurtosis (fourth standardized moment, 3 for a normal; not the excess).
        kurtosis: f64,
        /// The distribution fitted to the moments: `johnson` (default) or `max-entropy`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        family: Option<crate::uncertainty::distribution::MomentFamily>,
    },
    /// A normal random variable truncated to `[lo, hi]`.
    TruncatedNormal {
        /// Mean of the untruncated normal.
        mean: f64,
        /// Standard deviation of the untruncated normal (> 0).
        std: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

/// The kind of uncertainty a value expresses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Nature {
    /// No uncertainty.
    Crisp,
    /// Possibilistic (fuzzy): triangular, trapezoidal, interval.
    Fuzzy,
    /// Probabilistic: uniform, normal, moments.
    Random,
}

impl<'de> Deserialize<'de> for UncertainSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = UncertainSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a number or one of { triangular = [l, m, r] }, { trapezoidal = [a, b, c, d] }, \
                     { interval = [lo, hi] }, { uniform = [lo, hi] }, { normal = { mean, std } }, \
                     { moments = { mean, std, skewness, kurtosis } }",
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Ok(UncertainSpec(Uncertain::Crisp(v)))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                Ok(UncertainSpec(Uncertain::Crisp(v as f64)))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                Ok(UncertainSpec(Uncertain::Crisp(v as f64)))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                Uncertain::deserialize(de::value::MapAccessDeserializer::new(map)).map(UncertainSpec)
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for UncertainSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            Uncertain::Crisp(v) => s.serialize_f64(v),
            ref other => other.serialize(s),
        }
    }
}

/// An uncertain value as written in a file (a number or a one-key table), not yet validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncertainSpec(pub Uncertain);

impl Uncertain {
    /// Checks the value: finite numbers, `l ≤ m ≤ r`, `lo ≤ hi`, `std > 0`, and
    /// `kurtosis ≥ 1 + skewness²` (no distribution has other moments). `field` names it in errors.
    pub fn validate(self, field: &str) -> Result<Self> {
        let nums: Vec<f64> = match self {
            Self::Crisp(v) => vec![v],
            Self::Triangular(a) => a.to_vec(),
            Self::Trapezoidal(a) => a.to_vec(),
            Self::Interval(a) | Self::Uniform(a) => a.to_vec(),
            Self::Normal { mean, std } => vec![mean, std],
            Self::Moments { mean, std, skewness, kurtosis, .. } => vec![mean, std, skewness, kurtosis],
            Self::TruncatedNormal { mean, std, lo, hi } => vec![mean, std, lo, hi],
        };
        if let Some(v) = nums.iter().find(|v| !v.is_finite()) {
            return Err(invalid(field, format!("{v} is not a finite number")));
        }
        let ordered = |a: &[f64]| a.windows(2).all(|w| w[0] <= w[1]);
        match self {
            Self::Triangular(a) if !ordered(&a) => {
                Err(invalid(field, format!("triangular {a:?} must have l ≤ m ≤ r (lower, mode, upper)")))
            }
            Self::Trapezoidal(a) if !ordered(&a) => {
                Err(invalid(field, format!("trapezoidal {a:?} must have a ≤ b ≤ c ≤ d")))
            }
            Self::Interval(a) | Self::Uniform(a) if !ordered(&a) => {
                Err(invalid(field, format!("{a:?} must be [lower, upper] with lower ≤ upper")))
            }
            Self::Uniform(a) if a[0] == a[1] => {
                Err(invalid(field, format!("uniform {a:?} has zero width: write the number itself for a crisp value")))
            }
            Self::TruncatedNormal { lo, hi, .. } if lo >= hi => {
                Err(invalid(field, format!("truncated_normal bounds lo = {lo}, hi = {hi} must have lo < hi")))
            }
            Self::Normal { std, .. } | Self::Moments { std, .. } | Self::TruncatedNormal { std, .. } if std <= 0.0 => {
                Err(invalid(field, format!("std = {std} must be > 0 (write the number itself for a crisp value)")))
            }
            Self::Moments { skewness, kurtosis, .. } if kurtosis < 1.0 + skewness * skewness => Err(invalid(
                field,
                format!(
                    "no distribution has skewness {skewness} and kurtosis {kurtosis}: kurtosis must be ≥ 1 + skewness² = {} \
                     (kurtosis is the fourth standardized moment, 3 for a normal, not the excess)",
                    1.0 + skewness * skewness
                ),
            )),
            _ => Ok(self),
        }
    }

    /// The nominal value: the number itself, the mode (triangular), the middle of the core
    /// (trapezoidal) or of the interval, the mean.
    pub fn nominal(&self) -> f64 {
        match *self {
            Self::Crisp(v) => v,
            Self::Triangular([_, m, _]) => m,
            Self::Trapezoidal([_, b, c, _]) => 0.5 * (b + c),
            Self::Interval([lo, hi]) | Self::Uniform([lo, hi]) => 0.5 * (lo + hi),
            Self::Normal { mean, .. } | Self::Moments { mean, .. } => mean,
            Self::TruncatedNormal { mean, std, lo, hi } => {
                crate::uncertainty::distribution::Distribution::truncated_normal(mean, std, lo, hi)
                    .map_or(mean.clamp(lo, hi), |d| d.mean())
            }
        }
    }

    /// The support `[lower, upper]` (infinite for normal and moments).
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Self::Crisp(v) => (v, v),
            Self::Triangular([l, _, r]) => (l, r),
            Self::Trapezoidal([a, _, _, d]) => (a, d),
            Self::Interval([lo, hi]) | Self::Uniform([lo, hi]) | Self::TruncatedNormal { lo, hi, .. } => (lo, hi),
            Self::Normal { .. } | Self::Moments { .. } => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }

    /// The scale of the value's uncertainty: the half-width of a bounded support, or σ.
    pub fn scale(&self) -> f64 {
        match *self {
            Self::Normal { std, .. } | Self::Moments { std, .. } => std,
            Self::TruncatedNormal { mean, std, lo, hi } => {
                crate::uncertainty::distribution::Distribution::truncated_normal(mean, std, lo, hi)
                    .map_or(std, |d| d.std())
            }
            _ => {
                let (lo, hi) = self.support();
                0.5 * (hi - lo)
            }
        }
    }

    /// Crisp, fuzzy or random.
    pub fn nature(&self) -> Nature {
        match self {
            Self::Crisp(_) => Nature::Crisp,
            Self::Triangular(_) | Self::Trapezoidal(_) | Self::Interval(_) => Nature::Fuzzy,
            Self::Uniform(_) | Self::Normal { .. } | Self::Moments { .. } | Self::TruncatedNormal { .. } => {
                Nature::Random
            }
        }
    }

    /// The same value with every number multiplied by `k > 0` (unit conversion).
    pub fn scaled(&self, k: f64) -> Self {
        match *self {
            Self::Crisp(v) => Self::Crisp(v * k),
            Self::Triangular(a) => Self::Triangular(a.map(|v| v * k)),
            Self::Trapezoidal(a) => Self::Trapezoidal(a.map(|v| v * k)),
            Self::Interval(a) => Self::Interval(a.map(|v| v * k)),
            Self::Uniform(a) => Self::Uniform(a.map(|v| v * k)),
            Self::Normal { mean, std } => Self::Normal { mean: mean * k, std: std * k },
            Self::Moments { mean, std, skewness, kurtosis, family } => {
                Self::Moments { mean: mean * k, std: std * k, skewness, kurtosis, family }
            }
            Self::TruncatedNormal { mean, std, lo, hi } => {
                Self::TruncatedNormal { mean: mean * k, std: std * k, lo: lo * k, hi: hi * k }
            }
        }
    }

    /// Whether this value is the crisp number `v`.
    pub fn is_crisp(&self) -> bool {
        matches!(self, Self::Crisp(_))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct W {
        v: UncertainSpec,
    }

    fn parse(s: &str) -> std::result::Result<Uncertain, String> {
        toml::from_str::<W>(&format!("v = {s}")).map(|w| w.v.0).map_err(|e| e.to_string())
    }

    #[test]
    fn parses_every_form() {
        assert_eq!(parse("3").unwrap(), Uncertain::Crisp(3.0));
        assert_eq!(parse("-2.5").unwrap(), Uncertain::Crisp(-2.5));
        assert_eq!(parse("{ triangular = [0, 0.05, 0.1] }").unwrap(), Uncertain::Triangular([0.0, 0.05, 0.1]));
        assert_eq!(parse("{ trapezoidal = [0, 1, 2, 3] }").unwrap(), Uncertain::Trapezoidal([0.0, 1.0, 2.0, 3.0]));
        assert_eq!(parse("{ interval = [-1, 1] }").unwrap(), Uncertain::Interval([-1.0, 1.0]));
        assert_eq!(parse("{ uniform = [-0.5, 0.5] }").unwrap(), Uncertain::Uniform([-0.5, 0.5]));
        assert_eq!(parse("{ normal = { mean = 0, std = 0.5 } }").unwrap(), Uncertain::Normal { mean: 0.0, std: 0.5 });
        assert_eq!(
            parse("{ moments = { mean = 0, std = 0.5, skewness = 0.45, kurtosis = 4.36 } }").unwrap(),
            Uncertain::Moments { mean: 0.0, std: 0.5, skewness: 0.45, kurtosis: 4.36, family: None }
        );
    }

    #[test]
    fn refuses_unknown_forms_and_keys() {
        assert!(parse("{ gaussian = [0, 1] }").unwrap_err().contains("unknown variant"));
        assert!(parse("{ normal = { mean = 0, sigma = 1 } }").unwrap_err().contains("sigma"));
        assert!(parse("\"abc\"").is_err());
    }

    #[test]
    fn validation_names_the_problem() {
        let e = Uncertain::Triangular([0.0, 0.2, 0.1]).validate("x").unwrap_err().to_string();
        assert!(e.contains("l ≤ m ≤ r"), "{e}");
        let e = Uncertain::Normal { mean: 0.0, std: -1.0 }.validate("x").unwrap_err().to_string();
        assert!(e.contains("std"), "{e}");
        let e = Uncertain::Moments { mean: 0.0, std: 1.0, skewness: 2.0, kurtosis: 4.0, family: None }
            .validate("x")
            .unwrap_err();
        assert!(e.to_string().contains("1 + skewness²"), "{e}");
        assert!(Uncertain::Crisp(f64::NAN).validate("x").is_err());
        assert!(
            Uncertain::Moments { mean: 0.0, std: 0.5, skewness: 0.45, kurtosis: 4.36, family: None }
                .validate("x")
                .is_ok()
        );
    }

    #[test]
    fn nominal_support_and_scale() {
        let t = Uncertain::Triangular([0.0, 0.05, 0.1]);
        assert_eq!((t.nominal(), t.support(), t.scale()), (0.05, (0.0, 0.1), 0.05));
        let n = Uncertain::Normal { mean: 1.0, std: 0.2 };
        assert_eq!((n.nominal(), n.scale()), (1.0, 0.2));
        assert_eq!(Uncertain::Trapezoidal([0.0, 1.0, 3.0, 4.0]).nominal(), 2.0);
    }
}
