//! The `[path]` section: a tool path given by explicit points or by a parametric curve (the SOFM
//! paper's Eq. 27), an optional orientation to hold, and how a path-wide Monte Carlo draws inputs.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::expr::Expr;
use super::value::{exact_array, exact_array_opt};
use crate::analysis::path::{Draw, Path};
use crate::error::{Result, invalid};
use crate::mechanism::Chain;

/// A number, or an expression such as `"4*pi"`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum NumberOrExpr {
    /// A number.
    Number(f64),
    /// An expression without `t`.
    Expr(String),
}

impl NumberOrExpr {
    fn value(&self, field: &str) -> Result<f64> {
        let v = match self {
            Self::Number(v) => *v,
            Self::Expr(s) => Expr::parse(s, field)?.eval(f64::NAN),
        };
        if v.is_finite() {
            Ok(v)
        } else {
            Err(invalid(field, format!("{self:?} is not a finite number (expressions here cannot use t)")))
        }
    }
}

/// The parameter range of a curve: `t = from, from + step, …` up to and including `to`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First value.
    pub from: NumberOrExpr,
    /// Last value (included within 1e-9·step).
    pub to: NumberOrExpr,
    /// Step (> 0); or give `count`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<NumberOrExpr>,
    /// Number of points, evenly spaced from `from` to `to` (in place of `step`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
}

/// A parametric curve `p(t) = (x(t), y(t), z(t))` in the length unit.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CurveSpec {
    /// x(t).
    pub x: String,
    /// y(t).
    pub y: String,
    /// z(t).
    pub z: String,
    /// The values of t.
    pub t: RangeSpec,
}

/// The orientation the tool holds along the path.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OrientationSpec {
    /// The orientation of the tool at this configuration (file units); it is also the warm start
    /// of the first point's inverse kinematics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<f64>>,
    /// Roll, pitch, yaw (URDF order, the angle unit).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact_array_opt::<_, 3>")]
    pub rpy: Option<[f64; 3]>,
}

/// The `[path]` section as written.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// A name for results.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Explicit points `[[x, y, z], …]` in the length unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<PointSpec>>,
    /// A parametric curve (in place of `points`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curve: Option<CurveSpec>,
    /// The orientation to hold (position-only inverse kinematics without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<OrientationSpec>,
    /// The warm start of the first point (file units); default `orientation.q`, else the robot's home.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<Vec<f64>>,
    /// How the path-wide Monte Carlo draws joint clearances and joint errors.
    #[serde(default)]
    pub clearances: Draw,
}

/// One point `[x, y, z]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(transparent)]
pub struct PointSpec(#[serde(deserialize_with = "exact_array::<_, 3>")] pub [f64; 3]);

/// The largest number of points a path may have.
pub const MAX_PATH_POINTS: usize = 100_000;

fn t_values(r: &RangeSpec) -> Result<Vec<f64>> {
    let from = r.from.value("path.curve.t.from")?;
    let to = r.to.value("path.curve.t.to")?;
    match (&r.step, r.count) {
        (Some(step), None) => {
            let h = step.value("path.curve.t.step")?;
            if h <= 0.0 || (to - from) / h > MAX_PATH_POINTS as f64 {
                return Err(invalid(
                    "path.curve.t.step",
                    format!("step {h} must be > 0 and give at most {MAX_PATH_POINTS} points from {from} to {to}"),
                ));
            }
            if to < from {
                return Err(invalid("path.curve.t", format!("`to` ({to}) is below `from` ({from})")));
            }
            let n = ((to - from) / h + 1e-9).floor() as usize + 1;
            Ok((0..n).map(|k| from + k as f64 * h).collect())
        }
        (None, Some(n)) => {
            if n == 0 || n > MAX_PATH_POINTS {
                return Err(invalid(
                    "path.curve.t.count",
                    format!("count {n} must be between 1 and {MAX_PATH_POINTS}"),
                ));
            }
            if n == 1 {
                return Ok(vec![from]);
            }
            Ok((0..n).map(|k| from + (to - from) * k as f64 / (n - 1) as f64).collect())
        }
        _ => Err(invalid("path.curve.t", "give exactly one of `step` or `count`")),
    }
}

/// Validates a `[path]` section for `chain` (file units in, internal out); `home` is the default
/// warm start.
pub fn validate_path(spec: &PathSpec, chain: &Chain, home: &[f64]) -> Result<Path> {
    let (points, t) = match (&spec.points, &spec.curve) {
        (Some(p), None) => {
            if p.is_empty() {
                return Err(invalid("path.points", "the path has no points"));
            }
            if p.len() > MAX_PATH_POINTS {
                return Err(invalid(
                    "path.points",
                    format!(
                        "the path has {} points, more than the {MAX_PATH_POINTS} a path may have: give fewer points \
                         (or split the path into several studies)",
                        p.len()
                    ),
                ));
            }
            let mut out = Vec::with_capacity(p.len());
            for (i, PointSpec(v)) in p.iter().enumerate() {
                if v.iter().any(|c| !c.is_finite()) {
                    return Err(invalid(format!("path.points[{i}]"), format!("{v:?} has a non-finite coordinate")));
                }
                out.push(Vector3::from(*v));
            }
            (out, None)
        }
        (None, Some(c)) => {
            let ts = t_values(&c.t)?;
            let fx = Expr::parse(&c.x, "path.curve.x")?;
            let fy = Expr::parse(&c.y, "path.curve.y")?;
            let fz = Expr::parse(&c.z, "path.curve.z")?;
            let mut out = Vec::with_capacity(ts.len());
            for &t in &ts {
                let p = Vector3::new(fx.eval(t), fy.eval(t), fz.eval(t));
                if p.iter().any(|c| !c.is_finite()) {
                    return Err(invalid("path.curve", format!("the curve is not finite at t = {t}: {p:?}")));
                }
                out.push(p);
            }
            (out, Some(ts))
        }
        _ => return Err(invalid("path", "give exactly one of `points` or `curve`")),
    };
    let angle = chain.units.angle;
    let (orientation, orientation_q) = match &spec.orientation {
        None => (None, None),
        Some(OrientationSpec { q: Some(q), rpy: None }) => {
            let q = chain.q_from_file(q).map_err(|e| invalid("path.orientation.q", e.to_string()))?;
            (Some(chain.pose(&q).rotation), Some(q))
        }
        Some(OrientationSpec { q: None, rpy: Some(r) }) => {
            if r.iter().any(|v| !v.is_finite()) {
                return Err(invalid("path.orientation.rpy", "angles must be finite"));
            }
            let rot = crate::se3::rpy(angle.to_rad(r[0]), angle.to_rad(r[1]), angle.to_rad(r[2]));
            (Some(rot), None)
        }
        Some(_) => return Err(invalid("path.orientation", "give exactly one of `q` or `rpy`")),
    };
    let start = match &spec.start {
        Some(q) => chain.q_from_file(q).map_err(|e| invalid("path.start", e.to_string()))?,
        None => orientation_q.unwrap_or_else(|| home.to_vec()),
    };
    Ok(Path {
        name: spec.name.clone().unwrap_or_else(|| "path".into()),
        points,
        t,
        orientation,
        start,
        clearances: spec.clearances,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::Study;

    fn example(name: &str) -> Study {
        Study::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)).unwrap()
    }

    #[test]
    fn sofm_eq27_path_has_ten_points_from_a() {
        // Eq. 27: t = 0, 1.396, …, 12.564 ≤ 4π; point A = [350, 100, 645].
        let s = example("sofm-6dof-arbitrary.toml");
        let p = s.tool_path.unwrap();
        assert_eq!(p.points.len(), 10);
        assert_eq!(p.points[0], Vector3::new(350.0, 100.0, 645.0));
        let t9 = 9.0f64 * 1.396;
        assert_eq!(p.points[9], Vector3::new(100.0 * t9.sin() + 350.0, 100.0 * t9.cos(), 10.0 * t9 + 645.0));
        assert!(p.orientation.is_some());
        assert_eq!(p.start, s.scenario.robot().home);
    }

    #[test]
    fn bad_ranges_are_refused() {
        let chain = example("fuzzy-3r.toml").scenario.chain().clone();
        let mk = |t: &str| -> String {
            let spec: PathSpec =
                toml::from_str(&format!("curve = {{ x = \"t\", y = \"0\", z = \"0\", t = {t} }}")).unwrap();
            validate_path(&spec, &chain, &[0.0; 3]).unwrap_err().to_string()
        };
        assert!(mk("{ from = 0, to = 1, step = 0 }").contains("must be > 0"));
        assert!(mk("{ from = 1, to = 0, step = 0.1 }").contains("below"));
        assert!(mk("{ from = 0, to = 1 }").contains("exactly one"));
        assert!(mk("{ from = 0, to = \"t\", step = 1 }").contains("finite"));
        let spec: PathSpec = toml::from_str("points = []").unwrap();
        assert!(validate_path(&spec, &chain, &[0.0; 3]).unwrap_err().to_string().contains("no points"));
        // The cap applied only to curves: an explicit path of 1,000,000 points was taken (and
        // ran for hours without a word). Refused naming the count and the limit.
        let spec = PathSpec {
            points: Some(vec![PointSpec([0.2, 0.0, 0.0]); 1_000_000]),
            ..toml::from_str("points = [[0, 0, 0]]").unwrap()
        };
        let e = validate_path(&spec, &chain, &[0.0; 3]).unwrap_err().to_string();
        assert!(e.contains("`path.points`") && e.contains("1000000 points") && e.contains("100000"), "{e}");
    }
}
