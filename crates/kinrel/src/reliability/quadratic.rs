//! Exact moments of a quadratic form in independent variables: the SOFM surrogate (SOFM paper
//! §3.2.1, Eqs. 11 and 14–17).
//!
//! The second-order Taylor surrogate of a limit state at the mean is
//! `Z = c + gᵀy + ½ yᵀHy`, where the `y_i` are independent, zero-mean, with central moments
//! `m_i[k] = E[y_i^k]`, `k = 0..=8`. [`quadratic_moments`] gives the mean and the second, third and
//! fourth central moments of `Z` exactly (every term kept); [`paper_moments`] evaluates the paper's
//! Eqs. 14–17 as printed, which keep only the lowest-order terms of Eqs. 16–17.
//!
//! # Method
//! Write `Z − E[Z] = A + B` with `A = Σ_i a_i(y_i)`, `a_i(y) = g_i y + ½H_ii (y² − m_i[2])` (one
//! zero-mean term per variable) and `B = Σ_{i<j} H_ij y_i y_j`. Expand `E[(A + B)^r]`, `r ≤ 4`, by
//! the binomial theorem and take each `E[A^p B^s]` by independence: a product of cross terms is a
//! multigraph on the variables, and its expectation vanishes unless no variable is left with a
//! single first-order factor (`m_i[1] = 0`, `E[a_i] = 0`). The surviving index patterns are, for
//! `s` cross terms: none; a doubled edge; a tripled edge or a triangle; a quadrupled edge, two
//! doubled edges (sharing a vertex or not), a triangle with one doubled edge, or a 4-cycle — each
//! with its number of orderings. The per-variable expectations `E[a_i^p y_i^q]` come from the input
//! moments up to order 8. The work is `O(n⁴)` with a small constant (the 4-cycles): about 0.2 ms for
//! a dense `n = 12` Hessian (release build).

// The sums below run over index patterns (i, j, k, l) of several arrays at once.
#![allow(clippy::needless_range_loop)]

use nalgebra::DMatrix;

use crate::error::{Result, invalid};

/// The first four moments of `Z`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadraticMoments {
    /// `E[Z]`.
    pub mean: f64,
    /// `E[(Z − E Z)²]`.
    pub variance: f64,
    /// `μ3 / σ³`.
    pub skewness: f64,
    /// `μ4 / σ⁴` (3 for a normal variable; not the excess kurtosis).
    pub kurtosis: f64,
    /// Central moments `μ0..μ4 = [1, 0, σ², μ3, μ4]`.
    pub central: [f64; 5],
}

impl QuadraticMoments {
    fn from_central(mean: f64, mu2: f64, mu3: f64, mu4: f64) -> Result<Self> {
        if !(mean.is_finite() && mu2.is_finite() && mu3.is_finite() && mu4.is_finite()) {
            return Err(invalid(
                "quadratic form",
                "the moments of the quadratic limit state overflowed to non-finite numbers (inputs or \
                 lengths too large for their units): check the inputs' sizes and units, or use mcs",
            ));
        }
        if mu2 <= 0.0 {
            return Err(invalid(
                "quadratic form",
                "Z has zero variance (zero gradient and Hessian, or deterministic inputs), so its skewness and \
                 kurtosis are undefined: check the limit state's derivatives and the input moments",
            ));
        }
        let sd = mu2.sqrt();
        Ok(Self {
            mean,
            variance: mu2,
            skewness: mu3 / (mu2 * sd),
            kurtosis: mu4 / (mu2 * mu2),
            central: [1.0, 0.0, mu2, mu3, mu4],
        })
    }
}

/// Checks the shapes and values, and returns the symmetric part of `h` as a dense row-major copy.
fn validate(c: f64, g: &[f64], h: &DMatrix<f64>, moments: &[[f64; 9]]) -> Result<Vec<f64>> {
    let n = g.len();
    if h.nrows() != n || h.ncols() != n {
        return Err(invalid(
            "quadratic form",
            format!("the Hessian is {}×{} but the gradient has {n} entries: give an n×n Hessian", h.nrows(), h.ncols()),
        ));
    }
    if moments.len() != n {
        return Err(invalid(
            "quadratic form",
            format!("{} moment rows for {n} variables: give one row m[0..=8] per variable", moments.len()),
        ));
    }
    if !c.is_finite() || g.iter().any(|v| !v.is_finite()) || h.iter().any(|v| !v.is_finite()) {
        return Err(invalid("quadratic form", "the constant, gradient or Hessian is not finite"));
    }
    for (i, m) in moments.iter().enumerate() {
        if m.iter().any(|v| !v.is_finite()) {
            return Err(invalid(format!("moments[{i}]"), "a moment is not finite"));
        }
        if (m[0] - 1.0).abs() > 1e-12 {
            return Err(invalid(format!("moments[{i}]"), "m[0] must be 1 (moments of a probability distribution)"));
        }
        if m[1].abs() > 1e-12 * (1.0 + m[2].abs().sqrt()) {
            return Err(invalid(format!("moments[{i}]"), "m[1] must be 0: give central moments (subtract the mean)"));
        }
        if m[2] < 0.0 || m[4] < m[2] * m[2] * (1.0 - 1e-12) || m[6] < 0.0 || m[8] < 0.0 {
            return Err(invalid(
                format!("moments[{i}]"),
                "the moments are not those of a distribution (need m2 ≥ 0, m4 ≥ m2², m6 ≥ 0, m8 ≥ 0)",
            ));
        }
    }
    let mut hs = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            hs[i * n + j] = 0.5 * (h[(i, j)] + h[(j, i)]);
        }
    }
    Ok(hs)
}

/// `E[p(y)]` for a polynomial with coefficients `p[k]` of `y^k`.
fn expect(p: &[f64], m: &[f64; 9]) -> f64 {
    p.iter().zip(m).map(|(a, b)| a * b).sum()
}

/// Per-variable expectations `E[a^p y^q]` of the univariate term `a(y) = g y + h (y² − m2)`.
#[derive(Debug, Clone, Copy, Default)]
struct Univariate {
    /// `E[a²]`, `E[a³]`, `E[a⁴]`.
    s2: f64,
    s3: f64,
    s4: f64,
    /// `E[a y]`, `E[a y²]`, `E[a y³]`.
    u: f64,
    v: f64,
    w: f64,
    /// `E[a² y]`, `E[a² y²]`.
    p: f64,
    q: f64,
    /// `m[2]`, `m[3]`, `m[4]`.
    m2: f64,
    m3: f64,
    m4: f64,
}

impl Univariate {
    fn new(g: f64, half_hii: f64, m: &[f64; 9]) -> Self {
        let a = [-half_hii * m[2], g, half_hii];
        // Powers of a as polynomials in y (degrees 2, 4, 6, 8).
        let mut a2 = [0.0; 5];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in a.iter().enumerate() {
                a2[i + j] += x * y;
            }
        }
        let mut a3 = [0.0; 7];
        for (i, x) in a2.iter().enumerate() {
            for (j, y) in a.iter().enumerate() {
                a3[i + j] += x * y;
            }
        }
        let mut a4 = [0.0; 9];
        for (i, x) in a2.iter().enumerate() {
            for (j, y) in a2.iter().enumerate() {
                a4[i + j] += x * y;
            }
        }
        let shift = |p: &[f64], k: usize| -> f64 { p.iter().enumerate().map(|(i, c)| c * m[i + k]).sum() };
        Self {
            s2: expect(&a2, m),
            s3: expect(&a3, m),
            s4: expect(&a4, m),
            u: shift(&a, 1),
            v: shift(&a, 2),
            w: shift(&a, 3),
            p: shift(&a2, 1),
            q: shift(&a2, 2),
            m2: m[2],
            m3: m[3],
            m4: m[4],
        }
    }
}

/// Exact mean, variance, skewness and kurtosis of `Z = c + gᵀy + ½ yᵀHy` for independent, zero-mean
/// `y_i` with central moments `moments[i][k] = E[y_i^k]`, `k = 0..=8` (SOFM paper §3.2.1, Eq. 11;
/// the full expansion of `E[(Z − μ_Z)^r]`, `r ≤ 4`, by independence — see the module docs).
///
/// Only the symmetric part of `h` enters (the quadratic form does not see the rest). Units: `Z` in
/// the limit state's unit, `y_i` in the inputs' units (consistent with `g` and `h`).
///
/// # Errors
/// Mismatched sizes, non-finite values, moments that are not central moments of a distribution,
/// or a zero variance (skewness and kurtosis undefined).
pub fn quadratic_moments(c: f64, g: &[f64], h: &DMatrix<f64>, moments: &[[f64; 9]]) -> Result<QuadraticMoments> {
    let hs = validate(c, g, h, moments)?;
    let n = g.len();
    let hh = |i: usize, j: usize| hs[i * n + j];
    let uv: Vec<Univariate> = (0..n).map(|i| Univariate::new(g[i], 0.5 * hh(i, i), &moments[i])).collect();

    let mean = c + (0..n).map(|i| 0.5 * hh(i, i) * uv[i].m2).sum::<f64>();

    // A-only moments: sums of independent zero-mean terms.
    let sum_s2: f64 = uv.iter().map(|t| t.s2).sum();
    let a2 = sum_s2;
    let a3: f64 = uv.iter().map(|t| t.s3).sum();
    let a4 =
        uv.iter().map(|t| t.s4).sum::<f64>() + 3.0 * (sum_s2 * sum_s2 - uv.iter().map(|t| t.s2 * t.s2).sum::<f64>());

    // Terms over single edges {i, j}, i < j.
    let mut b2 = 0.0; // E[B²]
    let mut a2b = 0.0; // E[A² B]
    let mut a3b = 0.0; // E[A³ B]
    let mut ab2 = 0.0; // E[A B²]
    let mut a2b2 = 0.0; // E[A² B²]
    let mut b3 = 0.0; // E[B³]
    let mut ab3 = 0.0; // E[A B³]
    let mut b4 = 0.0; // E[B⁴]
    for i in 0..n {
        let ti = &uv[i];
        for j in i + 1..n {
            let tj = &uv[j];
            let x = hh(i, j);
            if x == 0.0 {
                continue;
            }
            let x2 = x * x;
            b2 += x2 * ti.m2 * tj.m2;
            a2b += x * 2.0 * ti.u * tj.u;
            a3b += x * 3.0 * (ti.p * tj.u + ti.u * tj.p);
            ab2 += x2 * (ti.v * tj.m2 + ti.m2 * tj.v);
            // Doubled edge with both A factors on its ends, or both on another variable.
            a2b2 += x2 * (ti.q * tj.m2 + ti.m2 * tj.q + 2.0 * ti.v * tj.v + ti.m2 * tj.m2 * (sum_s2 - ti.s2 - tj.s2));
            // Tripled edge.
            b3 += x2 * x * ti.m3 * tj.m3;
            ab3 += x2 * x * (ti.w * tj.m3 + ti.m3 * tj.w);
            // Quadrupled edge.
            b4 += x2 * x2 * ti.m4 * tj.m4;
        }
    }

    // Two edges sharing the vertex j: A² B² with the A factors on the two free ends, and
    // B⁴ with both edges doubled.
    for j in 0..n {
        let tj = &uv[j];
        let mut r = 0.0;
        let mut r2 = 0.0;
        let mut e = 0.0;
        let mut e2 = 0.0;
        for i in 0..n {
            if i == j {
                continue;
            }
            let x = hh(i, j);
            r += x * uv[i].u;
            r2 += x * x * uv[i].u * uv[i].u;
            let d = x * x * uv[i].m2;
            e += d;
            e2 += d * d;
        }
        a2b2 += tj.m2 * 2.0 * (r * r - r2);
        // Σ over unordered pairs {i, k} of the doubled edges (ij)²(jk)²: 6 orderings.
        b4 += 6.0 * tj.m4 * 0.5 * (e * e - e2);
    }

    // Two doubled edges on disjoint pairs: Σ over unordered pairs of disjoint edges, 6 orderings.
    // Σ_{P,Q disjoint, unordered} e_P e_Q = ½[(Σ e)² − Σ e² − Σ_{P≠Q sharing a vertex, ordered} e_P e_Q].
    {
        let mut total = 0.0;
        let mut squares = 0.0;
        let mut vertex = vec![0.0; n];
        for i in 0..n {
            for j in i + 1..n {
                let x = hh(i, j);
                let e = x * x * uv[i].m2 * uv[j].m2;
                total += e;
                squares += e * e;
                vertex[i] += e;
                vertex[j] += e;
            }
        }
        // Ordered pairs of distinct edges sharing a vertex: Σ_v [(Σ_{P∋v} e_P)² − Σ_{P∋v} e_P²].
        let mut sharing = 0.0;
        for v in 0..n {
            let mut sq = 0.0;
            for i in 0..n {
                if i != v {
                    let x = hh(i, v);
                    let e = x * x * uv[i].m2 * uv[v].m2;
                    sq += e * e;
                }
            }
            sharing += vertex[v] * vertex[v] - sq;
        }
        b4 += 6.0 * 0.5 * (total * total - squares - sharing);
    }

    // Triangles i < j < k (B³: 6 orderings; A B³: 6 orderings with the A factor on a vertex) and
    // paths i–j–k of a doubled edge (ij)² and a single edge (jk) with the A factor on k (3 orderings),
    // triangles with one doubled edge (B⁴: 12 orderings).
    for i in 0..n {
        for j in 0..n {
            if j == i {
                continue;
            }
            let hij = hh(i, j);
            if hij == 0.0 {
                continue;
            }
            for k in 0..n {
                if k == i || k == j {
                    continue;
                }
                let hjk = hh(j, k);
                let hik = hh(i, k);
                let (ti, tj, tk) = (&uv[i], &uv[j], &uv[k]);
                // Doubled edge {i, j}, single edge {j, k}, A on k.
                ab3 += 3.0 * hij * hij * hjk * ti.m2 * tj.m3 * tk.u;
                if i < j {
                    // Doubled edge {i, j} of the triangle {i, j, k}.
                    b4 += 12.0 * hij * hij * hjk * hik * ti.m3 * tj.m3 * tk.m2;
                }
                if i < j && j < k {
                    let t = hij * hjk * hik;
                    b3 += 6.0 * t * ti.m2 * tj.m2 * tk.m2;
                    ab3 += 6.0 * t * (ti.v * tj.m2 * tk.m2 + ti.m2 * tj.v * tk.m2 + ti.m2 * tj.m2 * tk.v);
                }
            }
        }
    }

    // 4-cycles i–j–k–l–i on distinct vertices: 24 orderings, each cycle met 8 times as an ordered
    // quadruple, hence the factor 3.
    let mut cycles = 0.0;
    for i in 0..n {
        for j in 0..n {
            if j == i || hh(i, j) == 0.0 {
                continue;
            }
            let hij = hh(i, j) * uv[i].m2 * uv[j].m2;
            for k in 0..n {
                if k == i || k == j {
                    continue;
                }
                let hijk = hij * hh(j, k) * uv[k].m2;
                if hijk == 0.0 {
                    continue;
                }
                for l in 0..n {
                    if l == i || l == j || l == k {
                        continue;
                    }
                    cycles += hijk * hh(k, l) * hh(l, i) * uv[l].m2;
                }
            }
        }
    }
    b4 += 3.0 * cycles;

    let mu2 = a2 + b2;
    let mu3 = a3 + 3.0 * a2b + 3.0 * ab2 + b3;
    let mu4 = a4 + 4.0 * a3b + 6.0 * a2b2 + 4.0 * ab3 + b4;
    QuadraticMoments::from_central(mean, mu2, mu3, mu4)
}

/// The SOFM paper's Eqs. 14–17 as printed, with `g_ii = H_ii`, `g_ij = H_ij` and `ν_{x_i k} =
/// moments[i][k]`; the double sums run over all `i, j` (SOFM paper §3.2.1).
///
/// Eqs. 14 (mean) and 15 (variance) are exact for the quadratic surrogate; Eqs. 16–17 keep only the
/// lowest-order terms of the third and fourth central moments (for a zero gradient they give
/// `ν3 = ν4 = 0`, and Eq. 17 can even be negative). Use [`quadratic_moments`] for results; this
/// variant exists to reproduce the paper.
///
/// # Errors
/// As [`quadratic_moments`]; also when Eq. 17 gives a fourth moment that is not positive.
pub fn paper_moments(c: f64, g: &[f64], h: &DMatrix<f64>, moments: &[[f64; 9]]) -> Result<QuadraticMoments> {
    let hs = validate(c, g, h, moments)?;
    let n = g.len();
    let hh = |i: usize, j: usize| hs[i * n + j];
    let nu = |i: usize, k: usize| moments[i][k];
    let mut mean = c;
    let mut v2 = 0.0;
    let mut v3 = 0.0;
    let mut v4 = 0.0;
    for i in 0..n {
        let (gi, gii) = (g[i], hh(i, i));
        let ex = nu(i, 4) - 3.0 * nu(i, 2) * nu(i, 2);
        mean += 0.5 * gii * nu(i, 2); // Eq. 14
        v2 += gi * gi * nu(i, 2) + gi * gii * nu(i, 3) + 0.25 * gii * gii * ex; // Eq. 15
        v3 += gi.powi(3) * nu(i, 3) + 1.5 * gi * gi * gii * ex; // Eq. 16
        v4 += gi.powi(4) * ex; // Eq. 17
        for j in 0..n {
            let gij = hh(i, j);
            let p = nu(i, 2) * nu(j, 2);
            v2 += 0.5 * gij * gij * p;
            v3 += 3.0 * gi * g[j] * gij * p;
            v4 += 3.0 * gi * gi * g[j] * g[j] * p;
        }
    }
    if v4 <= 0.0 && v2 > 0.0 {
        return Err(invalid(
            "quadratic form",
            "the paper's Eq. 17 gives a fourth moment ≤ 0 here (its dropped terms matter): use the full moments",
        ));
    }
    QuadraticMoments::from_central(mean, v2, v3, v4)
}
