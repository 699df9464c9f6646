//! Rigid-body motions: skew matrices, twists, the SE(3) exponential and logarithm, adjoint maps.
//!
//! A small displacement (twist, error screw) is ordered `[δr; δt]`: rotation first, then
//! translation, as in the fuzzy paper (Lara-Molina & Dumur 2021, Eqs. 1 and 5).

use nalgebra::{Isometry3, Matrix3, Matrix6, Rotation3, Translation3, UnitQuaternion, Vector3, Vector6};

/// A rigid transform (rotation and translation), the pose of a frame in another.
pub type Iso3 = Isometry3<f64>;

/// A twist or error screw `[δr; δt]` (rotation first, then translation).
pub type Twist = Vector6<f64>;

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The adjoint map of `T = (R, t)`: `adj(T) = [[R, 0], [[t]× R, R]]` (fuzzy paper Eq. 5).
///
/// It maps a twist expressed in the frame of `T` to the same twist expressed in the frame `T` is
/// given in.
pub fn adjoint(t: &Iso3) -> Matrix6<f64> {
    let r = t.rotation.to_rotation_matrix().into_inner();
    let tr = skew(&t.translation.vector) * r;
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&tr);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    m
}

/// The rotation `exp([ω]×)` of a rotation vector, accurate for tiny angles.
#[inline]
pub fn exp_rotation(omega: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(*omega)
}

/// The SE(3) exponential `exp(ξ^)` of a twist `ξ = [ω; v]`.
///
/// `R = exp([ω]×)`, `t = V v` with `V = I + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²`.
pub fn exp_twist(xi: &Twist) -> Iso3 {
    let w = Vector3::new(xi[0], xi[1], xi[2]);
    let v = Vector3::new(xi[3], xi[4], xi[5]);
    // Fast exact paths: a pure translation, and a screw along the z axis (Rz(w) Tz(t)).
    if w.x == 0.0 && w.y == 0.0 {
        if w.z == 0.0 {
            return Iso3::translation(v.x, v.y, v.z);
        }
        if v.x == 0.0 && v.y == 0.0 {
            let (s, c) = (0.5 * w.z).sin_cos();
            let r = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(c, 0.0, 0.0, s));
            return Iso3::from_parts(Translation3::new(0.0, 0.0, v.z), r);
        }
    }
    let theta2 = w.norm_squared();
    let (c1, c2) = if theta2 < 1e-8 {
        // Taylor series: (1 − cos θ)/θ² = 1/2 − θ²/24 + θ⁴/720, (θ − sin θ)/θ³ = 1/6 − θ²/120.
        (0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0, 1.0 / 6.0 - theta2 / 120.0)
    } else {
        let theta = theta2.sqrt();
        ((1.0 - theta.cos()) / theta2, (theta - theta.sin()) / (theta2 * theta))
    };
    let wxv = w.cross(&v);
    let t = v + wxv * c1 + w.cross(&wxv) * c2;
    Iso3::from_parts(Translation3::from(t), exp_rotation(&w))
}

/// The rotation vector `log(R)` (axis times angle, angle in `[0, π]`), accurate for tiny angles.
pub fn log_rotation(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (w, v) = if q.w < 0.0 { (-q.w, -q.imag()) } else { (q.w, q.imag()) };
    let s = v.norm();
    if s < 1e-300 {
        return Vector3::zeros();
    }
    let angle = 2.0 * s.atan2(w);
    v * (angle / s)
}

/// The rotation vector `log(R)` of a rotation matrix.
pub fn log_rotation_matrix(r: &Matrix3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    log_rotation(&q)
}

/// Elementary rotation about x by `a` radians.
pub fn rot_x(a: f64) -> Iso3 {
    Iso3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a))
}

/// Elementary rotation about z by `a` radians.
pub fn rot_z(a: f64) -> Iso3 {
    Iso3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a))
}

/// Elementary translation along x.
pub fn trans_x(a: f64) -> Iso3 {
    Iso3::translation(a, 0.0, 0.0)
}

/// Elementary translation along z.
pub fn trans_z(d: f64) -> Iso3 {
    Iso3::translation(0.0, 0.0, d)
}

/// The rotation of roll-pitch-yaw angles as URDF applies them: `Rz(yaw) · Ry(pitch) · Rx(roll)`.
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

/// The roll, pitch, yaw of `r` (the inverse of [`rpy`]), as an array.
pub fn rpy_angles(r: &UnitQuaternion<f64>) -> [f64; 3] {
    let (roll, pitch, yaw) = r.euler_angles();
    [roll, pitch, yaw]
}

/// The pose difference `[log(R′Rᵀ); p′ − p]` of `actual` against `nominal`, both in the base
/// frame: the exact pose error of the end effector (rotation vector first).
pub fn pose_difference(actual: &Iso3, nominal: &Iso3) -> Twist {
    let dr = log_rotation(&(actual.rotation * nominal.rotation.inverse()));
    let dt = actual.translation.vector - nominal.translation.vector;
    Twist::new(dr.x, dr.y, dr.z, dt.x, dt.y, dt.z)
}

// ---------------------------------------------------------------------------------------------
// Fast elementary functions and the Jacobians of exp and log.

/// Constants of fdlibm (Sun Microsystems 1993), with their published digits.
#[allow(clippy::excessive_precision)]
mod fdlibm {
    /// `π/2` split for Cody–Waite range reduction (`e_rem_pio2.c`): `PIO2_1` and `PIO2_2` carry
    /// 33 bits each, so `n · PIO2_k` is exact for `|n| < 2^20`.
    pub const PIO2_1: f64 = 1.57079632673412561417e+00;
    pub const PIO2_2: f64 = 6.07710050630396597660e-11;
    pub const PIO2_2T: f64 = 2.02226624879595063154e-21;
    /// `__kernel_sin` (`k_sin.c`): `sin r ≈ r + S1 r³ + … + S6 r¹³` on `|r| ≤ π/4`.
    pub const S: [f64; 6] = [
        -1.66666666666666324348e-01,
        8.33333333332248946124e-03,
        -1.98412698298579493134e-04,
        2.75573137070700676789e-06,
        -2.50507602534068634195e-08,
        1.58969099521155010221e-10,
    ];
    /// `__kernel_cos` (`k_cos.c`): `cos r ≈ 1 − r²/2 + C1 r⁴ + … + C6 r¹⁴` on `|r| ≤ π/4`.
    pub const C: [f64; 6] = [
        4.16666666666666019037e-02,
        -1.38888888888741095749e-03,
        2.48015872894767294178e-05,
        -2.75573143513906633035e-07,
        2.08757232129817482790e-09,
        -1.13596475577881948265e-11,
    ];
}

/// Above this magnitude the reduction falls back to the system `sin_cos` (|n| ≤ 2^17 here).
const FAST_TRIG_LIMIT: f64 = 2.0e5;

/// The reduction and polynomial kernels of [`sin_cos`] for `|x| ≤ FAST_TRIG_LIMIT`, branch-free.
#[allow(clippy::inline_always)] // measured: without it the hot path is not inlined
#[inline(always)]
fn sin_cos_kernel(x: f64) -> (f64, f64) {
    use fdlibm::{C, PIO2_1, PIO2_2, PIO2_2T, S};
    // 1.5 · 2^52: adding it rounds to an integer held in the low mantissa bits.
    const TO_INT: f64 = 6755399441055744.0;
    let shifted = x * std::f64::consts::FRAC_2_PI + TO_INT;
    let n = shifted - TO_INT;
    let quadrant = shifted.to_bits();
    let r = x - n * PIO2_1 - n * PIO2_2 - n * PIO2_2T;
    let z = r * r;
    let w = z * z;
    let sr = S[1] + z * (S[2] + z * S[3]) + z * w * (S[4] + z * S[5]);
    let s = r + r * z * (S[0] + z * sr);
    let cr = z * (C[0] + z * C[1] + w * C[2]) + w * w * (C[3] + z * C[4] + w * C[5]);
    let c = 1.0 - 0.5 * z + z * cr;
    // Quadrant q = n mod 4: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s).
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let first = (sb & !swap) | (cb & swap);
    let second = (cb & !swap) | (sb & swap);
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (f64::from_bits(first ^ sin_sign), f64::from_bits(second ^ cos_sign))
}

/// `sin` and `cos` of an angle in one call, accurate to ≈ 2.5e-16 absolute for `|x| ≤ 2·10⁵`.
///
/// Method: Cody & Waite (1980) reduction `r = x − n·π/2` with the three-part `π/2` of fdlibm
/// (Sun Microsystems 1993, `e_rem_pio2.c`), then the fdlibm minimax kernels `__kernel_sin` and
/// `__kernel_cos` on `|r| ≤ π/4` (degree 13 and 14), and a branch-free selection of the quadrant.
/// Larger or non-finite arguments take the standard library's `sin_cos` (Payne–Hanek reduction;
/// NaN for NaN and ±∞), so the result is right for every finite `x`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= FAST_TRIG_LIMIT { sin_cos_kernel(x) } else { x.sin_cos() }
}

/// [`sin_cos`] of four angles, operation by operation over the lanes (so that each is one SIMD
/// instruction on four doubles where the target has them): the same reduction, kernels and
/// quadrant selection as [`sin_cos`], so the same bits, lane by lane. Lanes beyond the fast
/// reduction's limit (or NaN) take [`sin_cos`] one by one.
#[allow(clippy::inline_always)] // the hot path: inlined into the AVX2 copy
#[inline(always)]
pub fn sin_cos_x4(x: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
    use fdlibm::{C, PIO2_1, PIO2_2, PIO2_2T, S};
    const TO_INT: f64 = 6755399441055744.0;
    if !x.iter().all(|v| v.abs() <= FAST_TRIG_LIMIT) {
        let r: [(f64, f64); 4] = std::array::from_fn(|l| sin_cos(x[l]));
        return (std::array::from_fn(|l| r[l].0), std::array::from_fn(|l| r[l].1));
    }
    let shifted: [f64; 4] = std::array::from_fn(|l| x[l] * std::f64::consts::FRAC_2_PI + TO_INT);
    let n: [f64; 4] = std::array::from_fn(|l| shifted[l] - TO_INT);
    let r: [f64; 4] = std::array::from_fn(|l| x[l] - n[l] * PIO2_1 - n[l] * PIO2_2 - n[l] * PIO2_2T);
    let z: [f64; 4] = std::array::from_fn(|l| r[l] * r[l]);
    let w: [f64; 4] = std::array::from_fn(|l| z[l] * z[l]);
    let s: [f64; 4] = std::array::from_fn(|l| {
        let sr = S[1] + z[l] * (S[2] + z[l] * S[3]) + z[l] * w[l] * (S[4] + z[l] * S[5]);
        r[l] + r[l] * z[l] * (S[0] + z[l] * sr)
    });
    let c: [f64; 4] = std::array::from_fn(|l| {
        let cr = z[l] * (C[0] + z[l] * C[1] + w[l] * C[2]) + w[l] * w[l] * (C[3] + z[l] * C[4] + w[l] * C[5]);
        1.0 - 0.5 * z[l] + z[l] * cr
    });
    let q: [u64; 4] = std::array::from_fn(|l| shifted[l].to_bits());
    let mut sin = [0.0; 4];
    let mut cos = [0.0; 4];
    for l in 0..4 {
        let swap = 0u64.wrapping_sub(q[l] & 1);
        let (sb, cb) = (s[l].to_bits(), c[l].to_bits());
        let first = (sb & !swap) | (cb & swap);
        let second = (cb & !swap) | (sb & swap);
        sin[l] = f64::from_bits(first ^ ((q[l] & 2) << 62));
        cos[l] = f64::from_bits(second ^ ((q[l].wrapping_add(1) & 2) << 62));
    }
    (sin, cos)
}

/// Below this magnitude [`sin_cos_lanes`] uses the short Taylor polynomials.
const SMALL_ANGLE: f64 = 0.125;

/// Which of the three branches of [`sin_cos_lanes`] the lanes `x` take: 0 (all within
/// [`SMALL_ANGLE`]), 1 (all within the fast reduction's limit) or 2 (the system `sin_cos`, also
/// for NaN). Two groups of lanes of the same branch take it together too.
#[inline]
pub(crate) fn sin_cos_branch(x: &[f64]) -> u8 {
    if x.iter().all(|v| v.abs() <= SMALL_ANGLE) {
        0
    } else if x.iter().all(|v| v.abs() <= FAST_TRIG_LIMIT) {
        1
    } else {
        2
    }
}

/// [`sin_cos`] of `N` angles at once, written lane by lane so that the compiler evaluates the
/// lanes in SIMD registers. When every `|x_i| ≤ 1/8` (joint errors, small deviations) it takes
/// the Taylor polynomials `sin x = Σ_{k≤4} (−1)^k x^{2k+1}/(2k+1)!`, `cos x = Σ_{k≤5} (−1)^k
/// x^{2k}/(2k)!` (truncation < 3e-18 there) instead; otherwise the method and results of
/// [`sin_cos`].
#[allow(clippy::inline_always)] // measured: without it the hot path is not inlined
#[inline(always)]
pub fn sin_cos_lanes<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    if x.iter().all(|v| v.abs() <= SMALL_ANGLE) {
        for i in 0..N {
            (sin[i], cos[i]) = sin_cos_small(x[i]);
        }
    } else if x.iter().all(|v| v.abs() <= FAST_TRIG_LIMIT) {
        for i in 0..N {
            (sin[i], cos[i]) = sin_cos_kernel(x[i]);
        }
    } else {
        for i in 0..N {
            (sin[i], cos[i]) = sin_cos(x[i]);
        }
    }
    (sin, cos)
}

/// The short Taylor polynomials of [`sin_cos_lanes`] for `|r| ≤ 1/8`.
#[allow(clippy::inline_always)] // the hot path: inlined into every lane loop
#[inline(always)]
fn sin_cos_small(r: f64) -> (f64, f64) {
    let z = r * r;
    let ps = -1.0 / 6.0 + z * (1.0 / 120.0 + z * (-1.0 / 5040.0 + z * (1.0 / 362880.0)));
    let pc = 1.0 / 24.0 + z * (-1.0 / 720.0 + z * (1.0 / 40320.0 + z * (-1.0 / 3628800.0)));
    (r + r * z * ps, 1.0 - 0.5 * z + z * z * pc)
}

/// [`sin_cos_lanes`] of the pairs `(x[2p], x[2p + 1])` of a block (`x.len()` even), into `sin` and
/// `cos`: the same bits, pair by pair. A block whose angles are all within the small-angle bound
/// (the joint errors of a Monte Carlo block, nearly always) takes the Taylor polynomials in one
/// loop over the block, which the compiler maps onto the widest SIMD registers of the target;
/// otherwise each pair picks its branch as [`sin_cos_lanes`] does.
#[allow(clippy::inline_always)] // the hot path: inlined into the AVX2 copy (crate::simd)
#[inline(always)]
pub fn sin_cos_pairs(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    let n = x.len();
    debug_assert!(n.is_multiple_of(2));
    let (sin, cos) = (&mut sin[..n], &mut cos[..n]);
    if x.iter().fold(true, |ok, v| ok & (v.abs() <= SMALL_ANGLE)) {
        for ((r, s), c) in x.iter().zip(sin.iter_mut()).zip(cos.iter_mut()) {
            (*s, *c) = sin_cos_small(*r);
        }
        return;
    }
    for ((p, s), c) in x.chunks_exact(2).zip(sin.chunks_exact_mut(2)).zip(cos.chunks_exact_mut(2)) {
        let (ss, cc) = sin_cos_lanes(&[p[0], p[1]]);
        s.copy_from_slice(&ss);
        c.copy_from_slice(&cc);
    }
}

/// The polynomial `Σ c_k t^k` (Horner).
#[inline]
fn poly<const N: usize>(t: f64, c: [f64; N]) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ck| acc * t + ck)
}

/// Factorials 0! … 21! as floats (exact up to 18!, correctly rounded beyond).
const FACT: [f64; 22] = {
    let mut f = [1.0; 22];
    let mut k = 1;
    while k < 22 {
        f[k] = f[k - 1] * k as f64;
        k += 1;
    }
    f
};

/// `(−1)^k · (k + 1)^p / (2k + offset)!` for k = 0 … 8: Taylor coefficients of the Jacobian terms.
const fn series(offset: usize, weighted: bool) -> [f64; 9] {
    let mut c = [0.0; 9];
    let mut k = 0;
    while k < 9 {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let w = if weighted { (k + 1) as f64 } else { 1.0 };
        c[k] = sign * w / FACT[2 * k + offset];
        k += 1;
    }
    c
}

/// `(θ − sin θ)/θ³ = Σ (−1)^k θ^{2k}/(2k+3)!`.
const SERIES_C2: [f64; 9] = series(3, false);
/// `(θ² + 2 cos θ − 2)/(2θ⁴) = Σ_{k≥0} (−1)^k θ^{2k}/(2k+4)!`.
const SERIES_C3: [f64; 9] = series(4, false);
/// `(2θ − 3 sin θ + θ cos θ)/(2θ⁵) = Σ_{k≥0} (−1)^k (k+1) θ^{2k}/(2k+5)!`.
const SERIES_C4: [f64; 9] = series(5, true);

/// `(θ − sin θ)/θ³` by its Taylor series `Σ (−1)^k θ^{2k}/(2k+3)!` for `θ² < 1` (nine terms,
/// truncation < 1e-19), else directly.
#[inline]
fn theta_minus_sin_over_cube(theta2: f64) -> f64 {
    if theta2 < 1.0 {
        poly(theta2, SERIES_C2)
    } else {
        let theta = theta2.sqrt();
        (theta - theta.sin()) / (theta2 * theta)
    }
}

/// `(1 − cos θ)/θ² = ½ (sin(θ/2)/(θ/2))²`, without cancellation for small `θ`.
#[inline]
fn one_minus_cos_over_square(theta2: f64) -> f64 {
    if theta2 < 1e-4 {
        let t = theta2;
        0.5 - t * (1.0 / 24.0 - t * (1.0 / 720.0 - t / 40320.0))
    } else {
        let half = 0.5 * theta2.sqrt();
        let s = half.sin() / half;
        0.5 * s * s
    }
}

/// The rotation matrix `exp([ω]×) = I + a [ω]× + b [ω]×²` (Rodrigues' formula, e.g. Murray, Li &
/// Sastry 1994, Eq. 2.14), with `a = sin θ/θ`, `b = (1 − cos θ)/θ²` free of cancellation.
#[inline]
pub fn exp_rotation_matrix(omega: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = omega.norm_squared();
    let b = one_minus_cos_over_square(theta2);
    let a = if theta2 < 1e-4 {
        let t = theta2;
        1.0 - t * (1.0 / 6.0 - t * (1.0 / 120.0 - t / 5040.0))
    } else {
        let theta = theta2.sqrt();
        theta.sin() / theta
    };
    let k = skew(omega);
    Matrix3::identity() + k * a + k * k * b
}

/// The SE(3) exponential of a twist `[ω; v]` as a rotation matrix and a translation:
/// `R = exp([ω]×)`, `t = J_l(ω) v` (Murray, Li & Sastry 1994, Prop. 2.9; `J_l` as in
/// [`so3_left_jacobian`]). The same motion as [`exp_twist`], without quaternions.
#[inline]
pub fn exp_twist_matrix(xi: &Twist) -> (Matrix3<f64>, Vector3<f64>) {
    let w = Vector3::new(xi[0], xi[1], xi[2]);
    let v = Vector3::new(xi[3], xi[4], xi[5]);
    let theta2 = w.norm_squared();
    let c1 = one_minus_cos_over_square(theta2);
    let c2 = theta_minus_sin_over_cube(theta2);
    let wxv = w.cross(&v);
    let t = v + wxv * c1 + w.cross(&wxv) * c2;
    (exp_rotation_matrix(&w), t)
}

/// [`exp_twist_matrix`] without matrix products, by `[ω]×² = ωωᵀ − θ² I`:
/// `R = (1 − bθ²) I + a [ω]× + b ωωᵀ` and `t = v + b (ω × v) + c (ω (ω·v) − θ² v)`, with
/// `a = sin θ/θ`, `b = (1 − cos θ)/θ²`, `c = (θ − sin θ)/θ³` (Murray, Li & Sastry 1994,
/// Eq. 2.14 and Prop. 2.9). The same motion to rounding.
#[inline]
pub fn exp_twist_matrix_direct(xi: &Twist) -> (Matrix3<f64>, Vector3<f64>) {
    let w = Vector3::new(xi[0], xi[1], xi[2]);
    let v = Vector3::new(xi[3], xi[4], xi[5]);
    let theta2 = w.norm_squared();
    let b = one_minus_cos_over_square(theta2);
    let (a, c) = if theta2 < 1e-4 {
        // Four terms of each series: the next are below θ⁸/9! < 3e-22.
        let t = theta2;
        (
            1.0 - t * (1.0 / 6.0 - t * (1.0 / 120.0 - t / 5040.0)),
            1.0 / 6.0 - t * (1.0 / 120.0 - t * (1.0 / 5040.0 - t / 362880.0)),
        )
    } else {
        let theta = theta2.sqrt();
        (theta.sin() / theta, theta_minus_sin_over_cube(theta2))
    };
    let d = 1.0 - b * theta2;
    let (aw, bw) = (w * a, w * b);
    let r = Matrix3::new(
        d + bw.x * w.x,
        bw.x * w.y - aw.z,
        bw.x * w.z + aw.y,
        bw.y * w.x + aw.z,
        d + bw.y * w.y,
        bw.y * w.z - aw.x,
        bw.z * w.x - aw.y,
        bw.z * w.y + aw.x,
        d + bw.z * w.z,
    );
    let t = v + w.cross(&v) * b + (w * w.dot(&v) - v * theta2) * c;
    (r, t)
}

/// `asin(s)/s` for `s² < 0.01`: the series `Σ (2k)! / (4^k (k!)² (2k+1)) s^{2k}` (Abramowitz &
/// Stegun 4.4.40), nine terms (truncation < 1e-18), by Estrin's scheme (short dependency chains).
#[inline]
pub(crate) fn asin_ratio_small(s2: f64) -> f64 {
    const A: [f64; 9] = [
        1.0,
        1.0 / 6.0,
        3.0 / 40.0,
        5.0 / 112.0,
        35.0 / 1152.0,
        63.0 / 2816.0,
        231.0 / 13312.0,
        143.0 / 10240.0,
        6435.0 / 557056.0,
    ];
    let t = s2;
    let t2 = t * t;
    let t4 = t2 * t2;
    (A[0] + A[1] * t) + t2 * (A[2] + A[3] * t) + t4 * ((A[4] + A[5] * t) + t2 * (A[6] + A[7] * t)) + t4 * t4 * A[8]
}

/// The rotation vector `log(R)` of a rotation matrix, computed directly from the matrix (no
/// quaternion): with `s u = vee((R − Rᵀ)/2)` and `cos θ = (tr R − 1)/2`, `log R = u θ` (e.g.
/// Murray, Li & Sastry 1994, Eqs. 2.17–2.18). For `θ ≤ asin 0.1` the ratio `θ/sin θ` is the
/// series of `asin(s)/s` (Abramowitz & Stegun 4.4.40) to 1e-17; near `π` (`cos θ < −0.5`) it
/// uses [`log_rotation_matrix`]. Agrees with [`log_rotation_matrix`] to rounding.
#[inline]
pub fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    let a = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]) * 0.5;
    let c = 0.5 * (r[(0, 0)] + r[(1, 1)] + r[(2, 2)] - 1.0);
    let s2 = a.norm_squared();
    if c > 0.0 && s2 < 0.01 {
        let ratio = asin_ratio_small(s2);
        return a * ratio;
    }
    if c > -0.5 {
        let s = s2.sqrt();
        return a * (s.atan2(c) / s);
    }
    log_rotation_matrix(r)
}

/// The left Jacobian of SO(3), `J_l(φ) = I + (1 − cos θ)/θ² [φ]× + (θ − sin θ)/θ³ [φ]×²`, with
/// `exp((φ + δ)^) ≈ exp((J_l(φ) δ)^) exp(φ^)` (Barfoot & Furgale 2014, Eq. 98; Barfoot 2017,
/// "State Estimation for Robotics", Eq. 7.77a). The right Jacobian is `J_r(φ) = J_l(−φ)`.
pub fn so3_left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = phi.norm_squared();
    let k = skew(phi);
    Matrix3::identity() + k * one_minus_cos_over_square(theta2) + k * k * theta_minus_sin_over_cube(theta2)
}

/// The inverse left Jacobian of SO(3): the derivative of `log`, `d log(exp(ε^) R)/dε = J_l⁻¹(φ)`
/// at `φ = log R`, `J_l⁻¹(φ) = I − ½[φ]× + (1/θ² − (1 + cos θ)/(2θ sin θ)) [φ]×²` (Barfoot &
/// Furgale 2014, Eq. 99; Barfoot 2017, Eq. 7.77b), with `(1 + cos θ)/sin θ = cot(θ/2)` and its Laurent series
/// (`1/12 + θ²/720 + θ⁴/30240 + …`) for small θ.
/// Singular at θ = 2π (not reached: `log` returns θ ≤ π; at θ = π it is finite).
pub fn so3_left_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = phi.norm_squared();
    let c = if theta2 < 1e-2 {
        poly(theta2, [1.0 / 12.0, 1.0 / 720.0, 1.0 / 30240.0, 1.0 / 1209600.0, 1.0 / 47900160.0])
    } else {
        // (1 + cos θ)/sin θ = cot(θ/2), finite at θ = π.
        let theta = theta2.sqrt();
        let (s, co) = (0.5 * theta).sin_cos();
        1.0 / theta2 - co / (2.0 * theta * s)
    };
    let k = skew(phi);
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// The left Jacobian of SE(3) for a twist `ξ = [ω; v]` (rotation first):
/// `𝒥_l(ξ) = [[J_l(ω), 0], [Q(v, ω), J_l(ω)]]`, with `exp((ξ + δ)^) ≈ exp((𝒥_l δ)^) exp(ξ^)`.
///
/// `Q` is Barfoot & Furgale 2014, Eq. 102 (Barfoot 2017, Eq. 7.86), with `ρ = v`, `φ = ω`:
/// `Q = ½ρ^ + c₂ (φ^ρ^ + ρ^φ^ + φ^ρ^φ^) + c₃ (φ^φ^ρ^ + ρ^φ^φ^ − 3φ^ρ^φ^) + c₄ (φ^ρ^φ^φ^ + φ^φ^ρ^φ^)`,
/// `c₂ = (θ − sin θ)/θ³`, `c₃ = (θ² + 2 cos θ − 2)/(2θ⁴)`, `c₄ = (2θ − 3 sin θ + θ cos θ)/(2θ⁵)`,
/// each by its Taylor series for `θ < 1` (the closed forms cancel catastrophically there). The
/// blocks are swapped relative to Barfoot, whose twists are ordered `[ρ; φ]`.
pub fn se3_left_jacobian(xi: &Twist) -> Matrix6<f64> {
    let w = Vector3::new(xi[0], xi[1], xi[2]);
    let v = Vector3::new(xi[3], xi[4], xi[5]);
    let theta2 = w.norm_squared();
    let c2 = theta_minus_sin_over_cube(theta2);
    let (c3, c4) = if theta2 < 1.0 {
        // Nine terms each: truncation < 1e-19 relative.
        (poly(theta2, SERIES_C3), poly(theta2, SERIES_C4))
    } else {
        let theta = theta2.sqrt();
        let (s, c) = theta.sin_cos();
        (
            (theta2 + 2.0 * c - 2.0) / (2.0 * theta2 * theta2),
            (2.0 * theta - 3.0 * s + theta * c) / (2.0 * theta2 * theta2 * theta),
        )
    };
    let p = skew(&w);
    let r = skew(&v);
    let pr = p * r;
    let rp = r * p;
    let prp = pr * p;
    let pp = p * p;
    let q = r * 0.5 + (pr + rp + prp) * c2 + (p * pr + rp * p - prp * 3.0) * c3 + (prp * p + p * prp) * c4;
    let jl = Matrix3::identity() + p * one_minus_cos_over_square(theta2) + pp * c2;
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&jl);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&q);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&jl);
    m
}

/// The right Jacobian of SE(3), `𝒥_r(ξ) = 𝒥_l(−ξ)`, with `exp((ξ + δ)^) ≈ exp(ξ^) exp((𝒥_r δ)^)`
/// (Barfoot & Furgale 2014, §III; Barfoot 2017, Eq. 7.87): the body-frame velocity of `exp(ξ^)`
/// when `ξ` moves by `δ`.
pub fn se3_right_jacobian(xi: &Twist) -> Matrix6<f64> {
    se3_left_jacobian(&(-xi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn exp_of_pure_rotation_and_translation() {
        let t = exp_twist(&Twist::new(0.0, 0.0, 0.3, 0.0, 0.0, 0.0));
        assert_relative_eq!(t.to_homogeneous(), rot_z(0.3).to_homogeneous(), epsilon = 1e-15);
        let t = exp_twist(&Twist::new(0.0, 0.0, 0.0, 1.0, 2.0, 3.0));
        assert_relative_eq!(t.translation.vector, Vector3::new(1.0, 2.0, 3.0), epsilon = 1e-15);
    }

    #[test]
    fn fast_paths_equal_the_general_exponential() {
        // exp(ξ) = T⁻¹ exp(adj(T) ξ) T, where adj(T) ξ is a general twist (no fast path).
        let t = Iso3::from_parts(Translation3::new(0.3, -0.2, 0.5), rpy(0.2, -0.4, 1.0));
        for xi in [Twist::new(0.0, 0.0, 0.3, 0.0, 0.0, 0.2), Twist::new(0.0, 0.0, 0.0, 0.1, -0.2, 0.3)] {
            let general = t.inverse() * exp_twist(&(adjoint(&t) * xi)) * t;
            assert_relative_eq!(exp_twist(&xi).to_homogeneous(), general.to_homogeneous(), epsilon = 1e-14);
        }
    }

    #[test]
    fn exp_of_screw_about_offset_axis() {
        // A rotation by θ about the z axis through (1, 0, 0): twist ω = e_z θ, v = −ω × p.
        let theta = 0.7;
        let p = Vector3::new(1.0, 0.0, 0.0);
        let w = Vector3::z() * theta;
        let v = -w.cross(&p);
        let t = exp_twist(&Twist::new(w.x, w.y, w.z, v.x, v.y, v.z));
        // The point p is fixed by the motion.
        let moved = t.transform_point(&p.into());
        assert_relative_eq!(moved.coords, p, epsilon = 1e-14);
        // The origin moves onto the circle of radius 1 about p.
        let o = t.transform_point(&nalgebra::Point3::origin());
        assert_relative_eq!(o.coords, Vector3::new(1.0 - theta.cos(), -theta.sin(), 0.0), epsilon = 1e-14);
    }

    #[test]
    fn log_inverts_exp_including_tiny_angles() {
        for w in [Vector3::new(1e-9, -2e-9, 3e-9), Vector3::new(0.3, -0.2, 1.1), Vector3::new(0.0, 3.0, 0.0)] {
            let back = log_rotation(&exp_rotation(&w));
            assert_relative_eq!(back, w, max_relative = 1e-12);
        }
    }

    #[test]
    fn adjoint_maps_twists_between_frames() {
        // adj(T) ξ^ = T ξ^ T⁻¹, checked through the exponential: T exp(ξ) T⁻¹ = exp(adj(T) ξ).
        let t = Iso3::from_parts(Translation3::new(0.3, -0.2, 0.5), rpy(0.2, -0.4, 1.0));
        let xi = Twist::new(0.1, 0.2, -0.3, 0.4, -0.5, 0.6);
        let lhs = t * exp_twist(&xi) * t.inverse();
        let rhs = exp_twist(&(adjoint(&t) * xi));
        assert_relative_eq!(lhs.to_homogeneous(), rhs.to_homogeneous(), epsilon = 1e-13);
        // and the inverse adjoint is the adjoint of the inverse
        let inv = adjoint(&t.inverse());
        assert_relative_eq!(inv * adjoint(&t), Matrix6::identity(), epsilon = 1e-14);
    }

    /// `ad_ξ = [[ω×, 0], [v×, ω×]]` for `ξ = [ω; v]`: `[ξ^, η^] = (ad_ξ η)^`.
    fn ad(xi: &Twist) -> Matrix6<f64> {
        let w = skew(&Vector3::new(xi[0], xi[1], xi[2]));
        let v = skew(&Vector3::new(xi[3], xi[4], xi[5]));
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&v);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        m
    }

    /// `Σ_{n<60} a^n/(n+1)!`: the Jacobian of exp as a power series (Barfoot 2017, Eq. 7.85).
    fn series_jacobian(a: &Matrix6<f64>) -> Matrix6<f64> {
        let mut term = Matrix6::identity();
        let mut sum = Matrix6::identity();
        for n in 1..60 {
            term = term * a / f64::from(n + 1);
            sum += term;
        }
        sum
    }

    fn test_twists() -> Vec<Twist> {
        let mut out = Vec::new();
        for scale in [0.0, 1e-9, 1e-4, 3e-3, 0.05, 0.3, 0.99, 1.01, 2.0, 3.1] {
            out.push(Twist::new(0.3, -0.8, 0.52, 0.7, 0.2, -1.3) * scale);
            out.push(Twist::new(-0.9, 0.1, 0.42, -0.2, 2.0, 0.5) * scale);
        }
        out
    }

    // Reference: the standard library's sin_cos (correctly rounded on this platform to < 1 ulp).
    // Tolerance 1e-15 absolute on a dense grid of |x| ≤ 4π, on quadrant boundaries, on large
    // arguments up to the fallback limit and beyond, and NaN for non-finite input.
    #[test]
    fn fast_sin_cos_matches_the_standard_library() {
        let mut worst: f64 = 0.0;
        let n = 400_000;
        let four_pi = 4.0 * std::f64::consts::PI;
        for i in 0..=n {
            let x = -four_pi + 2.0 * four_pi * f64::from(i) / f64::from(n);
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        assert!(worst <= 1e-15, "worst abs error {worst:e} on |x| ≤ 4π");
        for k in -40i32..=40 {
            for dx in [-1e-12, 0.0, 1e-12] {
                let x = f64::from(k) * std::f64::consts::FRAC_PI_4 + dx;
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                assert!((s - s0).abs() <= 1e-15 && (c - c0).abs() <= 1e-15, "x = {x}");
            }
        }
        for x in [123.456, -9876.5, 199_999.9, 2.0e5, 2.0e5 + 0.3, 1e7, -3e12, 1e300, f64::MAX] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!((s - s0).abs() <= 1e-15 && (c - c0).abs() <= 1e-15, "x = {x}: {s} {c} vs {s0} {c0}");
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan());
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    // Reference: the standard library's sin_cos; lanes with all angles small (Taylor path),
    // mixed, and one non-finite lane; 1e-15 absolute (NaN where the input is not finite).
    #[test]
    fn sin_cos_lanes_match_the_standard_library() {
        let mut worst: f64 = 0.0;
        for i in 0..20_000 {
            let t = f64::from(i) / 20_000.0;
            for x in [
                [0.125 * t, -0.125 * t, 0.1 * t - 0.05, 0.125 * t * t],
                [0.125 * t, 3.0 * t, -40.0 * t, 0.125 + 1e-3 * t],
                [1e-9 * t, 0.0, -1e-300, 2.5e5 * t],
            ] {
                let (s, c) = sin_cos_lanes(&x);
                for k in 0..4 {
                    let (s0, c0) = x[k].sin_cos();
                    worst = worst.max((s[k] - s0).abs()).max((c[k] - c0).abs());
                }
            }
        }
        assert!(worst <= 1e-15, "worst abs error {worst:e}");
        let (s, c) = sin_cos_lanes(&[0.1, f64::NAN, 2.0, f64::INFINITY]);
        assert!(s[1].is_nan() && c[3].is_nan() && (s[2] - 2f64.sin()).abs() <= 1e-15);
    }

    // Reference: the quaternion exponential `exp_twist` (1e-14 absolute on R and t).
    #[test]
    fn matrix_exponential_equals_the_quaternion_one() {
        for xi in test_twists() {
            let (r, t) = exp_twist_matrix(&xi);
            let q = exp_twist(&xi);
            assert_relative_eq!(r, q.rotation.to_rotation_matrix().into_inner(), epsilon = 1e-14);
            assert_relative_eq!(t, q.translation.vector, epsilon = 1e-14);
        }
    }

    // Reference: `sin_cos`, bit for bit, over the fast reduction's range and beyond it (NaN too).
    #[test]
    fn four_lane_sin_cos_is_sin_cos() {
        for k in 0..4000 {
            let x: [f64; 4] = std::array::from_fn(|l| ((k * 4 + l) as f64 * 0.7345 - 1400.0) * 0.37);
            let (s, c) = sin_cos_x4(&x);
            for l in 0..4 {
                let (s0, c0) = sin_cos(x[l]);
                assert!(s[l].to_bits() == s0.to_bits() && c[l].to_bits() == c0.to_bits(), "{}", x[l]);
            }
        }
        let (s, c) = sin_cos_x4(&[3e5, f64::NAN, -2.0, 0.0]);
        assert!(s[1].is_nan() && (s[0] - 3e5f64.sin()).abs() < 1e-15 && c[3] == 1.0 && s[2] == sin_cos(-2.0).0);
    }

    // Reference: `exp_twist_matrix` (Rodrigues with the matrix product [ω]×²); 1e-15 absolute on
    // R and t, from tiny angles (the clearance screws) through the series switch to large ones.
    #[test]
    fn direct_exponential_equals_rodrigues() {
        let mut twists = test_twists();
        twists.push(Twist::new(1.2e-4, -0.7e-4, 0.0, 3e-3, 2e-3, -1e-3));
        twists.push(Twist::new(0.0, 0.0, 0.0, 1.0, -2.0, 0.5));
        for xi in twists {
            let (r, t) = exp_twist_matrix(&xi);
            let (r2, t2) = exp_twist_matrix_direct(&xi);
            let scale = 1.0 + Vector3::new(xi[3], xi[4], xi[5]).norm();
            assert!((r - r2).amax() <= 1e-15 && (t - t2).amax() <= 1e-15 * scale, "{xi}");
        }
    }

    // Reference: `log_rotation_matrix` (quaternion route); 1e-14 relative (+1e-300) from tiny
    // angles through the series/atan2 switch to the near-π fallback, and exp ∘ log = id.
    #[test]
    fn direct_log_equals_the_quaternion_log() {
        for xi in test_twists() {
            let w = Vector3::new(xi[0], xi[1], xi[2]);
            let r = exp_rotation_matrix(&w);
            let a = log_so3(&r);
            let b = log_rotation_matrix(&r);
            assert!((a - b).norm() <= 1e-14 * b.norm() + 1e-300, "{w}: {a} vs {b}");
            if w.norm() < 3.0 {
                assert!((a - w).norm() <= 1e-14 * w.norm() + 1e-300, "{w}: {a}");
            }
        }
        // around the series switch sin θ = 0.1
        for theta in [0.0999, 0.1, 0.1001, 0.10016742, 0.1002] {
            let w = Vector3::new(0.6, -0.48, 0.64) * theta;
            assert!((log_so3(&exp_rotation_matrix(&w)) - w).norm() <= 1e-15, "θ = {theta}");
        }
    }

    // Reference: the power series Σ [φ]×^n/(n+1)! of J_l (Barfoot 2017, Eq. 7.76); 1e-14, and
    // J_l⁻¹ · J_l = I to 1e-13 for angles up to 3.1 rad.
    #[test]
    fn so3_jacobians_match_their_series() {
        for xi in test_twists() {
            let w = Vector3::new(xi[0], xi[1], xi[2]);
            let mut a = Matrix6::zeros();
            a.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&w));
            let series = series_jacobian(&a).fixed_view::<3, 3>(0, 0).into_owned();
            let jl = so3_left_jacobian(&w);
            assert_relative_eq!(jl, series, epsilon = 1e-14);
            let prod = so3_left_jacobian_inverse(&w) * jl;
            assert_relative_eq!(prod, Matrix3::identity(), epsilon = 1e-13);
        }
    }

    // Reference: the power series Σ (±ad_ξ)^n/(n+1)! of the SE(3) Jacobians (Barfoot 2017,
    // Eq. 7.85), summed to 60 terms; 1e-13 absolute for |ω| from 0 to 3.1 (both sides of the
    // series/closed-form switch at |ω| = 1), with |v| up to 7.
    #[test]
    fn se3_jacobians_match_their_series() {
        for xi in test_twists() {
            let left = series_jacobian(&ad(&xi));
            let right = series_jacobian(&(-ad(&xi)));
            assert_relative_eq!(se3_left_jacobian(&xi), left, epsilon = 1e-13);
            assert_relative_eq!(se3_right_jacobian(&xi), right, epsilon = 1e-13);
        }
    }

    // Reference: central differences of the exponential: exp(ξ)⁻¹ · d exp(ξ + hδ)/dh = (𝒥_r δ)^
    // as 4×4 matrices, h = 1e-6, tolerance 1e-8.
    #[test]
    fn right_jacobian_is_the_body_velocity_of_exp() {
        let delta = Twist::new(0.2, -0.1, 0.4, 0.3, 0.5, -0.6);
        for xi in test_twists() {
            let h = 1e-6;
            let plus = exp_twist(&(xi + delta * h)).to_homogeneous();
            let minus = exp_twist(&(xi - delta * h)).to_homogeneous();
            let body = exp_twist(&xi).inverse().to_homogeneous() * (plus - minus) / (2.0 * h);
            let eta = se3_right_jacobian(&xi) * delta;
            let mut hat = nalgebra::Matrix4::zeros();
            hat.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&Vector3::new(eta[0], eta[1], eta[2])));
            hat.fixed_view_mut::<3, 1>(0, 3).copy_from(&Vector3::new(eta[3], eta[4], eta[5]));
            assert_relative_eq!(body, hat, epsilon = 1e-8);
        }
    }
}
