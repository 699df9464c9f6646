//! Configurations along a tool path: inverse kinematics at every point on a continuous branch
//! (the first point warm-starts from the path's start configuration, each next one from the
//! previous point's solution).

use crate::error::{Error, Result};
use crate::mechanism::Chain;
use crate::mechanism::ik::{IkTarget, solve_nearest};
use crate::study::path::Path;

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
