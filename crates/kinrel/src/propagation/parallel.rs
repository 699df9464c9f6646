//! Identical-limb parallel manipulators (fuzzy paper §3.2.2, Eqs. 10–11).
//!
//! Every limb is the study's `[robot]` chain, placed in the base by its own fixed transform
//! `(R_i, o_i)`. At a platform position each limb's configuration comes from the limb inverse
//! kinematics; its clearance screws are propagated to the platform point like a serial chain's
//! (Eqs. 6–9), the actuator errors are added through `W J⁻¹ Δq` (Eq. 10), and the limbs' errors
//! are combined componentwise by a minimum (Eq. 11).
//!
//! The paper leaves three readings open (CONVENTIONS, "Parallel manipulators"); each is an
//! explicit option, echoed in results:
//! - `rotate`: `after` (default; `δp_i = blockdiag(R_i, R_i) · M_i δe_i`, frame-consistent) or
//!   `before` (the literal text: `δp_i = M_i · (Q_i δe_i)`, the screws rotated before propagation);
//! - `combine`: `signed-min` (default; the literal componentwise minimum) or `abs-min` (the
//!   component of least magnitude, sign kept);
//! - `clearances`: `shared` (default; one set of passive clearances for every limb) or
//!   `independent` (one set per limb).
//!
//! The limb inverse kinematics is in closed form for limbs made of a prismatic actuator along
//! the limb's z axis followed by a planar 3R whose axes are parallel to it (the Cartesian
//! parallel manipulator of the paper, Kim & Tsai 3-PRRR type): the platform keeps its
//! orientation, so `θ1 + θ2 + θ3 = φ_i` is constant per limb.

use nalgebra::{Matrix3, Matrix6, Translation3, Vector3};

use super::exact::ExactModel;
use super::inputs::{Clearance, InputParameter, Inputs, JointClearance, Role, Slot};
use super::linear::screw_map;
use super::{ModelKind, PoseErrorModel};
use crate::error::{Error, Result, input, invalid};
use crate::mechanism::chain::{Chain, JointKind};
use crate::se3::{Iso3, Twist};
use crate::uncertainty::Uncertain;

/// Where limb errors are turned into the base frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Rotate {
    /// Propagate in the limb frame, then rotate the result by `R_i` (frame-consistent).
    #[default]
    After,
    /// Rotate the joint screws by `Q_i = blockdiag(R_i, R_i)` first (the paper's literal text).
    Before,
}

/// How the limbs' errors are combined (Eq. 11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Combine {
    /// Componentwise signed minimum (literal).
    #[default]
    SignedMin,
    /// Componentwise value of least magnitude.
    AbsMin,
}

/// Whether the limbs share one set of passive clearances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Sharing {
    /// One set of clearance parameters for every limb ("correlated").
    #[default]
    Shared,
    /// One set per limb.
    Independent,
}

/// The actuator Jacobian `J` of Eq. 10 (`q̇ = J ṗ`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ActuatorJacobian {
    /// `J = I` as the paper prints for the CPM: `Δq_i` adds along base axis i.
    #[default]
    Identity,
    /// From the limbs: row i is limb i's actuation axis in the base frame.
    Limbs,
}

/// The elbow branch of a limb's planar 3R.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Elbow {
    /// θ2 > 0.
    #[default]
    Positive,
    /// θ2 < 0.
    Negative,
}

/// The echo of a parallel model's readings, for results.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Readings {
    /// Where limb errors are rotated.
    pub rotate: Rotate,
    /// How they combine.
    pub combine: Combine,
    /// Shared or independent clearances.
    pub clearances: Sharing,
    /// The actuator Jacobian.
    pub actuator_jacobian: ActuatorJacobian,
}

impl Readings {
    /// Checks the readings against the number of limbs: `J = I` maps the actuator errors along
    /// the three base axes, so with actuator errors it needs three limbs.
    ///
    /// # Errors
    /// [`Error::Input`] `actuator_jacobian`.
    pub fn check_limbs(&self, limbs: usize, actuator_errors: bool) -> Result<()> {
        if self.actuator_jacobian == ActuatorJacobian::Identity && limbs != 3 && actuator_errors {
            return Err(input("actuator_jacobian", "J = I needs three limbs (one actuator per base axis)"));
        }
        Ok(())
    }
}

/// A validated limb.
#[derive(Debug, Clone, PartialEq)]
pub struct Limb {
    /// The limb frame in the base.
    pub frame: Iso3,
    /// φ_i, radians.
    pub phi: f64,
    /// Elbow branch.
    pub elbow: Elbow,
}

/// The planar geometry of a prismatic + planar-3R limb, read off its chain.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PlanarLimb {
    l1: f64,
    l2: f64,
    lp: f64,
    z_offset: f64,
}

/// A validated identical-limb parallel manipulator.
#[derive(Debug, Clone, PartialEq)]
pub struct Parallel {
    /// The limb chain (in its own frame).
    pub(crate) limb: Chain,
    /// The limbs.
    pub(crate) limbs: Vec<Limb>,
    /// The actuated joint (0-based).
    pub(crate) active: usize,
    /// The readings of the model.
    pub(crate) readings: Readings,
    /// The uncertain parameters, in `x` order.
    pub(crate) parameters: Vec<InputParameter>,
    /// Each limb's clearances (slots into `x`).
    limb_clearances: Vec<Vec<JointClearance>>,
    /// Each limb's actuator error.
    actuators: Vec<Slot>,
    planar: PlanarLimb,
}

fn planar_geometry(chain: &Chain, active: usize) -> Result<PlanarLimb> {
    let msg = "the limb inverse kinematics is in closed form for a prismatic actuator (joint 1) along the limb's z \
               axis followed by three revolute joints with parallel axes and links along x (modified DH rows with \
               alpha = 0, theta = 0); describe the limb that way";
    let kinds: Vec<JointKind> = chain.joints.iter().map(|j| j.kind).collect();
    if active != 0 || kinds != [JointKind::Prismatic, JointKind::Revolute, JointKind::Revolute, JointKind::Revolute] {
        return Err(input("limb", msg));
    }
    let flat = |t: &Iso3| t.rotation.angle() < 1e-12;
    let along_x = |t: &Iso3| t.translation.y.abs() < 1e-12 && t.translation.z.abs() < 1e-12;
    let j = &chain.joints;
    let xy0 = |t: &Iso3| t.translation.x.abs() < 1e-12 && t.translation.y.abs() < 1e-12;
    if !(j.iter().all(|j| flat(&j.fixed)) && flat(&chain.tool) && xy0(&j[0].fixed) && xy0(&j[1].fixed))
        || !(along_x(&j[2].fixed) && along_x(&j[3].fixed) && along_x(&chain.tool))
    {
        return Err(input("limb", msg));
    }
    Ok(PlanarLimb {
        l1: j[2].fixed.translation.x,
        l2: j[3].fixed.translation.x,
        lp: chain.tool.translation.x,
        z_offset: j[0].fixed.translation.z + j[1].fixed.translation.z,
    })
}

impl Parallel {
    /// Checks that the limb is of the family whose inverse kinematics is in closed form: a
    /// prismatic actuator (joint `active` = 0) along the limb's z axis followed by three revolute
    /// joints with parallel axes and links along x.
    ///
    /// # Errors
    /// [`Error::Input`] `limb` saying how to describe the limb.
    pub fn check_limb(limb: &Chain, active: usize) -> Result<()> {
        planar_geometry(limb, active).map(|_| ())
    }

    /// An identical-limb parallel manipulator: every limb is `limb` (internal units), placed by
    /// its [`Limb`] frame, actuated at joint `active` (0-based). `clearances` holds the
    /// clearance of each joint of the limb (`None`: none); with [`Sharing::Shared`] one set of
    /// parameters serves every limb, with [`Sharing::Independent`] each limb gets its own.
    /// `actuator_error` is the error Δq of every actuator (internal units).
    ///
    /// # Errors
    /// [`Error::Input`] naming what is wrong: no limb (`limbs`), an actuated joint the limb does
    /// not have (`active joint`), a limb outside the closed-form family (`limb`), `J = I` with
    /// other than three limbs (`actuator_jacobian`), a clearance or actuator error out of its
    /// domain.
    pub fn new(
        limb: &Chain,
        limbs: Vec<Limb>,
        active: usize,
        readings: Readings,
        clearances: &[Option<Clearance>],
        actuator_error: Option<Uncertain>,
    ) -> Result<Self> {
        if limbs.is_empty() {
            return Err(input("limbs", "give at least one limb"));
        }
        if active >= limb.dof() {
            return Err(input("active joint", format!("the limb has joints 1 to {}", limb.dof())));
        }
        let planar = planar_geometry(limb, active)?;
        if clearances.len() != limb.dof() {
            return Err(input(
                "clearances",
                format!("give one entry per joint of the limb ({}), found {}", limb.dof(), clearances.len()),
            ));
        }
        for (j, c) in clearances.iter().enumerate() {
            if let Some(c) = c {
                c.check(j)?;
            }
        }
        readings.check_limbs(limbs.len(), actuator_error.is_some())?;
        // Parameters: clearances (shared: once; independent: per limb), then one actuator error
        // per limb.
        let mut acc = Inputs::default();
        let mut limb_clearances: Vec<Vec<JointClearance>> = Vec::new();
        for i in 0..limbs.len() {
            if readings.clearances == Sharing::Shared && i > 0 {
                limb_clearances.push(limb_clearances[0].clone());
                continue;
            }
            let start = acc.clearances.len();
            let prefix =
                if readings.clearances == Sharing::Shared { String::new() } else { format!("limb {} ", i + 1) };
            for (j, c) in clearances.iter().enumerate() {
                if let Some(c) = c {
                    acc.add_clearance_unchecked(&prefix, j, c.values());
                }
            }
            limb_clearances.push(acc.clearances[start..].to_vec());
        }
        let mut actuators = Vec::new();
        for i in 0..limbs.len() {
            let slot = match actuator_error {
                None => Slot::Const(0.0),
                Some(Uncertain::Crisp(c)) => Slot::Const(c),
                Some(v) => {
                    let name = format!("limb {} actuator error", i + 1);
                    let v = v.validate(&name).map_err(|e| e.at_input(&name))?;
                    acc.parameters.push(InputParameter {
                        name,
                        value: v,
                        dimension: limb.joints[active].kind.dimension(),
                        role: Role::JointError { joint: active },
                    });
                    Slot::Param(acc.parameters.len() - 1)
                }
            };
            actuators.push(slot);
        }
        Ok(Self {
            limb: limb.clone(),
            limbs,
            active,
            readings,
            parameters: acc.parameters,
            limb_clearances,
            actuators,
            planar,
        })
    }
}

impl Parallel {
    /// The limb chain (in its own frame).
    pub fn limb(&self) -> &Chain {
        &self.limb
    }

    /// The limbs.
    pub fn limbs(&self) -> &[Limb] {
        &self.limbs
    }

    /// The actuated joint of the limb (0-based).
    pub fn active(&self) -> usize {
        self.active
    }

    /// The readings of the model.
    pub fn readings(&self) -> Readings {
        self.readings
    }

    /// The uncertain parameters, in `x` order.
    pub fn parameters(&self) -> &[InputParameter] {
        &self.parameters
    }

    /// Number of uncertain parameters.
    pub fn dim(&self) -> usize {
        self.parameters.len()
    }

    /// The nominal parameter vector.
    pub fn nominal(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.value.nominal()).collect()
    }

    /// The limb configurations (internal units) that put the platform point at `p` (base frame).
    pub fn limb_configurations(&self, p: &Vector3<f64>) -> Result<Vec<Vec<f64>>> {
        let PlanarLimb { l1, l2, lp, z_offset } = self.planar;
        let tool_z = self.limb.tool.translation.z
            + self.limb.joints[2].fixed.translation.z
            + self.limb.joints[3].fixed.translation.z;
        let mut out = Vec::with_capacity(self.limbs.len());
        for (i, limb) in self.limbs.iter().enumerate() {
            let local = limb.frame.inverse_transform_point(&nalgebra::Point3::from(*p));
            let q_act = local.z - z_offset - tool_z;
            let (sp, cp) = limb.phi.sin_cos();
            let (wx, wy) = (local.x - lp * cp, local.y - lp * sp);
            let c2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
            let unreachable = |why: String| Error::Unreachable {
                target: format!("platform position [{}, {}, {}]", p.x, p.y, p.z),
                message: format!("limb {}: {why}", i + 1),
            };
            if !c2.is_finite() || c2.abs() > 1.0 {
                return Err(unreachable(format!(
                    "its wrist point is {:.6} from the first passive joint, outside [{:.6}, {:.6}]",
                    wx.hypot(wy),
                    (l1 - l2).abs(),
                    l1 + l2
                )));
            }
            if 1.0 - c2.abs() < 1e-9 {
                return Err(Error::Singular {
                    message: format!(
                        "limb {} is stretched or folded (cos θ2 = {c2:.9}) at platform position [{}, {}, {}]: its clearance map is singular; move the platform",
                        i + 1,
                        p.x,
                        p.y,
                        p.z
                    ),
                });
            }
            let s2 = match limb.elbow {
                Elbow::Positive => (1.0 - c2 * c2).sqrt(),
                Elbow::Negative => -(1.0 - c2 * c2).sqrt(),
            };
            let t2 = s2.atan2(c2);
            let t1 = wy.atan2(wx) - (l2 * s2).atan2(l1 + l2 * c2);
            let t3 = limb.phi - t1 - t2;
            let q = vec![q_act, t1, t2, t3];
            if let Err(e) = self.limb.check_limits(&q) {
                return Err(unreachable(e.to_string()));
            }
            out.push(q);
        }
        Ok(out)
    }

    /// The platform-error model at platform position `p`.
    pub fn model(&self, p: &Vector3<f64>, kind: ModelKind) -> Result<ParallelModel> {
        let qs = self.limb_configurations(p)?;
        let w_jinv = match self.readings.actuator_jacobian {
            ActuatorJacobian::Identity => Matrix3::identity(),
            ActuatorJacobian::Limbs => {
                let mut j = Matrix3::zeros();
                for (i, l) in self.limbs.iter().take(3).enumerate() {
                    let z = l.frame.rotation * Vector3::z();
                    j.set_row(i, &z.transpose());
                }
                j.try_inverse().ok_or_else(|| Error::Singular {
                    message: "the actuation axes of the limbs are not independent: J is singular".to_owned(),
                })?
            }
        };
        let mut limbs = Vec::with_capacity(self.limbs.len());
        for (i, (limb, q)) in self.limbs.iter().zip(&qs).enumerate() {
            let clearances = &self.limb_clearances[i];
            let m = match kind {
                ModelKind::Linear => {
                    let frames = self.limb.frames(q);
                    let (outer, pre) = match self.readings.rotate {
                        Rotate::After => (limb.frame, Matrix6::identity()),
                        Rotate::Before => {
                            let r = limb.frame.rotation.to_rotation_matrix().into_inner();
                            let mut qm = Matrix6::zeros();
                            qm.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
                            qm.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
                            (
                                Iso3::from_parts(
                                    Translation3::from(limb.frame.translation.vector),
                                    nalgebra::UnitQuaternion::identity(),
                                ),
                                qm,
                            )
                        }
                    };
                    let p_e = (outer * frames.end_effector).translation.vector;
                    let maps = clearances
                        .iter()
                        .map(|c| (screw_map(&(outer * frames.joints[c.joint]), &p_e) * pre, *c))
                        .collect();
                    LimbModel::Linear(maps)
                }
                ModelKind::Exact => {
                    if self.readings.rotate == Rotate::Before {
                        return Err(invalid(
                            "parallel.rotate",
                            "the exact model propagates in the real limb frames (rotate = \"after\"); \"before\" is a linear-model reading",
                        ));
                    }
                    let inputs = Inputs { parameters: Vec::new(), clearances: clearances.clone(), terms: Vec::new() };
                    LimbModel::Exact(ExactModel::with_outer(&self.limb, &inputs, q, &limb.frame)?)
                }
            };
            limbs.push(m);
        }
        let folded = FoldedLimbs::new(&limbs);
        Ok(ParallelModel {
            dim: self.dim(),
            limbs,
            folded,
            w_jinv,
            actuators: self.actuators.clone(),
            combine: self.readings.combine,
            configurations: qs,
        })
    }
}

#[derive(Debug, Clone)]
enum LimbModel {
    Linear(Vec<(Matrix6<f64>, JointClearance)>),
    Exact(ExactModel),
}

/// The most limbs the folded evaluator of the linear model handles (more fall back to the
/// limb-by-limb evaluation).
const MAX_FOLDED_LIMBS: usize = 8;

/// One clearance's map into one limb's error, folded as in the serial linear model: with
/// `A = [[R, 0], [K, R]]` the screw `[u; w]` adds `δr = R u`, `δt = K u + R w`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FoldedMap {
    /// The limb it maps into.
    pub(crate) limb: usize,
    /// `R`: `δr = R u` and the `R w` of `δt`.
    pub(crate) r: Matrix3<f64>,
    /// `K`: the `K u` of `δt`.
    pub(crate) k: Matrix3<f64>,
}

/// One clearance (its five slots) with its maps into every limb it acts on: with shared
/// clearances one block feeds all limbs, so the sine and cosine of its γ are computed once.
#[derive(Debug, Clone)]
struct ClearanceBlock {
    slots: [Slot; 5],
    maps: Vec<FoldedMap>,
}

/// The linear limbs' clearance maps grouped by clearance, for evaluation without allocation.
#[derive(Debug, Clone)]
struct FoldedLimbs {
    blocks: Vec<ClearanceBlock>,
    limbs: usize,
}

impl FoldedLimbs {
    /// Groups the limbs' `(map, clearance)` pairs by identical slots; `None` for the exact model
    /// or more than [`MAX_FOLDED_LIMBS`] limbs.
    fn new(limbs: &[LimbModel]) -> Option<Self> {
        if limbs.is_empty() || limbs.len() > MAX_FOLDED_LIMBS {
            return None;
        }
        let mut blocks: Vec<ClearanceBlock> = Vec::new();
        for (i, l) in limbs.iter().enumerate() {
            let LimbModel::Linear(maps) = l else { return None };
            for (m, c) in maps {
                let map = FoldedMap {
                    limb: i,
                    r: m.fixed_view::<3, 3>(0, 0).into_owned(),
                    k: m.fixed_view::<3, 3>(3, 0).into_owned(),
                };
                match blocks.iter_mut().find(|b| b.slots == c.slots) {
                    Some(b) => b.maps.push(map),
                    None => blocks.push(ClearanceBlock { slots: c.slots, maps: vec![map] }),
                }
            }
        }
        Some(Self { blocks, limbs: limbs.len() })
    }

    /// Every limb's clearance error `Σ_j A_ij δe_j` (fuzzy paper Eqs. 1 and 6–9) into `dr`,
    /// `dt`, the sines and cosines of the γ's four at a time ([`crate::se3::sin_cos_lanes`]).
    #[inline]
    fn add_to(&self, x: &[f64], dr: &mut [Vector3<f64>], dt: &mut [Vector3<f64>]) {
        for chunk in self.blocks.chunks(4) {
            let mut g = [0.0; 4];
            for (gk, b) in g.iter_mut().zip(chunk) {
                *gk = b.slots[2].get(x);
            }
            let (sin, cos) = crate::se3::sin_cos_lanes(&g);
            for (k, b) in chunk.iter().enumerate() {
                let v = &b.slots;
                let (bz, bxy, txy, tz) = (v[0].get(x), v[1].get(x), v[3].get(x), v[4].get(x));
                let u = Vector3::new(bxy * cos[k], bxy * sin[k], bz);
                let w = Vector3::new(txy * cos[k], txy * sin[k], tz);
                for m in &b.maps {
                    dr[m.limb] += m.r * u;
                    dt[m.limb] += m.k * u + m.r * w;
                }
            }
        }
    }
}

/// The translation part of Eq. 11 with the actuator errors split off: for `J = I` and the
/// signed minimum, `δp_t,k = Δq_k + m_k(c)` with `m_k(c) = min_i δp_t,ik(c)` the limbs'
/// clearance errors alone (Eq. 10: `W J⁻¹ Δq` adds the same `Δq_k` to every limb, and
/// `min_i (a_i + q) = q + min_i a_i`). The fuzzy method then finds the best actuator errors in
/// closed form and searches the clearances `c` only.
#[derive(Debug, Clone)]
pub struct ActuatorSplit {
    /// The clearance maps, slots renumbered into `c`.
    folded: FoldedLimbs,
    /// For each entry of `c`, its index in the model's parameter vector `x`.
    pub kept: Vec<usize>,
    /// The actuator error along each base axis (a slot of `x`, or a constant).
    pub actuators: [Slot; 3],
}

impl ActuatorSplit {
    /// The number of limbs.
    pub(crate) fn limbs(&self) -> usize {
        self.folded.limbs
    }

    /// The clearances, read-only: each one's five slots `[β_z, β_xy, γ, b_xy, b_z]` (into `c`)
    /// and its maps into the limbs it acts on.
    pub(crate) fn clearance_maps(&self) -> impl Iterator<Item = (&[Slot; 5], &[FoldedMap])> {
        self.folded.blocks.iter().map(|b| (&b.slots, b.maps.as_slice()))
    }

    /// `m(c)`: the componentwise signed minimum over the limbs of their clearance errors
    /// `δp_t,i(c)` (fuzzy paper Eqs. 10–11 without `Δq`), base frame. Computed as
    /// [`PoseErrorModel::pose_error`] computes them, so that `Δq_k + m_k` here equals that
    /// model's `δp_t,k` bit for bit at the expanded parameter vector.
    #[inline]
    pub fn clearance_min(&self, c: &[f64]) -> [f64; 3] {
        let n = self.folded.limbs;
        let mut dr = [Vector3::zeros(); MAX_FOLDED_LIMBS];
        let mut dt = [Vector3::zeros(); MAX_FOLDED_LIMBS];
        self.folded.add_to(c, &mut dr[..n], &mut dt[..n]);
        let mut m = [dt[0].x, dt[0].y, dt[0].z];
        for t in &dt[1..n] {
            for (mk, &v) in m.iter_mut().zip(t.iter()) {
                *mk = if v.is_nan() || mk.is_nan() { f64::NAN } else { mk.min(v) };
            }
        }
        m
    }
}

/// The pose-error model of a parallel manipulator at one platform position (Eqs. 10–11).
#[derive(Debug, Clone)]
pub struct ParallelModel {
    dim: usize,
    limbs: Vec<LimbModel>,
    /// The linear limbs' maps grouped by clearance (`None` for the exact model).
    folded: Option<FoldedLimbs>,
    w_jinv: Matrix3<f64>,
    actuators: Vec<Slot>,
    combine: Combine,
    /// The limb configurations used (internal units).
    pub configurations: Vec<Vec<f64>>,
}

impl ParallelModel {
    /// Whether the limbs use the linear or the exact model.
    pub fn kind(&self) -> ModelKind {
        match self.limbs.first() {
            Some(LimbModel::Exact(_)) => ModelKind::Exact,
            _ => ModelKind::Linear,
        }
    }

    /// The split of the actuator errors off the clearances ([`ActuatorSplit`]) where it holds
    /// exactly: the linear model, `combine = "signed-min"`, `J = I`, and actuator errors that
    /// enter nothing else; `None` otherwise.
    pub fn actuator_split(&self) -> Option<ActuatorSplit> {
        let folded = self.folded.as_ref()?;
        if self.combine != Combine::SignedMin || self.w_jinv != Matrix3::identity() {
            return None;
        }
        let mut actuators = [Slot::Const(0.0); 3];
        for (k, s) in self.actuators.iter().take(3).enumerate() {
            actuators[k] = *s;
        }
        let act: Vec<usize> = actuators
            .iter()
            .filter_map(|s| match s {
                Slot::Param(i) => Some(*i),
                Slot::Const(_) => None,
            })
            .collect();
        let uses = |i: usize| folded.blocks.iter().any(|b| b.slots.contains(&Slot::Param(i)));
        if act.iter().any(|&i| uses(i)) || (1..act.len()).any(|k| act[..k].contains(&act[k])) {
            return None;
        }
        let kept: Vec<usize> = (0..self.dim).filter(|i| !act.contains(i)).collect();
        let mut folded = folded.clone();
        for b in &mut folded.blocks {
            for s in &mut b.slots {
                if let Slot::Param(i) = s {
                    *i = kept.iter().position(|k| k == i)?;
                }
            }
        }
        Some(ActuatorSplit { folded, kept, actuators })
    }

    /// Eqs. 10–11 with the folded maps (see [`PoseErrorModel::pose_error`]).
    #[inline]
    fn pose_error_folded(&self, folded: &FoldedLimbs, x: &[f64]) -> Twist {
        let n = folded.limbs;
        let mut dr = [Vector3::zeros(); MAX_FOLDED_LIMBS];
        let mut dt = [Vector3::zeros(); MAX_FOLDED_LIMBS];
        folded.add_to(x, &mut dr[..n], &mut dt[..n]);
        let dq = Vector3::from_fn(|k, _| self.actuators.get(k).map_or(0.0, |s| s.get(x)));
        let shift = self.w_jinv * dq;
        let mut out = Twist::zeros();
        let mut nan = false;
        for i in 0..n {
            let t = dt[i] + shift;
            let d = [dr[i].x, dr[i].y, dr[i].z, t.x, t.y, t.z];
            for (k, &v) in d.iter().enumerate() {
                nan |= v.is_nan();
                out[k] = if i == 0 {
                    v
                } else {
                    match self.combine {
                        Combine::SignedMin => out[k].min(v),
                        Combine::AbsMin if v.abs() < out[k].abs() => v,
                        Combine::AbsMin => out[k],
                    }
                };
            }
        }
        // `f64::min` would hide a NaN limb: pass it on.
        if nan { Twist::repeat(f64::NAN) } else { out }
    }

    /// The error of limb `i` alone, `δp_i` of Eq. 10.
    pub fn limb_error(&self, i: usize, x: &[f64]) -> Twist {
        let mut dp = match &self.limbs[i] {
            LimbModel::Linear(maps) => maps.iter().fold(Twist::zeros(), |acc, (m, c)| acc + m * c.screw(x)),
            LimbModel::Exact(e) => e.pose_error(x),
        };
        let dq = Vector3::from_fn(|k, _| self.actuators.get(k).map_or(0.0, |s| s.get(x)));
        let dt = self.w_jinv * dq;
        dp[3] += dt.x;
        dp[4] += dt.y;
        dp[5] += dt.z;
        dp
    }
}

impl PoseErrorModel for ParallelModel {
    fn dim(&self) -> usize {
        self.dim
    }

    /// Eq. 11 over the limbs' errors of Eq. 10. For the linear model the clearance maps are
    /// applied in their folded 3×3 form, grouped by clearance (one sine and cosine of a shared
    /// γ for all limbs), without allocation; the result equals the limb-by-limb combination of
    /// [`ParallelModel::limb_error`] up to rounding.
    fn pose_error(&self, x: &[f64]) -> Twist {
        if let Some(folded) = &self.folded {
            return self.pose_error_folded(folded, x);
        }
        let mut out = self.limb_error(0, x);
        for i in 1..self.limbs.len() {
            let d = self.limb_error(i, x);
            for k in 0..6 {
                out[k] = match self.combine {
                    Combine::SignedMin => out[k].min(d[k]),
                    Combine::AbsMin if d[k].abs() < out[k].abs() => d[k],
                    Combine::AbsMin => out[k],
                };
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};

    use super::*;

    /// The CPM of `examples/fuzzy-cpm.toml`, its readings changed by `edit`.
    fn cpm(edit: impl FnOnce(&mut Readings)) -> Parallel {
        let mut readings = super::super::papers::CPM_READINGS;
        edit(&mut readings);
        super::super::papers::cpm(readings).unwrap().1
    }

    /// Parameter vectors spread over the supports (nominal × [0, 2]: the fuzzy numbers are
    /// ⟨0, m, 2m⟩), seeded.
    fn samples(par: &Parallel, n: usize) -> Vec<Vec<f64>> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let nominal = par.nominal();
        (0..n).map(|_| nominal.iter().map(|v| v * 2.0 * rng.random::<f64>()).collect()).collect()
    }

    #[test]
    fn folded_evaluation_equals_the_limb_by_limb_combination() {
        // Reference: Eq. 11 applied to the limbs' errors of `limb_error` (each limb's 6×6 maps
        // times its screws, Eq. 10), combined componentwise as the paper prints; the folded,
        // grouped evaluation must agree to rounding (1e-13 of the largest limb component) for
        // every reading.
        let p = Vector3::new(0.069, 0.089, 0.089);
        let readings: [fn(&mut Readings); 5] = [
            |_| {},
            |r| r.clearances = Sharing::Independent,
            |r| r.rotate = Rotate::Before,
            |r| r.combine = Combine::AbsMin,
            |r| r.actuator_jacobian = ActuatorJacobian::Limbs,
        ];
        for (case, edit) in readings.into_iter().enumerate() {
            let par = cpm(edit);
            let m = par.model(&p, ModelKind::Linear).unwrap();
            assert!(m.folded.is_some());
            for x in samples(&par, 200) {
                let limbs: Vec<Twist> = (0..3).map(|i| m.limb_error(i, &x)).collect();
                let scale = limbs.iter().map(nalgebra::Matrix::amax).fold(0.0, f64::max);
                let got = m.pose_error(&x);
                for k in 0..6 {
                    let want = match par.readings.combine {
                        Combine::SignedMin => limbs.iter().map(|t| t[k]).fold(f64::INFINITY, f64::min),
                        Combine::AbsMin => {
                            limbs.iter().map(|t| t[k]).min_by(|a, b| a.abs().total_cmp(&b.abs())).unwrap()
                        }
                    };
                    assert!((got[k] - want).abs() <= 1e-13 * scale, "case {case} k {k}: {} vs {want}", got[k]);
                }
            }
        }
        // A NaN input is passed on, never hidden by the minimum.
        let par = cpm(|_| {});
        let m = par.model(&p, ModelKind::Linear).unwrap();
        let mut x = par.nominal();
        x[13] = f64::NAN;
        assert!(m.pose_error(&x).iter().any(|v| v.is_nan()));
    }

    #[test]
    fn actuator_split_reproduces_the_model_bit_for_bit() {
        // Reference: the model's own translation error. With J = I and the signed minimum,
        // `Δq_k + m_k(c)` must equal it exactly (the same sums; rounding of `+ q` is monotone,
        // so it commutes with the minimum), which lets the fuzzy method report exact zeros.
        let p = Vector3::new(0.069, 0.089, 0.089);
        for sharing in [Sharing::Shared, Sharing::Independent] {
            let par = cpm(|r| r.clearances = sharing);
            let m = par.model(&p, ModelKind::Linear).unwrap();
            let split = m.actuator_split().expect("J = I, signed minimum");
            assert_eq!(split.kept.len() + 3, par.dim());
            for x in samples(&par, 200) {
                let c: Vec<f64> = split.kept.iter().map(|&i| x[i]).collect();
                let mc = split.clearance_min(&c);
                let dp = m.pose_error(&x);
                for k in 0..3 {
                    assert_eq!(mc[k] + split.actuators[k].get(&x), dp[3 + k], "{sharing:?} axis {k}");
                }
            }
        }
        // The split holds only for the signed minimum with J = I, and the linear model.
        let other: [fn(&mut Readings); 2] =
            [|r| r.combine = Combine::AbsMin, |r| r.actuator_jacobian = ActuatorJacobian::Limbs];
        for (case, edit) in other.into_iter().enumerate() {
            assert!(cpm(edit).model(&p, ModelKind::Linear).unwrap().actuator_split().is_none(), "case {case}");
        }
        assert!(cpm(|_| {}).model(&p, ModelKind::Exact).unwrap().actuator_split().is_none());
    }
}
