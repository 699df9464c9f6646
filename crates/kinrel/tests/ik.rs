//! Integration tests of the inverse kinematics (`kinrel::mechanism::ik`).
//!
//! References and tolerances, per test: forward kinematics ([`Chain::pose`]) is the reference of
//! every round trip, checked to the solver's own convergence tolerances (position ≤ 1e-10 × reach,
//! rotation ≤ 1e-10 rad); the 3R arm's joint values at [0.2, 0, 0] m (the fuzzy paper's pose,
//! Lara-Molina & Dumur 2021, Fig. 7) are compared with ≈ [−2.866, −29.023, −14.280]° to ±0.01°.

mod common;

use kinrel::Error;
use kinrel::mechanism::ik::{self, IkOptions, IkTarget, POSITION_TOLERANCE, ROTATION_TOLERANCE};
use kinrel::mechanism::{Chain, DhConvention, DhJoint, DhRow, JointKind, chain_from_dh};
use kinrel::se3::{Iso3, log_rotation, rpy};
use kinrel::units::Units;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use common::load_example;

fn chain(file: &str) -> Chain {
    load_example(file).scenario.chain().clone()
}

/// A configuration drawn uniformly within the limits (continuous joints in [−π, π]).
fn random_q(chain: &Chain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    chain
        .joints
        .iter()
        .map(|j| {
            let (lo, hi) = j.limits.unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
            lo + rng.random::<f64>() * (hi - lo)
        })
        .collect()
}

/// Checks by FK (the reference) that `q` is within the limits and reaches `target` within the
/// solver's tolerances: position ≤ 1e-10 × reach, rotation ≤ 1e-10 rad.
fn assert_reaches(chain: &Chain, q: &[f64], target: &IkTarget) {
    chain.check_limits(q).expect("solution within the limits");
    let t = chain.pose(q);
    let dp = (t.translation.vector - target.position).norm();
    assert!(dp <= POSITION_TOLERANCE * chain.reach(), "position residual {dp:e} at {q:?}");
    if let Some(r) = &target.orientation {
        let dr = log_rotation(&(r * t.rotation.inverse())).norm();
        assert!(dr <= ROTATION_TOLERANCE, "rotation residual {dr:e} at {q:?}");
    }
}

/// Largest joint difference, continuous (unlimited revolute) joints modulo 2π.
fn max_difference(chain: &Chain, a: &[f64], b: &[f64]) -> f64 {
    let tau = std::f64::consts::TAU;
    a.iter()
        .zip(b)
        .zip(&chain.joints)
        .map(|((x, y), j)| {
            let d = x - y;
            if j.limits.is_none() && j.kind == JointKind::Revolute {
                (d - tau * (d / tau).round()).abs()
            } else {
                d.abs()
            }
        })
        .fold(0.0, f64::max)
}

/// Reference: the fuzzy paper's pose; joint values to ±0.01°, FK to 1e-10 × reach.
#[test]
fn fuzzy_3r_paper_pose_has_one_solution() {
    let c = chain("fuzzy-3r.toml");
    let target = IkTarget::at([0.2, 0.0, 0.0]);
    let solutions = ik::solve(&c, &target, &IkOptions::default()).expect("reachable");
    assert_eq!(solutions.len(), 1, "{solutions:?}");
    let s = &solutions[0];
    let deg = c.q_to_file(&s.q);
    for (got, want) in deg.iter().zip([-2.866, -29.023, -14.280]) {
        assert!((got - want).abs() <= 0.01, "{deg:?}");
    }
    assert!(s.converged && s.rotation_residual.is_none());
    assert!(s.residual <= POSITION_TOLERANCE * c.reach());
    assert_reaches(&c, &s.q, &target);
}

/// Reference: FK. 40 random configurations of the SOFM arm (mm/deg, standard DH, no limits) →
/// pose → full-pose IK: a solution exists and every solution reproduces the pose to tolerance,
/// with continuous joints in (−π, π].
#[test]
fn sofm_full_pose_round_trips() {
    let c = chain("sofm-6dof-normal.toml");
    let mut rng = ChaCha8Rng::seed_from_u64(2021);
    let mut found_original = 0;
    for _ in 0..40 {
        let q = random_q(&c, &mut rng);
        let target = IkTarget::pose(&c.pose(&q));
        let solutions = ik::solve(&c, &target, &IkOptions::default()).expect("pose of a configuration is reachable");
        assert!(!solutions.is_empty());
        for s in &solutions {
            assert!(s.converged);
            assert!(s.q.iter().all(|v| *v > -std::f64::consts::PI && *v <= std::f64::consts::PI));
            assert_reaches(&c, &s.q, &target);
        }
        if solutions.iter().any(|s| max_difference(&c, &s.q, &q) <= 1e-6) {
            found_original += 1;
        }
    }
    // the arm has up to 8 solutions per pose; 16 starts find the original one most of the time
    assert!(found_original >= 30, "original configuration found {found_original}/40 times");
}

/// Reference: FK. Position-only IK of the 3R arm at 40 random configurations within its limits:
/// every solution reaches the point, and one of them is the original configuration (±1e-6 rad).
#[test]
fn fuzzy_3r_position_round_trips() {
    let c = chain("fuzzy-3r.toml");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..40 {
        let q = random_q(&c, &mut rng);
        let target = IkTarget::position(c.pose(&q).translation.vector);
        let solutions = ik::solve(&c, &target, &IkOptions::default()).expect("reachable");
        for s in &solutions {
            assert_reaches(&c, &s.q, &target);
        }
        assert!(solutions.iter().any(|s| max_difference(&c, &s.q, &q) <= 1e-6), "{q:?} not among {solutions:?}");
    }
}

/// Reference: FK. A full pose for the 3R arm (fewer joints than task rows: the joint-space
/// system) from a configuration within the limits is solved exactly.
#[test]
fn fuzzy_3r_full_pose_round_trip() {
    let c = chain("fuzzy-3r.toml");
    let q = c.q_from_file(&[30.0, -20.0, 45.0]).unwrap();
    let target = IkTarget::pose(&c.pose(&q));
    let solutions = ik::solve(&c, &target, &IkOptions::default()).expect("reachable");
    assert!(solutions.iter().any(|s| max_difference(&c, &s.q, &q) <= 1e-6));
    for s in &solutions {
        assert!(s.rotation_residual.is_some_and(|r| r <= ROTATION_TOLERANCE));
        assert_reaches(&c, &s.q, &target);
    }
}

/// Reference: FK. A chain with a prismatic joint (limits in the length unit) round-trips.
#[test]
fn prismatic_chain_round_trips() {
    let row = |alpha: f64, a: f64, d: f64| DhRow { alpha, a, d, theta: 0.0 };
    let joints = [
        DhJoint { kind: JointKind::Revolute, row: row(0.0, 0.3, 0.0), limits: Some((-2.0, 2.0)) },
        DhJoint {
            kind: JointKind::Prismatic,
            row: row(std::f64::consts::FRAC_PI_2, 0.0, 0.1),
            limits: Some((0.0, 0.5)),
        },
        DhJoint { kind: JointKind::Revolute, row: row(0.0, 0.2, 0.0), limits: None },
    ];
    let c = chain_from_dh("rpr", Units::default(), DhConvention::Standard, &joints, None, Iso3::identity());
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let q = random_q(&c, &mut rng);
        let target = IkTarget::position(c.pose(&q).translation.vector);
        let solutions = ik::solve(&c, &target, &IkOptions::default()).expect("reachable");
        for s in &solutions {
            assert_reaches(&c, &s.q, &target);
        }
    }
}

/// Reference: the configuration the pose came from. A warm start 0.05 rad per joint away from it
/// returns it first (±1e-6 rad), and `solve_nearest` returns it too.
#[test]
fn warm_start_returns_nearby_solution_first() {
    let c = chain("sofm-6dof-normal.toml");
    let q = c.q_from_file(&[15.94, -87.43, -2.62, 10.0, 90.06, 61.68]).unwrap();
    let target = IkTarget::pose(&c.pose(&q));
    let from: Vec<f64> = q.iter().enumerate().map(|(i, v)| v + if i % 2 == 0 { 0.05 } else { -0.05 }).collect();
    let opts = IkOptions { from: Some(from.clone()), ..IkOptions::default() };
    let solutions = ik::solve(&c, &target, &opts).expect("reachable");
    assert!(solutions.len() > 1, "the arm has several solutions");
    assert!(max_difference(&c, &solutions[0].q, &q) <= 1e-6, "{:?} vs {q:?}", solutions[0].q);
    assert_eq!(solutions[0].start, 0, "found from the warm start");
    let nearest = ik::solve_nearest(&c, &target, &from).expect("reachable");
    assert!(max_difference(&c, &nearest.q, &q) <= 1e-6);
    assert_reaches(&c, &nearest.q, &target);
}

/// Determinism: the same seed gives identical output, bit for bit.
#[test]
fn same_seed_same_output() {
    let c = chain("sofm-6dof-normal.toml");
    let target = IkTarget::at([350.0, 100.0, 645.0]).with_orientation(rpy(0.1, -0.2, 0.3));
    let opts = IkOptions { seed: 42, ..IkOptions::default() };
    let a = ik::solve(&c, &target, &opts).unwrap();
    let b = ik::solve(&c, &target, &opts).unwrap();
    assert_eq!(a, b);
    let c3 = chain("fuzzy-3r.toml");
    let t3 = IkTarget::at([0.1, 0.1, 0.05]);
    assert_eq!(ik::solve(&c3, &t3, &opts).unwrap(), ik::solve(&c3, &t3, &opts).unwrap());
}

/// A target 10 m away from a 0.25 m arm is out of reach.
#[test]
fn far_target_is_unreachable() {
    let c = chain("fuzzy-3r.toml");
    let err = ik::solve(&c, &IkTarget::at([10.0, 0.0, 0.0]), &IkOptions::default()).unwrap_err();
    assert!(matches!(err, Error::Unreachable { .. }), "{err}");
    assert!(err.to_string().contains("out of reach"), "{err}");
}

/// [−0.2, 0, 0] m lies inside the 3R arm's reach sphere (0.25 m) but behind it, where the joint
/// limits do not let it go: Unreachable even with 64 starts, naming the joint limits.
#[test]
fn target_outside_joint_limits_is_unreachable() {
    let c = chain("fuzzy-3r.toml");
    assert!(0.2 < c.reach());
    let opts = IkOptions { starts: 64, ..IkOptions::default() };
    let err = ik::solve(&c, &IkTarget::at([-0.2, 0.0, 0.0]), &opts).unwrap_err();
    match &err {
        Error::Unreachable { message, .. } => assert!(message.contains("joint limits"), "{message}"),
        e => panic!("expected Unreachable, got {e}"),
    }
}

/// Bad inputs are typed errors, never panics.
#[test]
fn bad_inputs_are_errors() {
    let c = chain("fuzzy-3r.toml");
    let target = IkTarget::at([0.2, 0.0, 0.0]);
    let opts = IkOptions { from: Some(vec![0.0, 0.0]), ..IkOptions::default() };
    assert!(matches!(ik::solve(&c, &target, &opts), Err(Error::JointCount { expected: 3, found: 2 })));
    assert!(matches!(ik::solve_nearest(&c, &target, &[0.0; 4]), Err(Error::JointCount { expected: 3, found: 4 })));
    let opts = IkOptions { from: Some(vec![0.0, f64::NAN, 0.0]), ..IkOptions::default() };
    assert!(matches!(ik::solve(&c, &target, &opts), Err(Error::Invalid { .. })));
    let nan = IkTarget::position(Vector3::new(f64::NAN, 0.0, 0.0));
    assert!(matches!(ik::solve(&c, &nan, &IkOptions::default()), Err(Error::Invalid { .. })));
    let none = IkOptions { starts: 0, ..IkOptions::default() };
    assert!(matches!(ik::solve(&c, &target, &none), Err(Error::Invalid { .. })));
    assert!(ik::orientation_from_matrix([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]).is_err());
    assert!(ik::orientation_from_matrix([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]).is_ok());
}

/// `ik --starts 1000000000` ran for hours without a word. Past `MAX_STARTS` the search is
/// refused before it starts, naming the field, the count and the limit; at the limit's order a
/// search is not refused (one start, reference: the UR5 at its home pose reaches its own FK).
#[test]
fn too_many_starts_or_iterations_are_refused() {
    let c = chain("ur5.toml");
    let target = IkTarget::at(c.position(&[0.0; 6]).coords.into());
    let opts = IkOptions { starts: 1_000_000_000, ..IkOptions::default() };
    let e = ik::solve(&c, &target, &opts).unwrap_err().to_string();
    assert!(e.contains("`starts`") && e.contains("1000000000") && e.contains(&ik::MAX_STARTS.to_string()), "{e}");
    let opts = IkOptions { max_iterations: ik::MAX_ITERATIONS + 1, ..IkOptions::default() };
    let e = ik::solve(&c, &target, &opts).unwrap_err().to_string();
    assert!(e.contains("`max_iterations`") && e.contains(&ik::MAX_ITERATIONS.to_string()), "{e}");
    let opts = IkOptions { starts: 1, ..IkOptions::default() };
    assert!(ik::solve(&c, &target, &opts).is_ok());
}
