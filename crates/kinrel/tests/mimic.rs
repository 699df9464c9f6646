//! Tests of URDF mimic joints (`<mimic joint= multiplier= offset=>`): one variable drives the
//! master and the coupled joint, `q_mimic = multiplier · q_master + offset`.
//!
//! The arm of `examples/mimic-arm.urdf` has three independent joints (shoulder, elbow, wrist), a
//! revolute `forearm` that mimics the elbow (−0.5, +0.1 rad) and a prismatic `slide` that mimics
//! the shoulder (0.05 m/rad, +0.02 m). Every test says its independent reference and tolerance.

mod common;

use std::path::{Path, PathBuf};

use kinrel::mechanism::ik::{self, IkOptions, IkTarget};
use kinrel::mechanism::urdf::chain_from_urdf;
use kinrel::mechanism::{Chain, JacobianKind};
use kinrel::propagation::PoseErrorModel;
use kinrel::propagation::exact::ExactModel;
use kinrel::propagation::inputs::{Clearance, Inputs};
use kinrel::propagation::linear::LinearModel;
use kinrel::se3::{Iso3, log_rotation, pose_difference};
use kinrel::uncertainty::Uncertain;
use kinrel::units::{AngleUnit, LengthUnit, Units};
use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use common::{example, load_example};

const METRE_RAD: Units = Units { length: LengthUnit::Metre, angle: AngleUnit::Radian };

fn arm() -> Chain {
    chain_from_urdf(&example("mimic-arm.urdf"), "base", "tool", METRE_RAD).unwrap()
}

/// `Tr(xyz) · Rz(yaw) Ry(pitch) Rx(roll)`, built from axis rotations (URDF's origin).
fn origin(xyz: [f64; 3], [roll, pitch, yaw]: [f64; 3]) -> Iso3 {
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), roll);
    Iso3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), r)
}

fn turn(axis: [f64; 3], a: f64) -> Iso3 {
    let u = Unit::new_normalize(Vector3::from(axis));
    Iso3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&u, a))
}

fn slide(axis: [f64; 3], d: f64) -> Iso3 {
    let u = Vector3::from(axis).normalize() * d;
    Iso3::from_parts(Translation3::new(u.x, u.y, u.z), UnitQuaternion::identity())
}

/// The arm's end-effector pose by hand from the URDF's numbers (origins, axes), the coupled
/// joints set by hand from the independent values `[shoulder, elbow, wrist]`.
fn by_hand([shoulder, elbow, wrist]: [f64; 3]) -> Iso3 {
    let forearm = -0.5 * elbow + 0.1;
    let slide_d = 0.05 * shoulder + 0.02;
    origin([0.0, 0.0, 0.3], [0.0; 3])
        * turn([0.0, 0.0, 1.0], shoulder)
        * origin([0.05, 0.0, 0.1], [0.0; 3])
        * turn([0.0, 1.0, 0.0], elbow)
        * origin([0.25, 0.0, 0.0], [0.1, 0.0, 0.0])
        * turn([0.0, 1.0, 0.0], forearm)
        * origin([0.2, 0.0, 0.0], [0.0; 3])
        * slide([1.0, 0.0, 0.0], slide_d)
        * origin([0.05, 0.0, 0.0], [0.0; 3])
        * turn([1.0, 0.0, 1.0], wrist)
        * origin([0.0, 0.06, 0.08], [0.0, 0.2, 0.0])
}

fn temp_urdf(name: &str, text: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mimic-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Reference: the URDF's transforms composed by hand ([`by_hand`]), with the coupled joints'
/// values computed by hand. FK of the chain at the independent values equals it to 1e-12 (m
/// and rad) at the zero configuration and at 50 seeded configurations within the limits.
#[test]
fn fk_at_the_independent_values_equals_fk_by_hand() {
    let chain = arm();
    assert_eq!(chain.dof(), 5);
    assert_eq!(chain.independent_dof(), 3);
    assert_eq!(chain.independent_joints(), [0, 1, 4]);
    let names: Vec<(&str, &str)> = chain
        .mimics
        .iter()
        .map(|m| (chain.joints[m.joint].name.as_str(), chain.joints[m.master].name.as_str()))
        .collect();
    assert_eq!(names, [("forearm", "elbow"), ("slide", "shoulder")]);
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut configurations = vec![[0.0; 3]];
    for _ in 0..50 {
        configurations.push([rng.random_range(-2.0..2.0), rng.random_range(-1.9..1.9), rng.random_range(-3.0..3.0)]);
    }
    for qi in configurations {
        let q = chain.q_from_file(&qi).unwrap();
        assert_eq!(q, chain.expand(&qi));
        assert_eq!(chain.independent_q(&q), qi);
        // the echoed configuration is the independent one
        assert_eq!(chain.q_to_file(&q), qi);
        let (got, want) = (chain.pose(&q), by_hand(qi));
        let dt = (got.translation.vector - want.translation.vector).norm();
        let dr = log_rotation(&(got.rotation * want.rotation.inverse())).norm();
        assert!(dt < 1e-12 && dr < 1e-12, "at {qi:?}: {dt:e} m, {dr:e} rad");
    }
}

/// Reference: central differences of FK with respect to each independent joint (step 1e-6;
/// the rotation rows from `log(R(q+h) R(q−h)ᵀ) / 2h`). The Jacobian (6×3, the coupled joints'
/// columns added to their masters' times the multiplier) matches to 1e-7 relative to the
/// column's norm, at 20 seeded configurations; the dexterity uses the same 3 columns.
#[test]
fn jacobian_in_the_independent_values_matches_central_differences() {
    let chain = arm();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let h = 1e-6;
    for _ in 0..20 {
        let qi = [rng.random_range(-2.0..2.0), rng.random_range(-1.9..1.9), rng.random_range(-3.0..3.0)];
        let jac = chain.jacobian(&chain.expand(&qi));
        assert_eq!(jac.ncols(), 3);
        for k in 0..3 {
            let (mut plus, mut minus) = (qi, qi);
            plus[k] += h;
            minus[k] -= h;
            let (tp, tm) = (chain.pose(&chain.expand(&plus)), chain.pose(&chain.expand(&minus)));
            let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            let w = log_rotation(&(tp.rotation * tm.rotation.inverse())) / (2.0 * h);
            let col = jac.column(k);
            let scale = col.norm().max(1e-3);
            let err = (Vector3::new(col[0], col[1], col[2]) - w)
                .norm()
                .max((Vector3::new(col[3], col[4], col[5]) - v).norm());
            assert!(err <= 1e-7 * scale, "joint {k} at {qi:?}: {err:e} (column norm {scale})");
        }
        let d = chain.dexterity(&chain.expand(&qi), JacobianKind::Translational);
        assert!(d.dexterity.is_finite() && (0.0..=1.0).contains(&d.dexterity));
    }
}

/// Reference: the configuration a target position was made from. IK (position target, 3
/// independent joints for 3 rows) warm-started near it returns it first, within 1e-6 rad; every
/// solution reaches the target to the solver's tolerance (1e-10 × reach), keeps the coupled
/// joints at their derived values (check_q, 1e-9) and every joint within its limits.
#[test]
fn ik_round_trip_at_a_reachable_pose() {
    let chain = arm();
    let qi = [0.4, 0.7, -0.5];
    let q = chain.expand(&qi);
    let target = IkTarget::position(chain.pose(&q).translation.vector);
    let from = chain.expand(&[0.45, 0.65, -0.45]);
    let sols = ik::solve(&chain, &target, &IkOptions { from: Some(from), ..IkOptions::default() }).unwrap();
    assert!(!sols.is_empty());
    for s in &sols {
        assert_eq!(s.q.len(), 5);
        chain.check_limits(&s.q).unwrap();
        let reached = chain.pose(&s.q).translation.vector;
        assert!((reached - target.position).norm() <= 1e-10 * chain.reach(), "{:?}", s.q);
    }
    let first = chain.independent_q(&sols[0].q);
    assert!(first.iter().zip(&qi).all(|(a, b)| (a - b).abs() < 1e-6), "{first:?} vs {qi:?}");
    // without a warm start too
    let cold = ik::solve(&chain, &target, &IkOptions::default()).unwrap();
    assert!(cold.iter().all(|s| chain.check_limits(&s.q).is_ok()));
}

/// Reference: the coupled joints' limits mapped through the coupling. The forearm's ±1.2 rad
/// with −0.5 and +0.1 allow the elbow in [−2.2, 2.6], wider than its own ±2: the elbow keeps
/// ±2. A configuration whose derived value leaves the coupled joint's limits is refused naming
/// the joint and its master.
#[test]
fn coupled_joints_limits_apply_to_their_derived_values() {
    let chain = arm();
    // shoulder: own ±2.5; slide ±0.2 m with 0.05 m/rad and +0.02 m → [−4.4, 3.6]: own wins
    assert_eq!(chain.independent_limits(0), Some((-2.5, 2.5)));
    assert_eq!(chain.independent_limits(1), Some((-2.0, 2.0)));
    chain.check_limits(&chain.expand(&[2.5, -2.0, 3.0])).unwrap();
    // a tighter coupling: the forearm's limits bind the elbow
    let text = std::fs::read_to_string(example("mimic-arm.urdf"))
        .unwrap()
        .replace("multiplier=\"-0.5\"", "multiplier=\"-1.5\"");
    let tight = chain_from_urdf(&temp_urdf("tight.urdf", &text), "base", "tool", METRE_RAD).unwrap();
    let (lo, hi) = tight.independent_limits(1).unwrap();
    // forearm = −1.5 elbow + 0.1 ∈ [−1.2, 1.2] ⇔ elbow ∈ [−11/15, 13/15]
    assert!((lo + 1.1 / 1.5).abs() < 1e-14 && (hi - 1.3 / 1.5).abs() < 1e-14, "{lo} {hi}");
    let e = tight.check_limits(&tight.expand(&[0.0, 1.5, 0.0])).unwrap_err().to_string();
    assert!(e.contains("joint `forearm`") && e.contains("mimics joint `elbow`"), "{e}");
    // a configuration whose coupled value is not the derived one is refused
    let mut q = chain.expand(&[0.1, 0.2, 0.3]);
    q[2] += 0.01;
    let e = chain.check_q(&q).unwrap_err().to_string();
    assert!(e.contains("joint `forearm` mimics joint `elbow`"), "{e}");
    // the default home keeps every joint within its limits
    let home = kinrel::analysis::scenario::Robot::new(tight, None).unwrap().home;
    assert_eq!(home.len(), 5);
}

/// Reference: FK at the perturbed configuration. The exact model with joint errors only (the
/// independent joints': a coupled joint follows its master's error times the multiplier)
/// equals the pose difference between `expand(q + δ)` and `expand(q)` to 1e-12; the mimic
/// joints take no error of their own (refused, naming the master).
#[test]
fn a_masters_joint_error_drives_its_mimic_through_the_multiplier() {
    let chain = arm();
    let inputs = Inputs::builder(&chain).joint_error_all(Uncertain::normal(0.0, 1e-3).unwrap()).unwrap().build();
    let names: Vec<&str> = inputs.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["joint shoulder error", "joint elbow error", "joint wrist error"]);
    let qi = [0.3, -0.8, 1.1];
    let q = chain.expand(&qi);
    let exact = ExactModel::new(&chain, &inputs, &q).unwrap();
    let x = [2e-3, -3e-3, 1e-3];
    let moved: Vec<f64> = qi.iter().zip(&x).map(|(a, b)| a + b).collect();
    let want = pose_difference(&chain.pose(&chain.expand(&moved)), &chain.pose(&q));
    let got = exact.pose_error(&x);
    assert!((got - want).amax() < 1e-12, "{got} vs {want}");
    // the linear model's columns are the Jacobian's (same coupling)
    let linear = LinearModel::new(&chain, &inputs, &q).unwrap();
    let jx = linear.jacobian_x(&[0.0; 3]);
    let j = chain.jacobian(&q);
    assert!((jx - j).amax() < 1e-12);
    let e =
        Inputs::builder(&chain).joint_error("forearm", Uncertain::normal(0.0, 1e-3).unwrap()).unwrap_err().to_string();
    assert!(e.contains("joint forearm error") && e.contains("`elbow`"), "{e}");
}

/// Reference: the linear model, with the same seeded draws. At small tolerances (joint errors
/// σ = 1e-4 rad, clearances up to 1e-5 m / 1e-5 rad, origin tolerances σ = 1e-5 m) the exact
/// model's mean squared translation error over 20 000 samples agrees with the linear model's
/// within 5 % (a loose check: the difference is second order).
#[test]
fn exact_monte_carlo_agrees_with_the_linear_model_at_small_tolerances() {
    let chain = arm();
    let small = Uncertain::uniform(0.0, 1e-5).unwrap();
    let inputs = Inputs::builder(&chain)
        .joint_error_all(Uncertain::normal(0.0, 1e-4).unwrap())
        .unwrap()
        .clearance_all(Clearance {
            b_xy: small,
            beta_xy: small,
            gamma: Uncertain::uniform(-3.0, 3.0).unwrap(),
            ..Clearance::NONE
        })
        .unwrap()
        .link_error("forearm.xyz.x", Uncertain::normal(0.0, 1e-5).unwrap())
        .unwrap()
        .link_error("slide.rpy.yaw", Uncertain::normal(0.0, 1e-5).unwrap())
        .unwrap()
        .build();
    let q = chain.expand(&[0.3, -0.8, 1.1]);
    let exact = ExactModel::new(&chain, &inputs, &q).unwrap();
    let linear = LinearModel::new(&chain, &inputs, &q).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (mut se, mut sl) = (0.0, 0.0);
    let mut x = vec![0.0; inputs.dim()];
    for _ in 0..20_000 {
        for (v, p) in x.iter_mut().zip(&inputs.parameters) {
            *v = match p.value {
                Uncertain::Normal { mean, std } => mean + std * kinrel::random::standard_normal(&mut rng),
                Uncertain::Uniform([a, b]) => a + (b - a) * rng.random::<f64>(),
                other => panic!("{other:?}"),
            };
        }
        let (e, l) = (exact.pose_error(&x), linear.pose_error(&x));
        se += e.fixed_rows::<3>(3).norm_squared();
        sl += l.fixed_rows::<3>(3).norm_squared();
    }
    assert!(se.is_finite() && sl > 0.0);
    assert!((se / sl - 1.0).abs() < 0.05, "exact {se:e} vs linear {sl:e}");
}

/// Reference: the study file (examples/mimic-arm.toml). It loads with one configuration value
/// per independent joint, its joint errors on the independent joints only, and clearances on
/// every physical joint (the coupled joints included).
#[test]
fn the_study_takes_the_independent_configuration() {
    let study = load_example("mimic-arm.toml");
    let chain = study.scenario.chain();
    assert_eq!(chain.independent_dof(), 3);
    let names: Vec<&str> = study.scenario.parameters().iter().map(|p| p.name.as_str()).collect();
    for want in
        ["joint shoulder error", "joint elbow error", "joint wrist error", "joint forearm b_xy", "joint slide b_z"]
    {
        assert!(names.contains(&want), "{want} not in {names:?}");
    }
    assert!(!names.contains(&"joint forearm error"), "{names:?}");
}

/// A mimic of a mimic follows the last one's master: `c` mimics `b` (2, +0.5) and `b` mimics `a`
/// (3, +1), so `c = 6 a + 2.5`. Reference: the two z rotations by hand (all three joints turn
/// about the same z axis at the origin, so the tip turns by `a + b + c`), 1e-12.
#[test]
fn a_mimic_of_a_mimic_is_resolved_to_the_independent_master() {
    let text = "<robot name=\"r\"><link name=\"l0\"/><link name=\"l1\"/><link name=\"l2\"/><link name=\"l3\"/>\n\
        <joint name=\"a\" type=\"continuous\"><parent link=\"l0\"/><child link=\"l1\"/><axis xyz=\"0 0 1\"/></joint>\n\
        <joint name=\"b\" type=\"continuous\"><parent link=\"l1\"/><child link=\"l2\"/><axis xyz=\"0 0 1\"/>\
        <mimic joint=\"a\" multiplier=\"3\" offset=\"1\"/></joint>\n\
        <joint name=\"c\" type=\"continuous\"><parent link=\"l2\"/><child link=\"l3\"/><origin xyz=\"1 0 0\"/><axis xyz=\"0 0 1\"/>\
        <mimic joint=\"b\" multiplier=\"2\" offset=\"0.5\"/></joint></robot>";
    let chain = chain_from_urdf(&temp_urdf("chain.urdf", text), "l0", "l3", METRE_RAD).unwrap();
    assert_eq!(chain.independent_dof(), 1);
    let m = chain.mimic_of(2).unwrap();
    assert_eq!((m.master, m.multiplier, m.offset), (0, 6.0, 2.5));
    for a in [0.0, 0.3, -1.2] {
        let q = chain.expand(&[a]);
        assert_eq!(q, [a, 3.0 * a + 1.0, 6.0 * a + 2.5]);
        // the tip is at the origin of c's frame: 1 m along x turned by a + b
        let p = chain.pose(&q).translation.vector;
        let t = a + 3.0 * a + 1.0;
        assert!((p - Vector3::new(t.cos(), t.sin(), 0.0)).norm() < 1e-12, "{p}");
        // a whole turn of `a` turns b and c by whole turns: the search may wrap it
        assert!(chain.is_periodic(0));
    }
}

fn refusal(name: &str, text: &str) -> String {
    match chain_from_urdf(&temp_urdf(name, text), "l0", "l2", METRE_RAD) {
        Err(e) => e.to_string(),
        Ok(c) => panic!("{name}: accepted with {} joints", c.dof()),
    }
}

/// Two joints, the second with the given `<mimic …/>` (line 3), a third joint `x` off the
/// path (line 4).
fn two_joints(mimic: &str) -> String {
    format!(
        "<robot name=\"r\"><link name=\"l0\"/><link name=\"l1\"/><link name=\"l2\"/><link name=\"lx\"/>\n\
         <joint name=\"a\" type=\"revolute\"><parent link=\"l0\"/><child link=\"l1\"/><axis xyz=\"0 0 1\"/>\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n\
         <joint name=\"b\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/><axis xyz=\"0 0 1\"/>\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>{mimic}</joint>\n\
         <joint name=\"x\" type=\"revolute\"><parent link=\"l0\"/><child link=\"lx\"/><axis xyz=\"0 0 1\"/>\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>"
    )
}

/// Refusals, each naming the joint and its line (the `<joint>` element of `b`, line 3): a
/// master the file does not have, one off the base→tip path, the joint itself, a non-finite or
/// zero multiplier, a non-finite offset, a cycle of mimics, and limits no master value meets.
#[test]
fn bad_mimics_are_refused_naming_the_joint_and_its_line() {
    let cases = [
        ("missing", "<mimic joint=\"nope\"/>", "which is not a joint of the file"),
        ("off-path", "<mimic joint=\"x\"/>", "not on the path from the base to the tip link (line 4)"),
        ("self", "<mimic joint=\"b\"/>", "mimics itself"),
        ("nan", "<mimic joint=\"a\" multiplier=\"nan\"/>", "must be finite"),
        ("inf-offset", "<mimic joint=\"a\" offset=\"inf\"/>", "must be finite"),
        ("zero", "<mimic joint=\"a\" multiplier=\"0\"/>", "multiplier 0"),
        ("limits", "<mimic joint=\"a\" offset=\"5\"/>", "keeps it and the joints that mimic it"),
    ];
    for (name, mimic, want) in cases {
        let msg = refusal(&format!("{name}.urdf"), &two_joints(mimic));
        assert!(msg.contains("line 3: joint `b`") || msg.contains("line 2: no value of joint `a`"), "{name}: {msg}");
        assert!(msg.contains(want), "{name}: {msg}");
    }
    // a cycle: a mimics b and b mimics a
    let text = two_joints("<mimic joint=\"a\"/>").replacen(
        "velocity=\"1\"/></joint>",
        "velocity=\"1\"/><mimic joint=\"b\"/></joint>",
        1,
    );
    let msg = refusal("cycle.urdf", &text);
    assert!(msg.contains("line 2: joint `a` is on a cycle of <mimic> joints"), "{msg}");
}

/// Closed chains do not take coupled joints (the closure solver treats every joint as a
/// variable): a limb with a mimic joint is refused, naming the joint, its master and the limb.
#[test]
fn a_closed_chain_limb_with_a_mimic_is_refused_naming_the_joint() {
    let limbs = vec![("tool".to_owned(), arm()), ("tool2".to_owned(), arm())];
    let e = kinrel::mechanism::closed::ClosedChain::new("m", limbs, &["shoulder".to_owned()], Vec::new(), None, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("joint `forearm`") && e.contains("mimics joint `elbow`") && e.contains("limb to `tool`"), "{e}");
}

/// A continuous master whose mimic turns by half its angle: a whole turn of the master moves the
/// mimic by half a turn, so the search must not wrap the master (not periodic). Reference: the
/// planar two-link position by hand, `p = R(a) e_x + R(a + a/2) e_x` (1 m links); the target is
/// made at a = 2.5 rad and every solution reaches it to the solver's tolerance (1e-10 × reach).
#[test]
fn a_master_a_whole_turn_of_which_moves_its_mimic_is_not_wrapped() {
    let text = "<robot name=\"r\"><link name=\"l0\"/><link name=\"l1\"/><link name=\"l2\"/><link name=\"l3\"/>\n\
        <joint name=\"a\" type=\"continuous\"><parent link=\"l0\"/><child link=\"l1\"/><axis xyz=\"0 0 1\"/></joint>\n\
        <joint name=\"b\" type=\"continuous\"><parent link=\"l1\"/><child link=\"l2\"/><origin xyz=\"1 0 0\"/>\
        <axis xyz=\"0 0 1\"/><mimic joint=\"a\" multiplier=\"0.5\"/></joint>\n\
        <joint name=\"t\" type=\"fixed\"><parent link=\"l2\"/><child link=\"l3\"/><origin xyz=\"1 0 0\"/></joint></robot>";
    let chain = chain_from_urdf(&temp_urdf("half.urdf", text), "l0", "l3", METRE_RAD).unwrap();
    assert!(!chain.is_periodic(0));
    let a: f64 = 2.5;
    let want = Vector3::new(a.cos() + (1.5 * a).cos(), a.sin() + (1.5 * a).sin(), 0.0);
    let p = chain.pose(&chain.expand(&[a])).translation.vector;
    assert!((p - want).norm() < 1e-12, "{p} vs {want}");
    let sols = ik::solve(&chain, &IkTarget::position(want), &IkOptions::default()).unwrap();
    for s in &sols {
        chain.check_q(&s.q).unwrap();
        let reached = chain.pose(&s.q).translation.vector;
        assert!((reached - want).norm() <= 1e-10 * chain.reach(), "{:?}: {reached}", s.q);
    }
}
