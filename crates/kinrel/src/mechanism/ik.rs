//! Inverse kinematics of serial chains: joint values that put the end effector at a position, or at
//! a full pose, within the joint limits.
//!
//! # Method
//! Damped least squares on the analytic geometric Jacobian ([`Chain::jacobian_into`]): the step is
//! `Δq = Jᵀ (J Jᵀ + μ I)⁻¹ e` (Wampler 1986, "Manipulator inverse kinematic solutions based on
//! vector formulations and damped least-squares methods"; Nakamura & Hanafusa 1986, "Inverse
//! kinematic solutions with singularity robustness for robot manipulator control"), which is the
//! Levenberg–Marquardt step `(JᵀJ + μ I)⁻¹ Jᵀ e`; the smaller of the two linear systems is solved
//! (task space, 3×3 or 6×6, unless the chain has fewer joints than the task has rows). The damping
//! `μ` adapts by the gain ratio as in Nielsen 1999 ("Damping parameter in Marquardt's method",
//! IMM-REP-1999-05; Madsen, Nielsen & Tingleff 2004, Algorithm 3.16).
//!
//! - Position-only targets use the translational rows of the Jacobian; full poses add the rotation
//!   error `log(R_target Rᵀ)` ([`crate::se3::log_rotation`]), multiplied by the chain's
//!   [`reach`](Chain::reach) so that both parts are lengths and weigh alike.
//! - Joint limits: every step is projected onto the limits (a revolute joint first turns by whole
//!   turns, which leave the pose alone, if that brings it inside), and a joint at a limit whose
//!   descent direction points outward is held there for that step (a simple active set).
//!   Continuous joints (revolute without limits) are wrapped to (−π, π] in the results.
//! - A few undamped Gauss–Newton steps polish each run, so that converged solutions meet
//!   [`POSITION_TOLERANCE`] and [`ROTATION_TOLERANCE`].
//! - Several starts: the warm start (if any), the zero configuration moved into the limits, then
//!   deterministic pseudo-random configurations within the limits (ChaCha8 seeded by
//!   [`IkOptions::seed`]); every distinct converged solution is returned. A run that comes within
//!   [`DUPLICATE_RADIUS`] of a solution found before stops there (it converges onto it), and a
//!   converged duplicate is not polished.
//! - Before a multi-start search, a branch and bound over the joint ranges tries to prove the
//!   target's position out of reach ([`unreachable_bound`]); a proven target is refused without
//!   running the starts, which all fail there.
//!
//! # Coupled joints
//! A chain with joints that mimic others ([`crate::mechanism::chain::Mimic`]) is solved for its
//! independent joints only: the Jacobian's columns are combined by the chain rule
//! ([`Chain::combine_columns`]), each independent joint is held within the range that keeps its
//! mimics within their limits too ([`Chain::independent_limits`]), and a revolute joint turns by
//! whole turns only where that leaves every pose as it is ([`Chain::is_periodic`]). Warm starts
//! and solutions are configurations of every joint, the coupled ones at their derived values.
//!
//! # Limits
//! A local method: a multi-start search finds solutions with high probability, not certainty, and
//! for redundant tasks (more joints than task rows) it returns a sample of the solution set.

use nalgebra::{Matrix3, Matrix6xX, Rotation3, UnitQuaternion, Vector3, Vector6};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;

use super::chain::{Chain, JointKind};
use crate::error::{Error, Result, invalid};
use crate::se3::{Iso3, log_rotation};

/// Default number of starts of the multi-start search.
pub const DEFAULT_STARTS: usize = 16;
/// Default maximum number of damped iterations per start.
pub const DEFAULT_MAX_ITERATIONS: usize = 100;
/// The most starts one search takes (each runs up to `max_iterations` damped least-squares
/// steps: 10⁵ starts are seconds to minutes): more is refused up front, naming the limit.
pub const MAX_STARTS: usize = 100_000;

/// The most iterations a start takes.
pub const MAX_ITERATIONS: usize = 100_000;

/// Default seed of the pseudo-random starts.
pub const DEFAULT_SEED: u64 = 0x6b69_6e72_656c; // "kinrel"
/// Converged: position residual ≤ this × [`Chain::reach`] (length unit).
pub const POSITION_TOLERANCE: f64 = 1e-10;
/// Converged (full pose): rotation residual ≤ this, radians.
pub const ROTATION_TOLERANCE: f64 = 1e-10;
/// Two solutions are distinct when some joint differs by more than this (radians or length unit;
/// continuous joints compared modulo 2π).
pub const DISTINCT_TOLERANCE: f64 = 1e-6;
/// A run whose iterate comes within this of a solution found before (every joint, radians or
/// length unit) is stopped as a duplicate of it. Damped Gauss–Newton converges quadratically from
/// within a ball around a regular solution whose radius scales as `σ_min(J) / L` (Newton–
/// Kantorovich; Dennis & Schnabel 1983, "Numerical methods for unconstrained optimization and
/// nonlinear equations", §10.2, local convergence of Gauss–Newton), `L` the Lipschitz constant of the Jacobian (of the
/// order of the reach): this radius lies inside that ball except within about 1e-4 of a
/// singular configuration.
pub const DUPLICATE_RADIUS: f64 = 1e-4;
/// Joint values are compared at this resolution when solutions are sorted lexicographically.
pub const SORT_RESOLUTION: f64 = 1e-9;
/// Initial damping `μ₀ = τ · max diag(JᵀJ)` (Nielsen's τ).
pub const INITIAL_DAMPING: f64 = 1e-3;
/// A run stops when the damping exceeds this × max diag(JᵀJ): no step decreases the error.
pub const MAX_DAMPING: f64 = 1e12;
/// A run stops when a step moves the joints by less than this (relative to ‖q‖ + this).
pub const MIN_STEP: f64 = 1e-12;
/// A run stops when the error has not fallen below this fraction of its value
/// [`STALL_ITERATIONS`] iterations before: it crawls towards a local minimum.
pub const STALL_RATIO: f64 = 0.9;
/// The window of the stall test.
pub const STALL_ITERATIONS: usize = 10;
/// Number of undamped Gauss–Newton steps that polish a run.
pub const POLISH_STEPS: usize = 4;
/// Largest number of joint-space boxes the unreachability proof ([`unreachable_bound`]) examines
/// in [`solve`] before it gives up and the multi-start search decides.
pub const PROOF_BOXES: usize = 400;
/// The unreachability proof gives up (the target is likely reachable) as soon as a box centre's
/// end effector comes within this × [`Chain::reach`] of the target.
pub const PROOF_GIVE_UP: f64 = 0.03;
/// The unreachability proof needs every configuration to miss the target by more than this ×
/// [`Chain::reach`]: a hundred times [`POSITION_TOLERANCE`], so that no start could have converged,
/// and far above the round-off of the bounds.
pub const PROOF_MARGIN: f64 = 1e-8;
/// How far a matrix given as an orientation may be from a rotation (`RᵀR = I`, `det R = +1`).
pub const ROTATION_MATRIX_TOLERANCE: f64 = 1e-6;
/// The tiny relative damping of the polishing steps (keeps the system definite at singularities).
const POLISH_DAMPING: f64 = 1e-14;
/// A Cholesky pivot below this × the largest diagonal entry means a singular system.
const PIVOT_FLOOR: f64 = 1e-15;

/// An orientation in the base frame (a unit quaternion).
pub type Orientation = UnitQuaternion<f64>;

/// What the end effector must reach, in internal units (the chain's length unit, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkTarget {
    /// End-effector position in the base (world) frame, length unit.
    pub position: Vector3<f64>,
    /// End-effector orientation in the base frame; `None` for a position-only target.
    pub orientation: Option<Orientation>,
}

impl IkTarget {
    /// A position-only target.
    pub fn position(position: Vector3<f64>) -> Self {
        Self { position, orientation: None }
    }

    /// A position-only target from coordinates `[x, y, z]`.
    pub fn at(position: [f64; 3]) -> Self {
        Self::position(Vector3::from(position))
    }

    /// The same position with an orientation.
    pub fn with_orientation(self, orientation: Orientation) -> Self {
        Self { orientation: Some(orientation), ..self }
    }

    /// A full-pose target: the position and orientation of `pose`.
    pub fn pose(pose: &Iso3) -> Self {
        Self { position: pose.translation.vector, orientation: Some(pose.rotation) }
    }
}

/// Settings of [`solve`]; [`Default`] gives the named defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// Number of starts, the warm start and the zero configuration included (≥ 1).
    pub starts: usize,
    /// Maximum number of damped iterations per start (≥ 1).
    pub max_iterations: usize,
    /// Seed of the pseudo-random starts; the same seed gives the same solutions.
    pub seed: u64,
    /// Warm start (internal units), tried first and moved into the limits; solutions are then
    /// sorted by their distance to it.
    pub from: Option<Vec<f64>>,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self { starts: DEFAULT_STARTS, max_iterations: DEFAULT_MAX_ITERATIONS, seed: DEFAULT_SEED, from: None }
    }
}

/// One solution of the inverse kinematics.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Joint values, internal units, within the limits; continuous joints in (−π, π].
    pub q: Vec<f64>,
    /// Distance between the reached and the target position, length unit.
    pub residual: f64,
    /// Angle of the rotation between the reached and the target orientation, radians (`None` for
    /// a position-only target).
    pub rotation_residual: Option<f64>,
    /// Whether the residuals meet [`POSITION_TOLERANCE`] (× reach) and [`ROTATION_TOLERANCE`];
    /// always true for the solutions [`solve`] returns.
    pub converged: bool,
    /// Damped iterations the run took (accepted and rejected steps, polishing excluded).
    pub iterations: usize,
    /// The start that found it (0-based, in the order described at [`solve`]).
    pub start: usize,
}

/// Solves the inverse kinematics of `chain` for `target` by multi-start damped least squares (see
/// the module documentation for the method and its references).
///
/// Starts, in order: `opts.from` (if given), the zero configuration moved into the limits, then
/// pseudo-random configurations drawn uniformly within the limits (continuous joints in [−π, π],
/// prismatic joints without limits in [−reach, reach]), `opts.starts` in all.
///
/// Returns every distinct converged solution within the limits, sorted by distance to
/// `opts.from` when a warm start is given (Euclidean in internal units, continuous joints modulo
/// 2π), otherwise lexicographically by joint values (compared at [`SORT_RESOLUTION`]).
///
/// # Errors
/// [`Error::Invalid`] for a non-finite target or zero starts/iterations, [`Error::JointCount`] or
/// [`Error::Invalid`] for a bad warm start, and [`Error::Unreachable`] when no start converges:
/// the target lies outside the workspace reachable within the joint limits. With more than one
/// start, a target whose position [`unreachable_bound`] proves out of reach is refused before
/// any start runs (none could converge; the message gives the proven gap).
pub fn solve(chain: &Chain, target: &IkTarget, opts: &IkOptions) -> Result<Vec<IkSolution>> {
    validate(chain, target, opts)?;
    let problem = Problem::new(chain, target);
    if let Some(err) = problem.out_of_sphere() {
        return Err(err);
    }
    if opts.starts > 1
        && let Some(gap) = unreachable_bound(chain, &target.position, PROOF_BOXES)
    {
        return Err(problem.proven_unreachable(gap));
    }
    let mut work = Work::new(chain);
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    // the search runs over the independent joints' values (every joint's without mimics)
    let from = opts.from.as_ref().map(|f| chain.independent_q(f));
    let mut found: Vec<IkSolution> = Vec::new();
    let mut best: Option<Outcome> = None;
    for start in 0..opts.starts {
        match (start, &from) {
            (0, Some(from)) => work.q.copy_from_slice(from),
            (0, None) | (1, Some(_)) => work.q.fill(0.0),
            _ => {
                for (v, j) in work.q.iter_mut().zip(&problem.dofs) {
                    let u: f64 = rng.random::<f64>();
                    *v = match (j.limits, j.kind) {
                        (Some((lo, hi)), _) => lo + u * (hi - lo),
                        (None, JointKind::Revolute) => PI * (2.0 * u - 1.0),
                        (None, JointKind::Prismatic) => problem.reach * (2.0 * u - 1.0),
                    };
                }
            }
        }
        let outcome = problem.run(&mut work, opts.max_iterations, &found);
        if outcome.converged && !outcome.duplicate {
            problem.wrap(&mut work.q);
            if chain.check_limits(&chain.expand(&work.q)).is_ok() && found.iter().all(|s| !problem.same(&s.q, &work.q))
            {
                found.push(IkSolution {
                    q: work.q.clone(),
                    residual: outcome.position,
                    rotation_residual: outcome.rotation,
                    converged: true,
                    iterations: outcome.iterations,
                    start,
                });
            }
        }
        if best.as_ref().is_none_or(|b| outcome.cost < b.cost) {
            best = Some(outcome);
        }
    }
    if found.is_empty() {
        return Err(problem.unreachable(opts.starts, best.as_ref()));
    }
    match &from {
        Some(from) => {
            found.sort_by(|a, b| {
                problem.distance(&a.q, from).total_cmp(&problem.distance(&b.q, from)).then_with(|| lex(&a.q, &b.q))
            });
        }
        None => found.sort_by(|a, b| lex(&a.q, &b.q)),
    }
    if !chain.mimics.is_empty() {
        for s in &mut found {
            s.q = chain.expand(&s.q);
        }
    }
    Ok(found)
}

/// A proof that no configuration within the joint limits puts the end effector at `position`:
/// `Some(gap)` with every reachable position more than `gap` (> [`PROOF_MARGIN`] × reach) away,
/// or `None` when no proof was found within `max_boxes` boxes (the target may be reachable).
///
/// Branch and bound over the box of joint values (the limits; continuous joints `[−π, π]`, which
/// covers every pose): the end-effector positions of a box lie in a ball, built from the tool
/// point back to the base — a revolute joint turning by at most `h` about its axis moves a point
/// at distance `ρ` from the axis by at most the chord `2ρ·sin(h/2)`, a prismatic joint by at most
/// `h`, and the fixed transforms are rigid. A box whose ball misses the target by more than the
/// margin is discarded; any other box is bisected along the joint that contributes most to its
/// radius, the child nearer the target first (Moore 1966, "Interval analysis", bisection with
/// inclusion functions; the ball is a centred form, Neumaier 1990, "Interval methods for systems
/// of equations"). The proof gives up when a box centre comes within [`PROOF_GIVE_UP`] ×
/// reach of the target. Chains with a prismatic joint without limits are never proven.
pub fn unreachable_bound(chain: &Chain, position: &Vector3<f64>, max_boxes: usize) -> Option<f64> {
    let n = chain.dof();
    let w = ROW * n;
    // a box is a row of `w` numbers, per joint: lower end, upper end, the largest displacement
    // about the middle (per unit distance from the axis for a revolute joint, `2 sin(h/2)` with
    // `h` the half width; the travel `h` for a prismatic joint), and sin, cos of the middle (only
    // the split joint changes from a box to its halves)
    let mut b = vec![0.0; w];
    for (k, j) in chain.joints.iter().enumerate() {
        // a coupled joint ranges over its master's range mapped through the coupling (the box
        // ignores the coupling: it holds every configuration, so the bound stays sound)
        let range = match chain.mimic_of(k) {
            Some(m) => chain.independent_limits(m.master).map_or(j.limits, |(lo, hi)| {
                let (a, b) = (m.value(lo), m.value(hi));
                Some((a.min(b), a.max(b)))
            }),
            None => chain.independent_limits(k),
        };
        let (lo, hi) = match (range, j.kind) {
            (Some(l), _) => l,
            (None, JointKind::Revolute) => (-PI, PI),
            (None, JointKind::Prismatic) => return None,
        };
        let (s, c) = (0.5 * (lo + hi)).sin_cos();
        b[ROW * k..ROW * (k + 1)].copy_from_slice(&[lo, hi, displacement(j.kind, lo, hi), s, c]);
    }
    let rotations: Vec<Matrix3<f64>> =
        chain.joints.iter().map(|j| *j.fixed.rotation.to_rotation_matrix().matrix()).collect();
    let reach = chain.reach();
    let (margin, give_up) = (PROOF_MARGIN * reach, PROOF_GIVE_UP * reach);
    // depth-first: the boxes as rows of `boxes`, their balls in `balls`
    let mut boxes: Vec<f64> = Vec::with_capacity(32 * w);
    let mut balls: Vec<Ball> = Vec::with_capacity(32);
    balls.push(Ball::of(chain, &rotations, &b));
    boxes.extend_from_slice(&b);
    let mut upper = vec![0.0; w];
    let mut examined = 1;
    let mut gap = f64::INFINITY;
    while let Some(ball) = balls.pop() {
        let top = boxes.len() - w;
        b.copy_from_slice(&boxes[top..]);
        boxes.truncate(top);
        let d = (position - ball.centre).norm();
        if !d.is_finite() {
            return None;
        }
        if d > ball.radius + margin {
            gap = gap.min(d - ball.radius);
            continue;
        }
        if d < give_up || examined + 2 > max_boxes || ball.radius <= 0.0 {
            return None;
        }
        let k = ball.widest;
        let r = ROW * k;
        let (lo, hi) = (b[r], b[r + 1]);
        let mid = 0.5 * (lo + hi);
        b[r + 2] = displacement(chain.joints[k].kind, lo, mid);
        upper.copy_from_slice(&b);
        (b[r + 1], upper[r]) = (mid, mid);
        (b[r + 3], b[r + 4]) = (0.5 * (lo + mid)).sin_cos();
        (upper[r + 3], upper[r + 4]) = (0.5 * (mid + hi)).sin_cos();
        let (low, high) = (Ball::of(chain, &rotations, &b), Ball::of(chain, &rotations, &upper));
        examined += 2;
        // the nearer half is examined next
        if (position - low.centre).norm() <= (position - high.centre).norm() {
            boxes.extend_from_slice(&upper);
            boxes.extend_from_slice(&b);
            balls.extend([high, low]);
        } else {
            boxes.extend_from_slice(&b);
            boxes.extend_from_slice(&upper);
            balls.extend([low, high]);
        }
    }
    (gap > margin).then_some(gap)
}

/// Numbers per joint in a box of [`unreachable_bound`].
const ROW: usize = 5;

/// The largest displacement a joint's range `[lo, hi]` causes about its middle: per unit distance
/// from the axis for a revolute joint (the chord `2 sin(h/2)`, `h` the half width, at most 2),
/// the travel `h` for a prismatic joint.
fn displacement(kind: JointKind, lo: f64, hi: f64) -> f64 {
    let h = 0.5 * (hi - lo);
    match kind {
        JointKind::Revolute => 2.0 * (0.5 * h).min(0.5 * PI).sin(),
        JointKind::Prismatic => h,
    }
}

/// A ball that holds every end-effector position of a box of joint values.
#[derive(Debug, Clone, Copy)]
struct Ball {
    centre: Vector3<f64>,
    radius: f64,
    /// The joint whose range contributes most to the radius.
    widest: usize,
}

impl Ball {
    /// The ball of the box `b` (rows of [`ROW`] numbers, see [`unreachable_bound`]; `rotations`
    /// the joints' fixed rotations as matrices): centre the end effector at the box's middle,
    /// radius the sum of each joint's largest displacement of the centre of the ball of the points
    /// beyond it.
    fn of(chain: &Chain, rotations: &[Matrix3<f64>], b: &[f64]) -> Self {
        let mut c = chain.tool.translation.vector;
        let mut radius = 0.0;
        let (mut widest, mut largest) = (0, -1.0);
        for (k, (j, rot)) in chain.joints.iter().zip(rotations).enumerate().rev() {
            let row = &b[ROW * k..ROW * (k + 1)];
            let add = match j.kind {
                JointKind::Revolute => {
                    // the centre's distance from the axis: the ball around it turns with it
                    let rho = (c.x * c.x + c.y * c.y).sqrt();
                    let (s, co) = (row[3], row[4]);
                    c = Vector3::new(co * c.x - s * c.y, s * c.x + co * c.y, c.z);
                    rho * row[2]
                }
                JointKind::Prismatic => {
                    c.z += 0.5 * (row[0] + row[1]);
                    row[2]
                }
            };
            radius += add;
            if add > largest {
                (widest, largest) = (k, add);
            }
            c = rot * c + j.fixed.translation.vector;
        }
        Self { centre: chain.base.rotation * c + chain.base.translation.vector, radius, widest }
    }
}

/// The solution reached from `from`, for following a path: a single run from the warm start,
/// which for `from` near a solution lands on that nearby solution; if that run does not
/// converge, the nearest solution of a full default multi-start search ([`solve`] with `from`).
///
/// # Errors
/// As [`solve`].
pub fn solve_nearest(chain: &Chain, target: &IkTarget, from: &[f64]) -> Result<IkSolution> {
    let quick = IkOptions { starts: 1, from: Some(from.to_vec()), ..IkOptions::default() };
    match solve(chain, target, &quick) {
        Ok(mut s) => Ok(s.swap_remove(0)),
        Err(Error::Unreachable { .. }) => {
            let full = IkOptions { from: Some(from.to_vec()), ..IkOptions::default() };
            solve(chain, target, &full).map(|mut s| s.swap_remove(0))
        }
        Err(e) => Err(e),
    }
}

/// The rotation of a 3×3 matrix given by rows, checked: `RᵀR = I` and `det R = +1` within
/// [`ROTATION_MATRIX_TOLERANCE`], then made exactly orthonormal.
///
/// # Errors
/// [`Error::Invalid`] (field `orientation`) for non-finite entries or a matrix that is not a
/// rotation, with the size of the defect.
pub fn orientation_from_matrix(rows: [[f64; 3]; 3]) -> Result<Orientation> {
    if rows.iter().flatten().any(|v| !v.is_finite()) {
        return Err(invalid("orientation", "the rotation matrix must be finite numbers"));
    }
    let m = Matrix3::from_fn(|r, c| rows[r][c]);
    let orthogonality = (m.transpose() * m - Matrix3::identity()).abs().max();
    let det = m.determinant();
    if orthogonality > ROTATION_MATRIX_TOLERANCE || (det - 1.0).abs() > ROTATION_MATRIX_TOLERANCE {
        return Err(invalid(
            "orientation",
            format!(
                "the matrix is not a rotation: max |RᵀR − I| = {orthogonality:.3e}, det = {det:.6}; give an \
                 orthonormal matrix with det +1 (within {ROTATION_MATRIX_TOLERANCE:e}), by rows"
            ),
        ));
    }
    Ok(UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&m)))
}

fn validate(chain: &Chain, target: &IkTarget, opts: &IkOptions) -> Result<()> {
    if let Some(k) = target.position.iter().position(|v| !v.is_finite()) {
        return Err(invalid(format!("target.position[{k}]"), "the target position must be finite numbers"));
    }
    if let Some(r) = &target.orientation
        && r.coords.iter().any(|v| !v.is_finite())
    {
        return Err(invalid("target.orientation", "the target orientation must be finite numbers"));
    }
    if opts.starts == 0 {
        return Err(invalid("starts", "the inverse kinematics needs at least one start"));
    }
    if opts.starts > MAX_STARTS {
        return Err(invalid(
            "starts",
            format!("{} starts are more than the {MAX_STARTS} one search takes: give fewer starts", opts.starts),
        ));
    }
    if opts.max_iterations == 0 {
        return Err(invalid("max_iterations", "the inverse kinematics needs at least one iteration per start"));
    }
    if opts.max_iterations > MAX_ITERATIONS {
        return Err(invalid(
            "max_iterations",
            format!("{} iterations are more than the {MAX_ITERATIONS} a start takes: give fewer", opts.max_iterations),
        ));
    }
    if let Some(from) = &opts.from {
        chain.check_q(from)?;
    }
    Ok(())
}

/// Lexicographic order of joint values rounded to [`SORT_RESOLUTION`], so that round-off does not
/// decide the order of solutions that share a joint value.
fn lex(a: &[f64], b: &[f64]) -> std::cmp::Ordering {
    let key = |v: f64| (v / SORT_RESOLUTION).round();
    a.iter().zip(b).map(|(&x, &y)| key(x).total_cmp(&key(y))).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal)
}

/// An angle wrapped to (−π, π].
#[inline]
fn wrap_angle(a: f64) -> f64 {
    // `rem_euclid` without its `fmod` where `|a| < 2π` (there `a % 2π = a` exactly): the same bits
    let r = if a.abs() < TAU { if a < 0.0 { a + TAU } else { a } } else { a.rem_euclid(TAU) };
    if r > PI { r - TAU } else { r }
}

/// Buffers of one solve, allocated once and reused by every start and iteration. The joint
/// values and the Jacobian are the independent joints' ([`Chain::independent_dof`]); the frames
/// every joint's.
struct Work {
    jac: Matrix6xX<f64>,
    /// With coupled joints: the Jacobian with one column per joint, and every joint's values.
    full_jac: Matrix6xX<f64>,
    full_q: Vec<f64>,
    full_trial: Vec<f64>,
    /// Joint frames (after each motion) at `q`, and the end-effector pose, from the last error
    /// evaluation at `q`: the Jacobian is assembled from them without a second forward pass.
    frames: Vec<Iso3>,
    /// The same at `trial`.
    trial_frames: Vec<Iso3>,
    q: Vec<f64>,
    trial: Vec<f64>,
    step: Vec<f64>,
    gradient: Vec<f64>,
    frozen: Vec<bool>,
}

impl Work {
    fn new(chain: &Chain) -> Self {
        let (n, all) = (chain.independent_dof(), chain.dof());
        let coupled = if chain.mimics.is_empty() { 0 } else { all };
        Self {
            jac: Matrix6xX::zeros(n),
            full_jac: Matrix6xX::zeros(coupled),
            full_q: vec![0.0; coupled],
            full_trial: vec![0.0; coupled],
            frames: vec![Iso3::identity(); all + 1],
            trial_frames: vec![Iso3::identity(); all + 1],
            q: vec![0.0; n],
            trial: vec![0.0; n],
            step: vec![0.0; n],
            gradient: vec![0.0; n],
            frozen: vec![false; n],
        }
    }
}

/// The result of one run (the configuration stays in [`Work::q`]).
#[derive(Debug, Clone, Copy)]
struct Outcome {
    cost: f64,
    position: f64,
    rotation: Option<f64>,
    converged: bool,
    /// Converged to a solution found before (left unpolished).
    duplicate: bool,
    iterations: usize,
}

/// One variable of the search: an independent joint of the chain.
#[derive(Debug, Clone, Copy)]
struct Dof {
    kind: JointKind,
    /// [`Chain::independent_limits`]: its own limits and its mimics'.
    limits: Option<(f64, f64)>,
    /// [`Chain::is_periodic`]: a whole turn leaves the pose (every revolute joint without mimics).
    periodic: bool,
}

/// A validated problem: the chain, the target and the scales derived from them.
struct Problem<'a> {
    chain: &'a Chain,
    /// The variables, one per independent joint.
    dofs: Vec<Dof>,
    target: IkTarget,
    /// The chain's reach (with a prismatic joint without limits, at least the target's
    /// distance from the base): weight of the rotation rows, scale of the position tolerance.
    reach: f64,
    /// First task row used: 0 for a full pose (`[ω; v]`), 3 for a position (`v`).
    row0: usize,
}

impl<'a> Problem<'a> {
    fn new(chain: &'a Chain, target: &IkTarget) -> Self {
        let row0 = if target.orientation.is_some() { 0 } else { 3 };
        // A prismatic joint without limits has no reach of its own: the target's distance then
        // sets the scale (a Cartesian robot without offsets has `reach()` ≈ 0, and a tolerance
        // of 0 × reach accepted only an exactly zero residual).
        let unbounded = chain.joints.iter().any(|j| j.kind == JointKind::Prismatic && j.limits.is_none());
        let reach = if unbounded {
            chain.reach().max((target.position - chain.base.translation.vector).norm())
        } else {
            chain.reach()
        };
        let dofs = chain
            .independent_joints()
            .into_iter()
            .map(|j| Dof {
                kind: chain.joints[j].kind,
                limits: chain.independent_limits(j),
                periodic: chain.is_periodic(j),
            })
            .collect();
        Self { chain, dofs, target: *target, reach, row0 }
    }

    /// The error `e = [reach · log(R_target Rᵀ); p_target − p]` at `q` (rotation rows zero for a
    /// position-only target). Leaves the joint frames at `q` and the end-effector pose in
    /// `frames` (the forward pass of [`Chain::pose`], operation for operation). With coupled
    /// joints, `q` (the independent joints') is first expanded into `full`.
    fn error(&self, q: &[f64], full: &mut [f64], frames: &mut [Iso3]) -> Vector6<f64> {
        let q = if self.chain.mimics.is_empty() {
            q
        } else {
            self.chain.expand_into(q, full);
            &*full
        };
        let mut t = self.chain.base;
        for ((f, j), &v) in frames.iter_mut().zip(&self.chain.joints).zip(q) {
            t *= j.transform(v);
            *f = t;
        }
        let t = t * self.chain.tool;
        frames[self.chain.dof()] = t;
        let dp = self.target.position - t.translation.vector;
        let dr = match &self.target.orientation {
            Some(r) => log_rotation(&(r * t.rotation.inverse())) * self.reach,
            None => Vector3::zeros(),
        };
        Vector6::new(dr.x, dr.y, dr.z, dp.x, dp.y, dp.z)
    }

    fn residuals(&self, e: &Vector6<f64>) -> (f64, Option<f64>) {
        let position = e.fixed_rows::<3>(3).norm();
        let rotation = self.target.orientation.map(|_| e.fixed_rows::<3>(0).norm() / self.reach);
        (position, rotation)
    }

    fn is_converged(&self, e: &Vector6<f64>) -> bool {
        let (p, r) = self.residuals(e);
        p <= POSITION_TOLERANCE * self.reach && r.is_none_or(|r| r <= ROTATION_TOLERANCE)
    }

    /// The geometric Jacobian from the frames [`Problem::error`] left, rotation rows scaled by the
    /// reach: column j is revolute `[z_j; z_j × (p_e − p_j)]`, prismatic `[0; z_j]`, the same
    /// arithmetic as [`Chain::jacobian_into`]. With coupled joints the columns of every joint go
    /// to `full` and are combined into `jac` ([`Chain::combine_columns`]).
    fn jacobian(&self, frames: &[Iso3], full: &mut Matrix6xX<f64>, jac: &mut Matrix6xX<f64>) {
        if self.chain.mimics.is_empty() {
            self.joint_columns(frames, jac);
        } else {
            self.joint_columns(frames, full);
            self.chain.combine_columns(full, jac);
        }
        if self.row0 == 0 {
            jac.fixed_rows_mut::<3>(0).scale_mut(self.reach);
        }
    }

    /// One Jacobian column per joint, unscaled ([`Problem::jacobian`]).
    fn joint_columns(&self, frames: &[Iso3], jac: &mut Matrix6xX<f64>) {
        let pe = frames[self.chain.dof()].translation.vector;
        for (c, (j, t)) in self.chain.joints.iter().zip(frames).enumerate() {
            let z = t.rotation * Vector3::z();
            let mut col = jac.column_mut(c);
            match j.kind {
                JointKind::Revolute => {
                    col.fixed_rows_mut::<3>(0).copy_from(&z);
                    col.fixed_rows_mut::<3>(3).copy_from(&z.cross(&(pe - t.translation.vector)));
                }
                JointKind::Prismatic => {
                    col.fixed_rows_mut::<3>(0).fill(0.0);
                    col.fixed_rows_mut::<3>(3).copy_from(&z);
                }
            }
        }
    }

    /// Moves `q` into the joint limits: a revolute joint outside them first turns by whole turns
    /// (same pose) into them if it can, else goes to the nearer limit around the circle; a
    /// prismatic joint (or a revolute joint a whole turn of which moves a mimic) is clamped.
    fn clamp(&self, q: &mut [f64]) {
        for (v, j) in q.iter_mut().zip(&self.dofs) {
            if let Some((lo, hi)) = j.limits
                && !(lo..=hi).contains(v)
            {
                *v = if j.periodic {
                    let r = lo + (*v - lo).rem_euclid(TAU);
                    if r <= hi {
                        r
                    } else if r - hi <= lo + TAU - r {
                        hi
                    } else {
                        lo
                    }
                } else {
                    v.clamp(lo, hi)
                };
            }
        }
    }

    /// The step from `a` to `b`, joint by joint, revolute joints modulo 2π (the pose is periodic
    /// in them, so this is the step the linear model sees).
    fn step_between(&self, a: &[f64], b: &[f64], step: &mut [f64]) {
        for (((h, &x), &y), j) in step.iter_mut().zip(a).zip(b).zip(&self.dofs) {
            *h = if j.periodic { wrap_angle(y - x) } else { y - x };
        }
    }

    /// Wraps continuous joints to (−π, π].
    fn wrap(&self, q: &mut [f64]) {
        for (v, j) in q.iter_mut().zip(&self.dofs) {
            if j.limits.is_none() && j.periodic {
                *v = wrap_angle(*v);
            }
        }
    }

    /// The difference of joint `i`'s values, modulo 2π for continuous joints.
    fn joint_difference(&self, i: usize, a: f64, b: f64) -> f64 {
        let j = &self.dofs[i];
        if j.limits.is_none() && j.periodic { wrap_angle(a - b) } else { a - b }
    }

    /// Whether every joint of `a` and `b` differs by at most `r` (continuous joints modulo 2π).
    fn near(&self, a: &[f64], b: &[f64], r: f64) -> bool {
        a.iter().zip(b).enumerate().all(|(i, (&x, &y))| self.joint_difference(i, x, y).abs() <= r)
    }

    fn same(&self, a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).enumerate().all(|(i, (&x, &y))| self.joint_difference(i, x, y).abs() <= DISTINCT_TOLERANCE)
    }

    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).enumerate().map(|(i, (&x, &y))| self.joint_difference(i, x, y).powi(2)).sum::<f64>().sqrt()
    }

    /// Cheap refusal of a target farther from the base than the reach (valid only when every
    /// prismatic joint has limits, since the reach bounds the distance only then).
    fn out_of_sphere(&self) -> Option<Error> {
        let bounded = self.chain.joints.iter().all(|j| j.kind == JointKind::Revolute || j.limits.is_some());
        let distance = (self.target.position - self.chain.base.translation.vector).norm();
        let unit = self.chain.units.length.symbol();
        (bounded && distance > self.reach * (1.0 + 1e-9)).then(|| Error::Unreachable {
            target: self.describe_target(),
            message: format!(
                "it is {} {unit} from the base, farther than the chain's reach of at most {} {unit}: the target \
                 lies outside the reachable workspace; move it closer",
                short(distance),
                short(self.reach)
            ),
        })
    }

    fn describe_target(&self) -> String {
        let p = self.target.position;
        let unit = self.chain.units.length.symbol();
        let mut s = format!("position [{}, {}, {}] {unit}", short(p.x), short(p.y), short(p.z));
        if let Some(r) = &self.target.orientation {
            let (roll, pitch, yaw) = r.euler_angles();
            let a = self.chain.units.angle;
            let _ = write!(
                s,
                " with orientation rpy [{}, {}, {}] {}",
                short(a.from_rad(roll)),
                short(a.from_rad(pitch)),
                short(a.from_rad(yaw)),
                a.symbol()
            );
        }
        s
    }

    fn proven_unreachable(&self, gap: f64) -> Error {
        let unit = self.chain.units.length.symbol();
        Error::Unreachable {
            target: self.describe_target(),
            message: format!(
                "no configuration within the joint limits brings the end effector within {} {unit} of it (bounded \
                 over the whole joint ranges): the target lies outside the workspace reachable within the joint limits; \
                 move it or widen the limits",
                short_sig(gap)
            ),
        }
    }

    fn unreachable(&self, starts: usize, best: Option<&Outcome>) -> Error {
        let unit = self.chain.units.length.symbol();
        let best = best.map_or_else(String::new, |b| {
            let rot = b.rotation.map_or_else(String::new, |r| format!(", rotation residual {r:.3e} rad"));
            format!("best position residual {:.3e} {unit}{rot}; ", b.position)
        });
        Error::Unreachable {
            target: self.describe_target(),
            message: format!(
                "none of {starts} starts converged within the joint limits ({best}the chain reaches at most {} {unit} \
                 from its base): the target lies outside the workspace reachable within the joint limits; move it or \
                 widen the limits",
                short(self.reach)
            ),
        }
    }

    /// One damped least-squares run from `work.q` (moved into the limits first), then polishing
    /// unless the run converged onto one of the solutions `found` before (within
    /// [`DISTINCT_TOLERANCE`]; polishing moves it by far less). Leaves the final configuration in
    /// `work.q`.
    fn run(&self, work: &mut Work, max_iterations: usize, found: &[IkSolution]) -> Outcome {
        self.clamp(&mut work.q);
        let mut e = self.error(&work.q, &mut work.full_q, &mut work.frames);
        let mut cost = 0.5 * e.norm_squared();
        self.jacobian(&work.frames, &mut work.full_jac, &mut work.jac);
        let diag = self.max_diagonal(&work.jac);
        let mut mu = (INITIAL_DAMPING * diag).max(f64::MIN_POSITIVE);
        let mut nu = 2.0;
        let mut iterations = 0;
        let mut stall_cost = cost;
        let mut converged = self.is_converged(&e);
        while !converged && iterations < max_iterations {
            iterations += 1;
            self.freeze(work, &e);
            if !self.step(work, &e, mu) {
                mu *= nu;
                nu *= 2.0;
                continue;
            }
            for ((t, &q), &h) in work.trial.iter_mut().zip(&work.q).zip(&work.step) {
                *t = q + h;
            }
            self.clamp(&mut work.trial);
            self.step_between(&work.q, &work.trial, &mut work.step);
            let moved = work.step.iter().map(|h| h * h).sum::<f64>().sqrt();
            let size = work.q.iter().map(|q| q * q).sum::<f64>().sqrt();
            if moved <= MIN_STEP * (size + MIN_STEP) {
                break;
            }
            let e_new = self.error(&work.trial, &mut work.full_trial, &mut work.trial_frames);
            let cost_new = 0.5 * e_new.norm_squared();
            let predicted = self.predicted_decrease(work, &e);
            let rho = if predicted > 0.0 { (cost - cost_new) / predicted } else { -1.0 };
            if rho > 0.0 && cost_new < cost {
                std::mem::swap(&mut work.q, &mut work.trial);
                std::mem::swap(&mut work.frames, &mut work.trial_frames);
                e = e_new;
                cost = cost_new;
                self.jacobian(&work.frames, &mut work.full_jac, &mut work.jac);
                mu *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                converged = self.is_converged(&e);
                // A run that has come this close to a solution found before converges onto it:
                // stop it, a duplicate.
                if !converged && found.iter().any(|s| self.near(&s.q, &work.q, DUPLICATE_RADIUS)) {
                    let (position, rotation) = self.residuals(&e);
                    return Outcome { cost, position, rotation, converged: true, duplicate: true, iterations };
                }
            } else {
                mu *= nu;
                nu *= 2.0;
                if mu > MAX_DAMPING * diag.max(f64::MIN_POSITIVE) {
                    break;
                }
            }
            if iterations.is_multiple_of(STALL_ITERATIONS) {
                if cost > STALL_RATIO * stall_cost {
                    break;
                }
                stall_cost = cost;
            }
        }
        if converged && found.iter().any(|s| self.same(&s.q, &work.q)) {
            let (position, rotation) = self.residuals(&e);
            return Outcome { cost, position, rotation, converged, duplicate: true, iterations };
        }
        // Polish: undamped Gauss–Newton steps, each kept only if it lowers the error.
        for _ in 0..POLISH_STEPS {
            if cost == 0.0 {
                break;
            }
            self.freeze(work, &e);
            let mu = POLISH_DAMPING * self.max_diagonal(&work.jac);
            if !self.step(work, &e, mu) {
                break;
            }
            for ((t, &q), &h) in work.trial.iter_mut().zip(&work.q).zip(&work.step) {
                *t = q + h;
            }
            self.clamp(&mut work.trial);
            let e_new = self.error(&work.trial, &mut work.full_trial, &mut work.trial_frames);
            let cost_new = 0.5 * e_new.norm_squared();
            if cost_new >= cost {
                break;
            }
            std::mem::swap(&mut work.q, &mut work.trial);
            std::mem::swap(&mut work.frames, &mut work.trial_frames);
            e = e_new;
            cost = cost_new;
            self.jacobian(&work.frames, &mut work.full_jac, &mut work.jac);
        }
        let (position, rotation) = self.residuals(&e);
        Outcome { cost, position, rotation, converged: self.is_converged(&e), duplicate: false, iterations }
    }

    /// The largest diagonal entry of `JᵀJ` over the task rows.
    fn max_diagonal(&self, jac: &Matrix6xX<f64>) -> f64 {
        jac.column_iter().map(|c| c.rows_range(self.row0..).norm_squared()).fold(0.0, f64::max)
    }

    /// The gradient `g = Jᵀe` and the joints held at a limit this step (at the limit, with the
    /// descent direction `g` pointing out of it).
    fn freeze(&self, work: &mut Work, e: &Vector6<f64>) {
        let er = e.rows_range(self.row0..);
        for (c, j) in self.dofs.iter().enumerate() {
            let g = work.jac.column(c).rows_range(self.row0..).dot(&er);
            work.gradient[c] = g;
            let q = work.q[c];
            // a revolute joint whose limits span a full turn never blocks: it turns over instead
            work.frozen[c] = j.limits.is_some_and(|(lo, hi)| {
                !(j.periodic && hi - lo >= TAU) && ((q <= lo && g < 0.0) || (q >= hi && g > 0.0))
            });
        }
    }

    /// The damped step `Δq = Jᵀ (J Jᵀ + μ I)⁻¹ e = (JᵀJ + μ I)⁻¹ Jᵀ e` over the free joints, into
    /// `work.step`, solving the smaller system. False if the system is singular.
    fn step(&self, work: &mut Work, e: &Vector6<f64>, mu: f64) -> bool {
        let r0 = self.row0;
        let m = 6 - r0;
        let n = self.dofs.len();
        let jac = &work.jac;
        let mut a = [[0.0f64; 6]; 6];
        let mut b = [0.0f64; 6];
        if m <= n {
            // task space: (J Jᵀ + μ I) y = e, Δq = Jᵀ y
            for c in (0..n).filter(|&c| !work.frozen[c]) {
                let col = jac.column(c);
                for i in 0..m {
                    let ji = col[r0 + i];
                    for (k, aik) in a[i].iter_mut().enumerate().take(i + 1) {
                        *aik += ji * col[r0 + k];
                    }
                }
            }
            for i in 0..m {
                a[i][i] += mu;
                b[i] = e[r0 + i];
            }
            if !cholesky_solve(&mut a, &mut b, m) {
                return false;
            }
            for (c, h) in work.step.iter_mut().enumerate() {
                *h = if work.frozen[c] {
                    0.0
                } else {
                    let col = jac.column(c);
                    (0..m).map(|i| col[r0 + i] * b[i]).sum()
                };
            }
        } else {
            // joint space (fewer joints than task rows): (JᵀJ + μ I) Δq = Jᵀ e
            for p in 0..n {
                if work.frozen[p] {
                    a[p][p] = 1.0;
                    continue;
                }
                let cp = jac.column(p);
                for k in (0..=p).filter(|&k| !work.frozen[k]) {
                    a[p][k] = cp.rows_range(r0..).dot(&jac.column(k).rows_range(r0..));
                }
                a[p][p] += mu;
                b[p] = work.gradient[p];
            }
            if !cholesky_solve(&mut a, &mut b, n) {
                return false;
            }
            work.step.copy_from_slice(&b[..n]);
        }
        work.step.iter().all(|h| h.is_finite())
    }

    /// The decrease `L(0) − L(h) = eᵀ(J h) − ½‖J h‖²` the linear model predicts for `work.step`.
    fn predicted_decrease(&self, work: &Work, e: &Vector6<f64>) -> f64 {
        let mut jh = Vector6::zeros();
        for (c, &h) in work.step.iter().enumerate() {
            jh.axpy(h, &work.jac.column(c), 1.0);
        }
        let (jh, er) = (jh.rows_range(self.row0..), e.rows_range(self.row0..));
        er.dot(&jh) - 0.5 * jh.norm_squared()
    }
}

/// Solves the symmetric positive definite `k×k` system `A x = b` (lower triangle of `a` read) in
/// place by Cholesky; false if a pivot is not clearly positive.
fn cholesky_solve(a: &mut [[f64; 6]; 6], b: &mut [f64; 6], k: usize) -> bool {
    match k {
        0 => true,
        1 => cholesky_solve_k::<1>(a, b),
        2 => cholesky_solve_k::<2>(a, b),
        3 => cholesky_solve_k::<3>(a, b),
        4 => cholesky_solve_k::<4>(a, b),
        5 => cholesky_solve_k::<5>(a, b),
        _ => cholesky_solve_k::<6>(a, b),
    }
}

/// [`cholesky_solve`] for a size known at compile time (unrolled loops, the same operations in
/// the same order for every size).
#[inline]
fn cholesky_solve_k<const K: usize>(a: &mut [[f64; 6]; 6], b: &mut [f64; 6]) -> bool {
    let k = K;
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(u, v)| u * v).sum::<f64>();
    let scale = (0..k).map(|i| a[i][i]).fold(0.0, f64::max);
    for j in 0..k {
        let row = a[j];
        let d = row[j] - dot(&row[..j], &row[..j]);
        if d.is_nan() || d <= PIVOT_FLOOR * scale {
            return false;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for ai in &mut a[j + 1..k] {
            ai[j] = (ai[j] - dot(&ai[..j], &row[..j])) / d;
        }
    }
    for i in 0..k {
        b[i] = (b[i] - dot(&a[i][..i], &b[..i])) / a[i][i];
    }
    for i in (0..k).rev() {
        let s: f64 = (i + 1..k).map(|p| a[p][i] * b[p]).sum();
        b[i] = (b[i] - s) / a[i][i];
    }
    true
}

/// A positive number with 3 significant digits for messages (small gaps stay readable).
fn short_sig(x: f64) -> String {
    format!("{x:.3e}")
}

/// A number with 6 significant digits for messages.
fn short(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    if s == "-0" { "0".to_owned() } else { s.to_owned() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_half_open() {
        let pi = std::f64::consts::PI;
        assert_eq!(wrap_angle(pi), pi);
        assert!((wrap_angle(-pi) - pi).abs() < 1e-15);
        assert!((wrap_angle(3.0 * pi + 0.1) - (-pi + 0.1)).abs() < 1e-12);
        assert_eq!(wrap_angle(0.0), 0.0);
    }

    #[test]
    fn cholesky_solves_spd_and_refuses_singular() {
        let mut a = [[0.0; 6]; 6];
        a[0][0] = 4.0;
        a[1][0] = 2.0;
        a[1][1] = 3.0;
        let mut b = [2.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        assert!(cholesky_solve(&mut a, &mut b, 2));
        // [[4,2],[2,3]] x = [2,1] → x = [0.5, 0]
        assert!((b[0] - 0.5).abs() < 1e-15 && b[1].abs() < 1e-15);
        let mut s = [[0.0; 6]; 6];
        s[0][0] = 1.0;
        s[1][0] = 1.0;
        s[1][1] = 1.0;
        assert!(!cholesky_solve(&mut s, &mut [1.0; 6], 2));
    }
}
