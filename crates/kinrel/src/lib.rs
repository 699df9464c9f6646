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
//!
//! # A robot in code
//! The SOFM paper's 6-DOF arm with its normal link tolerances and joint errors, at point A of
//! its path: Monte Carlo and FORM. The same seed gives the same bits as the study
//! `examples/sofm-6dof-normal.toml` (`kinrel analyze … --method mcs,form`).
//! ```
//! use kinrel::prelude::*;
//!
//! let mut arm = DhBuilder::new(DhConvention::Standard, Units::MM_DEG); // Table 1: mm, degrees
//! for (a, d, alpha) in [(40., 330., -90.), (315., 0., 0.), (70., 0., -90.), (0., 310., 90.), (0., 0., -90.), (0., 70., 0.)] {
//!     arm = arm.revolute(DhRow { a, d, alpha, theta: 0.0 });
//! }
//! let chain = arm.build()?;
//! let mut inputs = Inputs::builder(&chain).joint_error_all(Uncertain::normal(0.0, 0.5f64.to_radians())?)?;
//! for (name, std) in [("a1", 0.04), ("a2", 0.32), ("a3", 0.07), ("d1", 0.33), ("d4", 0.31), ("d6", 0.07)] {
//!     inputs = inputs.link_error(name, Uncertain::normal(0.0, std)?)?; // Table 2, mm
//! }
//! let inputs = inputs.build();
//! let limit = Limit::translation(2.8)?; // mm
//! let scenario = Scenario::serial(Robot::new(chain, None)?, inputs)?.with_limit(limit);
//!
//! let q = [15.94f64, -87.43, -2.62, 0.0, 90.06, 61.68].map(f64::to_radians).to_vec(); // point A
//! let pose = resolve(&scenario, &Target::Configuration(q))?;
//! let model = model_at(&scenario, &pose, ModelKind::Exact)?;
//! let event = Event::new(&model, scenario.parameters(), limit, SampleFuzzyAs::Triangular)?;
//! let ctx = RunContext::new();
//! let mcs = Mcs { options: McsOptions { samples: 100_000, seed: 1, ..McsOptions::default() } }.run(&event, &ctx)?;
//! let form = Form::default().run(&event, &ctx)?;
//! assert_eq!(mcs.pf, 0.83968); // the study's number, bit for bit
//! assert!((form.pf - 0.2678).abs() < 1e-4 && form.design_points.len() == 2);
//! # Ok::<(), kinrel::Error>(())
//! ```
//! FORM's Pf is a third of Monte Carlo's here: `‖δp‖ > e_max` at a zero-error mean is a curved,
//! two-sided failure set (docs/theory.md). Studies, paths and maps: [`study::Study`],
//! [`analysis::reliability::analyze_path`], [`analysis::workspace::metrics_at`]; the programs in
//! `crates/kinrel/examples/` show each.

pub mod analysis;
pub mod error;
mod jet;
pub mod mechanism;
pub mod optimize;
mod par;
pub mod propagation;
pub mod random;
pub mod reliability;
pub mod se3;
mod simd;
pub mod special;
#[cfg(feature = "study")]
pub mod study;
pub mod uncertainty;
pub mod units;

pub use error::{Error, Result};

/// The types and functions most programs need, in one `use kinrel::prelude::*`.
pub mod prelude {
    pub use crate::analysis::reliability::{Method, Settings, analyze, analyze_path, model_at, resolve};
    pub use crate::analysis::scenario::{Robot, Scenario, Target};
    pub use crate::analysis::workspace::{Grid, Metric, Plane, Shard, metrics_at};
    pub use crate::error::{Error, Result};
    pub use crate::mechanism::{Chain, DhBuilder, DhConvention, DhRow, JointKind};
    pub use crate::propagation::inputs::{Clearance, Inputs};
    pub use crate::propagation::{ErrorKind, ModelKind, PointModel, PoseErrorModel};
    pub use crate::reliability::context::RunContext;
    pub use crate::reliability::event::{Event, Limit, SampleFuzzyAs};
    pub use crate::reliability::form::FormOptions;
    pub use crate::reliability::mcs::McsOptions;
    pub use crate::reliability::methods::{Form, Fosm, FosmScalar, Mcs, ReliabilityMethod, Sofm};
    pub use crate::uncertainty::Uncertain;
    pub use crate::units::{AngleUnit, LengthUnit, Units};
}
