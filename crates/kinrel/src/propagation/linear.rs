//! First-order pose-error propagation by adjoint maps (fuzzy paper §3.2.1, Eqs. 6–9).
//!
//! A screw `δe` acting in a frame F (pose `(R_F, p_F)` in the base) moves the end-effector origin
//! `p_e` by, to first order, `δr = R_F δr_F` and `δt = R_F δt_F + (R_F δr_F) × (p_e − p_F)`: the
//! 6×6 map `A_F = [[R_F, 0], [−[p_e − p_F]× R_F, R_F]]`, which equals
//! `blockdiag(R_0n, R_0n) · Π adj(S_k)⁻¹` of Eqs. 6–8 with the screw placed right after `S_j`
//! (see CONVENTIONS, "Where the screw lives").

use nalgebra::{Matrix3, Matrix6, Matrix6xX, Vector3};

use super::PoseErrorModel;
use super::inputs::{Inputs, JointClearance, Slot};
use crate::error::Result;
use crate::mechanism::chain::{Chain, Frames};
use crate::se3::{Iso3, Twist, sin_cos_lanes, skew};
use crate::simd::Isa;

/// The map `A_F` of a screw in frame `f` to the end-effector pose error at `p_e`, base frame.
pub fn screw_map(f: &Iso3, p_e: &nalgebra::Vector3<f64>) -> Matrix6<f64> {
    let r = f.rotation.to_rotation_matrix().into_inner();
    let d = p_e - f.translation.vector;
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-skew(&d) * r));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    m
}

/// One joint's clearance with its precomputed map.
#[derive(Debug, Clone)]
pub struct ClearanceMap {
    /// The 6×6 map of the joint's error screw (joint frame) to δp (base frame, end effector).
    pub map: Matrix6<f64>,
    /// The joint's clearance slots.
    pub clearance: JointClearance,
}

/// A clearance's map folded for evaluation: with `A_F = [[R, 0], [K, R]]`, `K = −[p_e − p_F]× R`,
/// the screw `[β_xy c, β_xy s, β_z, b_xy c, b_xy s, b_z]` adds `δr = R u`, `δt = K u + R w` with
/// `u = [β_xy c, β_xy s, β_z]`, `w = [b_xy c, b_xy s, b_z]`: 27 products instead of 36. A map of
/// another form (the loop-closure maps of a closed chain, `C_i · A_F`) keeps its two right-hand
/// blocks too: `δr = R u + B w`, `δt = K u + D w`.
#[derive(Debug, Clone, Copy)]
struct FoldedClearance {
    r: Matrix3<f64>,
    k: Matrix3<f64>,
    /// `(B, D)` where the map is not of the serial form.
    right: Option<(Matrix3<f64>, Matrix3<f64>)>,
    slots: [Slot; 5],
}

impl FoldedClearance {
    fn new(c: &ClearanceMap) -> Self {
        let r = c.map.fixed_view::<3, 3>(0, 0).into_owned();
        let b = c.map.fixed_view::<3, 3>(0, 3).into_owned();
        let d = c.map.fixed_view::<3, 3>(3, 3).into_owned();
        let right = (b != Matrix3::zeros() || d != r).then_some((b, d));
        Self { r, k: c.map.fixed_view::<3, 3>(3, 0).into_owned(), right, slots: c.clearance.slots }
    }

    /// Adds this clearance's `A_F δe(λ)` (fuzzy paper Eqs. 1 and 6–9) to `dr`, `dt`, given
    /// `s = sin γ`, `c = cos γ`.
    #[inline]
    fn add_to(&self, x: &[f64], s: f64, c: f64, dr: &mut Vector3<f64>, dt: &mut Vector3<f64>) {
        let v = &self.slots;
        let (bz, bxy, txy, tz) = (v[0].get(x), v[1].get(x), v[3].get(x), v[4].get(x));
        let u = Vector3::new(bxy * c, bxy * s, bz);
        let w = Vector3::new(txy * c, txy * s, tz);
        match &self.right {
            None => {
                *dr += self.r * u;
                *dt += self.k * u + self.r * w;
            }
            Some((b, d)) => {
                *dr += self.r * u + b * w;
                *dt += self.k * u + d * w;
            }
        }
    }
}

/// Four lanes of each of the six rows: one group of four inputs or clearances.
type Lanes = [[f64; 4]; 6];

/// Four linear columns: the inputs' indices and their six rows, lane by lane.
#[derive(Debug, Clone, Copy)]
struct LinearGroup {
    index: [usize; 4],
    rows: Lanes,
}

/// Four uncertain clearances of a model of the general form, each as its four columns that
/// multiply `cos γ` and `sin γ`: the screw `[β_xy c, β_xy s, β_z, b_xy c, b_xy s, b_z]` through
/// the map `M` adds `β_xy (c M₀ + s M₁) + b_xy (c M₃ + s M₄)` (columns `M₂`, `M₅` are linear in
/// `x` and join the linear columns).
#[derive(Debug, Clone, Copy)]
struct ClearanceGroup {
    gamma: [Slot; 4],
    beta_xy: [Slot; 4],
    b_xy: [Slot; 4],
    /// `M₀, M₁, M₃, M₄`: row, column, lane.
    cols: [[[f64; 4]; 4]; 6],
}

/// The evaluation form of a model built from its parts (a closed chain's loop-closure model,
/// whose clearance maps `C_i A_F` are full 6×6): the columns linear in `x` merged by input, the
/// constant with every crisp part folded in, and the clearances' trigonometric columns; both in
/// groups of four, one per SIMD lane (a group's rows accumulate lane by lane, the lanes are summed
/// at the end). Padding lanes have zero columns (and crisp zero slots).
#[derive(Debug, Clone)]
struct Dense {
    constant: [f64; 6],
    linear: Vec<LinearGroup>,
    clearances: Vec<ClearanceGroup>,
}

impl Dense {
    fn new(constant: &Twist, columns: &[(usize, Twist)], clearances: &[ClearanceMap]) -> Self {
        let mut c: [f64; 6] = std::array::from_fn(|r| constant[r]);
        let mut merged: Vec<(usize, Twist)> = Vec::new();
        let mut add = |i: usize, col: Twist| match merged.iter_mut().find(|e| e.0 == i) {
            Some(e) => e.1 += col,
            None => merged.push((i, col)),
        };
        for (i, col) in columns {
            add(*i, *col);
        }
        for m in clearances {
            let v = &m.clearance.slots;
            for (slot, k) in [(v[0], 2), (v[4], 5)] {
                let col: Twist = m.map.column(k).into_owned();
                match slot {
                    Slot::Param(i) => add(i, col),
                    Slot::Const(x) => (0..6).for_each(|r| c[r] += col[r] * x),
                }
            }
        }
        merged.sort_by_key(|e| e.0);
        let linear = merged
            .chunks(4)
            .map(|chunk| {
                // Padding lanes repeat the group's first input, with zero columns.
                let index = std::array::from_fn(|l| chunk.get(l).unwrap_or(&chunk[0]).0);
                let rows = std::array::from_fn(|r| std::array::from_fn(|l| chunk.get(l).map_or(0.0, |e| e.1[r])));
                LinearGroup { index, rows }
            })
            .collect();
        let zero = Slot::Const(0.0);
        let clearances = clearances
            .chunks(4)
            .map(|chunk| {
                let slot = |l: usize, k: usize| chunk.get(l).map_or(zero, |m| m.clearance.slots[k]);
                let cols = std::array::from_fn(|r| {
                    std::array::from_fn(|q| {
                        let k = [0, 1, 3, 4][q];
                        std::array::from_fn(|l| chunk.get(l).map_or(0.0, |m| m.map[(r, k)]))
                    })
                });
                ClearanceGroup {
                    gamma: std::array::from_fn(|l| slot(l, 2)),
                    beta_xy: std::array::from_fn(|l| slot(l, 1)),
                    b_xy: std::array::from_fn(|l| slot(l, 3)),
                    cols,
                }
            })
            .collect();
        Self { constant: c, linear, clearances }
    }

    /// `δp` at `x`: the same operations in the same order with either instruction set (no FMA,
    /// see `crate::simd`), so the same bits.
    #[allow(clippy::inline_always)] // the hot path: inlined into the AVX2 copy
    #[allow(clippy::needless_range_loop)] // rows and lanes by index: one SIMD operation a line
    #[inline(always)]
    fn error(&self, x: &[f64]) -> Twist {
        let mut acc: Lanes = [[0.0; 4]; 6];
        for g in &self.linear {
            let v: [f64; 4] = std::array::from_fn(|l| x[g.index[l]]);
            for r in 0..6 {
                for l in 0..4 {
                    acc[r][l] += g.rows[r][l] * v[l];
                }
            }
        }
        for g in &self.clearances {
            let gamma: [f64; 4] = std::array::from_fn(|l| g.gamma[l].get(x));
            let (sin, cos) = crate::se3::sin_cos_x4(&gamma);
            let bxy: [f64; 4] = std::array::from_fn(|l| g.beta_xy[l].get(x));
            let txy: [f64; 4] = std::array::from_fn(|l| g.b_xy[l].get(x));
            let u0: [f64; 4] = std::array::from_fn(|l| bxy[l] * cos[l]);
            let u1: [f64; 4] = std::array::from_fn(|l| bxy[l] * sin[l]);
            let w0: [f64; 4] = std::array::from_fn(|l| txy[l] * cos[l]);
            let w1: [f64; 4] = std::array::from_fn(|l| txy[l] * sin[l]);
            for r in 0..6 {
                let m = &g.cols[r];
                for l in 0..4 {
                    acc[r][l] += (m[0][l] * u0[l] + m[1][l] * u1[l]) + (m[2][l] * w0[l] + m[3][l] * w1[l]);
                }
            }
        }
        let s: [f64; 6] =
            std::array::from_fn(|r| self.constant[r] + ((acc[r][0] + acc[r][1]) + (acc[r][2] + acc[r][3])));
        Twist::new(s[0], s[1], s[2], s[3], s[4], s[5])
    }
}

/// The linear pose-error model of a serial chain at one configuration.
#[derive(Debug, Clone)]
pub struct LinearModel {
    dim: usize,
    constant: Twist,
    columns: Vec<(usize, Twist)>,
    clearances: Vec<ClearanceMap>,
    folded: Vec<FoldedClearance>,
    /// The evaluation form of a model built from its parts ([`LinearModel::from_parts`]).
    dense: Option<Box<Dense>>,
    isa: Isa,
}

impl LinearModel {
    /// Precomputes the model of `chain` with `inputs` at configuration `q` (internal units).
    ///
    /// # Errors
    /// `q` without one value per joint, or inputs that act on joints or parameters the chain
    /// does not have.
    pub fn new(chain: &Chain, inputs: &Inputs, q: &[f64]) -> Result<Self> {
        chain.check_q(q)?;
        inputs.check_for(chain)?;
        let frames = chain.frames(q);
        Ok(Self::from_frames(&frames, inputs, &Iso3::identity()))
    }

    /// Precomputes the model from the chain's frames; `outer` maps the chain's base frame into
    /// the frame results are given in (identity for a serial robot, a limb's base for a limb).
    pub fn from_frames(frames: &Frames, inputs: &Inputs, outer: &Iso3) -> Self {
        let p_e = (outer * frames.end_effector).translation.vector;
        let mut constant = Twist::zeros();
        let mut columns = Vec::new();
        for t in &inputs.terms {
            let col = screw_map(&(outer * frames.site(t.site)), &p_e) * t.twist;
            match t.slot {
                Slot::Param(i) => columns.push((i, col)),
                Slot::Const(v) => constant += col * v,
            }
        }
        let mut clearances = Vec::new();
        for c in &inputs.clearances {
            let map = screw_map(&(outer * frames.joints[c.joint]), &p_e);
            if c.slots.iter().all(|s| matches!(s, Slot::Const(_))) {
                constant += map * c.screw(&[]);
            } else {
                clearances.push(ClearanceMap { map, clearance: *c });
            }
        }
        let folded = clearances.iter().map(FoldedClearance::new).collect();
        Self { dim: inputs.dim(), constant, columns, clearances, folded, dense: None, isa: Isa::Portable }
    }

    /// A model from its parts: `δp = constant + Σ columns · x_i + Σ maps · screw_j(x)` over `dim`
    /// parameters (the loop-closure model of a closed chain is of this form, see
    /// `propagation::closure`). It is evaluated in a dense form: the columns linear in `x`
    /// merged by input, and four columns per clearance multiplying `β_xy cos γ`, `β_xy sin γ`,
    /// `b_xy cos γ`, `b_xy sin γ`, four inputs or clearances at a time in AVX2 registers where
    /// the CPU has them (the same bits).
    pub fn from_parts(
        dim: usize,
        constant: Twist,
        columns: Vec<(usize, Twist)>,
        clearances: Vec<ClearanceMap>,
    ) -> Self {
        let folded = clearances.iter().map(FoldedClearance::new).collect();
        let dense = Some(Box::new(Dense::new(&constant, &columns, &clearances)));
        Self { dim, constant, columns, clearances, folded, dense, isa: Isa::detect() }
    }

    /// The constant part of δp: every crisp input's contribution.
    pub fn constant(&self) -> &Twist {
        &self.constant
    }

    /// The linear columns `(index into x, ∂δp/∂x_i)` of joint and link errors (one per input;
    /// an index may repeat if two terms share a parameter).
    pub fn columns(&self) -> &[(usize, Twist)] {
        &self.columns
    }

    /// The joints with an uncertain clearance, each with its map; δp adds `map · screw(x)`.
    pub fn clearance_maps(&self) -> &[ClearanceMap] {
        &self.clearances
    }

    /// `Σ_j A_j δe_j(λ_j)` over the uncertain clearances (fuzzy paper Eqs. 1 and 6–9), with the
    /// maps in their folded 3×3 form and the sines and cosines of γ four at a time.
    fn clearance_error(&self, x: &[f64]) -> Twist {
        let mut dr = Vector3::zeros();
        let mut dt = Vector3::zeros();
        for chunk in self.folded.chunks(4) {
            let mut g = [0.0; 4];
            for (gk, c) in g.iter_mut().zip(chunk) {
                *gk = c.slots[2].get(x);
            }
            let (sin, cos) = sin_cos_lanes(&g);
            for (k, c) in chunk.iter().enumerate() {
                c.add_to(x, sin[k], cos[k], &mut dr, &mut dt);
            }
        }
        Twist::new(dr.x, dr.y, dr.z, dt.x, dt.y, dt.z)
    }

    /// The dense form's `δp` at `x`, with the instruction set detected at construction.
    #[inline(never)]
    fn dense_error(&self, d: &Dense, x: &[f64]) -> Twist {
        #[allow(clippy::inline_always)]
        self.isa.run(
            #[inline(always)]
            || d.error(x),
        )
    }

    /// The derivatives `∂δp/∂x` (6 × dim) at `x`.
    pub fn jacobian_x(&self, x: &[f64]) -> Matrix6xX<f64> {
        let mut j = Matrix6xX::zeros(self.dim);
        for (i, col) in &self.columns {
            let mut dst = j.column_mut(*i);
            dst += col;
        }
        for c in &self.clearances {
            let d = c.clearance.screw_derivatives(x);
            for (k, s) in c.clearance.slots.iter().enumerate() {
                if let Slot::Param(i) = s {
                    let col = c.map * d[k];
                    let mut dst = j.column_mut(*i);
                    dst += col;
                }
            }
        }
        j
    }
}

impl PoseErrorModel for LinearModel {
    fn dim(&self) -> usize {
        self.dim
    }

    /// The adjoint columns ([`LinearModel::jacobian_x`]).
    fn input_jacobian(&self, x: &[f64], _scales: &[f64]) -> Matrix6xX<f64> {
        self.jacobian_x(x)
    }

    /// Exact: the columns are linear in `x`, so only the clearance screws curve,
    /// `Σ_j (A_jᵀ w) · ∂²δe_j/∂λ∂λ` ([`JointClearance::screw_second_derivatives`]).
    fn pose_error_hessian(&self, x: &[f64], w: &Twist) -> Option<nalgebra::DMatrix<f64>> {
        let mut h = nalgebra::DMatrix::zeros(self.dim, self.dim);
        for c in &self.clearances {
            let a = c.map.transpose() * w;
            for (p, q, d) in c.clearance.screw_second_derivatives(x) {
                if let (Slot::Param(i), Slot::Param(j)) = (c.clearance.slots[p], c.clearance.slots[q]) {
                    let v = a.dot(&d);
                    h[(i, j)] += v;
                    if i != j {
                        h[(j, i)] += v;
                    }
                }
            }
        }
        Some(h)
    }

    /// `δp = c + Σ_i col_i x_i + Σ_j A_j δe_j(λ_j)` (fuzzy paper Eqs. 6–9), the clearance maps
    /// applied in their folded 3×3 form.
    #[inline]
    fn pose_error(&self, x: &[f64]) -> Twist {
        if let Some(d) = &self.dense {
            return self.dense_error(d, x);
        }
        let mut dp = self.constant;
        for (i, col) in &self.columns {
            dp += col * x[*i];
        }
        if self.folded.is_empty() { dp } else { dp + self.clearance_error(x) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A model of the general form: random 6×6 clearance maps on five joints (one with crisp
    /// slots), random columns (two on one input).
    fn general_model() -> (LinearModel, usize) {
        let mut seed = 3u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let dim = 22;
        let columns = vec![
            (0, Twist::from_fn(|_, _| next())),
            (17, Twist::from_fn(|_, _| next())),
            (0, Twist::from_fn(|_, _| next())),
        ];
        let mut clearances = Vec::new();
        for j in 0..5 {
            let b = 1 + 4 * j;
            let slots = if j == 2 {
                [Slot::Const(0.3), Slot::Param(b), Slot::Const(1.0), Slot::Const(-0.2), Slot::Param(b + 1)]
            } else {
                [Slot::Param(b), Slot::Param(b + 1), Slot::Param(b + 2), Slot::Param(b + 3), Slot::Const(0.1)]
            };
            clearances.push(ClearanceMap {
                map: Matrix6::from_fn(|_, _| next()),
                clearance: JointClearance { joint: j, slots },
            });
        }
        (LinearModel::from_parts(dim, Twist::from_fn(|_, _| next()), columns, clearances), dim)
    }

    #[test]
    fn dense_form_equals_the_maps_and_is_the_same_on_every_isa() {
        // Reference: `c + Σ col_i x_i + Σ map_j · screw_j(x)` term by term (Eq. 1's screw);
        // tolerance 1e-14 of the terms' size. The portable and AVX2 copies give the same bits.
        let (m, dim) = general_model();
        let d = m.dense.as_deref().unwrap();
        for k in 0..16 {
            let x: Vec<f64> = (0..dim).map(|i| ((k * 31 + i * 17) % 23) as f64 * 0.37 - 4.0).collect();
            let mut want = *m.constant();
            for (i, c) in m.columns() {
                want += c * x[*i];
            }
            for c in m.clearance_maps() {
                want += c.map * c.clearance.screw(&x);
            }
            let portable = Isa::Portable.run(|| d.error(&x));
            let avx2 = Isa::Avx2.run(|| d.error(&x));
            assert!((portable - want).amax() <= 1e-14 * (1.0 + want.amax()) * 10.0, "{portable} against {want}");
            assert!(portable.iter().zip(avx2.iter()).all(|(a, b)| a.to_bits() == b.to_bits()));
            assert_eq!(m.pose_error(&x), portable);
        }
    }
}
