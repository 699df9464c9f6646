//! FORM (iHLRF with several starts) against closed forms and a published case.

#![allow(clippy::needless_range_loop)] // index loops over u, α and the references together

mod common;

use kinrel::reliability::form::{FormOptions, LimitStateU, bivariate_normal_cdf, form};

use common::phi;

/// A limit state from a closure returning G and filling the gradient.
struct Fn<F: std::ops::Fn(&[f64], &mut [f64]) -> f64 + Sync>(usize, F);

impl<F: std::ops::Fn(&[f64], &mut [f64]) -> f64 + Sync> LimitStateU for Fn<F> {
    fn dim(&self) -> usize {
        self.0
    }
    fn value_gradient(&self, u: &[f64], grad: &mut [f64]) -> f64 {
        (self.1)(u, grad)
    }
}

#[test]
fn linear_limit_state_is_exact_in_one_iteration() {
    // Reference: G = β − aᵀu with ‖a‖ = 1: design point βa, Pf = Φ(−β) exactly; HL-RF from u = 0
    // lands on it in one step. Tolerance 1e-12.
    let a = [0.5, -0.5, 0.5, 0.5];
    let beta = 2.5;
    let g = Fn(4, |u: &[f64], grad: &mut [f64]| {
        grad.iter_mut().zip(&a).for_each(|(g, a)| *g = -a);
        beta - u.iter().zip(&a).map(|(u, a)| u * a).sum::<f64>()
    });
    let r = form(&g, &FormOptions::default()).unwrap();
    assert_eq!(r.design_points.len(), 1);
    assert_eq!(r.starts_converged, r.starts);
    let d = &r.design_points[0];
    assert_eq!(d.start, 0);
    assert_eq!(d.iterations, 1);
    assert!((d.beta - beta).abs() < 1e-12);
    assert!((r.pf - phi(-beta)).abs() < 1e-15 && (r.pf_series - r.pf).abs() < 1e-15);
    for i in 0..4 {
        assert!((d.u[i] - beta * a[i]).abs() < 1e-12);
        assert!((d.alpha[i] - a[i]).abs() < 1e-12);
        assert!((d.importance()[i] - a[i] * a[i]).abs() < 1e-12);
    }
}

#[test]
fn curved_limit_state_with_known_design_point() {
    // Reference: G = β − (u1 + u2)/√2 + 0.15 (u1 − u2)² − 0.1 u3²: the closest point of G = 0 is
    // u* = β(1, 1, 0)/√2 (there G = 0 and ∇G ∥ u*, and the curvatures 0.3 and −0.2 are below 1/β,
    // so it is a minimum of ‖u‖). Tolerance 1e-6 (the convergence tolerance is 1e-8).
    let beta = 2.0;
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let g = Fn(3, |u: &[f64], grad: &mut [f64]| {
        let d = u[0] - u[1];
        grad[0] = -s + 0.3 * d;
        grad[1] = -s - 0.3 * d;
        grad[2] = -0.2 * u[2];
        beta - s * (u[0] + u[1]) + 0.15 * d * d - 0.1 * u[2] * u[2]
    });
    let opts = FormOptions { tolerance: 1e-8, ..FormOptions::default() };
    let r = form(&g, &opts).unwrap();
    let d = &r.design_points[0];
    assert!((d.beta - beta).abs() < 1e-6, "β = {}", d.beta);
    assert!((d.u[0] - beta * s).abs() < 1e-6 && (d.u[1] - beta * s).abs() < 1e-6 && d.u[2].abs() < 1e-6);
    assert!((d.pf - phi(-beta)).abs() < 1e-7);
}

#[test]
fn symmetric_two_design_points_and_the_exact_series_system() {
    // Reference: G = β² − u1² fails for |u1| ≥ β: design points ±βe₁, α₁ = −α₂ (ρ = −1), so the
    // series estimate is P(|U1| ≥ β) = 2Φ(−β) exactly. The mean is a stationary point (∇G(0) = 0):
    // start 0 cannot converge and must not be reported. Tolerance 1e-9.
    let beta = 1.7;
    let g = Fn(3, |u: &[f64], grad: &mut [f64]| {
        grad[0] = -2.0 * u[0];
        grad[1] = 0.0;
        grad[2] = 0.0;
        beta * beta - u[0] * u[0]
    });
    let r = form(&g, &FormOptions::default()).unwrap();
    assert_eq!(r.design_points.len(), 2, "{:?}", r.design_points);
    assert_eq!(r.starts_converged, r.starts - 1);
    assert!(r.design_points.iter().all(|d| d.start != 0));
    for d in &r.design_points {
        assert!((d.beta - beta).abs() < 1e-9);
        assert!((d.u[0].abs() - beta).abs() < 1e-9);
    }
    assert!(r.design_points[0].u[0] * r.design_points[1].u[0] < 0.0);
    assert!((r.pf - phi(-beta)).abs() < 1e-9);
    assert!((r.pf_series - 2.0 * phi(-beta)).abs() < 1e-9, "{} vs {}", r.pf_series, 2.0 * phi(-beta));
    assert_eq!(r.pf_series_bounds, (r.pf_series, r.pf_series));
}

#[test]
fn failing_mean_gives_a_negative_beta() {
    // Reference: G = −1 + u1 + 0.1 u2² (G(0) = −1: the mean fails). The closest point of G = 0 is
    // (1, 0) with α = −∇G/‖∇G‖ = (−1, 0), so β = α·u* = −1 and Pf = Φ(1) > ½. Tolerance 1e-7.
    let g = Fn(2, |u: &[f64], grad: &mut [f64]| {
        grad[0] = 1.0;
        grad[1] = 0.2 * u[1];
        -1.0 + u[0] + 0.1 * u[1] * u[1]
    });
    let r = form(&g, &FormOptions::default()).unwrap();
    let d = &r.design_points[0];
    assert!((d.beta + 1.0).abs() < 1e-7, "β = {}", d.beta);
    assert!((d.u[0] - 1.0).abs() < 1e-7 && d.u[1].abs() < 1e-6);
    assert!((r.pf - phi(1.0)).abs() < 1e-7 && r.pf > 0.5);
}

#[test]
fn no_failure_surface_is_an_error() {
    // G = 1 + ‖u‖² never reaches 0: no start can converge, and FORM must say so.
    let g = Fn(3, |u: &[f64], grad: &mut [f64]| {
        grad.iter_mut().zip(u).for_each(|(g, u)| *g = 2.0 * u);
        1.0 + u.iter().map(|x| x * x).sum::<f64>()
    });
    let err = form(&g, &FormOptions::default()).unwrap_err().to_string();
    assert!(err.contains("converged"), "{err}");
    // Non-finite gradients everywhere: also an error, never a number.
    let nan = Fn(2, |_: &[f64], grad: &mut [f64]| {
        grad.fill(f64::NAN);
        1.0
    });
    assert!(form(&nan, &FormOptions::default()).is_err());
}

#[test]
fn openturns_cantilever_reference() {
    // Reference: OpenTURNS lib/test/t_FORM_std (expected output t_FORM_std.expout): X = (E, F, L, I)
    // normal, means (50, 1, 10, 5), σ = 1, corr(E, F) = 0.5; failure −F L³/(3 E I) < −3. With the
    // Cholesky map E = 50 + u1, F = 1 + 0.5u1 + √0.75 u2, L = 10 + u3, I = 5 + u4, the published
    // values are β = 1.0224, Pf = 0.153295, u* = (0.39996, 0.74756, 0.45747, −0.34238) and importance
    // factors u*²/β² = (0.15303, 0.53462, 0.20021, 0.11214). Tolerance: the printed digits (±1 in
    // the last).
    let r75 = 0.75_f64.sqrt();
    let g = Fn(4, |u: &[f64], grad: &mut [f64]| {
        let (e, f, l, i) = (50.0 + u[0], 1.0 + 0.5 * u[0] + r75 * u[1], 10.0 + u[2], 5.0 + u[3]);
        let y = f * l.powi(3) / (3.0 * e * i);
        // G = 3 − y; ∂y/∂x chained through x(u).
        let (dy_de, dy_df, dy_dl, dy_di) = (-y / e, y / f, 3.0 * y / l, -y / i);
        grad[0] = -(dy_de + 0.5 * dy_df);
        grad[1] = -(r75 * dy_df);
        grad[2] = -dy_dl;
        grad[3] = -dy_di;
        3.0 - y
    });
    let r = form(&g, &FormOptions { tolerance: 1e-10, ..FormOptions::default() }).unwrap();
    let d = &r.design_points[0];
    assert!((d.beta - 1.0224).abs() < 1e-4, "β = {}", d.beta);
    assert!((r.pf - 0.153295).abs() < 1e-6, "Pf = {}", r.pf);
    let expected = [0.39996, 0.74756, 0.45747, -0.34238];
    let importance = [0.15303, 0.53462, 0.20021, 0.11214];
    for k in 0..4 {
        assert!((d.u[k] - expected[k]).abs() < 1e-5, "u*[{k}] = {}", d.u[k]);
        assert!((d.importance()[k] - importance[k]).abs() < 1e-5, "importance[{k}]");
    }
}

#[test]
fn three_design_points_use_ditlevsen_bounds() {
    // Reference: G = min(β1 − u1, β2 + u1, β3 − u2), a union of three half-planes with design points
    // β1e₁, −β2e₁, β3e₂. Exact union probability 1 − (Φ(β1) − Φ(−β2))Φ(β3); it must lie within the
    // Ditlevsen bounds and the estimate is the upper bound. Tolerance 1e-9 on the design points.
    let (b1, b2, b3) = (2.0, 2.5, 1.8);
    let g = Fn(2, |u: &[f64], grad: &mut [f64]| {
        let parts = [(b1 - u[0], [-1.0, 0.0]), (b2 + u[0], [1.0, 0.0]), (b3 - u[1], [0.0, -1.0])];
        let (v, gr) = parts.iter().copied().min_by(|x, y| x.0.total_cmp(&y.0)).unwrap();
        grad.copy_from_slice(&gr);
        v
    });
    let r = form(&g, &FormOptions { starts: 25, start_radius: 1.5, ..FormOptions::default() }).unwrap();
    let betas: Vec<f64> = r.design_points.iter().map(|d| d.beta).collect();
    assert_eq!(betas.len(), 3, "{betas:?}");
    for (got, want) in betas.iter().zip([b3, b1, b2]) {
        assert!((got - want).abs() < 1e-9, "{betas:?}");
    }
    let exact = 1.0 - (phi(b1) - phi(-b2)) * phi(b3);
    let (lo, hi) = r.pf_series_bounds;
    assert!(lo <= exact + 1e-15 && exact <= hi + 1e-15, "{lo} ≤ {exact} ≤ {hi}");
    assert_eq!(r.pf_series, hi);
    // In β order (A₃, A₁, A₂) the upper bound is Σ P_i − P(A₁ ∩ A₃) − max(P(A₂ ∩ A₃), P(A₂ ∩ A₁)),
    // with P(A₁ ∩ A₂) = 0 (opposite normals) and the others products (orthogonal normals).
    let upper = phi(-b1) + phi(-b2) + phi(-b3) - phi(-b1) * phi(-b3) - phi(-b2) * phi(-b3);
    assert!((hi - upper).abs() < 1e-12, "{hi} vs {upper}");
}

#[test]
fn bivariate_normal_against_closed_forms_and_quadrature() {
    // Reference: Φ₂(0, 0; ρ) = ¼ + asin(ρ)/(2π) (Sheppard 1899); Φ₂(a, b; 0) = Φ(a)Φ(b); and
    // Φ₂(a, b; ρ) = ∫_{−∞}^a φ(x) Φ((b − ρx)/√(1 − ρ²)) dx by composite Simpson (200 000 panels on
    // [−12, a]). Tolerance 1e-12.
    for &rho in &[-0.99, -0.6, 0.0, 0.3, 0.95] {
        let want = 0.25 + f64::asin(rho) / std::f64::consts::TAU;
        assert!((bivariate_normal_cdf(0.0, 0.0, rho) - want).abs() < 1e-13, "ρ = {rho}");
    }
    assert!((bivariate_normal_cdf(-1.2, 0.7, 0.0) - phi(-1.2) * phi(0.7)).abs() < 1e-14);
    let pdf = |x: f64| (-0.5 * x * x).exp() / std::f64::consts::TAU.sqrt();
    for &(a, b, rho) in &[(-1.0, 0.5, 0.7), (-2.0, -2.5, -0.8), (1.5, -0.3, 0.999), (-3.0, -3.0, 0.5)] {
        let n = 200_000;
        let (lo, hi) = (-12.0, a);
        let h = (hi - lo) / f64::from(n);
        let f = |x: f64| pdf(x) * phi((b - rho * x) / (1.0 - rho * rho).sqrt());
        let mut s = f(lo) + f(hi);
        for i in 1..n {
            s += f(lo + f64::from(i) * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        let want = s * h / 3.0;
        let got = bivariate_normal_cdf(a, b, rho);
        assert!((got - want).abs() < 1e-12, "Φ₂({a}, {b}; {rho}) = {got} vs {want}");
    }
    // ρ = ±1 in closed form.
    assert!((bivariate_normal_cdf(0.3, -0.2, 1.0) - phi(-0.2)).abs() < 1e-15);
    assert!((bivariate_normal_cdf(0.3, -0.2, -1.0) - (phi(0.3) - phi(0.2))).abs() < 1e-15);
}

#[test]
fn bad_options_are_errors() {
    let g = Fn(1, |u: &[f64], grad: &mut [f64]| {
        grad[0] = -1.0;
        2.0 - u[0]
    });
    for opts in [
        FormOptions { starts: 0, ..FormOptions::default() },
        FormOptions { start_radius: 0.0, ..FormOptions::default() },
        FormOptions { tolerance: f64::NAN, ..FormOptions::default() },
        FormOptions { max_iterations: 0, ..FormOptions::default() },
    ] {
        assert!(form(&g, &opts).is_err());
    }
    assert!(form(&Fn(0, |_: &[f64], _: &mut [f64]| 1.0), &FormOptions::default()).is_err());
}

/// Starts and iterations past FORM's limits are refused before the search (a billion starts ran
/// for hours); a search that finds no design point says which options help. Reference: G = 1 has
/// no failure domain, so no start can converge to G = 0.
#[test]
fn form_bounds_and_the_no_convergence_message() {
    let g = Fn(2, |_: &[f64], grad: &mut [f64]| {
        grad.fill(0.0);
        1.0
    });
    let opts = FormOptions { starts: 1_000_000_000, ..FormOptions::default() };
    let e = form(&g, &opts).unwrap_err().to_string();
    assert!(e.contains("`form.starts`") && e.contains("1000000000") && e.contains("--form-starts"), "{e}");
    let e = form(&g, &FormOptions::default()).unwrap_err().to_string();
    assert!(e.contains("none of the 7 starts converged") && e.contains("--form-starts") && e.contains("mcs"), "{e}");
}
