//! # kinrel — kinematic reliability of robotic manipulators
//!
//! How reliably does a manipulator reach where it is told, given joint clearances, actuator
//! errors and link tolerances? kinrel models serial chains (DH standard or modified, or URDF) and
//! identical-limb parallel manipulators, propagates small errors to the end effector by adjoint
//! maps or exact perturbed kinematics, and answers with probabilities of failure and failure
//! possibilities.
//!
//! References:
//! - F. A. Lara-Molina, D. Dumur, "A fuzzy approach for the kinematic reliability assessment of
//!   robotic manipulators", Robotica (2021) — "the fuzzy paper".
//! - The SOFM moment-matching paper on a 6-DOF arm with link tolerances and joint clearances of
//!   arbitrary distribution — "the SOFM paper".
//!
//! Conventions: twists are `[δr; δt]`, rotation first; lengths are in the study's length unit,
//! angles are radians inside the library and in the study's angle unit in files and results.

pub mod analysis;
pub mod error;
pub mod mechanism;
pub mod optimize;
mod par;
pub mod propagation;
pub mod random;
pub mod reliability;
pub mod se3;
pub mod special;
#[cfg(feature = "study")]
pub mod study;
pub mod uncertainty;
pub mod units;

pub use error::{Error, Result};
