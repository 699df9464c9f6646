//! Pose-error models of a closed-chain mechanism ([`ClosedChain`]) by its loop closure.
//!
//! **Linear.** With the actuated joints held, limb `i`'s tip — rigidly joined to the platform —
//! moves with the platform twist `δX` (base frame, at the platform origin):
//! `δX = J_i,pass δθ_i + E_i(x)`, where `J_i,pass` holds the limb's passive joint twists and
//! `E_i` the twist its errors give its tip with every joint held (clearance screws in each
//! joint's frame right after its motion, actuator errors, origin tolerances: the serial model of
//! [`super::linear`], fuzzy paper Eqs. 6–9, moved to the platform origin). Stacked over the limbs
//! this is `A [δX; δθ_pass] = [E_1; …; E_L]` with `A = [I₆, −J_i,pass]` by rows; an exactly
//! constrained mechanism makes `A` square, and `δX = Σ_i C_i E_i(x)` with `C_i` the first six rows
//! of `A⁻¹`, block `i`. The result is a [`LinearModel`] (a constant, a column per joint or link
//! error and a 6×6 map per clearance), so every method of serial chains applies — the certified
//! fuzzy maximum included (a sum of per-joint linear images of the clearance sets).
//!
//! **Exact.** Every limb's forward kinematics with the errors inserted exactly
//! ([`ExactModel`]: `exp(ξ)` after each joint, actuated values `q + Δq`) and the passive joints
//! corrected by `δθ`: the closure `T_i′ = T₁′ O_i` (`i ≥ 2`) is solved for `δθ` by Newton's
//! method with the closure Jacobian at the nominal pose (a chord iteration: the perturbation is
//! small; its inverse applied as a product), refreshed when progress stalls, to a scaled
//! residual of 1e-14. Each limb's perturbed chain is evaluated once per sample, cut at its
//! passive joints into segments `S₀ … S_m` ([`ExactModel::segments_with`]); an iteration then
//! only inserts the corrections between them, `T_i′ = S₀ Rot_z(δθ_a) S₁ …` (from zero
//! corrections: the first chord step is the linear closure's passive deviations, to the second
//! order). Where another input acts at a passive joint's site the whole chains are evaluated at
//! each iteration, from the linear closure's passive deviations. Then
//! `δX = [log(R′Rᵀ); p′ − p]` of the platform. A perturbed mechanism that cannot be assembled is
//! counted ([`ClosureExact::assembly_failures`]) and given an infinite error (a failure).

use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{DMatrix, DVector, Dyn, LU, Matrix3, Matrix6, Matrix6xX, Vector3};

use super::PoseErrorModel;
use super::exact::{ClearanceFactors, ExactModel};
use super::inputs::{Inputs, JointClearance, Role, SiteTerm, Slot};
use super::linear::{ClearanceMap, LinearModel};
use crate::error::{Error, Result, input};
use crate::mechanism::chain::{Chain, Site};
use crate::mechanism::closed::ClosedChain;
use crate::se3::{Twist, log_so3, skew};

/// The scaled closure residual the exact model solves to (lengths in the mechanism's size): a
/// little above the rounding floor (~2e-16), so that differences of exact errors over small steps
/// stay accurate.
pub const EXACT_RESIDUAL: f64 = 1e-14;

/// The condition number of the closure (lengths in the mechanism's size) beyond which a pose is
/// taken as singular.
pub const MAX_CONDITION: f64 = 1e10;

/// Checks that the inputs suit the mechanism: errors only on actuated joints (a passive joint's
/// value is whatever the closure makes it).
///
/// # Errors
/// A joint error on a passive joint.
pub fn check_inputs(mech: &ClosedChain, inputs: &Inputs) -> Result<()> {
    for t in &inputs.terms {
        if let Role::JointError { joint } = t.role
            && mech.passive.contains(&joint)
        {
            let name = &mech.joints[joint].name;
            return Err(input(
                format!("joint {name} error"),
                format!(
                    "joint `{name}` is passive: its value is whatever the closure makes it, so an error added to it has \
                     no effect; give joint errors on the actuated joints {:?} and clearances on any joint",
                    mech.actuated.iter().map(|&g| mech.joints[g].name.as_str()).collect::<Vec<_>>()
                ),
            ));
        }
    }
    Ok(())
}

/// The mechanism's inputs as limb `i`'s chain sees them: the clearances and joint errors of its
/// joints and the link deviations of its origins, with the mechanism's parameter indices (the
/// limb's `Inputs` have no parameter list of their own: `x` is the mechanism's).
fn limb_inputs(mech: &ClosedChain, table: &Chain, inputs: &Inputs, i: usize) -> Inputs {
    let limb = &mech.limbs[i];
    let local = |g: usize| limb.joints.iter().position(|&h| h == g);
    let mut out = Inputs::default();
    for c in &inputs.clearances {
        if let Some(a) = local(c.joint) {
            out.clearances.push(JointClearance { joint: a, slots: c.slots });
        }
    }
    for t in &inputs.terms {
        match t.role {
            Role::JointError { joint } => {
                if let Some(a) = local(joint) {
                    let twist = limb.chain.joints[a].unit_twist();
                    out.terms.push(SiteTerm { site: Site::AfterMotion(a), twist, slot: t.slot, role: t.role });
                }
            }
            Role::LinkError { parameter } => {
                let name = &table.link_parameters[parameter].name;
                if let Some(p) = limb.chain.link_parameters.iter().find(|p| &p.name == name) {
                    out.terms.push(SiteTerm { site: p.site, twist: p.twist, slot: t.slot, role: t.role });
                }
            }
            Role::Clearance { .. } => {}
        }
    }
    out
}

/// `[ω; v]` at `p_i` → at `p_P`: `[[I, 0], [−[p_P − p_i]×, I]]`.
fn transfer(d: &Vector3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::identity();
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-skew(d)));
    m
}

/// The closure's condition number with lengths in the mechanism's size (rows of lengths divided
/// by it, columns of lengths multiplied by it).
fn scaled_condition(mech: &ClosedChain, a: &DMatrix<f64>) -> f64 {
    let mut m = a.clone();
    let s = mech.size;
    for b in 0..mech.limbs.len() {
        for r in 3..6 {
            m.row_mut(6 * b + r).scale_mut(1.0 / s);
        }
    }
    for c in 3..6 {
        m.column_mut(c).scale_mut(s);
    }
    for (c, &g) in mech.passive.iter().enumerate() {
        if mech.joints[g].kind == crate::mechanism::JointKind::Prismatic {
            m.column_mut(6 + c).scale_mut(s);
        }
    }
    let sv = m.singular_values();
    let (max, min) = (sv.max(), sv.min());
    if min > 0.0 { max / min } else { f64::INFINITY }
}

/// `A⁻¹` and the closure's condition.
///
/// # Errors
/// [`Error::Singular`] when the closure is singular at `theta` (condition beyond
/// [`MAX_CONDITION`]).
fn closure_inverse(mech: &ClosedChain, theta: &[f64]) -> Result<(DMatrix<f64>, f64)> {
    let a = mech.closure_matrix(theta);
    let cond = scaled_condition(mech, &a);
    if cond.is_nan() || cond > MAX_CONDITION {
        return Err(Error::Singular {
            message: format!(
                "the closure of `{}` is singular here (condition {cond:.3e} with lengths in the mechanism's size): \
                 its passive joints cannot hold the platform against its errors; pick a pose away from the \
                 singularity",
                mech.name
            ),
        });
    }
    let inv = a.lu().try_inverse().ok_or_else(|| Error::Singular {
        message: format!("the closure of `{}` cannot be inverted here", mech.name),
    })?;
    Ok((inv, cond))
}

/// The linear map from the inputs to six rows `row0..row0 + 6` of the closure's unknowns
/// `[δX; δθ_pass]` (rows past the end are zero): `Σ_i (A⁻¹)_{rows, block i} E_i(x)`.
fn assemble(
    mech: &ClosedChain,
    table: &Chain,
    inputs: &Inputs,
    theta: &[f64],
    inv: &DMatrix<f64>,
    row0: usize,
) -> LinearModel {
    let pp = mech.platform_pose(theta).translation.vector;
    let mut constant = Twist::zeros();
    let mut columns = Vec::new();
    let mut maps: Vec<(usize, Matrix6<f64>, JointClearance)> = Vec::new();
    for (i, limb) in mech.limbs.iter().enumerate() {
        let mut block = Matrix6::zeros();
        for r in 0..6.min(inv.nrows().saturating_sub(row0)) {
            for c in 0..6 {
                block[(r, c)] = inv[(row0 + r, 6 * i + c)];
            }
        }
        let q = mech.limb_q(i, theta);
        let frames = limb.chain.frames(&q);
        let li = limb_inputs(mech, table, inputs, i);
        let serial = LinearModel::from_frames(&frames, &li, &crate::se3::Iso3::identity());
        let m = block * transfer(&(pp - frames.end_effector.translation.vector));
        constant += m * serial.constant();
        columns.extend(serial.columns().iter().map(|(k, c)| (*k, m * c)));
        for c in serial.clearance_maps() {
            let g = limb.joints[c.clearance.joint];
            let map = m * c.map;
            match maps.iter_mut().find(|e| e.0 == g) {
                Some(e) => e.1 += map,
                None => maps.push((g, map, JointClearance { joint: g, slots: c.clearance.slots })),
            }
        }
    }
    maps.sort_by_key(|e| e.0);
    let clearances = maps.into_iter().map(|(_, map, clearance)| ClearanceMap { map, clearance }).collect();
    LinearModel::from_parts(inputs.dim(), constant, columns, clearances)
}

/// The linear closure model of `mech` with `inputs` at the assembled configuration `theta`
/// (module documentation), and the closure's condition number.
///
/// # Errors
/// A configuration of the wrong length, inputs not of the mechanism, or a singular closure.
pub fn linear_model(mech: &ClosedChain, inputs: &Inputs, theta: &[f64]) -> Result<(LinearModel, f64)> {
    mech.check_configuration(theta)?;
    check_inputs(mech, inputs)?;
    let table = mech.joint_table();
    inputs.check_for(&table)?;
    let (inv, cond) = closure_inverse(mech, theta)?;
    Ok((assemble(mech, &table, inputs, theta, &inv, 0), cond))
}

/// A frame as its rotation matrix and origin.
type Frame = (Matrix3<f64>, Vector3<f64>);

/// The exact closure model at one assembled configuration (module documentation).
#[derive(Debug)]
pub struct ClosureExact {
    dim: usize,
    mech: ClosedChain,
    theta: Vec<f64>,
    limbs: Vec<ExactModel>,
    offsets: Vec<(Matrix3<f64>, Vector3<f64>)>,
    nominal: (Matrix3<f64>, Vector3<f64>),
    chord: LU<f64, Dyn, Dyn>,
    /// The chord matrix's inverse, applied as a product (`None` if it cannot be inverted: the LU
    /// solve then says so).
    chord_inverse: Option<Vec<f64>>,
    /// Per limb, its passive joints as `(joint of the limb, passive index, prismatic)`: where the
    /// limb's chain is cut into segments ([`ExactModel::segments_with`]); `None` where a passive
    /// joint's site carries another input too (the whole chain is then evaluated each time).
    cuts: Option<Vec<Vec<(usize, usize, bool)>>>,
    /// The limbs' joints the segments are cut at (the first entries of `cuts`).
    cut_joints: Vec<Vec<usize>>,
    /// The linear closure's passive deviations, six per model: the Newton start of the whole
    /// chains' iteration (`cuts` is `None`).
    guess: Vec<LinearModel>,
    condition: f64,
    failures: AtomicU64,
}

/// The buffers of one solve, kept per thread (no allocation per sample).
#[derive(Default)]
struct Scratch {
    xe: Vec<f64>,
    r: DVector<f64>,
    step: DVector<f64>,
    factors: Vec<ClearanceFactors>,
    segments: Vec<Vec<Frame>>,
    sin: Vec<f64>,
    cos: Vec<f64>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::default();
}

/// `a · b`, in four partial sums.
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (u, v) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += u[k] * v[k];
        }
    }
    for (u, v) in ra.iter().zip(rb) {
        acc[0] += u * v;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// `r ← r · Rot_z(a)` given `s = sin a`, `c = cos a`: columns 0 and 1 rotated.
#[inline]
fn rotate_z(r: &mut Matrix3<f64>, s: f64, c: f64) {
    let c0 = r.column(0).into_owned();
    let c1 = r.column(1).into_owned();
    r.set_column(0, &(c0 * c + c1 * s));
    r.set_column(1, &(c1 * c - c0 * s));
}

impl Clone for ClosureExact {
    fn clone(&self) -> Self {
        Self {
            dim: self.dim,
            mech: self.mech.clone(),
            theta: self.theta.clone(),
            limbs: self.limbs.clone(),
            offsets: self.offsets.clone(),
            nominal: self.nominal,
            chord: self.chord.clone(),
            chord_inverse: self.chord_inverse.clone(),
            cuts: self.cuts.clone(),
            cut_joints: self.cut_joints.clone(),
            guess: self.guess.clone(),
            condition: self.condition,
            failures: AtomicU64::new(0),
        }
    }
}

impl ClosureExact {
    /// The exact model of `mech` with `inputs` at the assembled configuration `theta`.
    ///
    /// # Errors
    /// As [`linear_model`].
    pub fn new(mech: &ClosedChain, inputs: &Inputs, theta: &[f64]) -> Result<Self> {
        mech.check_configuration(theta)?;
        check_inputs(mech, inputs)?;
        let table = mech.joint_table();
        inputs.check_for(&table)?;
        let (inv, condition) = closure_inverse(mech, theta)?;
        let dim = inputs.dim();
        let mut limbs = Vec::with_capacity(mech.limbs.len());
        let mut cuts = Some(Vec::with_capacity(mech.limbs.len()));
        for (i, limb) in mech.limbs.iter().enumerate() {
            let mut li = limb_inputs(mech, &table, inputs, i);
            let mut limb_cuts = Vec::new();
            for (k, &g) in mech.passive.iter().enumerate() {
                if let Some(a) = limb.joints.iter().position(|&h| h == g) {
                    limb_cuts.push((a, k, limb.chain.joints[a].kind == crate::mechanism::JointKind::Prismatic));
                }
            }
            limb_cuts.sort_unstable();
            // A passive joint's correction is inserted between segments only where nothing else
            // acts at its site (the site's displacement is then the correction alone).
            let shared =
                li.terms.iter().any(|t| matches!(t.site, Site::AfterMotion(a) if limb_cuts.iter().any(|c| c.0 == a)));
            match (&mut cuts, shared) {
                (Some(c), false) => c.push(limb_cuts),
                _ => cuts = None,
            }
            // The passive corrections δθ: parameters dim.. of the extended vector, right after
            // each passive joint's motion (M(q + δ) = M(q) exp(δ ẑ)).
            for (k, &g) in mech.passive.iter().enumerate() {
                if let Some(a) = limb.joints.iter().position(|&h| h == g) {
                    li.terms.push(SiteTerm {
                        site: Site::AfterMotion(a),
                        twist: limb.chain.joints[a].unit_twist(),
                        slot: Slot::Param(dim + k),
                        role: Role::JointError { joint: g },
                    });
                }
            }
            limbs.push(ExactModel::new(&limb.chain, &li, &mech.limb_q(i, theta))?);
        }
        let offsets =
            mech.offsets.iter().map(|o| (o.rotation.to_rotation_matrix().into_inner(), o.translation.vector)).collect();
        let p = mech.platform_pose(theta);
        let nominal = (p.rotation.to_rotation_matrix().into_inner(), p.translation.vector);
        let chord = mech.passive_jacobian(theta).lu();
        // Row by row, for the product.
        let chord_inverse = chord.try_inverse().map(|m| m.transpose().as_slice().to_vec());
        // The first-order passive deviations, six at a time: the start of the whole chains'
        // iteration. The segments' iteration starts from zero corrections: its first chord step
        // is the linear closure's (to the second order), at the price of one evaluation of
        // the segments, cheaper than the linear models.
        let guess = if cuts.is_some() {
            Vec::new()
        } else {
            (0..mech.passive.len().div_ceil(6))
                .map(|c| assemble(mech, &table, inputs, theta, &inv, 6 + 6 * c))
                .collect()
        };
        let cut_joints = cuts.iter().flatten().map(|c| c.iter().map(|c| c.0).collect()).collect();
        Ok(Self {
            dim,
            mech: mech.clone(),
            theta: theta.to_vec(),
            limbs,
            offsets,
            nominal,
            chord,
            chord_inverse,
            cuts,
            cut_joints,
            guess,
            condition,
            failures: AtomicU64::new(0),
        })
    }

    /// The closure's condition number at the pose (lengths in the mechanism's size).
    pub fn condition(&self) -> f64 {
        self.condition
    }

    /// How many evaluations so far found a perturbed mechanism that cannot be assembled.
    pub fn assembly_failures(&self) -> u64 {
        self.failures.load(Ordering::Relaxed)
    }

    /// [`ClosureExact::assembly_failures`], resetting the count (one method's count at a time).
    pub fn take_assembly_failures(&self) -> u64 {
        self.failures.swap(0, Ordering::Relaxed)
    }

    /// Solves the perturbed closure at `x`: the platform pose, or `None` when the mechanism
    /// cannot be assembled (no convergence in 40 iterations).
    pub fn solve(&self, x: &[f64]) -> Option<(Matrix3<f64>, Vector3<f64>)> {
        SCRATCH.with(|s| match s.try_borrow_mut() {
            Ok(mut s) => self.solve_in(x, &mut s),
            Err(_) => self.solve_in(x, &mut Scratch::default()),
        })
    }

    /// [`ClosureExact::solve`], with the extended parameter vector `[x; δθ]` it reached.
    fn solve_extended(&self, x: &[f64]) -> Option<(Frame, Vec<f64>)> {
        let mut s = Scratch::default();
        self.solve_in(x, &mut s).map(|p| (p, s.xe))
    }

    /// The solve in the buffers `s`; `s.xe` ends as `[x; δθ]`.
    fn solve_in(&self, x: &[f64], s: &mut Scratch) -> Option<Frame> {
        let np = self.mech.passive.len();
        let rows = 6 * (self.limbs.len() - 1);
        s.xe.clear();
        s.xe.extend_from_slice(&x[..self.dim]);
        s.xe.resize(self.dim + np, 0.0);
        if s.r.len() != rows {
            s.r = DVector::zeros(rows);
        }
        if s.step.len() != np {
            s.step = DVector::zeros(np);
        }
        // The clearances' factors do not change with the passive corrections: computed once.
        s.factors.resize_with(self.limbs.len(), ClearanceFactors::default);
        for (m, f) in self.limbs.iter().zip(&mut s.factors) {
            m.clearance_factors(&s.xe, f);
        }
        // With the corrections at zero, each limb cut at its passive joints: the corrections are
        // then inserted between the segments at each iteration.
        if self.cuts.is_some() {
            s.segments.resize_with(self.limbs.len(), Vec::new);
            for (((m, f), c), seg) in self.limbs.iter().zip(&s.factors).zip(&self.cut_joints).zip(&mut s.segments) {
                m.segments_with(&s.xe, f, c, seg);
            }
        }
        // The whole chains start from the linear closure's passive deviations: the first
        // residual is then of the second order in the perturbation.
        let mut at = self.dim;
        for g in &self.guess {
            let d = g.pose_error(x);
            let room = (self.dim + np - at).min(6);
            s.xe[at..at + room].copy_from_slice(&d.as_slice()[..room]);
            at += room;
        }
        let mut fresh: Option<LU<f64, Dyn, Dyn>> = None;
        let mut last = f64::INFINITY;
        let mut slow = 0;
        // 40 steps from the linear start; from zero, one more (its first step is the linear one).
        for _ in 0..40 + usize::from(self.guess.is_empty()) {
            let (pose, norm) = if self.cuts.is_some() { self.residual_segments(s) } else { self.residual_full(s) };
            if !norm.is_finite() {
                return None;
            }
            if norm <= EXACT_RESIDUAL {
                return Some(pose);
            }
            // Where the chord iteration stalls (a large perturbation) the Jacobian is refreshed
            // at the current joints.
            if norm > 0.25 * last {
                slow += 1;
                if slow >= 2 {
                    let mut theta = self.theta.clone();
                    for (k, &g) in self.mech.passive.iter().enumerate() {
                        theta[g] += s.xe[self.dim + k];
                    }
                    fresh = Some(self.mech.passive_jacobian(&theta).lu());
                    slow = 0;
                }
            }
            last = norm;
            match (&fresh, &self.chord_inverse) {
                (None, Some(inv)) => {
                    for (k, row) in inv.chunks_exact(np).enumerate() {
                        s.step[k] = dot(row, s.r.as_slice());
                    }
                }
                (lu, _) => {
                    s.step.copy_from(&s.r);
                    if !lu.as_ref().unwrap_or(&self.chord).solve_mut(&mut s.step) {
                        return None;
                    }
                }
            }
            for k in 0..np {
                s.xe[self.dim + k] -= s.step[k];
            }
        }
        None
    }

    /// The closure residual into `s.r` from the limbs' whole perturbed chains at `s.xe`, the
    /// platform pose and the residual's largest scaled entry.
    fn residual_full(&self, s: &mut Scratch) -> (Frame, f64) {
        self.residual_with(&mut s.r, |i| self.limbs[i].perturbed_matrix_with(&s.xe, &s.factors[i]))
    }

    /// [`Self::residual_full`] from the limbs' segments with the passive corrections `s.xe[dim..]`
    /// inserted between them (`Rot_z(δθ)` after a revolute joint's motion, `Tr_z(δθ)` after a
    /// prismatic one's).
    fn residual_segments(&self, s: &mut Scratch) -> (Frame, f64) {
        let np = self.mech.passive.len();
        let m = np.div_ceil(4) * 4;
        s.sin.resize(m, 0.0);
        s.cos.resize(m, 0.0);
        for ((sin, cos), d) in s.sin.chunks_exact_mut(4).zip(s.cos.chunks_exact_mut(4)).zip(s.xe[self.dim..].chunks(4))
        {
            let mut a = [0.0; 4];
            a[..d.len()].copy_from_slice(d);
            let (sn, cs) = crate::se3::sin_cos_lanes(&a);
            sin.copy_from_slice(&sn);
            cos.copy_from_slice(&cs);
        }
        let cuts = self.cuts.as_deref().unwrap_or_default();
        let (segments, xe, sin, cos) = (&s.segments, &s.xe, &s.sin, &s.cos);
        let dim = self.dim;
        self.residual_with(&mut s.r, |i| {
            let seg = &segments[i];
            let (mut r, mut p) = seg[0];
            for (c, &(_, k, prismatic)) in cuts[i].iter().enumerate() {
                if prismatic {
                    p += r.column(2) * xe[dim + k];
                } else {
                    rotate_z(&mut r, sin[k], cos[k]);
                }
                let (sr, sp) = &seg[c + 1];
                p += r * sp;
                r *= sr;
            }
            (r, p)
        })
    }

    /// The closure residual into `r` of the limbs' perturbed tips `tip(i)`, the platform pose and
    /// the residual's largest scaled entry.
    #[inline]
    fn residual_with(&self, r: &mut DVector<f64>, tip: impl Fn(usize) -> Frame) -> (Frame, f64) {
        let (r0, p0) = tip(0);
        let mut worst = 0.0f64;
        for (i, (ro, po)) in self.offsets.iter().enumerate().skip(1) {
            let (ri, pi) = tip(i);
            let rw = r0 * ro;
            let pw = p0 + r0 * po;
            let w = log_so3(&(ri * rw.transpose()));
            let d = pi - pw;
            let b = 6 * (i - 1);
            for k in 0..3 {
                r[b + k] = w[k];
                r[b + 3 + k] = d[k];
                worst = worst.max(w[k].abs()).max(d[k].abs() / self.mech.size);
            }
        }
        ((r0, p0), worst)
    }
}

impl ClosureExact {
    /// The exact derivatives `∂δX/∂x` at the solved closure, by the implicit function theorem:
    /// each limb's exact derivatives ([`ExactModel::pose_error_and_jacobian`], the rotation rows
    /// taken back to spatial angular velocities by `J_l(δr)`) as twists at the perturbed platform
    /// origin; the closure `V_i = V₁` (tips rigidly joined) fixes the passive corrections'
    /// derivatives `∂δθ/∂x`, and `∂δX/∂x` follows, its rotation rows through `J_l⁻¹(δr)`
    /// (Barfoot & Furgale 2014, Eq. 99). `None` where the closure cannot be solved or is singular.
    fn jacobian_at(&self, x: &[f64]) -> Option<(Twist, Matrix6xX<f64>)> {
        let np = self.mech.passive.len();
        let (dim, l) = (self.dim, self.limbs.len());
        let (_, xe) = self.solve_extended(x)?;
        // Each limb's twists (6 × (dim + np)) at the perturbed platform origin.
        let mut twists = Vec::with_capacity(l);
        let mut p1 = Vector3::zeros();
        let mut dr1 = Vector3::zeros();
        for (i, m) in self.limbs.iter().enumerate() {
            let (e, j) = m.pose_error_and_jacobian(&xe);
            let dr = Vector3::new(e[0], e[1], e[2]);
            let pi = m.nominal_pose().translation.vector + Vector3::new(e[3], e[4], e[5]);
            if i == 0 {
                p1 = pi;
                dr1 = dr;
            }
            let jl = crate::se3::so3_left_jacobian(&dr);
            let mut t = Matrix6xX::zeros(dim + np);
            for c in 0..(dim + np).min(j.ncols()) {
                let w = jl * Vector3::new(j[(0, c)], j[(1, c)], j[(2, c)]);
                let v = Vector3::new(j[(3, c)], j[(4, c)], j[(5, c)]) + w.cross(&(p1 - pi));
                t.fixed_view_mut::<3, 1>(0, c).copy_from(&w);
                t.fixed_view_mut::<3, 1>(3, c).copy_from(&v);
            }
            twists.push(t);
        }
        let rows = 6 * (l - 1);
        let mut k = DMatrix::zeros(rows, np);
        let mut b = DMatrix::zeros(rows, dim);
        for i in 1..l {
            for r in 0..6 {
                for c in 0..np {
                    k[(6 * (i - 1) + r, c)] = twists[i][(r, dim + c)] - twists[0][(r, dim + c)];
                }
                for c in 0..dim {
                    b[(6 * (i - 1) + r, c)] = twists[0][(r, c)] - twists[i][(r, c)];
                }
            }
        }
        let dtheta = k.lu().solve(&b)?;
        let jli = crate::se3::so3_left_jacobian_inverse(&dr1);
        let mut out = Matrix6xX::zeros(dim);
        for c in 0..dim {
            let mut v = twists[0].column(c).into_owned();
            for q in 0..np {
                v += twists[0].column(dim + q) * dtheta[(q, c)];
            }
            let w = jli * Vector3::new(v[0], v[1], v[2]);
            out.fixed_view_mut::<3, 1>(0, c).copy_from(&w);
            out.fixed_view_mut::<3, 1>(3, c).copy_from(&Vector3::new(v[3], v[4], v[5]));
        }
        let e =
            Twist::new(dr1.x, dr1.y, dr1.z, p1.x - self.nominal.1.x, p1.y - self.nominal.1.y, p1.z - self.nominal.1.z);
        Some((e, out))
    }
}

impl PoseErrorModel for ClosureExact {
    fn dim(&self) -> usize {
        self.dim
    }

    /// Analytic, by the implicit function theorem on the closure ([`ClosureExact`]); zero where
    /// the perturbed mechanism cannot be assembled (counted).
    fn input_jacobian(&self, x: &[f64], _scales: &[f64]) -> Matrix6xX<f64> {
        if let Some((_, j)) = self.jacobian_at(x) {
            j
        } else {
            self.failures.fetch_add(1, Ordering::Relaxed);
            Matrix6xX::zeros(self.dim)
        }
    }

    fn pose_error(&self, x: &[f64]) -> Twist {
        if let Some((r, p)) = self.solve(x) {
            let w = log_so3(&(r * self.nominal.0.transpose()));
            let d = p - self.nominal.1;
            Twist::new(w.x, w.y, w.z, d.x, d.y, d.z)
        } else {
            self.failures.fetch_add(1, Ordering::Relaxed);
            Twist::repeat(f64::INFINITY)
        }
    }
}
