//! Manipulator models: serial chains from DH tables or URDF, their kinematics, and inverse
//! kinematics.

pub mod chain;
pub mod closed;
pub mod dh;
pub mod ik;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use chain::{Chain, Dexterity, Frames, JacobianKind, Joint, JointKind, LinkParameter, Site};
pub use dh::{DhBuilder, DhConvention, DhJoint, DhRow, chain_from_dh};
pub use ik::{IkOptions, IkSolution, IkTarget};
