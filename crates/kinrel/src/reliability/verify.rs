//! Methods that check themselves: an approximate method's failure probability (FOSM, FORM,
//! SORM, SOFM) set beside an unbiased estimate on a small budget — importance sampling with the
//! cross-entropy adapted density, or subset simulation where that adaptation fails — and a
//! verdict; the fuzzy method's heuristic (DE) maxima set beside the certified maximum.
//!
//! The verdict is `agrees` when the method's `P_f` lies in the check's 95 % interval or within
//! [`AGREEMENT`] of its estimate (a check with a 10 % CoV cannot resolve a closer difference);
//! `disagrees` with the ratio `P_f / P̂_f` otherwise; `not checked` when the check itself is not
//! to be trusted (no failed sample, too few effective samples) or failed, with the reason.

/// Relative difference within which a method agrees with its check whatever the interval.
pub const AGREEMENT: f64 = 0.1;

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
    /// Model evaluations of the check.
    pub evaluations: u64,
    /// The verdict.
    pub trust: Trust,
    /// `P_f(method) / P̂_f(check)`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub ratio: Option<f64>,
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
}

/// The verdict on a method's `pf` by `check`.
pub fn verdict(method: &str, pf: f64, check: &Check) -> Verification {
    let mut v = Verification {
        method: check.method.clone(),
        pf: Some(check.pf),
        pf_ci95: Some(check.pf_ci95),
        cov: Some(check.cov),
        evaluations: check.evaluations,
        trust: Trust::NotChecked,
        ratio: None,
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
    if (lo..=hi).contains(&pf) || (ratio - 1.0).abs() <= AGREEMENT {
        v.trust = Trust::Agrees;
        v.message = format!(
            "{method}'s Pf {pf:.4e} agrees with {}'s {:.4e} (95 % interval [{lo:.3e}, {hi:.3e}])",
            check.method, check.pf
        );
    } else {
        v.trust = Trust::Disagrees;
        let how = if ratio > 1.0 {
            format!("{ratio:.3}× too high")
        } else if ratio > 0.0 {
            format!("{:.3}× too low", 1.0 / ratio)
        } else {
            "0 where failures occur".to_owned()
        };
        v.message = format!(
            "{method}'s Pf {pf:.4e} disagrees with {}'s {:.4e} (95 % interval [{lo:.3e}, {hi:.3e}]): {how}; do not \
             use it here",
            check.method, check.pf
        );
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
        evaluations,
        trust: if agrees { Trust::Agrees } else { Trust::Disagrees },
        ratio: Some(ratio),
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
        evaluations: 0,
        trust: Trust::NotChecked,
        ratio: None,
        message: format!("the check by {method} failed: {reason}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(pf: f64, lo: f64, hi: f64) -> Check {
        Check { method: "is-ce".into(), pf, pf_ci95: [lo, hi], cov: 0.1, evaluations: 1, warning: None }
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
}
