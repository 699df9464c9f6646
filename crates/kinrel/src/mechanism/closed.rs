//! Closed-chain mechanisms: a spanning tree of serial limbs from one base to tip links that are
//! rigidly joined to one platform (a Delta robot, a Stewart–Gough platform, a 3-RPS tripod, …).
//!
//! Each limb `i` is a [`Chain`] from the base to its tip link; a joint the limbs share (a trunk)
//! is one variable of the mechanism. The platform frame is the first tip's frame, `P = T₁(θ)`;
//! tip `i` sits at the fixed offset `O_i` in it (its offset at the home configuration unless
//! given), so the loop-closure equations are `T_i(θ) = T₁(θ) · O_i` for `i ≥ 2`: `6(L − 1)`
//! scalar equations in the `n` joint variables. With the actuated joints locked the mechanism is
//! exactly constrained when the passive joints number `6(L − 1)`; it then has as many degrees
//! of freedom as actuators, and as many platform coordinates can be commanded.
//!
//! The closure residual of limb `i` is the pose difference `r_i = [log(R_i (R₁R_Oᵢ)ᵀ); p_i −
//! (p₁ + R₁ p_Oᵢ)]`, and its Jacobian is the difference of the two frames' geometric Jacobians
//! referred to the same point (Tsai, "Robot Analysis", 1999, §4.6; Merlet, "Parallel Robots",
//! 2006, §3.1): limb `i`'s columns at its tip, limb 1's moved to the same point. Inverse
//! kinematics (commanded platform coordinates → every joint) and direct kinematics (actuated
//! values → platform pose) are Newton's method on these equations with continuation from the
//! home configuration, so the solution stays on the home assembly branch.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, UnitQuaternion, Vector3};

use super::chain::{Chain, Joint, JointKind};
use crate::error::{Error, Result, input, invalid};
use crate::se3::{Iso3, Twist, log_so3, rpy, rpy_angles};
use crate::units::Units;

/// The most limbs a mechanism may have (a hexapod has 6).
pub const MAX_LIMBS: usize = 16;

/// The residual a kinematic solution reaches: `1e-12 ×` the mechanism's size in its lengths, and
/// `1e-12` rad in its angles.
pub const RESIDUAL: f64 = 1e-12;

/// A coordinate of the platform pose: its position, or a roll, pitch or yaw angle
/// (`R = Rz(yaw) Ry(pitch) Rx(roll)`, the URDF order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Coordinate {
    /// x of the platform origin.
    X,
    /// y of the platform origin.
    Y,
    /// z of the platform origin.
    Z,
    /// Roll.
    Roll,
    /// Pitch.
    Pitch,
    /// Yaw.
    Yaw,
}

impl Coordinate {
    /// Every coordinate, in order.
    pub const ALL: [Self; 6] = [Self::X, Self::Y, Self::Z, Self::Roll, Self::Pitch, Self::Yaw];

    /// The name as written in a study (`x`, `y`, `z`, `roll`, `pitch`, `yaw`).
    pub fn name(self) -> &'static str {
        ["x", "y", "z", "roll", "pitch", "yaw"][self as usize]
    }

    /// Whether the coordinate is an angle.
    pub fn is_angle(self) -> bool {
        matches!(self, Self::Roll | Self::Pitch | Self::Yaw)
    }
}

impl std::str::FromStr for Coordinate {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|c| c.name() == s).ok_or_else(|| {
            input(
                format!("coordinate `{s}`"),
                format!("`{s}` is not a platform coordinate: write x, y, z, roll, pitch or yaw"),
            )
        })
    }
}

/// A commanded platform pose: the position and the roll, pitch, yaw angles (internal units); the
/// coordinates the mechanism does not command are ignored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformTarget {
    /// The platform origin.
    pub position: Vector3<f64>,
    /// Roll, pitch, yaw (radians); `None`: the home orientation.
    pub rpy: Option<[f64; 3]>,
}

/// One limb: the serial chain from the base to a tip link.
#[derive(Debug, Clone, PartialEq)]
pub struct Limb {
    /// The tip link's name (names the limb in messages).
    pub tip: String,
    /// The chain from the base to the tip.
    pub chain: Chain,
    /// The mechanism's joint index of each joint of the chain.
    pub joints: Vec<usize>,
}

/// A closed-chain mechanism (see the module documentation). Joint values are internal units.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedChain {
    /// A name for results.
    pub name: String,
    /// Units of the limbs' lengths.
    pub units: Units,
    /// The mechanism's joints (each named once, with its kind and limits; its `fixed` transform
    /// is the identity: the limbs hold the geometry).
    pub joints: Vec<Joint>,
    /// The limbs, the first one carrying the platform frame.
    pub limbs: Vec<Limb>,
    /// `O_i`: tip `i`'s frame in the platform frame (`O₁ = I`).
    pub offsets: Vec<Iso3>,
    /// The actuated joints (mechanism indices), in the order given.
    pub actuated: Vec<usize>,
    /// The passive joints (every other joint), ascending.
    pub passive: Vec<usize>,
    /// The commanded platform coordinates (as many as actuators).
    pub commanded: Vec<Coordinate>,
    /// The home configuration (an assembled one): the start of every continuation.
    pub home: Vec<f64>,
    /// A length of the mechanism's size (the largest limb reach), for residual tolerances.
    pub size: f64,
}

/// The shape of the Newton system: which joints are unknown, which equations hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Solve {
    /// Inverse kinematics: every joint unknown; closure and commanded coordinates.
    Inverse,
    /// Direct kinematics: passive joints unknown; closure only.
    Direct,
}

impl ClosedChain {
    /// Builds the mechanism from its limbs (tip link name and chain, base to tip), the actuated
    /// joints by name, the commanded coordinates, the tips' offsets in the platform frame (from
    /// the home configuration when `None`) and the home configuration (zero moved into the
    /// joint limits when `None`; one value per mechanism joint, in [`ClosedChain::joints`]
    /// order: the limbs' joints in order of first appearance).
    ///
    /// # Errors
    /// No limbs or too many; a joint name shared by limbs that is not a common trunk; an unknown
    /// or repeated actuated joint; a mechanism that is not exactly constrained (the passive
    /// joints must number `6(L − 1)`); commanded coordinates not as many as actuators; a home
    /// configuration of the wrong length, outside the limits, not assembled (given offsets) or
    /// singular.
    pub fn new(
        name: &str,
        limbs: Vec<(String, Chain)>,
        actuated: &[String],
        commanded: Vec<Coordinate>,
        offsets: Option<Vec<Iso3>>,
        home: Option<Vec<f64>>,
    ) -> Result<Self> {
        if limbs.len() < 2 {
            return Err(input(
                "platform",
                format!(
                    "a closed chain needs at least two limbs joined to the platform, found {}: list every tip link \
                     rigidly joined to the platform",
                    limbs.len()
                ),
            ));
        }
        if limbs.len() > MAX_LIMBS {
            return Err(input("platform", format!("{} limbs, more than the {MAX_LIMBS} kinrel takes", limbs.len())));
        }
        let units = limbs[0].1.units;
        let mut joints: Vec<Joint> = Vec::new();
        let mut built: Vec<Limb> = Vec::with_capacity(limbs.len());
        for (tip, chain) in limbs {
            if let Some(m) = chain.mimics.first() {
                // The closure's passive and actuated joints are each a variable: a coupled joint
                // would be a constraint the closure solver does not hold.
                return Err(input(
                    format!("joint `{}`", chain.joints[m.joint].name),
                    format!(
                        "it mimics joint `{}` (<mimic>) on the limb to `{tip}`: closed chains do not take coupled \
                         joints; make it a joint of its own (remove <mimic>) or `fixed` at its value",
                        chain.joints[m.master].name
                    ),
                ));
            }
            let mut idx = Vec::with_capacity(chain.dof());
            for (a, j) in chain.joints.iter().enumerate() {
                if let Some(g) = joints.iter().position(|k| k.name == j.name) {
                    // A shared joint must be part of a common trunk: the same joints before it.
                    let trunk_ok = built.iter().any(|l: &Limb| {
                        l.joints.get(a) == Some(&g) && l.joints[..a] == idx[..] && l.chain.joints[a] == *j
                    });
                    if !trunk_ok {
                        return Err(input(
                            format!("joint `{}`", j.name),
                            format!(
                                "it is on the limbs to `{tip}` and another tip but not on a common trunk from the \
                                 base: give the joints of different limbs different names"
                            ),
                        ));
                    }
                    idx.push(g);
                } else {
                    joints.push(Joint { fixed: Iso3::identity(), ..j.clone() });
                    idx.push(joints.len() - 1);
                }
            }
            built.push(Limb { tip, chain, joints: idx });
        }
        if joints.len() > 4 * super::chain::MAX_JOINTS {
            return Err(input("joints", format!("{} joints, more than the {} kinrel takes", joints.len(), 4 * 64)));
        }
        let names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
        let mut act = Vec::with_capacity(actuated.len());
        for a in actuated {
            let Some(g) = joints.iter().position(|j| &j.name == a) else {
                return Err(input(
                    format!("actuated joint `{a}`"),
                    format!("no limb has a joint `{a}`; the limbs' joints are {names:?}"),
                ));
            };
            if act.contains(&g) {
                return Err(input(format!("actuated joint `{a}`"), "it is named twice"));
            }
            act.push(g);
        }
        let passive: Vec<usize> = (0..joints.len()).filter(|g| !act.contains(g)).collect();
        let equations = 6 * (built.len() - 1);
        if passive.len() != equations {
            let how = if passive.len() < equations {
                format!(
                    "over-constrained: its {} limbs give {equations} closure equations for {} passive joints, so \
                     its joints' errors cannot all be absorbed and the closure linearisation has no unique \
                     solution (a planar or a lower-mobility mechanism written in 3-D, e.g. the fuzzy paper's \
                     CPM); analyse it with `model = \"paper\"` (identical limbs, Eqs. 10–11), or write the joints \
                     that make it exactly constrained",
                    built.len(),
                    passive.len()
                )
            } else {
                format!(
                    "under-constrained: with the {} actuated joints locked it still moves ({} passive joints for \
                     {equations} closure equations): actuate {} more joints, or join more tips to the platform",
                    act.len(),
                    passive.len(),
                    passive.len() - equations
                )
            };
            return Err(input("mechanism", format!("the mechanism is {how}")));
        }
        if commanded.len() != act.len() || commanded.is_empty() {
            return Err(input(
                "commanded",
                format!(
                    "{} commanded coordinates for {} actuated joints: command as many platform coordinates as there \
                     are actuators (\"translation\" for 3, \"pose\" for 6, or a list of x, y, z, roll, pitch, yaw)",
                    commanded.len(),
                    act.len()
                ),
            ));
        }
        let mut sorted = commanded.clone();
        sorted.sort();
        sorted.dedup();
        if sorted.len() != commanded.len() {
            return Err(input("commanded", "a coordinate is named twice"));
        }
        let size = built.iter().map(|l| l.chain.reach()).fold(f64::MIN_POSITIVE, f64::max);
        let home = match home {
            Some(h) => {
                if h.len() != joints.len() {
                    return Err(Error::JointCount { expected: joints.len(), found: h.len() });
                }
                h
            }
            None => joints.iter().map(|j| j.limits.map_or(0.0, |(lo, hi)| 0.0f64.clamp(lo, hi))).collect(),
        };
        let mut mech = Self {
            name: name.to_owned(),
            units,
            joints,
            limbs: built,
            offsets: Vec::new(),
            actuated: act,
            passive,
            commanded,
            home: home.clone(),
            size,
        };
        mech.check_configuration(&home)?;
        let tips = mech.tip_poses(&home);
        mech.offsets = match offsets {
            Some(o) => {
                if o.len() != mech.limbs.len() {
                    return Err(input(
                        "offsets",
                        format!("{} offsets for {} platform tips: give one per tip", o.len(), mech.limbs.len()),
                    ));
                }
                o
            }
            None => tips.iter().map(|t| tips[0].inverse() * t).collect(),
        };
        let r = mech.closure_residual(&home);
        let worst = mech.worst_limb(&r);
        if let Some((i, e)) = worst.filter(|&(_, e)| e > 1e-9) {
            return Err(input(
                "home",
                format!(
                    "the mechanism is not assembled at its home configuration: tip `{}` is {e:.3e} (scaled) away from \
                     where the platform puts it; give a home configuration where every tip meets the platform, or \
                     leave `offsets` out to take them from the home configuration",
                    mech.limbs[i].tip
                ),
            ));
        }
        let (_, k) = mech.system(&home, Solve::Direct, None);
        let sigma = scaled_singular_values(&k, mech.size, &mech.passive, &mech.joints, mech.limbs.len() - 1);
        if sigma.last().copied().unwrap_or(0.0) <= 1e-9 * sigma.first().copied().unwrap_or(1.0) {
            return Err(Error::Singular {
                message: format!(
                    "the closure of `{}` is singular at its home configuration (its passive joints cannot hold the \
                     platform): check the joint axes, or give a home configuration away from the singularity",
                    mech.name
                ),
            });
        }
        Ok(mech)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// A chain with the mechanism's joints (names, kinds, limits; no geometry), for the inputs'
    /// builder and unit conversions.
    pub fn joint_table(&self) -> Chain {
        // First appearance of each name, in limb order (a set keeps this linear: a Stewart
        // platform's limbs have ~100 parameters).
        let mut seen = std::collections::HashSet::with_capacity_and_hasher(64, Fnv::default());
        let mut link_parameters = Vec::new();
        for l in &self.limbs {
            for p in &l.chain.link_parameters {
                if seen.insert(p.name.as_str()) {
                    link_parameters.push(p.clone());
                }
            }
        }
        Chain {
            name: self.name.clone(),
            units: self.units,
            base: Iso3::identity(),
            joints: self.joints.clone(),
            tool: Iso3::identity(),
            link_parameters,
            mimics: Vec::new(),
        }
    }

    /// Limb `i`'s joint values out of the mechanism's configuration `theta`.
    pub fn limb_q(&self, i: usize, theta: &[f64]) -> Vec<f64> {
        self.limbs[i].joints.iter().map(|&g| theta[g]).collect()
    }

    /// Every tip's pose at `theta`.
    pub fn tip_poses(&self, theta: &[f64]) -> Vec<Iso3> {
        (0..self.limbs.len()).map(|i| self.limbs[i].chain.pose(&self.limb_q(i, theta))).collect()
    }

    /// The platform pose at an assembled configuration: the first tip's frame.
    pub fn platform_pose(&self, theta: &[f64]) -> Iso3 {
        self.limbs[0].chain.pose(&self.limb_q(0, theta))
    }

    /// The platform's roll, pitch and yaw at `theta`.
    pub fn platform_rpy(&self, theta: &[f64]) -> [f64; 3] {
        rpy_angles(&self.platform_pose(theta).rotation)
    }

    /// Checks a configuration: one finite value per joint, inside the limits.
    ///
    /// # Errors
    /// [`Error::JointCount`], a non-finite value, or a value outside its joint's limits (named).
    pub fn check_configuration(&self, theta: &[f64]) -> Result<()> {
        if theta.len() != self.dof() {
            return Err(Error::JointCount { expected: self.dof(), found: theta.len() });
        }
        for (j, &v) in self.joints.iter().zip(theta) {
            if !v.is_finite() {
                return Err(input(format!("joint `{}`", j.name), "joint values must be finite numbers"));
            }
            if let Some((lo, hi)) = j.limits {
                let tol = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
                if v < lo - tol || v > hi + tol {
                    let f = |x: f64| match j.kind {
                        JointKind::Revolute => self.units.angle.from_rad(x),
                        JointKind::Prismatic => x,
                    };
                    return Err(input(
                        format!("joint `{}`", j.name),
                        format!("its value {} is outside its limits [{}, {}] (file units)", f(v), f(lo), f(hi)),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The closure residuals `r_i` (`i ≥ 2`, six rows each: rotation vector, then translation).
    pub fn closure_residual(&self, theta: &[f64]) -> DVector<f64> {
        let tips = self.tip_poses(theta);
        let mut r = DVector::zeros(6 * (self.limbs.len() - 1));
        for i in 1..self.limbs.len() {
            let want = tips[0] * self.offsets[i];
            let d = residual_twist(&tips[i], &want);
            r.fixed_rows_mut::<6>(6 * (i - 1)).copy_from(&d);
        }
        r
    }

    /// The limb whose residual is the largest, with its size (lengths scaled by the mechanism's
    /// size), if the mechanism has closure residuals.
    fn worst_limb(&self, r: &DVector<f64>) -> Option<(usize, f64)> {
        (1..self.limbs.len())
            .map(|i| {
                let b = r.fixed_rows::<6>(6 * (i - 1));
                let e = (0..6).map(|k| if k < 3 { b[k].abs() } else { b[k].abs() / self.size }).fold(0.0, f64::max);
                (i, e)
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The geometric Jacobian of every limb at `theta` (6 × limb joints, at the limb's tip).
    fn limb_jacobians(&self, theta: &[f64]) -> Vec<Matrix6xX<f64>> {
        (0..self.limbs.len()).map(|i| self.limbs[i].chain.jacobian(&self.limb_q(i, theta))).collect()
    }

    /// The Newton system at `theta`: residual and Jacobian. Unknowns: every joint (inverse) or the
    /// passive joints (direct), in mechanism order; equations: the closure residuals, then (inverse)
    /// the commanded coordinates' residuals against `target`.
    fn system(&self, theta: &[f64], kind: Solve, target: Option<&Goal>) -> (DVector<f64>, DMatrix<f64>) {
        let (tips, jacs): (Vec<Iso3>, Vec<Matrix6xX<f64>>) =
            (0..self.limbs.len()).map(|i| pose_and_jacobian(&self.limbs[i].chain, &self.limb_q(i, theta))).unzip();
        let unknown: Vec<Option<usize>> = match kind {
            Solve::Inverse => (0..self.dof()).map(Some).collect(),
            Solve::Direct => {
                let mut u = vec![None; self.dof()];
                for (k, &g) in self.passive.iter().enumerate() {
                    u[g] = Some(k);
                }
                u
            }
        };
        let cols = match kind {
            Solve::Inverse => self.dof(),
            Solve::Direct => self.passive.len(),
        };
        let closure_rows = 6 * (self.limbs.len() - 1);
        let rows = closure_rows + if kind == Solve::Inverse { self.commanded.len() } else { 0 };
        let mut f = DVector::zeros(rows);
        let mut jac = DMatrix::zeros(rows, cols);
        let p1 = tips[0].translation.vector;
        for i in 1..self.limbs.len() {
            let want = tips[0] * self.offsets[i];
            let r0 = 6 * (i - 1);
            f.fixed_rows_mut::<6>(r0).copy_from(&residual_twist(&tips[i], &want));
            for (a, &g) in self.limbs[i].joints.iter().enumerate() {
                if let Some(c) = unknown[g] {
                    for k in 0..6 {
                        jac[(r0 + k, c)] += jacs[i][(k, a)];
                    }
                }
            }
            let d = want.translation.vector - p1;
            for (a, &g) in self.limbs[0].joints.iter().enumerate() {
                if let Some(c) = unknown[g] {
                    let col = move_twist(&jacs[0].column(a).into_owned(), &d);
                    for k in 0..6 {
                        jac[(r0 + k, c)] -= col[k];
                    }
                }
            }
        }
        if let (Solve::Inverse, Some(goal)) = (kind, target) {
            let (fc, rows_c) = self.commanded_rows(&tips[0], &jacs[0], goal);
            for (k, (v, row)) in fc.iter().zip(rows_c).enumerate() {
                f[closure_rows + k] = *v;
                for (a, &g) in self.limbs[0].joints.iter().enumerate() {
                    jac[(closure_rows + k, g)] = row[a];
                }
            }
        }
        (f, jac)
    }

    /// The commanded coordinates' residuals at the platform pose `p` (limb 1's Jacobian `j1`),
    /// and their derivative rows with respect to limb 1's joints.
    fn commanded_rows(&self, p: &Iso3, j1: &Matrix6xX<f64>, goal: &Goal) -> (Vec<f64>, Vec<Vec<f64>>) {
        let n1 = j1.ncols();
        let mut f = Vec::with_capacity(self.commanded.len());
        let mut rows = Vec::with_capacity(self.commanded.len());
        let all_angles = self.commanded.iter().filter(|c| c.is_angle()).count() == 3;
        let rot = p.rotation.to_rotation_matrix().into_inner();
        let dlog = all_angles.then(|| log_so3(&(rot * goal.rotation.to_rotation_matrix().into_inner().transpose())));
        let (r, pi, y) = p.rotation.euler_angles();
        let e_inv = rpy_rate_inverse(r, pi, y);
        for c in &self.commanded {
            let k = *c as usize;
            if k < 3 {
                f.push(p.translation.vector[k] - goal.position[k]);
                rows.push((0..n1).map(|a| j1[(3 + k, a)]).collect());
            } else if let Some(d) = dlog {
                f.push(d[k - 3]);
                rows.push((0..n1).map(|a| j1[(k - 3, a)]).collect());
            } else {
                let now = [r, pi, y][k - 3];
                f.push(wrap(now - goal.rpy[k - 3]));
                let e = e_inv.map_or([0.0; 3], |m| [m[(k - 3, 0)], m[(k - 3, 1)], m[(k - 3, 2)]]);
                rows.push((0..n1).map(|a| e[0] * j1[(0, a)] + e[1] * j1[(1, a)] + e[2] * j1[(2, a)]).collect());
            }
        }
        (f, rows)
    }

    /// The largest scaled residual (lengths divided by the mechanism's size).
    fn scaled_norm(&self, f: &DVector<f64>, kind: Solve) -> f64 {
        let closure = 6 * (self.limbs.len() - 1);
        f.iter()
            .enumerate()
            .map(|(k, v)| {
                let length = if k < closure {
                    k % 6 >= 3
                } else {
                    kind == Solve::Inverse && !self.commanded[k - closure].is_angle()
                };
                if length { v.abs() / self.size } else { v.abs() }
            })
            .fold(0.0, f64::max)
    }

    /// Newton's method on the system from `theta` (changed in place) to the scaled residual `tol`.
    fn newton(&self, theta: &mut [f64], kind: Solve, goal: Option<&Goal>, tol: f64) -> std::result::Result<f64, f64> {
        // From a converged neighbour Newton converges in a few steps; more means the step
        // crosses a singularity or leaves the workspace, and the continuation halves it.
        let max_iterations = if tol > RESIDUAL { 12 } else { 25 };
        let unknowns: Vec<usize> = match kind {
            Solve::Inverse => (0..self.dof()).collect(),
            Solve::Direct => self.passive.clone(),
        };
        let (mut f, mut jac) = self.system(theta, kind, goal);
        let mut norm = self.scaled_norm(&f, kind);
        for _ in 0..max_iterations {
            if norm <= tol {
                return Ok(norm);
            }
            let Some(step) = solve_square(&jac, &f) else { return Err(norm) };
            if step.iter().any(|v| !v.is_finite()) {
                return Err(norm);
            }
            // Backtracking on the scaled residual: a full step unless it makes things worse.
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..8 {
                let mut trial = theta.to_vec();
                for (k, &g) in unknowns.iter().enumerate() {
                    trial[g] += t * step[k];
                }
                let (f2, j2) = self.system(&trial, kind, goal);
                let n2 = self.scaled_norm(&f2, kind);
                if n2.is_finite() && (n2 < norm || n2 <= tol) {
                    theta.copy_from_slice(&trial);
                    (f, jac, norm) = (f2, j2, n2);
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                return Err(norm);
            }
        }
        if norm <= tol { Ok(norm) } else { Err(norm) }
    }

    /// Whether an angle of the platform (roll, pitch or yaw) is among the commanded coordinates.
    #[must_use]
    pub fn commands_orientation(&self) -> bool {
        self.commanded.iter().any(|c| c.is_angle())
    }

    /// The commanded coordinates' values at `theta`.
    fn goal_at(&self, theta: &[f64]) -> Goal {
        let p = self.platform_pose(theta);
        Goal { position: p.translation.vector, rotation: p.rotation, rpy: rpy_angles(&p.rotation) }
    }

    /// Inverse kinematics: every joint's value with the platform at `target`'s commanded
    /// coordinates, by Newton's method with continuation from `start` (the home configuration
    /// when `None`, or a neighbouring solution of a path or map row), so the solution stays on
    /// its assembly branch; residual ≤ [`RESIDUAL`].
    ///
    /// # Errors
    /// [`Error::Unreachable`] naming the limb that cannot close (out of reach, or a singularity on
    /// the way), or a solution outside a joint's limits (named).
    pub fn inverse(&self, target: &PlatformTarget, start: Option<&[f64]>) -> Result<Vec<f64>> {
        if target.rpy.is_some() && !self.commands_orientation() {
            return Err(invalid(
                "orientation",
                format!(
                    "the mechanism commands {} only: its platform's orientation is what the mechanism makes it; \
                     leave the orientation out (or command angles in `[parallel] commanded`)",
                    self.commanded.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        if let Some(a) = target.rpy.filter(|a| a.iter().any(|v| !v.is_finite())) {
            return Err(invalid("orientation", format!("roll, pitch, yaw must be finite, found {a:?}")));
        }
        let mut theta = start.map_or_else(|| self.home.clone(), <[f64]>::to_vec);
        let from = self.goal_at(&theta);
        let rotation = match target.rpy {
            Some([r, p, y]) => rpy(r, p, y),
            None => self.goal_at(&self.home).rotation,
        };
        let to = Goal { position: target.position, rotation, rpy: rpy_angles(&rotation) };
        let describe = || {
            let p = target.position;
            format!("platform position [{}, {}, {}]", p.x, p.y, p.z)
        };
        // A bound first: tip i lies within |O_i| of the platform origin and within its chain's
        // reach of its base (most unreachable nodes of a map are decided here).
        if self.commanded.iter().filter(|c| !c.is_angle()).count() == 3 {
            for (l, o) in self.limbs.iter().zip(&self.offsets) {
                let bounded = l.chain.joints.iter().all(|j| j.kind == JointKind::Revolute || j.limits.is_some());
                let d = (target.position - l.chain.base.translation.vector).norm() - o.translation.vector.norm();
                if bounded && d > l.chain.reach() * (1.0 + 1e-9) {
                    return Err(Error::Unreachable {
                        target: describe(),
                        message: format!(
                            "the limb to `{}` reaches at most {} from its base, and the target puts its tip {d} away",
                            l.tip,
                            l.chain.reach()
                        ),
                    });
                }
            }
        }
        self.continue_to(&mut theta, Solve::Inverse, &from, &to)
            .map_err(|(i, e)| Error::Unreachable { target: describe(), message: self.failure_message(i, e) })?;
        self.check_configuration(&theta)
            .map_err(|e| Error::Unreachable { target: describe(), message: e.to_string() })?;
        Ok(theta)
    }

    /// Direct kinematics: the configuration with the actuated joints at `actuated` (in
    /// [`ClosedChain::actuated`] order, internal units), by Newton's method on the closure with
    /// continuation from `start` (home when `None`).
    ///
    /// # Errors
    /// A wrong number of values, or a closure that cannot be solved (named limb).
    pub fn direct(&self, actuated: &[f64], start: Option<&[f64]>) -> Result<Vec<f64>> {
        if actuated.len() != self.actuated.len() {
            return Err(Error::JointCount { expected: self.actuated.len(), found: actuated.len() });
        }
        let mut theta = start.map_or_else(|| self.home.clone(), <[f64]>::to_vec);
        let q0: Vec<f64> = self.actuated.iter().map(|&g| theta[g]).collect();
        let span = actuated.iter().zip(&q0).zip(&self.actuated).fold(0.0f64, |m, ((a, b), &g)| {
            let scale = if self.joints[g].kind == JointKind::Prismatic { self.size } else { 1.0 };
            m.max((a - b).abs() / scale)
        });
        let steps = ((span / 0.05).ceil() as usize).clamp(1, 400);
        for s in 1..=steps {
            let t = s as f64 / steps as f64;
            for (k, &g) in self.actuated.iter().enumerate() {
                theta[g] = q0[k] + t * (actuated[k] - q0[k]);
            }
            let tol = if s == steps { RESIDUAL } else { 1e-8 };
            if let Err(e) = self.newton(&mut theta, Solve::Direct, None, tol) {
                let f = self.closure_residual(&theta);
                let i = self.worst_limb(&f).map_or(1, |w| w.0);
                return Err(Error::NotConverged {
                    what: "direct kinematics".into(),
                    message: self.failure_message(i, e),
                });
            }
        }
        self.check_configuration(&theta)?;
        Ok(theta)
    }

    fn failure_message(&self, limb: usize, residual: f64) -> String {
        format!(
            "the limb to `{}` cannot close (scaled residual {residual:.3e}): the pose is out of its reach or past a \
             singularity on the way from the home configuration",
            self.limbs[limb].tip
        )
    }

    /// Continuation from `from` to `to` in steps of at most 5 % of the size or 0.1 rad; on a failed
    /// step the step is halved (down to 1/64 of it). Returns the limb and residual of a failure.
    fn continue_to(
        &self,
        theta: &mut Vec<f64>,
        kind: Solve,
        from: &Goal,
        to: &Goal,
    ) -> std::result::Result<(), (usize, f64)> {
        let dp = (to.position - from.position).norm() / self.size;
        let dr = (to.rotation * from.rotation.inverse()).angle();
        let mut steps = ((dp / 0.05).max(dr / 0.1).ceil() as usize).clamp(1, 400);
        let mut done = 0.0f64;
        let mut halvings = 0;
        // The solution at the step before `done`: the next step starts from the secant through
        // the last two (an Euler predictor, Allgower & Georg 1990, §2.2: its error is of the second
        // order in the step, so Newton's corrector needs fewer iterations).
        let mut previous: Option<(f64, Vec<f64>)> = None;
        while done < 1.0 {
            let t = (done + 1.0 / steps as f64).min(1.0);
            let goal = from.lerp(to, t);
            let tol = if t >= 1.0 { RESIDUAL } else { 1e-8 };
            let mut trial = theta.clone();
            if let Some((tp, p)) = &previous {
                let f = (t - done) / (done - tp);
                for (v, (a, b)) in trial.iter_mut().zip(theta.iter().zip(p)) {
                    *v = a + (a - b) * f;
                }
            }
            match self.newton(&mut trial, kind, Some(&goal), tol) {
                Ok(_) => {
                    previous = Some((done, std::mem::replace(theta, trial)));
                    done = t;
                }
                Err(e) => {
                    halvings += 1;
                    if halvings > 6 {
                        let (f, _) = self.system(&trial, kind, Some(&goal));
                        let closure = f.rows(0, 6 * (self.limbs.len() - 1)).into_owned();
                        let limb = self.worst_limb(&closure).filter(|w| w.1 > 1e-9).map_or(0, |w| w.0);
                        return Err((limb, e));
                    }
                    steps *= 2;
                }
            }
        }
        Ok(())
    }

    /// The Jacobian of the closure with respect to the passive joints at `theta` (rows as
    /// [`ClosedChain::closure_residual`], columns in [`ClosedChain::passive`] order).
    pub fn passive_jacobian(&self, theta: &[f64]) -> DMatrix<f64> {
        self.system(theta, Solve::Direct, None).1
    }

    /// The closure matrix `A` at `theta`: rows by limb (six each), columns the platform twist
    /// `δX` (six, at the platform origin) then the passive joints in [`ClosedChain::passive`]
    /// order; limb `i`'s rows say `δX − J_i,pass δθ_pass = (the twist limb i's other motions give
    /// its tip, at the platform origin)` (docs/theory.md, "Closed chains").
    pub fn closure_matrix(&self, theta: &[f64]) -> DMatrix<f64> {
        let l = self.limbs.len();
        let np = self.passive.len();
        let mut a = DMatrix::zeros(6 * l, 6 + np);
        let pp = self.platform_pose(theta).translation.vector;
        for (i, limb) in self.limbs.iter().enumerate() {
            let (tip, jac) = pose_and_jacobian(&limb.chain, &self.limb_q(i, theta));
            let d = pp - tip.translation.vector;
            for k in 0..6 {
                a[(6 * i + k, k)] = 1.0;
            }
            for (c, &g) in limb.joints.iter().enumerate() {
                if let Some(col) = self.passive.iter().position(|&h| h == g) {
                    let t = move_twist(&jac.column(c).into_owned(), &d);
                    for k in 0..6 {
                        a[(6 * i + k, 6 + col)] -= t[k];
                    }
                }
            }
        }
        a
    }

    /// The platform twist per unit motion of each actuator (6 × actuators, at the platform
    /// origin): the closure solved with the actuator's joint twist on every limb it is on.
    ///
    /// # Errors
    /// [`Error::Singular`] where the closure cannot be solved.
    pub fn actuation_jacobian(&self, theta: &[f64]) -> Result<Matrix6xX<f64>> {
        let a = self.closure_matrix(theta).lu();
        let pp = self.platform_pose(theta).translation.vector;
        let mut out = Matrix6xX::zeros(self.actuated.len());
        let jacs = self.limb_jacobians(theta);
        for (k, &g) in self.actuated.iter().enumerate() {
            let mut rhs = DVector::zeros(6 * self.limbs.len());
            for (i, limb) in self.limbs.iter().enumerate() {
                if let Some(c) = limb.joints.iter().position(|&h| h == g) {
                    let p = limb.chain.pose(&self.limb_q(i, theta)).translation.vector;
                    let t = move_twist(&jacs[i].column(c).into_owned(), &(pp - p));
                    rhs.fixed_rows_mut::<6>(6 * i).copy_from(&t);
                }
            }
            let z = a.solve(&rhs).ok_or_else(|| Error::Singular {
                message: format!(
                    "the closure of `{}` cannot be solved here: pick a pose away from the singularity",
                    self.name
                ),
            })?;
            out.set_column(k, &z.fixed_rows::<6>(0));
        }
        Ok(out)
    }

    /// Condition number, local dexterity `1/κ` and manipulability of the translational rows of
    /// [`ClosedChain::actuation_jacobian`] (the platform's translation per actuator motion; 0 and
    /// ∞ at a singularity), as [`Chain::dexterity`] gives them for serial robots.
    pub fn dexterity(&self, theta: &[f64]) -> super::chain::Dexterity {
        let singular = super::chain::Dexterity {
            jacobian: super::chain::JacobianKind::Translational,
            condition_number: f64::INFINITY,
            dexterity: 0.0,
            manipulability: 0.0,
        };
        let Ok(j) = self.actuation_jacobian(theta) else { return singular };
        let m = DMatrix::from_fn(3, j.ncols(), |r, c| j[(3 + r, c)]);
        let mut s: Vec<f64> = m.singular_values().iter().copied().collect();
        s.sort_by(|a, b| b.total_cmp(a));
        s.resize(3, 0.0);
        if s[0] <= 0.0 || s[2] <= s[0] * 1e-14 {
            return singular;
        }
        super::chain::Dexterity {
            condition_number: s[0] / s[2],
            dexterity: s[2] / s[0],
            manipulability: s.iter().product(),
            ..singular
        }
    }

    /// The condition number of the closure's passive Jacobian at `theta`, with lengths measured
    /// in the mechanism's size (∞ at a singularity).
    pub fn closure_condition(&self, theta: &[f64]) -> f64 {
        let k = self.passive_jacobian(theta);
        let s = scaled_singular_values(&k, self.size, &self.passive, &self.joints, self.limbs.len() - 1);
        match (s.first(), s.last()) {
            (Some(&max), Some(&min)) if min > 0.0 => max / min,
            _ => f64::INFINITY,
        }
    }
}

/// A goal of the continuation: position, rotation and the roll, pitch, yaw of the rotation.
#[derive(Debug, Clone, Copy)]
struct Goal {
    position: Vector3<f64>,
    rotation: UnitQuaternion<f64>,
    rpy: [f64; 3],
}

impl Goal {
    fn lerp(&self, to: &Self, t: f64) -> Self {
        let rotation = self.rotation.try_slerp(&to.rotation, t, 1e-12).unwrap_or(to.rotation);
        let rpy: [f64; 3] = std::array::from_fn(|k| self.rpy[k] + t * wrap(to.rpy[k] - self.rpy[k]));
        Self { position: self.position + t * (to.position - self.position), rotation, rpy }
    }
}

/// An angle wrapped into (−π, π].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a - t * (a / t).round();
    if w <= -std::f64::consts::PI { w + t } else { w }
}

/// `E⁻¹` with `[ṙ, ṗ, ẏ] = E⁻¹ ω` for `R = Rz(y) Ry(p) Rx(r)` (`None` at pitch ±90°).
fn rpy_rate_inverse(_r: f64, p: f64, y: f64) -> Option<Matrix3<f64>> {
    let (sy, cy) = y.sin_cos();
    let (sp, cp) = p.sin_cos();
    // ω = ẏ e_z + ṗ Rz(y) e_y + ṙ Rz(y) Ry(p) e_x
    let e = Matrix3::new(cy * cp, -sy, 0.0, sy * cp, cy, 0.0, -sp, 0.0, 1.0);
    e.try_inverse()
}

/// The FNV-1a hash (Fowler, Noll & Vo), for the short names of [`ClosedChain::joint_table`].
#[derive(Debug, Clone, Copy)]
struct FnvHasher(u64);

impl std::hash::Hasher for FnvHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }
}

impl Default for FnvHasher {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

type Fnv = std::hash::BuildHasherDefault<FnvHasher>;

/// A chain's end-effector pose and geometric Jacobian ([`Chain::pose`], [`Chain::jacobian`])
/// from one pass over its joints.
fn pose_and_jacobian(chain: &Chain, q: &[f64]) -> (Iso3, Matrix6xX<f64>) {
    let mut jac = Matrix6xX::zeros(q.len());
    let mut t = chain.base;
    for (c, (j, &v)) in chain.joints.iter().zip(q).enumerate() {
        t *= j.transform(v);
        let z = t.rotation * Vector3::z();
        let mut col = jac.column_mut(c);
        col.fixed_rows_mut::<3>(0).copy_from(&z);
        col.fixed_rows_mut::<3>(3).copy_from(&t.translation.vector);
    }
    let tip = t * chain.tool;
    let pe = tip.translation.vector;
    for (c, j) in chain.joints.iter().enumerate() {
        let mut col = jac.column_mut(c);
        let z = Vector3::new(col[0], col[1], col[2]);
        let p = Vector3::new(col[3], col[4], col[5]);
        match j.kind {
            JointKind::Revolute => col.fixed_rows_mut::<3>(3).copy_from(&z.cross(&(pe - p))),
            JointKind::Prismatic => {
                col.fixed_rows_mut::<3>(3).copy_from(&z);
                col.fixed_rows_mut::<3>(0).fill(0.0);
            }
        }
    }
    (tip, jac)
}

/// The Newton step `−A⁻¹ f` of a square system by Gaussian elimination with partial pivoting
/// (Golub & Van Loan 2013, Alg. 3.4.1) on a row-major copy; `None` at a zero pivot.
fn solve_square(a: &DMatrix<f64>, f: &DVector<f64>) -> Option<DVector<f64>> {
    let n = a.nrows();
    if a.ncols() != n || f.len() != n {
        return a.clone().lu().solve(&(-f));
    }
    // Rows of [A | −f].
    let w = n + 1;
    let mut m = vec![0.0; n * w];
    for r in 0..n {
        for c in 0..n {
            m[r * w + c] = a[(r, c)];
        }
        m[r * w + n] = -f[r];
    }
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| m[i * w + k].abs().total_cmp(&m[j * w + k].abs()))?;
        if m[p * w + k] == 0.0 {
            return None;
        }
        if p != k {
            for c in k..w {
                m.swap(k * w + c, p * w + c);
            }
        }
        let (top, rest) = m.split_at_mut((k + 1) * w);
        let pivot = &top[k * w..];
        for row in rest.chunks_exact_mut(w) {
            let l = row[k] / pivot[k];
            if l != 0.0 {
                for c in k..w {
                    row[c] -= l * pivot[c];
                }
            }
        }
    }
    let mut x = DVector::zeros(n);
    for k in (0..n).rev() {
        let row = &m[k * w..(k + 1) * w];
        let s = ((k + 1)..n).fold(row[n], |s, c| s - row[c] * x[c]);
        x[k] = s / row[k];
    }
    Some(x)
}

/// The twist of `actual` against `wanted` (rotation vector, then the difference of origins).
pub fn residual_twist(actual: &Iso3, wanted: &Iso3) -> Twist {
    let ra = actual.rotation.to_rotation_matrix().into_inner();
    let rw = wanted.rotation.to_rotation_matrix().into_inner();
    let w = log_so3(&(ra * rw.transpose()));
    let d = actual.translation.vector - wanted.translation.vector;
    Twist::new(w.x, w.y, w.z, d.x, d.y, d.z)
}

/// A twist `[ω; v]` whose `v` is the velocity of a point, moved to the point `d` further on:
/// `[ω; v + ω × d]`.
pub fn move_twist(t: &Twist, d: &Vector3<f64>) -> Twist {
    let w = Vector3::new(t[0], t[1], t[2]);
    let v = Vector3::new(t[3], t[4], t[5]) + w.cross(d);
    Twist::new(w.x, w.y, w.z, v.x, v.y, v.z)
}

/// The singular values (largest first) of a closure Jacobian with its length rows divided by
/// `size` and its prismatic columns multiplied by it, so that the condition does not depend on
/// the length unit.
fn scaled_singular_values(k: &DMatrix<f64>, size: f64, cols: &[usize], joints: &[Joint], blocks: usize) -> Vec<f64> {
    let mut m = k.clone();
    for b in 0..blocks {
        for r in 3..6 {
            m.row_mut(6 * b + r).scale_mut(1.0 / size);
        }
    }
    for (c, &g) in cols.iter().enumerate() {
        if joints[g].kind == JointKind::Prismatic {
            m.column_mut(c).scale_mut(size);
        }
    }
    let mut s: Vec<f64> = m.singular_values().iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_elimination_solves_as_lu() {
        // Reference: nalgebra's LU solve; tolerance 1e-12 relative to the solution, on systems
        // of order 1 to 36 (a closure's Newton systems), one needing row exchanges at every step.
        let mut seed = 11u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [1, 2, 6, 15, 36] {
            let a = DMatrix::from_fn(n, n, |r, c| next() + if r == c { 0.1 } else { 0.0 });
            let f = DVector::from_fn(n, |_, _| next());
            let want = a.clone().lu().solve(&(-&f)).unwrap();
            let got = solve_square(&a, &f).unwrap();
            assert!((&got - &want).amax() <= 1e-12 * want.amax(), "order {n}");
        }
        let p = DMatrix::from_fn(5, 5, |r, c| if c == (r + 1) % 5 { 1.0 + r as f64 } else { 0.0 });
        let f = DVector::from_fn(5, |r, _| r as f64);
        let got = solve_square(&p, &f).unwrap();
        assert!((&p * &got + &f).amax() <= 1e-15);
        assert!(solve_square(&DMatrix::zeros(3, 3), &DVector::zeros(3)).is_none());
    }
}
