//! Closed-chain mechanisms by their loop closure (examples/delta.toml, examples/stewart.toml).

use kinrel::analysis::reliability::{model_at, resolve};
use kinrel::analysis::scenario::Target;
use kinrel::propagation::{ModelKind, PoseErrorModel};
use kinrel::study::Study;
use nalgebra::Vector3;

fn example(name: &str) -> Study {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name);
    Study::load(&path).unwrap()
}

#[test]
fn delta_linear_against_exact_scales_as_s_squared() {
    let study = example("delta.toml");
    let sc = &study.scenario;
    let pose = resolve(sc, &Target::Position(Vector3::new(100.0, 50.0, -900.0))).unwrap();
    let lin = model_at(sc, &pose, ModelKind::Linear).unwrap();
    let ex = model_at(sc, &pose, ModelKind::Exact).unwrap();
    let x0: Vec<f64> = sc.parameters().iter().map(|p| p.value.nominal()).collect();
    for s in [1.0, 0.1, 0.01, 0.001] {
        let x: Vec<f64> = x0.iter().zip(sc.parameters()).map(|(v, p)| if p.name.ends_with("gamma") { *v } else { v * s }).collect();
        let a = lin.pose_error(&x);
        let b = ex.pose_error(&x);
        eprintln!("s={s:e} lin={:?} ex={:?} diff={:e}", a.as_slice(), b.as_slice(), (a - b).norm());
    }
}

#[test]
fn delta_columns_probe() {
    let study = example("delta.toml");
    let sc = &study.scenario;
    let pose = resolve(sc, &Target::Position(Vector3::new(100.0, 50.0, -900.0))).unwrap();
    let lin = model_at(sc, &pose, ModelKind::Linear).unwrap();
    let ex = model_at(sc, &pose, ModelKind::Exact).unwrap();
    let n = sc.parameters().len();
    for k in 0..n {
        let mut x = vec![0.0; n];
        let h = 1e-6;
        x[k] = h;
        let a = lin.pose_error(&x) / h;
        let b = ex.pose_error(&x) / h;
        if (a - b).norm() > 1e-4 * (1.0 + a.norm()) {
            eprintln!("{}: lin={:?} ex={:?}", sc.parameters()[k].name, a.as_slice(), b.as_slice());
        }
    }
}

#[test]
fn delta_passive_jacobian_probe() {
    let study = example("delta.toml");
    let sc = &study.scenario;
    let mech = sc.closed_chain().unwrap();
    let pose = resolve(sc, &Target::Position(Vector3::new(100.0, 50.0, -900.0))).unwrap();
    let theta = pose.q.clone().unwrap();
    let k = mech.passive_jacobian(&theta);
    for (c, &g) in mech.passive.iter().enumerate() {
        let h = 1e-7;
        let mut tp = theta.clone();
        tp[g] += h;
        let mut tm = theta.clone();
        tm[g] -= h;
        let d = (mech.closure_residual(&tp) - mech.closure_residual(&tm)) / (2.0 * h);
        let err = (d - k.column(c)).norm();
        eprintln!("passive {} ({}): fd err {err:e}", g, mech.joints[g].name);
    }
}

#[test]
fn delta_exact_by_rebuilt_chain_probe() {
    let study = example("delta.toml");
    let sc = &study.scenario;
    let mech = sc.closed_chain().unwrap().clone();
    let pose = resolve(sc, &Target::Position(Vector3::new(100.0, 50.0, -900.0))).unwrap();
    let theta = pose.q.clone().unwrap();
    let h = 1e-6;
    // b_z of limb 1's actuated joint: Tz(h) right after its motion = before the next joint's fixed.
    let mut m2 = mech.clone();
    let f = m2.limbs[0].chain.joints[1].fixed;
    m2.limbs[0].chain.joints[1].fixed = kinrel::se3::trans_z(h) * f;
    let act: Vec<f64> = mech.actuated.iter().map(|&g| theta[g]).collect();
    let t2 = m2.direct(&act, Some(&theta)).unwrap();
    let p0 = mech.platform_pose(&theta);
    let p1 = m2.platform_pose(&t2);
    let d = kinrel::se3::pose_difference(&p1, &p0) / h;
    eprintln!("rebuilt: {:?}", d.as_slice());
}

#[test]
fn delta_span_probe() {
    let study = example("delta.toml");
    let sc = &study.scenario;
    let mech = sc.closed_chain().unwrap().clone();
    let pose = resolve(sc, &Target::Position(Vector3::new(100.0, 50.0, -900.0))).unwrap();
    let theta = pose.q.clone().unwrap();
    let q = mech.limb_q(0, &theta);
    let fr = mech.limbs[0].chain.frames(&q);
    let a0 = fr.joints[0].rotation * Vector3::z();
    let j = mech.limbs[0].chain.jacobian(&q);
    let jp = j.columns(1, 4).into_owned();
    let target = nalgebra::Vector6::new(0.0, 0.0, 0.0, a0.x, a0.y, a0.z);
    let svd = jp.clone().svd(true, true);
    let sol = svd.solve(&target, 1e-12).unwrap();
    eprintln!("a0 {:?} residual {:e}", a0.as_slice(), (jp * sol - target).norm());
    for k in 0..5 { let z = fr.joints[k].rotation * Vector3::z(); eprintln!("axis {k}: {:?} origin {:?}", z.as_slice(), fr.joints[k].translation.vector.as_slice()); }
}
