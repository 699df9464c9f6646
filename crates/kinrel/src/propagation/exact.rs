//! Exact pose error: the uncertain inputs applied to the forward kinematics.
//!
//! The perturbed chain is `T′ = B · Π_j (F_j · P_j^B · M_j(q_j) · P_j^A · D_j) · T_tool · P^T`
//! where `D_j = exp(δe_j^)` is joint j's clearance screw in its frame (CONVENTIONS: right after
//! `S_j`), `P^A`, `P^B`, `P^T` are the exact displacements of joint errors and DH deviations at
//! their sites (the product `Π exp(x_i ξ_i)` of the site's terms in order, which is `exp` of
//! their sum where they commute: at every joint site of a DH chain; the tool site of a chain with
//! a tool row is split into commuting runs), and the pose error is `[log(R′Rᵀ); p′ − p]` in the
//! base frame. This is exactly the forward kinematics of the chain rebuilt from the perturbed DH
//! table (tested at finite deviations in `tests/propagation.rs`).
//!
//! Evaluation works in rotation matrices. Each site's displacement is classified once:
//! - constant (no uncertain parameter): folded into the fixed transforms;
//! - a pure translation before a joint's motion (DH `a` deviations of standard tables): folded
//!   into the translation of `F_j · M_j(q_j)`, three products per parameter;
//! - a screw about and along one coordinate axis (joint errors, DH `θ`, `d` about/along z, and
//!   `a`, `α` about/along x): `Rot_k(a) · Tr_k(b)`, a rotation of two columns;
//! - anything else: the general exponential (Rodrigues).
//!
//! The sines and cosines of every axis rotation are evaluated together ([`sin_cos_lanes`]), and a
//! DH joint's `F · M(q)`, whose rotation is `Rx(α) Rz(φ)`, is applied as two rotations of two
//! columns each, with a z rotation after the motion merged into `Rz(φ)`. For DH chains whose
//! inputs are joint errors and link deviations (no clearances, nothing uncertain at the tool),
//! `pose_error_batch` evaluates two samples side by side, one per SIMD lane, and
//! [`ExactModel::translation_error_batch`] / [`ExactModel::translation_error_columns`] carry one
//! vector back through the joints for a block of 64 samples at a time, each factor in one loop
//! over the block (four samples a register with AVX2).
//!
//! [`ExactModel::pose_error_and_jacobian`] gives the exact derivatives `∂δp/∂x` analytically: a
//! parameter's unit twist `η` acting at the perturbed frame F right after its factor (through
//! the right Jacobian of SE(3) when the factor's twist does not commute with it) moves the end
//! effector by `ω = R_F η_ω`, `ṗ′ = R_F η_v + ω × (p′ − p_F)`, and the rotation error by
//! `J_l⁻¹(δr) ω` (the derivative of `log`).

use nalgebra::{Matrix3, Matrix6xX, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::PoseErrorModel;
use super::inputs::{Inputs, JointClearance, SiteTerm, Slot};
use crate::error::Result;
use crate::mechanism::chain::{Chain, Site};
use crate::se3::{
    Iso3, Twist, asin_ratio_small, exp_twist, exp_twist_matrix, log_so3, se3_right_jacobian, sin_cos, sin_cos_branch,
    sin_cos_lanes, sin_cos_pairs, so3_left_jacobian_inverse,
};
use crate::simd::Isa;

mod second;

/// A rigid transform as a rotation matrix and a translation: `x ↦ r x + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rt {
    r: Matrix3<f64>,
    t: Vector3<f64>,
}

impl Rt {
    fn from_iso(t: &Iso3) -> Self {
        Self { r: t.rotation.to_rotation_matrix().into_inner(), t: t.translation.vector }
    }

    fn to_iso(self) -> Iso3 {
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.r));
        Iso3::from_parts(Translation3::from(self.t), q)
    }

    const IDENTITY: Rt =
        Rt { r: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), t: Vector3::new(0.0, 0.0, 0.0) };

    /// `self · o`; with `TRANS = false` the translation is left unchanged (rotation only).
    #[inline]
    fn mul<const TRANS: bool>(&self, o: &Rt) -> Rt {
        let t = if TRANS { self.t + self.r * o.t } else { self.t };
        Rt { r: self.r * o.r, t }
    }
}

/// The uncertain displacement at one site, `exp(ξ₀ + Σ x_i ξ_i)`, in the cheapest exact form.
#[derive(Debug, Clone, PartialEq)]
enum Op {
    /// Nothing uncertain acts here (constants are folded into the fixed transforms).
    Identity,
    /// A pure translation `v₀ + Σ x_i v_i`.
    Translation { v0: Vector3<f64>, terms: Vec<(usize, Vector3<f64>)> },
    /// `Rot_k(a) · Tr_k(b)` about and along coordinate axis `k`, `a = a₀ + Σ x_i α_i`,
    /// `b = b₀ + Σ x_i β_i`; `slot` is the index of `a` among the model's axis angles.
    Axis { axis: usize, a0: f64, rot: Vec<(usize, f64)>, b0: f64, trans: Vec<(usize, f64)>, slot: Option<usize> },
    /// A general twist `ξ₀ + Σ x_i ξ_i`.
    General { xi0: Twist, terms: Vec<(usize, Twist)> },
}

fn rot(t: &Twist) -> Vector3<f64> {
    Vector3::new(t[0], t[1], t[2])
}

fn trans(t: &Twist) -> Vector3<f64> {
    Vector3::new(t[3], t[4], t[5])
}

/// The coordinate axis `k` if every twist is a screw about and along it (other entries zero).
fn common_axis(twists: &[Twist]) -> Option<usize> {
    (0..3).find(|&k| twists.iter().all(|t| (0..6).all(|m| m == k || m == k + 3 || t[m] == 0.0)))
}

impl Op {
    /// Classifies the terms of one site; `translation_first` prefers the translation form (it
    /// folds into the preceding fixed transform) over the axis form.
    fn new(terms: &[SiteTerm], translation_first: bool) -> Self {
        let mut xi0 = Twist::zeros();
        let mut params = Vec::new();
        for t in terms {
            match t.slot {
                Slot::Param(i) => params.push((i, t.twist)),
                Slot::Const(v) => xi0 += t.twist * v,
            }
        }
        if params.is_empty() && xi0 == Twist::zeros() {
            return Self::Identity;
        }
        let mut all: Vec<Twist> = params.iter().map(|p| p.1).collect();
        all.push(xi0);
        let pure_translation = all.iter().all(|t| rot(t) == Vector3::zeros());
        let translation =
            || Self::Translation { v0: trans(&xi0), terms: params.iter().map(|(i, t)| (*i, trans(t))).collect() };
        if translation_first && pure_translation {
            return translation();
        }
        if let Some(k) = common_axis(&all) {
            let rot = params.iter().filter(|p| p.1[k] != 0.0).map(|(i, t)| (*i, t[k])).collect();
            let trans = params.iter().filter(|p| p.1[k + 3] != 0.0).map(|(i, t)| (*i, t[k + 3])).collect();
            return Self::Axis { axis: k, a0: xi0[k], rot, b0: xi0[k + 3], trans, slot: None };
        }
        if pure_translation {
            return translation();
        }
        Self::General { xi0, terms: params }
    }

    /// True if no uncertain parameter acts (the op is a constant transform).
    fn is_constant(&self) -> bool {
        match self {
            Self::Identity => true,
            Self::Translation { terms, .. } => terms.is_empty(),
            Self::General { terms, .. } => terms.is_empty(),
            Self::Axis { rot, trans, .. } => rot.is_empty() && trans.is_empty(),
        }
    }

    /// The twist of the op at `x`.
    fn twist(&self, x: &[f64]) -> Twist {
        match self {
            Self::Identity => Twist::zeros(),
            Self::Translation { v0, terms } => {
                let v = terms.iter().fold(*v0, |acc, (i, w)| acc + w * x[*i]);
                Twist::new(0.0, 0.0, 0.0, v.x, v.y, v.z)
            }
            Self::Axis { axis, a0, rot, b0, trans, .. } => {
                let mut t = Twist::zeros();
                t[*axis] = rot.iter().fold(*a0, |acc, (i, c)| acc + c * x[*i]);
                t[axis + 3] = trans.iter().fold(*b0, |acc, (i, c)| acc + c * x[*i]);
                t
            }
            Self::General { xi0, terms } => terms.iter().fold(*xi0, |acc, (i, t)| acc + t * x[*i]),
        }
    }

    /// Whether the axis form needs a sine and cosine.
    fn axis_rotates(&self) -> bool {
        matches!(self, Self::Axis { a0, rot, .. } if *a0 != 0.0 || !rot.is_empty())
    }

    /// The axis angle `a` at `x` (axis form only).
    #[inline]
    fn axis_angle(&self, x: &[f64]) -> f64 {
        match self {
            Self::Axis { a0, rot, .. } => rot.iter().fold(*a0, |acc, (i, c)| acc + c * x[*i]),
            _ => 0.0,
        }
    }

    /// `t ← t · exp(op(x))`, with `sc` the sine and cosine of the axis angle when the op rotates.
    #[allow(clippy::inline_always)] // measured: without it the hot path is not inlined
    #[inline(always)]
    fn apply<const TRANS: bool>(&self, t: &mut Rt, x: &[f64], sc: (f64, f64)) {
        match self {
            Self::Identity => {}
            Self::Translation { v0, terms } => {
                if TRANS {
                    let v = terms.iter().fold(*v0, |acc, (i, w)| acc + w * x[*i]);
                    t.t += t.r * v;
                }
            }
            Self::Axis { axis, b0, trans, slot, .. } => {
                let k = *axis;
                if TRANS {
                    let b = trans.iter().fold(*b0, |acc, (i, c)| acc + c * x[*i]);
                    t.t += t.r.column(k) * b;
                }
                if slot.is_some() {
                    let (s, c) = sc;
                    rotate_columns(&mut t.r, (k + 1) % 3, (k + 2) % 3, s, c);
                }
            }
            Self::General { .. } => {
                let (r, p) = exp_twist_matrix(&self.twist(x));
                *t = t.mul::<TRANS>(&Rt { r, t: p });
            }
        }
    }

    /// Adds the columns `[ω; v₀]` (ω base-frame rotation rate, v₀ the velocity of the base
    /// origin) of this op's parameters to `jac`, with `f` the perturbed frame right after the op.
    fn record(&self, f: &Rt, x: &[f64], jac: &mut Matrix6xX<f64>) {
        match self {
            Self::Identity => {}
            Self::Translation { terms, .. } => {
                for (i, v) in terms {
                    add_column(jac, *i, &Vector3::zeros(), &(f.r * v));
                }
            }
            Self::Axis { axis, rot, trans, .. } => {
                let e = f.r.column(*axis).into_owned();
                for (i, c) in rot {
                    let w = e * *c;
                    add_column(jac, *i, &w, &f.t.cross(&w));
                }
                for (i, c) in trans {
                    add_column(jac, *i, &Vector3::zeros(), &(e * *c));
                }
            }
            Self::General { terms, .. } => {
                let jr = se3_right_jacobian(&self.twist(x));
                for (i, xi) in terms {
                    insert_twist(jac, *i, f, &(jr * xi));
                }
            }
        }
    }
}

/// `r ← r · Rot_k(a)` for the axis `k` whose other two columns are `i`, `j` (cyclic), given
/// `s = sin a`, `c = cos a`: `r_i ← c r_i + s r_j`, `r_j ← c r_j − s r_i`.
#[allow(clippy::inline_always)] // measured: without it the hot path is not inlined
#[inline(always)]
fn rotate_columns(r: &mut Matrix3<f64>, i: usize, j: usize, s: f64, c: f64) {
    let ci = r.column(i).into_owned();
    let cj = r.column(j).into_owned();
    r.set_column(i, &(ci * c + cj * s));
    r.set_column(j, &(cj * c - ci * s));
}

/// `(cos α, sin α, cos φ, sin φ)` if `r = Rx(α) · Rz(φ)` to rounding (every DH joint's
/// `F · M(q)` has this form: `Rx(α) Tx(a) Rz(θ + q) Tz(d)` or `Tx(a) Rx(α) Rz(θ + q) Tz(d)`).
/// An `α` within rounding of a multiple of π/2 is snapped to it (`cos(π/2) = 6e-17` in floating
/// point is an artefact of rounding π/2), so that `Rx(α)` is a signed swap, a sign flip of two
/// axes (α = π: `cos α = −1`, `sin α = 0`, which the kernels must not take for the identity) or
/// nothing.
fn dh_form(r: &Matrix3<f64>) -> Option<[f64; 4]> {
    let snap = |c: f64, s: f64| {
        if c.abs() <= 4.0 * f64::EPSILON {
            (0.0, s.signum())
        } else if s.abs() <= 4.0 * f64::EPSILON {
            (c.signum(), 0.0)
        } else {
            (c, s)
        }
    };
    let (ca, sa) = snap(r[(2, 2)], -r[(1, 2)]);
    let (cp, sp) = (r[(0, 0)], -r[(0, 1)]);
    let rebuilt = Matrix3::new(cp, -sp, 0.0, ca * sp, ca * cp, -sa, sa * sp, sa * cp, ca);
    ((rebuilt - r).amax() <= 4.0 * f64::EPSILON).then_some([ca, sa, cp, sp])
}

/// `jac[:, i] += [w; v]`.
#[inline]
fn add_column(jac: &mut Matrix6xX<f64>, i: usize, w: &Vector3<f64>, v: &Vector3<f64>) {
    let mut col = jac.column_mut(i);
    for k in 0..3 {
        col[k] += w[k];
        col[k + 3] += v[k];
    }
}

/// Adds the body twist `eta` of frame `f` as `[R η_ω; R η_v + p × R η_ω]` to column `i`.
#[inline]
fn insert_twist(jac: &mut Matrix6xX<f64>, i: usize, f: &Rt, eta: &Twist) {
    let w = f.r * rot(eta);
    let v = f.r * trans(eta) + f.t.cross(&w);
    add_column(jac, i, &w, &v);
}

/// Splits a site's terms into consecutive runs whose twists commute (zero Lie bracket
/// `[ω₁ × ω₂; ω₁ × v₂ − ω₂ × v₁]`), so that `exp` of each run's sum is exact and the runs are
/// applied in order: the product `Π exp(x_i ξ_i)` of the perturbed chain.
fn commuting_runs(terms: &[SiteTerm]) -> Vec<Vec<SiteTerm>> {
    let commute = |a: &Twist, b: &Twist| {
        let (wa, va, wb, vb) = (rot(a), trans(a), rot(b), trans(b));
        let scale = 1e-12 * (a.norm() * b.norm()).max(f64::MIN_POSITIVE);
        wa.cross(&wb).norm() <= scale && (wa.cross(&vb) - wb.cross(&va)).norm() <= scale
    };
    let mut runs: Vec<Vec<SiteTerm>> = Vec::new();
    for t in terms {
        match runs.last_mut() {
            Some(run) if run.iter().all(|u| commute(&u.twist, &t.twist)) => run.push(*t),
            _ => runs.push(vec![*t]),
        }
    }
    runs
}

/// A joint's clearance screw: constant (folded) or uncertain.
#[derive(Debug, Clone, PartialEq)]
enum ClearanceOp {
    None,
    Const(Rt),
    Param(JointClearance),
}

#[derive(Debug, Clone)]
struct JointStep {
    /// `F_j` (with a constant displacement before the motion folded in).
    fixed: Rt,
    /// `M_j(q_j)` (with a constant displacement after the motion folded in).
    motion: Rt,
    /// `fixed · motion`.
    fixed_motion: Rt,
    /// The displacement before the motion; a translation is stored rotated into the frame
    /// before `F_j` (`R_F v`) and folded into `fixed_motion`'s translation.
    before: Op,
    after: Op,
    clearance: ClearanceOp,
    /// `fixed_motion`'s rotation as `Rx(α) Rz(φ)`: `(cos α, sin α, cos φ, sin φ)`, used when
    /// `before` is the identity or a translation. Then a z-axis `after` rotation merges into
    /// `Rz(φ)` (`merge_z`).
    dh: Option<[f64; 4]>,
    merge_z: bool,
}

/// The fixed parts of the model (boxed: the model stays small to move and to embed).
#[derive(Debug, Clone)]
struct Fixed {
    base: Rt,
    tool: Rt,
    tool_op: Op,
    /// Further displacements after the tool, in order: the terms of the tool site that do not
    /// commute with the ones before them (e.g. row n's a, α and the tool row's θ, d of a DH chain).
    tool_extra: Vec<Op>,
    nominal: Iso3,
    nominal_rt: Rt,
}

/// The clearance factors of one parameter vector ([`ExactModel::clearance_factors`]).
#[derive(Debug, Clone, Default)]
pub struct ClearanceFactors(Vec<Rt>);

/// The exact pose-error model of a serial chain at one configuration.
#[derive(Debug, Clone)]
pub struct ExactModel {
    dim: usize,
    /// Columns of [`ExactModel::jacobian_x`]: `dim`, or more if the inputs index a longer `x`.
    columns: usize,
    /// Number of axis ops that rotate (each takes one sine and cosine per evaluation).
    axis_angles: usize,
    /// The base is folded into the first step's `fixed_motion` (and `base` is the identity).
    folded_base: bool,
    /// The axis angles as one flat list: `a₀` per angle slot, and `(slot, index into x, α)`.
    angle_offsets: Vec<f64>,
    angle_terms: Vec<(usize, usize, f64)>,
    steps: Vec<JointStep>,
    fixed: Box<Fixed>,
}

/// Sines and cosines held on the stack for up to this many axis rotations.
const STACK_ANGLES: usize = 16;

/// Samples whose sines and cosines the translation-error batches take together (one polynomial
/// for the pair, as [`sin_cos_lanes`] picks it): the batches' results are those of evaluating the
/// samples this many at a time, whatever block size and instruction set run them.
pub const TRANSLATION_LANES: usize = 2;

impl ExactModel {
    /// Builds the model of `chain` with `inputs` at configuration `q` (internal units).
    ///
    /// # Errors
    /// `q` without one value per joint, or inputs that act on joints or parameters the chain
    /// does not have.
    pub fn new(chain: &Chain, inputs: &Inputs, q: &[f64]) -> Result<Self> {
        Self::with_outer(chain, inputs, q, &Iso3::identity())
    }

    /// As [`ExactModel::new`], with results in the frame `outer` maps the chain's base into.
    ///
    /// # Errors
    /// As [`ExactModel::new`].
    pub fn with_outer(chain: &Chain, inputs: &Inputs, q: &[f64], outer: &Iso3) -> Result<Self> {
        chain.check_q(q)?;
        inputs.check_for(chain)?;
        Ok(Self::build(chain, inputs, q, outer))
    }

    fn build(chain: &Chain, inputs: &Inputs, q: &[f64], outer: &Iso3) -> Self {
        let n = chain.joints.len();
        let mut before: Vec<Vec<SiteTerm>> = vec![Vec::new(); n];
        let mut after: Vec<Vec<SiteTerm>> = vec![Vec::new(); n];
        let mut tool_terms = Vec::new();
        let mut columns = inputs.dim();
        let mut note = |s: Slot| {
            if let Slot::Param(i) = s {
                columns = columns.max(i + 1);
            }
        };
        for t in &inputs.terms {
            note(t.slot);
            match t.site {
                Site::BeforeMotion(j) => before[j].push(*t),
                Site::AfterMotion(j) => after[j].push(*t),
                Site::Tool => tool_terms.push(*t),
            }
        }
        let mut clearances = vec![None; n];
        for c in &inputs.clearances {
            c.slots.iter().for_each(|s| note(*s));
            clearances[c.joint] = Some(*c);
        }
        let mut axis_angles = 0;
        let mut number = |op: &mut Op| {
            if op.axis_rotates()
                && let Op::Axis { slot, .. } = op
            {
                *slot = Some(axis_angles);
                axis_angles += 1;
            }
        };
        let mut steps = Vec::with_capacity(n);
        for (j, (joint, &v)) in chain.joints.iter().zip(q).enumerate() {
            let mut fixed = Rt::from_iso(&joint.fixed);
            let mut motion = Rt::from_iso(&joint.motion(v));
            let mut b = Op::new(&before[j], true);
            if b.is_constant() {
                fixed = fixed.mul::<true>(&Rt::from_iso(&exp_twist(&b.twist(&[]))));
                b = Op::Identity;
            }
            let mut a = Op::new(&after[j], false);
            if a.is_constant() {
                motion = motion.mul::<true>(&Rt::from_iso(&exp_twist(&a.twist(&[]))));
                a = Op::Identity;
            }
            let mut fixed_motion = fixed.mul::<true>(&motion);
            if let Op::Translation { v0, terms } = &mut b {
                // F · Tr(v) · M = (R_F, t_F + R_F v) · M: fold v₀, keep R_F v_i per parameter.
                fixed_motion.t += fixed.r * *v0;
                *v0 = Vector3::zeros();
                for (_, w) in terms.iter_mut() {
                    *w = fixed.r * *w;
                }
            }
            number(&mut b);
            number(&mut a);
            let clearance = match clearances[j] {
                None => ClearanceOp::None,
                Some(c) if c.slots.iter().all(|s| matches!(s, Slot::Const(_))) => {
                    ClearanceOp::Const(Rt::from_iso(&exp_twist(&c.screw(&[]))))
                }
                Some(c) => ClearanceOp::Param(c),
            };
            let dh = if matches!(b, Op::Identity | Op::Translation { .. }) { dh_form(&fixed_motion.r) } else { None };
            let merge_z = dh.is_some() && matches!(a, Op::Axis { axis: 2, slot: Some(_), .. });
            steps.push(JointStep { fixed, motion, fixed_motion, before: b, after: a, clearance, dh, merge_z });
        }
        // Fold the base into the first joint's fixed product when nothing acts before its motion.
        let mut base = Rt::from_iso(&(outer * chain.base));
        let folded_base = match steps.first_mut() {
            Some(s0) if matches!(s0.before, Op::Identity | Op::Translation { .. }) => {
                s0.fixed_motion = base.mul::<true>(&s0.fixed_motion);
                if let Op::Translation { terms, .. } = &mut s0.before {
                    for (_, w) in terms.iter_mut() {
                        *w = base.r * *w;
                    }
                }
                s0.dh = None;
                s0.merge_z = false;
                base = Rt::IDENTITY;
                true
            }
            _ => false,
        };
        let mut tool = Rt::from_iso(&chain.tool);
        let groups = commuting_runs(&tool_terms);
        let mut tool_op = Op::new(groups.first().map_or(&[][..], Vec::as_slice), false);
        if tool_op.is_constant() && groups.len() <= 1 {
            tool = tool.mul::<true>(&Rt::from_iso(&exp_twist(&tool_op.twist(&[]))));
            tool_op = Op::Identity;
        }
        number(&mut tool_op);
        let mut tool_extra: Vec<Op> = groups.iter().skip(1).map(|g| Op::new(g, false)).collect();
        for op in &mut tool_extra {
            number(op);
        }
        let nominal = outer * chain.pose(q);
        let mut angle_offsets = vec![0.0; axis_angles];
        let mut angle_terms = Vec::new();
        let ops =
            steps.iter().flat_map(|s| [&s.before, &s.after]).chain(std::iter::once(&tool_op)).chain(tool_extra.iter());
        for op in ops {
            if let Op::Axis { a0, rot, slot: Some(k), .. } = op {
                angle_offsets[*k] = *a0;
                angle_terms.extend(rot.iter().map(|&(i, c)| (*k, i, c)));
            }
        }
        Self {
            dim: inputs.dim(),
            columns,
            axis_angles,
            folded_base,
            angle_offsets,
            angle_terms,
            steps,
            fixed: Box::new(Fixed { base, tool, tool_op, tool_extra, nominal, nominal_rt: Rt::from_iso(&nominal) }),
        }
    }

    /// The sines and cosines of every axis rotation at `x`, in their `slot` order; the three
    /// buffers are as long as `axis_angles` rounded up to a multiple of 2.
    #[allow(clippy::inline_always)] // measured: without it the hot path is not inlined
    #[inline(always)]
    fn axis_sin_cos(&self, x: &[f64], angles: &mut [f64], sin: &mut [f64], cos: &mut [f64]) {
        let k = self.angle_offsets.len();
        angles[..k].copy_from_slice(&self.angle_offsets);
        for &(slot, i, c) in &self.angle_terms {
            angles[slot] += c * x[i];
        }
        // Pairs: the width of the SIMD registers of the baseline x86-64 target (SSE2).
        let m = k.div_ceil(2) * 2;
        for ((a, s), c) in angles[..m].chunks_exact(2).zip(sin.chunks_exact_mut(2)).zip(cos.chunks_exact_mut(2)) {
            let (ss, cc) = sin_cos_lanes(&[a[0], a[1]]);
            s.copy_from_slice(&ss);
            c.copy_from_slice(&cc);
        }
    }

    /// The perturbed pose as a rotation matrix and translation. With `ROT = false` the rotation
    /// of the last factor may be left out (the translation is exact); with `TRANS = false` the
    /// translation is not computed.
    #[allow(clippy::inline_always)] // measured: without it the hot path is not inlined
    #[inline(always)]
    fn forward<const ROT: bool, const TRANS: bool>(&self, x: &[f64]) -> Rt {
        if self.axis_angles <= STACK_ANGLES {
            let mut angles = [0.0; STACK_ANGLES];
            let mut sin = [0.0; STACK_ANGLES];
            let mut cos = [0.0; STACK_ANGLES];
            self.axis_sin_cos(x, &mut angles, &mut sin, &mut cos);
            self.forward_with::<ROT, TRANS>(x, &sin, &cos, None)
        } else {
            self.forward_heap::<ROT, TRANS>(x, None)
        }
    }

    /// [`Self::forward`] with more axis rotations than fit on the stack.
    #[inline(never)]
    fn forward_heap<const ROT: bool, const TRANS: bool>(&self, x: &[f64], factors: Option<&[Rt]>) -> Rt {
        let n = self.axis_angles.div_ceil(2) * 2;
        let (mut angles, mut sin, mut cos) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.axis_sin_cos(x, &mut angles, &mut sin, &mut cos);
        self.forward_with::<ROT, TRANS>(x, &sin, &cos, factors)
    }

    /// The factors `exp(δe_j^)` of the uncertain clearances at `x`, in joint order, for
    /// [`ExactModel::perturbed_matrix_with`]: a solver that evaluates the chain many times at
    /// the same clearances (the loop closure of a closed chain) computes them once.
    pub fn clearance_factors(&self, x: &[f64], out: &mut ClearanceFactors) {
        out.0.clear();
        for s in &self.steps {
            if let ClearanceOp::Param(c) = &s.clearance {
                let (r, t) = crate::se3::exp_twist_matrix_direct(&c.screw(x));
                out.0.push(Rt { r, t });
            }
        }
    }

    /// [`ExactModel::perturbed_matrix`] with the clearance factors of
    /// [`ExactModel::clearance_factors`] (computed at the same clearance values).
    pub fn perturbed_matrix_with(&self, x: &[f64], factors: &ClearanceFactors) -> (Matrix3<f64>, Vector3<f64>) {
        let t = if self.axis_angles <= STACK_ANGLES {
            let mut angles = [0.0; STACK_ANGLES];
            let mut sin = [0.0; STACK_ANGLES];
            let mut cos = [0.0; STACK_ANGLES];
            self.axis_sin_cos(x, &mut angles, &mut sin, &mut cos);
            self.forward_with::<true, true>(x, &sin, &cos, Some(&factors.0))
        } else {
            self.forward_heap::<true, true>(x, Some(&factors.0))
        };
        (t.r, t.t)
    }

    /// The perturbed chain at `x` (clearance factors of [`ExactModel::clearance_factors`]) cut
    /// right after the motion and after-site displacement of each joint in `cuts` (ascending):
    /// `out` receives the segments `S₀, …, S_m` (`m = cuts.len()`), each as a rotation matrix and
    /// a translation, whose product is [`ExactModel::perturbed_matrix_with`] at `x`. A solver
    /// that varies parameters acting only at those sites (the passive corrections of a closed
    /// chain, zero in `x`) inserts their displacements between the segments instead of
    /// evaluating the whole chain again.
    pub fn segments_with(
        &self,
        x: &[f64],
        factors: &ClearanceFactors,
        cuts: &[usize],
        out: &mut Vec<(Matrix3<f64>, Vector3<f64>)>,
    ) {
        out.clear();
        let mut next = 0;
        let mut hook = |j: usize, t: &mut Rt| {
            if next < cuts.len() && cuts[next] == j {
                out.push((t.r, t.t));
                *t = Rt::IDENTITY;
                next += 1;
            }
        };
        let n = self.axis_angles.div_ceil(2) * 2;
        let t = if n <= STACK_ANGLES {
            let mut angles = [0.0; STACK_ANGLES];
            let mut sin = [0.0; STACK_ANGLES];
            let mut cos = [0.0; STACK_ANGLES];
            self.axis_sin_cos(x, &mut angles, &mut sin, &mut cos);
            self.forward_hooked::<true, true>(x, &sin, &cos, Some(&factors.0), &mut hook)
        } else {
            let (mut angles, mut sin, mut cos) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            self.axis_sin_cos(x, &mut angles, &mut sin, &mut cos);
            self.forward_hooked::<true, true>(x, &sin, &cos, Some(&factors.0), &mut hook)
        };
        out.push((t.r, t.t));
    }

    #[allow(clippy::inline_always)] // measured: without it the hot path is not inlined
    #[inline(always)]
    fn forward_with<const ROT: bool, const TRANS: bool>(
        &self,
        x: &[f64],
        sin: &[f64],
        cos: &[f64],
        factors: Option<&[Rt]>,
    ) -> Rt {
        self.forward_hooked::<ROT, TRANS>(x, sin, cos, factors, &mut |_, _| {})
    }

    /// [`Self::forward_with`], calling `hook(j, t)` with the product so far right after joint
    /// `j`'s motion and after-site displacement (before its clearance).
    #[allow(clippy::inline_always)] // measured: without it the hot path is not inlined
    #[inline(always)]
    fn forward_hooked<const ROT: bool, const TRANS: bool>(
        &self,
        x: &[f64],
        sin: &[f64],
        cos: &[f64],
        factors: Option<&[Rt]>,
        hook: &mut impl FnMut(usize, &mut Rt),
    ) -> Rt {
        let mut next_factor = 0;
        let sc = |op: &Op| match op {
            Op::Axis { slot: Some(k), .. } => (sin[*k], cos[*k]),
            _ => (0.0, 1.0),
        };
        let mut t = self.fixed.base;
        for (k, s) in self.steps.iter().enumerate() {
            match &s.before {
                Op::Identity | Op::Translation { .. } => {
                    let mut g = s.fixed_motion.t;
                    if TRANS && let Op::Translation { terms, .. } = &s.before {
                        for (i, w) in terms {
                            g += w * x[*i];
                        }
                    }
                    if k == 0 && self.folded_base {
                        t = Rt { r: s.fixed_motion.r, t: g };
                    } else {
                        if TRANS {
                            t.t += t.r * g;
                        }
                        if let Some([ca, sa, cp, sp]) = s.dh {
                            // t.r · Rx(α) · Rz(φ (+ a)): two rotations of two columns each.
                            let (cp, sp) = if s.merge_z {
                                let (sz, cz) = sc(&s.after);
                                (cp * cz - sp * sz, sp * cz + cp * sz)
                            } else {
                                (cp, sp)
                            };
                            if ca == 0.0 {
                                // Rx(±π/2): a signed swap of two columns.
                                let c1 = t.r.column(1).into_owned();
                                let c2 = t.r.column(2).into_owned();
                                t.r.set_column(1, &(c2 * sa));
                                t.r.set_column(2, &(c1 * -sa));
                            } else if sa != 0.0 || ca != 1.0 {
                                rotate_columns(&mut t.r, 1, 2, sa, ca);
                            }
                            rotate_columns(&mut t.r, 0, 1, sp, cp);
                        } else {
                            t.r *= s.fixed_motion.r;
                        }
                    }
                }
                op => {
                    t = t.mul::<TRANS>(&s.fixed);
                    op.apply::<TRANS>(&mut t, x, sc(op));
                    t = t.mul::<TRANS>(&s.motion);
                }
            }
            if s.merge_z {
                if let Op::Axis { b0, trans, .. } = &s.after
                    && TRANS
                {
                    let b = trans.iter().fold(*b0, |acc, (i, c)| acc + c * x[*i]);
                    t.t += t.r.column(2) * b;
                }
            } else {
                s.after.apply::<TRANS>(&mut t, x, sc(&s.after));
            }
            hook(k, &mut t);
            match &s.clearance {
                ClearanceOp::None => {}
                ClearanceOp::Const(c) => t = t.mul::<TRANS>(c),
                ClearanceOp::Param(c) => {
                    let f = if let Some(f) = factors {
                        next_factor += 1;
                        f[next_factor - 1]
                    } else {
                        let (r, p) = exp_twist_matrix(&c.screw(x));
                        Rt { r, t: p }
                    };
                    t = t.mul::<TRANS>(&f);
                }
            }
        }
        if !ROT && self.fixed.tool_op == Op::Identity && self.fixed.tool_extra.is_empty() {
            return Rt { r: t.r, t: t.t + t.r * self.fixed.tool.t };
        }
        if self.fixed.tool.r == Matrix3::identity() {
            if TRANS {
                t.t += t.r * self.fixed.tool.t;
            }
        } else {
            t = t.mul::<TRANS>(&self.fixed.tool);
        }
        self.fixed.tool_op.apply::<TRANS>(&mut t, x, sc(&self.fixed.tool_op));
        for op in &self.fixed.tool_extra {
            op.apply::<TRANS>(&mut t, x, sc(op));
        }
        t
    }

    /// The perturbed end-effector pose for the parameter vector `x`.
    pub fn perturbed_pose(&self, x: &[f64]) -> Iso3 {
        self.forward::<true, true>(x).to_iso()
    }

    /// The perturbed end-effector pose for `x` as a rotation matrix and a translation (no
    /// conversion to a quaternion: the closure solver's inner loop).
    #[inline]
    pub fn perturbed_matrix(&self, x: &[f64]) -> (Matrix3<f64>, Vector3<f64>) {
        let t = self.forward::<true, true>(x);
        (t.r, t.t)
    }

    /// The nominal end-effector pose.
    pub fn nominal_pose(&self) -> &Iso3 {
        &self.fixed.nominal
    }

    /// The translation error `p′ − p` (base frame, length unit) alone: the last three entries of
    /// [`PoseErrorModel::pose_error`], without the rotation of the last factor and the log map.
    #[inline]
    pub fn translation_error(&self, x: &[f64]) -> Vector3<f64> {
        self.forward::<false, true>(x).t - self.fixed.nominal_rt.t
    }

    /// The rotation error `log(R′Rᵀ)` (base frame, radians) alone: the first three entries of
    /// [`PoseErrorModel::pose_error`], without the translations (Murray, Li & Sastry 1994,
    /// Eq. 2.18, via [`log_so3`]).
    #[inline]
    pub fn rotation_error(&self, x: &[f64]) -> Vector3<f64> {
        log_so3(&(self.forward::<true, false>(x).r * self.fixed.nominal_rt.r.transpose()))
    }

    /// The pose error and its exact derivatives `∂δp/∂x` (6 × columns, where columns is
    /// [`PoseErrorModel::dim`], or larger if the inputs index a longer `x`), in one pass.
    ///
    /// Each factor `exp(ξ(x))` of the perturbed chain contributes, for `∂ξ/∂x_i = ξ_i`, the
    /// body twist `η = 𝒥_r(ξ) ξ_i` at the perturbed frame F right after it (Barfoot & Furgale
    /// 2014, Eq. 102, [`se3_right_jacobian`]; `η = ξ_i` when the twists of the factor commute,
    /// as for translations and coordinate-axis screws); a clearance screw uses
    /// `ξ_i = ∂δe/∂λ_k` (fuzzy paper Eq. 1 differentiated). In the base frame this moves the end
    /// effector by `ω = R_F η_ω`, `ṗ′ = R_F η_v + ω × (p′ − p_F)` (the adjoint map, fuzzy paper
    /// Eq. 5), and the rotation error by `J_l⁻¹(δr) ω` (Barfoot & Furgale 2014, Eq. 99,
    /// [`so3_left_jacobian_inverse`]). At `x = 0` it equals [`super::linear::LinearModel::jacobian_x`].
    pub fn pose_error_and_jacobian(&self, x: &[f64]) -> (Twist, Matrix6xX<f64>) {
        let mut jac = Matrix6xX::zeros(self.columns);
        let mut t = self.fixed.base; // the identity when folded into the first step
        let none = (0.0, 1.0);
        let sc = |op: &Op, x: &[f64]| if op.axis_rotates() { sin_cos(op.axis_angle(x)) } else { none };
        for s in &self.steps {
            match &s.before {
                Op::Identity => t = t.mul::<true>(&s.fixed_motion),
                Op::Translation { terms, .. } => {
                    let mut g = s.fixed_motion;
                    for (i, w) in terms {
                        g.t += w * x[*i];
                        // ω = 0: the frame's position does not matter, R_site v_i = R_T (R_F v_i).
                        add_column(&mut jac, *i, &Vector3::zeros(), &(t.r * w));
                    }
                    t = t.mul::<true>(&g);
                }
                op => {
                    t = t.mul::<true>(&s.fixed);
                    op.apply::<true>(&mut t, x, sc(op, x));
                    op.record(&t, x, &mut jac);
                    t = t.mul::<true>(&s.motion);
                }
            }
            s.after.apply::<true>(&mut t, x, sc(&s.after, x));
            s.after.record(&t, x, &mut jac);
            match &s.clearance {
                ClearanceOp::None => {}
                ClearanceOp::Const(c) => t = t.mul::<true>(c),
                ClearanceOp::Param(c) => {
                    let screw = c.screw(x);
                    let (r, p) = exp_twist_matrix(&screw);
                    t = t.mul::<true>(&Rt { r, t: p });
                    let jr = se3_right_jacobian(&screw);
                    let d = c.screw_derivatives(x);
                    for (k, slot) in c.slots.iter().enumerate() {
                        if let Slot::Param(i) = slot {
                            insert_twist(&mut jac, *i, &t, &(jr * d[k]));
                        }
                    }
                }
            }
        }
        t = t.mul::<true>(&self.fixed.tool);
        self.fixed.tool_op.apply::<true>(&mut t, x, sc(&self.fixed.tool_op, x));
        self.fixed.tool_op.record(&t, x, &mut jac);
        for op in &self.fixed.tool_extra {
            op.apply::<true>(&mut t, x, sc(op, x));
            op.record(&t, x, &mut jac);
        }
        let dr = log_so3(&(t.r * self.fixed.nominal_rt.r.transpose()));
        let dt = t.t - self.fixed.nominal_rt.t;
        let jinv = so3_left_jacobian_inverse(&dr);
        for mut col in jac.column_iter_mut() {
            let w = Vector3::new(col[0], col[1], col[2]);
            let v = Vector3::new(col[3], col[4], col[5]) + w.cross(&t.t);
            let w = jinv * w;
            for k in 0..3 {
                col[k] = w[k];
                col[k + 3] = v[k];
            }
        }
        (Twist::new(dr.x, dr.y, dr.z, dt.x, dt.y, dt.z), jac)
    }

    /// The exact derivatives `∂δp/∂x` at `x`, analytically (see
    /// [`ExactModel::pose_error_and_jacobian`], of which this is the second part).
    pub fn jacobian_x(&self, x: &[f64]) -> Matrix6xX<f64> {
        self.pose_error_and_jacobian(x).1
    }
}

/// One value for two samples (lanes): the evaluation of two samples side by side, which the
/// compiler maps onto the two-lane SIMD registers of the baseline x86-64 target.
type Pair = [f64; 2];

/// `r ← r · Rot_z` on columns `i`, `j` of two lanes, as [`rotate_columns`].
#[inline]
#[allow(clippy::needless_range_loop)] // lane-by-lane index loops are what the vectoriser maps
fn rotate_pair(r: &mut [[Pair; 3]; 3], i: usize, j: usize, s: Pair, c: Pair) {
    for row in 0..3 {
        for l in 0..2 {
            let (ci, cj) = (r[i][row][l], r[j][row][l]);
            r[i][row][l] = ci * c[l] + cj * s[l];
            r[j][row][l] = cj * c[l] - ci * s[l];
        }
    }
}

impl JointStep {
    /// The sines and cosines of the DH angle `φ` (`sp`, `cp`) of `N` samples, with the z-axis
    /// `after` rotation merged in when [`JointStep::merge_z`]: `φ + a` per lane.
    fn z_pair<const N: usize>(
        &self,
        sp: f64,
        cp: f64,
        sin: &[[f64; N]; STACK_ANGLES],
        cos: &[[f64; N]; STACK_ANGLES],
    ) -> ([f64; N], [f64; N]) {
        match (&self.after, self.merge_z) {
            (Op::Axis { slot: Some(a), .. }, true) => {
                let (sz, cz) = (sin[*a], cos[*a]);
                (std::array::from_fn(|l| sp * cz[l] + cp * sz[l]), std::array::from_fn(|l| cp * cz[l] - sp * sz[l]))
            }
            _ => ([sp; N], [cp; N]),
        }
    }
}

/// Samples a block of `ExactModel::translation_block` takes: its scratch (the sines and cosines
/// of every axis rotation and the tool points of the block, 17 KB) stays in the L1 cache.
pub const BLOCK: usize = 64;

/// Scratch of [`ExactModel::translation_block`].
struct BlockScratch {
    sin: [[f64; BLOCK]; STACK_ANGLES],
    cos: [[f64; BLOCK]; STACK_ANGLES],
    angle: [f64; BLOCK],
    v: [[f64; BLOCK]; 3],
    b: [f64; BLOCK],
    g: [[f64; BLOCK]; 3],
}

impl Default for BlockScratch {
    fn default() -> Self {
        let z = [0.0; BLOCK];
        Self { sin: [z; STACK_ANGLES], cos: [z; STACK_ANGLES], angle: z, v: [z; 3], b: z, g: [z; 3] }
    }
}

/// How a DH joint's `Rx(α)` acts in [`dh_step`]: not at all, `α = ±π/2` exactly
/// (`(x, −sin α · z, sin α · y)`), or in general.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Alpha {
    None,
    Quarter,
    General,
}

/// `out ← s₀ + Σ c·x`, the terms in order, over a block (the sums the lane-by-lane form
/// accumulates one term at a time, so the same bits).
#[allow(clippy::inline_always)] // inlined into the chosen instruction set's copy
#[inline(always)]
fn sum_terms<'a>(out: &mut [f64], s0: f64, mut terms: impl Iterator<Item = (f64, &'a [f64])>) {
    match terms.next() {
        None => out.fill(s0),
        Some((c, x)) => {
            for (o, x) in out.iter_mut().zip(x) {
                *o = s0 + c * x;
            }
            for (c, x) in terms {
                for (o, x) in out.iter_mut().zip(x) {
                    *o += c * x;
                }
            }
        }
    }
}

/// A per-sample value of [`dh_step`] over a block: a constant (`f64`), a block array
/// (`&[f64]`) or a one-term sum [`OneTerm`], formed where it is used instead of through an array.
trait Lanes: Copy {
    /// The first `n` samples.
    fn cut(self, n: usize) -> Self;
    /// Sample `l`.
    fn at(self, l: usize) -> f64;
}

#[allow(clippy::inline_always)] // inlined into the joint's loop
impl Lanes for f64 {
    #[inline(always)]
    fn cut(self, _: usize) -> Self {
        self
    }
    #[inline(always)]
    fn at(self, _: usize) -> f64 {
        self
    }
}

#[allow(clippy::inline_always)] // inlined into the joint's loop
impl Lanes for &[f64] {
    #[inline(always)]
    fn cut(self, n: usize) -> Self {
        &self[..n]
    }
    #[inline(always)]
    fn at(self, l: usize) -> f64 {
        self[l]
    }
}

/// `s₀ + c·x` per sample: the one-term case of [`sum_terms`], the same operation.
#[derive(Clone, Copy)]
struct OneTerm<'a> {
    s0: f64,
    c: f64,
    x: &'a [f64],
}

#[allow(clippy::inline_always)] // inlined into the joint's loop
impl Lanes for OneTerm<'_> {
    #[inline(always)]
    fn cut(self, n: usize) -> Self {
        Self { x: &self.x[..n], ..self }
    }
    #[inline(always)]
    fn at(self, l: usize) -> f64 {
        self.s0 + self.c * self.x[l]
    }
}

/// One DH joint of [`ExactModel::translation_block`] on a block, in one loop over its samples:
/// `v₂ += b` (the z screw's translation, with `HAS_B`), `v ← Rz(φ + θ) v` (`θ` the z screw's
/// angle by its sine `sz` and cosine `cz` with `MERGED`, else `v ← Rz(φ) v`), `v ← Rx(α) v`
/// ([`Alpha`] `0`, `1`, `2` = `ALPHA`) and `v += g`: the operations of the lane-by-lane form.
/// `b` and `g` are constants, arrays or one-term sums ([`Lanes`]), the same values either way.
#[allow(clippy::inline_always)] // inlined into the chosen instruction set's copy
#[inline(always)]
fn dh_step<const MERGED: bool, const ALPHA: u8, const HAS_B: bool, B: Lanes, G: Lanes>(
    v: [&mut [f64]; 3],
    sz: &[f64],
    cz: &[f64],
    b: B,
    g: [G; 3],
    [ca, sa, cp, sp]: [f64; 4],
) {
    let [v0, v1, v2] = v;
    let n = v0.len();
    let (v1, v2) = (&mut v1[..n], &mut v2[..n]);
    let b = if HAS_B { b.cut(n) } else { b };
    let [g0, g1, g2] = g;
    let (g0, g1, g2) = (g0.cut(n), g1.cut(n), g2.cut(n));
    let (sz, cz) = if MERGED { (&sz[..n], &cz[..n]) } else { (sz, cz) };
    for l in 0..n {
        let z = if HAS_B { v2[l] + b.at(l) } else { v2[l] };
        let (s2, c2) = if MERGED { (sp * cz[l] + cp * sz[l], cp * cz[l] - sp * sz[l]) } else { (sp, cp) };
        let (a, bb) = (v0[l], v1[l]);
        let (x, y) = (c2 * a - s2 * bb, s2 * a + c2 * bb);
        let (y, z) = match ALPHA {
            1 => (-sa * z, sa * y),
            2 => (ca * y - sa * z, sa * y + ca * z),
            _ => (y, z),
        };
        v0[l] = x + g0.at(l);
        v1[l] = y + g1.at(l);
        v2[l] = z + g2.at(l);
    }
}

/// [`dh_step`] with its kinds chosen: the z screw's angle merged (its sines and cosines), the
/// [`Alpha`] kind, and whether the joint has a z screw's translation `b`.
#[allow(clippy::inline_always)] // inlined into the chosen instruction set's copy
#[inline(always)]
fn dh_dispatch<B: Lanes, G: Lanes>(
    v: [&mut [f64]; 3],
    merged: Option<(&[f64], &[f64])>,
    alpha: Alpha,
    has_b: bool,
    b: B,
    gs: [G; 3],
    dh: [f64; 4],
) {
    let e: &[f64] = &[];
    match (merged, alpha, has_b) {
        (Some((s, c)), Alpha::Quarter, true) => dh_step::<true, 1, true, B, G>(v, s, c, b, gs, dh),
        (Some((s, c)), Alpha::General, true) => dh_step::<true, 2, true, B, G>(v, s, c, b, gs, dh),
        (Some((s, c)), Alpha::None, true) => dh_step::<true, 0, true, B, G>(v, s, c, b, gs, dh),
        (_, Alpha::Quarter, true) => dh_step::<false, 1, true, B, G>(v, e, e, b, gs, dh),
        (_, Alpha::Quarter, false) => dh_step::<false, 1, false, B, G>(v, e, e, b, gs, dh),
        (_, Alpha::General, true) => dh_step::<false, 2, true, B, G>(v, e, e, b, gs, dh),
        (_, Alpha::General, false) => dh_step::<false, 2, false, B, G>(v, e, e, b, gs, dh),
        (_, Alpha::None, true) => dh_step::<false, 0, true, B, G>(v, e, e, b, gs, dh),
        (_, Alpha::None, false) => dh_step::<false, 0, false, B, G>(v, e, e, b, gs, dh),
    }
}

impl ExactModel {
    /// Whether the two-sample path applies: the base folded into the first joint, every later
    /// joint of DH form, translations before and z screws after the motions only, no
    /// clearances, nothing uncertain at the tool.
    fn pair_eligible(&self) -> bool {
        self.folded_base
            && self.axis_angles <= STACK_ANGLES
            && self.fixed.tool_op == Op::Identity
            && self.fixed.tool_extra.is_empty()
            && self.steps.iter().enumerate().all(|(k, s)| {
                matches!(s.before, Op::Identity | Op::Translation { .. })
                    && matches!(s.after, Op::Identity | Op::Axis { axis: 2, .. })
                    && s.clearance == ClearanceOp::None
                    && (k == 0 || s.dh.is_some())
            })
    }

    /// The sines and cosines of the axis angles of `N` samples, one lane each (the values of
    /// [`Self::axis_sin_cos`]); `x(l, i)` is input `i` of lane `l`. The angles are accumulated as pairs, so the vector loads of
    /// [`sin_cos_lanes`] read whole stored pairs (no store-forwarding stall).
    #[allow(clippy::needless_range_loop)] // lanes as index loops
    #[allow(clippy::inline_always)] // measured: returned by value, the arrays were copied by memcpy
    #[inline(always)]
    fn lanes_sin_cos<const N: usize>(
        &self,
        x: impl Fn(usize, usize) -> f64,
        sin: &mut [[f64; N]; STACK_ANGLES],
        cos: &mut [[f64; N]; STACK_ANGLES],
    ) {
        let k = self.angle_offsets.len();
        let mut angles = [[0.0; N]; STACK_ANGLES];
        for (a, &o) in angles.iter_mut().zip(&self.angle_offsets) {
            *a = [o; N];
        }
        for &(slot, i, c) in &self.angle_terms {
            let a = angles[slot];
            angles[slot] = std::array::from_fn(|l| a[l] + c * x(l, i));
        }
        // The values of the two-lane path whatever N: `sin_cos_lanes` picks one polynomial for
        // all its lanes, so all N lanes together where every pair picks the same (nearly always),
        // else pair by pair.
        for j in 0..k {
            let a = &angles[j];
            let first = sin_cos_branch(&a[..2]);
            if N == 2 || a.chunks_exact(2).all(|p| sin_cos_branch(p) == first) {
                (sin[j], cos[j]) = sin_cos_lanes(a);
                continue;
            }
            for p in 0..N / 2 {
                let (s, c) = sin_cos_lanes(&[angles[j][2 * p], angles[j][2 * p + 1]]);
                sin[j][2 * p..2 * p + 2].copy_from_slice(&s);
                cos[j][2 * p..2 * p + 2].copy_from_slice(&c);
            }
        }
    }

    /// The perturbed poses of two samples at once (same operations as [`Self::forward`], lane
    /// by lane) up to the tool translation, without the tool's rotation: `(r[col][row], t)`.
    /// Only when [`Self::pair_eligible`].
    #[allow(clippy::type_complexity, clippy::needless_range_loop)] // lanes as index loops
    fn forward_pair(&self, x: [&[f64]; 2]) -> ([[Pair; 3]; 3], [Pair; 3]) {
        let (mut sin, mut cos) = ([[0.0; 2]; STACK_ANGLES], [[0.0; 2]; STACK_ANGLES]);
        self.lanes_sin_cos(|l, i| x[l][i], &mut sin, &mut cos);
        let lane_sc = |k: usize| (sin[k], cos[k]);
        let mut r = [[[0.0; 2]; 3]; 3];
        let mut t = [[0.0; 2]; 3];
        for (k, s) in self.steps.iter().enumerate() {
            let fm = &s.fixed_motion;
            let mut g = [[fm.t.x; 2], [fm.t.y; 2], [fm.t.z; 2]];
            if let Op::Translation { terms, .. } = &s.before {
                for (i, w) in terms {
                    for l in 0..2 {
                        let v = x[l][*i];
                        for c in 0..3 {
                            g[c][l] += w[c] * v;
                        }
                    }
                }
            }
            if k == 0 {
                for c in 0..3 {
                    for row in 0..3 {
                        r[c][row] = [fm.r[(row, c)]; 2];
                    }
                }
                t = g;
            } else {
                for row in 0..3 {
                    for l in 0..2 {
                        t[row][l] += r[0][row][l] * g[0][l] + r[1][row][l] * g[1][l] + r[2][row][l] * g[2][l];
                    }
                }
                let [ca, sa, cp, sp] = s.dh.unwrap_or([1.0, 0.0, 1.0, 0.0]);
                if ca == 0.0 {
                    let (c1, c2) = (r[1], r[2]);
                    for row in 0..3 {
                        for l in 0..2 {
                            r[1][row][l] = c2[row][l] * sa;
                            r[2][row][l] = c1[row][l] * -sa;
                        }
                    }
                } else if sa != 0.0 || ca != 1.0 {
                    rotate_pair(&mut r, 1, 2, [sa; 2], [ca; 2]);
                }
                let (sp2, cp2) = s.z_pair(sp, cp, &sin, &cos);
                rotate_pair(&mut r, 0, 1, sp2, cp2);
            }
            if let Op::Axis { b0, trans, slot, .. } = &s.after {
                for l in 0..2 {
                    let b = trans.iter().fold(*b0, |acc, (i, c)| acc + c * x[l][*i]);
                    for row in 0..3 {
                        t[row][l] += r[2][row][l] * b;
                    }
                }
                if !s.merge_z
                    && let Some(a) = slot
                {
                    let (sz, cz) = lane_sc(*a);
                    rotate_pair(&mut r, 0, 1, sz, cz);
                }
            }
        }
        let tool = &self.fixed.tool;
        for row in 0..3 {
            for l in 0..2 {
                t[row][l] += r[0][row][l] * tool.t.x + r[1][row][l] * tool.t.y + r[2][row][l] * tool.t.z;
            }
        }
        (r, t)
    }

    /// The perturbed tool points of `N` samples at once, lane by lane: the reading of
    /// [`Self::translation_block`] that its test holds it to (and the form it replaced; the block
    /// form does the same operations a factor at a time over a whole block). `x(l, i)` is input
    /// `i` of lane `l`. Only when [`Self::pair_eligible`].
    #[cfg(test)]
    #[allow(clippy::needless_range_loop)] // lanes as index loops
    fn translation_lanes<const N: usize>(&self, x: impl Fn(usize, usize) -> f64 + Copy) -> [[f64; N]; 3] {
        let (mut sin, mut cos) = ([[0.0; N]; STACK_ANGLES], [[0.0; N]; STACK_ANGLES]);
        self.lanes_sin_cos(x, &mut sin, &mut cos);
        let lane_sc = |k: usize| (sin[k], cos[k]);
        // v ← Rz(θ) v for the lanes' (sin θ, cos θ).
        let rz = |v: &mut [[f64; N]; 3], s: [f64; N], c: [f64; N]| {
            for l in 0..N {
                let (a, b) = (v[0][l], v[1][l]);
                v[0][l] = c[l] * a - s[l] * b;
                v[1][l] = s[l] * a + c[l] * b;
            }
        };
        let tool = &self.fixed.tool.t;
        let mut v = [[tool.x; N], [tool.y; N], [tool.z; N]];
        for (k, s) in self.steps.iter().enumerate().rev() {
            let fm = &s.fixed_motion;
            if let Op::Axis { b0, trans, slot, .. } = &s.after {
                if !s.merge_z
                    && let Some(a) = slot
                {
                    let (sz, cz) = lane_sc(*a);
                    rz(&mut v, sz, cz);
                }
                // b₀ + Σ c x_i per lane, the terms in order (lanes innermost, for the vectoriser)
                let mut b = [*b0; N];
                for (i, c) in trans {
                    for l in 0..N {
                        b[l] += c * x(l, *i);
                    }
                }
                for l in 0..N {
                    v[2][l] += b[l];
                }
            }
            if k == 0 {
                let r = &fm.r;
                let w = v;
                for row in 0..3 {
                    for l in 0..N {
                        v[row][l] = r[(row, 0)] * w[0][l] + r[(row, 1)] * w[1][l] + r[(row, 2)] * w[2][l];
                    }
                }
            } else {
                let [ca, sa, cp, sp] = s.dh.unwrap_or([1.0, 0.0, 1.0, 0.0]);
                let (sp2, cp2) = s.z_pair(sp, cp, &sin, &cos);
                rz(&mut v, sp2, cp2);
                if ca == 0.0 {
                    // Rx(±π/2): (x, −sin α · z, sin α · y).
                    let (y, z) = (v[1], v[2]);
                    for l in 0..N {
                        v[1][l] = -sa * z[l];
                        v[2][l] = sa * y[l];
                    }
                } else if sa != 0.0 || ca != 1.0 {
                    for l in 0..N {
                        let (y, z) = (v[1][l], v[2][l]);
                        v[1][l] = ca * y - sa * z;
                        v[2][l] = sa * y + ca * z;
                    }
                }
            }
            let mut g = [[fm.t.x; N], [fm.t.y; N], [fm.t.z; N]];
            if let Op::Translation { terms, .. } = &s.before {
                for (i, w) in terms {
                    let xv: [f64; N] = std::array::from_fn(|l| x(l, *i));
                    for c in 0..3 {
                        for l in 0..N {
                            g[c][l] += w[c] * xv[l];
                        }
                    }
                }
            }
            for c in 0..3 {
                for l in 0..N {
                    v[c][l] += g[c][l];
                }
            }
        }
        v
    }

    /// The perturbed tool points minus the nominal one (`p′ − p`) of a block of `out.len()`
    /// samples (even, at most [`BLOCK`]), input `i` of the block's samples being the slice
    /// `x(i)`: the factors of [`Self::forward_pair`] applied to the tool point from the last to
    /// the first (`p′ = T₀(T₁(⋯ T_{n−1}(p_tool)))`), so that each joint rotates one vector
    /// instead of updating a rotation matrix, each factor applied to the whole block in one loop
    /// over its samples (which the compiler maps onto SIMD registers, four samples a register with
    /// AVX2). Every sample's operations are those of the lane-by-lane form
    /// (`translation_lanes` in the tests, the sines and cosines pair by pair by
    /// [`sin_cos_pairs`]), so its bits. Only when [`Self::pair_eligible`].
    #[allow(clippy::inline_always)] // one copy for each instruction set (crate::simd)
    #[inline(always)]
    fn translation_block<'c>(&self, x: impl Fn(usize) -> &'c [f64], sc: &mut BlockScratch, out: &mut [Vector3<f64>]) {
        let n = out.len();
        assert!(n <= BLOCK && n.is_multiple_of(2));
        // The axis angles a₀ + Σ c x_i (the terms in order) and their sines and cosines.
        for (slot, &a0) in self.angle_offsets.iter().enumerate() {
            let a = &mut sc.angle[..n];
            let terms = self.angle_terms.iter().filter(|t| t.0 == slot);
            sum_terms(a, a0, terms.map(|&(_, i, c)| (c, &x(i)[..n])));
            sin_cos_pairs(a, &mut sc.sin[slot][..n], &mut sc.cos[slot][..n]);
        }
        let tool = &self.fixed.tool.t;
        let BlockScratch { sin, cos, v, b, g, .. } = sc;
        let [v0, v1, v2] = v;
        let (v0, v1, v2) = (&mut v0[..n], &mut v1[..n], &mut v2[..n]);
        v0.fill(tool.x);
        v1.fill(tool.y);
        v2.fill(tool.z);
        for (k, s) in self.steps.iter().enumerate().rev() {
            let fm = &s.fixed_motion;
            let b = &mut b[..n];
            let has_b = matches!(s.after, Op::Axis { .. });
            let t = [fm.t.x, fm.t.y, fm.t.z];
            // v ← Rz(θ) v for a z screw not merged into the DH rotation
            if let Op::Axis { slot: Some(a), .. } = &s.after
                && !s.merge_z
            {
                let (sz, cz) = (&sin[*a][..n], &cos[*a][..n]);
                for (((v0, v1), s), c) in v0.iter_mut().zip(v1.iter_mut()).zip(sz).zip(cz) {
                    let (a, b) = (*v0, *v1);
                    *v0 = c * a - s * b;
                    *v1 = s * a + c * b;
                }
            }
            // b₀ + Σ c x_i (the z screw after the motion) and t + Σ w x_i (the translation before
            // it) per sample, the terms in order: into arrays, or (a DH joint's one-term sums and
            // constants) formed in the joint's loop
            let dh_joint = k != 0;
            let b_one = match &s.after {
                Op::Axis { b0, trans, .. } if dh_joint && trans.len() == 1 => {
                    Some(OneTerm { s0: *b0, c: trans[0].1, x: &x(trans[0].0)[..n] })
                }
                Op::Axis { b0, trans, .. } => {
                    sum_terms(b, *b0, trans.iter().map(|&(i, c)| (c, &x(i)[..n])));
                    None
                }
                _ => {
                    b.fill(0.0);
                    None
                }
            };
            let g_kind = match &s.before {
                Op::Translation { terms, .. } if dh_joint && terms.len() == 1 => {
                    let (i, w) = (terms[0].0, terms[0].1);
                    let xi = &x(i)[..n];
                    Ok(Some([0, 1, 2].map(|c| OneTerm { s0: t[c], c: w[c], x: xi })))
                }
                Op::Translation { terms, .. } => {
                    for (c, g) in g.iter_mut().enumerate() {
                        sum_terms(&mut g[..n], t[c], terms.iter().map(|(i, w)| (w[c], &x(*i)[..n])));
                    }
                    Err(())
                }
                _ if dh_joint => Ok(None),
                _ => {
                    for (c, g) in g.iter_mut().enumerate() {
                        g[..n].fill(t[c]);
                    }
                    Err(())
                }
            };
            let [g0, g1, g2] = &*g;
            let (g0, g1, g2) = (&g0[..n], &g1[..n], &g2[..n]);
            let b = &*b;
            if !dh_joint {
                let r = &fm.r;
                let (r00, r01, r02) = (r[(0, 0)], r[(0, 1)], r[(0, 2)]);
                let (r10, r11, r12) = (r[(1, 0)], r[(1, 1)], r[(1, 2)]);
                let (r20, r21, r22) = (r[(2, 0)], r[(2, 1)], r[(2, 2)]);
                for l in 0..n {
                    let (a, b, c) = (v0[l], v1[l], if has_b { v2[l] + b[l] } else { v2[l] });
                    v0[l] = (r00 * a + r01 * b + r02 * c) + g0[l];
                    v1[l] = (r10 * a + r11 * b + r12 * c) + g1[l];
                    v2[l] = (r20 * a + r21 * b + r22 * c) + g2[l];
                }
                continue;
            }
            let dh = s.dh.unwrap_or([1.0, 0.0, 1.0, 0.0]);
            let [ca, sa, ..] = dh;
            let alpha = if ca == 0.0 {
                Alpha::Quarter
            } else if sa != 0.0 || ca != 1.0 {
                Alpha::General
            } else {
                Alpha::None
            };
            let merged = match (&s.after, s.merge_z) {
                (Op::Axis { slot: Some(a), .. }, true) => Some((&sin[*a][..n], &cos[*a][..n])),
                _ => None,
            };
            let v = [&mut *v0, &mut *v1, &mut *v2];
            match (b_one, g_kind) {
                (Some(bo), Ok(Some(go))) => dh_dispatch(v, merged, alpha, has_b, bo, go, dh),
                (Some(bo), Ok(None)) => dh_dispatch(v, merged, alpha, has_b, bo, t, dh),
                (Some(bo), Err(())) => dh_dispatch(v, merged, alpha, has_b, bo, [g0, g1, g2], dh),
                (None, Ok(Some(go))) => dh_dispatch(v, merged, alpha, has_b, b, go, dh),
                (None, Ok(None)) => dh_dispatch(v, merged, alpha, has_b, b, t, dh),
                (None, Err(())) => dh_dispatch(v, merged, alpha, has_b, b, [g0, g1, g2], dh),
            }
        }
        let p = self.fixed.nominal_rt.t;
        for (((o, a), b), c) in out.iter_mut().zip(v0.iter()).zip(v1.iter()).zip(v2.iter()) {
            *o = Vector3::new(a - p.x, b - p.y, c - p.z);
        }
    }

    /// The pose errors of two samples from [`Self::forward_pair`]: `M = R′ (T_tool,R R_nᵀ)` and
    /// its log lane by lane (the series of [`log_so3`] when both rotations are small, else
    /// [`log_so3`] per lane).
    #[allow(clippy::needless_range_loop)] // lanes as index loops
    fn pair_difference(&self, r: &[[Pair; 3]; 3], t: &[Pair; 3]) -> [Twist; 2] {
        let q = self.fixed.tool.r * self.fixed.nominal_rt.r.transpose();
        let mut m = [[[0.0; 2]; 3]; 3]; // m[row][col]
        for row in 0..3 {
            for col in 0..3 {
                for l in 0..2 {
                    m[row][col][l] =
                        r[0][row][l] * q[(0, col)] + r[1][row][l] * q[(1, col)] + r[2][row][l] * q[(2, col)];
                }
            }
        }
        let p = &self.fixed.nominal_rt.t;
        let dt = |l: usize| Vector3::new(t[0][l] - p.x, t[1][l] - p.y, t[2][l] - p.z);
        let a: [Vector3<f64>; 2] = std::array::from_fn(|l| {
            Vector3::new(m[2][1][l] - m[1][2][l], m[0][2][l] - m[2][0][l], m[1][0][l] - m[0][1][l]) * 0.5
        });
        let c: Pair = std::array::from_fn(|l| 0.5 * (m[0][0][l] + m[1][1][l] + m[2][2][l] - 1.0));
        let s2: Pair = std::array::from_fn(|l| a[l].norm_squared());
        let small = (0..2).all(|l| c[l] > 0.0 && s2[l] < 0.01);
        std::array::from_fn(|l| {
            let dr = if small {
                a[l] * asin_ratio_small(s2[l])
            } else {
                log_so3(&Matrix3::from_fn(|row, col| m[row][col][l]))
            };
            let d = dt(l);
            Twist::new(dr.x, dr.y, dr.z, d.x, d.y, d.z)
        })
    }

    /// Translation errors `p′ − p` of many parameter vectors stored one after another in `xs`
    /// (as [`ExactModel::translation_error`]; by blocks of samples, as
    /// [`ExactModel::translation_error_columns`], where the chain allows).
    pub fn translation_error_batch(&self, xs: &[f64], out: &mut [Vector3<f64>]) {
        let (d, n) = (self.dim.max(1), out.len());
        let mut columns = vec![0.0; d * n];
        for (j, x) in xs.chunks_exact(d).take(n).enumerate() {
            for (i, v) in x.iter().enumerate() {
                columns[i * n + j] = *v;
            }
        }
        self.translation_error_columns(&columns, n, out);
    }

    /// Translation errors of `out.len()` samples stored by input: input `i` of sample `j` at
    /// `columns[i · stride + j]` (the layout block sampling draws; no assembly of rows). The
    /// same values as [`ExactModel::translation_error_batch`] on the assembled rows: blocks of
    /// [`BLOCK`] samples where the chain allows (`pair_eligible`), with AVX2 where the CPU
    /// has it (the same bits, see `translation_errors_with`), the rest one by one.
    pub fn translation_error_columns(&self, columns: &[f64], stride: usize, out: &mut [Vector3<f64>]) {
        self.translation_errors_with(Isa::detect(), columns, stride, out);
    }

    /// [`Self::translation_error_columns`] with the instruction set `isa`: blocks of [`BLOCK`]
    /// samples by [`Self::translation_block`] (with AVX2, its loops over the block in 256-bit
    /// registers; no FMA, see `crate::simd`, so the same bits on every machine), a last odd
    /// sample by [`ExactModel::translation_error`].
    fn translation_errors_with(&self, isa: Isa, columns: &[f64], stride: usize, out: &mut [Vector3<f64>]) {
        let mut done = 0;
        if self.dim > 0 && self.pair_eligible() {
            let even = out.len() / 2 * 2;
            let (lanes, _) = out.split_at_mut(even);
            // (inlined into the AVX2 copy: a closure left out of line would be compiled for the
            // baseline target)
            #[allow(clippy::inline_always)]
            isa.run(
                #[inline(always)]
                || {
                    let mut scratch = BlockScratch::default();
                    for (b, o) in lanes.chunks_mut(BLOCK).enumerate() {
                        let (j0, n) = (b * BLOCK, o.len());
                        self.translation_block(|i| &columns[i * stride + j0..i * stride + j0 + n], &mut scratch, o);
                    }
                },
            );
            done = even;
        }
        let mut row = vec![0.0; self.dim];
        for (j, o) in out.iter_mut().enumerate().skip(done) {
            for (i, v) in row.iter_mut().enumerate() {
                *v = columns[i * stride + j];
            }
            *o = self.translation_error(&row);
        }
    }

    /// `[log(R′Rᵀ); p′ − p]` from the perturbed pose.
    #[inline]
    fn difference(&self, t: &Rt) -> Twist {
        let dr = log_so3(&(t.r * self.fixed.nominal_rt.r.transpose()));
        let dt = t.t - self.fixed.nominal_rt.t;
        Twist::new(dr.x, dr.y, dr.z, dt.x, dt.y, dt.z)
    }
}

impl PoseErrorModel for ExactModel {
    fn dim(&self) -> usize {
        self.dim
    }

    /// The analytic derivative ([`ExactModel::jacobian_x`]).
    fn input_jacobian(&self, x: &[f64], _scales: &[f64]) -> Matrix6xX<f64> {
        self.jacobian_x(x)
    }

    /// Exact, by one second-order forward-mode pass ([`ExactModel::pose_error_hessian`]).
    fn pose_error_hessian(&self, x: &[f64], w: &Twist) -> Option<nalgebra::DMatrix<f64>> {
        ExactModel::pose_error_hessian(self, x, w)
    }

    /// Only the part asked for ([`ExactModel::translation_error`], [`ExactModel::rotation_error`]).
    #[inline]
    fn response(&self, kind: super::ErrorKind, x: &[f64]) -> f64 {
        match kind {
            super::ErrorKind::Translation => self.translation_error(x).norm(),
            super::ErrorKind::Rotation => self.rotation_error(x).norm(),
        }
    }

    /// Two samples at a time where the chain allows (see [`ExactModel::translation_error_columns`]).
    fn translation_error_columns(&self, columns: &[f64], stride: usize, out: &mut [Vector3<f64>]) -> bool {
        if self.dim == 0 {
            return false;
        }
        ExactModel::translation_error_columns(self, columns, stride, out);
        true
    }

    /// `δp = [log(R′Rᵀ); p′ − p]` of the perturbed forward kinematics (see the module docs).
    #[inline]
    fn pose_error(&self, x: &[f64]) -> Twist {
        self.difference(&self.forward::<true, true>(x))
    }

    /// As [`PoseErrorModel::pose_error`] for each sample, two samples at a time (side by side in
    /// SIMD lanes) where the chain allows: DH joints with joint errors and link deviations, no
    /// clearances. Equal to single evaluations to rounding.
    fn pose_error_batch(&self, xs: &[f64], out: &mut [Twist]) {
        let d = self.dim.max(1);
        let mut done = 0;
        if self.dim > 0 && self.pair_eligible() {
            for (x, o) in xs.chunks_exact(2 * d).zip(out.chunks_exact_mut(2)) {
                let (r, t) = self.forward_pair([&x[..d], &x[d..]]);
                let [a, b] = self.pair_difference(&r, &t);
                o[0] = a;
                o[1] = b;
                done += 2;
            }
        }
        for (x, o) in xs.chunks_exact(d).zip(out.iter_mut()).skip(done) {
            *o = self.pose_error(if self.dim == 0 { &[] } else { x });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanism::JointKind;

    // Reference: the structure of the examples. The SOFM arm with its 12 inputs takes the
    // two-sample batch path (so tests/propagation_gradient.rs exercises it); the 3R arm with its
    // clearances does not.
    #[test]
    fn examples_take_the_expected_batch_path() {
        let (c6, i6) = super::super::papers::sofm_arm().unwrap();
        let q6: Vec<f64> = [15.94f64, -87.43, -2.62, 0.0, 90.06, 61.68].iter().map(|v| v.to_radians()).collect();
        let m6 = ExactModel::new(&c6, &i6, &q6).unwrap();
        assert!(m6.pair_eligible());
        assert!(m6.steps.iter().skip(1).all(|s| s.dh.is_some() && s.merge_z));
        let (c3, i3) = super::super::papers::three_r().unwrap();
        let m3 = ExactModel::new(&c3, &i3, &[0.1, 0.2, 0.3]).unwrap();
        assert!(!m3.pair_eligible());
        // bad input is an error, not a panic
        assert!(matches!(ExactModel::new(&c3, &i3, &[0.1]), Err(crate::Error::JointCount { expected: 3, found: 1 })));
        assert!(ExactModel::new(&c3, &i6, &[0.1, 0.2, 0.3]).is_err());
    }

    #[test]
    fn rx_pi_is_not_the_identity() {
        // Reference: the chain's own FK with the joint errors added to q, an independent route,
        // to 1e-9 (mm and rad; the errors are 1e-3). DH twists of exactly ±180° (SCARA arms)
        // were once taken for the identity by all three kernels (single, pair, lanes): the
        // nominal pose error was 180° and twice the quill's stroke.
        let mut b =
            crate::mechanism::DhBuilder::new(crate::mechanism::DhConvention::Standard, crate::units::Units::MM_DEG);
        for (alpha, kind) in [
            (0.0, JointKind::Revolute),
            (180.0, JointKind::Revolute),
            (0.0, JointKind::Prismatic),
            (-180.0, JointKind::Revolute),
            (90.0, JointKind::Revolute),
        ] {
            b = b.joint(kind, crate::mechanism::DhRow { a: 300.0, d: 50.0, alpha, theta: 0.0 });
        }
        let scara = b.build().unwrap();
        let e = crate::uncertainty::Uncertain::normal(0.0, 1e-3).unwrap();
        let inputs = Inputs::builder(&scara).joint_error_all(e).unwrap().build();
        let q = [0.3, -1.1, 40.0, 0.7, 0.2];
        let model = ExactModel::new(&scara, &inputs, &q).unwrap();
        let x = [1e-3, -2e-3, 0.05, 3e-3, -1e-3];
        let qx: Vec<f64> = q.iter().zip(&x).map(|(a, b)| a + b).collect();
        let want = crate::se3::pose_difference(&scara.pose(&qx), &scara.pose(&q));
        let got = model.pose_error(&x);
        assert!((got - want).amax() < 1e-9, "{got} vs {want}");
        assert!(model.pose_error(&[0.0; 5]).amax() < 1e-12);
        let xs: Vec<f64> = x.iter().chain(&x).copied().collect();
        let mut pair = [Twist::zeros(); 2];
        model.pose_error_batch(&xs, &mut pair);
        assert!((pair[0] - want).amax() < 1e-9 && (pair[1] - want).amax() < 1e-9);
        let mut t = [Vector3::zeros(); 2];
        model.translation_error_columns(&[x[0], x[0], x[1], x[1], x[2], x[2], x[3], x[3], x[4], x[4]], 2, &mut t);
        assert!((t[0] - want.fixed_rows::<3>(3)).amax() < 1e-9, "{} vs {want}", t[0]);
    }

    // The block kernel, portable and AVX2 (where the CPU has it), against the lane-by-lane form
    // of the two-sample path (`translation_lanes`, pairs of samples, the last odd sample by
    // `translation_error`): the same bits for every sample, including blocks shorter than
    // `BLOCK` and odd lengths. Inputs at 3σ (σ = 0.5° and the link tolerances), some joint angles
    // beyond `sin_cos_lanes`'s small-angle bound of 0.125 rad and some within it, so that pairs of
    // one block take different polynomials; and a run of inputs all within it (one polynomial for
    // the whole block). The values themselves are checked against the chain's FK in
    // `rx_pi_is_not_the_identity` and tests/propagation.rs; here only the agreement of the forms.
    #[test]
    fn block_kernel_gives_the_lane_bits_on_every_isa() {
        let (c6, i6) = super::super::papers::sofm_arm().unwrap();
        let q6: Vec<f64> = [15.94f64, -87.43, -2.62, 0.0, 90.06, 61.68].iter().map(|v| v.to_radians()).collect();
        let m = ExactModel::new(&c6, &i6, &q6).unwrap();
        assert!(m.pair_eligible() && m.dim == 12);
        let n = 4099;
        let mut rng = crate::random::Stream::new(2, 0);
        let mut cols = vec![0.0; 12 * n];
        crate::random::standard_normal_block(&mut rng, &mut cols);
        for (j, v) in cols.iter_mut().enumerate() {
            // joint errors (inputs 6..12 here) to ±0.3 rad on every 7th sample of the first
            // 2000, else 3 × 0.5°
            let (i, s) = (j / n, j % n);
            *v *= if i >= 6 && s % 7 == 0 && s < 2000 {
                0.1
            } else if i >= 6 {
                0.026
            } else {
                0.3
            };
        }
        let x = |j: usize, i: usize| cols[i * n + j];
        let mut want = vec![Vector3::zeros(); n];
        for (j, w) in want.chunks_exact_mut(2).enumerate() {
            let t = m.translation_lanes::<2>(|l, i| x(2 * j + l, i));
            let p = m.fixed.nominal_rt.t;
            for l in 0..2 {
                w[l] = Vector3::new(t[0][l] - p.x, t[1][l] - p.y, t[2][l] - p.z);
            }
        }
        let row: Vec<f64> = (0..12).map(|i| x(n - 1, i)).collect();
        want[n - 1] = m.translation_error(&row);
        let mut got = vec![Vector3::zeros(); n];
        for isa in [Isa::Portable, Isa::Avx2] {
            for len in [n, n - 1, n - 2, n - 3, 70, 1] {
                m.translation_errors_with(isa, &cols, n, &mut got[..len]);
                let want_last = if len % 2 == 1 {
                    m.translation_error(&(0..12).map(|i| x(len - 1, i)).collect::<Vec<_>>())
                } else {
                    want[len - 1]
                };
                for (j, (u, v)) in got[..len].iter().zip(&want[..len]).enumerate() {
                    let v = if j == len - 1 { &want_last } else { v };
                    assert!(
                        u.iter().zip(v.iter()).all(|(p, q)| p.to_bits() == q.to_bits()),
                        "{isa:?}, sample {j} of {len}: {u} vs {v}"
                    );
                }
            }
        }
        let a = &got;
        assert!(a.iter().any(|t| t.norm() > 1.0) && a.iter().all(|t| t.norm().is_finite()));
    }
}
