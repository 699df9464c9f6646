//! What a user builds: a robot (serial, or the limb of an identical-limb parallel manipulator),
//! its uncertain inputs and the failure limit. Every analysis — a pose, a path, a workspace map —
//! takes a [`Scenario`]; the study file is one way to make one.

use std::sync::OnceLock;

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::mechanism::Chain;
use crate::propagation::inputs::{InputParameter, Inputs};
use crate::propagation::parallel::Parallel;
use crate::reliability::event::Limit;
use crate::reliability::event::{SampleFuzzyAs, fit_marginals};
use crate::uncertainty::distribution::Distribution;

/// A robot: its chain and reference ("home") configuration, internal units.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The kinematic chain.
    pub chain: Chain,
    /// The reference configuration (internal units): the branch rule of inverse kinematics
    /// picks the solution closest to it.
    pub home: Vec<f64>,
}

impl Robot {
    /// A robot with home configuration `home` (internal units, every joint's value), or zero
    /// moved into the joint limits where zero is outside them (for a joint others mimic, into
    /// the range that keeps them within theirs too; the mimics then at their derived values).
    ///
    /// # Errors
    /// A home with the wrong number of values, or outside the joint limits.
    pub fn new(chain: Chain, home: Option<Vec<f64>>) -> Result<Self> {
        let home = if let Some(q) = home {
            chain.check_q(&q)?;
            chain.check_limits(&q)?;
            q
        } else {
            let qi: Vec<f64> = chain
                .independent_joints()
                .into_iter()
                .map(|j| chain.independent_limits(j).map_or(0.0, |(lo, hi)| 0.0f64.clamp(lo, hi)))
                .collect();
            chain.expand(&qi)
        };
        Ok(Self { chain, home })
    }
}

/// Where an analysis is evaluated: an end-effector (platform) position, or joint values.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// An end-effector position in the length unit (a platform position for a parallel
    /// manipulator).
    Position(Vector3<f64>),
    /// A configuration, internal units (serial robots).
    Configuration(Vec<f64>),
    /// A platform pose of a closed chain that commands orientation coordinates (see
    /// [`crate::mechanism::closed`]): the platform origin in the length unit and its roll, pitch, yaw in
    /// radians (URDF order, `R = Rz(yaw) Ry(pitch) Rx(roll)`); the coordinates the mechanism does
    /// not command are whatever it makes them.
    Pose {
        /// The platform origin.
        position: Vector3<f64>,
        /// Roll, pitch, yaw (radians).
        rpy: [f64; 3],
    },
}

impl Target {
    /// A position, held at platform orientation `rpy` (roll, pitch, yaw, radians) where given.
    #[must_use]
    pub fn at(position: Vector3<f64>, rpy: Option<[f64; 3]>) -> Self {
        match rpy {
            None => Self::Position(position),
            Some(rpy) => Self::Pose { position, rpy },
        }
    }

    /// The platform target of a closed chain: the position, with the orientation of a
    /// [`Target::Pose`] (`None` for joint values).
    #[must_use]
    pub fn platform(&self) -> Option<crate::mechanism::closed::PlatformTarget> {
        match self {
            Self::Position(p) => Some(crate::mechanism::closed::PlatformTarget { position: *p, rpy: None }),
            Self::Pose { position, rpy } => {
                Some(crate::mechanism::closed::PlatformTarget { position: *position, rpy: Some(*rpy) })
            }
            Self::Configuration(_) => None,
        }
    }
}

/// The mechanism of a scenario.
#[derive(Debug, Clone)]
pub enum Mechanism {
    /// A serial robot with its uncertain inputs.
    Serial {
        /// The robot.
        robot: Robot,
        /// Its uncertain inputs.
        inputs: Inputs,
    },
    /// A closed-chain mechanism analysed by its loop closure, with its uncertain inputs (on the
    /// mechanism's joints and its limbs' origins).
    Closed {
        /// The mechanism's joints as a robot (names, kinds, limits, units; no geometry: the limbs
        /// hold it), with the mechanism's home configuration.
        table: Robot,
        /// The mechanism.
        mechanism: Box<crate::mechanism::closed::ClosedChain>,
        /// Its uncertain inputs.
        inputs: Inputs,
    },
    /// An identical-limb parallel manipulator (it holds its own inputs); `limb` is the limb
    /// robot.
    Parallel {
        /// The limb as a robot (for its joint units and limits).
        limb: Robot,
        /// The manipulator.
        parallel: Box<Parallel>,
    },
}

/// A robot, its uncertain inputs and the failure limit: what every analysis takes.
///
/// The marginal distributions of the inputs are fitted once per scenario (a four-moment fit
/// costs up to milliseconds) and shared by every pose, path point and map node.
#[derive(Debug)]
pub struct Scenario {
    mechanism: Mechanism,
    limit: Option<Limit>,
    marginals: [OnceLock<Vec<Distribution>>; 2],
}

impl Clone for Scenario {
    fn clone(&self) -> Self {
        Self { mechanism: self.mechanism.clone(), limit: self.limit, marginals: Default::default() }
    }
}

impl Scenario {
    /// A serial robot with its inputs.
    ///
    /// # Errors
    /// Inputs that refer to joints or link parameters the robot does not have.
    pub fn serial(robot: Robot, inputs: Inputs) -> Result<Self> {
        inputs.check_for(&robot.chain)?;
        Ok(Self::new(Mechanism::Serial { robot, inputs }))
    }

    /// An identical-limb parallel manipulator; `limb` is its limb as a robot (its home
    /// configuration for the limb's inverse kinematics and `fk`).
    ///
    /// # Errors
    /// A `limb` whose chain is not the manipulator's limb chain.
    pub fn parallel(limb: Robot, parallel: Parallel) -> Result<Self> {
        if &limb.chain != parallel.limb() {
            return Err(crate::error::input(
                "limb",
                format!("the robot `{}` is not the parallel manipulator's limb chain", limb.chain.name),
            ));
        }
        Ok(Self::new(Mechanism::Parallel { limb, parallel: Box::new(parallel) }))
    }

    /// A closed-chain mechanism with its inputs (joints by the mechanism's joint table,
    /// [`crate::mechanism::closed::ClosedChain::joint_table`]).
    ///
    /// # Errors
    /// Inputs that act on joints or origins the mechanism does not have, or joint errors on
    /// passive joints.
    pub fn closed(mechanism: crate::mechanism::closed::ClosedChain, inputs: Inputs) -> Result<Self> {
        let table = mechanism.joint_table();
        inputs.check_for(&table)?;
        crate::propagation::closure::check_inputs(&mechanism, &inputs)?;
        let home = mechanism.home.clone();
        Ok(Self::new(Mechanism::Closed { table: Robot { chain: table, home }, mechanism: Box::new(mechanism), inputs }))
    }

    /// The closed-chain mechanism, if the scenario is one.
    pub fn closed_chain(&self) -> Option<&crate::mechanism::closed::ClosedChain> {
        match &self.mechanism {
            Mechanism::Closed { mechanism, .. } => Some(mechanism),
            _ => None,
        }
    }

    fn new(mechanism: Mechanism) -> Self {
        Self { mechanism, limit: None, marginals: Default::default() }
    }

    /// The same scenario with the failure limit `limit`.
    #[must_use]
    pub fn with_limit(mut self, limit: Limit) -> Self {
        self.limit = Some(limit);
        self
    }

    /// The mechanism.
    pub fn mechanism(&self) -> &Mechanism {
        &self.mechanism
    }

    /// The serial robot, or the limb of a parallel manipulator.
    pub fn robot(&self) -> &Robot {
        match &self.mechanism {
            Mechanism::Serial { robot, .. } => robot,
            Mechanism::Closed { table, .. } => table,
            Mechanism::Parallel { limb, .. } => limb,
        }
    }

    /// The chain of [`Scenario::robot`].
    pub fn chain(&self) -> &Chain {
        &self.robot().chain
    }

    /// The inputs of a serial robot (empty for a parallel manipulator, which holds its own).
    pub fn inputs(&self) -> &Inputs {
        static EMPTY: OnceLock<Inputs> = OnceLock::new();
        match &self.mechanism {
            Mechanism::Serial { inputs, .. } | Mechanism::Closed { inputs, .. } => inputs,
            Mechanism::Parallel { .. } => EMPTY.get_or_init(Inputs::default),
        }
    }

    /// The parallel manipulator, if the scenario is one.
    pub fn parallel_manipulator(&self) -> Option<&Parallel> {
        match &self.mechanism {
            Mechanism::Parallel { parallel, .. } => Some(parallel.as_ref()),
            Mechanism::Serial { .. } | Mechanism::Closed { .. } => None,
        }
    }

    /// The uncertain parameters, in `x` order.
    pub fn parameters(&self) -> &[InputParameter] {
        match &self.mechanism {
            Mechanism::Serial { inputs, .. } | Mechanism::Closed { inputs, .. } => &inputs.parameters,
            Mechanism::Parallel { parallel, .. } => &parallel.parameters,
        }
    }

    /// The failure limit, if set.
    pub fn limit(&self) -> Option<Limit> {
        self.limit
    }

    /// The marginal distributions of the parameters for probabilistic methods (fuzzy inputs
    /// sampled as `fuzzy_as`), fitted on first use and kept.
    ///
    /// # Errors
    /// A crisp value (it has no distribution) or a four-moment fit that fails.
    pub fn marginals(&self, fuzzy_as: SampleFuzzyAs) -> Result<&[Distribution]> {
        let cell = &self.marginals[match fuzzy_as {
            SampleFuzzyAs::Triangular => 0,
            SampleFuzzyAs::Uniform => 1,
        }];
        if let Some(m) = cell.get() {
            return Ok(m);
        }
        let marginals = fit_marginals(self.parameters(), fuzzy_as)?;
        Ok(cell.get_or_init(|| marginals))
    }

    /// The limit with `e_max` overridden (internal units) when given.
    ///
    /// # Errors
    /// No limit at all, or an override that is not a positive number.
    pub fn limit_or(&self, e_max: Option<f64>) -> Result<Limit> {
        let response = self.limit.map_or(crate::propagation::ErrorKind::Translation, |l| l.error);
        match (e_max, self.limit) {
            (Some(e), _) => Limit::new(response, e).map_err(|e| e.at_field("e_max", "")),
            (None, Some(l)) => Ok(l),
            (None, None) => Err(Error::Invalid {
                field: "limit".into(),
                message: "the study has no [limit]: add `[limit] e_max = …` or pass --e-max".into(),
            }),
        }
    }
}
