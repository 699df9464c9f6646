//! Special functions and numerical building blocks: the standard normal density, cdf, survival
//! function and quantile (tail-accurate), Gauss–Legendre nodes, adaptive Gauss–Kronrod quadrature
//! with an error estimate, and a bracketing root finder.
//!
//! Everything here is deterministic and allocation-light; the normal functions are used in the
//! hot paths of the marginal transforms `u = Φ⁻¹(F(x))`.

use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// 1/√(2π).
pub const FRAC_1_SQRT_2PI: f64 = 0.398_942_280_401_432_7;
/// ln √(2π) = ½ ln(2π).
pub const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_8;

/// eˣ without branches, for loops the compiler vectorises (the sampling transforms of
/// Johnson's system): the table-driven reduction of [`exp_pair_fast`]. Within 2 ulp of eˣ; `x`
/// is clamped to [−708, 708], so the result is normal and finite (NaN stays NaN).
#[inline]
#[must_use]
pub fn exp_fast(x: f64) -> f64 {
    exp_pair_fast(x).0
}

/// 2^(j/32), j = 0..=32, correctly rounded (computed at 200 bits).
#[allow(clippy::excessive_precision)]
const EXP2_THIRTY_SECONDS: [f64; 33] = [
    1.0,
    1.0218971486541166,
    1.0442737824274138,
    1.0671404006768237,
    1.0905077326652577,
    1.1143867425958924,
    1.1387886347566916,
    1.1637248587775775,
    1.189207115002721,
    1.215247359980469,
    1.241857812073484,
    1.2690509571917332,
    1.2968395546510096,
    1.3252366431597413,
    1.3542555469368927,
    1.383909881963832,
    std::f64::consts::SQRT_2,
    1.4451808069770467,
    1.4768261459394993,
    1.5091644275934228,
    1.5422108254079407,
    1.5759808451078865,
    1.6104903319492543,
    1.645755478153965,
    1.681792830507429,
    1.718619298122478,
    1.7562521603732995,
    1.7947090750031072,
    1.8340080864093424,
    1.8741676341103,
    1.9152065613971474,
    1.9571441241754002,
    2.0,
];

/// (eˣ, e⁻ˣ) from one reduction, as [`exp_fast`]: `x = (32n + j) ln 2 / 32 + r`, |r| ≤ ln 2 / 64,
/// so eˣ = 2ⁿ · 2^(j/32) · eʳ and e⁻ˣ = 2^(−n−1) · 2^((32−j)/32) · e⁻ʳ from a table of
/// 2^(j/32) (Tang 1989, "Table-driven implementation of the exponential function in IEEE
/// floating-point arithmetic", ACM TOMS 15), and the degree-6 Taylor polynomial of e^±ʳ
/// (truncation below 4e-18 relative) from its even and odd parts E(r), O(r): eʳ = E + O,
/// e⁻ʳ = E − O. Both within 2 ulp; `x` clamped to [−708, 708].
#[inline]
#[must_use]
pub fn exp_pair_fast(x: f64) -> (f64, f64) {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
    // fdlibm's ln2_hi (32 trailing zero bits, so k · ln2_hi / 32 is exact) and ln2_lo, over 32.
    const LN2_HI_32: f64 = 6.931_471_803_691_238e-1 / 32.0;
    const LN2_LO_32: f64 = 1.908_214_929_270_587_7e-10 / 32.0;
    let x = x.clamp(-708.0, 708.0);
    let shifted = x * (32.0 * std::f64::consts::LOG2_E) + SHIFT;
    let k = shifted - SHIFT;
    let r = (x - k * LN2_HI_32) - k * LN2_LO_32;
    let r2 = r * r;
    let even = r2 * (1.0 / 2.0 + r2 * (1.0 / 24.0 + r2 * (1.0 / 720.0)));
    let odd = r * (1.0 + r2 * (1.0 / 6.0 + r2 * (1.0 / 120.0)));
    // The low bits of `shifted` hold k (two's complement): j = k mod 32, n = ⌊k / 32⌋, and
    // n + 1023, 1022 − n ∈ [1, 2044] after the clamp.
    let kb = shifted.to_bits().wrapping_sub(SHIFT.to_bits()).cast_signed();
    let j = (kb & 31) as usize;
    let n = kb >> 5;
    let up = f64::from_bits((n + 1023).cast_unsigned() << 52);
    let down = f64::from_bits((1022 - n).cast_unsigned() << 52);
    (EXP2_THIRTY_SECONDS[j] * (1.0 + (odd + even)) * up, EXP2_THIRTY_SECONDS[32 - j] * (1.0 + (even - odd)) * down)
}

/// Standard normal density φ(x) = exp(−x²/2)/√(2π).
///
/// Reference: the definition (Abramowitz & Stegun 1964, 26.2.1).
#[inline]
pub fn norm_pdf(x: f64) -> f64 {
    FRAC_1_SQRT_2PI * (-0.5 * x * x).exp()
}

/// Standard normal cdf Φ(x) = ½ erfc(−x/√2), relative accuracy near machine precision over the
/// whole lower tail (down to the underflow of Φ near x ≈ −38.5).
///
/// Reference: Abramowitz & Stegun 1964, 26.2.29; erfc from libm (Sun fdlibm s_erf.c).
#[inline]
pub fn norm_cdf(x: f64) -> f64 {
    half_erfc_scaled(-x)
}

/// The low part of 1/√2: `1/√2 = FRAC_1_SQRT_2 + FRAC_1_SQRT_2_LO` to ~1e-33.
const FRAC_1_SQRT_2_LO: f64 = -4.833_646_656_726_457e-17;

/// ½ erfc(s/√2) with the rounding of the argument s/√2 corrected to first order.
///
/// In the tail a relative error ε of the argument t = s/√2 becomes a relative error 2t²ε of
/// erfc(t) (4e-14 at s = 20). The exact rounding error of the product is recovered with a fused
/// multiply-add (Dekker 1971, two-product) and the constant's own rounding with its low part; then
/// erfc(t + δ) ≈ erfc(t)·(1 − 2tδ).
#[inline]
fn half_erfc_scaled(s: f64) -> f64 {
    let t = s * FRAC_1_SQRT_2;
    let v = 0.5 * libm::erfc(t);
    // Below 1 the correction is under an ulp; at +∞ (and for NaN) there is nothing to correct.
    if !(1.0..f64::INFINITY).contains(&t) || v == 0.0 {
        return v;
    }
    let delta = s.mul_add(FRAC_1_SQRT_2, -t) + s * FRAC_1_SQRT_2_LO;
    v * (1.0 - 2.0 * t * delta)
}

/// Standard normal survival function 1 − Φ(x) = ½ erfc(x/√2), accurate in the upper tail (no
/// cancellation of 1 − Φ).
///
/// Reference: Abramowitz & Stegun 1964, 26.2.29; erfc from libm.
#[inline]
pub fn norm_sf(x: f64) -> f64 {
    half_erfc_scaled(x)
}

/// Standard normal quantile Φ⁻¹(p) for p in [0, 1], to full double precision.
///
/// Wichura's algorithm AS 241 (PPND16, Applied Statistics 37, 1988, 477–484), followed by one
/// Halley step on `Φ(x) − p` with the tail-accurate [`norm_cdf`]; relative accuracy is kept down
/// to p = 1e-300. Returns −∞ at 0, +∞ at 1 and NaN outside [0, 1]. For 1 − p small use
/// [`norm_quantile_upper`], which does not lose the digits of the rounding of 1 − p.
pub fn norm_quantile(p: f64) -> f64 {
    if p.is_nan() || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    if p > 0.5 {
        return -norm_quantile_lower(1.0 - p);
    }
    norm_quantile_lower(p)
}

/// The upper quantile: x with 1 − Φ(x) = q, i.e. Φ⁻¹(1 − q) = −Φ⁻¹(q), accurate for q as small as
/// 1e-300.
///
/// Reference: Wichura 1988, AS 241, by the symmetry of the normal.
pub fn norm_quantile_upper(q: f64) -> f64 {
    -norm_quantile(q)
}

/// Φ⁻¹(p) for p in (0, 0.5], by AS 241 and one Halley refinement.
fn norm_quantile_lower(p: f64) -> f64 {
    let x = ppnd16(p);
    if !x.is_finite() {
        return x;
    }
    // Halley step (Wichura's result is already ~1e-16; the step removes the last ulps and any
    // loss of the rational form far in the tail).
    let pdf = norm_pdf(x);
    if pdf <= 0.0 {
        return x;
    }
    let e = norm_cdf(x) - p;
    let u = e / pdf;
    x - u / (1.0 + 0.5 * x * u)
}

/// Wichura's PPND16 rational approximations, AS 241, for p ≤ 0.5.
#[allow(clippy::excessive_precision)]
fn ppnd16(p: f64) -> f64 {
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180625 - q * q;
        let num = ((((((2.509_080_928_730_122_672_7e3 * r + 3.343_057_558_358_812_810_5e4) * r
            + 6.726_577_092_700_870_085_3e4)
            * r
            + 4.592_195_393_154_987_145_7e4)
            * r
            + 1.373_169_376_550_946_112_5e4)
            * r
            + 1.971_590_950_306_551_442_7e3)
            * r
            + 1.331_416_678_917_843_774_5e2)
            * r
            + 3.387_132_872_796_366_608_0;
        let den = ((((((5.226_495_278_852_854_561_0e3 * r + 2.872_908_573_572_194_267_4e4) * r
            + 3.930_789_580_009_271_061_0e4)
            * r
            + 2.121_379_430_158_659_586_7e4)
            * r
            + 5.394_196_021_424_751_107_7e3)
            * r
            + 6.871_870_074_920_579_083_0e2)
            * r
            + 4.231_333_070_160_091_125_2e1)
            * r
            + 1.0;
        return q * num / den;
    }
    let mut r = (-p.ln()).sqrt();
    let x = if r <= 5.0 {
        r -= 1.6;
        let num = ((((((7.745_450_142_783_414_076_40e-4 * r + 2.272_384_498_926_918_458_33e-2) * r
            + 2.417_807_251_774_506_117_70e-1)
            * r
            + 1.270_458_252_452_368_382_58)
            * r
            + 3.647_848_324_763_204_605_04)
            * r
            + 5.769_497_221_460_691_405_50)
            * r
            + 4.630_337_846_156_545_295_90)
            * r
            + 1.423_437_110_749_683_577_34;
        let den = ((((((1.050_750_071_644_416_843_24e-9 * r + 5.475_938_084_995_344_946_00e-4) * r
            + 1.519_866_656_361_645_719_66e-2)
            * r
            + 1.481_039_764_274_800_745_90e-1)
            * r
            + 6.897_673_349_851_000_045_50e-1)
            * r
            + 1.676_384_830_183_803_849_40)
            * r
            + 2.053_191_626_637_758_821_87)
            * r
            + 1.0;
        num / den
    } else {
        r -= 5.0;
        let num = ((((((2.010_334_399_292_288_132_65e-7 * r + 2.711_555_568_743_487_578_15e-5) * r
            + 1.242_660_947_388_078_438_60e-3)
            * r
            + 2.653_218_952_657_612_309_30e-2)
            * r
            + 2.965_605_718_285_048_912_30e-1)
            * r
            + 1.784_826_539_917_291_335_80)
            * r
            + 5.463_784_911_164_114_369_90)
            * r
            + 6.657_904_643_501_103_777_20;
        let den = ((((((2.044_263_103_389_939_785_64e-15 * r + 1.421_511_758_316_445_888_70e-7) * r
            + 1.846_318_317_510_054_681_80e-5)
            * r
            + 7.868_691_311_456_132_591_00e-4)
            * r
            + 1.487_536_129_085_061_485_25e-2)
            * r
            + 1.369_298_809_227_358_053_10e-1)
            * r
            + 5.998_322_065_558_879_376_90e-1)
            * r
            + 1.0;
        num / den
    };
    -x
}

/// Nodes and weights of the n-point Gauss–Legendre rule on [−1, 1], nodes ascending.
///
/// Newton iteration on the Legendre polynomial P_n from the Tricomi initial guesses
/// (Golub & Welsch 1969 give the same rule; Press et al., Numerical Recipes, §4.6 `gauleg`).
/// Exact for polynomials of degree ≤ 2n − 1. `n = 0` gives empty vectors.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let nf = n as f64;
    // P_n(z) and P_{n−1}(z) by the three-term recurrence.
    let legendre = |z: f64| {
        let (mut p0, mut p1) = (1.0, 0.0);
        for j in 0..n {
            let p2 = p1;
            p1 = p0;
            let jf = j as f64;
            p0 = ((2.0 * jf + 1.0) * z * p1 - jf * p2) / (jf + 1.0);
        }
        (p0, p1)
    };
    for i in 0..n.div_ceil(2) {
        let mut z = (PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p0, p1) = legendre(z);
            dp = nf * (z * p0 - p1) / (z * z - 1.0);
            let dz = p0 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        // Recompute the derivative at the converged node for the weight.
        let (p0, p1) = legendre(z);
        if z * z < 1.0 {
            dp = nf * (z * p0 - p1) / (z * z - 1.0);
        }
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    if n % 2 == 1 {
        x[n / 2] = 0.0;
    }
    (x, w)
}

/// The result of an adaptive quadrature of N integrands at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadrature<const N: usize> {
    /// The integrals.
    pub value: [f64; N],
    /// Estimated absolute errors (|K15 − G7| summed over the subintervals).
    pub error: [f64; N],
    /// Whether every component met its tolerance within the subdivision limit.
    pub converged: bool,
    /// Number of integrand evaluations.
    pub evaluations: usize,
}

impl<const N: usize> Quadrature<N> {
    /// The integrals if every component converged to a finite value.
    pub fn finite(&self) -> Option<[f64; N]> {
        (self.converged && self.value.iter().all(|v| v.is_finite())).then_some(self.value)
    }
}

/// Kronrod 15-point nodes (positive half, descending; the last is 0) — QUADPACK `qk15`.
#[allow(clippy::excessive_precision)]
const XGK: [f64; 8] = [
    0.991455371120812639206854697526329,
    0.949107912342758524526189684047851,
    0.864864423359769072789712788640926,
    0.741531185599394439863864773280788,
    0.586087235467691130294144845693013,
    0.405845151377397166906606412076961,
    0.207784955007898467600689403773245,
    0.0,
];
/// Kronrod 15-point weights matching [`XGK`].
#[allow(clippy::excessive_precision)]
const WGK: [f64; 8] = [
    0.022935322010529224963732008058970,
    0.063092092629978553290700663189204,
    0.104790010322250183839876322541518,
    0.140653259715525918745189590510238,
    0.169004726639267902826583426598550,
    0.190350578064785409913256402421014,
    0.204432940075298892414161999234649,
    0.209482141084727828012999174891714,
];
/// Gauss 7-point weights for the nodes XGK[1], XGK[3], XGK[5], XGK[7].
#[allow(clippy::excessive_precision)]
const WG: [f64; 4] = [
    0.129484966168869693270611432679082,
    0.279705391489276667901467771423780,
    0.381830050505118944950369775488975,
    0.417959183673469387755102040816327,
];

fn gk15<const N: usize, F: FnMut(f64) -> [f64; N]>(f: &mut F, a: f64, b: f64) -> ([f64; N], [f64; N]) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let mut k = [0.0; N];
    let mut g = [0.0; N];
    let fc = f(c);
    for i in 0..N {
        k[i] = WGK[7] * fc[i];
        g[i] = WG[3] * fc[i];
    }
    for j in 0..7 {
        let dx = h * XGK[j];
        let f1 = f(c - dx);
        let f2 = f(c + dx);
        for i in 0..N {
            let s = f1[i] + f2[i];
            k[i] += WGK[j] * s;
            if j % 2 == 1 {
                g[i] += WG[j / 2] * s;
            }
        }
    }
    let mut err = [0.0; N];
    for i in 0..N {
        k[i] *= h;
        g[i] *= h;
        err[i] = (k[i] - g[i]).abs();
    }
    (k, err)
}

/// A subinterval of the adaptive quadrature, ordered by its normalized error `key`.
struct Piece<const N: usize> {
    lo: f64,
    hi: f64,
    value: [f64; N],
    error: [f64; N],
    key: f64,
}

impl<const N: usize> PartialEq for Piece<N> {
    fn eq(&self, o: &Self) -> bool {
        self.key.total_cmp(&o.key).is_eq()
    }
}
impl<const N: usize> Eq for Piece<N> {}
impl<const N: usize> PartialOrd for Piece<N> {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl<const N: usize> Ord for Piece<N> {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.key.total_cmp(&o.key)
    }
}

/// `max_i error_i / scale_i`.
#[inline]
fn normalized<const N: usize>(error: &[f64; N], scale: &[f64; N]) -> f64 {
    (0..N).map(|i| error[i] / scale[i]).fold(0.0, f64::max)
}

/// Adaptive Gauss–Kronrod (G7/K15) quadrature of N integrands over the finite interval [a, b],
/// with global subdivision of the interval of largest error (Piessens et al. 1983, QUADPACK
/// `qag`). Stops when every component i has error ≤ max(abs_tol, rel_tol·|I_i|) or after
/// `max_intervals` subintervals (then `converged` is false). The error estimate is the plain
/// |K15 − G7| (pessimistic for smooth integrands).
///
/// The subintervals sit in a max-heap keyed by their error normalized by the tolerances at the
/// time they were made (the keys are refreshed whenever the running sums are re-added exactly,
/// which happens whenever they suggest convergence and whenever the count doubles), so a step
/// costs O(log n) instead of the O(n) scan of QUADPACK's list.
pub fn integrate<const N: usize, F: FnMut(f64) -> [f64; N]>(
    mut f: F,
    a: f64,
    b: f64,
    rel_tol: f64,
    abs_tol: f64,
    max_intervals: usize,
) -> Quadrature<N> {
    use std::collections::BinaryHeap;
    let scale_of = |total: &[f64; N]| -> [f64; N] {
        std::array::from_fn(|i| abs_tol.max(rel_tol * total[i].abs()).max(f64::MIN_POSITIVE))
    };
    let (v0, e0) = gk15(&mut f, a, b);
    let mut total = v0;
    let mut error = e0;
    let mut scale = scale_of(&total);
    let mut heap: BinaryHeap<Piece<N>> = BinaryHeap::new();
    heap.push(Piece { lo: a, hi: b, value: v0, error: e0, key: normalized(&e0, &scale) });
    let mut evaluations = 15;
    let mut next_refresh = 16;
    loop {
        let looks_done = (0..N).all(|i| error[i] <= scale[i]);
        if looks_done || heap.len() >= next_refresh || heap.len() >= max_intervals {
            // Exact sums (no drift from the running updates) and fresh keys.
            total = [0.0; N];
            error = [0.0; N];
            for p in &heap {
                for i in 0..N {
                    total[i] += p.value[i];
                    error[i] += p.error[i];
                }
            }
            scale = scale_of(&total);
            let pieces = std::mem::take(&mut heap).into_vec();
            heap = pieces
                .into_iter()
                .map(|mut p| {
                    p.key = normalized(&p.error, &scale);
                    p
                })
                .collect();
            next_refresh = 2 * heap.len().max(8);
            let done = (0..N).all(|i| error[i] <= scale[i]);
            if done || heap.len() >= max_intervals || !total.iter().all(|t| t.is_finite()) {
                return Quadrature { value: total, error, converged: done, evaluations };
            }
        } else if !total.iter().all(|t| t.is_finite()) {
            return Quadrature { value: total, error, converged: false, evaluations };
        }
        // Bisect the interval with the largest normalized error.
        let Some(worst) = heap.pop() else {
            // never: the heap holds every subinterval, at least one
            return Quadrature { value: total, error, converged: false, evaluations };
        };
        let mid = 0.5 * (worst.lo + worst.hi);
        if mid <= worst.lo || mid >= worst.hi {
            heap.push(worst);
            let (mut t, mut e) = ([0.0; N], [0.0; N]);
            for p in &heap {
                for i in 0..N {
                    t[i] += p.value[i];
                    e[i] += p.error[i];
                }
            }
            return Quadrature { value: t, error: e, converged: false, evaluations };
        }
        let (v1, e1) = gk15(&mut f, worst.lo, mid);
        let (v2, e2) = gk15(&mut f, mid, worst.hi);
        evaluations += 30;
        for i in 0..N {
            total[i] += v1[i] + v2[i] - worst.value[i];
            error[i] += e1[i] + e2[i] - worst.error[i];
        }
        heap.push(Piece { lo: worst.lo, hi: mid, value: v1, error: e1, key: normalized(&e1, &scale) });
        heap.push(Piece { lo: mid, hi: worst.hi, value: v2, error: e2, key: normalized(&e2, &scale) });
    }
}

/// A root of f in [a, b] where f(a) and f(b) differ in sign, by Brent's method (Brent 1973,
/// "Algorithms for Minimization without Derivatives", ch. 4, `zero`). Returns `None` when the
/// bracket is not a sign change or f is NaN at an end. The result is within `x_tol` (plus a few
/// ulps) of a sign change.
pub fn brent_root<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, x_tol: f64, max_iter: usize) -> Option<f64> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if fa.is_nan() || fb.is_nan() {
        return None;
    }
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if fa.signum() == fb.signum() {
        return None;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..max_iter {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * x_tol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Some(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
        if fb.is_nan() {
            return None;
        }
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    // exp_fast against the correctly rounded e^x at reference points (50-digit values:
    // e^1 = 2.718281828459045235360287, e^-0.5 = 0.6065306597126334236037995,
    // e^10 = 22026.46579480671651695790, e^-20 = 2.061153622438557827965453e-9,
    // e^700 = 1.014232054735004509990e304) within 2 ulp, and against std's exp within 2 ulp on
    // a sweep of [−708, 708] (std's exp is within 1 ulp itself), both halves of exp_pair_fast; the
    // clamp and NaN.
    #[test]
    #[allow(clippy::excessive_precision, clippy::approx_constant)]
    fn exp_fast_within_two_ulp() {
        let ulps = |a: f64, b: f64| (a.to_bits().cast_signed() - b.to_bits().cast_signed()).unsigned_abs();
        for (x, want) in [
            (1.0, 2.718_281_828_459_045_235_360_287),
            (-0.5, 0.606_530_659_712_633_423_603_799_5),
            (10.0, 22_026.465_794_806_716_516_957_90),
            (-20.0, 2.061_153_622_438_557_827_965_453e-9),
            (700.0, 1.014_232_054_735_004_509_990e304),
            (0.0, 1.0),
        ] {
            assert!(ulps(exp_fast(x), want) <= 2, "exp({x}) = {:e}, want {want:e}", exp_fast(x));
        }
        let mut worst = 0;
        for i in 0..=200_000 {
            let x = -708.0 + 1416.0 * f64::from(i) / 200_000.0;
            worst = worst.max(ulps(exp_fast(x), x.exp()));
        }
        assert!(worst <= 2, "worst {worst} ulp");
        for i in -20_000..=20_000 {
            let x = 708.0 * f64::from(i) / 20_000.0;
            let (a, b) = exp_pair_fast(x);
            assert!(ulps(a, x.exp()) <= 2 && ulps(b, (-x).exp()) <= 2, "x = {x}: {a:e}, {b:e}");
        }
        assert_eq!(exp_fast(-1000.0), exp_fast(-708.0));
        assert!(exp_fast(1000.0).is_finite());
        assert!(exp_fast(f64::NAN).is_nan());
    }

    // Reference values of Φ from the tables of Abramowitz & Stegun 26.2 and high-precision
    // evaluations (Laplace's continued fraction for Φ(−x)/φ(x) in 50-digit decimal arithmetic): Φ(−1) = 0.158655253931457051414767454367962,
    // Φ(−5) = 2.86651571879193911673752333e-7, Φ(−10) = 7.61985302416052606597334325e-24,
    // Φ(−20) = 2.75362411860623369507562278e-89 (continued fraction of the Mills ratio, 50 digits).
    #[test]
    #[allow(clippy::excessive_precision)]
    fn cdf_reference_values_relative_1e_14() {
        let cases = [
            (-1.0, 0.158655253931457051414767454367962),
            (-5.0, 2.86651571879193911673752333e-7),
            (-10.0, 7.61985302416052606597334325e-24),
            (-20.0, 2.75362411860623369507562278e-89),
        ];
        for (x, want) in cases {
            let got = norm_cdf(x);
            assert!(((got - want) / want).abs() < 1e-14, "Φ({x}) = {got:e}, want {want:e}");
            let got_sf = norm_sf(-x);
            assert!(((got_sf - want) / want).abs() < 1e-14, "1-Φ({}) = {got_sf:e}", -x);
        }
        assert!((norm_cdf(0.0) - 0.5).abs() < 1e-16);
    }

    // Φ⁻¹ against the same reference values (the inverse of the table above): relative 1e-14;
    // the round trip Φ(Φ⁻¹(p)) = p for p over 300 decades, relative 1e-14 + 2x²ε (the
    // rounding of x itself).
    #[test]
    #[allow(clippy::excessive_precision)]
    fn quantile_inverts_cdf_over_300_decades() {
        assert!((norm_quantile(0.158655253931457051414767454367962) + 1.0).abs() < 1e-14);
        assert!((norm_quantile(2.86651571879193911673752333e-7) + 5.0).abs() < 5e-15 * 5.0);
        assert!((norm_quantile(7.61985302416052606597334325e-24) + 10.0).abs() < 1e-14 * 10.0);
        assert!((norm_quantile(0.975) - 1.959963984540054).abs() < 1e-15);
        for k in 1..=300 {
            let p = 10f64.powi(-k);
            let x = norm_quantile(p);
            let back = norm_cdf(x);
            // x itself is known to half an ulp, which moves Φ by x²·ε relative.
            let tol = 1e-14 + 2.0 * x * x * f64::EPSILON;
            assert!(((back - p) / p).abs() < tol, "p = {p:e}: x = {x}, Φ(x) = {back:e}");
            let xu = norm_quantile_upper(p);
            assert_eq!(xu, -x);
            assert!(((norm_sf(xu) - p) / p).abs() < tol);
        }
        assert_eq!(norm_quantile(0.0), f64::NEG_INFINITY);
        assert_eq!(norm_quantile(1.0), f64::INFINITY);
        assert!(norm_quantile(1.5).is_nan() && norm_quantile(f64::NAN).is_nan());
        assert_eq!(norm_quantile(0.5), 0.0);
    }

    // Gauss–Legendre: n points integrate x^k exactly for k ≤ 2n − 1 (closed form 2/(k+1) for
    // even k, 0 for odd), to 1e-14; the weights sum to 2.
    #[test]
    fn gauss_legendre_is_exact_for_polynomials() {
        for n in [1usize, 2, 5, 8, 16, 31] {
            let (x, w) = gauss_legendre(n);
            for k in 0..2 * n {
                let got: f64 = x.iter().zip(&w).map(|(xi, wi)| wi * xi.powf(k as f64)).sum();
                let want = if k % 2 == 0 { 2.0 / (k as f64 + 1.0) } else { 0.0 };
                assert!((got - want).abs() < 1e-14, "n = {n}, k = {k}: {got} vs {want}");
            }
            assert!(x.windows(2).all(|p| p[0] < p[1]));
        }
    }

    // Adaptive Gauss–Kronrod against closed forms: ∫₀¹ eˣ = e − 1, ∫₀¹ √x = 2/3 (endpoint
    // singularity of the derivative), ∫_{−30}^{30} φ = 1 − 2Φ(−30) and ∫ x⁸ φ = 105 (the 8th
    // normal moment), relative 1e-12.
    #[test]
    fn gauss_kronrod_closed_forms() {
        let q = integrate(|x| [x.exp(), x.sqrt()], 0.0, 1.0, 1e-13, 0.0, 200);
        assert!(q.converged);
        assert!((q.value[0] - (std::f64::consts::E - 1.0)).abs() < 1e-13);
        assert!((q.value[1] - 2.0 / 3.0).abs() < 1e-12);
        let q = integrate(|x| [norm_pdf(x), x.powi(8) * norm_pdf(x)], -30.0, 30.0, 1e-13, 0.0, 500);
        assert!(q.converged);
        assert!((q.value[0] - 1.0).abs() < 1e-13);
        assert!((q.value[1] - 105.0).abs() < 105.0 * 1e-12);
    }

    // Brent: the root of cos x − x (Dottie number 0.739085133215160641655) to 1e-15, and None
    // without a sign change.
    #[test]
    #[allow(clippy::excessive_precision)]
    fn brent_finds_dottie_number() {
        let r = brent_root(|x| x.cos() - x, 0.0, 1.0, 1e-16, 100).unwrap();
        assert!((r - 0.739085133215160641655).abs() < 1e-15);
        assert!(brent_root(|x| x * x + 1.0, -1.0, 1.0, 1e-12, 100).is_none());
    }
}
