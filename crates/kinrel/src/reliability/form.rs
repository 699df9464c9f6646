//! First-order reliability method in standard normal space: the improved Hasofer–Lind–
//! Rackwitz–Fiessler search (iHLRF) of Zhang & Der Kiureghian (1995), from several starting points,
//! keeping every distinct design point, and the first-order series-system estimate over them.
//!
//! The caller gives the limit state in u-space (`G(u)`, failure `G ≤ 0`) with its analytic
//! gradient; composing the robot model with the x ↔ u transforms happens elsewhere.
//!
//! # Known limits
//! - FORM linearises `G` at each design point; the series-system estimate is that of the union of
//!   the linearised failure domains, exact only when `G` is piecewise linear.
//! - A search finds a local design point. Several starts make missing a design point less likely,
//!   not impossible. For a pose-error limit state `G` has a cusp or a stationary point at the mean
//!   (u = 0) and at least two design points (±): see CONVENTIONS, SOFM part.
//! - When the mean fails (`G(0) ≤ 0`) the design point's β is negative and `Pf = Φ(−β) > ½`.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::gchisq::integrate;
use crate::error::{Error, Result, invalid};

/// The most starts one FORM search takes (refused past it, naming the limit).
pub const MAX_STARTS: usize = 10_000;

/// The most iHLRF iterations one start takes.
pub const MAX_ITERATIONS: usize = 100_000;

/// A limit state in standard normal space.
pub trait LimitStateU: Sync {
    /// The number of standard normal inputs.
    fn dim(&self) -> usize;
    /// G(u) and its gradient; failure is G ≤ 0.
    fn value_gradient(&self, u: &[f64], grad: &mut [f64]) -> f64;
}

/// Settings of [`form`]. The defaults are those listed on each field.
#[derive(Debug, Clone, PartialEq)]
pub struct FormOptions {
    /// Number of starting points, the mean included (default 7): start 0 is `u = 0`; starts
    /// `2k − 1` and `2k` (k = 1, 2, …) are `±r·d_k` with `d_k` seeded random unit directions.
    pub starts: usize,
    /// The radius `r` of the non-mean starts (default 1.0, in standard deviations).
    pub start_radius: f64,
    /// Seed of the start directions (ChaCha8; default 2024).
    pub seed: u64,
    /// Iterations per start before it counts as not converged (default 200; iHLRF converges
    /// linearly on strongly curved limit states such as `δ² − ‖J u‖²`, ~60 iterations at 1e-6).
    pub max_iterations: usize,
    /// Convergence tolerance `tol` (default 1e-6): a point is a design point when
    /// `‖u − (α·u)α‖ ≤ tol·max(1, ‖u‖)` and `|G(u)| ≤ tol·‖∇G(u)‖` (a distance in u-space).
    pub tolerance: f64,
    /// Step halvings of the Armijo line search before a start fails (default 40).
    pub max_halvings: usize,
}

impl Default for FormOptions {
    fn default() -> Self {
        Self { starts: 7, start_radius: 1.0, seed: 2024, max_iterations: 200, tolerance: 1e-6, max_halvings: 40 }
    }
}

/// A converged design point.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPoint {
    /// Reliability index `β = α·u*`, negative when the mean fails.
    pub beta: f64,
    /// First-order failure probability `Φ(−β)`.
    pub pf: f64,
    /// The design point `u*` in standard normal space.
    pub u: Vec<f64>,
    /// Unit normal `α = −∇G(u*)/‖∇G(u*)‖`, pointing into the failure domain; the importance
    /// factor of input i is `α_i²` (they sum to 1).
    pub alpha: Vec<f64>,
    /// iHLRF iterations of the start that found it.
    pub iterations: usize,
    /// Limit-state evaluations of that start.
    pub evaluations: usize,
    /// Index of the start that found it (see [`FormOptions::starts`]).
    pub start: usize,
}

impl DesignPoint {
    /// Importance factors `α_i²` of the inputs.
    pub fn importance(&self) -> Vec<f64> {
        self.alpha.iter().map(|a| a * a).collect()
    }
}

/// The result of [`form`].
#[derive(Debug, Clone, PartialEq)]
pub struct FormSolution {
    /// Distinct converged design points, sorted by β (most likely first).
    pub design_points: Vec<DesignPoint>,
    /// `Φ(−β)` of the most likely design point.
    pub pf: f64,
    /// Series-system estimate `P(∪ᵢ {αᵢ·U ≥ βᵢ})`: exact for one or two design points, the upper
    /// Ditlevsen bound (conservative) for more.
    pub pf_series: f64,
    /// Ditlevsen's bounds on the series-system probability (both equal `pf_series` for ≤ 2 points).
    pub pf_series_bounds: (f64, f64),
    /// Limit-state evaluations (calls of `value_gradient`) over all starts.
    pub evaluations: usize,
    /// Starts that converged (to any design point, duplicates included).
    pub starts_converged: usize,
    /// Of those, starts that converged at the limit state's noise floor
    /// ([`NOISE_FLOOR_FACTOR`]).
    pub starts_at_noise_floor: usize,
    /// Starts tried.
    pub starts: usize,
}

/// Standard normal cdf Φ(x) = ½ erfc(−x/√2) (accurate in both tails).
fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x * std::f64::consts::FRAC_1_SQRT_2)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Working storage of one search, reused across starts (no allocation inside the iterations).
struct Scratch {
    u: Vec<f64>,
    grad: Vec<f64>,
    d: Vec<f64>,
    trial: Vec<f64>,
    grad_trial: Vec<f64>,
}

/// How one start ended.
struct Outcome {
    converged: bool,
    iterations: usize,
    evaluations: usize,
    /// Converged at the limit state's noise floor (see [`NOISE_FLOOR_FACTOR`]).
    noise_floor: bool,
}

/// How much looser than the tolerance a point may be when the search stalls at the limit state's
/// noise floor and is still taken as converged: a limit state evaluated by an iterative solve
/// (the exact loop closure of a closed chain, converged to a residual of 1e-14 of its size) is
/// smooth only to that residual, so near the design point the merit function's decrease along the
/// HL-RF direction (of the order of the squared distance to it) drowns in the noise of `c·|G|`
/// and only vanishing steps are accepted. β is stationary at the design point, so a point within
/// `100·tol` of its conditions carries an error of the order of `(100·tol)²` in β.
pub const NOISE_FLOOR_FACTOR: f64 = 100.0;

/// An accepted iHLRF step shorter than this fraction of the full one counts as no progress; two
/// in a row end the search (see [`NOISE_FLOOR_FACTOR`]).
const STALL_LAMBDA: f64 = 1e-6;

/// iHLRF from `scratch.u` (Zhang & Der Kiureghian 1995): HL-RF direction
/// `d = [(∇G·u − G)/‖∇G‖²] ∇G − u`, merit `m(u) = ½‖u‖² + c|G(u)|` with
/// `c = 2·max(1, ‖u‖)/‖∇G(u)‖` (their condition `c > ‖u‖/‖∇G‖` with margin), and Armijo
/// backtracking `m(u + λd) ≤ m(u) + 10⁻⁴ λ m'(u; d)`, `λ = 1, ½, ¼, …`.
fn ihlrf(g: &dyn LimitStateU, opts: &FormOptions, s: &mut Scratch) -> (Outcome, f64) {
    let mut evaluations = 1;
    let mut value = g.value_gradient(&s.u, &mut s.grad);
    let usable = |v: f64, grad: &[f64]| v.is_finite() && grad.iter().all(|x| x.is_finite()) && dot(grad, grad) > 0.0;
    if !usable(value, &s.grad) {
        return (Outcome { converged: false, iterations: 0, evaluations, noise_floor: false }, value);
    }
    let tol = opts.tolerance;
    // Consecutive iterations whose accepted step was below STALL_LAMBDA (no progress).
    let mut stalled = 0;
    for iterations in 0..=opts.max_iterations {
        let gn2 = dot(&s.grad, &s.grad);
        let gn = gn2.sqrt();
        let un2 = dot(&s.u, &s.u);
        let un = un2.sqrt();
        // Convergence at the current point.
        let au = -dot(&s.grad, &s.u) / gn; // α·u
        let perp2 = (un2 - au * au).max(0.0);
        if value.abs() <= tol * gn && perp2.sqrt() <= tol * un.max(1.0) {
            return (Outcome { converged: true, iterations, evaluations, noise_floor: false }, value);
        }
        if stalled >= 2 {
            // The merit function no longer decreases at its resolution: converged at the noise
            // floor if close enough, else the search is over.
            let loose = NOISE_FLOOR_FACTOR * tol;
            let close = value.abs() <= loose * gn && perp2.sqrt() <= loose * un.max(1.0);
            return (Outcome { converged: close, iterations, evaluations, noise_floor: close }, value);
        }
        if iterations == opts.max_iterations {
            break;
        }
        // HL-RF direction.
        let scale = (dot(&s.grad, &s.u) - value) / gn2;
        for i in 0..s.u.len() {
            s.d[i] = scale * s.grad[i] - s.u[i];
        }
        let c = 2.0 * un.max(1.0) / gn;
        let merit = 0.5 * un2 + c * value.abs();
        // m'(u; d) = u·d + c·sign(G)·∇G·d, and ∇G·d = −G.
        let slope = dot(&s.u, &s.d) - c * value.abs();
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..=opts.max_halvings {
            for i in 0..s.u.len() {
                s.trial[i] = s.u[i] + lambda * s.d[i];
            }
            let vt = g.value_gradient(&s.trial, &mut s.grad_trial);
            evaluations += 1;
            if usable(vt, &s.grad_trial) {
                let mt = 0.5 * dot(&s.trial, &s.trial) + c * vt.abs();
                if mt <= merit + 1e-4 * lambda * slope.min(0.0) {
                    stalled = if lambda < STALL_LAMBDA { stalled + 1 } else { 0 };
                    std::mem::swap(&mut s.u, &mut s.trial);
                    std::mem::swap(&mut s.grad, &mut s.grad_trial);
                    value = vt;
                    accepted = true;
                    break;
                }
            }
            lambda *= 0.5;
        }
        if !accepted {
            return (Outcome { converged: false, iterations: iterations + 1, evaluations, noise_floor: false }, value);
        }
    }
    (Outcome { converged: false, iterations: opts.max_iterations, evaluations, noise_floor: false }, value)
}

/// One iHLRF search from `u0` (the search of [`form`] from a given start): the design point it
/// converges to and the limit-state evaluations it cost, or `None` with the cost when it does
/// not converge. Importance sampling starts it from a failed sample that its density missed.
pub fn design_point_from(g: &dyn LimitStateU, opts: &FormOptions, u0: &[f64]) -> (Option<DesignPoint>, usize) {
    let n = g.dim();
    let mut s =
        Scratch { u: u0.to_vec(), grad: vec![0.0; n], d: vec![0.0; n], trial: vec![0.0; n], grad_trial: vec![0.0; n] };
    let (outcome, _) = ihlrf(g, opts, &mut s);
    if !outcome.converged {
        return (None, outcome.evaluations);
    }
    let gn = dot(&s.grad, &s.grad).sqrt();
    let alpha: Vec<f64> = s.grad.iter().map(|x| -x / gn).collect();
    let beta = dot(&alpha, &s.u);
    let point = DesignPoint {
        beta,
        pf: phi(-beta),
        u: s.u,
        alpha,
        iterations: outcome.iterations,
        evaluations: outcome.evaluations,
        start: usize::MAX,
    };
    (Some(point), outcome.evaluations)
}

/// A seeded random unit vector (Box–Muller normals, normalised).
fn random_direction(rng: &mut ChaCha8Rng, out: &mut [f64]) {
    loop {
        for x in out.iter_mut() {
            let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
            let u2: f64 = rng.random::<f64>();
            *x = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        }
        let n = dot(out, out).sqrt();
        if n > 1e-8 {
            for x in out.iter_mut() {
                *x /= n;
            }
            return;
        }
    }
}

/// FORM by iHLRF (Zhang & Der Kiureghian 1995, "An improved HL-RF algorithm"; Hasofer & Lind 1974;
/// Rackwitz & Fiessler 1978) from the deterministic starts of [`FormOptions::starts`], keeping every
/// distinct design point (two are the same when `‖u₁ − u₂‖ ≤ 10⁻⁴·max(1, β)`), with the
/// series-system estimate `1 − Φ_m(β; R)`, `R_ij = αᵢ·αⱼ` (exact bivariate normal for m = 2 by
/// Sheppard's 1-D integral; Ditlevsen 1979 bounds for m > 2).
///
/// A start converges when `‖u − (α·u)α‖ ≤ tol·max(1, ‖u‖)` and `|G(u)| ≤ tol·‖∇G(u)‖`, or, where
/// the search stalls at the limit state's noise floor, within [`NOISE_FLOOR_FACTOR`] times that
/// (counted in [`FormSolution::starts_at_noise_floor`]). A start that
/// stops without converging (iteration limit, failed line search, non-finite or zero gradient —
/// e.g. the cusp of a pose-error limit state at u = 0) is counted, never reported.
///
/// # Errors
/// Bad options, or no start converged (the message says what to change).
pub fn form(g: &dyn LimitStateU, opts: &FormOptions) -> Result<FormSolution> {
    let n = g.dim();
    if n == 0 {
        return Err(invalid("form", "the limit state has no inputs: give at least one random input"));
    }
    if opts.starts == 0 {
        return Err(invalid("form.starts", "at least one start is needed (the default is 7)"));
    }
    if opts.starts > MAX_STARTS || opts.max_iterations > MAX_ITERATIONS {
        return Err(invalid(
            "form.starts",
            format!(
                "{} starts of {} iterations: FORM takes at most {MAX_STARTS} starts (--form-starts) of at most \
                 {MAX_ITERATIONS} iterations; give fewer",
                opts.starts, opts.max_iterations
            ),
        ));
    }
    if !(opts.start_radius.is_finite() && opts.start_radius > 0.0) {
        return Err(invalid("form.start_radius", "must be a positive number of standard deviations (default 1)"));
    }
    if !(opts.tolerance.is_finite() && opts.tolerance > 0.0 && opts.tolerance < 1.0) {
        return Err(invalid("form.tolerance", "must be in (0, 1) (default 1e-6)"));
    }
    if opts.max_iterations == 0 {
        return Err(invalid("form.max_iterations", "must be at least 1 (default 200)"));
    }
    let mut s =
        Scratch { u: vec![0.0; n], grad: vec![0.0; n], d: vec![0.0; n], trial: vec![0.0; n], grad_trial: vec![0.0; n] };
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut direction = vec![0.0; n];
    let mut found: Vec<DesignPoint> = Vec::new();
    let mut evaluations = 0;
    let mut starts_converged = 0;
    let mut starts_at_noise_floor = 0;
    for start in 0..opts.starts {
        if start == 0 {
            s.u.iter_mut().for_each(|x| *x = 0.0);
        } else {
            if start % 2 == 1 {
                random_direction(&mut rng, &mut direction);
            }
            let sign = if start % 2 == 1 { 1.0 } else { -1.0 };
            for (x, d) in s.u.iter_mut().zip(&direction) {
                *x = sign * opts.start_radius * d;
            }
        }
        let (outcome, _) = ihlrf(g, opts, &mut s);
        evaluations += outcome.evaluations;
        if !outcome.converged {
            continue;
        }
        starts_converged += 1;
        starts_at_noise_floor += usize::from(outcome.noise_floor);
        let gn = dot(&s.grad, &s.grad).sqrt();
        let alpha: Vec<f64> = s.grad.iter().map(|x| -x / gn).collect();
        let beta = dot(&alpha, &s.u);
        let duplicate = found.iter().any(|p| {
            let d2: f64 = p.u.iter().zip(&s.u).map(|(a, b)| (a - b) * (a - b)).sum();
            d2.sqrt() <= 1e-4 * beta.abs().max(p.beta.abs()).max(1.0)
        });
        if !duplicate {
            found.push(DesignPoint {
                beta,
                pf: phi(-beta),
                u: s.u.clone(),
                alpha,
                iterations: outcome.iterations,
                evaluations: outcome.evaluations,
                start,
            });
        }
    }
    if found.is_empty() {
        return Err(invalid(
            "form",
            format!(
                "none of the {} starts converged to a design point within {} iterations (tolerance {:e}): \
                 add starts (--form-starts, e.g. 50), or in code raise `FormOptions::max_iterations`, loosen \
                 `tolerance` or change `start_radius`; check that the limit state reaches G = 0 and has a \
                 finite, non-zero gradient there — else use mcs, which needs no design point",
                opts.starts, opts.max_iterations, opts.tolerance
            ),
        ));
    }
    found.sort_by(|a, b| a.beta.total_cmp(&b.beta));
    let (pf_series, pf_series_bounds) = series_system(&found);
    Ok(FormSolution {
        pf: found[0].pf,
        design_points: found,
        pf_series,
        pf_series_bounds,
        evaluations,
        starts_converged,
        starts_at_noise_floor,
        starts: opts.starts,
    })
}

/// First-order series system over design points sorted by β: exact for one or two points,
/// otherwise Ditlevsen's (1979) bounds `P₁ + Σᵢ max(0, Pᵢ − Σ_{j<i} Pᵢⱼ) ≤ P ≤ Σᵢ Pᵢ − Σ_{i≥2} max_{j<i} Pᵢⱼ`
/// with the upper bound as the (conservative) estimate.
pub(crate) fn series_system(points: &[DesignPoint]) -> (f64, (f64, f64)) {
    let p: Vec<f64> = points.iter().map(|d| d.pf).collect();
    let joint = |i: usize, j: usize| -> f64 {
        let rho = dot(&points[i].alpha, &points[j].alpha).clamp(-1.0, 1.0);
        bivariate_normal_cdf(-points[i].beta, -points[j].beta, rho)
    };
    match points.len() {
        1 => (p[0], (p[0], p[0])),
        2 => {
            let v = (p[0] + p[1] - joint(0, 1)).clamp(0.0, 1.0);
            (v, (v, v))
        }
        _ => {
            let mut lower = p[0];
            let mut upper = p[0];
            for (i, pi) in p.iter().enumerate().skip(1) {
                let pij: Vec<f64> = (0..i).map(|j| joint(i, j)).collect();
                lower += (pi - pij.iter().sum::<f64>()).max(0.0);
                upper += pi - pij.iter().copied().fold(0.0, f64::max);
            }
            let lower = lower.clamp(0.0, 1.0);
            let upper = upper.clamp(lower, 1.0);
            (upper, (lower, upper))
        }
    }
}

/// Bivariate standard normal cdf `Φ₂(a, b; ρ) = P(X ≤ a, Y ≤ b)`, corr(X, Y) = ρ, by Sheppard's
/// formula `Φ(a)Φ(b) + (1/2π) ∫₀^{asin ρ} exp(−(a² + b² − 2ab sin θ)/(2cos²θ)) dθ` (see Genz 2004,
/// Statistics and Computing 14, §2) with adaptive Gauss–Kronrod quadrature to ~1e-15; `ρ = ±1` in
/// closed form.
pub fn bivariate_normal_cdf(a: f64, b: f64, rho: f64) -> f64 {
    if rho >= 1.0 - 1e-15 {
        return phi(a.min(b));
    }
    if rho <= -1.0 + 1e-15 {
        return (phi(a) - phi(-b)).max(0.0);
    }
    let top = rho.asin();
    let f = |t: f64| {
        let (s, c) = t.sin_cos();
        (-(a * a + b * b - 2.0 * a * b * s) / (2.0 * c * c)).exp()
    };
    let integral = integrate(&f, 0.0, top, 1e-16, 1e-13);
    (phi(a) * phi(b) + integral / std::f64::consts::TAU).clamp(0.0, 1.0)
}

/// The performance-measure approach of inverse FORM (Tu, Choi & Park 1999): the minimum of `G`
/// over the sphere `‖u‖ = β`, by the advanced mean-value iteration `u ← −β ∇G/‖∇G‖` from the
/// starts FORM uses (the origin's steepest descent, then ± seeded random directions). For a
/// limit state `G = c − r(u)` this is the response `r` that FORM would put at reliability index
/// β. Returns the smallest `G` found and the evaluations.
///
/// # Errors
/// No inputs, bad options (as [`form`]), β not positive and finite, or no start that reaches a
/// finite gradient.
pub fn pma(g: &dyn LimitStateU, beta: f64, opts: &FormOptions) -> Result<(f64, usize)> {
    pma_point(g, beta, opts).map(|(value, _, evaluations)| (value, evaluations))
}

/// A local minimum of inverse FORM: the value of `G` and the point `u` on the sphere.
pub type PmaPoint = (f64, Vec<f64>);

/// [`pma`] with the point where the smallest `G` was found (on the sphere): the most probable
/// point of inverse FORM, where the derivative of the minimum with respect to a parameter of `G`
/// is that parameter's partial derivative (the envelope theorem), as tolerance allocation uses.
///
/// # Errors
/// As [`pma`].
pub fn pma_point(g: &dyn LimitStateU, beta: f64, opts: &FormOptions) -> Result<(f64, Vec<f64>, usize)> {
    pma_points(g, beta, opts).map(|(mut points, evaluations)| {
        let (value, u) = points.swap_remove(0);
        (value, u, evaluations)
    })
}

/// Every distinct local minimum of `G` on the sphere that the starts of [`pma`] converge to (the
/// smallest first; points closer than `10⁻³ β` are one), for constraints that are the maximum
/// of several smooth pieces (tolerance allocation on `‖δp‖`, where each design point direction
/// is one piece).
///
/// # Errors
/// As [`pma`].
pub fn pma_points(g: &dyn LimitStateU, beta: f64, opts: &FormOptions) -> Result<(Vec<PmaPoint>, usize)> {
    let n = g.dim();
    if n == 0 {
        return Err(invalid("form", "the limit state has no inputs: give at least one random input"));
    }
    if !(beta > 0.0 && beta.is_finite()) {
        return Err(invalid("beta", format!("the reliability index {beta} must be a positive number")));
    }
    if opts.starts == 0 || opts.max_iterations == 0 || !(opts.tolerance > 0.0 && opts.tolerance < 1.0) {
        return Err(invalid("form", "give at least one start, one iteration and a tolerance in (0, 1)"));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let (mut u, mut grad, mut next, mut direction) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut best = f64::INFINITY;
    let mut best_u = vec![0.0; n];
    let mut found: Vec<PmaPoint> = Vec::new();
    let mut evaluations = 0;
    for start in 0..opts.starts {
        if start == 0 {
            u.fill(0.0);
        } else {
            if start % 2 == 1 {
                random_direction(&mut rng, &mut direction);
            }
            let sign = if start % 2 == 1 { 1.0 } else { -1.0 };
            for (x, d) in u.iter_mut().zip(&direction) {
                *x = sign * beta * d;
            }
        }
        for _ in 0..opts.max_iterations {
            let value = g.value_gradient(&u, &mut grad);
            evaluations += 1;
            let on_sphere = (dot(&u, &u).sqrt() - beta).abs() <= 1e-9 * beta;
            if on_sphere && value.is_finite() && value < best {
                best = value;
                best_u.clone_from(&u);
            }
            let norm = dot(&grad, &grad).sqrt();
            if !(norm > 0.0 && norm.is_finite()) {
                break;
            }
            for (x, gi) in next.iter_mut().zip(&grad) {
                *x = -beta * gi / norm;
            }
            let step = next.iter().zip(&u).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
            std::mem::swap(&mut u, &mut next);
            if step <= opts.tolerance * beta {
                let value = g.value_gradient(&u, &mut grad);
                evaluations += 1;
                if value.is_finite() && value < best {
                    best = value;
                    best_u.clone_from(&u);
                }
                if value.is_finite() {
                    let near = |v: &Vec<f64>| {
                        v.iter().zip(&u).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt() < 1e-3 * beta
                    };
                    if !found.iter().any(|(_, v)| near(v)) {
                        found.push((value, u.clone()));
                    }
                }
                break;
            }
        }
    }
    if best.is_finite() {
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        if found.first().is_none_or(|(v, _)| *v > best) {
            found.insert(0, (best, best_u));
        }
        Ok((found, evaluations))
    } else {
        Err(Error::NotConverged {
            what: "inverse FORM".into(),
            message: format!(
                "no start reached the sphere ‖u‖ = {beta} with a finite gradient: add starts or check the model there"
            ),
        })
    }
}
