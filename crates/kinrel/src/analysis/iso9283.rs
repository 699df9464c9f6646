//! ISO 9283 from simulation: pose accuracy and pose repeatability of a robot as built, and their
//! distribution over a population of built robots.
//!
//! ISO 9283:1998 ("Manipulating industrial robots — Performance criteria and related test
//! methods") measures, at each test pose, the attained poses `P_j` of `n` cycles against the
//! command pose `P_c`:
//! - **pose accuracy** (§7.2): the barycentre `x̄ = Σ x_j / n` (and ȳ, z̄) against `x_c`:
//!   `AP_x = x̄ − x_c`, `AP_y`, `AP_z`, `AP_P = √(AP_x² + AP_y² + AP_z²)`; in orientation
//!   `AP_a = ā − a_c`, `AP_b = b̄ − b_c`, `AP_c = c̄ − c_c`;
//! - **pose repeatability** (§7.3): `l_j = ‖P_j − (x̄, ȳ, z̄)‖`, `l̄ = Σ l_j / n`,
//!   `S_l = √(Σ (l_j − l̄)² / (n − 1))`, `RP_l = l̄ + 3 S_l`; in orientation `RP_a = ±3 S_a`,
//!   `S_a = √(Σ (a_j − ā)² / (n − 1))`, and the same for b and c.
//!
//! [`characteristics`] is these formulas on a cloud of poses. The orientation angles `a, b, c`
//! are the components, about the base x, y and z axes, of the rotation vector
//! `log(R_j R_cᵀ)` of each attained orientation against the command ([`pose_difference`]); the
//! command's own angles are then 0 and `AP_a = ā`. The standard's angles are roll–pitch–yaw
//! angles about the base axes; for the small rotations of a pose error they are the rotation
//! vector's components to second order (the roll–pitch–yaw angles of `exp(δr)` are
//! `δr + O(‖δr‖²)`). A plain difference of the roll–pitch–yaw angles of `R_j` and `R_c` is not
//! used: it is not a rotation about the base axes unless `R_c = I` (it is `E(rpy)⁻¹ δr`, with
//! the Euler-rate matrix E), and it wraps at ±π and is singular at a pitch of ±90°.
//!
//! [`simulate`] builds the clouds from the scenario's inputs with the exact model
//! ([`ExactModel::perturbed_pose`]; a closed chain's platform pose from its exact loop closure,
//! docs/theory.md "Closed chains"): robot k of a population draws its link deviations once
//! ("as built") and its joint clearances and joint errors anew at every pose of every cycle
//! ("repeated motions"); a cycle visits the poses in order, as the standard's test cycle does.
//! Robot 1 is "the robot as built"; over the N robots each pose reports the mean and the 95 %
//! quantile of `AP_P` and `RP_l`. Robot k draws from its own random stream
//! ([`chunk_rng`]`(seed, k)`), so the result is fixed by the seed whatever the number of threads.
//!
//! [`TestCube`] places the standard's five poses P1–P5 in a cube (§6): P1 at its centre, P2–P5
//! on one of its diagonal planes at 10 % of the diagonal from the corners. The convention is
//! written out at [`TestCube`].

use nalgebra::{UnitQuaternion, Vector3};

use super::pose::configuration_for;
use super::reliability::resolve;
use super::scenario::{Scenario, Target};
use crate::error::{Error, Result, input};
use crate::mechanism::Chain;
use crate::mechanism::ik::{IkOptions, IkTarget, Orientation, solve, solve_nearest};
use crate::par::prelude::*;
use crate::propagation::exact::ExactModel;
use crate::propagation::inputs::Role;
use crate::reliability::context::RunContext;
use crate::reliability::event::SampleFuzzyAs;
use crate::reliability::mcs::chunk_rng;
use crate::reliability::result::sample_quantile;
use crate::se3::{Iso3, Twist, pose_difference};
use crate::units::{Dimension, Units};

/// Default number of built robots of the population.
pub const DEFAULT_ROBOTS: usize = 100;

/// Default number of cycles: the 30 of ISO 9283's pose accuracy and repeatability tests.
pub const DEFAULT_CYCLES: usize = 30;

/// P2–P5 lie on the cube's diagonals at this fraction of the diagonal's length from the corners
/// (ISO 9283 §6: 10 %).
pub const CORNER_FRACTION: f64 = 0.1;

/// The population quantile reported beside the mean.
pub const POPULATION_QUANTILE: f64 = 0.95;

/// The ISO 9283 characteristics of one cloud of attained poses (internal units: the length
/// unit, radians), §7.2 and §7.3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Characteristics {
    /// Number of attained poses n.
    pub n: usize,
    /// The barycentre `(x̄, ȳ, z̄)` of the attained positions, base frame.
    pub barycentre: Vector3<f64>,
    /// `(AP_x, AP_y, AP_z) = (x̄ − x_c, ȳ − y_c, z̄ − z_c)`.
    pub ap: Vector3<f64>,
    /// `AP_P = √(AP_x² + AP_y² + AP_z²)`.
    pub ap_p: f64,
    /// `(AP_a, AP_b, AP_c) = (ā − a_c, b̄ − b_c, c̄ − c_c)`, radians.
    pub ap_abc: Vector3<f64>,
    /// `l̄`, the mean distance of the attained positions from their barycentre.
    pub l_mean: f64,
    /// `S_l = √(Σ (l_j − l̄)² / (n − 1))`.
    pub s_l: f64,
    /// `RP_l = l̄ + 3 S_l`.
    pub rp_l: f64,
    /// `(S_a, S_b, S_c)`, radians.
    pub s_abc: Vector3<f64>,
    /// `(RP_a, RP_b, RP_c) = 3 (S_a, S_b, S_c)` (the standard writes `±3 S`), radians.
    pub rp_abc: Vector3<f64>,
}

/// The ISO 9283 pose accuracy (§7.2) and pose repeatability (§7.3) of the attained poses
/// `attained` against the command pose `command` (see the module documentation for the
/// formulas and the orientation angles a, b, c).
///
/// Means are formed as `v_1 + Σ (v_j − v_1)/n`: a cloud of identical poses has its barycentre
/// exactly at them, so `RP = 0` exactly.
///
/// # Errors
/// Fewer than two poses (`S` divides by `n − 1`), or a pose that is not finite.
///
/// # Examples
/// Two attained positions 1 mm either side of a command at the origin: `AP_P = 0`, `l_j = 1`,
/// `S_l = 0`, `RP_l = 1`.
/// ```
/// use kinrel::analysis::iso9283::characteristics;
/// use kinrel::se3::Iso3;
/// let c = characteristics(&Iso3::identity(), &[Iso3::translation(1.0, 0.0, 0.0), Iso3::translation(-1.0, 0.0, 0.0)])?;
/// assert_eq!((c.ap_p, c.l_mean, c.s_l, c.rp_l), (0.0, 1.0, 0.0, 1.0));
/// # Ok::<(), kinrel::Error>(())
/// ```
pub fn characteristics(command: &Iso3, attained: &[Iso3]) -> Result<Characteristics> {
    let n = attained.len();
    if n < 2 {
        return Err(input(
            "cycles",
            format!(
                "ISO 9283's standard deviations S_l, S_a, S_b, S_c divide by n − 1: give at least 2 attained poses \
                 (found {n}; the standard uses {DEFAULT_CYCLES} cycles)"
            ),
        ));
    }
    let errors: Vec<Twist> = attained.iter().map(|p| pose_difference(p, command)).collect();
    if let Some(j) = errors.iter().position(|e| e.iter().any(|v| !v.is_finite())) {
        return Err(input(
            "attained pose",
            format!("pose {} of {n} is not finite: the inputs reach a singular or undefined pose", j + 1),
        ));
    }
    let nf = n as f64;
    // Means as v₁ + Σ (v_j − v₁)/n (exact for identical values).
    let mean = |f: &dyn Fn(&Twist) -> f64| {
        let v1 = f(&errors[0]);
        v1 + errors.iter().map(|e| f(e) - v1).sum::<f64>() / nf
    };
    let m: [f64; 6] = std::array::from_fn(|k| mean(&|e: &Twist| e[k]));
    let ap = Vector3::new(m[3], m[4], m[5]);
    let ap_abc = Vector3::new(m[0], m[1], m[2]);
    let l: Vec<f64> = errors.iter().map(|e| (Vector3::new(e[3], e[4], e[5]) - ap).norm()).collect();
    let l_mean = l.iter().sum::<f64>() / nf;
    let std = |dev: &mut dyn Iterator<Item = f64>| (dev.map(|d| d * d).sum::<f64>() / (nf - 1.0)).sqrt();
    let s_l = std(&mut l.iter().map(|v| v - l_mean));
    let s_abc = Vector3::from_fn(|k, _| std(&mut errors.iter().map(|e| e[k] - m[k])));
    Ok(Characteristics {
        n,
        barycentre: command.translation.vector + ap,
        ap,
        ap_p: ap.norm(),
        ap_abc,
        l_mean,
        s_l,
        rp_l: l_mean + 3.0 * s_l,
        s_abc,
        rp_abc: s_abc * 3.0,
    })
}

/// The mean and the 95 % quantile of a characteristic over a population.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Spread {
    /// The mean over the robots.
    pub mean: f64,
    /// The 95 % quantile: the order statistic `v_(⌈0.95 N⌉)` of the N robots' values (as
    /// [`sample_quantile`]).
    pub q95: f64,
}

impl Spread {
    /// The spread of `values` (finite, at least one).
    ///
    /// # Errors
    /// No value, or a value that is not finite.
    pub fn of(values: &[f64]) -> Result<Self> {
        let q95 = sample_quantile(values, 1.0 - POPULATION_QUANTILE)?.e;
        Ok(Self { mean: values.iter().sum::<f64>() / values.len() as f64, q95 })
    }

    fn to_file(self, units: Units, dimension: Dimension) -> Self {
        Self { mean: units.to_file(dimension, self.mean), q95: units.to_file(dimension, self.q95) }
    }
}

/// The ISO 9283 test cube (§6) and its five poses.
///
/// The cube has its centre at `centre`, edges of length `edge`, and its edges along the axes
/// `x_C, y_C, z_C` of the frame `orientation` (roll–pitch–yaw in files, URDF order; the
/// identity: edges along the base axes). Corners are `centre + edge/2 · (±x_C ± y_C ± z_C)`,
/// numbered here (ISO 9283's figure numbers the eight corners C1–C8; the characteristics do not
/// depend on the labels):
/// `C1 = (−,−,−)`, `C2 = (+,−,−)`, `C7 = (+,+,+)`, `C8 = (−,+,+)` in cube coordinates.
/// The measuring plane is the diagonal plane C1–C2–C7–C8 through the edge C1–C2 and the
/// opposite edge C7–C8 (the plane `y_C = z_C`; another of the four diagonal planes is chosen
/// by turning the cube). Its diagonals C1–C7 and C2–C8 are space diagonals of the cube, of
/// length `L = √3 · edge`. P1 is the centre; P2, P3, P4, P5 lie on the diagonals at
/// `0.1 L` ([`CORNER_FRACTION`]) from C1, C2, C7, C8, i.e. `P_k = centre + 0.8 (C_k − centre)`
/// (half the diagonal is `0.5 L`, and `0.5 L − 0.1 L = 0.8 · 0.5 L`). The cycle
/// P1 → P2 → … → P5 thus goes round the rectangle of the measuring plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TestCube {
    centre: Vector3<f64>,
    edge: f64,
    orientation: UnitQuaternion<f64>,
}

impl TestCube {
    /// A cube with centre `centre` (length unit), edge `edge` and the orientation of its edges.
    ///
    /// # Errors
    /// A centre that is not finite (`cube centre`) or an edge that is not a positive number
    /// (`cube edge`).
    pub fn new(centre: Vector3<f64>, edge: f64, orientation: UnitQuaternion<f64>) -> Result<Self> {
        if centre.iter().any(|v| !v.is_finite()) {
            return Err(input("cube centre", format!("{centre:?} has a non-finite coordinate")));
        }
        if !(edge > 0.0 && edge.is_finite()) {
            return Err(input("cube edge", format!("{edge} must be a positive length")));
        }
        Ok(Self { centre, edge, orientation })
    }

    /// The centre.
    pub fn centre(&self) -> Vector3<f64> {
        self.centre
    }

    /// The edge length.
    pub fn edge(&self) -> f64 {
        self.edge
    }

    /// The orientation of the cube's edges.
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        self.orientation
    }

    /// The corners C1, C2, C7, C8 of the measuring plane (see [`TestCube`]).
    pub fn plane_corners(&self) -> [Vector3<f64>; 4] {
        let h = 0.5 * self.edge;
        [[-1.0, -1.0, -1.0], [1.0, -1.0, -1.0], [1.0, 1.0, 1.0], [-1.0, 1.0, 1.0]]
            .map(|s| self.centre + self.orientation * (Vector3::from(s) * h))
    }

    /// The positions of P1–P5 (see [`TestCube`]).
    pub fn positions(&self) -> [Vector3<f64>; 5] {
        let c = self.plane_corners();
        let f = 1.0 - 2.0 * CORNER_FRACTION;
        let at = |k: usize| self.centre + (c[k] - self.centre) * f;
        [self.centre, at(0), at(1), at(2), at(3)]
    }
}

/// The command orientation at the cube's poses.
#[derive(Debug, Clone, PartialEq)]
pub enum ToolOrientation {
    /// The orientation reached at P1 by position-only inverse kinematics (the solution closest
    /// to the robot's home); P2–P5 hold it where the chain has six joints or more, and are
    /// position-only otherwise.
    ReachedAtP1,
    /// This orientation at every pose (base frame).
    Given(Orientation),
    /// The orientation of the tool at this configuration (internal units), also the warm start
    /// of P1's inverse kinematics.
    OfConfiguration(Vec<f64>),
}

/// A test pose: its name and the configuration the robot is commanded to (internal units).
#[derive(Debug, Clone, PartialEq)]
pub struct IsoPose {
    /// The name in results.
    pub name: String,
    /// The configuration; the command pose is the nominal forward kinematics there.
    pub q: Vec<f64>,
}

/// Where the test poses come from.
#[derive(Debug, Clone, PartialEq)]
pub enum PoseSet {
    /// Named targets (a study's `[[analysis]]` poses).
    Targets(Vec<(String, Target)>),
    /// The five poses of a test cube.
    Cube {
        /// The cube.
        cube: TestCube,
        /// The command orientation.
        tool: ToolOrientation,
    },
}

impl PoseSet {
    /// The configurations of the poses ([`target_poses`] or [`cube_poses`]).
    ///
    /// # Errors
    /// As those functions.
    pub fn resolve(&self, scenario: &Scenario) -> Result<Vec<IsoPose>> {
        match self {
            Self::Targets(t) => target_poses(scenario, t),
            Self::Cube { cube, tool } => cube_poses(scenario, cube, tool),
        }
    }

    /// The cube, if the poses are a cube's.
    pub fn cube(&self) -> Option<&TestCube> {
        match self {
            Self::Cube { cube, .. } => Some(cube),
            Self::Targets(_) => None,
        }
    }
}

/// The refusal of a parallel manipulator.
fn serial_only(scenario: &Scenario) -> Result<()> {
    if scenario.parallel_manipulator().is_some() {
        return Err(Error::NotApplicable {
            method: "iso9283".into(),
            message: "ISO 9283 needs the attained pose of the end effector, and the parallel model gives no perturbed \
                      platform pose: its error is the componentwise combination of the limbs' errors (fuzzy paper \
                      Eq. 11), not a rigid-body pose; simulate a serial robot"
                .into(),
        });
    }
    Ok(())
}

/// Names `target` in an unreachable pose's error.
fn unreachable_at(name: &str, e: Error) -> Error {
    match e {
        Error::Unreachable { target, message } => {
            Error::Unreachable { target: format!("pose `{name}`, {target}"), message }
        }
        other => other,
    }
}

/// The configurations of named targets: a position by inverse kinematics (the solution closest to
/// the robot's home, as [`resolve`]), a configuration as given.
///
/// # Errors
/// A parallel manipulator, no target, or a target out of reach or outside the joint limits.
pub fn target_poses(scenario: &Scenario, targets: &[(String, Target)]) -> Result<Vec<IsoPose>> {
    serial_only(scenario)?;
    if targets.is_empty() {
        return Err(input("poses", "there is no pose to test: give [[analysis]] poses or a test cube"));
    }
    targets
        .iter()
        .map(|(name, t)| {
            let pose = resolve(scenario, t).map_err(|e| unreachable_at(name, e))?;
            let q = pose.q.ok_or_else(|| input("poses", "a serial pose has a configuration"))?;
            Ok(IsoPose { name: name.clone(), q })
        })
        .collect()
}

/// The configurations of the cube's poses P1–P5 (see [`TestCube`]): P1 by inverse kinematics
/// from the robot's home (position-only with [`ToolOrientation::ReachedAtP1`], else full-pose,
/// the solution closest to the home or to the given configuration), P2–P5 from P1's
/// configuration (the solution a run from it reaches, else the nearest of a multi-start search),
/// with the command orientation.
///
/// # Errors
/// A parallel manipulator, a configuration of the wrong length, or a pose out of reach with the
/// command orientation.
pub fn cube_poses(scenario: &Scenario, cube: &TestCube, tool: &ToolOrientation) -> Result<Vec<IsoPose>> {
    serial_only(scenario)?;
    if let Some(mech) = scenario.closed_chain() {
        return closed_cube_poses(mech, cube, tool);
    }
    let robot = scenario.robot();
    let chain: &Chain = &robot.chain;
    let positions = cube.positions();
    let name = |k: usize| format!("P{}", k + 1);
    let full = |p: &Vector3<f64>, o: Orientation, from: &[f64]| -> Result<Vec<f64>> {
        let opts = IkOptions { from: Some(from.to_vec()), ..IkOptions::default() };
        let mut sols = solve(chain, &IkTarget::position(*p).with_orientation(o), &opts)?;
        Ok(sols.swap_remove(0).q)
    };
    let (q1, orientation) = match tool {
        ToolOrientation::ReachedAtP1 => {
            let (q, _) = configuration_for(chain, &robot.home, &positions[0]).map_err(|e| unreachable_at("P1", e))?;
            let o = chain.pose(&q).rotation;
            (q, o)
        }
        ToolOrientation::Given(o) => (full(&positions[0], *o, &robot.home).map_err(|e| unreachable_at("P1", e))?, *o),
        ToolOrientation::OfConfiguration(q0) => {
            chain.check_q(q0)?;
            let o = chain.pose(q0).rotation;
            (full(&positions[0], o, q0).map_err(|e| unreachable_at("P1", e))?, o)
        }
    };
    let hold = !matches!(tool, ToolOrientation::ReachedAtP1) || chain.dof() >= 6;
    let mut out = vec![IsoPose { name: name(0), q: q1.clone() }];
    for (k, p) in positions.iter().enumerate().skip(1) {
        let mut target = IkTarget::position(*p);
        if hold {
            target = target.with_orientation(orientation);
        }
        let sol = solve_nearest(chain, &target, &q1).map_err(|e| unreachable_at(&name(k), e))?;
        out.push(IsoPose { name: name(k), q: sol.q });
    }
    Ok(out)
}

/// The cube's poses of a closed chain: every pose by the closed chain's inverse kinematics, P1
/// continued from home and P2–P5 from P1 (one assembly branch), the platform held at the command
/// orientation where the mechanism commands platform angles (the home orientation for
/// [`ToolOrientation::ReachedAtP1`]), else at whatever orientation it makes.
fn closed_cube_poses(
    mech: &crate::mechanism::closed::ClosedChain,
    cube: &TestCube,
    tool: &ToolOrientation,
) -> Result<Vec<IsoPose>> {
    use crate::mechanism::closed::PlatformTarget;
    let rotation = match tool {
        ToolOrientation::ReachedAtP1 => None,
        ToolOrientation::Given(o) => Some(*o),
        ToolOrientation::OfConfiguration(theta) => {
            if theta.len() != mech.joints.len() {
                return Err(Error::JointCount { expected: mech.joints.len(), found: theta.len() });
            }
            Some(mech.platform_pose(theta).rotation)
        }
    };
    let rpy = rotation.as_ref().map(crate::se3::rpy_angles);
    if rpy.is_some() && !mech.commands_orientation() {
        return Err(input(
            "cube tool_orientation",
            "the mechanism commands no platform angle: its orientation is what the mechanism makes it; leave \
             `tool_orientation` out",
        ));
    }
    let mut out: Vec<IsoPose> = Vec::with_capacity(5);
    for (k, p) in cube.positions().iter().enumerate() {
        let from = out.first().map(|p1| p1.q.as_slice());
        let q = mech
            .inverse(&PlatformTarget { position: *p, rpy }, from)
            .map_err(|e| unreachable_at(&format!("P{}", k + 1), e))?;
        out.push(IsoPose { name: format!("P{}", k + 1), q });
    }
    Ok(out)
}

/// Settings of [`simulate`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct IsoOptions {
    /// Number of built robots N (≥ 1); robot 1 is "the robot as built".
    pub robots: usize,
    /// Number of cycles n per robot (≥ 2).
    pub cycles: usize,
    /// Seed of the random streams (robot k uses stream k).
    pub seed: u64,
    /// How fuzzy inputs are sampled (as Monte Carlo does).
    pub sample_fuzzy_as: SampleFuzzyAs,
}

impl Default for IsoOptions {
    fn default() -> Self {
        Self { robots: DEFAULT_ROBOTS, cycles: DEFAULT_CYCLES, seed: 1, sample_fuzzy_as: SampleFuzzyAs::default() }
    }
}

impl IsoOptions {
    /// Checked options.
    ///
    /// # Errors
    /// No robot (`robots`), or fewer than two cycles (`cycles`: the standard deviations divide
    /// by n − 1).
    pub fn new(robots: usize, cycles: usize, seed: u64, sample_fuzzy_as: SampleFuzzyAs) -> Result<Self> {
        let o = Self { robots, cycles, seed, sample_fuzzy_as };
        o.check()?;
        Ok(o)
    }

    /// Checks the counts (see [`IsoOptions::new`]).
    ///
    /// # Errors
    /// As [`IsoOptions::new`].
    pub fn check(&self) -> Result<()> {
        if self.robots == 0 {
            return Err(input("robots", "the population needs at least 1 robot"));
        }
        if self.cycles < 2 {
            return Err(input(
                "cycles",
                format!(
                    "{} cycle(s): ISO 9283's standard deviations divide by n − 1, so give at least 2 (the standard \
                     uses {DEFAULT_CYCLES})",
                    self.cycles
                ),
            ));
        }
        Ok(())
    }
}

/// The characteristics at one test pose, for every robot of the population.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseResult {
    /// The pose's name.
    pub name: String,
    /// Its configuration (internal units).
    pub q: Vec<f64>,
    /// The command pose: the nominal forward kinematics at `q`.
    pub command: Iso3,
    /// The characteristics of each robot, robot 1 first.
    pub robots: Vec<Characteristics>,
}

impl PoseResult {
    /// The characteristics of robot 1, "the robot as built".
    pub fn as_built(&self) -> &Characteristics {
        &self.robots[0]
    }

    /// The spread of `AP_P` over the population.
    ///
    /// # Errors
    /// None in practice (the values are finite, one per robot).
    pub fn ap_p(&self) -> Result<Spread> {
        Spread::of(&self.robots.iter().map(|c| c.ap_p).collect::<Vec<_>>())
    }

    /// The spread of `RP_l` over the population.
    ///
    /// # Errors
    /// None in practice (the values are finite, one per robot).
    pub fn rp_l(&self) -> Result<Spread> {
        Spread::of(&self.robots.iter().map(|c| c.rp_l).collect::<Vec<_>>())
    }
}

/// The result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Iso9283Result {
    /// The options it ran with.
    pub options: IsoOptions,
    /// One result per test pose, in order.
    pub poses: Vec<PoseResult>,
    /// Robot 1's link deviations `(parameter index, value)`, internal units, in `x` order.
    pub as_built: Vec<(usize, f64)>,
}

/// The attained pose at one test pose: a serial chain's exact perturbed forward kinematics, or a
/// closed chain's platform pose from its exact loop closure (`R′ = exp(δr) R`, `p′ = p + δp` of
/// the closure's `δX = [log(R′Rᵀ); p′ − p]`).
enum IsoModel {
    /// A serial chain.
    Serial(ExactModel),
    /// A closed chain: its exact closure model and the nominal platform pose.
    Closed(Box<crate::propagation::PointModel>, Iso3),
}

impl IsoModel {
    fn new(scenario: &Scenario, q: &[f64]) -> Result<Self> {
        match scenario.closed_chain() {
            None => Ok(Self::Serial(ExactModel::new(scenario.chain(), scenario.inputs(), q)?)),
            Some(mech) => {
                let pose = super::reliability::Pose {
                    position: mech.platform_pose(q).translation.vector,
                    q: Some(q.to_vec()),
                    ik_residual: None,
                    limbs: None,
                };
                let model = super::reliability::model_at(scenario, &pose, crate::propagation::ModelKind::Exact)?;
                Ok(Self::Closed(Box::new(model), mech.platform_pose(q)))
            }
        }
    }

    fn nominal_pose(&self) -> &Iso3 {
        match self {
            Self::Serial(m) => m.nominal_pose(),
            Self::Closed(_, p) => p,
        }
    }

    /// The attained pose at inputs `x`; a closed chain that cannot assemble gives a non-finite
    /// pose (refused by [`characteristics`]).
    fn perturbed_pose(&self, x: &[f64]) -> Iso3 {
        match self {
            Self::Serial(m) => m.perturbed_pose(x),
            Self::Closed(m, p) => {
                let d = crate::propagation::PoseErrorModel::pose_error(m.as_ref(), x);
                let w = Vector3::new(d[0], d[1], d[2]);
                Iso3::from_parts(
                    (p.translation.vector + Vector3::new(d[3], d[4], d[5])).into(),
                    UnitQuaternion::from_scaled_axis(w) * p.rotation,
                )
            }
        }
    }
}

/// What one robot of the population gives: its link deviations and its characteristics at each
/// pose.
type RobotRun = (Vec<(usize, f64)>, Vec<Characteristics>);

/// ISO 9283 pose accuracy and repeatability from simulation at `poses` (see the module
/// documentation): `opts.robots` robots, each with its link deviations drawn once and its joint
/// clearances and joint errors drawn at every pose of each of `opts.cycles` cycles, attained
/// poses by the exact model. Uncertain inputs are sampled from [`Scenario::marginals`]
/// (fuzzy inputs as `opts.sample_fuzzy_as` says); crisp ones are constants, so a robot without
/// uncertain clearances and joint errors has `RP = 0` exactly. `ctx` hears the progress in
/// robots and may cancel between robots.
///
/// # Errors
/// A parallel manipulator (it has no perturbed platform pose), no pose, counts out of range, a
/// configuration the chain does not take, a marginal that cannot be fitted, a non-finite
/// attained pose, or a cancelled run.
pub fn simulate(scenario: &Scenario, poses: &[IsoPose], opts: &IsoOptions, ctx: &RunContext) -> Result<Iso9283Result> {
    serial_only(scenario)?;
    opts.check()?;
    if poses.is_empty() {
        return Err(input("poses", "there is no pose to test: give at least one"));
    }
    let (chain, params) = (scenario.chain(), scenario.parameters());
    let marginals = if params.is_empty() { &[][..] } else { scenario.marginals(opts.sample_fuzzy_as)? };
    let models = poses
        .iter()
        .map(|p| {
            chain.check_limits(&p.q)?;
            IsoModel::new(scenario, &p.q)
        })
        .collect::<Result<Vec<_>>>()?;
    let (built, per_cycle): (Vec<usize>, Vec<usize>) =
        (0..params.len()).partition(|&i| matches!(params[i].role, Role::LinkError { .. }));
    let done = std::sync::atomic::AtomicU64::new(0);
    let robot = |k: usize| -> Result<RobotRun> {
        ctx.check("ISO 9283 simulation")?;
        let mut rng = chunk_rng(opts.seed, k as u64);
        let mut x = vec![0.0; params.len()];
        for &i in &built {
            x[i] = marginals[i].sample(&mut rng);
        }
        let mut clouds: Vec<Vec<Iso3>> = vec![Vec::with_capacity(opts.cycles); models.len()];
        for _ in 0..opts.cycles {
            for (m, cloud) in models.iter().zip(clouds.iter_mut()) {
                for &i in &per_cycle {
                    x[i] = marginals[i].sample(&mut rng);
                }
                cloud.push(m.perturbed_pose(&x));
            }
        }
        let each =
            models.iter().zip(&clouds).map(|(m, c)| characteristics(m.nominal_pose(), c)).collect::<Result<_>>()?;
        let finished = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        ctx.progress(finished, opts.robots as u64);
        Ok((built.iter().map(|&i| (i, x[i])).collect(), each))
    };
    let runs: Vec<Result<RobotRun>> = (0..opts.robots).into_par_iter().map(robot).collect();
    let runs = runs.into_iter().collect::<Result<Vec<_>>>()?;
    let as_built = runs[0].0.clone();
    let poses = poses
        .iter()
        .zip(&models)
        .enumerate()
        .map(|(p, (pose, m))| PoseResult {
            name: pose.name.clone(),
            q: pose.q.clone(),
            command: *m.nominal_pose(),
            robots: runs.iter().map(|r| r.1[p]).collect(),
        })
        .collect();
    Ok(Iso9283Result { options: *opts, poses, as_built })
}

/// What to simulate: the options and the test poses (a study's `[iso9283]` section, or its
/// defaults).
#[derive(Debug, Clone, PartialEq)]
pub struct Iso9283Request {
    /// Counts, seed, sampling of fuzzy inputs.
    pub options: IsoOptions,
    /// The test poses.
    pub poses: PoseSet,
}

impl Iso9283Request {
    /// Resolves the poses ([`PoseSet::resolve`]) and runs [`simulate`].
    ///
    /// # Errors
    /// As [`PoseSet::resolve`] and [`simulate`].
    pub fn run(&self, scenario: &Scenario, ctx: &RunContext) -> Result<Iso9283Result> {
        let poses = self.poses.resolve(scenario)?;
        simulate(scenario, &poses, &self.options, ctx)
    }

    /// [`Iso9283Report`] of a result of this request (the cube echoed when there is one).
    ///
    /// # Errors
    /// As [`Iso9283Report::new`].
    pub fn report(&self, scenario: &Scenario, result: &Iso9283Result) -> Result<Iso9283Report> {
        Iso9283Report::new(scenario, result, self.poses.cube())
    }
}

/// A named value in file units.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct NamedValue {
    /// The input's name (as `kinrel error` prints it).
    pub name: String,
    /// Its value, file units.
    pub value: f64,
}

/// The population part of a pose's report (file units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PopulationReport {
    /// Number of robots N.
    pub robots: usize,
    /// Cycles per robot n.
    pub cycles: usize,
    /// `AP_P` over the robots.
    #[cfg_attr(feature = "serde", serde(rename = "AP_P"))]
    pub ap_p: Spread,
    /// `RP_l` over the robots.
    #[cfg_attr(feature = "serde", serde(rename = "RP_l"))]
    pub rp_l: Spread,
}

/// One test pose in file units: robot 1's characteristics and the population's spread.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PoseReport {
    /// The pose's name.
    pub name: String,
    /// The configuration, file units.
    pub q: Vec<f64>,
    /// The command position `(x_c, y_c, z_c)`, length unit.
    pub position_command: [f64; 3],
    /// The command orientation as roll, pitch, yaw (URDF order), angle unit.
    pub orientation_command: [f64; 3],
    /// Robot 1's barycentre `(x̄, ȳ, z̄)`, length unit.
    pub barycentre: [f64; 3],
    /// `AP_P`, length unit.
    #[cfg_attr(feature = "serde", serde(rename = "AP_P"))]
    pub ap_p: f64,
    /// `AP_x`.
    #[cfg_attr(feature = "serde", serde(rename = "AP_x"))]
    pub ap_x: f64,
    /// `AP_y`.
    #[cfg_attr(feature = "serde", serde(rename = "AP_y"))]
    pub ap_y: f64,
    /// `AP_z`.
    #[cfg_attr(feature = "serde", serde(rename = "AP_z"))]
    pub ap_z: f64,
    /// `AP_a`, angle unit.
    #[cfg_attr(feature = "serde", serde(rename = "AP_a"))]
    pub ap_a: f64,
    /// `AP_b`, angle unit.
    #[cfg_attr(feature = "serde", serde(rename = "AP_b"))]
    pub ap_b: f64,
    /// `AP_c`, angle unit.
    #[cfg_attr(feature = "serde", serde(rename = "AP_c"))]
    pub ap_c: f64,
    /// `l̄`, length unit.
    pub l_mean: f64,
    /// `S_l`, length unit.
    #[cfg_attr(feature = "serde", serde(rename = "S_l"))]
    pub s_l: f64,
    /// `RP_l = l̄ + 3 S_l`, length unit.
    #[cfg_attr(feature = "serde", serde(rename = "RP_l"))]
    pub rp_l: f64,
    /// `S_a`, angle unit.
    #[cfg_attr(feature = "serde", serde(rename = "S_a"))]
    pub s_a: f64,
    /// `S_b`, angle unit.
    #[cfg_attr(feature = "serde", serde(rename = "S_b"))]
    pub s_b: f64,
    /// `S_c`, angle unit.
    #[cfg_attr(feature = "serde", serde(rename = "S_c"))]
    pub s_c: f64,
    /// `RP_a = 3 S_a` (±), angle unit.
    #[cfg_attr(feature = "serde", serde(rename = "RP_a"))]
    pub rp_a: f64,
    /// `RP_b = 3 S_b` (±), angle unit.
    #[cfg_attr(feature = "serde", serde(rename = "RP_b"))]
    pub rp_b: f64,
    /// `RP_c = 3 S_c` (±), angle unit.
    #[cfg_attr(feature = "serde", serde(rename = "RP_c"))]
    pub rp_c: f64,
    /// The spread over the population.
    pub population: PopulationReport,
}

/// The test cube in file units.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CubeReport {
    /// Centre, length unit.
    pub centre: [f64; 3],
    /// Edge length, length unit.
    pub edge: f64,
    /// The orientation of the edges as roll, pitch, yaw, angle unit.
    pub orientation: [f64; 3],
    /// The corners C1, C2, C7, C8 of the measuring plane, length unit.
    pub plane_corners: [[f64; 3]; 4],
    /// The positions of P1–P5, length unit.
    pub positions: [[f64; 3]; 5],
}

impl CubeReport {
    /// The report of `cube` in `units`.
    pub fn new(cube: &TestCube, units: Units) -> Self {
        Self {
            centre: cube.centre.into(),
            edge: cube.edge,
            orientation: rpy_in(&cube.orientation, units),
            plane_corners: cube.plane_corners().map(Into::into),
            positions: cube.positions().map(Into::into),
        }
    }
}

/// Roll, pitch, yaw of `r` in the angle unit.
fn rpy_in(r: &UnitQuaternion<f64>, units: Units) -> [f64; 3] {
    let (roll, pitch, yaw) = r.euler_angles();
    // `+ 0.0` prints −0 (the pitch of the identity) as 0.
    [roll, pitch, yaw].map(|a| units.to_file(Dimension::Angle, a) + 0.0)
}

/// The report of [`simulate`] in file units, as the command line prints and writes it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Iso9283Report {
    /// Number of robots N.
    pub robots: usize,
    /// Cycles per robot n.
    pub cycles: usize,
    /// The seed.
    pub seed: u64,
    /// How fuzzy inputs were sampled.
    pub sample_fuzzy_as: SampleFuzzyAs,
    /// What a, b, c are: `rotation-vector` (the components about the base axes of
    /// `log(R_j R_cᵀ)`).
    pub orientation_angles: &'static str,
    /// Length unit.
    pub length_unit: &'static str,
    /// Angle unit.
    pub angle_unit: &'static str,
    /// The test cube, when the poses are a cube's.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub cube: Option<CubeReport>,
    /// Robot 1's link deviations, file units.
    pub as_built: Vec<NamedValue>,
    /// One entry per test pose.
    pub poses: Vec<PoseReport>,
}

impl Iso9283Report {
    /// The report of `r` for `scenario` (its units and input names); `cube` is echoed when
    /// given.
    ///
    /// # Errors
    /// None in practice (the population's values are finite).
    pub fn new(scenario: &Scenario, r: &Iso9283Result, cube: Option<&TestCube>) -> Result<Self> {
        let chain = scenario.chain();
        let units = chain.units;
        let (len, ang) = (|v: f64| units.to_file(Dimension::Length, v), |v: f64| units.to_file(Dimension::Angle, v));
        let params = scenario.parameters();
        let as_built = r
            .as_built
            .iter()
            .map(|&(i, v)| NamedValue { name: params[i].name.clone(), value: units.to_file(params[i].dimension, v) })
            .collect();
        let poses = r
            .poses
            .iter()
            .map(|p| {
                let c = p.as_built();
                let population = PopulationReport {
                    robots: r.options.robots,
                    cycles: r.options.cycles,
                    ap_p: p.ap_p()?.to_file(units, Dimension::Length),
                    rp_l: p.rp_l()?.to_file(units, Dimension::Length),
                };
                Ok(PoseReport {
                    name: p.name.clone(),
                    q: chain.q_to_file(&p.q),
                    position_command: p.command.translation.vector.map(len).into(),
                    orientation_command: rpy_in(&p.command.rotation, units),
                    barycentre: c.barycentre.map(len).into(),
                    ap_p: len(c.ap_p),
                    ap_x: len(c.ap.x),
                    ap_y: len(c.ap.y),
                    ap_z: len(c.ap.z),
                    ap_a: ang(c.ap_abc.x),
                    ap_b: ang(c.ap_abc.y),
                    ap_c: ang(c.ap_abc.z),
                    l_mean: len(c.l_mean),
                    s_l: len(c.s_l),
                    rp_l: len(c.rp_l),
                    s_a: ang(c.s_abc.x),
                    s_b: ang(c.s_abc.y),
                    s_c: ang(c.s_abc.z),
                    rp_a: ang(c.rp_abc.x),
                    rp_b: ang(c.rp_abc.y),
                    rp_c: ang(c.rp_abc.z),
                    population,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            robots: r.options.robots,
            cycles: r.options.cycles,
            seed: r.options.seed,
            sample_fuzzy_as: r.options.sample_fuzzy_as,
            orientation_angles: "rotation-vector",
            length_unit: units.length.symbol(),
            angle_unit: units.angle.symbol(),
            cube: cube.map(|c| CubeReport::new(c, units)),
            as_built,
            poses,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::scenario::Robot;
    use crate::propagation::papers::sofm_arm;

    /// The SOFM arm of `examples/sofm-6dof-normal.toml`, built in code.
    fn sofm() -> Scenario {
        let (chain, inputs) = sofm_arm().unwrap();
        Scenario::serial(Robot::new(chain, None).unwrap(), inputs).unwrap()
    }

    fn point_a() -> Vec<f64> {
        [15.94f64, -87.43, -2.62, 0.0, 90.06, 61.68].iter().map(|v| v.to_radians()).collect()
    }

    // Reference: the cube's geometry by hand (identity orientation: P2 = centre + 0.8 · edge/2
    // · (−1, −1, −1)); every P_k lies at 0.1 L = 0.1 √3 edge from its corner; exact to 1e-12.
    #[test]
    fn cube_poses_lie_at_a_tenth_of_the_diagonal_from_the_corners() {
        let c = TestCube::new(Vector3::new(1.0, 2.0, 3.0), 0.5, UnitQuaternion::identity()).unwrap();
        let p = c.positions();
        assert!((p[1] - Vector3::new(0.8, 1.8, 2.8)).norm() < 1e-12);
        assert!((p[3] - Vector3::new(1.2, 2.2, 3.2)).norm() < 1e-12);
        let turned = TestCube::new(c.centre, 0.5, UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1)).unwrap();
        let (p, corners) = (turned.positions(), turned.plane_corners());
        for k in 0..4 {
            assert!(((p[k + 1] - corners[k]).norm() - 0.1 * 3f64.sqrt() * 0.5).abs() < 1e-12);
        }
        // The four corners span a rectangle of sides edge and √2 edge: the plane C1–C2–C7–C8.
        assert!(((corners[1] - corners[0]).norm() - 0.5).abs() < 1e-12);
        assert!(((corners[2] - corners[1]).norm() - 0.5 * 2f64.sqrt()).abs() < 1e-12);
        assert!((corners[1] - corners[0]).dot(&(corners[2] - corners[1])).abs() < 1e-12);
        assert!(TestCube::new(c.centre, -0.1, UnitQuaternion::identity()).is_err());
        assert!(TestCube::new(Vector3::new(f64::NAN, 0.0, 0.0), 0.1, UnitQuaternion::identity()).is_err());
    }

    // Reference: the definition of the stream rule (robot k uses stream k, results in robot
    // order): one thread and the default pool give the same bits.
    #[cfg(feature = "parallel")]
    #[test]
    fn same_bits_whatever_the_threads() {
        let s = sofm();
        let poses = vec![IsoPose { name: "A".into(), q: point_a() }];
        let opts = IsoOptions { robots: 16, cycles: 5, ..IsoOptions::default() };
        let many = simulate(&s, &poses, &opts, &RunContext::new()).unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let one = pool.install(|| simulate(&s, &poses, &opts, &RunContext::new()).unwrap());
        assert_eq!(many, one);
        let other = simulate(&s, &poses, &IsoOptions { seed: 2, ..opts }, &RunContext::new()).unwrap();
        assert_ne!(many.poses[0].robots[0].rp_l, other.poses[0].robots[0].rp_l);
    }

    // Reference: the standard's n − 1 (one pose cannot give S) and the refusal of a parallel
    // manipulator, which has no perturbed platform pose.
    #[test]
    fn refuses_too_few_cycles_and_parallel_manipulators() {
        let one = characteristics(&Iso3::identity(), &[Iso3::identity()]).unwrap_err();
        assert!(one.to_string().contains("at least 2"), "{one}");
        assert!(IsoOptions::new(0, 30, 1, SampleFuzzyAs::Triangular).is_err());
        assert!(IsoOptions::new(1, 1, 1, SampleFuzzyAs::Triangular).is_err());
        let (limb, par) = crate::propagation::papers::cpm(crate::propagation::papers::CPM_READINGS).unwrap();
        let cpm = Scenario::parallel(Robot::new(limb, None).unwrap(), par).unwrap();
        let e = simulate(
            &cpm,
            &[IsoPose { name: "r".into(), q: vec![0.0; 4] }],
            &IsoOptions::default(),
            &RunContext::new(),
        )
        .unwrap_err();
        assert!(matches!(e, Error::NotApplicable { .. }) && e.to_string().contains("parallel"), "{e}");
    }
}
