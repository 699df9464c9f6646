//! Tests of the kinematics foundation: forward kinematics against a paper value, against
//! products of textbook 4×4 matrices written out here and against a closed form; the geometric
//! Jacobian against finite differences of forward kinematics; dexterity measures; joint limits
//! and the conversion of joint values between file and internal units.
//!
//! Every test says which independent reference it uses and with which tolerance.

mod common;

use std::f64::consts::PI;
use std::path::Path;
use std::sync::LazyLock;

use kinrel::Error;
use kinrel::mechanism::dh::dh_matrix;
use kinrel::mechanism::{Chain, DhConvention, DhRow, JacobianKind, JointKind};
use kinrel::se3::{Iso3, log_rotation_matrix};
use kinrel::study::{DhRowSpec, JointSpec, RobotSpec, Study, TransformSpec, parse_spec, validate_robot};
use kinrel::units::{AngleUnit, LengthUnit};
use nalgebra::{Matrix3, Matrix4, Vector3};
use proptest::prelude::*;

use common::{data, example, load, proptest_config};

// ---------------------------------------------------------------------------------------------
// Files and robots

/// The `[robot]` section of a file, as parsed (no validation): the input of the hand products.
fn robot_spec(path: &Path) -> RobotSpec {
    let text = std::fs::read_to_string(path).unwrap();
    parse_spec(&text, path).unwrap().robot.unwrap()
}

/// A standard-DH arm with prismatic joints, θ/d offsets, a tool row and a base, in mm and degrees.
const STANDARD_PRISMATIC: &str = r#"
[robot]
name = "standard DH, prismatic and revolute, mm/deg"
dh = "standard"
length_unit = "mm"
angle_unit = "deg"
joints = [
  { kind = "prismatic", alpha = -90, a = 20, d = 100, theta = 30,  limits = [0, 300] },
  { kind = "revolute",  alpha = 90,  a = 0,  d = 50,  theta = -15, limits = [-170, 170] },
  { kind = "prismatic", alpha = 0,   a = 10, d = 5,   theta = 90 },
  { kind = "revolute",  alpha = 45,  a = 30, d = 0,   theta = 10 },
]
tool = { alpha = 20, a = 15, d = 40, theta = -35 }
base = { xyz = [10, 20, 30], rpy = [5, -10, 20] }
"#;

/// A modified-DH arm with prismatic joints, θ/d offsets, a tool row and a base, in m and radians.
const MODIFIED_PRISMATIC: &str = r#"
[robot]
name = "modified DH, revolute and prismatic, m/rad"
dh = "modified"
length_unit = "m"
angle_unit = "rad"
joints = [
  { kind = "revolute",  alpha = 0,    a = 0,    d = 0.2,  theta = 0.3 },
  { kind = "prismatic", alpha = -1.2, a = 0.1,  d = 0.05, theta = -0.7, limits = [-0.2, 0.4] },
  { kind = "revolute",  alpha = 0.8,  a = 0.25, d = -0.03, theta = 1.1 },
  { kind = "prismatic", alpha = 1.5707963267948966, a = 0, d = 0.1, theta = 0.2 },
  { kind = "revolute",  alpha = -0.4, a = 0.07, d = 0.02, theta = -0.5 },
]
tool = { alpha = 0.3, a = 0.05, d = 0.12, theta = 0.9 }
base = { xyz = [0.3, -0.1, 0.5], rpy = [0.2, 0.1, -0.6] }
"#;

/// A robot file on disk or as text, its parsed `[robot]` and its validated chain.
struct TestRobot {
    name: &'static str,
    spec: Option<RobotSpec>, // None for URDF robots
    chain: Chain,
}

fn from_file(name: &'static str, path: &Path) -> TestRobot {
    let study = load(path);
    let spec = robot_spec(path);
    let spec = spec.joints.is_some().then_some(spec);
    TestRobot { name, spec, chain: study.scenario.chain().clone() }
}

fn from_text(name: &'static str, text: &str) -> TestRobot {
    let path = Path::new("inline.toml");
    let spec = parse_spec(text, path).unwrap();
    let robot = spec.robot.clone().unwrap();
    let study = Study::from_spec(spec, path).unwrap();
    TestRobot { name, spec: Some(robot), chain: study.scenario.chain().clone() }
}

static ROBOTS: LazyLock<Vec<TestRobot>> = LazyLock::new(|| {
    vec![
        from_file("fuzzy-3r", &example("fuzzy-3r.toml")),
        from_file("fuzzy-cpm", &data("cpm-planar-limb.toml")),
        from_file("sofm", &example("sofm-6dof-normal.toml")),
        from_file("ur5", &example("ur5.toml")),
        from_text("standard-prismatic", STANDARD_PRISMATIC),
        from_text("modified-prismatic", MODIFIED_PRISMATIC),
        from_file("ur5-urdf", &example("ur5-urdf.toml")),
        from_file("tilted-urdf", &data("tilted.toml")),
        from_file("tilted-urdf-mm", &data("tilted-mm.toml")),
    ]
});

fn robot(name: &str) -> &'static TestRobot {
    ROBOTS.iter().find(|r| r.name == name).unwrap()
}

/// Joint values (internal units) from numbers in [−1, 1]: revolute ±π, prismatic ±0.3 m.
fn config(chain: &Chain, u: &[f64]) -> Vec<f64> {
    chain
        .joints
        .iter()
        .zip(u)
        .map(|(j, &u)| match j.kind {
            JointKind::Revolute => u * PI,
            JointKind::Prismatic => u * 0.3 * chain.units.length.per_metre(),
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Textbook matrices, written out by hand (independent of kinrel's se3 and dh modules)

fn rot_x(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0)
}

fn rot_y(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(c, 0.0, s, 0.0, 0.0, 1.0, 0.0, 0.0, -s, 0.0, c, 0.0, 0.0, 0.0, 0.0, 1.0)
}

fn rot_z(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
}

fn trans(x: f64, y: f64, z: f64) -> Matrix4<f64> {
    Matrix4::new(1.0, 0.0, 0.0, x, 0.0, 1.0, 0.0, y, 0.0, 0.0, 1.0, z, 0.0, 0.0, 0.0, 1.0)
}

/// One DH row as the product of its four elementary transforms (Spong for standard, Craig Eq.
/// 3.6 for modified).
fn dh_row_matrix(convention: DhConvention, alpha: f64, a: f64, theta: f64, d: f64) -> Matrix4<f64> {
    match convention {
        DhConvention::Standard => rot_z(theta) * trans(0.0, 0.0, d) * trans(a, 0.0, 0.0) * rot_x(alpha),
        DhConvention::Modified => rot_x(alpha) * trans(a, 0.0, 0.0) * rot_z(theta) * trans(0.0, 0.0, d),
    }
}

fn to_rad(unit: AngleUnit, v: f64) -> f64 {
    match unit {
        AngleUnit::Degree => v * PI / 180.0,
        AngleUnit::Radian => v,
    }
}

/// Forward kinematics of a DH robot file, straight from the parsed rows: base · Π rows(q) · tool,
/// with the base applied as URDF does: Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll).
fn hand_fk(spec: &RobotSpec, q_file: &[f64]) -> Matrix4<f64> {
    let u = spec.angle_unit.expect("a DH robot gives its angle unit");
    let convention = spec.dh.unwrap();
    let mut t = match &spec.base {
        Some(b) => {
            trans(b.xyz[0], b.xyz[1], b.xyz[2])
                * rot_z(to_rad(u, b.rpy[2]))
                * rot_y(to_rad(u, b.rpy[1]))
                * rot_x(to_rad(u, b.rpy[0]))
        }
        None => Matrix4::identity(),
    };
    let rows = spec.joints.as_ref().unwrap();
    assert_eq!(rows.len(), q_file.len());
    for (r, &q) in rows.iter().zip(q_file) {
        let (theta, d) = match r.kind {
            JointKind::Revolute => (to_rad(u, r.theta) + to_rad(u, q), r.d),
            JointKind::Prismatic => (to_rad(u, r.theta), r.d + q),
        };
        t *= dh_row_matrix(convention, to_rad(u, r.alpha), r.a, theta, d);
    }
    if let Some(tool) = &spec.tool {
        t *= dh_row_matrix(convention, to_rad(u, tool.alpha), tool.a, to_rad(u, tool.theta), tool.d);
    }
    t
}

/// A length scale of a DH robot at a configuration: 1 + Σ|a| + Σ|d| + |base| + Σ|prismatic q|.
fn length_scale(spec: &RobotSpec, q_file: &[f64]) -> f64 {
    let rows = spec.joints.as_ref().unwrap();
    let mut s = 1.0;
    for (r, &q) in rows.iter().zip(q_file) {
        s += r.a.abs() + r.d.abs();
        if r.kind == JointKind::Prismatic {
            s += q.abs();
        }
    }
    if let Some(t) = &spec.tool {
        s += t.a.abs() + t.d.abs();
    }
    if let Some(b) = &spec.base {
        s += b.xyz.iter().map(|v| v.abs()).sum::<f64>();
    }
    s
}

/// Asserts that a pose equals a homogeneous matrix: rotation entries to `tol`, translation
/// entries to `tol · scale`.
fn assert_pose_eq(actual: &Iso3, expected: &Matrix4<f64>, scale: f64, tol: f64, what: &str) {
    let a = actual.to_homogeneous();
    for r in 0..3 {
        for c in 0..4 {
            let t = if c == 3 { tol * scale } else { tol };
            let diff = (a[(r, c)] - expected[(r, c)]).abs();
            assert!(
                diff <= t,
                "{what}: entry ({r}, {c}) is {} instead of {} (diff {diff:e})",
                a[(r, c)],
                expected[(r, c)]
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Forward kinematics

/// Reference: the SOFM paper's point A, as verified in CONVENTIONS.md (DH section) against
/// Robotics Toolbox for Python: [350.053, 99.980, 644.954] mm at θ̄; tolerance ±1e-3 mm (the
/// reference is printed to 3 decimals).
#[test]
fn sofm_arm_reaches_point_a() {
    let study = load(&example("sofm-6dof-normal.toml"));
    let chain = study.scenario.chain();
    let q = chain.q_from_file(&[15.94, -87.43, -2.62, 0.0, 90.06, 61.68]).unwrap();
    let p = chain.position(&q);
    let expected = [350.053, 99.980, 644.954];
    for k in 0..3 {
        assert!((p[k] - expected[k]).abs() <= 1e-3, "component {k}: {} instead of {}", p[k], expected[k]);
    }
    // the study's home and analysis configuration is the same θ̄
    assert_eq!(study.scenario.robot().home.len(), 6);
    assert!((chain.position(&study.scenario.robot().home) - p).norm() < 1e-12);
}

/// Reference: `hand_fk`, the product of elementary textbook matrices written in this file, from
/// the parsed rows of each DH robot (fuzzy 3R, fuzzy CPM, SOFM, UR5, and two arms mixing
/// prismatic and revolute joints with θ/d offsets, a tool row and a base, standard and
/// modified); tolerance 1e-12 relative (rotation entries 1e-12, translation 1e-12 × length scale).
#[test]
fn dh_chains_match_hand_products_of_textbook_matrices() {
    let mut checked = 0;
    for r in ROBOTS.iter() {
        let Some(spec) = &r.spec else { continue };
        let n = r.chain.dof();
        for k in 0..25 {
            // a deterministic spread of configurations in file units, zero first
            let q_file: Vec<f64> = (0..n)
                .map(|j| {
                    let u = if k == 0 { 0.0 } else { ((k * 7 + j * 13) as f64 * 0.618_033_988_75).fract() * 2.0 - 1.0 };
                    match spec.joints.as_ref().unwrap()[j].kind {
                        JointKind::Revolute => u * if spec.angle_unit == Some(AngleUnit::Degree) { 180.0 } else { PI },
                        JointKind::Prismatic => {
                            u * 0.3 * spec.length_unit.expect("a DH robot gives its length unit").per_metre()
                        }
                    }
                })
                .collect();
            let q = r.chain.q_from_file(&q_file).unwrap();
            let expected = hand_fk(spec, &q_file);
            let scale = length_scale(spec, &q_file);
            assert_pose_eq(&r.chain.pose(&q), &expected, scale, 1e-12, &format!("{} at {q_file:?}", r.name));
            checked += 1;
        }
    }
    assert_eq!(checked, 6 * 25, "every DH robot was checked");
}

/// Reference: the hand product of elementary matrices, and the closed form of each elementary
/// factor; `dh_matrix` (kinrel's own written-out row matrix) must agree with both, to 1e-14.
#[test]
fn dh_matrix_agrees_with_elementary_products() {
    let row = DhRow { alpha: 0.7, a: 0.3, d: -0.2, theta: 1.1 };
    for convention in [DhConvention::Standard, DhConvention::Modified] {
        for (kind, q) in [(Some(JointKind::Revolute), 0.4), (Some(JointKind::Prismatic), 0.15), (None, 0.0)] {
            let (theta, d) = match kind {
                Some(JointKind::Revolute) => (row.theta + q, row.d),
                Some(JointKind::Prismatic) => (row.theta, row.d + q),
                None => (row.theta, row.d),
            };
            let expected = dh_row_matrix(convention, row.alpha, row.a, theta, d);
            let m = dh_matrix(convention, kind, &row, q);
            assert!((m - expected).abs().max() < 1e-14, "{convention:?} {kind:?}: {m} vs {expected}");
        }
    }
}

fn random_spec(
    convention: DhConvention,
    length_unit: LengthUnit,
    angle_unit: AngleUnit,
    rows: &[(bool, [f64; 5])],
    tool: [f64; 4],
    base: [f64; 6],
) -> (RobotSpec, Vec<f64>) {
    let ang = if angle_unit == AngleUnit::Degree { 180.0 } else { PI };
    let len = 0.5 * length_unit.per_metre();
    let joints: Vec<JointSpec> = rows
        .iter()
        .map(|(prismatic, u)| JointSpec {
            kind: if *prismatic { JointKind::Prismatic } else { JointKind::Revolute },
            alpha: u[0] * ang,
            a: u[1] * len,
            d: u[2] * len,
            theta: u[3] * ang,
            limits: None,
        })
        .collect();
    let q_file = rows.iter().map(|(prismatic, u)| if *prismatic { u[4] * len } else { u[4] * ang }).collect();
    let spec = RobotSpec {
        name: Some("random chain".to_owned()),
        dh: Some(convention),
        length_unit: Some(length_unit),
        angle_unit: Some(angle_unit),
        joints: Some(joints),
        tool: Some(DhRowSpec { alpha: tool[0] * ang, a: tool[1] * len, d: tool[2] * len, theta: tool[3] * ang }),
        base: Some(TransformSpec {
            xyz: [base[0] * len, base[1] * len, base[2] * len],
            rpy: [base[3] * ang, base[4] * ang, base[5] * ang],
        }),
        urdf: None,
        base_link: None,
        tip_link: None,
        home: None,
    };
    (spec, q_file)
}

fn unit() -> std::ops::Range<f64> {
    -1.0..1.0
}

proptest! {
    #![proptest_config(proptest_config(128))]

    /// Reference: `hand_fk` (textbook matrices in this file) on random 5-joint chains mixing
    /// prismatic and revolute joints, standard or modified, m or mm, deg or rad, with offsets, a
    /// tool row and a base, built by `validate_robot` from a `RobotSpec`; tolerance 1e-12
    /// relative.
    #[test]
    fn random_chains_match_hand_products(
        modified in any::<bool>(),
        mm in any::<bool>(),
        deg in any::<bool>(),
        rows in prop::collection::vec((any::<bool>(), prop::array::uniform5(unit())), 5),
        tool in prop::array::uniform4(unit()),
        base in prop::array::uniform6(unit()),
    ) {
        let convention = if modified { DhConvention::Modified } else { DhConvention::Standard };
        let length_unit = if mm { LengthUnit::Millimetre } else { LengthUnit::Metre };
        let angle_unit = if deg { AngleUnit::Degree } else { AngleUnit::Radian };
        let (spec, q_file) = random_spec(convention, length_unit, angle_unit, &rows, tool, base);
        let robot = validate_robot(&spec, Path::new(".")).unwrap();
        prop_assert_eq!(robot.chain.dof(), 5);
        let q = robot.chain.q_from_file(&q_file).unwrap();
        let expected = hand_fk(&spec, &q_file);
        assert_pose_eq(&robot.chain.pose(&q), &expected, length_scale(&spec, &q_file), 1e-12, "random chain");
        // the frames agree with the pose
        let frames = robot.chain.frames(&q);
        prop_assert!((frames.end_effector.to_homogeneous() - robot.chain.pose(&q).to_homogeneous()).abs().max() < 1e-12 * length_scale(&spec, &q_file));
    }

    /// Reference: the closed form of the planar 3R of the fuzzy paper's CPM limb (Table II,
    /// modified DH, all α = 0, l1 = l2 = 0.077 m, lp = 0.022 m):
    /// x = l1 c1 + l2 c12 + lp c123, y = l1 s1 + l2 s12 + lp s123, z = 0, R = Rz(θ1 + θ2 + θ3);
    /// tolerance 1e-14 m and 1e-14 on rotation entries.
    #[test]
    fn cpm_limb_matches_planar_closed_form(u in prop::array::uniform3(unit())) {
        let chain = &robot("fuzzy-cpm").chain;
        let q = [u[0] * PI, u[1] * PI, u[2] * PI];
        let (l1, l2, lp) = (0.077, 0.077, 0.022);
        let (t1, t12, t123) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
        let x = l1 * t1.cos() + l2 * t12.cos() + lp * t123.cos();
        let y = l1 * t1.sin() + l2 * t12.sin() + lp * t123.sin();
        let expected = trans(x, y, 0.0) * rot_z(t123);
        assert_pose_eq(&chain.pose(&q), &expected, 1.0, 1e-14, "CPM limb");
    }
}

// ---------------------------------------------------------------------------------------------
// Jacobian

/// Checks the geometric Jacobian of `chain` at `q` against finite differences of `pose`.
fn check_jacobian(name: &str, chain: &Chain, q: &[f64]) -> Result<(), TestCaseError> {
    let jac = chain.jacobian(q);
    let pose = chain.pose(q);
    let r0 = pose.rotation.to_rotation_matrix().into_inner();
    let col_norm_t = (0..chain.dof()).map(|j| jac.fixed_view::<3, 1>(3, j).norm()).fold(1.0, f64::max);
    for j in 0..chain.dof() {
        let h = match chain.joints[j].kind {
            JointKind::Revolute => 1e-6,
            JointKind::Prismatic => 1e-6 * chain.units.length.per_metre(),
        };
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[j] += h;
        qm[j] -= h;
        let (pp, pm) = (chain.pose(&qp), chain.pose(&qm));
        // translational column: central difference of the end-effector origin
        let dp: Vector3<f64> = (pp.translation.vector - pm.translation.vector) / (2.0 * h);
        let jt = Vector3::new(jac[(3, j)], jac[(4, j)], jac[(5, j)]);
        prop_assert!(
            (jt - dp).norm() <= 1e-6 * col_norm_t,
            "{name}, joint {}: translational column {jt:?} vs finite difference {dp:?}",
            j + 1
        );
        // rotational column: the rotation vector of R(q + h e_j) R(q)ᵀ, divided by h
        let rp: Matrix3<f64> = pp.rotation.to_rotation_matrix().into_inner();
        let w = log_rotation_matrix(&(rp * r0.transpose())) / h;
        let jr = Vector3::new(jac[(0, j)], jac[(1, j)], jac[(2, j)]);
        prop_assert!((jr - w).norm() <= 1e-6, "{name}, joint {}: rotational column {jr:?} vs {w:?}", j + 1);
        // columns of revolute joints have a unit rotation axis, of prismatic ones a unit direction
        match chain.joints[j].kind {
            JointKind::Revolute => prop_assert!((jr.norm() - 1.0).abs() < 1e-12),
            JointKind::Prismatic => prop_assert!((jt.norm() - 1.0).abs() < 1e-12 && jr.norm() == 0.0),
        }
    }
    // the translational Jacobian is the lower half of the geometric one
    let jt = chain.translational_jacobian(q);
    prop_assert!((jt - jac.rows(3, 3)).abs().max() == 0.0);
    Ok(())
}

proptest! {
    #![proptest_config(proptest_config(96))]

    /// Reference: central differences of the end-effector position (h = 1e-6 rad, or 1e-6 m in
    /// the chain's length unit) for the translational columns, and the rotation vector of
    /// R(q + h e_j) R(q)ᵀ / h (via `log_rotation_matrix`) for the rotational ones, on random
    /// configurations of every test robot (DH standard and modified, prismatic joints, URDF
    /// chains in m and mm); tolerance 1e-6 relative to the largest translational column, 1e-6 rad.
    #[test]
    fn jacobian_matches_finite_differences(which in 0..ROBOTS.len(), u in prop::array::uniform6(unit())) {
        let r = &ROBOTS[which];
        let q = config(&r.chain, &u[..r.chain.dof()]);
        check_jacobian(r.name, &r.chain, &q)?;
    }
}

/// Jacobian of the prismatic URDF joint (j2 of tilted.urdf, axis y of its frame) and its
/// unit handling: a 1 mm step moves the tool by 1 mm in the mm chain, by 1e-3 m in the m chain.
#[test]
fn prismatic_columns_are_unit_directions_in_both_length_units() {
    let m = &robot("tilted-urdf").chain;
    let mm = &robot("tilted-urdf-mm").chain;
    let q_m = [0.3, 0.1, -0.4, 0.7];
    let q_mm = [0.3, 100.0, -0.4, 0.7];
    let (jm, jmm) = (m.jacobian(&q_m), mm.jacobian(&q_mm));
    assert_eq!(m.joints[1].kind, JointKind::Prismatic);
    // same direction, a unit vector in both
    let (cm, cmm) = (jm.fixed_view::<3, 1>(3, 1).into_owned(), jmm.fixed_view::<3, 1>(3, 1).into_owned());
    assert!((cm - cmm).norm() < 1e-12, "{cm:?} vs {cmm:?}");
    // revolute columns scale with the length unit
    let (rm, rmm) = (jm.fixed_view::<3, 1>(3, 0).into_owned(), jmm.fixed_view::<3, 1>(3, 0).into_owned());
    assert!((rm * 1000.0 - rmm).norm() < 1e-9, "{rm:?} vs {rmm:?}");
}

// ---------------------------------------------------------------------------------------------
// Dexterity

fn sqrt_det_jjt(chain: &Chain, q: &[f64], kind: JacobianKind) -> f64 {
    let j6 = chain.jacobian(q);
    let j = match kind {
        JacobianKind::Translational => nalgebra::DMatrix::from_fn(3, chain.dof(), |r, c| j6[(r + 3, c)]),
        JacobianKind::Geometric => nalgebra::DMatrix::from_fn(6, chain.dof(), |r, c| j6[(r, c)]),
    };
    let det = (&j * j.transpose()).determinant();
    det.max(0.0).sqrt()
}

proptest! {
    #![proptest_config(proptest_config(96))]

    /// Reference: the definitions. 1/κ ∈ [0, 1], κ ≥ 1, (1/κ)·κ = 1 when regular; Yoshikawa's
    /// manipulability = √det(J Jᵀ), computed here by a determinant (tolerance 1e-9 × ‖J‖_F^rows,
    /// the determinant's own accuracy scale); on random configurations of every test robot.
    #[test]
    fn dexterity_is_bounded_and_manipulability_is_sqrt_det(which in 0..ROBOTS.len(), u in prop::array::uniform6(unit())) {
        let r = &ROBOTS[which];
        let q = config(&r.chain, &u[..r.chain.dof()]);
        for kind in [JacobianKind::Translational, JacobianKind::Geometric] {
            let d = r.chain.dexterity(&q, kind);
            prop_assert_eq!(d.jacobian, kind);
            prop_assert!((0.0..=1.0).contains(&d.dexterity), "{}: 1/κ = {}", r.name, d.dexterity);
            prop_assert!(d.condition_number >= 1.0 - 1e-12, "{}: κ = {}", r.name, d.condition_number);
            if d.condition_number.is_finite() {
                prop_assert!((d.dexterity * d.condition_number - 1.0).abs() < 1e-12);
            } else {
                prop_assert_eq!(d.dexterity, 0.0);
            }
            let rows = if kind == JacobianKind::Translational { 3 } else { 6 };
            let j6 = r.chain.jacobian(&q);
            let norm = if kind == JacobianKind::Translational { j6.rows(3, 3).norm() } else { j6.norm() };
            let reference = sqrt_det_jjt(&r.chain, &q, kind);
            prop_assert!(
                (d.manipulability - reference).abs() <= 1e-9 * norm.powi(rows),
                "{} {kind:?}: manipulability {} vs √det(J Jᵀ) = {reference}", r.name, d.manipulability
            );
        }
    }
}

/// Reference: analysis of the fuzzy 3R (modified DH). The tool point is 0.15 m along x2 from
/// joint 3 and 0.10 m along y3 = Rz(θ3 + 90°)·x2 beyond it, so links 2 and 3 are aligned
/// (elbow singularity) at θ3 = −90° (stretched) and θ3 = +90° (folded), for every θ1, θ2. There
/// the 3×3 translational Jacobian has rank 2: 1/κ < 1e-12, κ = ∞, manipulability < 1e-12.
/// Elsewhere (θ3 = 0) it is regular.
#[test]
fn fuzzy_3r_is_singular_with_the_elbow_aligned() {
    let chain = &robot("fuzzy-3r").chain;
    for theta3 in [-90.0, 90.0] {
        for (t1, t2) in [(0.0, 0.0), (30.0, -40.0), (-75.0, 20.0)] {
            let q = chain.q_from_file(&[t1, t2, theta3]).unwrap();
            let d = chain.dexterity(&q, JacobianKind::Translational);
            assert!(d.dexterity < 1e-12, "θ = [{t1}, {t2}, {theta3}]: 1/κ = {}", d.dexterity);
            assert!(d.condition_number.is_infinite(), "κ = {}", d.condition_number);
            assert!(d.manipulability < 1e-12, "manipulability {}", d.manipulability);
            // √det(J Jᵀ) of the test agrees
            assert!(sqrt_det_jjt(chain, &q, JacobianKind::Translational) < 1e-8);
        }
    }
    let q = chain.q_from_file(&[10.0, -20.0, 0.0]).unwrap();
    let d = chain.dexterity(&q, JacobianKind::Translational);
    assert!(d.dexterity > 0.05 && d.condition_number.is_finite() && d.manipulability > 1e-4, "{d:?}");
    // close to the singularity the dexterity goes to zero continuously
    let near = chain.q_from_file(&[10.0, -20.0, -89.0]).unwrap();
    let dn = chain.dexterity(&near, JacobianKind::Translational);
    assert!(dn.dexterity > 0.0 && dn.dexterity < d.dexterity, "{dn:?}");
}

/// Reference: the UR5's known singularities. At q = 0 joints 2, 3, 4 and 6 have parallel axes
/// (the wrist singularity θ5 = 0, with the elbow stretched): the 6×6 geometric Jacobian is
/// singular (1/κ < 1e-12, κ = ∞). θ5 = 0 alone (wrist aligned, any other joints) is enough.
/// The planar CPM limb's translational Jacobian has a zero z row: singular everywhere.
#[test]
fn ur5_and_planar_limb_singularities() {
    for name in ["ur5", "ur5-urdf"] {
        let chain = &robot(name).chain;
        let zero = [0.0; 6];
        let d = chain.dexterity(&zero, JacobianKind::Geometric);
        assert!(d.dexterity < 1e-12 && d.condition_number.is_infinite(), "{name} at 0: {d:?}");
        let wrist = chain.q_from_file(&[20.0, -60.0, 80.0, -30.0, 0.0, 45.0]).unwrap();
        let d = chain.dexterity(&wrist, JacobianKind::Geometric);
        assert!(d.dexterity < 1e-12 && d.condition_number.is_infinite(), "{name} wrist aligned: {d:?}");
        assert!(d.manipulability < 1e-12);
        let regular = chain.q_from_file(&[20.0, -60.0, 80.0, -30.0, 45.0, 45.0]).unwrap();
        let d = chain.dexterity(&regular, JacobianKind::Geometric);
        assert!(d.dexterity > 1e-3 && d.condition_number.is_finite(), "{name} regular: {d:?}");
        let d = chain.dexterity(&regular, JacobianKind::Translational);
        assert!(d.dexterity > 1e-3, "{name} regular, translational: {d:?}");
    }
    let cpm = &robot("fuzzy-cpm").chain;
    let q = cpm.q_from_file(&[0.0, 90.0, -90.0]).unwrap();
    let d = cpm.dexterity(&q, JacobianKind::Translational);
    assert!(d.dexterity == 0.0 && d.condition_number.is_infinite() && d.manipulability < 1e-15, "{d:?}");
}

// ---------------------------------------------------------------------------------------------
// Joint limits and file units

/// Reference: the limits of fuzzy-3r.toml ([−100, 90], [−90, 45], [−90, 90] degrees).
#[test]
fn check_limits_refuses_outside_and_accepts_inside() {
    let chain = &robot("fuzzy-3r").chain;
    let inside = [[0.0, 0.0, 0.0], [89.9, 44.9, -89.9], [-100.0, -90.0, 90.0], [90.0, 45.0, -90.0]];
    for q in inside {
        chain.check_limits(&chain.q_from_file(&q).unwrap()).unwrap_or_else(|e| panic!("{q:?}: {e}"));
    }
    let outside =
        [([95.0, 0.0, 0.0], 1, -100.0, 90.0), ([0.0, 46.0, 0.0], 2, -90.0, 45.0), ([0.0, 0.0, -90.5], 3, -90.0, 90.0)];
    for (q, joint, lo, hi) in outside {
        let err = chain.check_limits(&chain.q_from_file(&q).unwrap()).unwrap_err();
        let Error::OutsideLimits { joint: j, value, lower, upper } = err else { panic!("{q:?}: {err:?}") };
        assert_eq!(j, joint);
        // reported in file units (degrees)
        assert!((value - q[joint - 1]).abs() < 1e-9 && (lower - lo).abs() < 1e-9 && (upper - hi).abs() < 1e-9);
        let msg = err_to_string(&chain.check_limits(&chain.q_from_file(&q).unwrap()));
        assert!(msg.contains(&format!("joint {joint}")) && msg.contains("outside its limits"), "{msg}");
    }
    // a joint without limits accepts anything finite (CPM has no limits)
    let cpm = &robot("fuzzy-cpm").chain;
    cpm.check_limits(&[100.0, -100.0, 1e6]).unwrap();
    // wrong length and non-finite values are refused too
    assert!(matches!(chain.check_limits(&[0.0, 0.0]), Err(Error::JointCount { expected: 3, found: 2 })));
    let err = chain.check_limits(&[0.0, f64::NAN, 0.0]).unwrap_err();
    assert!(matches!(err, Error::Invalid { .. }) && err.to_string().contains("q[2]"), "{err}");
}

fn err_to_string<T: std::fmt::Debug>(r: &kinrel::Result<T>) -> String {
    r.as_ref().unwrap_err().to_string()
}

/// Prismatic limits are lengths and are not converted; URDF limits (radians in the file) are
/// reported in the robot file's degrees. Reference: the files' numbers.
#[test]
fn limits_of_prismatic_and_urdf_joints() {
    let chain = &robot("standard-prismatic").chain;
    assert_eq!(chain.joints[0].limits, Some((0.0, 300.0)));
    let q = chain.q_from_file(&[301.0, 0.0, 0.0, 0.0]).unwrap();
    assert!(matches!(chain.check_limits(&q), Err(Error::OutsideLimits { joint: 1, .. })));
    let ok = chain.q_from_file(&[150.0, 169.0, -5.0, 720.0]).unwrap();
    chain.check_limits(&ok).unwrap();

    let ur5 = &robot("ur5-urdf").chain;
    for j in &ur5.joints {
        let (lo, hi) = j.limits.unwrap();
        assert!((lo + 2.0 * PI).abs() < 1e-15 && (hi - 2.0 * PI).abs() < 1e-15, "{}: {lo}, {hi}", j.name);
    }
    let q = ur5.q_from_file(&[0.0, 0.0, 361.0, 0.0, 0.0, 0.0]).unwrap();
    let Err(Error::OutsideLimits { joint, value, lower, upper }) = ur5.check_limits(&q) else { panic!() };
    assert_eq!(joint, 3);
    assert!((value - 361.0).abs() < 1e-9 && (lower + 360.0).abs() < 1e-9 && (upper - 360.0).abs() < 1e-9);
    // the same limits from the DH file
    let dh = &robot("ur5").chain;
    assert!(matches!(dh.check_limits(&q), Err(Error::OutsideLimits { joint: 3, .. })));
}

/// Reference: degrees to radians by π/180; prismatic values are lengths and pass unchanged;
/// radians pass unchanged. Round trip to 1e-12 relative.
#[test]
fn q_from_file_and_q_to_file_round_trip() {
    let chain = &robot("fuzzy-3r").chain;
    let q_file = [90.0, -45.0, 30.0];
    let q = chain.q_from_file(&q_file).unwrap();
    for (a, b) in q.iter().zip([PI / 2.0, -PI / 4.0, PI / 6.0]) {
        assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    }
    let back = chain.q_to_file(&q);
    for (a, b) in back.iter().zip(q_file) {
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
    }
    // mixed chain in degrees: prismatic values are millimetres, untouched
    let mixed = &robot("standard-prismatic").chain;
    let q_file = [123.5, -170.0, 7.25, 33.0];
    let q = mixed.q_from_file(&q_file).unwrap();
    assert_eq!(q[0], 123.5);
    assert_eq!(q[2], 7.25);
    assert!((q[1] + 170.0 * PI / 180.0).abs() < 1e-15);
    let back = mixed.q_to_file(&q);
    for (a, b) in back.iter().zip(q_file) {
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
    }
    // radians: identity
    let rad = &robot("modified-prismatic").chain;
    let q_file = [0.1, -0.2, 0.3, 0.05, -1.5];
    assert_eq!(rad.q_from_file(&q_file).unwrap(), q_file.to_vec());
    assert_eq!(rad.q_to_file(&q_file), q_file.to_vec());
    // a vector of the wrong length is refused
    assert!(matches!(chain.q_from_file(&[1.0, 2.0]), Err(Error::JointCount { expected: 3, found: 2 })));
}
