//! The probabilistic methods at one pose: MCS, FOSM (vector and scalar), FORM, SOFM (smooth and
//! the paper's literal variant). Each is a [`ReliabilityMethod`] run on an [`Event`] with a
//! [`RunContext`], returning its own typed result ([`super::result`]).
//!
//! The response is `e = ‖δp_part‖` (translation or rotation part of the pose error) and failure
//! is `e > e_max`. Gradient methods work on the smooth, equivalent performance function
//! `Z₂ = e_max² − e²` (CONVENTIONS.md, SOFM part): `ε = ‖δp‖` has a cusp where δp = 0, which is
//! the mean of a zero-mean error model.

use std::time::Instant;

use nalgebra::{DMatrix, Matrix3xX, Vector3};

use super::context::RunContext;
use super::event::Event;
use super::form::{self, FormOptions, LimitStateU};
use super::gchisq;
use super::importance::{self, CeOptions, IsOptions, ResponseU};
use super::mcs::{self, McsOptions, McsResult, SampleBlock};
use super::quadratic;
use super::result::{
    DesignPointReport, FormResult, FosmResult, FosmScalarResult, HessianSource, IsResult, Moments, Named, SofmResult,
    SormResult, SubsetResult,
};
use super::sorm;
use super::subset::{self, SubsetOptions};
use crate::error::{Error, Result};
use crate::random::Stream;
use crate::se3::Twist;
use crate::special::norm_cdf;
use crate::uncertainty::distribution::{Distribution, MomentFamily};
use crate::uncertainty::johnson::{Johnson, JohnsonKind};
use crate::uncertainty::maxent::MaxEntropy;

/// A reliability method: run on an [`Event`] with a [`RunContext`], it returns its own typed
/// result (the analysis layer turns every result into the one report shape).
///
/// # Examples
/// FOSM on a one-input event with a closed form: `e = |x|`, `x ~ N(0, 1)`, so
/// `P(e > 2) = 2Φ(−2)`.
/// ```
/// use kinrel::propagation::PoseErrorModel;
/// use kinrel::propagation::inputs::{InputParameter, Role};
/// use kinrel::reliability::context::RunContext;
/// use kinrel::reliability::event::{Event, Limit, SampleFuzzyAs};
/// use kinrel::reliability::methods::{Fosm, ReliabilityMethod};
/// use kinrel::se3::Twist;
/// use kinrel::uncertainty::Uncertain;
/// use kinrel::units::Dimension;
///
/// struct Slide; // the tool moves along x by the input
/// impl PoseErrorModel for Slide {
///     fn dim(&self) -> usize { 1 }
///     fn pose_error(&self, x: &[f64]) -> Twist { Twist::new(0.0, 0.0, 0.0, x[0], 0.0, 0.0) }
/// }
/// let x = [InputParameter {
///     name: "slide".into(),
///     value: Uncertain::normal(0.0, 1.0)?,
///     dimension: Dimension::Length,
///     role: Role::JointError { joint: 0 },
/// }];
/// let event = Event::new(&Slide, &x, Limit::translation(2.0)?, SampleFuzzyAs::Triangular)?;
/// let r = Fosm.run(&event, &RunContext::new())?;
/// assert!((r.pf - 0.0455002638963584).abs() < 1e-9);
/// # Ok::<(), kinrel::Error>(())
/// ```
pub trait ReliabilityMethod {
    /// The method's typed result.
    type Output;
    /// The method's name, as on the command line.
    fn name(&self) -> &'static str;
    /// Runs the method.
    ///
    /// # Errors
    /// Bad settings, an event the method cannot answer (e.g. a gradient method at a cusp), a
    /// solver that does not converge, or a cancelled run.
    fn run(&self, event: &Event, ctx: &RunContext) -> Result<Self::Output>;
}

/// Monte Carlo simulation (SOFM paper Eq. 10) with the event's marginals: block sampling, per
/// chunk streams (same seed, same bits whatever the threads), Wilson interval, optional target
/// coefficient of variation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mcs {
    /// Samples, seed, stopping rule.
    pub options: McsOptions,
}

impl ReliabilityMethod for Mcs {
    type Output = McsResult;
    fn name(&self) -> &'static str {
        "mcs"
    }
    fn run(&self, event: &Event, ctx: &RunContext) -> Result<McsResult> {
        run_mcs(event, &self.options, ctx)
    }
}

/// First-order propagation of the pose-error vector with the generalized chi-square (no
/// sampling).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Fosm;

impl ReliabilityMethod for Fosm {
    type Output = FosmResult;
    fn name(&self) -> &'static str {
        "fosm"
    }
    fn run(&self, event: &Event, ctx: &RunContext) -> Result<FosmResult> {
        ctx.check(self.name())?;
        run_fosm(event)
    }
}

/// The SOFM paper's scalar mean-value FOSM (Eqs. 6–7), refused at a cusp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FosmScalar;

impl ReliabilityMethod for FosmScalar {
    type Output = FosmScalarResult;
    fn name(&self) -> &'static str {
        "fosm-scalar"
    }
    fn run(&self, event: &Event, ctx: &RunContext) -> Result<FosmScalarResult> {
        ctx.check(self.name())?;
        run_fosm_scalar(event)
    }
}

/// FORM on `Z₂ = e_max² − ε²` from several starts, every distinct design point reported.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Form {
    /// Starts, tolerances, seed.
    pub options: FormOptions,
}

impl ReliabilityMethod for Form {
    type Output = FormResult;
    fn name(&self) -> &'static str {
        "form"
    }
    fn run(&self, event: &Event, ctx: &RunContext) -> Result<FormResult> {
        ctx.check(self.name())?;
        run_form(event, &self.options)
    }
}

/// SOFM (SOFM paper §3.2): the second-order surrogate's four moments and a maximum-entropy
/// density; `paper` selects the literal variant on `Z = e_max − ε` (`sofm-paper`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Sofm {
    /// The paper's literal variant (Eqs. 14–17) instead of the smooth `Z₂ = e_max² − ε²`.
    pub paper: bool,
}

impl ReliabilityMethod for Sofm {
    type Output = SofmResult;
    fn name(&self) -> &'static str {
        if self.paper { "sofm-paper" } else { "sofm" }
    }
    fn run(&self, event: &Event, ctx: &RunContext) -> Result<SofmResult> {
        ctx.check(self.name())?;
        run_sofm(event, self.paper)
    }
}

/// Monte Carlo (SOFM paper Eq. 10) with the event's marginals.
fn run_mcs(p: &Event, opts: &McsOptions, ctx: &RunContext) -> Result<McsResult> {
    let d = p.dim();
    let marginals: &[Distribution] = &p.marginals;
    // Block sampling: each input is drawn for the whole block at once, then the samples are
    // assembled row by row and the model evaluated on the block.
    let block = |rng: &mut Stream, st: &mut SampleBlock, out: &mut [f64]| {
        st.draw(rng, marginals, out.len(), |_| true);
        st.responses(p.model, p.limit.error, out);
    };
    let init = || SampleBlock::new(d);
    mcs::run_blocks(opts, p.limit.e_max, init, block, ctx)
}

/// First-order propagation of the pose-error vector: `δp ≈ δp(μ) + J (x − μ)` is Gaussian with
/// mean `δp(μ)` and covariance `J Σ Jᵀ`; `P(‖δp‖ > e_max)` follows from the generalized
/// chi-square by numerical inversion (Imhof 1961), without sampling.
fn run_fosm(p: &Event) -> Result<FosmResult> {
    let t0 = Instant::now();
    let mu = p.means();
    let d0 = p.part(&p.model.pose_error(&mu));
    let j = p.part_jacobian(&mu);
    let cov = covariance(&j, &p.stds());
    let pf = gchisq::prob_norm_exceeds(d0.as_slice(), &cov, p.limit.e_max)?;
    Ok(FosmResult {
        pf,
        beta: -crate::special::norm_quantile(pf),
        dp_mean: [d0.x, d0.y, d0.z],
        dp_cov: [0, 1, 2].map(|r| [cov[(r, 0)], cov[(r, 1)], cov[(r, 2)]]),
        evaluations: 2,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

fn covariance(j: &Matrix3xX<f64>, stds: &[f64]) -> DMatrix<f64> {
    let mut js = j.clone();
    for (k, s) in stds.iter().enumerate() {
        js.column_mut(k).scale_mut(*s);
    }
    let c = &js * js.transpose();
    DMatrix::from_fn(3, 3, |r, k| c[(r, k)])
}

/// The tolerance below which the response at the mean counts as zero (relative to the spread
/// of the response): there ε = ‖δp‖ has a cusp and no gradient.
pub const CUSP_TOLERANCE: f64 = 1e-9;

/// The gradient of ε = ‖δp_part‖ at the mean, or the refusal at a cusp.
fn epsilon_gradient(p: &Event, method: &str, d0: &Vector3<f64>, j: &Matrix3xX<f64>) -> Result<(f64, Vec<f64>)> {
    let e0 = d0.norm();
    let spread = covariance(j, &p.stds()).trace().sqrt();
    if e0 <= CUSP_TOLERANCE * spread || e0 == 0.0 {
        return Err(Error::NotApplicable {
            method: method.into(),
            message: format!(
                "the error at the mean inputs is {e0:e}, where ε = ‖δp‖ has a cusp: its gradient is undefined and \
                 a Taylor expansion of Z = e_max − ε would report Pf = 0; use fosm (the Gaussian error vector), \
                 form, sofm (Z = e_max² − ε²) or mcs"
            ),
        });
    }
    let g = (j.transpose() * d0) / e0;
    Ok((e0, g.iter().copied().collect()))
}

/// The scalar mean-value FOSM of the SOFM paper (Eqs. 6–7): `Z = e_max − ε`, `μ_Z = Z(μ)`,
/// `σ_Z² = Σ (∂Z/∂x_i)² σ_i²`, `P_f = 1 − Φ(μ_Z/σ_Z)`. Refused where ε has a cusp at the mean.
fn run_fosm_scalar(p: &Event) -> Result<FosmScalarResult> {
    let t0 = Instant::now();
    let mu = p.means();
    let d0 = p.part(&p.model.pose_error(&mu));
    let j = p.part_jacobian(&mu);
    let (e0, g) = epsilon_gradient(p, "fosm-scalar", &d0, &j)?;
    let sz = g.iter().zip(p.stds()).map(|(g, s)| (g * s).powi(2)).sum::<f64>().sqrt();
    let mz = p.limit.e_max - e0;
    let beta = mz / sz;
    Ok(FosmScalarResult {
        pf: norm_cdf(-beta),
        beta,
        moments: Moments { mean: mz, std: sz, skewness: 0.0, kurtosis: 3.0 },
        evaluations: 2,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The limit state of FORM in standard normal space: `G(u) = e_max² − ‖δp_part(x(u))‖²`.
struct UState<'a, 'b> {
    p: &'a Event<'b>,
    scales: Vec<f64>,
    evaluations: std::sync::atomic::AtomicU64,
}

impl UState<'_, '_> {
    fn x_of(&self, u: &[f64]) -> Vec<f64> {
        u.iter().zip(self.p.marginals.iter()).map(|(&u, m)| m.from_standard_normal(u)).collect()
    }
}

impl LimitStateU for UState<'_, '_> {
    fn dim(&self) -> usize {
        self.p.dim()
    }

    fn value_gradient(&self, u: &[f64], grad: &mut [f64]) -> f64 {
        self.evaluations.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let x = self.x_of(u);
        let dp = self.p.part(&self.p.model.pose_error(&x));
        let j = self.p.model.input_jacobian(&x, &self.scales);
        let o = self.p.limit.error.offset();
        for (k, g) in grad.iter_mut().enumerate() {
            let col = j.column(k);
            let dedx = dp.x * col[o] + dp.y * col[o + 1] + dp.z * col[o + 2];
            *g = -2.0 * dedx * self.p.marginals[k].dx_du(u[k]);
        }
        self.p.limit.e_max * self.p.limit.e_max - dp.norm_squared()
    }
}

/// FORM (Hasofer–Lind; improved HL-RF search of Zhang & Der Kiureghian 1995) on
/// `Z₂ = e_max² − e²` in standard normal space (independent marginals: Rosenblatt = marginal
/// transforms), from several starts; every distinct design point is reported.
fn run_form(p: &Event, opts: &FormOptions) -> Result<FormResult> {
    let t0 = Instant::now();
    let st = UState { p, scales: p.scales(), evaluations: 0.into() };
    let r = form::form(&st, opts)?;
    let points: Vec<DesignPointReport> = r
        .design_points
        .iter()
        .map(|d| DesignPointReport {
            beta: d.beta,
            pf: d.pf,
            u: d.u.clone(),
            x: st.x_of(&d.u),
            importance: p
                .parameters
                .iter()
                .zip(&d.alpha)
                .map(|(par, a)| Named { name: par.name.clone(), value: a * a })
                .collect(),
        })
        .collect();
    Ok(FormResult {
        pf: r.pf,
        beta: points.first().map(|d| d.beta),
        pf_series: r.pf_series,
        pf_series_bounds: [r.pf_series_bounds.0, r.pf_series_bounds.1],
        design_points: points,
        starts_converged: r.starts_converged,
        starts_at_noise_floor: r.starts_at_noise_floor,
        starts: r.starts,
        evaluations: st.evaluations.load(std::sync::atomic::Ordering::Relaxed),
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Inverse FORM at the event's pose: the error `e*` that FORM puts at `P(ε > e*) = p`, the
/// largest `ε(x(u))` over the sphere `‖u‖ = β`, `β = −Φ⁻¹(p)` (the performance-measure
/// approach, [`form::pma`]), with FORM's options (starts, seed, tolerance). It shares FORM's
/// limits: one design point's half-space, so on a two-sided failure set it is below the true
/// quantile (docs/theory.md).
///
/// # Errors
/// A target outside (0, 0.5), bad options, or no start that converges.
pub fn form_e_at_pf(p: &Event, opts: &FormOptions, target: f64) -> Result<f64> {
    let target = super::result::check_target(target)?;
    let st = UState { p, scales: p.scales(), evaluations: 0.into() };
    let (g_min, _) = form::pma(&st, -crate::special::norm_quantile(target), opts)?;
    Ok((p.limit.e_max * p.limit.e_max - g_min).max(0.0).sqrt())
}

/// [`form_e_at_pf`] with its most probable point: `e*` and the point `x*` (the event's inputs)
/// where inverse FORM puts it.
///
/// # Errors
/// As [`form_e_at_pf`].
pub fn form_pma_point(p: &Event, opts: &FormOptions, target: f64) -> Result<(f64, Vec<f64>)> {
    form_pma_points(p, opts, target).map(|mut v| v.swap_remove(0))
}

/// Every distinct local most probable point of inverse FORM ([`form::pma_points`]): `(e*, x*)`
/// per point, the largest `e*` first.
///
/// # Errors
/// As [`form_e_at_pf`].
pub fn form_pma_points(p: &Event, opts: &FormOptions, target: f64) -> Result<Vec<(f64, Vec<f64>)>> {
    let target = super::result::check_target(target)?;
    let st = UState { p, scales: p.scales(), evaluations: 0.into() };
    let (points, _) = form::pma_points(&st, -crate::special::norm_quantile(target), opts)?;
    let e2 = p.limit.e_max * p.limit.e_max;
    Ok(points.into_iter().map(|(g, u)| ((e2 - g).max(0.0).sqrt(), st.x_of(&u))).collect())
}

/// The Hessian of δp's part, contracted with `w`: `Σ_k w_k ∇²δp_k`, exact where the model has
/// second derivatives ([`crate::propagation::PoseErrorModel::pose_error_hessian`]), else by
/// Richardson-extrapolated
/// central differences of the analytic Jacobian ([`HessianSource`]).
fn contracted_hessian(p: &Event, x: &[f64], w: &Vector3<f64>) -> (DMatrix<f64>, HessianSource) {
    let o = p.limit.error.offset();
    let mut w6 = Twist::zeros();
    for k in 0..3 {
        w6[o + k] = w[k];
    }
    if let Some(h) = p.model.pose_error_hessian(x, &w6)
        && h.iter().all(|v| v.is_finite())
    {
        return (h, HessianSource::Exact);
    }
    let h1 = contracted_hessian_step(p, x, w, 2e-3);
    let h2 = contracted_hessian_step(p, x, w, 1e-3);
    ((h2 * 4.0 - h1) / 3.0, HessianSource::JacobianDifferences)
}

/// Central differences of the analytic Jacobian contracted with `w`, steps `rel`·σ.
fn contracted_hessian_step(p: &Event, x: &[f64], w: &Vector3<f64>, rel: f64) -> DMatrix<f64> {
    let n = p.dim();
    let scales = p.scales();
    let mut h = DMatrix::zeros(n, n);
    let mut xp = x.to_vec();
    for i in 0..n {
        let step = rel * scales[i];
        xp[i] = x[i] + step;
        let a = p.part_jacobian(&xp);
        xp[i] = x[i] - step;
        let b = p.part_jacobian(&xp);
        xp[i] = x[i];
        let col = (a - b).transpose() * w / (2.0 * step);
        h.set_column(i, &col);
    }
    (&h + h.transpose()) * 0.5
}

/// The central moments (orders 0–8) of every input about its mean.
fn input_moments(p: &Event) -> Vec<[f64; 9]> {
    p.marginals.iter().map(crate::uncertainty::distribution::Distribution::central_moments).collect()
}

/// SOFM (SOFM paper §3.2) on the smooth `Z₂ = e_max² − ε²`: its second-order Taylor surrogate
/// at the mean (Eq. 11) with analytic gradient and Hessian (central differences of the analytic
/// Jacobian for the second derivatives of δp), the exact first four moments of the quadratic
/// surrogate from the inputs' central moments up to order 8, the maximum-entropy density on them
/// (Eqs. 18–25) and `P_f = P(Z₂ ≤ 0)` (Eq. 26). With `paper = true`, the literal variant
/// `Z = e_max − ε` with the lowest-order moment formulas of Eqs. 14–17 (`sofm-paper`), refused at
/// a cusp.
fn run_sofm(p: &Event, paper: bool) -> Result<SofmResult> {
    let t0 = Instant::now();
    let method = if paper { "sofm-paper" } else { "sofm" };
    let n = p.dim();
    let mu = p.means();
    let d0 = p.part(&p.model.pose_error(&mu));
    let j = p.part_jacobian(&mu);
    let mut hd = DMatrix::zeros(n, n);
    let mut source = HessianSource::Exact;
    if d0.norm() > 0.0 {
        (hd, source) = contracted_hessian(p, &mu, &d0);
    }
    let jtj = DMatrix::from_fn(n, n, |a, b| j.column(a).dot(&j.column(b)));
    let (c, g, h, performance) = if paper {
        let (e0, ge) = epsilon_gradient(p, method, &d0, &j)?;
        let he = DMatrix::from_fn(n, n, |a, b| (jtj[(a, b)] + hd[(a, b)] - ge[a] * ge[b]) / e0);
        (
            p.limit.e_max - e0,
            ge.iter().map(|v| -v).collect::<Vec<_>>(),
            -he,
            "Z = e_max − ε (SOFM paper Eqs. 4, 11, 14–17)",
        )
    } else {
        let g: Vec<f64> = (j.transpose() * d0).iter().map(|v| -2.0 * v).collect();
        (p.limit.e_max * p.limit.e_max - d0.norm_squared(), g, (jtj + hd) * -2.0, "Z = e_max² − ε²")
    };
    let moments = input_moments(p);
    let q = if paper {
        quadratic::paper_moments(c, &g, &h, &moments)?
    } else {
        quadratic::quadratic_moments(c, &g, &h, &moments)?
    };
    if q.variance.is_nan() || q.variance <= 0.0 {
        return Err(Error::NotApplicable {
            method: method.into(),
            message: "the second-order surrogate of the performance function has zero variance at this pose".into(),
        });
    }
    let std = q.variance.sqrt();
    if q.kurtosis < 1.0 + q.skewness * q.skewness {
        return Err(Error::NotApplicable {
            method: method.into(),
            message: format!(
                "the moments of the performance function (skewness {:.4}, kurtosis {:.4}) have kurtosis below \
                 1 + skewness², which no distribution has{}",
                q.skewness,
                q.kurtosis,
                if paper {
                    ": the paper's Eqs. 14–17 drop terms of the moments; use sofm (exact moments)"
                } else {
                    ""
                }
            ),
        });
    }
    let mut notes = Vec::new();
    if source == HessianSource::JacobianDifferences {
        notes.push(format!("the surrogate's {} (this model has no exact ones)", source.describe()));
    }
    let mut pf_johnson = None;
    let (pf, lambdas, density, fitted): (f64, Option<[f64; 5]>, String, Distribution) =
        match MaxEntropy::fit(q.mean, std, q.skewness, q.kurtosis) {
            Ok(me) => {
                pf_johnson = Johnson::fit(q.mean, std, q.skewness, q.kurtosis).ok().map(|j| j.cdf(0.0));
                (me.cdf(0.0), Some(me.lambdas()), "max-entropy".to_owned(), Distribution::MaxEntropy(me))
            }
            Err(e) => {
                // No maximum-entropy density at zero skewness with kurtosis above 3, nor (within our
                // ±120 σ range) next to that half-line, nor next to the two-point boundary. The same
                // four moments then get the Johnson density (CONVENTIONS: four moments do not pin a
                // tail down), and where that fit fails too (next to the lognormal line, where SB
                // degenerates) the shifted lognormal with the same mean, σ and skewness.
                let (d, what) =
                    match Distribution::from_moments(q.mean, std, q.skewness, q.kurtosis, MomentFamily::Johnson) {
                        Ok(d) => (d, "the Johnson density with the same four moments".to_owned()),
                        Err(j) => {
                            let d = shifted_lognormal(q.mean, std, q.skewness).ok_or_else(|| Error::NotApplicable {
                                method: method.into(),
                                message: format!(
                                    "no density on the surrogate's moments: max-entropy: {e}; Johnson: {j}"
                                ),
                            })?;
                            let kurt = d.central_moments()[4] / (std * std * std * std);
                            (
                                d,
                                format!(
                                    "the shifted lognormal with the same mean, σ and skewness (its kurtosis {kurt:.4})"
                                ),
                            )
                        }
                    };
                notes.push(format!(
                    "no maximum-entropy density was found for the surrogate's skewness {:.4} and kurtosis {:.4}; Pf \
                     is from {what}",
                    q.skewness, q.kurtosis
                ));
                let name = d.name().to_owned();
                (d.cdf(0.0), None, name, d)
            }
        };
    // Four moments do not pin a tail down: where the maximum-entropy and the Johnson densities on
    // the same moments give failure probabilities more than a factor 10 apart, the fitted tail is
    // not supported by the moments, and the result says so.
    if let Some(pj) = pf_johnson {
        let (lo, hi) = if pf < pj { (pf, pj) } else { (pj, pf) };
        if hi > 0.0 && (lo <= 0.0 || hi / lo > 10.0) {
            notes.push(format!(
                "the tail is not supported by the four moments: the max-entropy density gives Pf = {pf:.3e} and the \
                 Johnson density on the same moments {pj:.3e}; do not use SOFM at this limit — use is, is-ce, \
                 subset or mcs"
            ));
        }
    }
    // The density of the error e implied by the fitted density of Z (for histograms):
    // Z₂ = e_max² − e² gives f_e(e) = 2e·f_Z(e_max² − e²); Z = e_max − e gives f_e(e) = f_Z(e_max − e).
    let e_top = if paper {
        p.limit.e_max - (q.mean - 8.0 * std)
    } else {
        (p.limit.e_max * p.limit.e_max - (q.mean - 8.0 * std)).max(0.0).sqrt()
    };
    let curve: Vec<(f64, f64)> = (0..=400)
        .map(|k| {
            let e = e_top.max(0.0) * f64::from(k) / 400.0;
            let f = if paper {
                fitted.pdf(p.limit.e_max - e)
            } else {
                2.0 * e * fitted.pdf(p.limit.e_max * p.limit.e_max - e * e)
            };
            (e, f)
        })
        .collect();
    Ok(SofmResult {
        paper,
        pf,
        moments: Moments { mean: q.mean, std, skewness: q.skewness, kurtosis: q.kurtosis },
        lambdas,
        density,
        pf_johnson,
        error_density: curve,
        performance,
        fitted,
        e_max: p.limit.e_max,
        notes,
        evaluations: 2 + 2 * n as u64,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The shifted lognormal (Johnson SL) with the given mean, σ and skewness ≠ 0: `w = exp(1/δ²)`
/// solves `(w + 2)√(w − 1) = |skewness|` (Cardano on `u = √(w − 1)`: `u³ + 3u = |s|`).
fn shifted_lognormal(mean: f64, std: f64, skewness: f64) -> Option<Distribution> {
    let s = skewness.abs();
    if s < 1e-6 || !s.is_finite() {
        return None;
    }
    let r = (s * s / 4.0 + 1.0).sqrt();
    let u = (s / 2.0 + r).cbrt() + (s / 2.0 - r).cbrt();
    let w = 1.0 + u * u;
    let delta = 1.0 / w.ln().sqrt();
    let scale = std / (w * (w - 1.0)).sqrt();
    let gamma = -delta * scale.ln();
    let sign = skewness.signum();
    let xi = mean - sign * scale * w.sqrt();
    Johnson::new(JohnsonKind::SL, gamma, delta, xi, sign).ok().map(Distribution::Johnson)
}

/// The event's response in standard normal space: `ε(x(u))` with the marginal transforms.
struct EventU<'a, 'b> {
    p: &'a Event<'b>,
}

impl ResponseU for EventU<'_, '_> {
    fn dim(&self) -> usize {
        self.p.dim()
    }
    fn response(&self, u: &[f64], x: &mut [f64]) -> f64 {
        for ((x, u), m) in x.iter_mut().zip(u).zip(self.p.marginals.iter()) {
            *x = m.from_standard_normal(*u);
        }
        self.p.response_at(x)
    }
}

/// Importance sampling (`is`): FORM's design points (all of them, with [`Is::form`]'s starts),
/// then the Gaussian mixture centred on them with weights `Φ(−βₖ)` ([`importance`]); with
/// `adaptive` (`is-ce`), the cross-entropy adapted Gaussian instead, no FORM.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Is {
    /// The cross-entropy variant.
    pub adaptive: bool,
    /// Sample budget, target CoV, seed.
    pub options: IsOptions,
    /// The cross-entropy adaptation's settings.
    pub ce: CeOptions,
    /// FORM's settings (the design points of `is`).
    pub form: FormOptions,
    /// The weight of the defensive standard normal component ([`importance::Mixture::defensive`]),
    /// 0 for none.
    pub defensive: f64,
}

impl ReliabilityMethod for Is {
    type Output = IsResult;
    fn name(&self) -> &'static str {
        if self.adaptive { "is-ce" } else { "is" }
    }
    fn run(&self, event: &Event, ctx: &RunContext) -> Result<IsResult> {
        ctx.check(self.name())?;
        let t0 = Instant::now();
        let g = EventU { p: event };
        let n = event.dim();
        let mut wrap = f64::INFINITY;
        let mut thresholds = Vec::new();
        // `is`: the design points the mixture is centred on (empty for `is-ce`).
        let mut points: Vec<(f64, Vec<f64>)> = Vec::new();
        // Their components: curvature-fitted at FORM's points, unit at discovered ones.
        let mut components: Vec<(f64, importance::Gaussian)> = Vec::new();
        // `is` where FORM finds no design point: the cross-entropy density instead, said in a note.
        let st = UState { p: event, scales: event.scales(), evaluations: 0.into() };
        let mut form_failed = None;
        let found = if self.adaptive {
            None
        } else {
            match form::form(&st, &self.form) {
                Ok(f) => Some(f),
                Err(e @ Error::Cancelled { .. }) => return Err(e),
                Err(e) => {
                    form_failed = Some(e.to_string());
                    None
                }
            }
        };
        let adaptive = found.is_none();
        let (density, mut evaluations) = if let Some(f) = found {
            // Where the limit state wraps round the origin (βκ near −1: a sphere, a cylinder with
            // equal principal errors), the failure mass is spread far from the design points and
            // a mixture on them misses it without its weights showing it.
            let mut hessians = 0;
            for d in &f.design_points {
                let (grad, hess, source) = u_hessian(event, &d.u);
                hessians += source.cost(n);
                wrap = sorm::curvatures(&grad, &hess).iter().fold(wrap, |m, k| m.min(d.beta * k));
                points.push((d.beta, d.u.clone()));
                let cov = sorm::tangent_covariance(&grad, &hess, d.beta, 1.0 + WRAP_LIMIT);
                components.push((d.beta, importance::Gaussian::new(d.u.clone(), &cov)?));
            }
            let cost = st.evaluations.load(std::sync::atomic::Ordering::Relaxed) + hessians;
            (importance::beta_weighted_mixture(components.clone())?, cost)
        } else {
            let ce = importance::cross_entropy(&g, event.limit.e_max, &self.ce, self.options.seed, ctx)?;
            thresholds = ce.thresholds;
            (ce.density, ce.evaluations + st.evaluations.load(std::sync::atomic::Ordering::Relaxed))
        };
        let with_defence =
            |d: importance::Mixture| if self.defensive > 0.0 { d.defensive(self.defensive) } else { Ok(d) };
        // `is` stops a first estimate early when one failed sample carries more than
        // DISCOVERY_SHARE of it (the discovery below then replaces it); the last one does not.
        let watch = if adaptive { f64::INFINITY } else { DISCOVERY_SHARE };
        let mut estimate =
            importance::estimate_watching(&g, event.limit.e_max, &with_defence(density)?, &self.options, watch, ctx)?;
        evaluations += estimate.samples;
        let found_by_form = points.len();
        // Discovery (`is`): a failed sample that carries more than DISCOVERY_SHARE of the estimate
        // lies where the mixture is thin — most often a design point FORM's starts missed. The
        // search from it adds that point and the estimate is made again, up to three times.
        if !adaptive {
            for round in 0..DISCOVERY_ROUNDS {
                if estimate.heaviest_share <= DISCOVERY_SHARE || estimate.heaviest.is_empty() {
                    break;
                }
                let (found, cost) = form::design_point_from(&st, &self.form, &estimate.heaviest);
                evaluations += cost as u64;
                let centre = match found {
                    Some(d) if !points.iter().any(|(_, u)| distance(u, &d.u) <= 1e-3 * d.beta.abs().max(1.0)) => d.u,
                    // The search slides back to a known point: the region is a ridge of the failure
                    // domain with no design point of its own; a component goes on the sample.
                    _ => estimate.heaviest.clone(),
                };
                let beta = centre.iter().map(|v| v * v).sum::<f64>().sqrt();
                components.push((beta, importance::Gaussian::shifted(centre.clone())));
                points.push((beta, centre));
                let mixture = with_defence(importance::beta_weighted_mixture(components.clone())?)?;
                let watch = if round + 1 < DISCOVERY_ROUNDS { DISCOVERY_SHARE } else { f64::INFINITY };
                estimate = importance::estimate_watching(&g, event.limit.e_max, &mixture, &self.options, watch, ctx)?;
                evaluations += estimate.samples;
            }
        }
        let discovered = &points[found_by_form..];
        let mut notes: Vec<String> = estimate.warning().into_iter().collect();
        if let Some(e) = form_failed {
            notes.insert(
                0,
                format!(
                    "FORM found no design point to centre the mixture on ({e}); the density is the cross-entropy \
                     adapted Gaussian of is-ce instead"
                ),
            );
        }
        if !discovered.is_empty() {
            notes.push(format!(
                "{} component(s) were added to the mixture where heavily weighted failed samples showed mass FORM's \
                 design points miss (at ‖u‖ = {}); the estimate is from the last mixture",
                discovered.len(),
                discovered.iter().map(|(b, _)| format!("{b:.3}")).collect::<Vec<_>>().join(", ")
            ));
        }
        if wrap < WRAP_LIMIT {
            notes.push(format!(
                "at a design point the failure domain wraps round the origin (βκ = {wrap:.3} for a main curvature κ): \
                 its probability lies far from the design points, which a mixture on them misses without its \
                 weights showing it; use is-ce or subset"
            ));
        }
        Ok(IsResult {
            adaptive: self.adaptive,
            evaluations,
            estimate,
            design_points: points.len(),
            thresholds,
            notes,
            wraps: wrap < WRAP_LIMIT,
            seconds: t0.elapsed().as_secs_f64(),
        })
    }
}

/// The smallest `βκ` at a design point below which `is` says that its mixture cannot be
/// trusted: `1 + βκ = 0.2` spreads the failure mass √5 ≈ 2.2 times wider than the unit
/// component along that direction (Breitung's factor).
pub const WRAP_LIMIT: f64 = -0.8;

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

/// The share of an importance-sampling estimate that one failed sample may carry before `is`
/// searches for a design point from it.
pub const DISCOVERY_SHARE: f64 = 0.05;

/// The most design-point searches `is` starts from heavily weighted failed samples.
pub const DISCOVERY_ROUNDS: usize = 3;

/// Subset simulation (Au & Beck 2001) on the event's response in standard normal space.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Subset {
    /// Samples per level, p₀, sampler, seed.
    pub options: SubsetOptions,
}

impl ReliabilityMethod for Subset {
    type Output = SubsetResult;
    fn name(&self) -> &'static str {
        "subset"
    }
    fn run(&self, event: &Event, ctx: &RunContext) -> Result<SubsetResult> {
        ctx.check(self.name())?;
        let t0 = Instant::now();
        let estimate = subset::subset(&EventU { p: event }, event.limit.e_max, &self.options, ctx)?;
        Ok(SubsetResult { estimate, sampler: self.options.sampler.description(), seconds: t0.elapsed().as_secs_f64() })
    }
}

/// SORM at every design point FORM finds, on `Z₂ = e_max² − ε²` ([`sorm`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sorm {
    /// FORM's settings.
    pub form: FormOptions,
}

impl ReliabilityMethod for Sorm {
    type Output = SormResult;
    fn name(&self) -> &'static str {
        "sorm"
    }
    fn run(&self, event: &Event, ctx: &RunContext) -> Result<SormResult> {
        ctx.check(self.name())?;
        let t0 = Instant::now();
        let st = UState { p: event, scales: event.scales(), evaluations: 0.into() };
        let f = form::form(&st, &self.form)?;
        let n = event.dim();
        let mut points = Vec::with_capacity(f.design_points.len());
        let mut hessian = HessianSource::Exact;
        for d in &f.design_points {
            let (grad, hess, source) = u_hessian(event, &d.u);
            if source != HessianSource::Exact {
                hessian = source;
            }
            points.push(sorm::sorm_point(d.beta, &sorm::curvatures(&grad, &hess))?);
        }
        // The series system of FORM's correlation structure with each point's second-order
        // probability as its marginal (generalized reliability indices).
        let series = |pick: &dyn Fn(&sorm::SormPoint) -> f64| {
            let eq: Vec<form::DesignPoint> = f
                .design_points
                .iter()
                .zip(&points)
                .map(|(d, s)| {
                    let p = pick(s);
                    form::DesignPoint { beta: sorm::equivalent_beta(p), pf: p, ..d.clone() }
                })
                .collect();
            form::series_system(&eq).0
        };
        let formula = if points.iter().all(|s| s.tvedt.is_some()) {
            "tvedt"
        } else if points.iter().all(|s| s.hohenbichler_rackwitz.is_some()) {
            "hohenbichler-rackwitz"
        } else {
            "breitung"
        };
        let pf = series(&|s| match formula {
            "tvedt" => s.tvedt.unwrap_or(s.breitung),
            "hohenbichler-rackwitz" => s.hohenbichler_rackwitz.unwrap_or(s.breitung),
            _ => s.breitung,
        });
        Ok(SormResult {
            pf,
            formula,
            pf_breitung: series(&|s| s.breitung),
            pf_form: f.pf_series,
            points,
            evaluations: st.evaluations.load(std::sync::atomic::Ordering::Relaxed)
                + hessian.cost(n) * f.design_points.len() as u64,
            hessian,
            seconds: t0.elapsed().as_secs_f64(),
        })
    }
}

/// The gradient and Hessian of `G(u) = e_max² − ‖d(x(u))‖²` (d the response's part of δp) in
/// standard normal space:
/// `∂²G/∂uᵢ∂uⱼ = −2[(Jᵢx′ᵢ)·(Jⱼx′ⱼ) + (dᵀ∂²d/∂xᵢ∂xⱼ) x′ᵢx′ⱼ] − 2δᵢⱼ (d·Jᵢ) x″ᵢ`, with the analytic
/// Jacobian `J`, the transforms' analytic `x′ = dx/du` and `x″ = −x′u − (d ln f/dx) x′²` (the
/// inverse-function rule differentiated once more), and `dᵀ∂²d` exact where the model has second
/// derivatives ([`contracted_hessian`], [`HessianSource`]).
pub(crate) fn u_hessian(p: &Event, u: &[f64]) -> (Vec<f64>, DMatrix<f64>, HessianSource) {
    let n = p.dim();
    let m = &p.marginals;
    let x: Vec<f64> = u.iter().zip(m.iter()).map(|(&u, m)| m.from_standard_normal(u)).collect();
    let d = p.part(&p.model.pose_error(&x));
    let j = p.part_jacobian(&x);
    let xp: Vec<f64> = u.iter().zip(m.iter()).map(|(&u, m)| m.dx_du(u)).collect();
    let xpp: Vec<f64> = (0..n).map(|i| -xp[i] * u[i] - m[i].log_pdf_derivative(x[i]) * xp[i] * xp[i]).collect();
    let (hd, source) = contracted_hessian(p, &x, &d);
    let dj: Vec<f64> = (0..n).map(|i| d.dot(&j.column(i))).collect();
    let grad: Vec<f64> = (0..n).map(|i| -2.0 * dj[i] * xp[i]).collect();
    let mut h = DMatrix::zeros(n, n);
    for a in 0..n {
        for b in 0..n {
            let jj = j.column(a).dot(&j.column(b));
            h[(a, b)] = -2.0 * (jj + hd[(a, b)]) * xp[a] * xp[b];
        }
        let corr = if xpp[a].is_finite() { xpp[a] } else { 0.0 };
        h[(a, a)] -= 2.0 * dj[a] * corr;
    }
    (grad, h, source)
}

/// An unbiased check of an event's failure probability on a small budget, the first of these
/// that can be believed (target CoV 0.05 — a 95 % interval of about ±10 % — and at most 1e5
/// samples for both importance samplers):
///
/// 1. `is`: FORM's design points (21 starts), the mixture of curvature-fitted components with
///    a defensive standard normal component of weight 0.1 ([`Is`]); at point A of the SOFM
///    arm (e_max = 22.51 mm) over seeds 1–20 its estimates average 0.998e-6 with a spread
///    (CoV 0.045) that matches the stated 0.05, and its interval holds FOSM's 1.004e-6 (exact
///    for that nearly Gaussian error; the 1e8-sample Monte Carlo gives 1.06e-6 ± 10 %) at 19
///    of 20 seeds, where the cross-entropy Gaussian's interval missed at 4 of 12;
/// 2. `is-ce`, the cross-entropy adapted Gaussian (1000 samples a level), when FORM finds no
///    design point, `is` fails, its estimate rests on too few effective failed samples, does
///    not reach the target CoV within the budget, or the failure domain wraps round the origin
///    at a design point (the mixture then misses mass without its weights showing it);
/// 3. subset simulation (2000 samples a level) when `is-ce` fails, warns or falls short of
///    the CoV too.
///
/// The check's [`Check::skipped`](super::verify::Check::skipped) says why an earlier one was passed over. The seed is the
/// caller's plus 7, apart from the checked method's streams.
///
/// # Errors
/// Subset simulation failing after both importance samplers, or a cancelled run.
pub fn check_event(event: &Event, seed: u64, ctx: &RunContext) -> Result<super::verify::Check> {
    let seed = seed.wrapping_add(7);
    let options = IsOptions { max_samples: 100_000, target_cov: 0.05, seed, ..IsOptions::default() };
    let mut skipped = Vec::new();
    // Evaluations of the checks passed over count too.
    let mut spent = 0;
    for adaptive in [false, true] {
        let is = Is {
            adaptive,
            options,
            ce: CeOptions { samples_per_level: 1000, ..CeOptions::default() },
            form: FormOptions { starts: 21, ..FormOptions::default() },
            defensive: if adaptive { 0.0 } else { 0.1 },
        };
        let name = is.name();
        match is.run(event, ctx) {
            Ok(r) => {
                // A density that fits the failure domain needs far fewer samples than the budget
                // for the target CoV; one that ends the budget short of it (the cross-entropy
                // Gaussian on a sphere in 20 dimensions: CoV 0.19 and 43 % low) has weights too
                // uneven to be believed, its interval included.
                let reason = r
                    .estimate
                    .warning()
                    .or_else(|| r.wraps.then(|| "the failure domain wraps round the origin at a design point".to_owned()))
                    .or_else(|| {
                        (r.estimate.cov > options.target_cov).then(|| {
                            format!(
                                "it did not reach the check's CoV of {} within {} samples (CoV {:.3}): its density does \
                                 not fit the failure domain",
                                options.target_cov, options.max_samples, r.estimate.cov
                            )
                        })
                    });
                match reason {
                    None => {
                        return Ok(super::verify::Check {
                            method: name.into(),
                            pf: r.estimate.pf,
                            pf_ci95: r.estimate.pf_ci95,
                            cov: r.estimate.cov,
                            evaluations: spent + r.evaluations,
                            warning: None,
                            skipped,
                        });
                    }
                    Some(w) => {
                        spent += r.evaluations;
                        skipped.push(format!("{name}: {w}"));
                    }
                }
            }
            Err(e @ Error::Cancelled { .. }) => return Err(e),
            Err(e) => skipped.push(format!("{name}: {e}")),
        }
    }
    let s = Subset { options: SubsetOptions { seed, ..SubsetOptions::default() } }.run(event, ctx)?;
    Ok(super::verify::Check {
        method: "subset".into(),
        pf: s.estimate.pf,
        pf_ci95: s.estimate.pf_ci95,
        cov: s.estimate.cov,
        evaluations: spent + s.estimate.evaluations,
        warning: s.estimate.note.clone(),
        skipped,
    })
}
