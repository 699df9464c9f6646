//! Tests of chains read from URDF: the UR5 against its DH table, a chain with tilted axes, a
//! prismatic, fixed and continuous joint against a hand computation (Rodrigues formula), length
//! units, and refused files.
//!
//! Every test says which independent reference it uses and with which tolerance.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use kinrel::Error;
use kinrel::mechanism::urdf::{chain_from_urdf, chain_from_urdf_robot};
use kinrel::mechanism::{Chain, JointKind};
use kinrel::se3::{Iso3, log_rotation_matrix};
use kinrel::study::{Study, parse_spec};
use kinrel::units::{AngleUnit, LengthUnit, Units};
use nalgebra::{Matrix3, Matrix4, Vector3};
use proptest::prelude::*;

use common::{data, example, load, proptest_config};

fn chain(path: &Path) -> Chain {
    load(path).scenario.chain().clone()
}

const METRE_RAD: Units = Units { length: LengthUnit::Metre, angle: AngleUnit::Radian };

/// Translation distance and rotation angle between two poses.
fn pose_distance(a: &Iso3, b: &Iso3) -> (f64, f64) {
    let ra: Matrix3<f64> = a.rotation.to_rotation_matrix().into_inner();
    let rb: Matrix3<f64> = b.rotation.to_rotation_matrix().into_inner();
    ((a.translation.vector - b.translation.vector).norm(), log_rotation_matrix(&(ra * rb.transpose())).norm())
}

// ---------------------------------------------------------------------------------------------
// UR5: URDF against DH

fn check_ur5(q_deg: &[f64]) -> Result<(), TestCaseError> {
    let dh = chain(&example("ur5.toml"));
    let urdf = chain(&example("ur5-urdf.toml"));
    let q_dh = dh.q_from_file(q_deg).unwrap();
    let q_urdf = urdf.q_from_file(q_deg).unwrap();
    prop_assert_eq!(&q_dh, &q_urdf);
    let (dt, dr) = pose_distance(&dh.pose(&q_dh), &urdf.pose(&q_urdf));
    prop_assert!(dt < 1e-9 && dr < 1e-9, "at {:?}: {} m, {} rad apart", q_deg, dt, dr);
    Ok(())
}

/// Reference: the UR5's published DH table (examples/ur5.toml, standard DH). The URDF
/// (examples/ur5.urdf through examples/ur5-urdf.toml, base turned by 180° about z, T_tool = I)
/// must give the same end-effector pose at zero and at random configurations in ±360°;
/// tolerance 1e-9 m and 1e-9 rad.
#[test]
fn ur5_urdf_equals_ur5_dh_at_zero() {
    check_ur5(&[0.0; 6]).unwrap();
    // and the zero pose is the stretched arm of the DH table (see the comment in ur5.toml)
    let dh = chain(&example("ur5.toml"));
    let p = dh.position(&[0.0; 6]);
    let expected = Vector3::new(-0.81725, -0.19145, 0.089159 - 0.09465);
    assert!((p.coords - expected).norm() < 1e-12, "{p}");
}

proptest! {
    #![proptest_config(proptest_config(64))]

    /// See `ur5_urdf_equals_ur5_dh_at_zero`: ≥ 20 (here 64) random configurations.
    #[test]
    fn ur5_urdf_equals_ur5_dh(q in prop::array::uniform6(-360.0..360.0f64)) {
        check_ur5(&q)?;
    }
}

/// Reference: the joint list of examples/ur5.urdf.
#[test]
fn ur5_urdf_joints_and_limits() {
    let urdf = chain(&example("ur5-urdf.toml"));
    let names: Vec<&str> = urdf.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    );
    assert_eq!(urdf.name, "Universal Robots UR5 (URDF)");
    for j in &urdf.joints {
        assert_eq!(j.kind, JointKind::Revolute);
        assert_eq!(j.limits, Some((-2.0 * PI, 2.0 * PI)));
    }
    // six origin coordinates for each of the 7 joints from base_link to tool0 (6 moving, 1 fixed)
    assert_eq!(urdf.link_parameters.len(), 6 * 7);
    assert_eq!(urdf.link_parameters[0].name, "shoulder_pan_joint.xyz.x");
    assert_eq!(urdf.link_parameters[41].name, "wrist_3_link-tool0_fixed_joint.rpy.roll");
    // ee_link is tool0 turned: x of ee_link is the tool axis (z of tool0)
    let path = example("ur5.urdf");
    let ee = chain_from_urdf(&path, "base_link", "ee_link", METRE_RAD).unwrap();
    let tool0 = chain_from_urdf(&path, "base_link", "tool0", METRE_RAD).unwrap();
    let q = [0.3, -1.0, 1.4, -0.2, 0.9, 2.0];
    let (a, b) = (ee.pose(&q), tool0.pose(&q));
    assert!((a.translation.vector - b.translation.vector).norm() < 1e-15);
    assert!((a.rotation * Vector3::x() - b.rotation * Vector3::z()).norm() < 1e-15);
}

// ---------------------------------------------------------------------------------------------
// A chain with tilted axes, against a hand computation

fn rot(r: Matrix3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m
}

fn trans(v: Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&v);
    m
}

/// Rodrigues: the rotation by `angle` about the unit vector `k`: I + sin θ K + (1 − cos θ) K².
fn rodrigues(k: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let kx = Matrix3::new(0.0, -k.z, k.y, k.z, 0.0, -k.x, -k.y, k.x, 0.0);
    Matrix3::identity() + kx * angle.sin() + kx * kx * (1.0 - angle.cos())
}

/// A URDF `<origin>`: Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll), each by Rodrigues.
fn origin(xyz: [f64; 3], rpy: [f64; 3], scale: f64) -> Matrix4<f64> {
    trans(Vector3::new(xyz[0], xyz[1], xyz[2]) * scale)
        * rot(rodrigues(Vector3::z(), rpy[2]) * rodrigues(Vector3::y(), rpy[1]) * rodrigues(Vector3::x(), rpy[0]))
}

/// Forward kinematics of tests/data/tilted.urdf with the base of tests/data/tilted.toml, by hand:
/// q = [j1 (revolute, axis 0.6 0 0.8), j2 (prismatic, axis y, length unit), j4 (continuous,
/// axis −z), j5 (revolute, axis 0 0.6 −0.8)]; j3 and j6 are fixed. `scale` = length unit per metre.
fn tilted_by_hand(q: &[f64; 4], scale: f64) -> Matrix4<f64> {
    let base = origin([0.5, -0.25, 0.1], [0.0, 0.0, PI / 6.0], scale);
    base * origin([0.1, -0.05, 0.3], [0.1, -0.2, 0.3], scale)
        * rot(rodrigues(Vector3::new(0.6, 0.0, 0.8), q[0]))
        * origin([0.0, 0.2, 0.0], [0.5, 0.0, 0.0], scale)
        * trans(Vector3::y() * q[1])
        * origin([0.05, 0.0, 0.1], [0.0, 0.7, -0.4], scale)
        * origin([0.2, 0.0, 0.0], [0.0, 0.0, 0.25], scale)
        * rot(rodrigues(-Vector3::z(), q[2]))
        * origin([0.0, 0.0, 0.15], [-0.3, 0.2, 0.1], scale)
        * rot(rodrigues(Vector3::new(0.0, 0.6, -0.8), q[3]))
        * origin([0.0, 0.0, 0.05], [0.0, 0.0, 1.2], scale)
}

fn assert_matrix_pose(actual: &Iso3, expected: &Matrix4<f64>, length_tol: f64, what: &str) {
    let a = actual.to_homogeneous();
    let rot_err = (a.fixed_view::<3, 3>(0, 0) - expected.fixed_view::<3, 3>(0, 0)).abs().max();
    let pos_err = (a.fixed_view::<3, 1>(0, 3) - expected.fixed_view::<3, 1>(0, 3)).norm();
    assert!(rot_err < 1e-12 && pos_err < length_tol, "{what}: rotation off by {rot_err:e}, position by {pos_err:e}");
}

proptest! {
    #![proptest_config(proptest_config(128))]

    /// Reference: `tilted_by_hand` (Rodrigues rotations about the file's axes, URDF rpy origins,
    /// written in this test); tolerance 1e-12 on rotation entries and 1e-12 m (1e-9 mm) on
    /// the position, in metres (tilted.toml) and millimetres (tilted-mm.toml, lengths × 1000,
    /// prismatic value in mm).
    #[test]
    fn tilted_axes_match_rodrigues(q in prop::array::uniform4(-3.0..3.0f64)) {
        let m = chain(&data("tilted.toml"));
        let pose = m.pose(&q);
        assert_matrix_pose(&pose, &tilted_by_hand(&q, 1.0), 1e-12, "m");
        let mm = chain(&data("tilted-mm.toml"));
        let q_mm = [q[0], q[1] * 1000.0, q[2], q[3]];
        assert_matrix_pose(&mm.pose(&q_mm), &tilted_by_hand(&q_mm, 1000.0), 1e-9, "mm");
    }
}

/// Reference: the joints of tests/data/tilted.urdf: fixed joints merged, the continuous joint
/// unlimited, limits in radians and (prismatic) in the length unit; each joint frame's z is the
/// URDF axis (in the child frame) — checked against the hand computation at q = 0.
#[test]
fn tilted_chain_structure() {
    let m = chain(&data("tilted.toml"));
    let names: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["j1", "j2", "j4", "j5"]);
    let kinds: Vec<JointKind> = m.joints.iter().map(|j| j.kind).collect();
    assert_eq!(kinds, [JointKind::Revolute, JointKind::Prismatic, JointKind::Revolute, JointKind::Revolute]);
    assert_eq!(m.joints[0].limits, Some((-3.0, 3.0)));
    assert_eq!(m.joints[1].limits, Some((-0.1, 0.25)));
    assert_eq!(m.joints[2].limits, None);
    assert_eq!(m.joints[3].limits, Some((-2.0, 2.0)));
    // joint axes in the world at q = 0, by hand: child-frame rotation times the URDF axis
    let base = origin([0.5, -0.25, 0.1], [0.0, 0.0, PI / 6.0], 1.0);
    let f1 = base * origin([0.1, -0.05, 0.3], [0.1, -0.2, 0.3], 1.0);
    let f2 = f1 * origin([0.0, 0.2, 0.0], [0.5, 0.0, 0.0], 1.0);
    let f4 = f2 * origin([0.05, 0.0, 0.1], [0.0, 0.7, -0.4], 1.0) * origin([0.2, 0.0, 0.0], [0.0, 0.0, 0.25], 1.0);
    let f5 = f4 * origin([0.0, 0.0, 0.15], [-0.3, 0.2, 0.1], 1.0);
    let axes = [
        (f1, Vector3::new(0.6, 0.0, 0.8)),
        (f2, Vector3::y()),
        (f4, -Vector3::z()),
        (f5, Vector3::new(0.0, 0.6, -0.8)),
    ];
    let frames = m.frames(&[0.0; 4]);
    for (k, (f, axis)) in axes.iter().enumerate() {
        let world_axis = f.fixed_view::<3, 3>(0, 0) * axis;
        let z = frames.joints[k].rotation * Vector3::z();
        assert!((z - world_axis).norm() < 1e-12, "joint {k}: z {z:?} vs axis {world_axis:?}");
        let p = frames.joints[k].translation.vector;
        assert!((p - f.fixed_view::<3, 1>(0, 3)).norm() < 1e-12, "joint {k}: origin");
    }
    // the side branch (camera) is not on the path, and a chain to it is one joint long
    let cam = chain_from_urdf(&data("tilted.urdf"), "base", "camera", METRE_RAD).unwrap();
    assert_eq!(cam.dof(), 1);
    // a chain may start inside the tree
    let inner = chain_from_urdf(&data("tilted.urdf"), "l2", "tool", METRE_RAD).unwrap();
    assert_eq!(inner.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>(), ["j4", "j5"]);
}

/// Reference: the URDF is in metres; a robot file in mm scales every length by 1000 (origins,
/// prismatic limits and values) and nothing else; tolerance 1e-12 relative.
#[test]
fn urdf_lengths_scale_with_the_length_unit() {
    let m = chain(&data("tilted.toml"));
    let mm = chain(&data("tilted-mm.toml"));
    assert_eq!(mm.units.length, LengthUnit::Millimetre);
    for (a, b) in m.joints.iter().zip(&mm.joints) {
        assert!((a.fixed.translation.vector * 1000.0 - b.fixed.translation.vector).norm() < 1e-12);
        assert!(a.fixed.rotation.angle_to(&b.fixed.rotation) < 1e-15);
    }
    assert_eq!(mm.joints[1].limits, Some((-100.0, 250.0)));
    assert_eq!(mm.joints[0].limits, Some((-3.0, 3.0)), "angle limits stay radians inside");
    for q in [[0.0, 0.0, 0.0, 0.0], [0.4, -0.05, 2.0, -1.1], [-2.5, 0.2, -0.3, 1.7]] {
        let (pm, pmm) = (m.pose(&q), mm.pose(&[q[0], q[1] * 1000.0, q[2], q[3]]));
        let dt = (pm.translation.vector * 1000.0 - pmm.translation.vector).norm();
        assert!(dt < 1e-12 * 1000.0 * (1.0 + pm.translation.vector.norm()), "{q:?}: {dt}");
        assert!(pm.rotation.angle_to(&pmm.rotation) < 1e-12);
    }
    // the same through chain_from_urdf directly
    let direct =
        chain_from_urdf(&data("tilted.urdf"), "base", "tool", Units { length: LengthUnit::Millimetre, ..METRE_RAD })
            .unwrap();
    assert!((direct.joints[0].fixed.translation.vector - Vector3::new(100.0, -50.0, 300.0)).norm() < 1e-12);
    // and the UR5 in mm reaches 817.25 mm at zero
    let spec = parse_spec(
        "[robot]\nlength_unit = \"mm\"\nangle_unit = \"deg\"\nurdf = \"ur5.urdf\"\nbase_link = \"base_link\"\n\
         tip_link = \"tool0\"\nbase = { rpy = [0, 0, 180] }\n",
        &example("virtual.toml"),
    )
    .unwrap();
    let ur5_mm = Study::from_spec(spec, &example("virtual.toml")).unwrap().scenario.chain().clone();
    let p = ur5_mm.position(&[0.0; 6]);
    assert!((p.coords - Vector3::new(-817.25, -191.45, -5.491)).norm() < 1e-9, "{p}");
}

// ---------------------------------------------------------------------------------------------
// Refused URDF files: an error naming the problem, never a panic

fn urdf_message(r: kinrel::Result<Chain>) -> String {
    match r {
        Err(e @ Error::Urdf { .. }) => e.to_string(),
        Err(e) => panic!("expected a URDF error, got {e:?}"),
        Ok(c) => panic!("expected an error, got a chain of {} joints", c.dof()),
    }
}

/// Reference: the link names of tests/data/tilted.urdf.
#[test]
fn missing_links_are_named() {
    let path = data("tilted.urdf");
    let msg = urdf_message(chain_from_urdf(&path, "base", "gripper", METRE_RAD));
    assert!(msg.contains("tip_link `gripper` is not a link"), "{msg}");
    assert!(msg.contains("tilted.urdf") && msg.contains("\"flange\""), "lists the links: {msg}");
    let msg = urdf_message(chain_from_urdf(&path, "world", "tool", METRE_RAD));
    assert!(msg.contains("base_link `world` is not a link"), "{msg}");
    // through a robot file too
    let text = "[robot]\nlength_unit = \"m\"\nangle_unit = \"rad\"\nurdf = \"tilted.urdf\"\nbase_link = \"base\"\n\
                tip_link = \"gripper\"\n";
    let p = data("virtual.toml");
    let err = Study::from_spec(parse_spec(text, &p).unwrap(), &p).unwrap_err();
    assert!(matches!(err, Error::Urdf { .. }) && err.to_string().contains("gripper"), "{err}");
}

/// Reference: the tree of tests/data/tilted.urdf (camera hangs off l1; tool is below l2).
#[test]
fn tip_must_descend_from_base() {
    let path = data("tilted.urdf");
    for (base, tip) in [("l2", "camera"), ("tool", "base"), ("camera", "tool")] {
        let msg = urdf_message(chain_from_urdf(&path, base, tip, METRE_RAD));
        assert!(msg.contains(&format!("link `{tip}` does not descend from `{base}`")), "{msg}");
    }
    // base = tip, or only fixed joints in between: no movable joint
    let msg = urdf_message(chain_from_urdf(&path, "l2", "l2", METRE_RAD));
    assert!(msg.contains("no movable joint"), "{msg}");
    let msg = urdf_message(chain_from_urdf(&path, "l2", "l3", METRE_RAD));
    assert!(msg.contains("no movable joint between `l2` and `l3`"), "{msg}");
}

/// Reference: tests/data/bad-zero-axis.urdf, whose joint `no_axis` has axis 0 0 0.
#[test]
fn zero_axis_is_refused() {
    let path = data("bad-zero-axis.urdf");
    let msg = urdf_message(chain_from_urdf(&path, "base", "tip", METRE_RAD));
    assert!(msg.contains("joint `no_axis` has a zero or non-finite axis"), "{msg}");
    // the part of the file before that joint is fine
    assert_eq!(chain_from_urdf(&path, "base", "l1", METRE_RAD).unwrap().dof(), 1);
}

/// Reference: tests/data/bad-floating.urdf, whose joint `free_flyer` (world → base) is floating.
#[test]
fn floating_joint_on_the_path_is_refused() {
    let path = data("bad-floating.urdf");
    let msg = urdf_message(chain_from_urdf(&path, "world", "tip", METRE_RAD));
    assert!(msg.contains("joint `free_flyer` is of type Floating"), "{msg}");
    assert!(msg.contains("revolute, continuous, prismatic and fixed"), "says what is accepted: {msg}");
    // off the path it does not matter
    assert_eq!(chain_from_urdf(&path, "base", "tip", METRE_RAD).unwrap().dof(), 1);
}

/// Reference: tests/data/bad-malformed.urdf is not well-formed XML (an unclosed element).
#[test]
fn malformed_xml_is_refused() {
    let path = data("bad-malformed.urdf");
    let msg = urdf_message(chain_from_urdf(&path, "base", "tip", METRE_RAD));
    assert!(msg.starts_with("URDF ") && msg.contains("bad-malformed.urdf"), "names the file: {msg}");
    assert!(msg.contains("not properly nested"), "says what is wrong: {msg}");
    // not XML at all
    let robot = urdf_rs::read_from_string("this is not xml");
    assert!(robot.is_err());
    // a missing URDF file is an I/O error naming it
    let err = chain_from_urdf(&data("no-such.urdf"), "base", "tip", METRE_RAD).unwrap_err();
    assert!(matches!(err, Error::Io { .. }) && err.to_string().contains("no-such.urdf"), "{err}");
}

/// Reference: the checks of `chain_from_urdf_robot` on parsed robots: non-finite origins and
/// inverted limits name the joint.
#[test]
fn bad_numbers_in_a_urdf_are_refused() {
    let xml = |origin: &str, limit: &str| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"/>
               <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
               <origin {origin}/><axis xyz="0 0 1"/><limit {limit} effort="1" velocity="1"/></joint></robot>"#
        )
    };
    let path = Path::new("inline.urdf");
    let parsed = urdf_rs::read_from_string(&xml(r#"xyz="0 0 inf""#, r#"lower="-1" upper="1""#)).unwrap();
    let msg = urdf_message(chain_from_urdf_robot(&parsed, path, "a", "b", METRE_RAD));
    assert!(msg.contains("joint `j` has a non-finite origin"), "{msg}");
    let parsed = urdf_rs::read_from_string(&xml(r#"xyz="0 0 0""#, r#"lower="1" upper="-1""#)).unwrap();
    let msg = urdf_message(chain_from_urdf_robot(&parsed, path, "a", "b", METRE_RAD));
    assert!(msg.contains("joint `j` has limits [1, -1]"), "{msg}");
    let parsed = urdf_rs::read_from_string(&xml(r#"xyz="0 0 0""#, r#"lower="-1" upper="1""#)).unwrap();
    assert_eq!(chain_from_urdf_robot(&parsed, path, "a", "b", METRE_RAD).unwrap().joints[0].limits, Some((-1.0, 1.0)));
}

/// URDF 1.2 says an omitted `lower`/`upper` means no limit (urdf-rs reads them as ∓∞); such a
/// revolute joint should become an unlimited joint (or one-sided limits), not be refused.
#[test]
fn urdf_1_2_omitted_limits_mean_no_limit() {
    let xml = r#"<robot name="r" version="1.2"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <axis xyz="0 0 1"/><limit effort="1" velocity="1"/></joint></robot>"#;
    let parsed = urdf_rs::read_from_string(xml).unwrap();
    assert_eq!(parsed.joints[0].limit.lower, f64::NEG_INFINITY);
    let chain = chain_from_urdf_robot(&parsed, Path::new("inline.urdf"), "a", "b", METRE_RAD).unwrap();
    assert_eq!(chain.joints[0].limits, None);
}

/// A revolute joint needs a `<limit>` (URDF spec; urdfdom refuses the file without one). urdf-rs
/// then fills in lower = upper = 0, and kinrel builds a joint locked at [0, 0]: every non-zero
/// value fails `check_limits` later with "outside its limits [0, 0]". It should be refused here,
/// naming the joint and its missing limits.
#[test]
fn revolute_joint_without_limits_is_refused() {
    let xml = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#;
    let parsed = urdf_rs::read_from_string(xml).unwrap();
    let msg = urdf_message(chain_from_urdf_robot(&parsed, Path::new("inline.urdf"), "a", "b", METRE_RAD));
    assert!(msg.contains("joint `j`") && msg.contains("limit"), "{msg}");
}

// ---------------------------------------------------------------------------------------------
// URDF as people write it, and input that used to crash the XML layer

/// A URDF written to a fresh file under the build's temporary folder.
fn temp_urdf(name: &str, text: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("urdf-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Reproducer of a stack overflow: elements nested 100,000 deep made the recursive XML reader
/// abort the process. The flat pre-scan refuses it naming the limit, the element and its line.
#[test]
fn deeply_nested_urdf_is_refused_not_a_stack_overflow() {
    let text = format!("<robot name=\"r\">\n{}{}</robot>", "<a>".repeat(100_000), "</a>".repeat(100_000));
    let path = temp_urdf("deep.urdf", &text);
    let msg = urdf_message(chain_from_urdf(&path, "base", "tip", METRE_RAD));
    assert!(msg.contains("line 2: element <a> nests more than 100 levels deep"), "{msg}");
}

/// iCub and Romeo descriptions carry an empty `<texture/>` in a `<material>`: urdf-rs refused the
/// file with "missing field `filename`". Visual-only elements are ignored. Reference: the same
/// robot without any visual element (tests/data/tilted.urdf) gives the same chain, bit for bit.
#[test]
fn visual_only_elements_are_ignored() {
    let plain = std::fs::read_to_string(data("tilted.urdf")).unwrap();
    let decorated = plain
        .replacen(
            "<robot name=\"tilted\">",
            "<robot name=\"tilted\">\n  <material name=\"skin\"><color rgba=\"1 1 1 1\"/><texture/></material>",
            1,
        )
        .replacen(
            "<link name=\"l1\"/>",
            "<link name=\"l1\"><visual><geometry><mesh/></geometry><material name=\"x\"><texture/></material></visual>\
             <collision><geometry><box/></geometry></collision></link>",
            1,
        );
    // Without the blanking, urdf-rs itself refuses the decorated file.
    assert!(urdf_rs::read_from_string(&decorated).is_err());
    let path = temp_urdf("decorated.urdf", &decorated);
    let a = chain_from_urdf(&data("tilted.urdf"), "base", "tool", METRE_RAD).unwrap();
    let b = chain_from_urdf(&path, "base", "tool", METRE_RAD).unwrap();
    assert_eq!(a.dof(), b.dof());
    let q = [0.3, 0.02, -0.7, 1.1];
    assert_eq!(a.pose(&q), b.pose(&q));
}

/// A link that is the child of two joints: the message says so (it said "does not descend from
/// base"), naming both joints and their lines in the file.
#[test]
fn link_with_two_parents_is_named() {
    let text = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n\
        <joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>\n\
        <joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n</robot>";
    let path = temp_urdf("two-parents.urdf", text);
    let msg = urdf_message(chain_from_urdf(&path, "a", "c", METRE_RAD));
    assert!(msg.contains("link `c` (line 4) has two parents: joints `j1` (line 5) and `j2` (line 6)"), "{msg}");
}

/// Errors about a joint give its line. Reference: `<joint name="no_axis"` is on line 14 of
/// tests/data/bad-zero-axis.urdf.
#[test]
fn joint_errors_give_the_line() {
    let msg = urdf_message(chain_from_urdf(&data("bad-zero-axis.urdf"), "base", "tip", METRE_RAD));
    assert!(msg.contains("line 14: joint `no_axis` has a zero or non-finite axis"), "{msg}");
}

/// A URDF robot as people write it: no `length_unit`/`angle_unit` (the URDF's metres and
/// radians), no `base_link` (the tree's root). Reference: the same robot with every key given,
/// bit for bit at a configuration.
#[test]
fn urdf_robot_defaults_to_metres_radians_and_the_root() {
    let p = data("virtual.toml");
    let full = "[robot]\nlength_unit = \"m\"\nangle_unit = \"rad\"\nurdf = \"tilted.urdf\"\nbase_link = \"base\"\n\
                tip_link = \"tool\"\n";
    let short = "[robot]\nurdf = \"tilted.urdf\"\ntip_link = \"tool\"\n";
    let a = Study::from_spec(parse_spec(full, &p).unwrap(), &p).unwrap();
    let b = Study::from_spec(parse_spec(short, &p).unwrap(), &p).unwrap();
    assert_eq!(b.scenario.chain().units, METRE_RAD);
    let q = [0.3, 0.02, -0.7, 1.1];
    assert_eq!(a.scenario.chain().pose(&q), b.scenario.chain().pose(&q));
    // A tree with one leaf needs no tip_link either: the 2-joint file below ends at `tip`.
    let text = "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"tip\"/>\n\
        <joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>\
        <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n\
        <joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"tip\"/><origin xyz=\"0.5 0 0\"/>\
        <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>";
    let path = temp_urdf("one-leaf.urdf", text);
    let c = kinrel::mechanism::urdf::chain_from_urdf_defaults(&path, None, None, METRE_RAD).unwrap();
    assert_eq!(c.dof(), 2);
    // Closed form: the tip is 0.5 m along x of joint 1's frame, turned by q1 about z.
    let t = c.pose(&[0.4, 0.0]).translation.vector;
    assert!((t - Vector3::new(0.5 * 0.4f64.cos(), 0.5 * 0.4f64.sin(), 0.0)).norm() < 1e-15, "{t}");
}

/// A mimic joint on the path was silently taken as an independent joint (one more variable, a
/// different robot). It is honoured: `j2` follows `j1` (q2 = 2 q1), one variable drives both.
/// Reference: two turns about the same z axis at the origin, so the tip frame turns by
/// q1 + 2 q1 = 3 q1 (tolerance 1e-15); the coupled joint's limits ±1 bind the master to ±0.5.
/// Off the path it does not matter.
#[test]
fn mimic_joint_on_the_path_is_honoured_not_taken_as_independent() {
    let text = "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n\
        <joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>\
        <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n\
        <joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/><axis xyz=\"0 0 1\"/>\
        <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/><mimic joint=\"j1\" multiplier=\"2\"/></joint></robot>";
    let path = temp_urdf("mimic.urdf", text);
    let chain = chain_from_urdf(&path, "a", "c", METRE_RAD).unwrap();
    assert_eq!((chain.dof(), chain.independent_dof()), (2, 1));
    let q = chain.q_from_file(&[0.3]).unwrap();
    assert_eq!(q, [0.3, 0.6]);
    let angle = chain.pose(&q).rotation.angle();
    assert!((angle - 0.9).abs() < 1e-15, "{angle}");
    assert_eq!(chain.independent_limits(0), Some((-0.5, 0.5)));
    assert!(chain.check_limits(&chain.q_from_file(&[0.6]).unwrap()).is_err());
    let e = chain.q_from_file(&[0.3, 0.6]).unwrap_err().to_string();
    assert!(e.contains("expected 1 joint values, one per independent joint [\"j1\"], found 2"), "{e}");
    assert_eq!(chain_from_urdf(&path, "a", "b", METRE_RAD).unwrap().dof(), 1);
}
