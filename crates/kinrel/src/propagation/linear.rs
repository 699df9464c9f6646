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

/// The linear pose-error model of a serial chain at one configuration.
#[derive(Debug, Clone)]
pub struct LinearModel {
    dim: usize,
    constant: Twist,
    columns: Vec<(usize, Twist)>,
    clearances: Vec<ClearanceMap>,
    folded: Vec<FoldedClearance>,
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
        Self { dim: inputs.dim(), constant, columns, clearances, folded }
    }

    /// A model from its parts: `δp = constant + Σ columns · x_i + Σ maps · screw_j(x)` over `dim`
    /// parameters (the loop-closure model of a closed chain is of this form, see
    /// `propagation::closure`).
    pub fn from_parts(
        dim: usize,
        constant: Twist,
        columns: Vec<(usize, Twist)>,
        clearances: Vec<ClearanceMap>,
    ) -> Self {
        let folded = clearances.iter().map(FoldedClearance::new).collect();
        Self { dim, constant, columns, clearances, folded }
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

    /// `δp = c + Σ_i col_i x_i + Σ_j A_j δe_j(λ_j)` (fuzzy paper Eqs. 6–9), the clearance maps
    /// applied in their folded 3×3 form.
    #[inline]
    fn pose_error(&self, x: &[f64]) -> Twist {
        let mut dp = self.constant;
        for (i, col) in &self.columns {
            dp += col * x[*i];
        }
        if self.folded.is_empty() { dp } else { dp + self.clearance_error(x) }
    }
}
