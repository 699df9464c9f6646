//! How an uncertain value is written in a study file: a bare number or a one-key table,
//! `{ triangular = [a, m, b] }`, `{ trapezoidal = [a, b, c, d] }`, `{ interval = [lo, hi] }`,
//! `{ uniform = [lo, hi] }`, `{ normal = { mean, std } }`, `{ truncated_normal = { mean, std, lo, hi } }`,
//! `{ moments = { mean, std, skewness, kurtosis } }`.
//!
//! The file form is read into [`UncertainSpec`] (not yet validated); the study validates it into
//! the domain's [`Uncertain`] by the same rules as its checked constructors.

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};

use crate::uncertainty::Uncertain;
use crate::uncertainty::distribution::MomentFamily;

/// Deserializes exactly `N` numbers (TOML's array reader would silently drop extra entries of a
/// fixed-size array).
pub(crate) fn exact_array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    let n = v.len();
    v.try_into().map_err(|_| de::Error::custom(format!("expected exactly {N} numbers, found {n}")))
}

/// [`exact_array`] for an optional field (use with `#[serde(default)]`).
pub(crate) fn exact_array_opt<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    exact_array::<D, N>(d).map(Some)
}

/// The table forms of an uncertain value, as written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
enum Form {
    Triangular(#[serde(deserialize_with = "exact_array::<_, 3>")] [f64; 3]),
    Trapezoidal(#[serde(deserialize_with = "exact_array::<_, 4>")] [f64; 4]),
    Interval(#[serde(deserialize_with = "exact_array::<_, 2>")] [f64; 2]),
    Uniform(#[serde(deserialize_with = "exact_array::<_, 2>")] [f64; 2]),
    Normal {
        mean: f64,
        std: f64,
    },
    Moments {
        mean: f64,
        std: f64,
        skewness: f64,
        kurtosis: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        family: Option<MomentFamily>,
    },
    TruncatedNormal {
        mean: f64,
        std: f64,
        lo: f64,
        hi: f64,
    },
}

impl From<Form> for Uncertain {
    fn from(f: Form) -> Self {
        match f {
            Form::Triangular(a) => Self::Triangular(a),
            Form::Trapezoidal(a) => Self::Trapezoidal(a),
            Form::Interval(a) => Self::Interval(a),
            Form::Uniform(a) => Self::Uniform(a),
            Form::Normal { mean, std } => Self::Normal { mean, std },
            Form::Moments { mean, std, skewness, kurtosis, family } => {
                Self::Moments { mean, std, skewness, kurtosis, family }
            }
            Form::TruncatedNormal { mean, std, lo, hi } => Self::TruncatedNormal { mean, std, lo, hi },
        }
    }
}

/// An uncertain value as written in a file (a number or a one-key table), not yet validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncertainSpec(pub Uncertain);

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
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let form = Form::deserialize(de::value::MapAccessDeserializer::new(&mut map))?;
                // the enum reads the table's first key; a second one would be dropped silently
                if let Some(extra) = map.next_key::<String>()? {
                    return Err(de::Error::custom(format!(
                        "a value takes one form, and `{extra}` is a second one in the same table: write one of \
                         {{ triangular = [l, m, r] }}, {{ uniform = [lo, hi] }}, {{ normal = {{ mean, std }} }}, …"
                    )));
                }
                Ok(UncertainSpec(form.into()))
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for UncertainSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let form = match self.0 {
            Uncertain::Crisp(v) => return s.serialize_f64(v),
            Uncertain::Triangular(a) => Form::Triangular(a),
            Uncertain::Trapezoidal(a) => Form::Trapezoidal(a),
            Uncertain::Interval(a) => Form::Interval(a),
            Uncertain::Uniform(a) => Form::Uniform(a),
            Uncertain::Normal { mean, std } => Form::Normal { mean, std },
            Uncertain::Moments { mean, std, skewness, kurtosis, family } => {
                Form::Moments { mean, std, skewness, kurtosis, family }
            }
            Uncertain::TruncatedNormal { mean, std, lo, hi } => Form::TruncatedNormal { mean, std, lo, hi },
        };
        form.serialize(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize, Serialize)]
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
        assert_eq!(
            parse("{ truncated_normal = { mean = 0, std = 1, lo = -1, hi = 2 } }").unwrap(),
            Uncertain::TruncatedNormal { mean: 0.0, std: 1.0, lo: -1.0, hi: 2.0 }
        );
    }

    #[test]
    fn refuses_unknown_forms_and_keys() {
        assert!(parse("{ gaussian = [0, 1] }").unwrap_err().contains("unknown variant"));
        assert!(parse("{ normal = { mean = 0, sigma = 1 } }").unwrap_err().contains("sigma"));
        assert!(parse("{ triangular = [0, 1] }").unwrap_err().contains("exactly 3"));
        // two forms in one table were once read as the first, silently
        let e = parse("{ triangular = [0, 0.5, 1], uniform = [0, 1] }").unwrap_err();
        assert!(e.contains("`uniform` is a second one"), "{e}");
        assert!(parse("\"abc\"").is_err());
    }

    #[test]
    fn writes_what_it_reads() {
        for s in [
            "2.5",
            "{ triangular = [0, 0.05, 0.1] }",
            "{ normal = { mean = 0, std = 0.5 } }",
            "{ moments = { mean = 0, std = 0.5, skewness = 0.45, kurtosis = 4.36, family = \"max-entropy\" } }",
        ] {
            let w: W = toml::from_str(&format!("v = {s}")).unwrap();
            let back: W = toml::from_str(&toml::to_string(&w).unwrap()).unwrap();
            assert_eq!(back.v, w.v, "{s}");
        }
    }
}
