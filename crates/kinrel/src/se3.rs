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

/// The pose difference `[log(R′Rᵀ); p′ − p]` of `actual` against `nominal`, both in the base
/// frame: the exact pose error of the end effector (rotation vector first).
pub fn pose_difference(actual: &Iso3, nominal: &Iso3) -> Twist {
    let dr = log_rotation(&(actual.rotation * nominal.rotation.inverse()));
    let dt = actual.translation.vector - nominal.translation.vector;
    Twist::new(dr.x, dr.y, dr.z, dt.x, dt.y, dt.z)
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
}
