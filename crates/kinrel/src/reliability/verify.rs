//! Methods that check themselves: an approximate method's failure probability (FOSM, FORM,
//! SORM, SOFM) set beside an unbiased estimate on a small budget — importance sampling on FORM's
//! design points, the cross-entropy adapted density where that cannot be believed, subset
//! simulation where neither can (`check_event` in the methods module) — and a verdict;
//! the fuzzy method's heuristic (DE) maxima set beside the certified maximum.
//!
//! The verdict is `agrees` when the method's `P_f` lies in the check's 95 % interval widened by
//! [`MARGIN`] at each end, `[(1 − MARGIN)·lo, (1 + MARGIN)·hi]`; `disagrees` otherwise, with the
//! ratio `P_f / P̂_f` and the factor by which `P_f` lies beyond the widened interval; `not
//! checked` when the check itself is not to be trusted (no failed sample, too few effective
//! samples) or failed, with the reason.
//!
//! Why a margin: the check's interval is a 95 % interval from its own variance estimate, which
//! on a small budget in the tail is itself uncertain (an importance-sampling variance is
//! estimated from a few dozen effective failed samples). Without a margin a correct method is
//! flagged at about 1 seed in 20 by chance alone, and more often where the stated interval is a
//! little too narrow; the 10 % margin keeps the verdict for errors the check can resolve (its
//! CoV is 0.05), and every approximation error the checks exist for is a factor, not percent
//! (FORM's series estimate 1.7× low at 1e-6 on the SOFM arm, SOFM's maximum-entropy tail
//! orders of magnitude low on the UR5).

/// Relative margin by which the check's 95 % interval is widened at each end before a method is
/// said to disagree with it (see the module's documentation).
pub const MARGIN: f64 = 0.1;

/// The verdict on an approximate result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Trust {
    /// The method's `P_f` is consistent with the check.
    Agrees,
    /// It is not: see the ratio.
    Disagrees,
    /// The check could not decide.
    NotChecked,
}

impl Trust {
    /// The verdict in words, as in results.
    pub fn name(self) -> &'static str {
        match self {
            Self::Agrees => "agrees",
            Self::Disagrees => "disagrees",
            Self::NotChecked => "not checked",
        }
    }
}

/// The `verification` block of an approximate result.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Verification {
    /// The checking method (`is-ce` or `subset`).
    pub method: String,
    /// The check's estimate (none when it failed).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pf: Option<f64>,
    /// Its 95 % interval.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pf_ci95: Option<[f64; 2]>,
    /// Its coefficient of variation.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub cov: Option<f64>,
    /// Earlier checks passed over, each with its reason (`is: …`).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Vec::is_empty"))]
    pub skipped: Vec<String>,
    /// Model evaluations of the check (those passed over included).
    pub evaluations: u64,
    /// The verdict.
    pub trust: Trust,
    /// `P_f(method) / P̂_f(check)`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub ratio: Option<f64>,
    /// The check's 95 % interval widened by [`MARGIN`]: the band a method's `P_f` must lie in.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub pf_band: Option<[f64; 2]>,
    /// When the method disagrees with a non-zero `P_f`: the factor (> 1) by which it lies beyond
    /// the band (`P_f` over the band's upper end, or its lower end over `P_f`).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub beyond_band: Option<f64>,
    /// The verdict in a sentence.
    pub message: String,
}

/// An unbiased estimate used as a check: its `P̂_f`, 95 % interval, CoV, evaluations, and why it
/// should not be believed, if it should not.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// The checking method's name.
    pub method: String,
    /// `P̂_f`.
    pub pf: f64,
    /// 95 % interval.
    pub pf_ci95: [f64; 2],
    /// Coefficient of variation.
    pub cov: f64,
    /// Model evaluations.
    pub evaluations: u64,
    /// A reason not to believe the check.
    pub warning: Option<String>,
    /// Earlier checks passed over, each with its reason.
    pub skipped: Vec<String>,
}

/// The verdict on a method's `pf` by `check`: `agrees` inside the check's 95 % interval widened
/// by [`MARGIN`], `disagrees` outside it (saying by how much), `not checked` when the check
/// warns or found no failure.
pub fn verdict(method: &str, pf: f64, check: &Check) -> Verification {
    let mut v = Verification {
        method: check.method.clone(),
        pf: Some(check.pf),
        pf_ci95: Some(check.pf_ci95),
        cov: Some(check.cov),
        skipped: check.skipped.clone(),
        evaluations: check.evaluations,
        trust: Trust::NotChecked,
        ratio: None,
        pf_band: None,
        beyond_band: None,
        message: String::new(),
    };
    if let Some(w) = &check.warning {
        v.message = format!("the check by {} is not conclusive: {w}", check.method);
        return v;
    }
    if check.pf.is_nan() || check.pf <= 0.0 {
        v.message = format!("the check by {} found no failure", check.method);
        return v;
    }
    let ratio = pf / check.pf;
    v.ratio = Some(ratio);
    let [lo, hi] = check.pf_ci95;
    let band = [(1.0 - MARGIN) * lo.min(check.pf), (1.0 + MARGIN) * hi.max(check.pf)];
    v.pf_band = Some(band);
    let interval = format!("95 % interval [{lo:.3e}, {hi:.3e}], ±{:.0} % margin", 100.0 * MARGIN);
    if (band[0]..=band[1]).contains(&pf) {
        v.trust = Trust::Agrees;
        v.message = format!("{method}'s Pf {pf:.4e} agrees with {}'s {:.4e} ({interval})", check.method, check.pf);
    } else {
        v.trust = Trust::Disagrees;
        let how = if pf > band[1] {
            let beyond = pf / band[1];
            v.beyond_band = Some(beyond);
            format!("{}× too high, {}× above the interval and margin", factor(ratio), factor(beyond))
        } else if pf > 0.0 {
            let beyond = band[0] / pf;
            v.beyond_band = Some(beyond);
            format!("{}× too low, {}× below the interval and margin", factor(1.0 / ratio), factor(beyond))
        } else {
            "0 where failures occur".to_owned()
        };
        v.message = format!(
            "{method}'s Pf {pf:.4e} disagrees with {}'s {:.4e} ({interval}): {how}; do not use it here",
            check.method, check.pf
        );
    }
    if !check.skipped.is_empty() {
        v.message.push_str(&format!(" (checked by {} because {})", check.method, check.skipped.join("; ")));
    }
    v
}

/// The verdict on a heuristic maximum (the fuzzy method's DE variants): its `e_α0` and `α_f`
/// against the certified maximum `e_α0`, its `α_f` and the rigorous upper bound. It `agrees`
/// when the heuristic `e_α0` is within 1e-6 (relative) of the certified one, else `disagrees`
/// with the ratio `e_α0(DE)/e_α0(certified)` (a heuristic maximum can only fall short).
pub fn verdict_maximum(method: &str, found: (f64, f64), certified: (f64, f64, f64), evaluations: u64) -> Verification {
    let (e, alpha) = found;
    let (ec, alpha_c, bound) = certified;
    let ratio = if ec > 0.0 { e / ec } else { 1.0 };
    let agrees = (ratio - 1.0).abs() <= 1e-6 || (e - ec).abs() <= 1e-12 * bound.abs().max(1.0);
    let message = if agrees {
        format!(
            "{method}'s e_α0 {e:.6e} and α_f {alpha:.6} agree with the certified maximum {ec:.6e} (bound {bound:.6e})"
        )
    } else {
        format!(
            "{method}'s e_α0 {e:.6e} is {:.3e} below the certified maximum {ec:.6e} (bound {bound:.6e}), and its α_f \
             {alpha:.6} against {alpha_c:.6}: the search missed the maximum; use the default optimizer",
            ec - e
        )
    };
    Verification {
        method: "certified".into(),
        pf: None,
        pf_ci95: None,
        cov: None,
        skipped: Vec::new(),
        evaluations,
        trust: if agrees { Trust::Agrees } else { Trust::Disagrees },
        ratio: Some(ratio),
        pf_band: None,
        beyond_band: None,
        message,
    }
}

/// The block of a check that could not run.
pub fn failed(method: &str, reason: &str) -> Verification {
    Verification {
        method: method.to_owned(),
        pf: None,
        pf_ci95: None,
        cov: None,
        skipped: Vec::new(),
        evaluations: 0,
        trust: Trust::NotChecked,
        ratio: None,
        pf_band: None,
        beyond_band: None,
        message: format!("the check by {method} failed: {reason}"),
    }
}

/// A factor for a message: three decimals, or three significant digits in scientific form from
/// 1e4 on (a tail estimate can be off by fifty orders of magnitude).
fn factor(x: f64) -> String {
    if x >= 1e4 { format!("{x:.3e}") } else { format!("{x:.3}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(pf: f64, lo: f64, hi: f64) -> Check {
        Check {
            method: "is".into(),
            pf,
            pf_ci95: [lo, hi],
            cov: 0.05,
            evaluations: 1,
            warning: None,
            skipped: Vec::new(),
        }
    }

    #[test]
    fn verdicts() {
        assert_eq!(verdict("form", 1.05e-6, &check(1e-6, 0.8e-6, 1.2e-6)).trust, Trust::Agrees);
        let v = verdict("form", 0.33e-3, &check(1e-3, 0.9e-3, 1.1e-3));
        assert_eq!(v.trust, Trust::Disagrees);
        assert!((v.ratio.unwrap() - 0.33).abs() < 1e-12 && v.message.contains("too low"), "{v:?}");
        let mut c = check(1e-3, 0.9e-3, 1.1e-3);
        c.warning = Some("few samples".into());
        assert_eq!(verdict("sofm", 1e-15, &c).trust, Trust::NotChecked);
    }

    // The margin: the interval [0.8, 1.2]e-6 widened by 10 % is [0.72, 1.32]e-6 (exact
    // arithmetic; tolerance 1e-12 relative on the stated factors).
    #[test]
    fn the_margin_widens_the_interval_and_the_verdict_says_by_how_much() {
        let c = check(1e-6, 0.8e-6, 1.2e-6);
        assert_eq!(verdict("fosm", 1.31e-6, &c).trust, Trust::Agrees);
        assert_eq!(verdict("fosm", 0.73e-6, &c).trust, Trust::Agrees);
        let v = verdict("fosm", 1.452e-6, &c);
        assert_eq!(v.trust, Trust::Disagrees);
        assert!((v.beyond_band.unwrap() - 1.1).abs() < 1e-12, "{v:?}");
        assert!(v.message.contains("1.100× above the interval and margin"), "{}", v.message);
        let v = verdict("form", 0.36e-6, &c);
        assert!((v.beyond_band.unwrap() - 2.0).abs() < 1e-12 && v.message.contains("2.778× too low"), "{v:?}");
        let v = verdict("sofm", 0.0, &c);
        assert_eq!((v.trust, v.beyond_band), (Trust::Disagrees, None));
        assert!(v.message.contains("0 where failures occur"), "{}", v.message);
    }
}
