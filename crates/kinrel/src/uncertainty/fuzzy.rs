//! Fuzzy numbers and their α-cuts (fuzzy paper §3.3.1, Eqs. 12–13).
//!
//! Every fuzzy number kinrel handles is a trapezoid `⟨a, b, c, d⟩`: support `[a, d]`, core
//! `[b, c]`, membership rising linearly on `[a, b]` and falling on `[c, d]`. A triangular number
//! `⟨l, m, r⟩` is `⟨l, m, m, r⟩`, an interval `[lo, hi]` is `⟨lo, lo, hi, hi⟩` and a crisp
//! number `v` is `⟨v, v, v, v⟩`.
//!
//! Two readings of the α-cut are offered (CONVENTIONS, "Fuzzy numbers and the failure
//! possibility"):
//! - [`CutReading::Literal`] (default): `[a + α(b − a), d − α(d − c)]`, the cut of the number as
//!   written (for a triangle `[l + α(m − l), r − α(r − m)]`).
//! - [`CutReading::NullCore`]: the paper's Eq. 15 reading, where the error has possibility 1 at
//!   zero. A *magnitude* (a clearance size, a joint or link error) is read as the triangle
//!   `⟨min(a, 0), 0, max(d, 0)⟩`, so its cut is `[(1 − α)·min(a, 0), (1 − α)·max(d, 0)]` — for
//!   the usual `a ≥ 0` that is `[0, (1 − α)·d]`. A direction (the clearance angle γ) keeps the
//!   literal cut.

use std::fmt;
use std::str::FromStr;

use crate::error::{Result, invalid};
use crate::uncertainty::Uncertain;

/// How α-cuts of the inputs are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum CutReading {
    /// The cut of the number as written: `[a + α(b − a), d − α(d − c)]`.
    #[default]
    Literal,
    /// Magnitudes shrink to zero: `[(1 − α)·min(a, 0), (1 − α)·max(d, 0)]`; directions literal.
    NullCore,
}

impl CutReading {
    /// The name used in study files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Literal => "literal",
            Self::NullCore => "null-core",
        }
    }
}

impl fmt::Display for CutReading {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for CutReading {
    type Err = crate::Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "literal" => Ok(Self::Literal),
            "null-core" => Ok(Self::NullCore),
            other => Err(invalid("cut", format!("unknown α-cut reading `{other}`: choose `literal` or `null-core`"))),
        }
    }
}

/// A validated trapezoidal fuzzy number `⟨a, b, c, d⟩` (`a ≤ b ≤ c ≤ d`, all finite).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FuzzyNumber {
    points: [f64; 4],
}

impl FuzzyNumber {
    /// A trapezoidal number `⟨a, b, c, d⟩` with support `[a, d]` and core `[b, c]`
    /// (fuzzy paper Eq. 12, Fig. 2). `field` names the value in errors.
    pub fn trapezoidal(a: f64, b: f64, c: f64, d: f64, field: &str) -> Result<Self> {
        let points = [a, b, c, d];
        if let Some(v) = points.iter().find(|v| !v.is_finite()) {
            return Err(invalid(field, format!("{v} is not a finite number")));
        }
        if !points.windows(2).all(|w| w[0] <= w[1]) {
            return Err(invalid(
                field,
                format!("fuzzy number {points:?} must have a ≤ b ≤ c ≤ d (support [a, d], core [b, c])"),
            ));
        }
        Ok(Self { points })
    }

    /// A triangular number `⟨l, m, r⟩` (`l ≤ m ≤ r`), the paper's inputs (§4).
    pub fn triangular(l: f64, m: f64, r: f64, field: &str) -> Result<Self> {
        if [l, m, r].iter().all(|v| v.is_finite()) && !(l <= m && m <= r) {
            return Err(invalid(field, format!("triangular [{l}, {m}, {r}] must have l ≤ m ≤ r (lower, mode, upper)")));
        }
        Self::trapezoidal(l, m, m, r, field)
    }

    /// An interval `[lo, hi]`: every α-cut is the interval (a degenerate trapezoid).
    pub fn interval(lo: f64, hi: f64, field: &str) -> Result<Self> {
        if lo.is_finite() && hi.is_finite() && lo > hi {
            return Err(invalid(field, format!("interval [{lo}, {hi}] must have lower ≤ upper")));
        }
        Self::trapezoidal(lo, lo, hi, hi, field)
    }

    /// A crisp number: every α-cut is `[v, v]`.
    pub fn crisp(v: f64, field: &str) -> Result<Self> {
        Self::trapezoidal(v, v, v, v, field)
    }

    /// The fuzzy number of an uncertain input: triangular, trapezoidal, interval and crisp values
    /// map to themselves, a uniform `[lo, hi]` to the interval `[lo, hi]` (ARCHITECTURE, study
    /// file). Normal and four-moment inputs have no bounded support and are refused.
    pub fn from_uncertain(value: &Uncertain, field: &str) -> Result<Self> {
        match *value {
            Uncertain::Crisp(v) => Self::crisp(v, field),
            Uncertain::Triangular([l, m, r]) => Self::triangular(l, m, r, field),
            Uncertain::Trapezoidal([a, b, c, d]) => Self::trapezoidal(a, b, c, d, field),
            Uncertain::Interval([lo, hi]) | Uncertain::Uniform([lo, hi]) => Self::interval(lo, hi, field),
            Uncertain::Normal { .. } | Uncertain::Moments { .. } | Uncertain::TruncatedNormal { .. } => Err(invalid(
                field,
                "fuzzy methods take triangular, trapezoidal, interval or uniform inputs; this input is a \
                 normal, truncated normal or four-moment random variable: give it as a fuzzy number or use a \
                 probabilistic method",
            )),
        }
    }

    /// The four points `[a, b, c, d]`.
    pub fn points(&self) -> [f64; 4] {
        self.points
    }

    /// The support `[a, d]` (the α = 0 cut of the literal reading).
    pub fn support(&self) -> [f64; 2] {
        [self.points[0], self.points[3]]
    }

    /// The core `[b, c]` (the α = 1 cut of the literal reading).
    pub fn core(&self) -> [f64; 2] {
        [self.points[1], self.points[2]]
    }

    /// The membership `μ(v)` of a value (fuzzy paper Eq. 12 for a trapezoid).
    pub fn membership(&self, v: f64) -> f64 {
        let [a, b, c, d] = self.points;
        if v < a || v > d || v.is_nan() {
            0.0
        } else if v < b {
            (v - a) / (b - a)
        } else if v <= c {
            1.0
        } else {
            (d - v) / (d - c)
        }
    }

    /// The α-cut `[lower, upper]` (fuzzy paper Eq. 13) in the given reading; `magnitude` says
    /// whether the number is a magnitude (shrinks to 0 in the null-core reading) or a direction
    /// such as γ (always literal). `alpha` must lie in [0, 1].
    pub fn alpha_cut(&self, alpha: f64, reading: CutReading, magnitude: bool) -> Result<[f64; 2]> {
        check_alpha(alpha, "alpha")?;
        let [a, b, c, d] = self.points;
        if reading == CutReading::NullCore && magnitude {
            return Ok([(1.0 - alpha) * a.min(0.0), (1.0 - alpha) * d.max(0.0)]);
        }
        // Clamp against rounding so cuts stay nested inside the support.
        let lo = (a + alpha * (b - a)).clamp(a, b);
        let hi = (d - alpha * (d - c)).clamp(c, d);
        Ok([lo, hi])
    }
}

/// Checks that an α level lies in [0, 1].
pub(crate) fn check_alpha(alpha: f64, field: &str) -> Result<()> {
    if (0.0..=1.0).contains(&alpha) { Ok(()) } else { Err(invalid(field, format!("α = {alpha} must lie in [0, 1]"))) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literal_cuts_of_a_triangle() {
        // Closed form [l + α(m − l), r − α(r − m)] for ⟨0, 0.05, 0.1⟩; exact up to rounding.
        let t = FuzzyNumber::triangular(0.0, 0.05, 0.1, "x").unwrap();
        for (alpha, want) in [(0.0, [0.0, 0.1]), (0.5, [0.025, 0.075]), (1.0, [0.05, 0.05])] {
            let got = t.alpha_cut(alpha, CutReading::Literal, true).unwrap();
            assert!((got[0] - want[0]).abs() < 1e-15 && (got[1] - want[1]).abs() < 1e-15, "{alpha}: {got:?}");
        }
    }

    #[test]
    fn null_core_shrinks_magnitudes_only() {
        // [0, (1 − α)·r] for a magnitude; γ keeps the literal cut [l + α(m − l), r − α(r − m)].
        let t = FuzzyNumber::triangular(0.0, 0.05, 0.1, "x").unwrap();
        assert_eq!(t.alpha_cut(0.25, CutReading::NullCore, true).unwrap(), [0.0, 0.75 * 0.1]);
        assert_eq!(t.alpha_cut(1.0, CutReading::NullCore, true).unwrap(), [0.0, 0.0]);
        let g = FuzzyNumber::triangular(0.0, 180.0, 360.0, "g").unwrap();
        assert_eq!(g.alpha_cut(0.5, CutReading::NullCore, false).unwrap(), [90.0, 270.0]);
        // A symmetric error shrinks to 0 from both sides.
        let e = FuzzyNumber::triangular(-2.0, 0.5, 1.0, "e").unwrap();
        assert_eq!(e.alpha_cut(0.5, CutReading::NullCore, true).unwrap(), [-1.0, 0.5]);
    }

    #[test]
    fn trapezoid_interval_and_membership() {
        // Hand values of the trapezoid ⟨0, 1, 3, 4⟩: μ(0.5) = 0.5, μ(2) = 1, μ(3.5) = 0.5.
        let t = FuzzyNumber::trapezoidal(0.0, 1.0, 3.0, 4.0, "x").unwrap();
        assert_eq!(t.alpha_cut(0.5, CutReading::Literal, true).unwrap(), [0.5, 3.5]);
        assert_eq!([t.membership(0.5), t.membership(2.0), t.membership(3.5), t.membership(5.0)], [0.5, 1.0, 0.5, 0.0]);
        let i = FuzzyNumber::interval(-1.0, 2.0, "x").unwrap();
        assert_eq!(i.alpha_cut(0.7, CutReading::Literal, true).unwrap(), [-1.0, 2.0]);
        assert_eq!(FuzzyNumber::crisp(3.0, "x").unwrap().alpha_cut(0.0, CutReading::Literal, true).unwrap(), [3.0; 2]);
    }

    #[test]
    fn refuses_bad_numbers() {
        let e = FuzzyNumber::triangular(0.2, 0.1, 0.3, "clearance.beta_xy").unwrap_err().to_string();
        assert!(e.contains("l ≤ m ≤ r") && e.contains("clearance.beta_xy"), "{e}");
        assert!(FuzzyNumber::triangular(0.0, f64::NAN, 1.0, "x").unwrap_err().to_string().contains("finite"));
        assert!(FuzzyNumber::trapezoidal(0.0, 2.0, 1.0, 3.0, "x").is_err());
        assert!(FuzzyNumber::interval(1.0, 0.0, "x").is_err());
        let t = FuzzyNumber::triangular(0.0, 1.0, 2.0, "x").unwrap();
        for alpha in [-0.1, 1.5, f64::NAN] {
            assert!(t.alpha_cut(alpha, CutReading::Literal, true).unwrap_err().to_string().contains("[0, 1]"));
        }
        assert!("bogus".parse::<CutReading>().unwrap_err().to_string().contains("null-core"));
    }

    #[test]
    fn from_uncertain_maps_and_refuses() {
        let u = FuzzyNumber::from_uncertain(&Uncertain::Uniform([-1.0, 1.0]), "x").unwrap();
        assert_eq!(u.points(), [-1.0, -1.0, 1.0, 1.0]);
        let t = FuzzyNumber::from_uncertain(&Uncertain::Triangular([0.0, 1.0, 2.0]), "x").unwrap();
        assert_eq!(t.points(), [0.0, 1.0, 1.0, 2.0]);
        let e = FuzzyNumber::from_uncertain(&Uncertain::Normal { mean: 0.0, std: 1.0 }, "joint_error").unwrap_err();
        assert!(e.to_string().contains("fuzzy methods take triangular, trapezoidal, interval or uniform inputs"));
        let m = Uncertain::Moments { mean: 0.0, std: 1.0, skewness: 0.0, kurtosis: 3.0, family: None };
        assert!(FuzzyNumber::from_uncertain(&m, "x").is_err());
    }
}
