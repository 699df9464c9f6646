//! Configurations along a tool path: inverse kinematics at every point on a continuous branch
//! (the first point warm-starts from the path's start configuration, each next one from the
//! previous point's solution).

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::mechanism::Chain;
use crate::mechanism::ik::{IkTarget, Orientation, solve_nearest};

/// How a path-wide Monte Carlo draws the joint clearances and joint errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Draw {
    /// Independently at each point (clearance varies as the joint moves); link errors are drawn
    /// once per path (they are manufactured once).
    #[default]
    PerPoint,
    /// Once per path, like the link errors.
    Once,
}

/// A validated path (internal units).
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// A name for results.
    pub name: String,
    /// The points.
    pub points: Vec<Vector3<f64>>,
    /// The curve parameter of each point (`None` for explicit points).
    pub t: Option<Vec<f64>>,
    /// The orientation to hold.
    pub orientation: Option<Orientation>,
    /// The warm start of the first point.
    pub start: Vec<f64>,
    /// How the path-wide Monte Carlo draws joint clearances and joint errors.
    pub clearances: Draw,
}

/// The configuration of every point of `path`, internal units.
///
/// # Errors
/// [`Error::Unreachable`] naming the first point (1-based, with its coordinates) that inverse
/// kinematics cannot reach within the joint limits.
pub fn path_configurations(chain: &Chain, path: &Path) -> Result<Vec<Vec<f64>>> {
    let mut from = path.start.clone();
    let mut out = Vec::with_capacity(path.points.len());
    for (i, p) in path.points.iter().enumerate() {
        let mut target = IkTarget::position(*p);
        if let Some(o) = path.orientation {
            target = target.with_orientation(o);
        }
        let sol = solve_nearest(chain, &target, &from).map_err(|e| match e {
            Error::Unreachable { message, .. } => Error::Unreachable {
                target: format!("path point {} of {} at [{}, {}, {}]", i + 1, path.points.len(), p.x, p.y, p.z),
                message: format!(
                    "{message}{}",
                    if path.orientation.is_some() { " (with the path's orientation held)" } else { "" }
                ),
            },
            other => other,
        })?;
        from.clone_from(&sol.q);
        out.push(sol.q);
    }
    Ok(out)
}
