//! The exact model's second derivatives: the perturbed chain of [`super::ExactModel`] evaluated
//! once in second-order jets ([`crate::jet`]), factor by factor as the module docs define it
//! (`B · Π_j (F_j · P_j^B · M_j(q_j) · P_j^A · D_j) · T_tool · P^T`), then the pose error
//! `[log(R′Rᵀ); p′ − p]`. Every factor is an `exp` of a twist affine in `x` (joint errors, link
//! deviations) or of the clearance screw of fuzzy paper Eq. 1 (trigonometric in γ), so the
//! gradient and Hessian are exact to rounding: the curvatures of SORM and SOFM come without a
//! difference step.

use nalgebra::{DMatrix, Vector3};

use super::{ClearanceOp, ExactModel, Op, Rt};
use crate::jet::{self, Jet, JetMat3, JetVec3};
use crate::propagation::inputs::{JointClearance, Slot};
use crate::se3::Twist;

/// A rigid transform in jets.
struct JetRt {
    r: JetMat3,
    t: JetVec3,
}

impl JetRt {
    fn konst(t: &Rt) -> Self {
        Self { r: jet::mat_const(&t.r), t: jet::vec_const(&t.t) }
    }

    /// `self · c` for a constant `c`.
    fn mul_const(&self, c: &Rt) -> Self {
        let mut t = jet::mat_vec_const(&self.r, &c.t);
        for (a, b) in t.iter_mut().zip(&self.t) {
            *a = a.add(b);
        }
        Self { r: jet::mat_mul_const(&self.r, &c.r), t }
    }

    /// `self · (r, p)`.
    fn mul(&self, r: &JetMat3, p: &JetVec3) -> Self {
        let mut t = jet::mat_vec(&self.r, p);
        for (a, b) in t.iter_mut().zip(&self.t) {
            *a = a.add(b);
        }
        Self { r: jet::mat_mul(&self.r, r), t }
    }

    /// `t += R · v`.
    fn translate(&mut self, v: &JetVec3) {
        let d = jet::mat_vec(&self.r, v);
        for (a, b) in self.t.iter_mut().zip(&d) {
            *a = a.add(b);
        }
    }
}

/// `c₀ + Σ c_i x_i`.
fn affine(c0: f64, terms: &[(usize, f64)], x: &[Jet]) -> Jet {
    let mut s = Jet::konst(c0);
    for (i, c) in terms {
        s.add_scaled(&x[*i], *c);
    }
    s
}

/// `v₀ + Σ v_i x_i`.
fn affine_vec(v0: &Vector3<f64>, terms: &[(usize, Vector3<f64>)], x: &[Jet]) -> JetVec3 {
    std::array::from_fn(|k| {
        let mut s = Jet::konst(v0[k]);
        for (i, v) in terms {
            s.add_scaled(&x[*i], v[k]);
        }
        s
    })
}

/// `ξ₀ + Σ ξ_i x_i` as `(ω, v)`.
fn affine_twist(xi0: &Twist, terms: &[(usize, Twist)], x: &[Jet]) -> (JetVec3, JetVec3) {
    let part = |o: usize| -> JetVec3 {
        std::array::from_fn(|k| {
            let mut s = Jet::konst(xi0[o + k]);
            for (i, t) in terms {
                s.add_scaled(&x[*i], t[o + k]);
            }
            s
        })
    };
    (part(0), part(3))
}

/// The clearance screw of fuzzy paper Eq. 1, `δe = [β_xy cos γ, β_xy sin γ, β_z, b_xy cos γ,
/// b_xy sin γ, b_z]`, in jets.
fn clearance_screw(c: &JointClearance, x: &[Jet]) -> (JetVec3, JetVec3) {
    let get = |s: Slot| match s {
        Slot::Param(i) => x[i].clone(),
        Slot::Const(v) => Jet::konst(v),
    };
    let [bz, bxy, g, txy, tz] = c.slots.map(get);
    let (s, co) = g.sin_cos();
    ([bxy.mul(&co), bxy.mul(&s), bz], [txy.mul(&co), txy.mul(&s), tz])
}

/// `t ← t · exp(op(x))`.
fn apply(op: &Op, t: &mut JetRt, x: &[Jet]) {
    match op {
        Op::Identity => {}
        Op::Translation { v0, terms } => t.translate(&affine_vec(v0, terms, x)),
        Op::Axis { axis, a0, rot, b0, trans, .. } => {
            let k = *axis;
            let b = affine(*b0, trans, x);
            for row in 0..3 {
                t.t[row] = t.t[row].add(&t.r[row][k].mul(&b));
            }
            if op.axis_rotates() {
                let (s, c) = affine(*a0, rot, x).sin_cos();
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                for row in 0..3 {
                    let (ci, cj) = (t.r[row][i].clone(), t.r[row][j].clone());
                    t.r[row][i] = ci.mul(&c).add(&cj.mul(&s));
                    t.r[row][j] = cj.mul(&c).sub(&ci.mul(&s));
                }
            }
        }
        Op::General { xi0, terms } => {
            let (w, v) = affine_twist(xi0, terms, x);
            let (r, p) = jet::exp_twist(&w, &v);
            *t = t.mul(&r, &p);
        }
    }
}

impl ExactModel {
    /// The pose error `[δr; δt]` at `x` as second-order jets: each entry's exact gradient and
    /// Hessian with respect to `x`. `None` where the rotation error exceeds 120° (its `log` is
    /// then not differentiated here).
    fn pose_error_jets(&self, x: &[f64]) -> Option<[Jet; 6]> {
        let n = x.len();
        let xj: Vec<Jet> = x.iter().enumerate().map(|(i, &v)| Jet::var(v, i, n)).collect();
        let mut t = JetRt::konst(&self.fixed.base);
        for s in &self.steps {
            match &s.before {
                Op::Identity => t = t.mul_const(&s.fixed_motion),
                Op::Translation { terms, .. } => {
                    // `before`'s translation is stored rotated into the frame before F_j and
                    // folded into `fixed_motion`'s translation.
                    let g = affine_vec(&s.fixed_motion.t, terms, &xj);
                    t.translate(&g);
                    t.r = jet::mat_mul_const(&t.r, &s.fixed_motion.r);
                }
                op => {
                    t = t.mul_const(&s.fixed);
                    apply(op, &mut t, &xj);
                    t = t.mul_const(&s.motion);
                }
            }
            apply(&s.after, &mut t, &xj);
            match &s.clearance {
                ClearanceOp::None => {}
                ClearanceOp::Const(c) => t = t.mul_const(c),
                ClearanceOp::Param(c) => {
                    let (w, v) = clearance_screw(c, &xj);
                    let (r, p) = jet::exp_twist(&w, &v);
                    t = t.mul(&r, &p);
                }
            }
        }
        t = t.mul_const(&self.fixed.tool);
        apply(&self.fixed.tool_op, &mut t, &xj);
        for op in &self.fixed.tool_extra {
            apply(op, &mut t, &xj);
        }
        let nominal = &self.fixed.nominal_rt;
        let dr = jet::log_so3(&jet::mat_mul_const(&t.r, &nominal.r.transpose()))?;
        let [dr0, dr1, dr2] = dr;
        let [t0, t1, t2] = t.t;
        Some([dr0, dr1, dr2, t0.add_const(-nominal.t[0]), t1.add_const(-nominal.t[1]), t2.add_const(-nominal.t[2])])
    }

    /// The exact second derivatives of the pose error contracted with `w`:
    /// `Σ_k w_k ∂²δp_k/∂x∂xᵀ` (dim × dim), from one second-order forward-mode pass over the
    /// perturbed chain (second-order jets: exact to rounding, no difference step). `None`
    /// where the rotation error exceeds 120°.
    pub fn pose_error_hessian(&self, x: &[f64], w: &Twist) -> Option<DMatrix<f64>> {
        let jets = self.pose_error_jets(x)?;
        Some(contract(&jets, w, x.len()))
    }

    /// The pose error and its exact first derivatives from the second-order pass (the
    /// reference the tests hold [`ExactModel::pose_error_and_jacobian`] against, and the
    /// Hessian's consistency check).
    #[doc(hidden)]
    pub fn second_order_parts(&self, x: &[f64]) -> Option<(Twist, nalgebra::Matrix6xX<f64>)> {
        let jets = self.pose_error_jets(x)?;
        let n = x.len();
        let dp = Twist::from_fn(|k, _| jets[k].v);
        let jac = nalgebra::Matrix6xX::from_fn(n, |k, i| if jets[k].is_const() { 0.0 } else { jets[k].g[i] });
        Some((dp, jac))
    }
}

/// `Σ_k w_k ∇²(jets_k)` as a full symmetric matrix.
pub(crate) fn contract(jets: &[Jet], w: &Twist, n: usize) -> DMatrix<f64> {
    let mut h = DMatrix::zeros(n, n);
    for (k, j) in jets.iter().enumerate() {
        if w[k] == 0.0 || j.is_const() {
            continue;
        }
        let mut idx = 0;
        for a in 0..n {
            for b in a..n {
                h[(a, b)] += w[k] * j.h[idx];
                idx += 1;
            }
        }
    }
    for a in 0..n {
        for b in 0..a {
            h[(a, b)] = h[(b, a)];
        }
    }
    h
}
