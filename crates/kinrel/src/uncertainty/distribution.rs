//! Probability distributions of the random inputs: normal, uniform, triangular, trapezoidal,
//! truncated normal, and distributions known by four moments (Johnson system or maximum entropy).
//!
//! Each distribution has its density, cdf, survival function, quantiles (lower and upper, both
//! tail-accurate), central moments up to order 8 (the SOFM moments of a quadratic form need
//! them), a fast sampler, and the marginal transformation to the standard normal space
//! `u = Φ⁻¹(F(x))`, `x = F⁻¹(Φ(u))` with its derivative dx/du (Rosenblatt 1952 for independent
//! inputs; the chain rule of FORM, Hasofer & Lind 1974).
//!
//! Construct distributions with the validated constructors ([`Distribution::normal`] and the
//! others): they check the parameters once, and the numerical methods then trust them.

use crate::error::{Result, invalid};
use crate::random::{normal_block, standard_normal, standard_normal_block, unit_block, unit_f64};
use crate::special::{gauss_legendre, integrate, norm_cdf, norm_pdf, norm_quantile, norm_quantile_upper, norm_sf};
use crate::uncertainty::johnson::Johnson;
use crate::uncertainty::maxent::MaxEntropy;
use crate::uncertainty::moments::check_moments;

/// Which family represents a variable given by four moments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum MomentFamily {
    /// The Johnson system SU / SB / SL (Hill, Hill & Holder 1976), the default.
    #[default]
    Johnson,
    /// The maximum-entropy density exp(−Σ λ_k w^k), k ≤ 4 (the SOFM paper, Eqs. 22–25).
    MaxEntropy,
}

/// A probability distribution of one random input. Build it with the validated constructors.
// The max-entropy variant carries its tables (a few hundred bytes); a distribution is held once
// per input, never in bulk, so the variants are not boxed.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Distribution {
    /// Normal N(mean, std²).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, > 0.
        std: f64,
    },
    /// Uniform on [lo, hi].
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end, > lo.
        hi: f64,
    },
    /// Triangular on [lo, hi] with its mode (peak) at `mode`.
    Triangular {
        /// Lower end.
        lo: f64,
        /// Mode, lo ≤ mode ≤ hi.
        mode: f64,
        /// Upper end, > lo.
        hi: f64,
    },
    /// Trapezoidal on [a, d] with the flat top on [b, c].
    Trapezoidal {
        /// Lower end.
        a: f64,
        /// Start of the flat top, a ≤ b.
        b: f64,
        /// End of the flat top, b ≤ c.
        c: f64,
        /// Upper end, c ≤ d, a < d.
        d: f64,
    },
    /// A normal N(mean, std²) truncated to [lo, hi] (either end may be infinite).
    TruncatedNormal {
        /// Mean of the parent normal.
        mean: f64,
        /// Standard deviation of the parent normal, > 0.
        std: f64,
        /// Lower truncation point.
        lo: f64,
        /// Upper truncation point, > lo.
        hi: f64,
        /// Derived: the parent's probability of [lo, hi].
        mass: f64,
    },
    /// A Johnson-system distribution (four-moment fit).
    Johnson(Johnson),
    /// A maximum-entropy density (four-moment fit).
    MaxEntropy(MaxEntropy),
}

fn check_finite(field: &str, values: &[(&str, f64)]) -> Result<()> {
    for (name, v) in values {
        if !v.is_finite() {
            return Err(invalid(format!("{field}.{name}"), format!("{name} must be a finite number, got {v}")));
        }
    }
    Ok(())
}

fn check_std(field: &str, std: f64) -> Result<()> {
    if std > 0.0 {
        Ok(())
    } else {
        Err(invalid(format!("{field}.std"), format!("the standard deviation must be > 0, got {std}")))
    }
}

/// ∫_a^t φ for a ≤ t (a may be −∞, t may be +∞), without cancellation: 16-point Gauss–Legendre
/// on short intervals, differences of Φ (lower half) or of 1 − Φ (upper half) otherwise.
fn normal_mass(a: f64, t: f64) -> f64 {
    if t <= a {
        return 0.0;
    }
    if t - a < 1.0 {
        let (x, w) = gl16();
        let (c, h) = (0.5 * (a + t), 0.5 * (t - a));
        return h * x.iter().zip(w).map(|(xi, wi)| wi * norm_pdf(c + h * xi)).sum::<f64>();
    }
    if a >= 0.0 {
        norm_sf(a) - norm_sf(t)
    } else if t <= 0.0 {
        norm_cdf(t) - norm_cdf(a)
    } else {
        1.0 - norm_cdf(a) - norm_sf(t)
    }
}

/// The 16-point Gauss–Legendre rule, computed once.
fn gl16() -> (&'static [f64], &'static [f64]) {
    static RULE: std::sync::LazyLock<(Vec<f64>, Vec<f64>)> = std::sync::LazyLock::new(|| gauss_legendre(16));
    (&RULE.0, &RULE.1)
}

/// A standard normal truncated to [a, b] holding probability `mass` < 0.3, by rejection (Robert
/// 1995, "Simulation of truncated normal variables", Statistics and Computing 5): a uniform
/// proposal on [a, b] when it accepts at least half the time, otherwise the exponential proposal
/// a + Exp(α), α = (a + √(a² + 4))/2, accepted with probability exp(−(z − α)²/2) and z ≤ b. The
/// interval is mirrored to the upper side first.
fn truncated_standard_tail<R: rand::Rng + ?Sized>(rng: &mut R, a: f64, b: f64, mass: f64) -> f64 {
    let (a, b, sign) = if a >= 0.0 {
        (a, b, 1.0)
    } else if b <= 0.0 {
        (-b, -a, -1.0)
    } else {
        // Straddles 0 with small mass: a narrow interval, uniform proposal under φ(0).
        loop {
            let t = a + (b - a) * unit_f64(rng);
            if unit_f64(rng) <= (-0.5 * t * t).exp() {
                return t;
            }
        }
    };
    // Uniform proposal under φ(a) on [a, b].
    if (b - a) * norm_pdf(a) <= 2.0 * mass {
        loop {
            let t = a + (b - a) * unit_f64(rng);
            if unit_f64(rng) <= (-0.5 * (t * t - a * a)).exp() {
                return sign * t;
            }
        }
    }
    let alpha = 0.5 * (a + (a * a + 4.0).sqrt());
    loop {
        let z = a - (1.0 - unit_f64(rng)).ln() / alpha;
        if z <= b && unit_f64(rng) <= (-0.5 * (z - alpha) * (z - alpha)).exp() {
            return sign * z;
        }
    }
}

/// x·φ(x), 0 at ±∞.
fn x_phi(x: f64) -> f64 {
    if x.is_finite() { x * norm_pdf(x) } else { 0.0 }
}

/// Central moments about the mean, orders 0..8, of a piecewise-linear density given by its
/// pieces (p, q, f(p), f(q)); exact antiderivatives of t^k(α + βt), t = x − mean.
fn piecewise_linear_moments(pieces: &[(f64, f64, f64, f64)]) -> (f64, [f64; 9]) {
    let reference = 0.5 * (pieces[0].0 + pieces[pieces.len() - 1].1);
    let moment_about = |m: f64, k: f64| -> f64 {
        let mut s = 0.0;
        for &(p, q, fp, fq) in pieces {
            if q <= p {
                continue;
            }
            let beta = (fq - fp) / (q - p);
            let alpha = fp - beta * (p - m);
            let (tp, tq) = (p - m, q - m);
            let (k1, k2) = (k + 1.0, k + 2.0);
            s += alpha * (tq.powf(k1) - tp.powf(k1)) / k1 + beta * (tq.powf(k2) - tp.powf(k2)) / k2;
        }
        s
    };
    let mean = reference + moment_about(reference, 1.0);
    let mut out = [0.0; 9];
    for (k, o) in out.iter_mut().enumerate() {
        *o = moment_about(mean, k as f64);
    }
    out[0] = 1.0;
    out[1] = 0.0;
    (mean, out)
}

impl Distribution {
    /// Normal N(mean, std²).
    ///
    /// # Errors
    /// Non-finite parameters or std ≤ 0.
    pub fn normal(mean: f64, std: f64) -> Result<Self> {
        check_finite("normal", &[("mean", mean), ("std", std)])?;
        check_std("normal", std)?;
        Ok(Self::Normal { mean, std })
    }

    /// Uniform on [lo, hi].
    ///
    /// # Errors
    /// Non-finite ends or lo ≥ hi.
    pub fn uniform(lo: f64, hi: f64) -> Result<Self> {
        check_finite("uniform", &[("lo", lo), ("hi", hi)])?;
        if lo >= hi {
            return Err(invalid(
                "uniform",
                format!("needs lo < hi, got [{lo}, {hi}]; give the ends in increasing order"),
            ));
        }
        Ok(Self::Uniform { lo, hi })
    }

    /// Triangular on [lo, hi] with mode `mode`.
    ///
    /// # Errors
    /// Non-finite values, lo ≥ hi, or a mode outside [lo, hi].
    pub fn triangular(lo: f64, mode: f64, hi: f64) -> Result<Self> {
        check_finite("triangular", &[("lo", lo), ("mode", mode), ("hi", hi)])?;
        if lo >= hi || mode < lo || mode > hi {
            return Err(invalid(
                "triangular",
                format!(
                    "needs lo ≤ mode ≤ hi with lo < hi, got [{lo}, {mode}, {hi}]; give [lo, mode, hi] in increasing order"
                ),
            ));
        }
        Ok(Self::Triangular { lo, mode, hi })
    }

    /// Trapezoidal on [a, d] with flat top [b, c].
    ///
    /// # Errors
    /// Non-finite values, or not a ≤ b ≤ c ≤ d with a < d.
    pub fn trapezoidal(a: f64, b: f64, c: f64, d: f64) -> Result<Self> {
        check_finite("trapezoidal", &[("a", a), ("b", b), ("c", c), ("d", d)])?;
        if !(a <= b && b <= c && c <= d && a < d) {
            return Err(invalid(
                "trapezoidal",
                format!(
                    "needs a ≤ b ≤ c ≤ d with a < d, got [{a}, {b}, {c}, {d}]; give the corners in increasing order"
                ),
            ));
        }
        Ok(Self::Trapezoidal { a, b, c, d })
    }

    /// A normal N(mean, std²) truncated to [lo, hi]; lo may be −∞ and hi +∞.
    ///
    /// # Errors
    /// Non-finite mean or std, std ≤ 0, NaN ends, lo ≥ hi, or an interval of negligible
    /// probability (< 1e-300) under the parent normal.
    pub fn truncated_normal(mean: f64, std: f64, lo: f64, hi: f64) -> Result<Self> {
        check_finite("truncated_normal", &[("mean", mean), ("std", std)])?;
        check_std("truncated_normal", std)?;
        if lo.is_nan() || hi.is_nan() {
            return Err(invalid(
                "truncated_normal",
                format!("the truncation points must be numbers, got [{lo}, {hi}]"),
            ));
        }
        if lo >= hi {
            return Err(invalid(
                "truncated_normal",
                format!("needs lo < hi, got [{lo}, {hi}]; give the ends in increasing order"),
            ));
        }
        let (a, b) = ((lo - mean) / std, (hi - mean) / std);
        let mass = normal_mass(a, b);
        if mass.is_nan() || mass <= 1e-300 {
            return Err(invalid(
                "truncated_normal",
                format!(
                    "[{lo}, {hi}] has probability {mass:e} under N({mean}, {std}²): move the interval towards the mean"
                ),
            ));
        }
        Ok(Self::TruncatedNormal { mean, std, lo, hi, mass })
    }

    /// A distribution with the given mean, standard deviation, skewness and kurtosis (the 4th
    /// standardized moment, 3 for a normal), fitted by the Johnson system or by maximum entropy.
    ///
    /// # Errors
    /// Non-finite moments, std ≤ 0, kurtosis < 1 + skewness², or a failed fit (the message says
    /// which and suggests the other family where it applies).
    pub fn from_moments(mean: f64, std: f64, skewness: f64, kurtosis: f64, family: MomentFamily) -> Result<Self> {
        check_moments(mean, std, skewness, kurtosis)?;
        match family {
            MomentFamily::Johnson => Ok(Self::Johnson(Johnson::fit(mean, std, skewness, kurtosis)?)),
            MomentFamily::MaxEntropy => Ok(Self::MaxEntropy(MaxEntropy::fit(mean, std, skewness, kurtosis)?)),
        }
    }

    /// A short name: "normal", "uniform", "triangular", "trapezoidal", "truncated-normal",
    /// "johnson-su", "johnson-sb", "johnson-sl", "johnson-normal", "max-entropy".
    pub fn name(&self) -> &'static str {
        match self {
            Self::Normal { .. } => "normal",
            Self::Uniform { .. } => "uniform",
            Self::Triangular { .. } => "triangular",
            Self::Trapezoidal { .. } => "trapezoidal",
            Self::TruncatedNormal { .. } => "truncated-normal",
            Self::Johnson(j) => j.name(),
            Self::MaxEntropy(_) => "max-entropy",
        }
    }

    /// The support (lower, upper), with infinite ends where unbounded.
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Self::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Self::Uniform { lo, hi } | Self::Triangular { lo, hi, .. } | Self::TruncatedNormal { lo, hi, .. } => {
                (lo, hi)
            }
            Self::Trapezoidal { a, d, .. } => (a, d),
            Self::Johnson(ref j) => j.support(),
            Self::MaxEntropy(ref m) => m.support(),
        }
    }

    /// Height of the trapezoid's flat top, 2/((d − a) + (c − b)).
    fn trapezoid_height(a: f64, b: f64, c: f64, d: f64) -> f64 {
        2.0 / ((d - a) + (c - b))
    }

    /// Probability density f(x) (0 outside the support).
    ///
    /// Reference: the textbook densities (Johnson, Kotz & Balakrishnan 1994–95); Johnson and
    /// max-entropy as in their modules.
    pub fn pdf(&self, x: f64) -> f64 {
        match *self {
            Self::Normal { mean, std } => norm_pdf((x - mean) / std) / std,
            Self::Uniform { lo, hi } => {
                if (lo..=hi).contains(&x) {
                    1.0 / (hi - lo)
                } else {
                    0.0
                }
            }
            Self::Triangular { lo, mode, hi } => {
                if x < lo || x > hi {
                    0.0
                } else if x < mode {
                    2.0 * (x - lo) / ((hi - lo) * (mode - lo))
                } else if x > mode {
                    2.0 * (hi - x) / ((hi - lo) * (hi - mode))
                } else {
                    2.0 / (hi - lo)
                }
            }
            Self::Trapezoidal { a, b, c, d } => {
                let h = Self::trapezoid_height(a, b, c, d);
                if x < a || x > d {
                    0.0
                } else if x < b {
                    h * (x - a) / (b - a)
                } else if x > c {
                    h * (d - x) / (d - c)
                } else {
                    h
                }
            }
            Self::TruncatedNormal { mean, std, lo, hi, mass } => {
                if x < lo || x > hi {
                    0.0
                } else {
                    norm_pdf((x - mean) / std) / (std * mass)
                }
            }
            Self::Johnson(ref j) => j.pdf(x),
            Self::MaxEntropy(ref m) => m.pdf(x),
        }
    }

    /// Cumulative distribution function F(x) = P(X ≤ x), relative-accurate in the lower tail.
    pub fn cdf(&self, x: f64) -> f64 {
        match *self {
            Self::Normal { mean, std } => norm_cdf((x - mean) / std),
            Self::Uniform { lo, hi } => ((x - lo) / (hi - lo)).clamp(0.0, 1.0),
            Self::Triangular { lo, mode, hi } => {
                if x <= lo {
                    0.0
                } else if x >= hi {
                    1.0
                } else if x <= mode {
                    (x - lo) * (x - lo) / ((hi - lo) * (mode - lo))
                } else {
                    1.0 - (hi - x) * (hi - x) / ((hi - lo) * (hi - mode))
                }
            }
            Self::Trapezoidal { a, b, c, d } => {
                if x <= a {
                    0.0
                } else if x >= d {
                    1.0
                } else {
                    let h = Self::trapezoid_height(a, b, c, d);
                    if x < b {
                        0.5 * h * (x - a) * (x - a) / (b - a)
                    } else if x <= c {
                        h * (0.5 * (b - a) + (x - b))
                    } else {
                        1.0 - 0.5 * h * (d - x) * (d - x) / (d - c)
                    }
                }
            }
            Self::TruncatedNormal { mean, std, lo, hi, mass } => {
                if x <= lo {
                    0.0
                } else if x >= hi {
                    1.0
                } else {
                    (normal_mass((lo - mean) / std, (x - mean) / std) / mass).min(1.0)
                }
            }
            Self::Johnson(ref j) => j.cdf(x),
            Self::MaxEntropy(ref m) => m.cdf(x),
        }
    }

    /// Survival function 1 − F(x) = P(X > x), relative-accurate in the upper tail.
    pub fn sf(&self, x: f64) -> f64 {
        match *self {
            Self::Normal { mean, std } => norm_sf((x - mean) / std),
            Self::Uniform { lo, hi } => ((hi - x) / (hi - lo)).clamp(0.0, 1.0),
            Self::Triangular { lo, mode, hi } => {
                if x <= lo {
                    1.0
                } else if x >= hi {
                    0.0
                } else if x >= mode {
                    (hi - x) * (hi - x) / ((hi - lo) * (hi - mode))
                } else {
                    1.0 - (x - lo) * (x - lo) / ((hi - lo) * (mode - lo))
                }
            }
            Self::Trapezoidal { a, b, c, d } => {
                if x <= a {
                    1.0
                } else if x >= d {
                    0.0
                } else {
                    let h = Self::trapezoid_height(a, b, c, d);
                    if x > c {
                        0.5 * h * (d - x) * (d - x) / (d - c)
                    } else if x >= b {
                        h * (0.5 * (d - c) + (c - x))
                    } else {
                        1.0 - 0.5 * h * (x - a) * (x - a) / (b - a)
                    }
                }
            }
            Self::TruncatedNormal { mean, std, lo, hi, mass } => {
                if x <= lo {
                    1.0
                } else if x >= hi {
                    0.0
                } else {
                    (normal_mass((x - mean) / std, (hi - mean) / std) / mass).min(1.0)
                }
            }
            Self::Johnson(ref j) => j.sf(x),
            Self::MaxEntropy(ref m) => m.sf(x),
        }
    }

    /// The quantile F⁻¹(p) for p in [0, 1] (NaN outside), relative-accurate for small p.
    pub fn quantile(&self, p: f64) -> f64 {
        if !(0.0..=1.0).contains(&p) {
            return f64::NAN;
        }
        match *self {
            Self::Normal { mean, std } => mean + std * norm_quantile(p),
            Self::Uniform { lo, hi } => lo + p * (hi - lo),
            Self::Triangular { lo, mode, hi } => {
                let fc = (mode - lo) / (hi - lo);
                if p <= fc {
                    lo + (p * (hi - lo) * (mode - lo)).sqrt()
                } else {
                    hi - ((1.0 - p) * (hi - lo) * (hi - mode)).sqrt()
                }
            }
            Self::Trapezoidal { a, b, c, d } => {
                let h = Self::trapezoid_height(a, b, c, d);
                let fb = 0.5 * h * (b - a);
                let fc = fb + h * (c - b);
                if p < fb {
                    a + (2.0 * p * (b - a) / h).sqrt()
                } else if p <= fc {
                    b + (p - fb) / h
                } else {
                    d - (2.0 * (1.0 - p) * (d - c) / h).sqrt()
                }
            }
            Self::TruncatedNormal { .. } => self.truncated_quantile(p, false),
            Self::Johnson(ref j) => j.quantile(p),
            Self::MaxEntropy(ref m) => m.quantile(p),
        }
    }

    /// The upper quantile: x with 1 − F(x) = q, q in [0, 1] (NaN outside), relative-accurate for
    /// small q (no rounding of 1 − q).
    pub fn quantile_upper(&self, q: f64) -> f64 {
        if !(0.0..=1.0).contains(&q) {
            return f64::NAN;
        }
        match *self {
            Self::Normal { mean, std } => mean + std * norm_quantile_upper(q),
            Self::Uniform { lo, hi } => hi - q * (hi - lo),
            Self::Triangular { lo, mode, hi } => {
                let sc = (hi - mode) / (hi - lo);
                if q <= sc {
                    hi - (q * (hi - lo) * (hi - mode)).sqrt()
                } else {
                    lo + ((1.0 - q) * (hi - lo) * (mode - lo)).sqrt()
                }
            }
            Self::Trapezoidal { a, b, c, d } => {
                let h = Self::trapezoid_height(a, b, c, d);
                let sc = 0.5 * h * (d - c);
                let sb = sc + h * (c - b);
                if q < sc {
                    d - (2.0 * q * (d - c) / h).sqrt()
                } else if q <= sb {
                    c - (q - sc) / h
                } else {
                    a + (2.0 * (1.0 - q) * (b - a) / h).sqrt()
                }
            }
            Self::TruncatedNormal { .. } => self.truncated_quantile(q, true),
            Self::Johnson(ref j) => j.quantile_upper(q),
            Self::MaxEntropy(ref m) => m.quantile_upper(q),
        }
    }

    /// Truncated-normal quantile (lower, or upper when `upper`), by inversion of Φ or 1 − Φ and
    /// two Newton steps on the cancellation-free mass.
    fn truncated_quantile(&self, p: f64, upper: bool) -> f64 {
        let Self::TruncatedNormal { mean, std, lo, hi, mass } = *self else {
            return f64::NAN;
        };
        let (a, b) = ((lo - mean) / std, (hi - mean) / std);
        if p == 0.0 {
            return if upper { hi } else { lo };
        }
        if p == 1.0 {
            return if upper { lo } else { hi };
        }
        let target = p * mass;
        let mut t = if upper {
            if b <= 0.0 { norm_quantile(norm_cdf(b) - target) } else { norm_quantile_upper(norm_sf(b) + target) }
        } else if a >= 0.0 {
            norm_quantile_upper(norm_sf(a) - target)
        } else {
            norm_quantile(norm_cdf(a) + target)
        };
        if !t.is_finite() {
            t = if upper { b } else { a };
        }
        t = t.clamp(a, b);
        for _ in 0..3 {
            let f = norm_pdf(t);
            if f <= 0.0 {
                break;
            }
            let step = if upper { (target - normal_mass(t, b)) / f } else { (normal_mass(a, t) - target) / f };
            let next = (t - step).clamp(a, b);
            if !next.is_finite() {
                break;
            }
            t = next;
        }
        mean + std * t
    }

    /// The mean.
    pub fn mean(&self) -> f64 {
        match *self {
            Self::Normal { mean, .. } => mean,
            Self::Uniform { lo, hi } => 0.5 * (lo + hi),
            Self::Triangular { lo, mode, hi } => (lo + mode + hi) / 3.0,
            Self::Trapezoidal { .. } => piecewise_linear_moments(&self.pieces()).0,
            Self::TruncatedNormal { mean, std, lo, hi, mass } => {
                let (a, b) = ((lo - mean) / std, (hi - mean) / std);
                mean + std * (norm_pdf(a) - norm_pdf(b)) / mass
            }
            Self::Johnson(ref j) => j.mean(),
            Self::MaxEntropy(ref m) => m.mean(),
        }
    }

    /// The standard deviation.
    pub fn std(&self) -> f64 {
        match *self {
            Self::Normal { std, .. } => std,
            Self::Uniform { lo, hi } => (hi - lo) / 12f64.sqrt(),
            Self::Triangular { .. } | Self::Trapezoidal { .. } => piecewise_linear_moments(&self.pieces()).1[2].sqrt(),
            Self::TruncatedNormal { mean, std, lo, hi, mass } => {
                let (a, b) = ((lo - mean) / std, (hi - mean) / std);
                let r = (norm_pdf(a) - norm_pdf(b)) / mass;
                std * (1.0 + (x_phi(a) - x_phi(b)) / mass - r * r).sqrt()
            }
            Self::Johnson(ref j) => j.std(),
            Self::MaxEntropy(ref m) => m.std(),
        }
    }

    /// The linear pieces (p, q, f(p), f(q)) of a triangular or trapezoidal density.
    fn pieces(&self) -> Vec<(f64, f64, f64, f64)> {
        match *self {
            Self::Triangular { lo, mode, hi } => {
                let h = 2.0 / (hi - lo);
                vec![(lo, mode, 0.0, h), (mode, hi, h, 0.0)]
            }
            Self::Trapezoidal { a, b, c, d } => {
                let h = Self::trapezoid_height(a, b, c, d);
                vec![(a, b, 0.0, h), (b, c, h, h), (c, d, h, 0.0)]
            }
            Self::Uniform { lo, hi } => vec![(lo, hi, 1.0 / (hi - lo), 1.0 / (hi - lo))],
            _ => Vec::new(),
        }
    }

    /// Central moments μ_0..μ_8 (μ_0 = 1, μ_1 = 0, μ_2 = σ²). Closed forms for the normal
    /// (σ^k (k − 1)!!), the uniform, triangular and trapezoidal (exact integrals of the linear
    /// pieces); Gauss–Kronrod quadrature about the closed-form mean for the truncated normal;
    /// the Johnson and max-entropy modules for theirs.
    pub fn central_moments(&self) -> [f64; 9] {
        match *self {
            Self::Normal { std, .. } => {
                let mut out = [0.0; 9];
                out[0] = 1.0;
                let mut double_factorial = 1.0;
                for k in (2..=8).step_by(2) {
                    double_factorial *= (k - 1) as f64;
                    out[k] = double_factorial * std.powf(k as f64);
                }
                out
            }
            Self::Uniform { .. } | Self::Triangular { .. } | Self::Trapezoidal { .. } => {
                piecewise_linear_moments(&self.pieces()).1
            }
            Self::TruncatedNormal { mean, std, lo, hi, mass } => {
                let (a, b) = ((lo - mean) / std, (hi - mean) / std);
                let m = (norm_pdf(a) - norm_pdf(b)) / mass;
                let s = self.std() / std;
                let (ta, tb) = (a.max(-40.0), b.min(40.0));
                let q = integrate(
                    |t| {
                        let w = norm_pdf(t) / mass;
                        let y = (t - m) / s;
                        let mut out = [0.0; 9];
                        let mut p = w;
                        for o in &mut out {
                            *o = p;
                            p *= y;
                        }
                        out
                    },
                    ta,
                    tb,
                    1e-14,
                    1e-15,
                    4000,
                );
                let mut out = [0.0; 9];
                for (k, o) in out.iter_mut().enumerate() {
                    *o = q.value[k] / q.value[0] * (s * std).powf(k as f64);
                }
                out[0] = 1.0;
                out[1] = 0.0;
                out
            }
            Self::Johnson(ref j) => j.central_moments(),
            Self::MaxEntropy(ref m) => m.central_moments(),
        }
    }

    /// One random draw. Normal: ziggurat; uniform, triangular, trapezoidal: inverse cdf of one
    /// 53-bit uniform; truncated normal: rejection from the ziggurat when the interval holds
    /// ≥ 30 % of the parent, else rejection from a uniform or a shifted exponential proposal
    /// (Robert 1995); Johnson: x(z) of a ziggurat normal; max-entropy:
    /// rejection from a piecewise-constant envelope. Deterministic given the generator's state.
    #[inline]
    pub fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match *self {
            Self::Normal { mean, std } => mean + std * standard_normal(rng),
            Self::Uniform { lo, hi } => lo + (hi - lo) * unit_f64(rng),
            Self::Triangular { lo, mode, hi } => {
                let u = unit_f64(rng);
                let fc = (mode - lo) / (hi - lo);
                if u < fc {
                    lo + (u * (hi - lo) * (mode - lo)).sqrt()
                } else {
                    hi - ((1.0 - u) * (hi - lo) * (hi - mode)).sqrt()
                }
            }
            Self::Trapezoidal { .. } => self.quantile(unit_f64(rng)),
            Self::TruncatedNormal { mean, std, lo, hi, mass } => {
                if mass >= 0.3 {
                    loop {
                        let x = mean + std * standard_normal(rng);
                        if x >= lo && x <= hi {
                            return x;
                        }
                    }
                }
                mean + std * truncated_standard_tail(rng, (lo - mean) / std, (hi - mean) / std, mass)
            }
            Self::Johnson(ref j) => j.x_of_z_fast(standard_normal(rng)),
            Self::MaxEntropy(ref m) => m.sample(rng),
        }
    }

    /// Fills `out` with independent draws from this distribution, deterministic given the
    /// generator's state. The kind is matched once per block: the normal and Johnson kinds fill
    /// the block with ziggurat normals ([`standard_normal_block`]: not the values of repeated
    /// [`Distribution::sample`] calls, the same distribution) and transform them (the affine map
    /// as each normal is made, [`crate::random::normal_block`]; Johnson's translation in one loop
    /// with a branch-free exponential, as in [`Johnson::transform_fast`]); the uniform and triangular kinds run their inverse cdf in a
    /// loop (the values of repeated `sample` calls); the other kinds call `sample`.
    ///
    /// [`Johnson::transform_fast`]: crate::uncertainty::johnson::Johnson::transform_fast
    pub fn sample_into<R: rand::Rng + ?Sized>(&self, rng: &mut R, out: &mut [f64]) {
        match *self {
            Self::Normal { mean, std } => normal_block(rng, out, mean, std),
            Self::Johnson(ref j) => {
                standard_normal_block(rng, out);
                j.transform_fast(out);
            }
            Self::Uniform { lo, hi } => {
                unit_block(rng, out);
                for v in out.iter_mut() {
                    *v = lo + (hi - lo) * *v;
                }
            }
            Self::Triangular { lo, mode, hi } => {
                let fc = (mode - lo) / (hi - lo);
                unit_block(rng, out);
                // One square root a value and the branches as exact 0/1 blends (m·a + (1 − m)·b is
                // a or b exactly for finite a, b): a loop the compiler vectorises, where a branch
                // on u < fc is mispredicted half the time. Same arguments, root and values as
                // `sample`.
                for v in out.iter_mut() {
                    let u = *v;
                    let m = f64::from(u8::from(u < fc));
                    let arg = m * (u * (hi - lo) * (mode - lo)) + (1.0 - m) * ((1.0 - u) * (hi - lo) * (hi - mode));
                    let r = arg.sqrt();
                    *v = m * (lo + r) + (1.0 - m) * (hi - r);
                }
            }
            _ => {
                for v in out.iter_mut() {
                    *v = self.sample(rng);
                }
            }
        }
    }

    /// x(u) = F⁻¹(Φ(u)), the inverse marginal (Rosenblatt) transform; tail-accurate on both
    /// sides (through 1 − Φ(u) and the upper quantile for u > 0). Exact affine map for the
    /// normal, the translation x(z) for Johnson.
    pub fn from_standard_normal(&self, u: f64) -> f64 {
        match *self {
            Self::Normal { mean, std } => mean + std * u,
            Self::Johnson(ref j) => j.x_of_z(u),
            _ => {
                if u <= 0.0 {
                    self.quantile(norm_cdf(u))
                } else {
                    self.quantile_upper(norm_sf(u))
                }
            }
        }
    }

    /// u(x) = Φ⁻¹(F(x)), the marginal (Rosenblatt) transform; tail-accurate on both sides
    /// (through 1 − F(x) in the upper half). ±∞ at and beyond the ends of a bounded support.
    pub fn to_standard_normal(&self, x: f64) -> f64 {
        match *self {
            Self::Normal { mean, std } => (x - mean) / std,
            Self::Johnson(ref j) => j.z_of_x(x),
            _ => {
                let p = self.cdf(x);
                if p <= 0.5 { norm_quantile(p) } else { norm_quantile_upper(self.sf(x)) }
            }
        }
    }

    /// `d ln f(x)/dx` at a point inside the support: the slope of the log-density that the
    /// score of a scale parameter needs (`∂ ln f_t(x)/∂t = −(1 + (x − c)·d ln f/dx)/t` for
    /// `x = c + t·z`). Closed forms: normal `−(x − μ)/σ²`; uniform 0; triangular and trapezoidal
    /// `1/(x − lo)` on a rising side, `−1/(hi − x)` on a falling one, 0 on a flat top (and at a
    /// mode, a point of no mass); truncated normal as the normal; Johnson
    /// `(−z − r(t))/(dx/dz)` with `r = tanh(t)/δ` (SU), `−tanh(t/2)/δ` (SB), `λ/δ` (SL), 0
    /// (normal), `t = (z − γ)/δ` (the translation formulas differentiated twice); max-entropy
    /// `−p′(w)/σ`. NaN outside the support.
    pub fn log_pdf_derivative(&self, x: f64) -> f64 {
        let (lo, hi) = self.support();
        if !(x > lo && x < hi) {
            return f64::NAN;
        }
        let sides = |a: f64, b: f64, c: f64, d: f64| {
            if x < b {
                1.0 / (x - a)
            } else if x > c {
                -1.0 / (d - x)
            } else {
                0.0
            }
        };
        match *self {
            Self::Normal { mean, std } | Self::TruncatedNormal { mean, std, .. } => -(x - mean) / (std * std),
            Self::Uniform { .. } => 0.0,
            Self::Triangular { lo, mode, hi } => sides(lo, mode, mode, hi),
            Self::Trapezoidal { a, b, c, d } => sides(a, b, c, d),
            Self::Johnson(ref j) => j.log_pdf_derivative(x),
            Self::MaxEntropy(ref m) => m.log_pdf_derivative(x),
        }
    }

    /// The distribution of `c + k·(X − c)`, `k > 0`: the same shape scaled about `c` (its
    /// location and spread scale, its standardized moments stay). A truncated normal scales
    /// its truncation points too.
    ///
    /// # Errors
    /// `k` not a positive finite number, or parameters the constructors refuse after scaling.
    pub fn scaled_about(&self, c: f64, k: f64) -> Result<Self> {
        if !(k > 0.0 && k.is_finite() && c.is_finite()) {
            return Err(invalid("scale", format!("scaling about {c} by {k}: the factor must be a positive number")));
        }
        let m = |x: f64| c + k * (x - c);
        match *self {
            Self::Normal { mean, std } => Self::normal(m(mean), k * std),
            Self::Uniform { lo, hi } => Self::uniform(m(lo), m(hi)),
            Self::Triangular { lo, mode, hi } => Self::triangular(m(lo), m(mode), m(hi)),
            Self::Trapezoidal { a, b, c: cc, d } => Self::trapezoidal(m(a), m(b), m(cc), m(d)),
            Self::TruncatedNormal { mean, std, lo, hi, .. } => Self::truncated_normal(m(mean), k * std, m(lo), m(hi)),
            Self::Johnson(ref j) => Ok(Self::Johnson(j.scaled_about(c, k)?)),
            Self::MaxEntropy(ref me) => Ok(Self::MaxEntropy(me.scaled_about(c, k))),
        }
    }

    /// dx/du at u: σ for the normal, the translation's derivative for Johnson, φ(u)/f(x(u))
    /// otherwise (inverse-function rule). +∞ where the density vanishes.
    pub fn dx_du(&self, u: f64) -> f64 {
        match *self {
            Self::Normal { std, .. } => std,
            Self::Johnson(ref j) => j.dx_dz(u),
            _ => {
                let x = self.from_standard_normal(u);
                let f = self.pdf(x);
                if f > 0.0 { norm_pdf(u) / f } else { f64::INFINITY }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_sampling_reads_the_stream_as_documented() {
        // Uniform, triangular, trapezoidal: the block reproduces `sample` called once per value
        // on an identically seeded fresh stream, bit for bit (blocks of 256 and 232: whole steps).
        for d in [
            Distribution::triangular(0.0, 0.05, 0.1).unwrap(),
            Distribution::uniform(-1.0, 2.5).unwrap(),
            Distribution::trapezoidal(0.0, 1.0, 2.0, 4.0).unwrap(),
        ] {
            let mut a = crate::random::Stream::new(5, 0);
            let mut b = a.clone();
            let single: Vec<f64> = (0..1000).map(|_| d.sample(&mut a)).collect();
            let mut block = vec![0.0; 1000];
            d.sample_into(&mut b, &mut block);
            assert_eq!(single, block, "{}", d.name());
        }
        // Normal and Johnson: the block ziggurat, then the transform (the block normals are
        // checked against the ziggurat's formulas in `crate::random`'s tests).
        let mut block = vec![0.0; 256];
        standard_normal_block(&mut crate::random::Stream::new(5, 0), &mut block);
        for d in [
            Distribution::normal(0.1, 0.3).unwrap(),
            Distribution::from_moments(0.0, 0.5, 0.45, 4.36, MomentFamily::Johnson).unwrap(),
            Distribution::from_moments(1.0, 0.2, 0.3, 2.6, MomentFamily::Johnson).unwrap(),
        ] {
            let mut got = vec![0.0; 256];
            d.sample_into(&mut crate::random::Stream::new(5, 0), &mut got);
            let want: Vec<f64> = block
                .iter()
                .map(|&z| match &d {
                    Distribution::Normal { mean, std } => mean + std * z,
                    Distribution::Johnson(j) => j.x_of_z_fast(z),
                    _ => unreachable!(),
                })
                .collect();
            assert_eq!(got, want, "{}", d.name());
        }
    }
}
