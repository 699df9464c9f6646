//! Certified extrema of `‖δp‖` for the linear pose-error models, by support functions: the
//! bounds behind the fuzzy method's certified α-cut maxima (`auto` optimiser). [`SupportSet`]
//! is the linear serial model's error set, described below; [`LimbsMinSet`] the linear parallel
//! model's under Eq. 11's signed minimum (see its documentation).
//!
//! In the linear model (fuzzy paper Eqs. 6–9) the part of δp a response measures (`δp_t` or
//! `δp_r`) is `s(x) = c + Σ_i x_i·col_i + Σ_j A_j·δe_j(λ_j)`, where `A_j` is the 3×6 block of
//! joint j's clearance map and `δe_j` its screw (Eq. 1). When every parameter enters one term
//! only, the set `S = {s(x) : x ∈ box}` is a Minkowski sum: the point `c`, a segment per error
//! column and one set per joint. Then
//!
//! `max_{x} ‖s(x)‖ = max_{‖d‖=1} h_S(d)`, `h_S(d) = dᵀc + Σ_i max(lo_i·dᵀcol_i, hi_i·dᵀcol_i) + Σ_j h_j(d)`,
//!
//! and each joint's support function `h_j(d) = max over its box of dᵀA_j δe_j` is in closed form:
//! β_z and b_z enter linearly (their best bound), and for β_xy, b_xy and γ the function
//! `φ(γ) = max_{β_xy} β_xy·u(γ) + max_{b_xy} b_xy·v(γ)` (u, v sinusoids in γ) is one sinusoid on
//! each arc between zeros of u and v, maximised exactly on every arc.
//!
//! The outer 2-D problem is solved by branch and bound over spherical triangles (a subdivided
//! octahedron). `h_S` is convex and positively homogeneous, so on the triangle with vertices
//! `v_1, v_2, v_3` it is at most `max_k h_S(v_k) / ρ` (ρ: distance of the origin to the flat
//! triangle's plane; a spherical triangle is the radial projection of the flat one) — a bound
//! whose gap falls with the square of the triangle's size. Lower bounds are realised points:
//! the support points `s(x(d))` of every direction tried, improved by the ascent
//! `d ← s/‖s‖` (which never decreases `‖s‖`). The search ends when the best bound is within the
//! relative tolerance of the best realised value, or on a budget of directions; the bound holds
//! up to floating-point rounding (a slack of 1e-12 × the set's radius bound is added).
//!
//! The minimum: `min ‖s‖ ≥ dist(0, conv S) ≥ max_{‖u‖=1} −h_S(−u)`; Gilbert's algorithm
//! (E. G. Gilbert, "An iterative procedure for computing the minimum of a quadratic form on a
//! convex set", SIAM J. Control 4, 1966) gives that lower bound and a start for a search; a zero
//! is certified directly when the box contains a zero of every term.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::Vector3;

use crate::error::{Result, invalid};
use crate::propagation::ErrorKind;
use crate::propagation::inputs::Slot;
use crate::propagation::linear::LinearModel;
use crate::propagation::parallel::ActuatorSplit;

/// A term's value range: a parameter of `x` with its bounds, or a constant.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Range {
    Param { index: usize, lo: f64, hi: f64 },
    Const(f64),
}

impl Range {
    fn bounds(self) -> (f64, f64) {
        match self {
            Self::Param { lo, hi, .. } => (lo, hi),
            Self::Const(v) => (v, v),
        }
    }

    /// `max_{v ∈ range} v·c` and the maximiser.
    #[inline]
    fn best(self, c: f64) -> (f64, f64) {
        let (lo, hi) = self.bounds();
        if c >= 0.0 { (hi * c, hi) } else { (lo * c, lo) }
    }

    fn set(self, x: &mut [f64], v: f64) {
        if let Self::Param { index, .. } = self {
            x[index] = v;
        }
    }

    fn contains_zero(self) -> bool {
        let (lo, hi) = self.bounds();
        lo <= 0.0 && 0.0 <= hi
    }

    fn magnitude(self) -> f64 {
        let (lo, hi) = self.bounds();
        lo.abs().max(hi.abs())
    }
}

#[derive(Debug, Clone)]
struct Segment {
    column: Vector3<f64>,
    range: Range,
}

#[derive(Debug, Clone)]
struct JointSet {
    /// The response rows of the clearance map's six columns.
    a: [Vector3<f64>; 6],
    /// `[β_z, β_xy, γ, b_xy, b_z]`.
    slots: [Range; 5],
}

/// The best choice of one joint's parameters for a direction.
#[derive(Debug, Clone, Copy)]
struct JointChoice {
    value: f64,
    beta_z: f64,
    beta_xy: f64,
    gamma: f64,
    b_xy: f64,
    b_z: f64,
}

impl JointSet {
    /// `h_j(d)` and its maximiser, in closed form (see the module documentation).
    fn support(&self, d: &Vector3<f64>) -> JointChoice {
        let c: [f64; 6] = std::array::from_fn(|k| d.dot(&self.a[k]));
        Self::choice(&self.slots, &c)
    }

    /// `max cᵀδe(λ)` over the joint's box (`c`: the coefficients of the screw's six entries) and
    /// its maximiser, in closed form.
    fn choice(slots: &[Range; 5], c: &[f64; 6]) -> JointChoice {
        let (vz, beta_z) = slots[0].best(c[2]);
        let (vbz, b_z) = slots[4].best(c[5]);
        let (vg, gamma, beta_xy, b_xy) = Self::gamma_part(slots, c[0], c[1], c[3], c[4]);
        JointChoice { value: vz + vbz + vg, beta_z, beta_xy, gamma, b_xy, b_z }
    }

    /// `max_γ [max_B B·(p0 cos γ + p1 sin γ) + max_b b·(q0 cos γ + q1 sin γ)]` over γ's range.
    fn gamma_part(slots: &[Range; 5], p0: f64, p1: f64, q0: f64, q1: f64) -> (f64, f64, f64, f64) {
        let (bl, bh) = slots[1].bounds();
        let (tl, th) = slots[3].bounds();
        let (gl, gh) = slots[2].bounds();
        let phi = |g: f64| {
            let (s, c) = g.sin_cos();
            let u = p0 * c + p1 * s;
            let v = q0 * c + q1 * s;
            let kb = if u >= 0.0 { bh } else { bl };
            let kt = if v >= 0.0 { th } else { tl };
            (kb * u + kt * v, kb, kt)
        };
        if gh <= gl {
            let (v, kb, kt) = phi(gl);
            return (v, gl, kb, kt);
        }
        let gh = gh.min(gl + TAU);
        // Arc ends: the range ends and the zeros of u and v inside it.
        let mut cuts = [0.0; 10];
        let mut n = 0;
        cuts[n] = gl;
        n += 1;
        for (a, b) in [(p0, p1), (q0, q1)] {
            if a == 0.0 && b == 0.0 {
                continue;
            }
            let z0 = b.atan2(a) + FRAC_PI_2;
            let mut z = z0 + ((gl - z0) / PI).ceil() * PI;
            while z < gh && n < 9 {
                if z > gl {
                    cuts[n] = z;
                    n += 1;
                }
                z += PI;
            }
        }
        cuts[n] = gh;
        n += 1;
        let cuts = &mut cuts[..n];
        cuts.sort_by(f64::total_cmp);
        let mut best = (f64::NEG_INFINITY, gl, bl, tl);
        let mut consider = |g: f64| {
            let (v, kb, kt) = phi(g);
            if v > best.0 {
                best = (v, g, kb, kt);
            }
        };
        for w in cuts.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            consider(t0);
            if t1 <= t0 {
                continue;
            }
            // On the open arc u and v keep their signs: one sinusoid A cos γ + B sin γ.
            let (s, c) = (0.5 * (t0 + t1)).sin_cos();
            let kb = if p0 * c + p1 * s >= 0.0 { bh } else { bl };
            let kt = if q0 * c + q1 * s >= 0.0 { th } else { tl };
            let (a, b) = (kb * p0 + kt * q0, kb * p1 + kt * q1);
            if a != 0.0 || b != 0.0 {
                let peak = b.atan2(a);
                let peak = peak + ((t0 - peak) / TAU).ceil() * TAU;
                if peak <= t1 {
                    consider(peak);
                }
            }
        }
        consider(gh);
        best
    }

    fn radius(&self) -> f64 {
        let m = self.slots.map(Range::magnitude);
        let n = self.a.map(|v| v.norm());
        m[0] * n[2]
            + m[1] * (n[0] * n[0] + n[1] * n[1]).sqrt()
            + m[3] * (n[3] * n[3] + n[4] * n[4]).sqrt()
            + m[4] * n[5]
    }
}

/// Settings of the certified maximum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertifiedSettings {
    /// Stop when `upper bound ≤ attained · (1 + rel_tol)` (default 1e-7: a maximum attained on a
    /// whole curve of directions, e.g. a rotation error symmetric about parallel joint axes,
    /// needs ~1/√rel_tol triangles along it).
    pub rel_tol: f64,
    /// The most directions evaluated.
    pub max_directions: usize,
    /// A decision threshold (default none): stop as soon as whether `max ‖s‖ > threshold` is
    /// certain, i.e. a realised value exceeds it or the global upper bound is at or below it
    /// (then `converged` is false unless the tolerance was met as well). Bisections on the
    /// crossing of a limit need only that answer.
    pub threshold: Option<f64>,
}

impl Default for CertifiedSettings {
    fn default() -> Self {
        Self { rel_tol: 1e-7, max_directions: 200_000, threshold: None }
    }
}

/// A certified maximum of `‖s(x)‖` over the box.
#[derive(Debug, Clone, PartialEq)]
pub struct CertifiedMax {
    /// `‖s(x)‖` at the returned point (a realised value, not a bound).
    pub value: f64,
    /// A rigorous upper bound of the maximum (≥ `value`).
    pub upper_bound: f64,
    /// The point of the box that attains `value`.
    pub x: Vec<f64>,
    /// Support-function evaluations (directions tried).
    pub evaluations: usize,
    /// Whether the relative tolerance was met (else the direction budget ended the search).
    pub converged: bool,
}

/// A certified lower bound of the minimum of `‖s(x)‖` and a start for a search.
#[derive(Debug, Clone, PartialEq)]
pub struct MinimumBound {
    /// `min ‖s(x)‖ ≥ lower_bound`.
    pub lower_bound: f64,
    /// A point of the box: the minimiser if `exact`, else the support point of the best dual
    /// direction (a start for a search).
    pub x: Vec<f64>,
    /// `‖s(x)‖` at `x`.
    pub value: f64,
    /// Whether `x` attains the lower bound (the box contains a zero of every term).
    pub exact: bool,
    /// Support-function evaluations.
    pub evaluations: usize,
}

/// The set `S = {s(x)}` of the linear serial model's translation or rotation error over a box,
/// as a Minkowski sum of a point, segments and per-joint sets.
#[derive(Debug, Clone)]
pub struct SupportSet {
    dim: usize,
    lo: Vec<f64>,
    constant: Vector3<f64>,
    segments: Vec<Segment>,
    joints: Vec<JointSet>,
    radius: f64,
}

/// A branch-and-bound entry (a triangle of directions) ordered by its bound alone, by
/// `f64::total_cmp`: entries of equal bound compare equal whatever they carry, and a
/// `BinaryHeap` pops the largest bound first.
#[derive(Debug, Clone, Copy)]
struct ByBound<T> {
    bound: f64,
    item: T,
}

impl<T> PartialEq for ByBound<T> {
    fn eq(&self, o: &Self) -> bool {
        self.bound.total_cmp(&o.bound) == Ordering::Equal
    }
}
impl<T> Eq for ByBound<T> {}
impl<T> PartialOrd for ByBound<T> {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl<T> Ord for ByBound<T> {
    fn cmp(&self, o: &Self) -> Ordering {
        self.bound.total_cmp(&o.bound)
    }
}

impl SupportSet {
    /// The set of the `response` part of `model`'s δp over the box `[lo, hi]` (internal units).
    /// Returns `None` when a parameter enters two terms (the sum is then not a Minkowski sum
    /// of independent sets and no certificate is offered).
    pub fn from_linear(model: &LinearModel, response: ErrorKind, lo: &[f64], hi: &[f64]) -> Result<Option<Self>> {
        crate::optimize::check_box(lo, hi)?;
        let dim = lo.len();
        let rows = match response {
            ErrorKind::Translation => 3,
            ErrorKind::Rotation => 0,
        };
        let part = |v: &nalgebra::Vector6<f64>| Vector3::new(v[rows], v[rows + 1], v[rows + 2]);
        let mut uses = vec![0usize; dim];
        let mut cols: Vec<Option<Vector3<f64>>> = vec![None; dim];
        for (i, col) in model.columns() {
            if *i >= dim {
                return Err(invalid("bounds", format!("the model has parameter {i}, the box only {dim}")));
            }
            *cols[*i].get_or_insert_with(Vector3::zeros) += part(col);
        }
        for (i, c) in cols.iter().enumerate() {
            if c.is_some() {
                uses[i] += 1;
            }
        }
        let range = |s: Slot, uses: &mut Vec<usize>| -> Result<Range> {
            Ok(match s {
                Slot::Const(v) => Range::Const(v),
                Slot::Param(i) if i < dim => {
                    uses[i] += 1;
                    Range::Param { index: i, lo: lo[i], hi: hi[i] }
                }
                Slot::Param(i) => {
                    return Err(invalid("bounds", format!("the model has parameter {i}, the box only {dim}")));
                }
            })
        };
        let mut joints = Vec::new();
        for c in model.clearance_maps() {
            let a = std::array::from_fn(|k| part(&c.map.column(k).into_owned()));
            let mut slots = [Range::Const(0.0); 5];
            for (k, s) in c.clearance.slots.iter().enumerate() {
                slots[k] = range(*s, &mut uses)?;
            }
            joints.push(JointSet { a, slots });
        }
        if uses.iter().any(|&u| u > 1) {
            return Ok(None);
        }
        let segments: Vec<Segment> = cols
            .iter()
            .enumerate()
            .filter_map(|(i, c)| {
                c.map(|column| Segment { column, range: Range::Param { index: i, lo: lo[i], hi: hi[i] } })
            })
            .collect();
        let constant = part(model.constant());
        let radius = constant.norm()
            + segments.iter().map(|s| s.column.norm() * s.range.magnitude()).sum::<f64>()
            + joints.iter().map(JointSet::radius).sum::<f64>();
        Ok(Some(Self { dim, lo: lo.to_vec(), constant, segments, joints, radius }))
    }

    /// A bound of `max ‖s‖` from the triangle inequality (the Lipschitz constant of `h_S`).
    pub fn radius_bound(&self) -> f64 {
        self.radius
    }

    /// The support function `h_S(d)` and the support point `s(x(d))`.
    pub fn support(&self, d: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let mut h = d.dot(&self.constant);
        let mut s = self.constant;
        for seg in &self.segments {
            let (v, t) = seg.range.best(d.dot(&seg.column));
            h += v;
            s += seg.column * t;
        }
        for j in &self.joints {
            let ch = j.support(d);
            h += ch.value;
            let (sg, cg) = ch.gamma.sin_cos();
            s += j.a[0] * (ch.beta_xy * cg)
                + j.a[1] * (ch.beta_xy * sg)
                + j.a[2] * ch.beta_z
                + j.a[3] * (ch.b_xy * cg)
                + j.a[4] * (ch.b_xy * sg)
                + j.a[5] * ch.b_z;
        }
        (h, s)
    }

    /// The parameter vector that attains the support point in direction `d`.
    pub fn support_x(&self, d: &Vector3<f64>) -> Vec<f64> {
        let mut x = self.lo.clone();
        for seg in &self.segments {
            let (_, t) = seg.range.best(d.dot(&seg.column));
            seg.range.set(&mut x, t);
        }
        for j in &self.joints {
            let ch = j.support(d);
            for (slot, v) in j.slots.iter().zip([ch.beta_z, ch.beta_xy, ch.gamma, ch.b_xy, ch.b_z]) {
                slot.set(&mut x, v);
            }
        }
        x
    }

    /// The point `s(x)` for a parameter vector (the model's response part, for checks).
    pub fn point(&self, x: &[f64]) -> Vector3<f64> {
        let get = |r: Range| match r {
            Range::Param { index, .. } => x[index],
            Range::Const(v) => v,
        };
        let mut s = self.constant;
        for seg in &self.segments {
            s += seg.column * get(seg.range);
        }
        for j in &self.joints {
            let [bz, bxy, g, txy, tz] = j.slots.map(get);
            let (sg, cg) = g.sin_cos();
            s += j.a[0] * (bxy * cg)
                + j.a[1] * (bxy * sg)
                + j.a[2] * bz
                + j.a[3] * (txy * cg)
                + j.a[4] * (txy * sg)
                + j.a[5] * tz;
        }
        s
    }

    /// The certified maximum of `‖s(x)‖` over the box, by branch and bound over the sphere
    /// (see the module documentation).
    pub fn maximum_norm(&self, settings: &CertifiedSettings) -> CertifiedMax {
        let slack = 1e-12 * self.radius;
        let mut evaluations = 0;
        let mut best_value = f64::NEG_INFINITY;
        let mut best_d = Vector3::x();
        let mut verts: Vec<Vector3<f64>> = Vec::new();
        let mut hv: Vec<f64> = Vec::new();
        let add = |d: Vector3<f64>,
                   verts: &mut Vec<Vector3<f64>>,
                   hv: &mut Vec<f64>,
                   best_value: &mut f64,
                   best_d: &mut Vector3<f64>,
                   evaluations: &mut usize| {
            let (h, s) = self.support(&d);
            *evaluations += 1;
            let n = s.norm();
            if n > *best_value {
                *best_value = n;
                *best_d = d;
                // Ascent d ← s/‖s‖: ‖s(d')‖ ≥ d'ᵀs = ‖s‖.
                let mut cur = s;
                for _ in 0..20 {
                    let m = cur.norm();
                    if m == 0.0 {
                        break;
                    }
                    let d2 = cur / m;
                    let (_, s2) = self.support(&d2);
                    *evaluations += 1;
                    let n2 = s2.norm();
                    if n2 > *best_value * (1.0 + 1e-15) {
                        *best_value = n2;
                        *best_d = d2;
                        cur = s2;
                    } else {
                        break;
                    }
                }
            }
            verts.push(d);
            hv.push(h);
            verts.len() - 1
        };
        for d in [Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y(), Vector3::z(), -Vector3::z()] {
            add(d, &mut verts, &mut hv, &mut best_value, &mut best_d, &mut evaluations);
        }
        let bound = |v: [usize; 3], verts: &[Vector3<f64>], hv: &[f64]| {
            let m = v.iter().map(|&k| hv[k]).fold(f64::NEG_INFINITY, f64::max);
            let n = (verts[v[1]] - verts[v[0]]).cross(&(verts[v[2]] - verts[v[0]]));
            let nn = n.norm();
            let rho = if nn > 0.0 { (n.dot(&verts[v[0]]) / nn).abs() } else { 1.0 };
            if m > 0.0 { m / rho.min(1.0) + slack } else { m + slack }
        };
        let mut heap = BinaryHeap::new();
        for v in [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]] {
            heap.push(ByBound { bound: bound(v, &verts, &hv), item: v });
        }
        let mut mids: HashMap<(usize, usize), usize> = HashMap::new();
        let mut discarded = f64::NEG_INFINITY;
        let tol = |best: f64| settings.rel_tol * best.abs() + slack;
        // An emptied queue means every triangle was discarded: converged.
        let mut converged = true;
        let mut top = f64::NEG_INFINITY;
        while let Some(t) = heap.pop() {
            if t.bound <= best_value + tol(best_value) {
                top = t.bound;
                break;
            }
            if let Some(th) = settings.threshold
                && (best_value > th || t.bound.max(discarded) <= th)
            {
                converged = false;
                heap.push(t);
                break;
            }
            if evaluations >= settings.max_directions {
                converged = false;
                heap.push(t);
                break;
            }
            let [a, b, c] = t.item;
            let mut mid = |i: usize, j: usize, verts: &mut Vec<Vector3<f64>>, hv: &mut Vec<f64>| {
                let key = (i.min(j), i.max(j));
                if let Some(&m) = mids.get(&key) {
                    return m;
                }
                let d = (verts[i] + verts[j]).normalize();
                let m = add(d, verts, hv, &mut best_value, &mut best_d, &mut evaluations);
                mids.insert(key, m);
                m
            };
            let ab = mid(a, b, &mut verts, &mut hv);
            let bc = mid(b, c, &mut verts, &mut hv);
            let ca = mid(c, a, &mut verts, &mut hv);
            for v in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
                let bd = bound(v, &verts, &hv);
                if bd <= best_value + tol(best_value) {
                    discarded = discarded.max(bd);
                } else {
                    heap.push(ByBound { bound: bd, item: v });
                }
            }
        }
        top = heap.iter().map(|t| t.bound).fold(top, f64::max).max(discarded);
        // Final ascent d ← s/‖s‖ from the best direction (monotone; improves the realised value).
        for _ in 0..200 {
            let (_, s) = self.support(&best_d);
            let n = s.norm();
            if n == 0.0 {
                break;
            }
            let d2 = s / n;
            let (_, s2) = self.support(&d2);
            evaluations += 2;
            if s2.norm() > best_value * (1.0 + 1e-16) {
                best_value = s2.norm();
                best_d = d2;
            } else {
                break;
            }
        }
        let x = self.support_x(&best_d);
        let value = self.point(&x).norm();
        CertifiedMax { value, upper_bound: top.max(value).max(best_value), x, evaluations, converged }
    }

    /// A certified lower bound of `min ‖s(x)‖` (exact 0 when every term can vanish), by Gilbert's
    /// algorithm on the convex hull (Gilbert 1966).
    pub fn minimum_norm_bound(&self, iterations: usize) -> MinimumBound {
        let zero = self.constant == Vector3::zeros()
            && self.segments.iter().all(|s| s.range.contains_zero())
            && self.joints.iter().all(|j| [0, 1, 3, 4].iter().all(|&k| j.slots[k].contains_zero()));
        if zero {
            let mut x = self.lo.clone();
            for s in &self.segments {
                s.range.set(&mut x, 0.0);
            }
            for j in &self.joints {
                for k in [0, 1, 3, 4] {
                    j.slots[k].set(&mut x, 0.0);
                }
            }
            let value = self.point(&x).norm();
            return MinimumBound { lower_bound: 0.0, value, x, exact: value == 0.0, evaluations: 0 };
        }
        let mut evaluations = 1;
        let (_, mut w) = self.support(&-self.constant.try_normalize(0.0).unwrap_or_else(Vector3::x));
        let mut lower = 0.0_f64;
        let mut best_u = w.try_normalize(0.0).unwrap_or_else(Vector3::x);
        for _ in 0..iterations {
            let n = w.norm();
            if n == 0.0 {
                lower = 0.0;
                break;
            }
            let u = w / n;
            let (h, s) = self.support(&-u);
            evaluations += 1;
            // min_{s∈S} uᵀs = −h_S(−u) ≤ dist(0, conv S).
            if -h > lower {
                lower = -h;
                best_u = u;
            }
            if lower >= n * (1.0 - 1e-12) {
                break;
            }
            let dw = s - w;
            let dd = dw.norm_squared();
            if dd == 0.0 {
                break;
            }
            let t = (-w.dot(&dw) / dd).clamp(0.0, 1.0);
            w += dw * t;
        }
        let x = self.support_x(&-best_u);
        let value = self.point(&x).norm();
        MinimumBound { lower_bound: lower.max(0.0).min(value), x, value, exact: false, evaluations }
    }

    /// The number of parameters of the box.
    pub fn dim(&self) -> usize {
        self.dim
    }
}

/// One clearance of a parallel manipulator whose limbs share it (fuzzy paper Eqs. 10–11): its
/// five slots and, per limb, the 3×6 map of its screw `[β_xy cos γ, β_xy sin γ, β_z, b_xy cos γ,
/// b_xy sin γ, b_z]` to that limb's translation error (rows: base axes; zero for a limb the
/// clearance does not act on).
#[derive(Debug, Clone, PartialEq)]
pub struct LimbsClearance {
    /// `[β_z, β_xy, γ, b_xy, b_z]`, indices into the searched vector `c`.
    pub slots: [Slot; 5],
    /// Per limb, `maps[i][k][m]`: entry `m` of the screw into base axis `k` of limb `i`.
    pub maps: Vec<[[f64; 6]; 3]>,
}

/// The translation error of a parallel manipulator's linear model under Eq. 11's signed
/// minimum, `v(c, q) = q + m(c)` with `m_k(c) = min_i a_ik(c)`, over a box of clearances `c` and
/// actuator errors `q` (one per base axis); each `a_ik` is a sum of per-clearance terms.
///
/// A certified upper bound of `max ‖v‖`: with `‖v‖ = max_{‖d‖=1} dᵀv`, on the octant of signs
/// `σ_k` of `d` every axis with `σ_k < 0` has `d_k v_k = max_i d_k (q_k + a_ik)` and every axis
/// with `σ_k > 0` has `d_k v_k ≤ d_k (q_k + a_ik)` for any limb `i`; so for a choice `ι` of one
/// limb per axis, `F_ι(d) = max_{c,q} Σ_k d_k (q_k + a_{ι_k k}(c))` — a sum of support functions
/// in closed form, as for the serial chain — gives
/// `max_{c,q} dᵀv ≤ max_{ι on σ<0 axes} min_{ι on σ>0 axes} F_ι(d)`. Each `F_ι` is convex and
/// positively homogeneous, so on a spherical triangle of one octant it is at most
/// `max_vertices F_ι / ρ`; branch and bound over the octants' triangles then bounds the maximum,
/// the limb choice adapting to each triangle. The bound is exact where the maximiser's positive
/// components have a strict minimum over the limbs (the relaxation is then tight at it).
#[derive(Debug, Clone)]
pub struct LimbsMinSet {
    lo: Vec<f64>,
    joints: Vec<(LimbMaps, [Range; 5])>,
    actuators: [(f64, f64); 3],
    /// Per axis, the limbs with distinct rows (one of each group of identical ones).
    choices: [Vec<usize>; 3],
    radius: f64,
}

/// Per limb, the 3×6 map of one clearance's screw to the limb's translation error.
type LimbMaps = Vec<[[f64; 6]; 3]>;

/// A triangle of one octant of directions (its heap entries are ordered by [`ByBound`]).
#[derive(Debug, Clone, Copy)]
struct OctTri {
    v: [usize; 3],
    positive: [bool; 3],
    /// Index of its kept limb choices.
    list: usize,
}

/// The clearances of an actuator split with their per-limb translation maps, slots into `c`.
fn limbs_clearances(split: &ActuatorSplit) -> Vec<LimbsClearance> {
    split
        .clearance_maps()
        .map(|(slots, folded)| {
            let mut maps = vec![[[0.0; 6]; 3]; split.limbs()];
            for m in folded {
                for (k, row) in maps[m.limb].iter_mut().enumerate() {
                    for j in 0..3 {
                        row[j] = m.k[(k, j)];
                        row[j + 3] = m.r[(k, j)];
                    }
                }
            }
            LimbsClearance { slots: *slots, maps }
        })
        .collect()
}

impl LimbsMinSet {
    /// The set of the clearances of an actuator split ([`ActuatorSplit`]: the linear parallel
    /// model with the actuator errors split off) over the box `[lo, hi]` of `c`, with actuator
    /// errors in `actuators[k]` along base axis k; otherwise as [`LimbsMinSet::new`].
    pub fn from_split(
        split: &ActuatorSplit,
        actuators: [(f64, f64); 3],
        lo: &[f64],
        hi: &[f64],
    ) -> Result<Option<Self>> {
        Self::new(&limbs_clearances(split), actuators, lo, hi)
    }

    /// The set over the box `[lo, hi]` of `c` with actuator errors in `actuators[k]` (lower,
    /// upper) along base axis k. `None` when a parameter enters two clearances or the limbs
    /// disagree in number (no Minkowski structure).
    pub fn new(
        clearances: &[LimbsClearance],
        actuators: [(f64, f64); 3],
        lo: &[f64],
        hi: &[f64],
    ) -> Result<Option<Self>> {
        crate::optimize::check_box(lo, hi)?;
        let dim = lo.len();
        let limbs = clearances.first().map_or(1, |c| c.maps.len());
        let mut uses = vec![0usize; dim];
        let mut joints = Vec::with_capacity(clearances.len());
        for c in clearances {
            if c.maps.len() != limbs || limbs == 0 {
                return Ok(None);
            }
            let mut slots = [Range::Const(0.0); 5];
            for (k, s) in c.slots.iter().enumerate() {
                slots[k] = match *s {
                    Slot::Const(v) => Range::Const(v),
                    Slot::Param(i) if i < dim => {
                        uses[i] += 1;
                        Range::Param { index: i, lo: lo[i], hi: hi[i] }
                    }
                    Slot::Param(i) => {
                        return Err(invalid("bounds", format!("a clearance has parameter {i}, the box only {dim}")));
                    }
                };
            }
            joints.push((c.maps.clone(), slots));
        }
        if uses.iter().any(|&u| u > 1) {
            return Ok(None);
        }
        if actuators.iter().any(|&(l, h)| !(l.is_finite() && h.is_finite() && l <= h)) {
            return Err(invalid("bounds", "the actuator errors' bounds must be finite with lower ≤ upper"));
        }
        let choices = std::array::from_fn(|k| {
            let mut reps: Vec<usize> = Vec::new();
            for i in 0..limbs {
                if !reps.iter().any(|&r| joints.iter().all(|(m, _)| m[r][k] == m[i][k])) {
                    reps.push(i);
                }
            }
            reps
        });
        let mut radius: f64 = actuators.iter().map(|&(l, h)| l.abs().max(h.abs())).sum();
        for (maps, slots) in &joints {
            let m = slots.map(Range::magnitude);
            let worst = maps
                .iter()
                .map(|t| {
                    let col = |j: usize| (t[0][j] * t[0][j] + t[1][j] * t[1][j] + t[2][j] * t[2][j]).sqrt();
                    m[0] * col(2) + m[1] * (col(0) + col(1)) + m[3] * (col(3) + col(4)) + m[4] * col(5)
                })
                .fold(0.0, f64::max);
            radius += worst;
        }
        Ok(Some(Self { lo: lo.to_vec(), joints, actuators, choices, radius }))
    }

    /// The number of limb choices `ι` (the product of the distinct limbs per axis).
    fn selections(&self) -> usize {
        self.choices.iter().map(Vec::len).product()
    }

    /// Limb choice number `s` as choice indices per axis.
    fn selection(&self, s: usize) -> [usize; 3] {
        let n0 = self.choices[0].len();
        let n1 = self.choices[1].len();
        [s % n0, (s / n0) % n1, s / (n0 * n1)]
    }

    /// `F_ι(d)` for limb choice number `s`: the actuators' best ends plus every clearance's
    /// support function in closed form.
    fn support_one(&self, d: &Vector3<f64>, s: usize) -> f64 {
        let idx = self.selection(s);
        let rows = [self.choices[0][idx[0]], self.choices[1][idx[1]], self.choices[2][idx[2]]];
        let mut h: f64 = (0..3).map(|k| (d[k] * self.actuators[k].0).max(d[k] * self.actuators[k].1)).sum();
        for (maps, slots) in &self.joints {
            let c: [f64; 6] = std::array::from_fn(|m| {
                d.x * maps[rows[0]][0][m] + d.y * maps[rows[1]][1][m] + d.z * maps[rows[2]][2][m]
            });
            h += JointSet::choice(slots, &c).value;
        }
        h
    }

    /// `F_ι` (choice number `s`) at vertex `v`, computed once.
    fn cached(&self, v: usize, s: usize, verts: &[Vector3<f64>], fv: &mut [f64]) -> f64 {
        let n = self.selections();
        let f = &mut fv[v * n + s];
        if f.is_nan() {
            *f = self.support_one(&verts[v], s);
        }
        *f
    }

    /// The bound of `F_ι` (choice number `s`) on the spherical triangle `t`: the largest vertex
    /// value over ρ, the distance of the origin to the flat triangle's plane (a convex,
    /// positively homogeneous function on the radial projection of the flat triangle).
    fn triangle_bound(&self, t: [usize; 3], s: usize, verts: &[Vector3<f64>], fv: &mut [f64], slack: f64) -> f64 {
        let nrm = (verts[t[1]] - verts[t[0]]).cross(&(verts[t[2]] - verts[t[0]]));
        let nn = nrm.norm();
        let rho = if nn > 0.0 { (nrm.dot(&verts[t[0]]) / nn).abs().min(1.0) } else { 1.0 };
        let m = t.iter().map(|&v| self.cached(v, s, verts, fv)).fold(f64::NEG_INFINITY, f64::max);
        (if m > 0.0 { m / rho } else { m }) + slack
    }

    /// The clearances that attain `F_ι(d)` for limb choice number `s`.
    fn support_c(&self, d: &Vector3<f64>, s: usize) -> Vec<f64> {
        let idx = self.selection(s);
        let rows = [self.choices[0][idx[0]], self.choices[1][idx[1]], self.choices[2][idx[2]]];
        let mut x = self.lo.clone();
        for (maps, slots) in &self.joints {
            let c: [f64; 6] = std::array::from_fn(|m| {
                d.x * maps[rows[0]][0][m] + d.y * maps[rows[1]][1][m] + d.z * maps[rows[2]][2][m]
            });
            let ch = JointSet::choice(slots, &c);
            for (slot, v) in slots.iter().zip([ch.beta_z, ch.beta_xy, ch.gamma, ch.b_xy, ch.b_z]) {
                slot.set(&mut x, v);
            }
        }
        x
    }

    /// The limb choices grouped by their choice on the negative axes: `groups[g]` lists the
    /// choices (numbers) that differ only on the positive axes.
    fn groups(&self, positive: [bool; 3]) -> Vec<Vec<usize>> {
        let mut stride = 1;
        let mut strides = [0usize; 3];
        for k in 0..3 {
            if !positive[k] {
                strides[k] = stride;
                stride *= self.choices[k].len();
            }
        }
        let mut groups = vec![Vec::new(); stride];
        for s in 0..self.selections() {
            let idx = self.selection(s);
            groups[(0..3).map(|k| idx[k] * strides[k]).sum::<usize>()].push(s);
        }
        groups
    }

    /// A certified upper bound of `max ‖q + m(c)‖` by branch and bound over the octants (see
    /// the type's documentation), started from a realised value `found` (e.g. a search's).
    /// `value(c)` evaluates the true objective (with its best actuator errors) at realised
    /// support points; the result's `value` and `x` (a `c`) are the best of them, or `found`
    /// with an empty `x`. Each triangle keeps, per choice on its negative axes, the choices on
    /// its positive axes whose bound still exceeds the best value (a child's bound is the
    /// smaller of its own and its parent's, both valid on it), and `F_ι` is evaluated at a
    /// vertex only for the choices some triangle keeps. Stops when the bound is within
    /// `rel_tol` of the best realised value, on the budget of directions, or once a
    /// `threshold` is decided. `evaluations` counts directions.
    pub fn maximum_norm(
        &self,
        found: f64,
        value: &dyn Fn(&[f64]) -> f64,
        settings: &CertifiedSettings,
    ) -> CertifiedMax {
        let n = self.selections();
        let slack = 1e-12 * self.radius;
        let mut evaluations = 0;
        let mut best = found;
        let mut best_x: Vec<f64> = Vec::new();
        let mut verts: Vec<Vector3<f64>> = Vec::new();
        // F_ι at each vertex, NaN until needed.
        let mut fv: Vec<f64> = Vec::new();
        for d in [Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y(), Vector3::z(), -Vector3::z()] {
            verts.push(d);
            fv.extend(std::iter::repeat_n(f64::NAN, n));
            evaluations += 1;
        }
        // A triangle's bound from its kept choices; returns the kept list and the discarded max.
        let assess =
            |t: [usize; 3], kept: &[(Vec<usize>, f64)], best: f64, verts: &[Vector3<f64>], fv: &mut Vec<f64>| {
                let limit = best + settings.rel_tol * best.abs() + slack;
                let mut out: Vec<(Vec<usize>, f64)> = Vec::new();
                let mut dropped = f64::NEG_INFINITY;
                let mut top = (f64::NEG_INFINITY, usize::MAX);
                for (choices, parent) in kept {
                    let mut group_min = (f64::INFINITY, usize::MAX);
                    let mut alive = Vec::new();
                    for &s in choices {
                        let b = self.triangle_bound(t, s, verts, fv, slack);
                        if b < group_min.0 {
                            group_min = (b, s);
                        }
                        alive.push((s, b));
                    }
                    let g = group_min.0.min(*parent);
                    if g <= limit {
                        dropped = dropped.max(g);
                        continue;
                    }
                    // Keep the choices on the positive axes within 0.1 % of the group's minimum (any
                    // one of them gives a valid bound; the others are dropped to save evaluations).
                    let near = group_min.0 + 1e-3 * group_min.0.abs();
                    let keep: Vec<usize> = alive.iter().filter(|(_, b)| *b <= near).map(|&(s, _)| s).collect();
                    if g > top.0 {
                        top = (g, group_min.1);
                    }
                    out.push((keep, g));
                }
                (out, dropped, top)
            };
        let mut heap: BinaryHeap<ByBound<OctTri>> = BinaryHeap::new();
        let mut lists: Vec<Vec<(Vec<usize>, f64)>> = Vec::new();
        let mut discarded = f64::NEG_INFINITY;
        for v in [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]] {
            let c = verts[v[0]] + verts[v[1]] + verts[v[2]];
            let positive = [c.x > 0.0, c.y > 0.0, c.z > 0.0];
            let kept: Vec<(Vec<usize>, f64)> = self.groups(positive).into_iter().map(|g| (g, f64::INFINITY)).collect();
            let (out, dropped, top) = assess(v, &kept, best, &verts, &mut fv);
            discarded = discarded.max(dropped);
            if !out.is_empty() {
                lists.push(out);
                heap.push(ByBound { bound: top.0, item: OctTri { v, positive, list: lists.len() - 1 } });
            }
        }
        let mut mids: HashMap<(usize, usize), usize> = HashMap::new();
        let mut converged = false;
        let mut top_bound = f64::NEG_INFINITY;
        while let Some(t) = heap.pop() {
            if t.bound <= best + settings.rel_tol * best.abs() + slack {
                converged = true;
                top_bound = t.bound;
                break;
            }
            if let Some(th) = settings.threshold
                && (best > th || t.bound.max(discarded) <= th)
            {
                heap.push(t);
                break;
            }
            if evaluations >= settings.max_directions {
                heap.push(t);
                break;
            }
            let [a, b, c] = t.item.v;
            let mut mid = |i: usize, j: usize, verts: &mut Vec<Vector3<f64>>, fv: &mut Vec<f64>, e: &mut usize| {
                let key = (i.min(j), i.max(j));
                if let Some(&m) = mids.get(&key) {
                    return m;
                }
                verts.push((verts[i] + verts[j]).normalize());
                fv.extend(std::iter::repeat_n(f64::NAN, n));
                *e += 1;
                mids.insert(key, verts.len() - 1);
                verts.len() - 1
            };
            let ab = mid(a, b, &mut verts, &mut fv, &mut evaluations);
            let bc = mid(b, c, &mut verts, &mut fv, &mut evaluations);
            let ca = mid(c, a, &mut verts, &mut fv, &mut evaluations);
            let kept = std::mem::take(&mut lists[t.item.list]);
            for v in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
                let (out, dropped, top) = assess(v, &kept, best, &verts, &mut fv);
                discarded = discarded.max(dropped);
                if out.is_empty() {
                    continue;
                }
                // The realised point: the support point, at the triangle's centre, of the
                // choice that sets its bound.
                let centre = (verts[v[0]] + verts[v[1]] + verts[v[2]]).normalize();
                let x = self.support_c(&centre, top.1);
                let val = value(&x);
                if val > best {
                    best = val;
                    best_x = x;
                }
                lists.push(out);
                heap.push(ByBound {
                    bound: top.0,
                    item: OctTri { v, positive: t.item.positive, list: lists.len() - 1 },
                });
            }
        }
        if heap.is_empty() && top_bound == f64::NEG_INFINITY {
            converged = true;
        }
        top_bound = heap.iter().map(|t| t.bound).fold(top_bound, f64::max).max(discarded);
        CertifiedMax { value: best, upper_bound: top_bound.max(best), x: best_x, evaluations, converged }
    }
}
