//! Distributions, Johnson fits and maximum-entropy densities against independent references:
//! closed forms, composite Simpson integration of the densities written here, Monte Carlo with
//! stated standard errors, and the SOFM paper's published multipliers.

use kinrel::random::{standard_normal, standard_normal_block};
use kinrel::special::{norm_cdf, norm_pdf, norm_sf};
use kinrel::uncertainty::distribution::{Distribution, MomentFamily};
use kinrel::uncertainty::johnson::{Johnson, JohnsonKind};
use kinrel::uncertainty::maxent::MaxEntropy;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Composite Simpson's rule of g over [a, b] with n (even) intervals — independent of the
/// library's quadrature.
fn simpson(g: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = g(a) + g(b);
    for i in 1..n {
        let x = a + h * i as f64;
        s += if i % 2 == 1 { 4.0 * g(x) } else { 2.0 * g(x) };
    }
    s * h / 3.0
}

/// Simpson over consecutive breakpoints (kinks and ends), n intervals per piece.
fn simpson_pieces(g: impl Fn(f64) -> f64 + Copy, points: &[f64], n: usize) -> f64 {
    points.windows(2).filter(|p| p[1] > p[0]).map(|p| simpson(g, p[0], p[1], n)).sum()
}

/// The families under test, each with the breakpoints of its density for integration (the
/// support ends, or x(±14) in the normal space for unbounded sides, and the kinks).
fn families() -> Vec<(Distribution, Vec<f64>)> {
    let sl_skew = 1.0;
    let sl_kurt = lognormal_kurtosis_for_skewness(sl_skew);
    let list = vec![
        (Distribution::normal(1.0, 2.0).unwrap(), vec![]),
        (Distribution::uniform(-1.0, 3.0).unwrap(), vec![]),
        (Distribution::triangular(0.0, 1.0, 4.0).unwrap(), vec![1.0]),
        (Distribution::triangular(0.0, 0.0, 2.0).unwrap(), vec![]),
        (Distribution::trapezoidal(0.0, 1.0, 2.0, 4.0).unwrap(), vec![1.0, 2.0]),
        (Distribution::truncated_normal(1.0, 2.0, 0.0, 3.0).unwrap(), vec![]),
        (Distribution::truncated_normal(0.0, 1.0, 0.5, f64::INFINITY).unwrap(), vec![]),
        (Distribution::from_moments(0.0, 0.5, 0.45, 4.36, MomentFamily::Johnson).unwrap(), vec![]),
        (Distribution::from_moments(1.0, 2.0, 0.5, 2.5, MomentFamily::Johnson).unwrap(), vec![]),
        (Distribution::from_moments(0.0, 1.0, -1.0, 3.0, MomentFamily::Johnson).unwrap(), vec![]),
        (Distribution::from_moments(3.0, 0.2, sl_skew, sl_kurt, MomentFamily::Johnson).unwrap(), vec![]),
        (Distribution::from_moments(2.0, 0.5, -0.8607, 4.0731, MomentFamily::MaxEntropy).unwrap(), vec![]),
        (Distribution::from_moments(0.0, 1.0, 0.5, 2.5, MomentFamily::MaxEntropy).unwrap(), vec![]),
    ];
    list.into_iter()
        .map(|(d, kinks)| {
            let (lo, hi) = d.support();
            let lo = if lo.is_finite() { lo } else { d.from_standard_normal(-14.0) };
            let hi = if hi.is_finite() { hi } else { d.from_standard_normal(14.0) };
            let mut pts = vec![lo];
            pts.extend(kinks);
            pts.push(hi);
            (d, pts)
        })
        .collect()
}

/// Kurtosis on the lognormal line for a skewness s (Johnson 1949): ω from (ω − 1)(ω + 2)² = s²
/// by bisection, kurtosis ω⁴ + 2ω³ + 3ω² − 3.
fn lognormal_kurtosis_for_skewness(s: f64) -> f64 {
    let (mut lo, mut hi) = (1.0, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (mid - 1.0) * (mid + 2.0) * (mid + 2.0) < s * s {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let w = 0.5 * (lo + hi);
    w.powi(4) + 2.0 * w.powi(3) + 3.0 * w * w - 3.0
}

// Max-entropy on standardized (0, 1, 0, 3) is the standard normal: λ = (ln√(2π), 0, ½, 0, 0)
// (closed form), to 1e-8.
#[test]
fn maxent_normal_moments_give_the_normal() {
    let m = MaxEntropy::fit(0.0, 1.0, 0.0, 3.0).unwrap();
    let want = [0.5 * (2.0 * std::f64::consts::PI).ln(), 0.0, 0.5, 0.0, 0.0];
    for (got, want) in m.lambdas().iter().zip(want) {
        assert!((got - want).abs() < 1e-8, "λ = {:?}", m.lambdas());
    }
}

// SOFM paper §4 step 3: on the standardized moments (0, 1, −0.8607, 4.0731) the multipliers are
// λ0..λ4 = 0.8815, −0.4986, 0.5391, 0.1964, 0.0263 (printed there in reverse order, λ4 first,
// with λ0 as 0.8816), ±1e-4 (the printed 4 decimals).
#[test]
fn maxent_reproduces_sofm_paper_multipliers() {
    let m = MaxEntropy::fit(0.0, 1.0, -0.8607, 4.0731).unwrap();
    let want = [0.8815, -0.4986, 0.5391, 0.1964, 0.0263];
    for (k, (got, want)) in m.lambdas().iter().zip(want).enumerate() {
        assert!((got - want).abs() <= 1e-4 + 1e-12, "λ{k} = {got}, paper {want}");
    }
}

// A non-normal closed form: f(w) ∝ exp(−a w⁴) with unit variance has a = (Γ(3/4)/Γ(1/4))²,
// kurtosis Γ(5/4)Γ(1/4)/Γ(3/4)² and λ0 = ln(2Γ(5/4) a^{−1/4}) (Gamma values to 17 digits:
// Γ(1/4) = 3.6256099082219083, Γ(3/4) = 1.2254167024651776); the fit on those moments returns
// λ = (λ0, 0, 0, 0, a) to 1e-8.
#[test]
fn maxent_recovers_a_pure_quartic_exponent() {
    let (g14, g34) = (3.625_609_908_221_908_f64, 1.225_416_702_465_177_7_f64);
    let g54 = g14 / 4.0;
    let a = (g34 / g14).powi(2);
    let kurtosis = g54 * g14 / (g34 * g34);
    let lambda0 = (2.0 * g54 * a.powf(-0.25)).ln();
    let m = MaxEntropy::fit(0.0, 1.0, 0.0, kurtosis).unwrap();
    let want = [lambda0, 0.0, 0.0, 0.0, a];
    for (k, (got, want)) in m.lambdas().iter().zip(want).enumerate() {
        assert!((got - want).abs() < 1e-8, "λ{k} = {got}, closed form {want}");
    }
}

// The max-entropy fit meets its four moments (targets, absolute 1e-9 on skewness and kurtosis,
// relative 1e-9 on σ), on the fitted density's own central moments in physical units.
#[test]
fn maxent_fits_reproduce_their_moments() {
    for (mean, std, s, k) in
        [(2.0, 0.5, -0.8607, 4.0731), (-1.0, 3.0, 0.0, 2.0), (0.0, 1.0, 1.0, 4.0), (5.0, 0.1, 0.0, 1.8)]
    {
        let m = MaxEntropy::fit(mean, std, s, k).unwrap();
        let c = m.central_moments();
        assert!((m.mean() - mean).abs() < 1e-9 * std);
        assert!((c[2].sqrt() / std - 1.0).abs() < 1e-9);
        assert!((c[3] / c[2].powf(1.5) - s).abs() < 1e-9);
        assert!((c[4] / (c[2] * c[2]) - k).abs() < 1e-9);
    }
}

// At zero skewness no maximum-entropy density has kurtosis above 3 (Junk 2000); next to that
// half-line (skewness 0.01, kurtosis 10) the solution's outlying packet lies beyond the ±120 σ
// range; on the two-point boundary kurtosis = 1 + skewness² no density exists, and just above it
// (excess 1e-4) the peaks are narrower than the grid resolves. All fail and say to use Johnson.
#[test]
fn maxent_refuses_unreachable_moments() {
    for (s, k) in [(0.0, 3.5), (0.01, 10.0), (2.0, 5.0), (1.0, 2.0001)] {
        let err = MaxEntropy::fit(0.0, 1.0, s, k).unwrap_err().to_string();
        assert!(err.contains("Johnson") && err.contains("skewness"), "{err}");
    }
}

// Strongly skewed, heavy-tailed moments have bimodal max-entropy densities (a small packet of
// mass far in the tail): the SOFM arm's ε² at point A (−4.3, 50.9), the SOFM clearance
// (0.45, 4.36) and two more. Reference: an independent fit (quasi-Newton then Newton on the
// dual, trapezoidal rule with step 5e-4 on [−150, 150], in double precision; P(W ≤ 0.5) by
// Simpson's rule on the same grid), which gives λ0..λ4 and P(W ≤ 0.5) below; tolerance 1e-9 on
// λ (the reference's λ0 carries its grid's 1e-11) and on the cdf.
#[test]
fn maxent_finds_bimodal_solutions() {
    let cases = [
        (
            -4.3,
            50.9,
            [
                0.695_051_266_243_243_6,
                -0.287_895_139_080_713,
                0.797_463_046_077_269_4,
                0.124_402_760_289_455_67,
                0.004_960_066_383_003_141,
            ],
            0.710_471_910_586_02,
        ),
        (
            0.45,
            4.36,
            [
                0.899_822_275_132_719_3,
                0.176_463_000_074_293_86,
                0.524_462_044_603_543,
                -0.059_920_853_091_259_37,
                0.001_833_088_444_157_932_5,
            ],
            0.710_546_309_054_53,
        ),
        (
            -2.0,
            15.0,
            [
                0.772_369_826_928_618_6,
                -0.366_482_582_195_347_3,
                0.694_199_215_811_015_7,
                0.143_043_693_020_792_28,
                0.007_831_062_108_378_703,
            ],
            0.687_854_790_674_15,
        ),
        (
            1.2,
            6.0,
            [
                0.819_619_280_604_376_7,
                0.483_909_664_120_997_9,
                0.638_719_040_777_153_7,
                -0.187_904_406_934_270_32,
                0.016_625_740_975_377_73,
            ],
            0.749_965_514_450_49,
        ),
    ];
    for (s, k, want, cdf) in cases {
        let m = MaxEntropy::fit(0.0, 1.0, s, k).unwrap();
        for (i, (got, want)) in m.lambdas().iter().zip(want).enumerate() {
            assert!((got - want).abs() < 1e-9, "({s}, {k}): λ{i} = {got}, reference {want}");
        }
        assert!((m.cdf(0.5) - cdf).abs() < 1e-9, "({s}, {k}): F(0.5) = {}, reference {cdf}", m.cdf(0.5));
        let c = m.central_moments();
        assert!((c[3] / c[2].powf(1.5) - s).abs() < 1e-9 && (c[4] / (c[2] * c[2]) - k).abs() < 1e-9 * k);
    }
}

// Small skewness at kurtosis 3: the density is a perturbed normal, log f = −w²/2 + (s/6)(w³ − 3w)
// + O(s²) (Edgeworth to first order), so λ1 = s/2, λ2 = 1/2, λ3 = −s/6, λ4 = O(s²); tolerance
// 10 s² on each. (These once failed: the range check demanded λ4 ≥ |λ3|/240.) A packet at ≈ 50 σ
// (skewness 1.5, kurtosis 73.25) fits too; both meet their moments to 1e-9.
#[test]
fn maxent_near_normal_and_far_packets() {
    for s in [1e-3, 1e-4, -1e-3] {
        let l = MaxEntropy::fit(0.0, 1.0, s, 3.0).unwrap().lambdas();
        let want = [s / 2.0, 0.5, -s / 6.0, 0.0];
        for (k, (got, want)) in l[1..].iter().zip(want).enumerate() {
            assert!((got - want).abs() <= 10.0 * s * s, "s = {s}: λ{} = {got}, first order {want}", k + 1);
        }
    }
    for (s, k) in [(1e-3, 3.0), (1.5, 73.25)] {
        let c = MaxEntropy::fit(0.0, 1.0, s, k).unwrap().central_moments();
        assert!((c[3] / c[2].powf(1.5) - s).abs() < 1e-9 && (c[4] / (c[2] * c[2]) - k).abs() < 1e-9 * k, "({s}, {k})");
    }
}

/// Johnson fit and its four moments.
fn fit(mean: f64, std: f64, s: f64, k: f64) -> (Johnson, (f64, f64, f64, f64)) {
    let j = Johnson::fit(mean, std, s, k).unwrap();
    (j, j.moments4())
}

fn assert_moments(got: (f64, f64, f64, f64), mean: f64, std: f64, s: f64, k: f64) {
    assert!((got.0 - mean).abs() <= 1e-8 * std, "mean {} vs {mean}", got.0);
    assert!((got.1 / std - 1.0).abs() <= 1e-8, "σ {} vs {std}", got.1);
    assert!((got.2 - s).abs() <= 1e-8, "skewness {} vs {s}", got.2);
    assert!((got.3 - k).abs() <= 1e-8, "kurtosis {} vs {k}", got.3);
}

// Johnson SU: the SOFM clearance (mean 0, σ 0.5, skewness 0.45, kurtosis 4.36) is SU (CONVENTIONS;
// it lies above the lognormal line, whose kurtosis at skewness 0.45 is 3.36); the fit's
// closed-form moments meet the targets to 1e-8, and so do those of its mirror image.
#[test]
fn johnson_su_fit() {
    let (j, m) = fit(0.0, 0.5, 0.45, 4.36);
    assert_eq!(j.kind(), JohnsonKind::SU);
    assert_moments(m, 0.0, 0.5, 0.45, 4.36);
    let (j, m) = fit(10.0, 2.0, -1.2, 9.0);
    assert_eq!(j.kind(), JohnsonKind::SU);
    assert_moments(m, 10.0, 2.0, -1.2, 9.0);
    let (j, m) = fit(0.0, 1.0, 0.0, 6.0);
    assert_eq!(j.kind(), JohnsonKind::SU);
    assert_moments(m, 0.0, 1.0, 0.0, 6.0);
}

// Johnson SB below the lognormal line and above the two-point boundary; moments by quadrature
// meet the targets to 1e-8 (both signs of skewness, symmetric, and near the boundary).
#[test]
fn johnson_sb_fit() {
    for (mean, std, s, k) in
        [(1.0, 2.0, 0.5, 2.5), (0.0, 1.0, -1.0, 3.0), (0.0, 1.0, 0.0, 2.0), (0.0, 0.5, 0.5, 1.3), (0.0, 1.0, 2.0, 6.0)]
    {
        let (j, m) = fit(mean, std, s, k);
        assert_eq!(j.kind(), JohnsonKind::SB, "({s}, {k})");
        assert_moments(m, mean, std, s, k);
        let (lo, hi) = j.support();
        assert!(lo.is_finite() && hi.is_finite() && lo < hi);
    }
}

// Johnson SB with negative skewness next to the lognormal line (within 15 % to 0.5 % of the way
// from the boundary): the fit is the mirror image of the positive-skewness one, whose y is next
// to 1, and must not lose its moments there. Reference: the moments of x(z) by composite
// Simpson's rule over z ∈ [−14, 14] (step 5e-4, independent of the library's quadrature), to
// 1e-7 (mean and σ relative to σ; skewness and kurtosis absolute). The library's own moments meet
// 1e-8. Among them the case (−2.5, 15.4188…) that once lost its moments to rounding.
#[test]
fn johnson_sb_negative_skewness_near_the_lognormal_line() {
    let simpson_moments = |j: &Johnson| {
        let (n, a, b) = (56_000, -14.0_f64, 14.0_f64);
        let h = (b - a) / f64::from(n);
        let weight = |i: i32| {
            if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            }
        };
        let integral =
            |f: &dyn Fn(f64) -> f64| (0..=n).map(|i| weight(i) * f(a + h * f64::from(i))).sum::<f64>() * h / 3.0;
        let phi = |z: f64| (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let mean = integral(&|z| phi(z) * j.x_of_z(z));
        let central = |k: i32| integral(&|z| phi(z) * (j.x_of_z(z) - mean).powi(k));
        let var = central(2);
        (mean, var.sqrt(), central(3) / var.powf(1.5), central(4) / (var * var))
    };
    let mut cases = vec![(-2.5, 15.418802590973694)];
    for s in [0.5, 1.0, 2.0, 3.0] {
        let line = lognormal_kurtosis_for_skewness(s);
        for fraction in [0.85, 0.95, 0.995] {
            cases.push((-s, 1.0 + s * s + fraction * (line - 1.0 - s * s)));
        }
    }
    for (s, k) in cases {
        let (j, m) = fit(0.0, 1.0, s, k);
        assert_eq!(j.kind(), JohnsonKind::SB, "({s}, {k})");
        assert_moments(m, 0.0, 1.0, s, k);
        let (mean, sd, skew, kurt) = simpson_moments(&j);
        assert!(mean.abs() <= 1e-7 && (sd - 1.0).abs() <= 1e-7, "({s}, {k}): mean {mean}, σ {sd}");
        assert!((skew - s).abs() <= 1e-7 && (kurt - k).abs() <= 1e-7, "({s}, {k}): {skew}, {kurt}");
    }
}

// Johnson SL exactly on the lognormal line (kurtosis from the skewness by bisection in this file):
// type SL, moments to 1e-8, support bounded on the side opposite the skewness.
#[test]
fn johnson_sl_fit() {
    for s in [0.3, 1.0, -2.0] {
        let k = lognormal_kurtosis_for_skewness(s);
        let (j, m) = fit(1.0, 0.5, s, k);
        assert_eq!(j.kind(), JohnsonKind::SL, "skewness {s}");
        assert_moments(m, 1.0, 0.5, s, k);
        let (lo, hi) = j.support();
        assert_eq!(lo.is_finite(), s > 0.0);
        assert_eq!(hi.is_finite(), s < 0.0);
    }
}

// The normal limit: (0, 3) is fitted by the normal itself (x = mean + σ z exactly).
#[test]
fn johnson_normal_limit() {
    let (j, m) = fit(2.0, 3.0, 0.0, 3.0);
    assert_eq!(j.kind(), JohnsonKind::Normal);
    assert_moments(m, 2.0, 3.0, 0.0, 3.0);
    assert_eq!(j.x_of_z(1.5), 2.0 + 3.0 * 1.5);
    // Just off the normal point the SU/SB fits take over and still meet the targets.
    let (j, m) = fit(0.0, 1.0, 0.0, 3.01);
    assert_eq!(j.kind(), JohnsonKind::SU);
    assert_moments(m, 0.0, 1.0, 0.0, 3.01);
    let (j, m) = fit(0.0, 1.0, 0.0, 2.99);
    assert_eq!(j.kind(), JohnsonKind::SB);
    assert_moments(m, 0.0, 1.0, 0.0, 2.99);
}

// Every family: central moments μ_2..μ_8 against composite Simpson integration of its pdf
// (2 × 10⁵ intervals per piece, independent of the library's quadrature), relative 1e-7 on even
// orders and 1e-7·σ^k absolute on odd orders; the pdf integrates to 1 within 1e-9.
#[test]
fn central_moments_match_integrated_pdf() {
    for (d, pts) in families() {
        let n = 200_000;
        let total = simpson_pieces(|x| d.pdf(x), &pts, n);
        assert!((total - 1.0).abs() < 1e-9, "{}: ∫pdf = {total}", d.name());
        let mean = simpson_pieces(|x| x * d.pdf(x), &pts, n);
        assert!((mean - d.mean()).abs() < 1e-9 * d.std(), "{}: mean {mean} vs {}", d.name(), d.mean());
        let c = d.central_moments();
        let sd = c[2].sqrt();
        assert!((sd / d.std() - 1.0).abs() < 1e-9, "{}", d.name());
        for k in 2..=8 {
            let want = simpson_pieces(|x| (x - mean).powi(k) * d.pdf(x), &pts, n);
            let got = c[k as usize];
            let tol = if k % 2 == 0 { 1e-7 * want.abs() } else { 1e-7 * sd.powi(k) };
            assert!((got - want).abs() <= tol, "{}: μ{k} = {got:e}, integrated {want:e}", d.name());
        }
    }
}

// Every family: cdf(quantile(p)) = p and sf(quantile_upper(q)) = q over p, q = 1e-12 … 0.5
// (relative 1e-9, plus f(x)·4ε|x|/p for the rounding of x near a bounded end), and cdf + sf = 1
// (1e-14).
#[test]
fn quantiles_invert_cdf_and_sf() {
    for (d, _) in families() {
        for e in 0..=24 {
            let p = 0.5 * 10f64.powf(-0.5 * f64::from(e));
            // Allowance for x itself: rounding x to double moves the probability by f(x)·ulp(x).
            let rounding = |x: f64| 4.0 * f64::EPSILON * x.abs().max(1.0) * d.pdf(x) / p;
            let x = d.quantile(p);
            let tol = 1e-9 + rounding(x);
            assert!(((d.cdf(x) - p) / p).abs() < tol, "{}: cdf(quantile({p:e})) = {:e}", d.name(), d.cdf(x));
            let y = d.quantile_upper(p);
            let tol = 1e-9 + rounding(y);
            assert!(((d.sf(y) - p) / p).abs() < tol, "{}: sf(quantile_upper({p:e})) = {:e}", d.name(), d.sf(y));
            assert!((d.cdf(x) + d.sf(x) - 1.0).abs() < 1e-14);
        }
        assert!(d.quantile(1.5).is_nan() && d.quantile(f64::NAN).is_nan());
    }
}

// Every family: x(u) then u(x) returns u for u in [−5, 5] (absolute 1e-8), and dx/du agrees with
// a central finite difference of x(u) (h = 1e-5, relative 1e-6, error O(h²), plus 2ε|x|/h for
// the rounding of x).
#[test]
fn standard_normal_round_trip_and_derivative() {
    for (d, _) in families() {
        for i in -20..=20 {
            let u = 0.25 * f64::from(i);
            let x = d.from_standard_normal(u);
            let back = d.to_standard_normal(x);
            assert!((back - u).abs() < 1e-8, "{}: u = {u} → x = {x} → {back}", d.name());
            let h = 1e-5;
            let fd = (d.from_standard_normal(u + h) - d.from_standard_normal(u - h)) / (2.0 * h);
            let an = d.dx_du(u);
            // The difference quotient also carries the rounding of x: 2ε|x|/h.
            let tol = 1e-6 * fd.abs() + 2.0 * f64::EPSILON * (x.abs() + 1.0) / h;
            assert!((an - fd).abs() < tol, "{}: dx/du at {u} = {an}, fd {fd}", d.name());
        }
    }
}

// Truncated normal against closed forms: the half-normal (N(0,1) on [0, ∞)) has mean √(2/π)
// and variance 1 − 2/π; N(1, 2²) on [0, 3] has mean μ + σ(φ(a) − φ(b))/Z and variance
// σ²[1 + (aφ(a) − bφ(b))/Z − ((φ(a) − φ(b))/Z)²] (Johnson, Kotz & Balakrishnan 1994, §10.1),
// relative 1e-12; the far tail [8, ∞) keeps its mass Q(8) ≈ 6.2e-16 (cdf relative 1e-12).
#[test]
fn truncated_normal_closed_forms() {
    let pi = std::f64::consts::PI;
    let d = Distribution::truncated_normal(0.0, 1.0, 0.0, f64::INFINITY).unwrap();
    assert!((d.mean() / (2.0 / pi).sqrt() - 1.0).abs() < 1e-12);
    assert!((d.std().powi(2) / (1.0 - 2.0 / pi) - 1.0).abs() < 1e-12);
    let (mu, s, lo, hi) = (1.0, 2.0, 0.0, 3.0);
    let (a, b) = ((lo - mu) / s, (hi - mu) / s);
    let z = norm_cdf(b) - norm_cdf(a);
    let r = (norm_pdf(a) - norm_pdf(b)) / z;
    let var = s * s * (1.0 + (a * norm_pdf(a) - b * norm_pdf(b)) / z - r * r);
    let d = Distribution::truncated_normal(mu, s, lo, hi).unwrap();
    assert!((d.mean() / (mu + s * r) - 1.0).abs() < 1e-12);
    assert!((d.std().powi(2) / var - 1.0).abs() < 1e-12);
    // cdf at the parent's mean: (Φ(0) − Φ(a))/Z.
    assert!((d.cdf(mu) / ((0.5 - norm_cdf(a)) / z) - 1.0).abs() < 1e-12);
    let tail = Distribution::truncated_normal(0.0, 1.0, 8.0, f64::INFINITY).unwrap();
    let x = 8.5;
    let want = norm_sf(x) / norm_sf(8.0);
    assert!((tail.sf(x) / want - 1.0).abs() < 1e-12);
    assert!(tail.mean() > 8.0 && tail.mean() < 8.2);
}

/// Sample moments (mean, σ, skewness, kurtosis) of n draws and their standard errors from the
/// spread of 100 batch estimates (batch means of independent batches; SE = sd/√100).
fn sample_moments(d: &Distribution, n: usize, seed: u64) -> ([f64; 4], [f64; 4]) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let xs: Vec<f64> = (0..n).map(|_| d.sample(&mut rng)).collect();
    let moments = |v: &[f64]| -> [f64; 4] {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let c = |k: i32| v.iter().map(|x| (x - m).powi(k)).sum::<f64>() / v.len() as f64;
        let (c2, c3, c4) = (c(2), c(3), c(4));
        [m, c2.sqrt(), c3 / c2.powf(1.5), c4 / (c2 * c2)]
    };
    let all = moments(&xs);
    let batches: Vec<[f64; 4]> = xs.chunks(n / 100).map(moments).collect();
    let se: [f64; 4] = std::array::from_fn(|i| {
        let mean = batches.iter().map(|b| b[i]).sum::<f64>() / batches.len() as f64;
        let var = batches.iter().map(|b| (b[i] - mean).powi(2)).sum::<f64>() / (batches.len() - 1) as f64;
        (var / batches.len() as f64).sqrt()
    });
    (all, se)
}

// Johnson sampling (SU: SOFM clearance; SB; SL): 10⁶ draws with a fixed seed reproduce mean, σ,
// skewness and kurtosis within 4 standard errors (batch-estimated; for the SU of σ 0.5 they are
// 4.8e-4, 4.6e-4, 5.2e-3, 2.5e-2, for the SB 1.8e-3, 1.2e-3, 1.4e-3, 3.0e-3, for the SL 2.1e-4,
// 1.9e-4, 5.4e-3, 3.6e-2) plus the O(1/n) bias of the skewness and kurtosis estimators (≤ 1e-4).
#[test]
fn johnson_sampling_reproduces_moments() {
    let cases = [(0.0, 0.5, 0.45, 4.36), (1.0, 2.0, 0.5, 2.5), (3.0, 0.2, 1.0, lognormal_kurtosis_for_skewness(1.0))];
    for (i, (mean, std, s, k)) in cases.into_iter().enumerate() {
        let d = Distribution::from_moments(mean, std, s, k, MomentFamily::Johnson).unwrap();
        let (got, se) = sample_moments(&d, 1_000_000, 17 + i as u64);
        for (j, want) in [mean, std, s, k].into_iter().enumerate() {
            assert!(
                (got[j] - want).abs() <= 4.0 * se[j] + 1e-4,
                "{} moment {j}: {} vs {want} (SE {})",
                d.name(),
                got[j],
                se[j]
            );
        }
    }
}

// Max-entropy sampling (exact rejection): 10⁶ draws of the SOFM density reproduce its mean, σ,
// skewness and kurtosis within 4 batch-estimated standard errors (5.3e-4, 4.2e-4, 2.6e-3, 8.9e-3)
// plus 1e-4 estimator bias.
#[test]
fn maxent_sampling_reproduces_moments() {
    let (mean, std, s, k) = (2.0, 0.5, -0.8607, 4.0731);
    let d = Distribution::from_moments(mean, std, s, k, MomentFamily::MaxEntropy).unwrap();
    let (got, se) = sample_moments(&d, 1_000_000, 5);
    for (j, want) in [mean, std, s, k].into_iter().enumerate() {
        assert!((got[j] - want).abs() <= 4.0 * se[j] + 1e-4, "moment {j}: {} vs {want} (SE {})", got[j], se[j]);
    }
}

// The other families' samplers: 2 × 10⁵ draws reproduce each family's own mean and σ within 4
// standard errors (batch-estimated).
#[test]
fn other_samplers_reproduce_mean_and_std() {
    for (i, (d, _)) in families().into_iter().enumerate() {
        let (got, se) = sample_moments(&d, 200_000, 100 + i as u64);
        assert!((got[0] - d.mean()).abs() <= 4.0 * se[0], "{}: mean {} vs {}", d.name(), got[0], d.mean());
        assert!((got[1] - d.std()).abs() <= 4.0 * se[1], "{}: σ {} vs {}", d.name(), got[1], d.std());
    }
}

// Truncated normals of small mass use tail samplers (uniform or exponential proposals): 2 × 10⁵
// draws reproduce the closed-form mean and σ within 4 batch-estimated standard errors, and stay
// inside the interval.
#[test]
fn truncated_normal_tail_samplers() {
    for (i, (lo, hi)) in
        [(2.0, 3.0), (8.0, f64::INFINITY), (-3.0, -2.5), (-0.2, 0.3), (1.5, 1.6), (3.0, 30.0)].into_iter().enumerate()
    {
        let d = Distribution::truncated_normal(1.0, 2.0, 1.0 + 2.0 * lo, 1.0 + 2.0 * hi).unwrap();
        let (got, se) = sample_moments(&d, 200_000, 300 + i as u64);
        assert!((got[0] - d.mean()).abs() <= 4.0 * se[0], "[{lo}, {hi}]: mean {} vs {}", got[0], d.mean());
        assert!((got[1] - d.std()).abs() <= 4.0 * se[1], "[{lo}, {hi}]: σ {} vs {}", got[1], d.std());
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (a, b) = d.support();
        assert!((0..10_000).all(|_| {
            let x = d.sample(&mut rng);
            x >= a && x <= b
        }));
    }
}

// The ziggurat normal: 10⁶ draws; mean 0 (SE 1e-3), variance 1 (SE √2e-3), kurtosis 3 (SE
// √24e-3), and the empirical cdf at −3.7 (inside the ziggurat's tail beyond R = 3.654), −2, −0.5,
// 0, 1 within 4 binomial standard errors √(p(1 − p)/n). Same seed, same stream.
#[test]
fn ziggurat_normal_is_standard_normal() {
    let n = 1_000_000;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let z: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
    let nf = f64::from(n);
    let m = z.iter().sum::<f64>() / nf;
    let v = z.iter().map(|x| (x - m).powi(2)).sum::<f64>() / nf;
    let k = z.iter().map(|x| (x - m).powi(4)).sum::<f64>() / nf / (v * v);
    assert!(m.abs() < 4.0 * 1e-3);
    assert!((v - 1.0).abs() < 4.0 * (2.0 / nf).sqrt());
    assert!((k - 3.0).abs() < 4.0 * (24.0 / nf).sqrt());
    for x in [-3.7, -2.0, -0.5, 0.0, 1.0] {
        let p = norm_cdf(x);
        let emp = z.iter().filter(|&&zi| zi <= x).count() as f64 / nf;
        assert!((emp - p).abs() < 4.0 * (p * (1.0 - p) / nf).sqrt(), "F({x}): {emp} vs {p}");
    }
    let mut again = ChaCha8Rng::seed_from_u64(7);
    assert!((0..1000).all(|i| standard_normal(&mut again) == z[i]));
}

// The block ziggurat (bulk draws, rejected candidates finished afterwards): 10⁶ draws in blocks
// of 4096 from a Monte Carlo chunk stream; the same references and 4-standard-error tolerances
// as the single-draw test above (mean, variance, kurtosis, the cdf at five points including the
// tail beyond R), and the same bits from the same stream.
#[test]
fn block_ziggurat_normal_is_standard_normal() {
    let n = 1_000_000usize;
    let mut z = vec![0.0; n];
    let mut rng = kinrel::random::Stream::new(11, 3);
    for part in z.chunks_mut(4096) {
        standard_normal_block(&mut rng, part);
    }
    let nf = n as f64;
    let m = z.iter().sum::<f64>() / nf;
    let v = z.iter().map(|x| (x - m).powi(2)).sum::<f64>() / nf;
    let k = z.iter().map(|x| (x - m).powi(4)).sum::<f64>() / nf / (v * v);
    assert!(m.abs() < 4.0 * 1e-3, "mean {m}");
    assert!((v - 1.0).abs() < 4.0 * (2.0 / nf).sqrt(), "variance {v}");
    assert!((k - 3.0).abs() < 4.0 * (24.0 / nf).sqrt(), "kurtosis {k}");
    for x in [-3.7, -2.0, -0.5, 0.0, 1.0] {
        let p = norm_cdf(x);
        let emp = z.iter().filter(|&&zi| zi <= x).count() as f64 / nf;
        assert!((emp - p).abs() < 4.0 * (p * (1.0 - p) / nf).sqrt(), "F({x}): {emp} vs {p}");
    }
    let mut again = vec![0.0; 4096];
    standard_normal_block(&mut kinrel::random::Stream::new(11, 3), &mut again);
    assert_eq!(again.as_slice(), &z[..4096]);
}

// Bad input: each error names the problem.
#[test]
fn bad_input_is_refused_with_a_reason() {
    let msg = |r: kinrel::Result<Distribution>| r.unwrap_err().to_string();
    let e = msg(Distribution::from_moments(0.0, 1.0, 1.0, 1.5, MomentFamily::Johnson));
    assert!(e.contains("1 + skewness²"), "{e}");
    let e = msg(Distribution::from_moments(0.0, 1.0, 1.0, 1.5, MomentFamily::MaxEntropy));
    assert!(e.contains("1 + skewness²"), "{e}");
    let e = msg(Distribution::from_moments(0.0, 1.0, 1.0, 2.0, MomentFamily::Johnson));
    assert!(e.contains("two-point"), "{e}");
    let e = msg(Distribution::from_moments(0.0, 0.0, 0.0, 3.0, MomentFamily::Johnson));
    assert!(e.contains("standard deviation") && e.contains("> 0"), "{e}");
    let e = msg(Distribution::from_moments(f64::NAN, 1.0, 0.0, 3.0, MomentFamily::Johnson));
    assert!(e.contains("finite"), "{e}");
    let e = msg(Distribution::normal(0.0, -1.0));
    assert!(e.contains("> 0"), "{e}");
    let e = msg(Distribution::normal(f64::INFINITY, 1.0));
    assert!(e.contains("finite"), "{e}");
    let e = msg(Distribution::uniform(2.0, 1.0));
    assert!(e.contains("lo < hi"), "{e}");
    let e = msg(Distribution::uniform(f64::NAN, 1.0));
    assert!(e.contains("finite"), "{e}");
    let e = msg(Distribution::triangular(0.0, 3.0, 2.0));
    assert!(e.contains("mode"), "{e}");
    let e = msg(Distribution::trapezoidal(0.0, 2.0, 1.0, 3.0));
    assert!(e.contains("a ≤ b ≤ c ≤ d"), "{e}");
    let e = msg(Distribution::truncated_normal(0.0, 1.0, 1.0, 1.0));
    assert!(e.contains("lo < hi"), "{e}");
    let e = msg(Distribution::truncated_normal(0.0, 1.0, 40.0, 50.0));
    assert!(e.contains("probability"), "{e}");
    let e = msg(Distribution::truncated_normal(0.0, 1.0, f64::NAN, 1.0));
    assert!(e.contains("numbers"), "{e}");
}

// Johnson parameters given directly are validated, and the cached mean/σ equal the closed forms
// (SU with γ = 0: mean ξ, σ = λ√(½(ω − 1)(ω + 1)), ω = e^{1/δ²}).
#[test]
fn johnson_new_validates() {
    assert!(Johnson::new(JohnsonKind::SU, 0.0, 0.0, 0.0, 1.0).unwrap_err().to_string().contains("δ"));
    assert!(Johnson::new(JohnsonKind::SB, 0.0, 1.0, 0.0, -1.0).unwrap_err().to_string().contains("λ"));
    assert!(Johnson::new(JohnsonKind::SL, 0.0, 1.0, 0.0, 2.0).unwrap_err().to_string().contains("λ = 1"));
    assert!(Johnson::new(JohnsonKind::SU, f64::NAN, 1.0, 0.0, 1.0).unwrap_err().to_string().contains("finite"));
    let j = Johnson::new(JohnsonKind::SU, 0.0, 2.0, 1.5, 3.0).unwrap();
    let omega = (0.25f64).exp();
    assert!((j.mean() - 1.5).abs() < 1e-15);
    assert!((j.std() / (3.0 * (0.5 * (omega - 1.0) * (omega + 1.0)).sqrt()) - 1.0).abs() < 1e-14);
}

// MomentFamily reads as "johnson" | "max-entropy" and defaults to Johnson.
#[test]
fn moment_family_serde_names() {
    #[derive(serde::Deserialize)]
    struct S {
        #[serde(default)]
        family: MomentFamily,
    }
    let s: S = toml::from_str("family = \"max-entropy\"").unwrap();
    assert_eq!(s.family, MomentFamily::MaxEntropy);
    let s: S = toml::from_str("family = \"johnson\"").unwrap();
    assert_eq!(s.family, MomentFamily::Johnson);
    let s: S = toml::from_str("").unwrap();
    assert_eq!(s.family, MomentFamily::Johnson);
    assert!(toml::from_str::<S>("family = \"pearson\"").is_err());
    assert_eq!(
        toml::to_string(&std::collections::BTreeMap::from([("f", MomentFamily::MaxEntropy)])).unwrap().trim(),
        "f = \"max-entropy\""
    );
}

// Max-entropy tails: sf and cdf keep relative accuracy far out (down to ~1e-12 and beyond)
// against adaptive integration of the same density written out here from its multipliers
// (Simpson on a fine grid in the tail), relative 1e-8.
#[test]
fn maxent_tails_are_relative_accurate() {
    let m = MaxEntropy::fit(0.0, 1.0, -0.8607, 4.0731).unwrap();
    let l = m.lambdas();
    let f = |w: f64| (-(l[0] + w * (l[1] + w * (l[2] + w * (l[3] + w * l[4]))))).exp();
    for p in [1e-3, 1e-6, 1e-9, 1e-12] {
        let x = m.quantile(p);
        let lower = simpson(f, x - 30.0, x, 400_000);
        assert!((m.cdf(x) / lower - 1.0).abs() < 1e-8, "cdf({x}) = {:e} vs {lower:e}", m.cdf(x));
        let y = m.quantile_upper(p);
        let upper = simpson(f, y, y + 30.0, 400_000);
        assert!((m.sf(y) / upper - 1.0).abs() < 1e-8, "sf({y}) = {:e} vs {upper:e}", m.sf(y));
    }
}
