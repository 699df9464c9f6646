//! Second-order forward-mode derivatives: a value with its exact gradient and Hessian in `n`
//! variables (a truncated Taylor polynomial, Griewank & Walther 2008, "Evaluating Derivatives",
//! §13.2; the "hyper-dual" numbers of Fike & Alonso 2011 carried for every pair of variables at
//! once). Every operation applies the chain rule to second order, so a function composed of them
//! has derivatives exact to rounding — no step size, no truncation error. The exact model's
//! second derivatives (the curvatures SORM and SOFM need) are computed this way.
//!
//! A jet with no derivative parts is a constant; products with constants cost only a scaling.
//! The Hessian is stored as its upper triangle, row by row.

use std::f64::consts::FRAC_PI_2;

/// A value `v` with its gradient `g` (length `n`) and Hessian `h` (upper triangle, row by row,
/// `n(n+1)/2` entries); both empty for a constant.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Jet {
    /// The value.
    pub v: f64,
    /// `∂v/∂x_i`, empty for a constant.
    pub g: Vec<f64>,
    /// `∂²v/∂x_i∂x_j` for `i ≤ j`, row by row, empty for a constant.
    pub h: Vec<f64>,
}

/// `n(n+1)/2`: entries of the packed upper triangle.
fn packed(n: usize) -> usize {
    n * (n + 1) / 2
}

impl Jet {
    /// A constant.
    pub fn konst(v: f64) -> Self {
        Self { v, g: Vec::new(), h: Vec::new() }
    }

    /// Variable `i` of `n` at value `v`.
    pub fn var(v: f64, i: usize, n: usize) -> Self {
        let mut g = vec![0.0; n];
        g[i] = 1.0;
        Self { v, g, h: vec![0.0; packed(n)] }
    }

    /// Whether the jet has no derivative parts.
    pub fn is_const(&self) -> bool {
        self.g.is_empty()
    }

    /// The Hessian entry `(i, j)` of a jet in `n` variables (0 for a constant).
    #[cfg(test)]
    pub fn hess(&self, i: usize, j: usize, n: usize) -> f64 {
        if self.is_const() {
            return 0.0;
        }
        let (a, b) = if i <= j { (i, j) } else { (j, i) };
        self.h[a * n - a * (a + 1) / 2 + b]
    }

    /// `c · self`.
    pub fn scale(&self, c: f64) -> Self {
        Self { v: self.v * c, g: self.g.iter().map(|g| g * c).collect(), h: self.h.iter().map(|h| h * c).collect() }
    }

    /// `self + c`.
    pub fn add_const(&self, c: f64) -> Self {
        Self { v: self.v + c, ..self.clone() }
    }

    /// `self += c · o`.
    pub fn add_scaled(&mut self, o: &Self, c: f64) {
        self.v += c * o.v;
        if o.is_const() {
            return;
        }
        if self.is_const() {
            self.g = vec![0.0; o.g.len()];
            self.h = vec![0.0; o.h.len()];
        }
        for (a, b) in self.g.iter_mut().zip(&o.g) {
            *a += c * b;
        }
        for (a, b) in self.h.iter_mut().zip(&o.h) {
            *a += c * b;
        }
    }

    /// `self + o`.
    pub fn add(&self, o: &Self) -> Self {
        let mut r = self.clone();
        r.add_scaled(o, 1.0);
        r
    }

    /// `self − o`.
    pub fn sub(&self, o: &Self) -> Self {
        let mut r = self.clone();
        r.add_scaled(o, -1.0);
        r
    }

    /// `self · o`: `∇²(ab) = a∇²b + b∇²a + ∇a∇bᵀ + ∇b∇aᵀ`.
    pub fn mul(&self, o: &Self) -> Self {
        match (self.is_const(), o.is_const()) {
            (true, _) => o.scale(self.v),
            (_, true) => self.scale(o.v),
            _ => {
                let n = self.g.len();
                let (a, b) = (self.v, o.v);
                let g = self.g.iter().zip(&o.g).map(|(ga, gb)| a * gb + b * ga).collect();
                let mut h = Vec::with_capacity(self.h.len());
                let mut k = 0;
                for i in 0..n {
                    let (ai, bi) = (self.g[i], o.g[i]);
                    for j in i..n {
                        h.push(a * o.h[k] + b * self.h[k] + ai * o.g[j] + bi * self.g[j]);
                        k += 1;
                    }
                }
                Self { v: a * b, g, h }
            }
        }
    }

    /// `f(self)` given `f`, `f′` and `f″` at the value: `∇f = f′∇u`, `∇²f = f′∇²u + f″∇u∇uᵀ`.
    pub fn chain(&self, f: f64, d1: f64, d2: f64) -> Self {
        if self.is_const() {
            return Self::konst(f);
        }
        let n = self.g.len();
        let g = self.g.iter().map(|g| d1 * g).collect();
        let mut h = Vec::with_capacity(self.h.len());
        let mut k = 0;
        for i in 0..n {
            let gi = d2 * self.g[i];
            for j in i..n {
                h.push(d1 * self.h[k] + gi * self.g[j]);
                k += 1;
            }
        }
        Self { v: f, g, h }
    }

    /// `sin` and `cos`.
    pub fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c, -s), self.chain(c, -s, -c))
    }

    /// `√self` (the value must be positive).
    pub fn sqrt(&self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r, -0.25 / (r * self.v))
    }

    /// `1 / self`.
    pub fn recip(&self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }

    /// `self / o`.
    pub fn div(&self, o: &Self) -> Self {
        self.mul(&o.recip())
    }

    /// `atan(self)`.
    pub fn atan(&self) -> Self {
        let z = self.v;
        let d = 1.0 / (1.0 + z * z);
        self.chain(z.atan(), d, -2.0 * z * d * d)
    }

    /// `atan2(self, x)` for `x > 0` or `self > 0` (an angle in (−π/2, π)).
    pub fn atan2(&self, x: &Self) -> Self {
        if x.v > 0.0 { self.div(x).atan() } else { x.div(self).atan().scale(-1.0).add_const(FRAC_PI_2) }
    }

    /// The polynomial `Σ c_k self^k` (Horner).
    pub fn poly(&self, c: &[f64]) -> Self {
        let mut r = Self::konst(c[c.len() - 1]);
        for &ck in c.iter().rev().skip(1) {
            r = r.mul(self).add_const(ck);
        }
        r
    }
}

/// A 3-vector of jets.
pub(crate) type JetVec3 = [Jet; 3];

/// A 3 × 3 matrix of jets, `m[row][column]`.
pub(crate) type JetMat3 = [[Jet; 3]; 3];

/// The dot product.
pub(crate) fn dot(a: &JetVec3, b: &JetVec3) -> Jet {
    a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]))
}

/// The cross product.
pub(crate) fn cross(a: &JetVec3, b: &JetVec3) -> JetVec3 {
    [
        a[1].mul(&b[2]).sub(&a[2].mul(&b[1])),
        a[2].mul(&b[0]).sub(&a[0].mul(&b[2])),
        a[0].mul(&b[1]).sub(&a[1].mul(&b[0])),
    ]
}

/// `m · v`.
pub(crate) fn mat_vec(m: &JetMat3, v: &JetVec3) -> JetVec3 {
    std::array::from_fn(|r| dot(&m[r], v))
}

/// `m · v` for a constant `v`.
pub(crate) fn mat_vec_const(m: &JetMat3, v: &nalgebra::Vector3<f64>) -> JetVec3 {
    std::array::from_fn(|r| {
        let mut s = m[r][0].scale(v[0]);
        s.add_scaled(&m[r][1], v[1]);
        s.add_scaled(&m[r][2], v[2]);
        s
    })
}

/// `a · b`.
pub(crate) fn mat_mul(a: &JetMat3, b: &JetMat3) -> JetMat3 {
    std::array::from_fn(|r| {
        std::array::from_fn(|c| a[r][0].mul(&b[0][c]).add(&a[r][1].mul(&b[1][c])).add(&a[r][2].mul(&b[2][c])))
    })
}

/// `a · b` for a constant `b`.
pub(crate) fn mat_mul_const(a: &JetMat3, b: &nalgebra::Matrix3<f64>) -> JetMat3 {
    std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            let mut s = a[r][0].scale(b[(0, c)]);
            s.add_scaled(&a[r][1], b[(1, c)]);
            s.add_scaled(&a[r][2], b[(2, c)]);
            s
        })
    })
}

/// A constant matrix.
pub(crate) fn mat_const(m: &nalgebra::Matrix3<f64>) -> JetMat3 {
    std::array::from_fn(|r| std::array::from_fn(|c| Jet::konst(m[(r, c)])))
}

/// A constant vector.
pub(crate) fn vec_const(v: &nalgebra::Vector3<f64>) -> JetVec3 {
    std::array::from_fn(|r| Jet::konst(v[r]))
}

/// `exp` of the twist `[ω; v]` as a rotation matrix and translation (Murray, Li & Sastry 1994,
/// Eq. 2.14 and Prop. 2.9): `R = I + a[ω]× + b[ω]×²`, `t = v + b ω×v + c ω×(ω×v)` with
/// `a = sin θ/θ`, `b = (1 − cos θ)/θ²`, `c = (θ − sin θ)/θ³` as functions of `θ² = ω·ω` (their
/// series below `θ² = 10⁻²`, where the next terms are below 3e-17 relative), so that no
/// derivative meets `√` at zero.
pub(crate) fn exp_twist(w: &JetVec3, v: &JetVec3) -> (JetMat3, JetVec3) {
    let t2 = dot(w, w);
    let (a, b, c) = if t2.v < 1e-2 {
        (
            t2.poly(&[1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0, -1.0 / 39_916_800.0]),
            t2.poly(&[0.5, -1.0 / 24.0, 1.0 / 720.0, -1.0 / 40320.0, 1.0 / 3_628_800.0, -1.0 / 479_001_600.0]),
            t2.poly(&[
                1.0 / 6.0,
                -1.0 / 120.0,
                1.0 / 5040.0,
                -1.0 / 362_880.0,
                1.0 / 39_916_800.0,
                -1.0 / 6_227_020_800.0,
            ]),
        )
    } else {
        let th = t2.sqrt();
        let (s, co) = th.sin_cos();
        let inv2 = t2.recip();
        (s.div(&th), co.scale(-1.0).add_const(1.0).mul(&inv2), th.sub(&s).mul(&inv2).div(&th))
    };
    // [ω]×² = ωωᵀ − θ² I.
    let diagonal = b.mul(&t2).scale(-1.0).add_const(1.0);
    let mut r: JetMat3 = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let e = b.mul(&w[i].mul(&w[j]));
            if i == j { e.add(&diagonal) } else { e }
        })
    });
    let aw: JetVec3 = std::array::from_fn(|k| a.mul(&w[k]));
    r[0][1] = r[0][1].sub(&aw[2]);
    r[1][0] = r[1][0].add(&aw[2]);
    r[0][2] = r[0][2].add(&aw[1]);
    r[2][0] = r[2][0].sub(&aw[1]);
    r[1][2] = r[1][2].sub(&aw[0]);
    r[2][1] = r[2][1].add(&aw[0]);
    let wv = cross(w, v);
    let wwv = cross(w, &wv);
    let t = std::array::from_fn(|k| v[k].add(&b.mul(&wv[k])).add(&c.mul(&wwv[k])));
    (r, t)
}

/// `log` of a rotation matrix as a rotation vector (as [`crate::se3::log_so3`]):
/// `φ = θ/sin θ · a` with `a = vee(R − Rᵀ)/2 = sin θ · axis`, `cos θ = (tr R − 1)/2`; `θ/sin θ` by
/// its series in `sin²θ` for small angles (`asin(s)/s`, next term below 2e-17 at `s² < 10⁻³`),
/// else `atan2(s, cos θ)/s`. `None` for rotations of more than 120° (`cos θ ≤ −½`), where the
/// vee form loses precision.
pub(crate) fn log_so3(r: &JetMat3) -> Option<JetVec3> {
    let a: JetVec3 =
        [r[2][1].sub(&r[1][2]).scale(0.5), r[0][2].sub(&r[2][0]).scale(0.5), r[1][0].sub(&r[0][1]).scale(0.5)];
    let c = r[0][0].add(&r[1][1]).add(&r[2][2]).add_const(-1.0).scale(0.5);
    let s2 = dot(&a, &a);
    let ratio = if c.v > 0.0 && s2.v < 1e-3 {
        s2.poly(&[1.0, 1.0 / 6.0, 3.0 / 40.0, 5.0 / 112.0, 35.0 / 1152.0, 63.0 / 2816.0, 231.0 / 13312.0])
    } else if c.v > -0.5 && s2.v > 0.0 {
        let s = s2.sqrt();
        s.atan2(&c).div(&s)
    } else {
        return None;
    };
    Some(std::array::from_fn(|k| ratio.mul(&a[k])))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the closed-form derivatives of `f(x, y) = sin(x y) / (1 + x²) + √y`.
    #[test]
    fn products_and_functions_give_exact_second_derivatives() {
        let (x0, y0) = (0.7, 1.3);
        let (x, y) = (Jet::var(x0, 0, 2), Jet::var(y0, 1, 2));
        let (s, _) = x.mul(&y).sin_cos();
        let f = s.div(&x.mul(&x).add_const(1.0)).add(&y.sqrt());
        // Symbolic: u = xy, d = 1 + x².
        let (u, d) = (x0 * y0, 1.0 + x0 * x0);
        let fx = y0 * u.cos() / d - 2.0 * x0 * u.sin() / (d * d);
        let fy = x0 * u.cos() / d + 0.5 / y0.sqrt();
        let fxx = -y0 * y0 * u.sin() / d - 4.0 * x0 * y0 * u.cos() / (d * d)
            + u.sin() * (8.0 * x0 * x0 / (d * d * d) - 2.0 / (d * d));
        let fxy = (u.cos() - u * u.sin()) / d - 2.0 * x0 * x0 * u.cos() / (d * d);
        let fyy = -x0 * x0 * u.sin() / d - 0.25 / (y0 * y0.sqrt());
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * (1.0 + b.abs());
        assert!(close(f.v, u.sin() / d + y0.sqrt()));
        assert!(close(f.g[0], fx) && close(f.g[1], fy), "{:?}", f.g);
        assert!(close(f.hess(0, 0, 2), fxx) && close(f.hess(0, 1, 2), fxy) && close(f.hess(1, 1, 2), fyy), "{:?}", f.h);
    }

    /// Reference: `crate::se3::exp_twist_matrix` and `log_so3` for the values, both sides of
    /// the series switch; `log(exp(ω))` is `ω` with the identity as gradient and zero Hessian.
    #[test]
    fn exp_and_log_match_the_plain_functions_and_invert_each_other() {
        for scale in [1e-3, 0.05, 0.3, 1.5] {
            let w0 = nalgebra::Vector3::new(0.3, -0.5, 0.8) * scale;
            let v0 = nalgebra::Vector3::new(1.0, 2.0, -0.5);
            let w: JetVec3 = std::array::from_fn(|k| Jet::var(w0[k], k, 3));
            let (r, t) = exp_twist(&w, &vec_const(&v0));
            let (r0, t0) = crate::se3::exp_twist_matrix(&crate::se3::Twist::new(w0.x, w0.y, w0.z, v0.x, v0.y, v0.z));
            for i in 0..3 {
                assert!((t[i].v - t0[i]).abs() < 1e-14);
                for j in 0..3 {
                    assert!((r[i][j].v - r0[(i, j)]).abs() < 1e-15);
                }
            }
            let back = log_so3(&r).unwrap();
            for k in 0..3 {
                assert!((back[k].v - w0[k]).abs() < 1e-14, "{scale}");
                for i in 0..3 {
                    assert!((back[k].g[i] - f64::from(u8::from(i == k))).abs() < 1e-12, "{scale}");
                    for j in 0..3 {
                        assert!(back[k].hess(i, j, 3).abs() < 1e-11, "{scale}: {}", back[k].hess(i, j, 3));
                    }
                }
            }
        }
    }
}
