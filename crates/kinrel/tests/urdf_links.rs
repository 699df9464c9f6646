//! Link tolerances of URDF chains (the six coordinates of every joint origin on the path) and
//! inputs named by joint, checked against chains rebuilt from a URDF text in which the number of
//! one origin coordinate is edited: an independent path through the URDF reader.
//!
//! Every test says which independent reference it uses and with which tolerance.

mod common;

use std::path::Path;

use kinrel::mechanism::Chain;
use kinrel::mechanism::chain::Site;
use kinrel::mechanism::urdf::chain_from_urdf_text;
use kinrel::propagation::PoseErrorModel;
use kinrel::propagation::exact::ExactModel;
use kinrel::propagation::inputs::{Clearance, Inputs};
use kinrel::propagation::linear::LinearModel;
use kinrel::se3::{Twist, log_rotation};
use kinrel::study::Study;
use kinrel::uncertainty::Uncertain;
use kinrel::units::{AngleUnit, LengthUnit, Units};

use common::example;

/// One joint of the test tree: name, type, origin xyz (m) and rpy (rad), axis.
struct J {
    name: &'static str,
    kind: &'static str,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
}

/// A chain with every case of where an origin lies: two fixed joints before the first moving
/// joint (folded into its fixed transform), tilted axes and an axis along −z (whose alignment
/// rotation is a half turn), a prismatic joint, two consecutive fixed joints between moving
/// joints, a pitch of π/2 (as the UR5 has), and two fixed joints after the last moving joint
/// (folded into the tool).
fn tree() -> Vec<J> {
    let j = |name, kind, xyz, rpy, axis| J { name, kind, xyz, rpy, axis };
    vec![
        j("mount", "fixed", [0.02, -0.01, 0.05], [0.2, -0.1, 0.4], [0.0, 0.0, 1.0]),
        j("adapter", "fixed", [0.0, 0.03, 0.01], [0.0, 0.3, -0.2], [0.0, 0.0, 1.0]),
        j("j1", "revolute", [0.1, -0.05, 0.3], [0.1, -0.2, 0.3], [0.6, 0.0, 0.8]),
        j("j2", "prismatic", [0.0, 0.2, 0.0], [0.5, 0.0, 0.0], [0.0, 1.0, 0.0]),
        j("f3", "fixed", [0.05, 0.0, 0.1], [0.0, 0.7, -0.4], [0.0, 0.0, 1.0]),
        j("f4", "fixed", [0.2, 0.0, 0.0], [0.0, 0.0, 0.25], [0.0, 0.0, 1.0]),
        j("j5", "continuous", [0.0, 0.0, 0.15], [-0.3, 0.2, 0.1], [0.0, 0.0, -1.0]),
        j("j6", "revolute", [0.0, 0.13, 0.02], [0.0, std::f64::consts::FRAC_PI_2, 0.0], [0.0, 0.6, -0.8]),
        j("f7", "fixed", [0.0, 0.0, 0.05], [0.0, 0.0, 1.2], [0.0, 0.0, 1.0]),
        j("f8", "fixed", [0.01, 0.08, -0.02], [-1.1, 0.4, 0.3], [0.0, 0.0, 1.0]),
    ]
}

/// The URDF text of `tree()` with each edit `(joint, coordinate, delta)` applied: the origin
/// coordinate (0–2 xyz, 3–5 roll, pitch, yaw) of the joint moved by `delta` (metres or radians).
/// Numbers are written in full (`{:?}`).
fn urdf(edits: &[(&str, usize, f64)]) -> String {
    let joints = tree();
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"test\">\n  <link name=\"l0\"/>\n");
    for (i, j) in joints.iter().enumerate() {
        let (mut xyz, mut rpy) = (j.xyz, j.rpy);
        for &(name, k, d) in edits {
            if name == j.name {
                if k < 3 { xyz[k] += d } else { rpy[k - 3] += d }
            }
        }
        let limit = if j.kind == "revolute" || j.kind == "prismatic" {
            "<limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/>"
        } else {
            ""
        };
        s += &format!(
            "  <link name=\"l{}\"/>\n  <joint name=\"{}\" type=\"{}\">\n    <parent link=\"l{i}\"/>\n    <child link=\"l{}\"/>\n    \
             <origin xyz=\"{:?} {:?} {:?}\" rpy=\"{:?} {:?} {:?}\"/>\n    <axis xyz=\"{} {} {}\"/>\n    {limit}\n  </joint>\n",
            i + 1,
            j.name,
            j.kind,
            i + 1,
            xyz[0],
            xyz[1],
            xyz[2],
            rpy[0],
            rpy[1],
            rpy[2],
            j.axis[0],
            j.axis[1],
            j.axis[2]
        );
    }
    s + "</robot>\n"
}

fn build(text: &str, units: Units) -> Chain {
    chain_from_urdf_text(text, Path::new("test.urdf"), "l0", &format!("l{}", tree().len()), units).unwrap()
}

const UNITS: [Units; 2] = [
    Units { length: LengthUnit::Metre, angle: AngleUnit::Radian },
    Units { length: LengthUnit::Millimetre, angle: AngleUnit::Degree },
];

const Q: [f64; 4] = [0.4, 0.07, -1.1, 0.8];

/// The joint values of `Q` in the chain's internal units (the prismatic j2 in its length unit).
fn q_of(chain: &Chain) -> Vec<f64> {
    let scale = chain.units.length.per_metre();
    vec![Q[0], Q[1] * scale, Q[2], Q[3]]
}

/// `(joint, coordinate index, file step per internal unit)` of a link parameter's name.
fn parse_name(name: &str, scale: f64) -> (String, usize, f64) {
    let coords = ["xyz.x", "xyz.y", "xyz.z", "rpy.roll", "rpy.pitch", "rpy.yaw"];
    let k = coords.iter().position(|c| name.ends_with(&format!(".{c}"))).unwrap();
    let joint = name[..name.len() - coords[k].len() - 1].to_owned();
    (joint, k, if k < 3 { 1.0 / scale } else { 1.0 })
}

/// The structure: six parameters per joint of the path, in path order, with their nominal
/// values (lengths scaled into the length unit) and their sites (reference: the tree above —
/// which fixed transform each origin is folded into).
#[test]
fn every_origin_on_the_path_gives_six_parameters_at_its_site() {
    for units in UNITS {
        let chain = build(&urdf(&[]), units);
        let scale = units.length.per_metre();
        let p = &chain.link_parameters;
        assert_eq!(p.len(), 6 * tree().len());
        let sites = [
            Site::BeforeMotion(0),
            Site::BeforeMotion(0),
            Site::BeforeMotion(0),
            Site::BeforeMotion(1),
            Site::BeforeMotion(2),
            Site::BeforeMotion(2),
            Site::BeforeMotion(2),
            Site::BeforeMotion(3),
            Site::Tool,
            Site::Tool,
        ];
        // in each joint: the translations, then yaw, pitch, roll (the order of the factors)
        let order = [0, 1, 2, 5, 4, 3];
        for (i, j) in tree().iter().enumerate() {
            for (m, &k) in order.iter().enumerate() {
                let q = &p[6 * i + m];
                let (joint, kk, _) = parse_name(&q.name, scale);
                assert_eq!((joint.as_str(), kk), (j.name, k));
                let nominal = if k < 3 { j.xyz[k] * scale } else { j.rpy[k - 3] };
                assert_eq!(q.nominal, nominal, "{}", q.name);
                assert_eq!(q.site, sites[i], "{}", q.name);
            }
        }
    }
}

/// Reference: central differences (h = 1e-6 in internal units) of the FK of chains rebuilt from
/// the URDF text with the origin coordinate's number edited by ±h, for every coordinate of every
/// joint (moving, fixed before, between and after the moving joints), in m/rad and in mm/deg.
/// Tolerance 1e-7 relative to the column (+1e-9 absolute in the length unit or rad, for columns
/// that vanish).
#[test]
fn linear_link_columns_equal_central_differences_of_rebuilt_chains() {
    for units in UNITS {
        let chain = build(&urdf(&[]), units);
        let scale = units.length.per_metre();
        let q = q_of(&chain);
        let mut b = Inputs::builder(&chain);
        for p in &chain.link_parameters {
            b = b.link_error(&p.name, Uncertain::normal(0.0, 1.0).unwrap()).unwrap();
        }
        let inputs = b.build();
        assert_eq!(inputs.dim(), chain.link_parameters.len());
        let lin = LinearModel::new(&chain, &inputs, &q).unwrap();
        let jx = lin.jacobian_x(&vec![0.0; inputs.dim()]);
        for (k, p) in chain.link_parameters.iter().enumerate() {
            let h = 1e-6;
            let (joint, c, per) = parse_name(&p.name, scale);
            let plus = build(&urdf(&[(&joint, c, h * per)]), units).pose(&q);
            let minus = build(&urdf(&[(&joint, c, -h * per)]), units).pose(&q);
            let dt = (plus.translation.vector - minus.translation.vector) / (2.0 * h);
            let dr = log_rotation(&(plus.rotation * minus.rotation.inverse())) / (2.0 * h);
            let fd = Twist::new(dr.x, dr.y, dr.z, dt.x, dt.y, dt.z);
            let d = (jx.column(k) - fd).norm();
            assert!(d <= 1e-7 * fd.norm() + 1e-9, "{} ({units:?}): linear {} vs fd {fd}", p.name, jx.column(k));
        }
    }
}

/// Reference: the FK of the chain rebuilt from the URDF text with one origin coordinate moved by
/// a finite amount (0.03 rad, 3 mm), for every coordinate of every joint. Tolerance 1e-12
/// relative to the chain's reach in translation, 1e-12 rad in rotation.
#[test]
fn exact_model_at_a_finite_deviation_equals_the_rebuilt_chain() {
    for units in UNITS {
        let chain = build(&urdf(&[]), units);
        let scale = units.length.per_metre();
        let q = q_of(&chain);
        for p in &chain.link_parameters {
            let (joint, c, per) = parse_name(&p.name, scale);
            let delta = if c < 3 { 0.003 * scale } else { 0.03 };
            let inputs =
                Inputs::builder(&chain).link_error(&p.name, Uncertain::normal(0.0, 1.0).unwrap()).unwrap().build();
            let exact = ExactModel::new(&chain, &inputs, &q).unwrap();
            let rebuilt = build(&urdf(&[(&joint, c, delta * per)]), units).pose(&q);
            let got = exact.perturbed_pose(&[delta]);
            let dt = (got.translation.vector - rebuilt.translation.vector).norm();
            let dr = log_rotation(&(got.rotation * rebuilt.rotation.inverse())).norm();
            assert!(dt <= 1e-12 * chain.reach() && dr <= 1e-12, "{} ({units:?}): {dt}, {dr} rad", p.name);
            // and the pose error is the rebuilt chain's against the nominal
            let nominal = chain.pose(&q);
            let e = exact.pose_error(&[delta]);
            let et = rebuilt.translation.vector - nominal.translation.vector;
            assert!(
                (Twist::new(0.0, 0.0, 0.0, et.x, et.y, et.z) - Twist::new(0.0, 0.0, 0.0, e[3], e[4], e[5])).norm()
                    <= 1e-12 * chain.reach()
            );
        }
    }
}

/// Simultaneous finite deviations: all twelve coordinates of the two origins folded into the
/// tool (whose terms the exact model applies as a product in parameter order, the order of the
/// factors of `O(c + δ)`), the nine translations of the three origins folded into j5's fixed
/// transform (which commute), and j6's pitch. Reference: the FK of the chain rebuilt from the
/// URDF text with all 22 numbers edited; tolerance 1e-12 relative to the reach, 1e-12 rad.
#[test]
fn exact_model_with_simultaneous_deviations_equals_the_rebuilt_chain() {
    for units in UNITS {
        let chain = build(&urdf(&[]), units);
        let scale = units.length.per_metre();
        let q = q_of(&chain);
        let chosen = |name: &str| {
            let (joint, c, _) = parse_name(name, scale);
            matches!(joint.as_str(), "f7" | "f8")
                || (matches!(joint.as_str(), "f3" | "f4" | "j5") && c < 3)
                || name == "j6.rpy.pitch"
        };
        let mut b = Inputs::builder(&chain);
        let mut edits = Vec::new();
        let mut x = Vec::new();
        for (k, p) in chain.link_parameters.iter().enumerate().filter(|(_, p)| chosen(&p.name)) {
            b = b.link_error(&p.name, Uncertain::normal(0.0, 1.0).unwrap()).unwrap();
            let (joint, c, per) = parse_name(&p.name, scale);
            // distinct deviations of ±(1…3) mm and ±(0.01…0.03) rad
            let d = (if k % 2 == 0 { 1.0 } else { -1.0 })
                * (1.0 + (k % 3) as f64)
                * if c < 3 { 0.001 * scale } else { 0.01 };
            edits.push((joint, c, d * per));
            x.push(d);
        }
        assert_eq!(x.len(), 22);
        let exact = ExactModel::new(&chain, &b.build(), &q).unwrap();
        let edits: Vec<(&str, usize, f64)> = edits.iter().map(|(j, c, d)| (j.as_str(), *c, *d)).collect();
        let rebuilt = build(&urdf(&edits), units).pose(&q);
        let got = exact.perturbed_pose(&x);
        let dt = (got.translation.vector - rebuilt.translation.vector).norm();
        let dr = log_rotation(&(got.rotation * rebuilt.rotation.inverse())).norm();
        assert!(dt <= 1e-12 * chain.reach() && dr <= 1e-12, "({units:?}): {dt}, {dr} rad");
    }
}

/// Inputs by joint name on a URDF chain: the builder takes names, and the parameters are named
/// by joint (`joint j5 beta_xy`, `joint j2 error`); numbers and names give the same model.
/// Reference: the linear model built by joint index, which must give the same columns (bit for
/// bit: the same inputs in the same order).
#[test]
fn inputs_by_joint_name_are_named_by_joint() {
    let chain = build(&urdf(&[]), UNITS[0]);
    let c = Clearance { b_xy: Uncertain::triangular(0.0, 1e-5, 2e-5).unwrap(), ..Clearance::NONE };
    let e = Uncertain::normal(0.0, 1e-3).unwrap();
    let by_name = Inputs::builder(&chain).clearance("j5", c).unwrap().joint_error("j2", e).unwrap().build();
    let by_index = Inputs::builder(&chain).clearance(2, c).unwrap().joint_error(1, e).unwrap().build();
    let names: Vec<&str> = by_name.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["joint j5 b_xy", "joint j2 error"]);
    assert_eq!(by_name, by_index);
    let err = Inputs::builder(&chain).joint_error("elbow", e).unwrap_err().to_string();
    assert!(err.contains("elbow") && err.contains("\"j6\""), "{err}");
    // a clearance out of its domain names the joint by name
    let bad = Clearance { b_xy: Uncertain::uniform(-2e-5, -1e-5).unwrap(), ..Clearance::NONE };
    let err = Inputs::builder(&chain).clearance("j6", bad).unwrap_err().to_string();
    assert!(err.contains("joint j6 b_xy"), "{err}");
    let err = Inputs::builder(&chain).link_error("j6.xyz.w", e).unwrap_err().to_string();
    assert!(err.contains("j6") && err.contains("rpy.pitch"), "{err}");
    let err = Inputs::builder(&chain).link_error("j9.xyz.x", e).unwrap_err().to_string();
    assert!(err.contains("\"f8\""), "{err}");
}

fn ur5_study(inputs: &str) -> kinrel::Result<Study> {
    let dir = example("");
    let text = format!(
        "[robot]\nlength_unit = \"mm\"\nangle_unit = \"deg\"\nurdf = \"ur5.urdf\"\nbase_link = \"base_link\"\ntip_link = \
         \"tool0\"\n\n[[analysis]]\nq = [10, -60, 80, -20, 90, 30]\n\n{inputs}\n[limit]\ne_max = 1.0\n"
    );
    Study::from_toml(&text, &dir.join("inline.toml"))
}

/// A UR5 study with inputs by joint name and link errors by dotted names, flattened from TOML's
/// nested tables: the inputs are those of the builder with the same values in internal units
/// (reference: `Inputs::builder` by joint index, mm and radians by hand), and named by joint.
#[test]
fn a_urdf_study_takes_names_and_dotted_link_errors() {
    let study = ur5_study(
        "[clearance]\nb_xy = 0.01\n[clearance.joint.elbow_joint]\nb_xy = { uniform = [0, 0.02] }\n[clearance.joint.2]\nnone \
         = true\n\n[joint_error.joint]\nshoulder_pan_joint = { normal = { mean = 0, std = 0.01 } }\n3 = { normal = { mean = 0, \
         std = 0.02 } }\n\n[link_error]\nshoulder_pan_joint.xyz.z = { normal = { mean = 0, std = 0.1 } }\nwrist_3_link-tool0_fixed_joint.rpy.roll = { normal = { mean = 0, std = 0.05 } }\n\n[link_error.elbow_joint.rpy]\npitch = { uniform = [-0.01, 0.01] }\n",
    )
    .unwrap();
    let chain = study.scenario.chain().clone();
    let names: Vec<&str> = study.scenario.inputs().parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "joint elbow_joint b_xy",
            "joint shoulder_pan_joint error",
            "joint elbow_joint error",
            "link shoulder_pan_joint.xyz.z",
            "link elbow_joint.rpy.pitch",
            "link wrist_3_link-tool0_fixed_joint.rpy.roll",
        ]
    );
    let r = 1f64.to_radians();
    let crisp = Clearance { b_xy: Uncertain::Crisp(0.01), ..Clearance::NONE };
    let mut b = Inputs::builder(&chain);
    for j in [0, 3, 4, 5] {
        b = b.clearance(j, crisp).unwrap();
    }
    let expected = b
        .clearance(2, Clearance { b_xy: Uncertain::Uniform([0.0, 0.02]), ..Clearance::NONE })
        .unwrap()
        .joint_error(0, Uncertain::Normal { mean: 0.0, std: 0.01 * r })
        .unwrap()
        .joint_error(2, Uncertain::Normal { mean: 0.0, std: 0.02 * r })
        .unwrap()
        .link_error("shoulder_pan_joint.xyz.z", Uncertain::Normal { mean: 0.0, std: 0.1 })
        .unwrap()
        .link_error("elbow_joint.rpy.pitch", Uncertain::Uniform([-0.01 * r, 0.01 * r]))
        .unwrap()
        .link_error("wrist_3_link-tool0_fixed_joint.rpy.roll", Uncertain::Normal { mean: 0.0, std: 0.05 * r })
        .unwrap()
        .build();
    assert_eq!(study.scenario.inputs(), &expected);
    // the per-joint groups (sensitivity, [design] weights) and --scale names follow the names:
    // by the roles, elbow_joint's inputs are its clearance b_xy and its joint error (0 and 2)
    let params = &study.scenario.inputs().parameters;
    let groups = kinrel::reliability::sensitivity::groups::by_joint(params);
    let g: Vec<(&str, Vec<usize>)> = groups.iter().map(|g| (g.name.as_str(), g.members.clone())).collect();
    assert_eq!(g, [("joint elbow_joint", vec![0, 2]), ("joint shoulder_pan_joint", vec![1])]);
    let named = kinrel::propagation::scaled::ScaleGroup::Named(vec!["joint elbow_joint".into()]);
    let scaling = kinrel::propagation::scaled::Scaling::select(params, &named).unwrap();
    let chosen: Vec<usize> = (0..params.len()).filter(|&k| scaling.centres()[k].is_some()).collect();
    assert_eq!(chosen, [0, 2]);
}

/// Bad names in a URDF study are refused naming the field and the names there are.
#[test]
fn bad_joint_and_link_names_name_the_field() {
    let msg = |inputs: &str| ur5_study(inputs).unwrap_err().to_string();
    let e = msg("[joint_error.joint]\nelbow = 0.1\n");
    assert!(e.contains("joint_error.joint.elbow") && e.contains("\"elbow_joint\""), "{e}");
    let e = msg("[clearance.joint.wrist_9_joint]\nb_xy = 0.01\n");
    assert!(e.contains("clearance.joint.wrist_9_joint") && e.contains("\"wrist_3_joint\""), "{e}");
    let e = msg("[joint_error.joint]\nelbow_joint = 0.1\n3 = 0.2\n");
    assert!(e.contains("joint elbow_joint is given twice"), "{e}");
    let e = msg("[link_error]\nelbow_joint.xyz.w = 0.1\n");
    assert!(e.contains("link_error.elbow_joint.xyz.w") && e.contains("rpy.yaw"), "{e}");
    let e = msg("[link_error]\nelbow.xyz.x = 0.1\n");
    assert!(e.contains("link_error.elbow.xyz.x") && e.contains("\"shoulder_lift_joint\""), "{e}");
    let e = msg("[link_error]\nelbow_joint.xyz.x = { normal = { mean = 0, sigma = 1 } }\n");
    assert!(e.contains("link_error.elbow_joint.xyz.x") && e.contains("sigma"), "{e}");
    let e = msg("[link_error]\nelbow_joint.xyz.x = { normal = { mean = 0, std = -1 } }\n");
    assert!(e.contains("link_error.elbow_joint.xyz.x"), "{e}");
    let e = msg("[link_error.elbow_joint.xyz]\n");
    assert!(e.contains("link_error.elbow_joint.xyz") && e.contains("empty"), "{e}");
    let e = msg("[clearance.joint.elbow_joint]\nb_xy = { uniform = [-0.02, -0.01] }\n");
    assert!(e.contains("clearance.joint.elbow_joint.b_xy"), "{e}");
}
