//! The probabilistic methods at one pose: MCS, FOSM (vector and scalar), FORM, SOFM (smooth and
//! the paper's literal variant), each returning a [`MethodResult`].
//!
//! The response is `e = ‖δp_part‖` (translation or rotation part of the pose error) and failure
//! is `e > e_max`. Gradient methods work on the smooth, equivalent performance function
//! `Z₂ = e_max² − e²` (CONVENTIONS.md, SOFM part): `ε = ‖δp‖` has a cusp where δp = 0, which is
//! the mean of a zero-mean error model.

use std::time::Instant;

use crate::random::Stream;
use nalgebra::{DMatrix, Matrix3xX, Vector3};
use serde::Serialize;

use super::form::{self, FormOptions, LimitStateU};
use super::gchisq;
use super::mcs::{self, McsOptions};
use super::problem::{Problem, SampleBlock};
use super::quadratic;
use crate::error::{Error, Result};
use crate::propagation::PoseErrorModel;
use crate::special::norm_cdf;
use crate::uncertainty::distribution::{Distribution, MomentFamily};
use crate::uncertainty::johnson::{Johnson, JohnsonKind};
use crate::uncertainty::maxent::MaxEntropy;

/// A named value (an importance factor, a contribution).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Named {
    /// The input's name.
    pub name: String,
    /// The value.
    pub value: f64,
}

/// A FORM design point, in the results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignPointReport {
    /// Reliability index β = ‖u*‖ (signed: negative when the mean fails).
    pub beta: f64,
    /// `Φ(−β)`.
    pub pf: f64,
    /// The design point in standard normal space.
    pub u: Vec<f64>,
    /// The design point in the inputs' space (internal units).
    pub x: Vec<f64>,
    /// Importance factors α_i² (they sum to 1), per input.
    pub importance: Vec<Named>,
}

/// The four moments of a performance function.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Moments {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// Skewness.
    pub skewness: f64,
    /// Kurtosis (3 for a normal).
    pub kurtosis: f64,
}

/// How a performance function Z scales with the response's unit: `Z = e_max − ε` is in the
/// response's unit, `Z = e_max² − ε²` in its square.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ZUnit {
    /// Z in the response's unit.
    #[default]
    Response,
    /// Z in the square of the response's unit.
    ResponseSquared,
}

/// The result of one method at one pose. Fields a method does not produce are `None` (left out
/// of JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct MethodResult {
    /// The method, exactly as named on the command line.
    pub method: String,
    /// Probability of failure.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf: Option<f64>,
    /// 95 % interval of `pf` (MCS: Wilson score).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf_ci95: Option<[f64; 2]>,
    /// Coefficient of variation of the MCS estimate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cov: Option<f64>,
    /// MCS samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// MCS failed samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failures: Option<u64>,
    /// Reliability index: FORM's most likely design point; `−Φ⁻¹(pf)` for FOSM.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// FORM: every distinct design point found, most likely first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design_points: Option<Vec<DesignPointReport>>,
    /// FORM: the series-system estimate over the design points.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf_series: Option<f64>,
    /// FORM: bounds of the series-system probability.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf_series_bounds: Option<[f64; 2]>,
    /// SOFM / FOSM-scalar: the moments of the performance function.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moments: Option<Moments>,
    /// SOFM: the max-entropy multipliers λ0…λ4 of the standardized performance function
    /// (ascending powers; the SOFM paper prints them in descending order).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambdas: Option<[f64; 5]>,
    /// SOFM: the density fitted to the four moments (`max-entropy`, or a Johnson type where no
    /// maximum-entropy density has them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density: Option<String>,
    /// SOFM: Pf from the Johnson density with the same four moments, beside the max-entropy
    /// `pf` (four moments do not pin a tail down: the spread of the two is part of the answer).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pf_johnson: Option<f64>,
    /// SOFM: the density of the error implied by the fitted density, `(e, f(e))` (internal
    /// units), for figures.
    #[serde(skip)]
    pub error_density: Option<Vec<(f64, f64)>>,
    /// FOSM: mean of the response's part of δp (Gaussian approximation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_mean: Option<[f64; 3]>,
    /// FOSM: covariance of the response's part of δp, rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_cov: Option<[[f64; 3]; 3]>,
    /// Fuzzy: the largest error at α = 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e_alpha0: Option<f64>,
    /// Fuzzy: the failure possibility, exact crossing `sup{α : e_right(α) > e_max}`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_f: Option<f64>,
    /// Fuzzy: the failure possibility by the fuzzy paper's Eq. 17.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_f_linear: Option<f64>,
    /// Fuzzy: the membership function of the error, `[alpha, e_left, e_right]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub membership: Option<Vec<[f64; 3]>>,
    /// Fuzzy: which optimiser ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimizer: Option<String>,
    /// Fuzzy, certified optimiser: the rigorous upper bound of `e_alpha0`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper_bound: Option<f64>,
    /// Fuzzy, certified optimiser: upper bound minus attained value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap: Option<f64>,
    /// Fuzzy: evaluations of the whole membership function (`evaluations` is the α = 0 search's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluations_total: Option<u64>,
    /// MCS with fuzzy inputs: how they were sampled.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_fuzzy_as: Option<super::problem::SampleFuzzyAs>,
    /// The error model used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<crate::propagation::ModelKind>,
    /// The performance function the method used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub performance: Option<String>,
    /// How the performance function Z (and its moments) scales with the response's unit.
    #[serde(skip)]
    pub z_unit: ZUnit,
    /// Model evaluations (pose errors, and gradients counted as one each).
    pub evaluations: u64,
    /// Wall-clock seconds of the method.
    pub seconds: f64,
    /// Remarks on the result.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

impl MethodResult {
    /// The result of a Monte Carlo run that evaluated the model `evaluations` times.
    pub fn from_mcs(r: &mcs::McsResult, evaluations: u64, t0: Instant) -> Self {
        Self {
            method: "mcs".into(),
            pf: Some(r.pf),
            pf_ci95: Some(r.pf_ci95),
            cov: Some(r.cov),
            samples: Some(r.samples),
            failures: Some(r.failures),
            evaluations,
            seconds: t0.elapsed().as_secs_f64(),
            ..Self::default()
        }
    }

    /// The result of the fuzzy method (fuzzy paper §3.3, Eqs. 15–17).
    pub fn from_fuzzy(r: super::fuzzy::FuzzyResult, seconds: f64) -> Self {
        Self {
            method: "fuzzy".into(),
            e_alpha0: Some(r.e_alpha0),
            alpha_f: Some(r.alpha_f),
            alpha_f_linear: Some(r.alpha_f_linear),
            membership: Some(r.membership),
            optimizer: Some(r.optimizer),
            upper_bound: r.upper_bound,
            gap: r.gap,
            evaluations: r.evaluations as u64,
            evaluations_total: Some(r.evaluations_total as u64),
            seconds,
            ..Self::default()
        }
    }
}

/// Monte Carlo (SOFM paper Eq. 10) with the problem's marginals; `progress(done, total)`.
pub fn run_mcs(
    p: &Problem,
    opts: &McsOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(MethodResult, Option<Vec<f64>>)> {
    let t0 = Instant::now();
    let d = p.dim();
    let marginals: &[Distribution] = &p.marginals;
    // Block sampling: each input is drawn for the whole block at once, then the samples are
    // assembled row by row and the model evaluated on the block.
    let block = |rng: &mut Stream, st: &mut SampleBlock, out: &mut [f64]| {
        st.draw(rng, marginals, out.len(), |_| true);
        st.responses(p.model, p.response, out);
    };
    let init = || SampleBlock::new(d);
    let mut r = mcs::run_blocks(opts, p.e_max, init, block, progress)?;
    let values = r.values.take();
    Ok((MethodResult::from_mcs(&r, r.samples, t0), values))
}

/// First-order propagation of the pose-error vector: `δp ≈ δp(μ) + J (x − μ)` is Gaussian with
/// mean `δp(μ)` and covariance `J Σ Jᵀ`; `P(‖δp‖ > e_max)` follows from the generalized
/// chi-square by numerical inversion (Imhof 1961), without sampling.
pub fn run_fosm(p: &Problem) -> Result<MethodResult> {
    let t0 = Instant::now();
    let mu = p.means();
    let d0 = p.part(&p.model.pose_error(&mu));
    let j = p.part_jacobian(&mu);
    let cov = covariance(&j, &p.stds());
    let pf = gchisq::prob_norm_exceeds(d0.as_slice(), &cov, p.e_max)?;
    Ok(MethodResult {
        method: "fosm".into(),
        pf: Some(pf),
        beta: Some(-crate::special::norm_quantile(pf)),
        dp_mean: Some([d0.x, d0.y, d0.z]),
        dp_cov: Some([0, 1, 2].map(|r| [cov[(r, 0)], cov[(r, 1)], cov[(r, 2)]])),
        performance: Some("P(‖δp‖ > e_max), δp Gaussian to first order".into()),
        evaluations: 2,
        seconds: t0.elapsed().as_secs_f64(),
        ..MethodResult::default()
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
fn epsilon_gradient(p: &Problem, method: &str, d0: &Vector3<f64>, j: &Matrix3xX<f64>) -> Result<(f64, Vec<f64>)> {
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
pub fn run_fosm_scalar(p: &Problem) -> Result<MethodResult> {
    let t0 = Instant::now();
    let mu = p.means();
    let d0 = p.part(&p.model.pose_error(&mu));
    let j = p.part_jacobian(&mu);
    let (e0, g) = epsilon_gradient(p, "fosm-scalar", &d0, &j)?;
    let sz = g.iter().zip(p.stds()).map(|(g, s)| (g * s).powi(2)).sum::<f64>().sqrt();
    let mz = p.e_max - e0;
    let beta = mz / sz;
    Ok(MethodResult {
        method: "fosm-scalar".into(),
        pf: Some(norm_cdf(-beta)),
        beta: Some(beta),
        moments: Some(Moments { mean: mz, std: sz, skewness: 0.0, kurtosis: 3.0 }),
        performance: Some("Z = e_max − ε (SOFM paper Eqs. 4, 6–7)".into()),
        evaluations: 2,
        seconds: t0.elapsed().as_secs_f64(),
        ..MethodResult::default()
    })
}

/// The limit state of FORM in standard normal space: `G(u) = e_max² − ‖δp_part(x(u))‖²`.
struct UState<'a, 'b> {
    p: &'a Problem<'b>,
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
        let j = self.p.model.jacobian_x(&x, &self.scales);
        let o = match self.p.response {
            crate::propagation::ErrorKind::Translation => 3,
            crate::propagation::ErrorKind::Rotation => 0,
        };
        for (k, g) in grad.iter_mut().enumerate() {
            let col = j.column(k);
            let dedx = dp.x * col[o] + dp.y * col[o + 1] + dp.z * col[o + 2];
            *g = -2.0 * dedx * self.p.marginals[k].dx_du(u[k]);
        }
        self.p.e_max * self.p.e_max - dp.norm_squared()
    }
}

/// FORM (Hasofer–Lind; improved HL-RF search of Zhang & Der Kiureghian 1995) on
/// `Z₂ = e_max² − e²` in standard normal space (independent marginals: Rosenblatt = marginal
/// transforms), from several starts; every distinct design point is reported.
pub fn run_form(p: &Problem, opts: &FormOptions) -> Result<MethodResult> {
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
    let mut notes = Vec::new();
    if points.len() > 1 {
        notes.push(format!(
            "{} design points found; pf is the most likely one's, pf_series the union of all",
            points.len()
        ));
    }
    notes.push(format!("{} of {} starts converged", r.starts_converged, r.starts));
    Ok(MethodResult {
        method: "form".into(),
        pf: Some(r.pf),
        beta: points.first().map(|d| d.beta),
        pf_series: Some(r.pf_series),
        pf_series_bounds: Some([r.pf_series_bounds.0, r.pf_series_bounds.1]),
        design_points: Some(points),
        performance: Some("Z = e_max² − ε²".into()),
        z_unit: ZUnit::ResponseSquared,
        evaluations: st.evaluations.load(std::sync::atomic::Ordering::Relaxed),
        seconds: t0.elapsed().as_secs_f64(),
        notes,
        ..MethodResult::default()
    })
}

/// The Hessian of δp's part, contracted with `w`: `Σ_k w_k ∇²δp_k`, by central differences of
/// the analytic Jacobian (steps `DIFFERENCE_STEP⁰ᐧ⁵`-relative to the input scales).
fn contracted_hessian(p: &Problem, x: &[f64], w: &Vector3<f64>) -> DMatrix<f64> {
    let n = p.dim();
    let scales = p.scales();
    let mut h = DMatrix::zeros(n, n);
    let mut xp = x.to_vec();
    for i in 0..n {
        let step = 1e-4 * scales[i];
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
fn input_moments(p: &Problem) -> Vec<[f64; 9]> {
    p.marginals.iter().map(crate::uncertainty::distribution::Distribution::central_moments).collect()
}

/// SOFM (SOFM paper §3.2) on the smooth `Z₂ = e_max² − ε²`: its second-order Taylor surrogate
/// at the mean (Eq. 11) with analytic gradient and Hessian (central differences of the analytic
/// Jacobian for the second derivatives of δp), the exact first four moments of the quadratic
/// surrogate from the inputs' central moments up to order 8, the maximum-entropy density on them
/// (Eqs. 18–25) and `P_f = P(Z₂ ≤ 0)` (Eq. 26). With `paper = true`, the literal variant
/// `Z = e_max − ε` with the lowest-order moment formulas of Eqs. 14–17 (`sofm-paper`), refused at
/// a cusp.
pub fn run_sofm(p: &Problem, paper: bool) -> Result<MethodResult> {
    let t0 = Instant::now();
    let method = if paper { "sofm-paper" } else { "sofm" };
    let n = p.dim();
    let mu = p.means();
    let d0 = p.part(&p.model.pose_error(&mu));
    let j = p.part_jacobian(&mu);
    let mut hd = DMatrix::zeros(n, n);
    if d0.norm() > 0.0 {
        hd = contracted_hessian(p, &mu, &d0);
    }
    let jtj = DMatrix::from_fn(n, n, |a, b| j.column(a).dot(&j.column(b)));
    let (c, g, h, performance) = if paper {
        let (e0, ge) = epsilon_gradient(p, method, &d0, &j)?;
        let he = DMatrix::from_fn(n, n, |a, b| (jtj[(a, b)] + hd[(a, b)] - ge[a] * ge[b]) / e0);
        (p.e_max - e0, ge.iter().map(|v| -v).collect::<Vec<_>>(), -he, "Z = e_max − ε (SOFM paper Eqs. 4, 11, 14–17)")
    } else {
        let g: Vec<f64> = (j.transpose() * d0).iter().map(|v| -2.0 * v).collect();
        (p.e_max * p.e_max - d0.norm_squared(), g, (jtj + hd) * -2.0, "Z = e_max² − ε²")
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
    let mut pf_johnson = None;
    let (pf, lambdas, density, pdf): (f64, Option<[f64; 5]>, String, Pdf) =
        match MaxEntropy::fit(q.mean, std, q.skewness, q.kurtosis) {
            Ok(me) => {
                pf_johnson = Johnson::fit(q.mean, std, q.skewness, q.kurtosis).ok().map(|j| j.cdf(0.0));
                (me.cdf(0.0), Some(me.lambdas()), "max-entropy".to_owned(), Box::new(move |z| me.pdf(z)))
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
                (d.cdf(0.0), None, name, Box::new(move |z| d.pdf(z)))
            }
        };
    // The density of the error e implied by the fitted density of Z (for histograms):
    // Z₂ = e_max² − e² gives f_e(e) = 2e·f_Z(e_max² − e²); Z = e_max − e gives f_e(e) = f_Z(e_max − e).
    let e_top =
        if paper { p.e_max - (q.mean - 8.0 * std) } else { (p.e_max * p.e_max - (q.mean - 8.0 * std)).max(0.0).sqrt() };
    let curve: Vec<(f64, f64)> = (0..=400)
        .map(|k| {
            let e = e_top.max(0.0) * f64::from(k) / 400.0;
            let f = if paper { pdf(p.e_max - e) } else { 2.0 * e * pdf(p.e_max * p.e_max - e * e) };
            (e, f)
        })
        .collect();
    Ok(MethodResult {
        method: method.into(),
        pf: Some(pf),
        moments: Some(Moments { mean: q.mean, std, skewness: q.skewness, kurtosis: q.kurtosis }),
        lambdas,
        density: Some(density),
        pf_johnson,
        error_density: Some(curve),
        performance: Some(performance.into()),
        z_unit: if paper { ZUnit::Response } else { ZUnit::ResponseSquared },
        notes,
        evaluations: 2 + 2 * n as u64,
        seconds: t0.elapsed().as_secs_f64(),
        ..MethodResult::default()
    })
}

/// A density function.
type Pdf = Box<dyn Fn(f64) -> f64>;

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
