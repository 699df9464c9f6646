//! The exact pose-error model's fast evaluation and its analytic gradient, against independent
//! references: a plain quaternion composition of the perturbed chain (`exp` of each site's twist
//! as printed in the module docs), four-point central differences of `pose_error`, and the
//! linear model's derivatives at `x = 0`.
#![allow(clippy::cast_precision_loss, clippy::format_push_string, clippy::needless_range_loop)]

mod common;

use kinrel::mechanism::Chain;
use kinrel::mechanism::chain::{Dimension, JointKind, Site};
use kinrel::propagation::PoseErrorModel;
use kinrel::propagation::exact::ExactModel;
use kinrel::propagation::inputs::{CLEARANCE_DIMENSIONS, Inputs, Role};
use kinrel::propagation::linear::LinearModel;
use kinrel::se3::{Iso3, Twist, exp_twist, pose_difference};
use kinrel::study::{Study, parse_spec};
use kinrel::uncertainty::Uncertain;
use nalgebra::Matrix6xX;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use common::{example, load_example};

fn deg(q: &[f64]) -> Vec<f64> {
    q.iter().map(|v| v.to_radians()).collect()
}

/// The perturbed chain composed factor by factor in quaternions with `exp_twist`, exactly as the
/// model is defined: `B · Π_j (F_j · P_B · M_j · P_A · exp(δe_j)) · T_tool · P_T`, where each site's
/// `P = Π exp(x_i ξ_i)` is the product of its terms in order (the exactly perturbed DH chain).
fn reference_pose(chain: &Chain, inputs: &Inputs, q: &[f64], x: &[f64]) -> Iso3 {
    let site_twist = |site: Site| {
        let terms: Vec<_> = inputs.terms.iter().filter(|t| t.site == site).collect();
        (!terms.is_empty())
            .then(|| terms.iter().fold(Iso3::identity(), |acc, t| acc * exp_twist(&(t.twist * t.slot.get(x)))))
    };
    let mut t = chain.base;
    for (j, (joint, &v)) in chain.joints.iter().zip(q).enumerate() {
        t *= joint.fixed;
        if let Some(p) = site_twist(Site::BeforeMotion(j)) {
            t *= p;
        }
        t *= joint.motion(v);
        if let Some(p) = site_twist(Site::AfterMotion(j)) {
            t *= p;
        }
        for c in inputs.clearances.iter().filter(|c| c.joint == j) {
            t *= exp_twist(&c.screw(x));
        }
    }
    t *= chain.tool;
    if let Some(p) = site_twist(Site::Tool) {
        t *= p;
    }
    t
}

fn random_dh_chain(rng: &mut ChaCha8Rng, convention: &str, length_unit: &str, size: f64) -> Chain {
    let mut rows = String::new();
    for i in 0..6 {
        let kind = if i == 1 || i == 4 { "prismatic" } else { "revolute" };
        rows += &format!(
            "  {{ kind = \"{kind}\", alpha = {:.4}, a = {:.4}, d = {:.4}, theta = {:.4} }},\n",
            rng.random::<f64>() * 3.0 - 1.5,
            rng.random::<f64>() * size,
            (rng.random::<f64>() - 0.5) * size,
            rng.random::<f64>() * 2.0 - 1.0
        );
    }
    let text = format!(
        "[robot]\nname = \"random {convention}\"\ndh = \"{convention}\"\nlength_unit = \"{length_unit}\"\nangle_unit = \"rad\"\n\
         joints = [\n{rows}]\ntool = {{ alpha = 0.3, a = {:.4}, d = {:.4}, theta = 0.2 }}\n\
         base = {{ xyz = [0.1, -0.2, 0.3], rpy = [0.1, 0.2, 0.3] }}\n",
        0.2 * size,
        0.3 * size
    );
    let path = example("inline.toml");
    Study::from_spec(parse_spec(&text, &path).unwrap(), &path).unwrap().scenario.chain().clone()
}

/// Every input kind uncertain: all five clearance parameters of every joint, every joint error,
/// every DH parameter deviation (standard normal placeholders: the tests choose `x`).
fn all_inputs(chain: &Chain) -> Inputs {
    let u = Uncertain::Normal { mean: 0.0, std: 1.0 };
    let mut inputs = Inputs::default();
    for j in 0..chain.dof() {
        inputs.add_clearance_unchecked("", j, [u; 5]);
    }
    for j in 0..chain.dof() {
        inputs.add_joint_error_unchecked("", chain, j, u);
    }
    for k in 0..chain.link_parameters.len() {
        inputs.add_link_error_unchecked("", chain, k, u);
    }
    inputs
}

/// A typical magnitude of each parameter, `len` for lengths, `ang` for angles, 1 for γ.
fn scales(chain: &Chain, inputs: &Inputs, len: f64, ang: f64) -> Vec<f64> {
    inputs
        .parameters
        .iter()
        .map(|p| match p.role {
            Role::Clearance { component: 2, .. } => 1.0,
            Role::Clearance { component, .. } => match CLEARANCE_DIMENSIONS[component] {
                Dimension::Angle => ang,
                Dimension::Length => len,
            },
            Role::JointError { joint } => match chain.joints[joint].kind {
                JointKind::Revolute => ang,
                JointKind::Prismatic => len,
            },
            Role::LinkError { parameter } => match chain.link_parameters[parameter].dimension {
                Dimension::Angle => ang,
                Dimension::Length => len,
            },
        })
        .collect()
}

/// A random `x` far from 0: each entry ±(0.5 … 1.5)·scale, γ anywhere in [−2π, 4π].
fn random_x(inputs: &Inputs, scale: &[f64], rng: &mut ChaCha8Rng) -> Vec<f64> {
    inputs
        .parameters
        .iter()
        .zip(scale)
        .map(|(p, s)| {
            if matches!(p.role, Role::Clearance { component: 2, .. }) {
                rng.random::<f64>() * 6.0 * std::f64::consts::PI - 2.0 * std::f64::consts::PI
            } else {
                let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
                let mag = s * (0.5 + rng.random::<f64>());
                // clearance magnitudes (β_xy, b_xy) are non-negative in studies; keep them so
                if matches!(p.role, Role::Clearance { component: 1 | 3, .. }) { mag } else { sign * mag }
            }
        })
        .collect()
}

/// `∂δp/∂x` by the four-point central difference `(8(f(h) − f(−h)) − (f(2h) − f(−2h)))/(12h)`
/// (truncation O(h⁴)), `h_i = step · scale_i`.
fn central_differences(model: &ExactModel, x: &[f64], scale: &[f64], step: f64) -> Matrix6xX<f64> {
    let mut jac = Matrix6xX::zeros(x.len());
    for i in 0..x.len() {
        let h = step * scale[i];
        let f = |d: f64| {
            let mut y = x.to_vec();
            y[i] += d;
            model.pose_error(&y)
        };
        let col = ((f(h) - f(-h)) * 8.0 - (f(2.0 * h) - f(-2.0 * h))) / (12.0 * h);
        jac.set_column(i, &col);
    }
    jac
}

struct Case {
    name: String,
    chain: Chain,
    inputs: Inputs,
    q: Vec<f64>,
    scale: Vec<f64>,
}

/// The 3R arm (15 clearance parameters) and the SOFM arm (12 inputs) as in their examples, the
/// same two robots with every input kind, and random standard and modified DH chains (two
/// prismatic joints, base and tool) in m and in mm with every input kind, small and large.
fn cases() -> Vec<Case> {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut out = Vec::new();
    let s3 = load_example("fuzzy-3r.toml");
    let q3 = deg(&[-2.866, -29.023, -14.280]);
    let s6 = load_example("sofm-6dof-normal.toml");
    let q6 = deg(&[15.94, -87.43, -2.62, 0.0, 90.06, 61.68]);
    for (name, study, q, len, ang) in [("fuzzy 3R", &s3, &q3, 1e-3, 0.02), ("SOFM 6-DOF", &s6, &q6, 1.0, 0.02)] {
        let chain = study.scenario.chain().clone();
        let scale = scales(&chain, study.scenario.inputs(), len, ang);
        out.push(Case {
            name: format!("{name} example"),
            chain,
            inputs: study.scenario.inputs().clone(),
            q: q.clone(),
            scale,
        });
        let chain = study.scenario.chain().clone();
        let inputs = all_inputs(&chain);
        let scale = scales(&chain, &inputs, len, ang);
        out.push(Case { name: format!("{name} all inputs"), chain, inputs, q: q.clone(), scale });
    }
    // angles up to 0.075 rad (short Taylor sin/cos in the model) and up to 0.45 rad (reduction)
    for (conv, unit, size, ang) in [
        ("standard", "m", 0.3, 0.05),
        ("modified", "m", 0.3, 0.05),
        ("standard", "mm", 300.0, 0.3),
        ("modified", "mm", 300.0, 0.3),
    ] {
        let chain = random_dh_chain(&mut rng, conv, unit, size);
        let q: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => rng.random::<f64>() * 6.0 - 3.0,
                JointKind::Prismatic => (rng.random::<f64>() - 0.5) * size,
            })
            .collect();
        let inputs = all_inputs(&chain);
        let scale = scales(&chain, &inputs, 0.01 * size, ang);
        out.push(Case { name: format!("random {conv} DH ({unit})"), chain, inputs, q, scale });
    }
    out
}

// Reference: the perturbed chain composed in quaternions by `exp_twist` (the model's definition,
// independent of the rotation-matrix evaluation and its folding of sites). Tolerance: 1e-13
// relative to ‖δr‖, ‖δt‖, plus rounding of the poses themselves (2e-15 rad, 1e-15 · reach).
// Also: translation_error, rotation_error and perturbed_pose agree with pose_error, and the
// batch path with single evaluations.
#[test]
fn exact_model_equals_the_reference_composition() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for case in cases() {
        let model = ExactModel::new(&case.chain, &case.inputs, &case.q).unwrap();
        let nominal = case.chain.pose(&case.q);
        let reach = case.chain.reach();
        let mut xs = Vec::new();
        let mut singles = Vec::new();
        for _ in 0..50 {
            let x = random_x(&case.inputs, &case.scale, &mut rng);
            let want = pose_difference(&reference_pose(&case.chain, &case.inputs, &case.q, &x), &nominal);
            let got = model.pose_error(&x);
            let (wr, wt) = (want.fixed_rows::<3>(0).into_owned(), want.fixed_rows::<3>(3).into_owned());
            let (gr, gt) = (got.fixed_rows::<3>(0).into_owned(), got.fixed_rows::<3>(3).into_owned());
            assert!((gr - wr).norm() <= 1e-13 * wr.norm() + 2e-15, "{}: δr {gr} vs {wr}", case.name);
            assert!((gt - wt).norm() <= 1e-13 * wt.norm() + 1e-15 * reach, "{}: δt {gt} vs {wt}", case.name);
            assert!((model.translation_error(&x) - gt).norm() <= 1e-15 * reach, "{}", case.name);
            assert!((model.rotation_error(&x) - gr).norm() <= 1e-15, "{}", case.name);
            let pose = model.perturbed_pose(&x);
            assert!((pose_difference(&pose, &nominal) - got).norm() <= 1e-13 * got.norm() + 1e-14 * reach);
            xs.extend_from_slice(&x);
            singles.push(got);
        }
        check_batches(&model, &xs, &singles, reach, &case.name);
    }
}

/// The batch paths (two samples side by side where the chain allows) against single
/// evaluations: 1e-14 relative + 1e-15 · reach; an odd number of samples (a single one at the end);
/// the column layout equal to the rows' batch bit for bit.
fn check_batches(model: &ExactModel, xs: &[f64], singles: &[Twist], reach: f64, name: &str) {
    let n = singles.len() - 1;
    let xs = &xs[..n * model.dim()];
    let mut batch = vec![Twist::zeros(); n];
    model.pose_error_batch(xs, &mut batch);
    let mut trans = vec![nalgebra::Vector3::zeros(); n];
    model.translation_error_batch(xs, &mut trans);
    // The column layout of block sampling (stride larger than n) gives the batch's bits.
    let (d, stride) = (model.dim(), n + 3);
    let mut columns = vec![f64::NAN; d * stride];
    for (j, x) in xs.chunks_exact(d).enumerate() {
        for (i, v) in x.iter().enumerate() {
            columns[i * stride + j] = *v;
        }
    }
    let mut by_columns = vec![nalgebra::Vector3::zeros(); n];
    model.translation_error_columns(&columns, stride, &mut by_columns);
    assert_eq!(by_columns, trans, "{name}: columns vs rows");
    for k in 0..n {
        let tol = 1e-14 * singles[k].norm() + 1e-15 * reach;
        assert!((batch[k] - singles[k]).norm() <= tol, "{name} sample {k}: {} vs {}", batch[k], singles[k]);
        assert!((trans[k] - singles[k].fixed_rows::<3>(3)).norm() <= tol, "{name} sample {k}");
    }
}

// Reference: single evaluations (themselves checked against the quaternion composition above);
// batches on chains where the two-sample path applies: the SOFM example and random standard and
// modified DH chains with joint errors and the DH deviations that act as translations or z
// screws (no clearances, nothing at the tool); and, for the fallback, the 3R example.
#[test]
fn batch_paths_equal_single_evaluations() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut cases = Vec::new();
    let s6 = load_example("sofm-6dof-normal.toml");
    cases.push((
        "SOFM",
        s6.scenario.chain().clone(),
        s6.scenario.inputs().clone(),
        deg(&[15.94, -87.43, -2.62, 0.0, 90.06, 61.68]),
    ));
    let s3 = load_example("fuzzy-3r.toml");
    cases.push(("3R", s3.scenario.chain().clone(), s3.scenario.inputs().clone(), deg(&[-2.866, -29.023, -14.280])));
    for conv in ["standard", "modified"] {
        let chain = random_dh_chain(&mut rng, conv, "m", 0.3);
        let u = Uncertain::Normal { mean: 0.0, std: 1.0 };
        let mut inputs = Inputs::default();
        for j in 0..chain.dof() {
            inputs.add_joint_error_unchecked("", &chain, j, u);
        }
        for (k, p) in chain.link_parameters.iter().enumerate() {
            if p.site != Site::Tool && !p.name.starts_with("alpha") {
                inputs.add_link_error_unchecked("", &chain, k, u);
            }
        }
        let q: Vec<f64> = (0..chain.dof()).map(|_| rng.random::<f64>() * 2.0 - 1.0).collect();
        cases.push((conv, chain, inputs, q));
    }
    for (name, chain, inputs, q) in cases {
        let model = ExactModel::new(&chain, &inputs, &q).unwrap();
        // rotation errors above and below the log's series switch (sin θ = 0.1)
        for ang in [0.3, 0.005] {
            let scale = scales(&chain, &inputs, 0.01 * chain.reach(), ang);
            let mut xs = Vec::new();
            let mut singles = Vec::new();
            for _ in 0..41 {
                let x = random_x(&inputs, &scale, &mut rng);
                singles.push(model.pose_error(&x));
                xs.extend_from_slice(&x);
            }
            check_batches(&model, &xs, &singles, chain.reach(), name);
        }
    }
}

// Reference: the same composition with some inputs crisp (constants folded into the fixed
// transforms) and a γ far outside [0, 2π] (range reduction); same tolerances.
#[test]
fn crisp_inputs_are_folded_exactly() {
    let study = load_example("sofm-6dof-normal.toml");
    let chain = study.scenario.chain();
    let q = deg(&[15.94, -87.43, -2.62, 0.0, 90.06, 61.68]);
    let mut inputs = Inputs::default();
    let u = Uncertain::Normal { mean: 0.0, std: 1.0 };
    let c = Uncertain::Crisp;
    inputs.add_clearance_unchecked("", 1, [c(1e-3), u, c(-40.0), u, c(0.2)]);
    inputs.add_clearance_unchecked("", 3, [c(2e-3), c(1e-3), c(1e4), c(0.1), c(0.05)]);
    inputs.add_joint_error_unchecked("", chain, 0, c(0.01));
    inputs.add_joint_error_unchecked("", chain, 2, u);
    for (k, p) in chain.link_parameters.iter().enumerate() {
        let v = if p.name.starts_with('a') { u } else { c(if p.dimension == Dimension::Angle { 0.003 } else { 0.4 }) };
        inputs.add_link_error_unchecked("", chain, k, v);
    }
    let model = ExactModel::new(chain, &inputs, &q).unwrap();
    let nominal = chain.pose(&q);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..20 {
        let x: Vec<f64> = (0..inputs.dim()).map(|_| rng.random::<f64>() - 0.25).collect();
        let want = pose_difference(&reference_pose(chain, &inputs, &q, &x), &nominal);
        let got = model.pose_error(&x);
        assert!((got - want).norm() <= 1e-13 * want.norm() + 1e-15 * chain.reach(), "{got} vs {want}");
    }
}

// Reference: four-point central differences of `pose_error`, h = 1e-4 · scale (truncation
// ~(1e-4)⁴, rounding ~1e-16·reach/h), at random x far from 0 (rotations up to ~0.5 rad in the
// random chains, so that the nonlinear terms matter); tolerance 1e-7 relative to the Jacobian's
// largest column (the units of the columns differ). Also the first part of
// pose_error_and_jacobian is pose_error.
#[test]
fn analytic_gradient_equals_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for case in cases() {
        let model = ExactModel::new(&case.chain, &case.inputs, &case.q).unwrap();
        for _ in 0..3 {
            let x = random_x(&case.inputs, &case.scale, &mut rng);
            let (dp, jac) = model.pose_error_and_jacobian(&x);
            assert!((dp - model.pose_error(&x)).norm() <= 1e-15 * case.chain.reach(), "{}", case.name);
            assert_eq!(jac, model.jacobian_x(&x));
            let fd = central_differences(&model, &x, &case.scale, 1e-4);
            let big = (0..jac.ncols()).map(|i| jac.column(i).norm() * case.scale[i]).fold(0.0, f64::max);
            for i in 0..jac.ncols() {
                let d = (jac.column(i) - fd.column(i)).norm() * case.scale[i];
                assert!(
                    d <= 1e-7 * big,
                    "{} {}: analytic {} vs differences {}",
                    case.name,
                    case.inputs.parameters[i].name,
                    jac.column(i),
                    fd.column(i)
                );
            }
            // the nonlinear terms matter: the gradient at x differs from the one at 0
            let j0 = model.jacobian_x(&vec![0.0; x.len()]);
            assert!((&jac - &j0).norm() > 1e-4 * jac.norm(), "{}: x too close to 0", case.name);
        }
    }
}

// Reference: the linear model's derivatives (`LinearModel::jacobian_x`, adjoint maps of the
// fuzzy paper Eqs. 6–9, itself checked against the geometric Jacobian and rebuilt DH chains in
// tests/propagation.rs): at x = 0 every factor is the identity, so the exact Jacobian equals it
// to 1e-12 relative to its largest column.
#[test]
fn gradient_at_zero_equals_the_linear_model() {
    for case in cases() {
        let zero = vec![0.0; case.inputs.dim()];
        let exact = ExactModel::new(&case.chain, &case.inputs, &case.q).unwrap().jacobian_x(&zero);
        let linear = LinearModel::new(&case.chain, &case.inputs, &case.q).unwrap().jacobian_x(&zero);
        let big = (0..exact.ncols()).map(|i| linear.column(i).norm() * case.scale[i]).fold(0.0, f64::max);
        for i in 0..exact.ncols() {
            let d = (exact.column(i) - linear.column(i)).norm() * case.scale[i];
            assert!(
                d <= 1e-12 * big,
                "{} {}: {} vs {}",
                case.name,
                case.inputs.parameters[i].name,
                exact.column(i),
                linear.column(i)
            );
        }
    }
}

// Reference: the quaternion composition, on a 9-joint modified DH chain with θ = d = 0 in every
// row, so that every α/a deviation is an x-axis screw before the motion and every joint error a
// z rotation after it: 18+ axis rotations, more than the model keeps on the stack. Same
// tolerances as above; the gradient against central differences as above.
#[test]
fn many_axis_rotations_take_the_heap_path() {
    let mut rows = String::new();
    for i in 0..9 {
        rows += &format!(
            "  {{ kind = \"revolute\", alpha = {:.3}, a = {:.3}, d = 0, theta = 0 }},\n",
            0.3 * f64::from(i) - 1.0,
            0.05 * f64::from(i % 4)
        );
    }
    let text = format!(
        "[robot]\nname = \"long\"\ndh = \"modified\"\nlength_unit = \"m\"\nangle_unit = \"rad\"\njoints = [\n{rows}]\n\
         tool = {{ alpha = 0.2, a = 0.1, d = 0.05, theta = 0 }}\n"
    );
    let path = example("inline.toml");
    let chain = Study::from_spec(parse_spec(&text, &path).unwrap(), &path).unwrap().scenario.chain().clone();
    let inputs = all_inputs(&chain);
    let scale = scales(&chain, &inputs, 0.01, 0.2);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let q: Vec<f64> = (0..chain.dof()).map(|_| rng.random::<f64>() * 4.0 - 2.0).collect();
    let model = ExactModel::new(&chain, &inputs, &q).unwrap();
    let nominal = chain.pose(&q);
    for _ in 0..20 {
        let x = random_x(&inputs, &scale, &mut rng);
        let want = pose_difference(&reference_pose(&chain, &inputs, &q, &x), &nominal);
        let got = model.pose_error(&x);
        assert!((got - want).norm() <= 1e-13 * want.norm() + 1e-15 * chain.reach(), "{got} vs {want}");
    }
    let x = random_x(&inputs, &scale, &mut rng);
    let jac = model.jacobian_x(&x);
    let fd = central_differences(&model, &x, &scale, 1e-4);
    let big = (0..jac.ncols()).map(|i| jac.column(i).norm() * scale[i]).fold(0.0, f64::max);
    for i in 0..jac.ncols() {
        assert!((jac.column(i) - fd.column(i)).norm() * scale[i] <= 1e-7 * big, "{}", inputs.parameters[i].name);
    }
}

// Reference: the linear model written out from its public parts, `constant + Σ col_i x_i +
// Σ map_j · screw_j(x)` with the full 6×6 maps (fuzzy paper Eqs. 6–9) and the standard library's
// sin/cos of γ; the folded 3×3 evaluation must agree to 1e-14 relative, for γ anywhere in
// [−2π, 4π], on the 3R arm and on a 6-joint chain (a chunk of four clearances and two more).
#[test]
fn folded_linear_model_equals_the_full_maps() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut chains = vec![(load_example("fuzzy-3r.toml").scenario.chain().clone(), deg(&[-2.866, -29.023, -14.280]))];
    let chain = random_dh_chain(&mut rng, "standard", "m", 0.3);
    let q = vec![0.3; chain.dof()];
    chains.push((chain, q));
    for (chain, q) in chains {
        let inputs = all_inputs(&chain);
        let scale = scales(&chain, &inputs, 1e-3, 0.02);
        let model = LinearModel::new(&chain, &inputs, &q).unwrap();
        assert_eq!(model.clearance_maps().len(), chain.dof());
        for _ in 0..100 {
            let x = random_x(&inputs, &scale, &mut rng);
            let mut want = *model.constant();
            for (i, col) in model.columns() {
                want += col * x[*i];
            }
            for c in model.clearance_maps() {
                let [bz, bxy, g, txy, tz] = c.clearance.slots.map(|s| s.get(&x));
                let (s, co) = g.sin_cos();
                want += c.map * Twist::new(bxy * co, bxy * s, bz, txy * co, txy * s, tz);
            }
            let got = model.pose_error(&x);
            assert!((got - want).norm() <= 1e-14 * want.norm(), "{}: {got} vs {want}", chain.name);
        }
    }
}

/// `∂J/∂x_i` (6 × dim, column j = `∂²δp/∂x_i∂x_j`) by the four-point central difference of an
/// analytic Jacobian, `h = step · scale_i` (truncation O(h⁴)).
fn jacobian_differences(jac: &dyn Fn(&[f64]) -> Matrix6xX<f64>, x: &[f64], i: usize, h: f64) -> Matrix6xX<f64> {
    let at = |d: f64| {
        let mut y = x.to_vec();
        y[i] += d;
        jac(&y)
    };
    ((at(h) - at(-h)) * 8.0 - (at(2.0 * h) - at(-2.0 * h))) / (12.0 * h)
}

/// Checks `model_hessian(x, e_k)` for every entry k of δp against differences of `jac`, scaled by
/// the inputs' scales (entries in the unit of δp); returns the largest scaled entry.
fn check_hessian(
    name: &str,
    model_hessian: &dyn Fn(&[f64], &Twist) -> nalgebra::DMatrix<f64>,
    jac: &dyn Fn(&[f64]) -> Matrix6xX<f64>,
    x: &[f64],
    scale: &[f64],
    floor: f64,
) -> f64 {
    let n = x.len();
    let fd: Vec<Matrix6xX<f64>> = (0..n).map(|i| jacobian_differences(jac, x, i, 1e-3 * scale[i])).collect();
    let mut big: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for k in 0..6 {
        let mut w = Twist::zeros();
        w[k] = 1.0;
        let h = model_hessian(x, &w);
        assert_eq!(h, h.transpose(), "{name}: the Hessian of entry {k} is not symmetric");
        for a in 0..n {
            for b in 0..n {
                let s = scale[a] * scale[b];
                big = big.max(h[(a, b)].abs() * s);
                worst = worst.max((h[(a, b)] - fd[a][(k, b)]).abs() * s);
            }
        }
    }
    assert!(
        worst <= 1e-6 * big + floor,
        "{name}: exact Hessian off the differences by {worst:e} (largest entry {big:e})"
    );
    big
}

// Reference: the exact Hessian of the pose error (one second-order forward-mode pass) against
// four-point central differences of the analytic Jacobian (`pose_error_and_jacobian`, checked
// against differences of the pose error above), steps 1e-3 of each input's scale: truncation
// O(h⁴) ≈ 1e-12, rounding ≈ 1e-13 / 1e-3; tolerance 1e-6 of the largest entry scaled by the
// inputs' scales, plus 1e-13 of the reach. The pass's values and gradients equal the pose error
// and the analytic Jacobian to 1e-12. Cases: every chain of `cases()` (clearances, joint errors,
// every DH deviation, prismatic joints, base and tool) and a URDF arm with origin tolerances
// (general twists, the tool site split into non-commuting runs).
#[test]
fn exact_hessian_equals_differences_of_the_analytic_jacobian() {
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    let mut all = cases();
    let su = load_example("ur5-urdf-tolerances.toml");
    let chain = su.scenario.chain().clone();
    let scale = scales(&chain, su.scenario.inputs(), 1e-3, 0.02);
    all.push(Case {
        name: "UR5 URDF with origin tolerances".into(),
        chain,
        inputs: su.scenario.inputs().clone(),
        q: deg(&[10.0, -60.0, 80.0, -20.0, 90.0, 30.0]),
        scale,
    });
    for case in all {
        let model = ExactModel::new(&case.chain, &case.inputs, &case.q).unwrap();
        let reach = case.chain.reach();
        for _ in 0..2 {
            let x = random_x(&case.inputs, &case.scale, &mut rng);
            let (dp, jac) = model.pose_error_and_jacobian(&x);
            let (dp2, jac2) = model.second_order_parts(&x).unwrap();
            assert!((dp - dp2).norm() <= 1e-14 * reach.max(1.0), "{}: values {dp} vs {dp2}", case.name);
            let jn = jac.norm();
            assert!((&jac - &jac2).norm() <= 1e-12 * jn, "{}: gradients differ", case.name);
            let big = check_hessian(
                &case.name,
                &|x, w| model.pose_error_hessian(x, w).unwrap(),
                &|x| model.jacobian_x(x),
                &x,
                &case.scale,
                1e-13 * reach,
            );
            assert!(big > 0.0, "{}: no curvature", case.name);
        }
    }
}

// Reference: as above for the linear model (fuzzy paper Eqs. 6–9), whose only curvature is the
// clearance screws' (Eq. 1) in γ: the closed-form second derivatives against differences of
// `LinearModel::jacobian_x`; and a model with no clearance has a zero Hessian.
#[test]
fn linear_model_hessian_equals_differences_of_its_jacobian() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for case in cases() {
        let model = LinearModel::new(&case.chain, &case.inputs, &case.q).unwrap();
        let x = random_x(&case.inputs, &case.scale, &mut rng);
        let big = check_hessian(
            &case.name,
            &|x, w| model.pose_error_hessian(x, w).unwrap(),
            &|x| model.jacobian_x(x),
            &x,
            &case.scale,
            1e-13 * case.chain.reach(),
        );
        assert_eq!(big > 0.0, !case.inputs.clearances.is_empty(), "{}", case.name);
    }
}
