//! Bad study and robot files are refused with an error that names the problem: one test per
//! case, each checking the error variant (`matches!`) and that its message names the offending
//! key or field. The reference of every test is the valid robot `GOOD` below, changed in one
//! place.

mod common;

use kinrel::Error;
use kinrel::analysis::scenario::Target;
use kinrel::study::{Study, parse_spec};

use common::{data, example};

/// A valid robot: modified DH, a prismatic joint, limits, a tool row, a base and an analysis.
const GOOD: &str = r#"
[robot]
name = "good"
dh = "modified"
length_unit = "m"
angle_unit = "deg"
joints = [
  { kind = "revolute", alpha = 0, a = 0, d = 0, theta = 0, limits = [-90, 90] },
  { kind = "revolute", alpha = -90, a = 0, d = 0 },
  { kind = "prismatic", alpha = 0, a = 0.15, d = 0.01, limits = [0, 0.2] },
]
tool = { alpha = -90, a = 0, d = 0.10 }
base = { xyz = [0, 0, 0.5], rpy = [0, 0, 90] }

[[analysis]]
name = "somewhere"
q = [10, -20, 0.05]
"#;

/// Parses and validates a study text as if it were the file tests/data/virtual.toml.
fn study(text: &str) -> kinrel::Result<Study> {
    let path = data("virtual.toml");
    Study::from_spec(parse_spec(text, &path)?, &path)
}

/// `GOOD` with `from` replaced by `to` (which must occur).
fn good_with(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "`{from}` is not in GOOD");
    GOOD.replacen(from, to, 1)
}

fn error(text: &str) -> Error {
    match study(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

/// A parse error (TOML syntax or shape) whose message contains every one of `needles`.
fn assert_parse_error(text: &str, needles: &[&str]) {
    let e = error(text);
    assert!(matches!(e, Error::Parse { .. }), "expected a parse error, got {e:?}");
    let msg = e.to_string();
    assert!(msg.contains("virtual.toml"), "names the file: {msg}");
    for n in needles {
        assert!(msg.contains(n), "`{n}` missing from: {msg}");
    }
}

/// A validation error on `field` whose message contains every one of `needles`.
fn assert_invalid(text: &str, field: &str, needles: &[&str]) {
    let e = error(text);
    let Error::Invalid { field: f, .. } = &e else { panic!("expected an invalid-value error, got {e:?}") };
    assert_eq!(f, field, "{e}");
    let msg = e.to_string();
    assert!(msg.contains(&format!("`{field}`")), "{msg}");
    for n in needles {
        assert!(msg.contains(n), "`{n}` missing from: {msg}");
    }
}

#[test]
fn the_reference_robot_is_valid() {
    let s = study(GOOD).unwrap();
    assert_eq!(s.scenario.chain().dof(), 3);
    assert_eq!(s.analyses.len(), 1);
    assert_eq!(s.scenario.chain().joints[2].limits, Some((0.0, 0.2)));
}

// ---------------------------------------------------------------------------------------------
// Unknown keys and values

#[test]
fn unknown_key_at_top_level() {
    assert_parse_error(&format!("colour = \"red\"\n{GOOD}"), &["unknown field `colour`", "robot"]);
}

#[test]
fn unknown_key_in_robot() {
    assert_parse_error(
        &good_with("name = \"good\"", "name = \"good\"\nspeed = 3"),
        &["unknown field `speed`", "joints"],
    );
}

#[test]
fn unknown_key_in_a_joint_row() {
    let text = good_with("{ kind = \"revolute\", alpha = -90,", "{ kind = \"revolute\", beta = 1, alpha = -90,");
    assert_parse_error(&text, &["unknown field `beta`", "alpha", "line 9"]);
}

#[test]
fn unknown_key_in_tool_base_and_analysis() {
    assert_parse_error(&good_with("d = 0.10 }", "d = 0.10, phi = 1 }"), &["unknown field `phi`"]);
    assert_parse_error(
        &good_with("rpy = [0, 0, 90] }", "rpy = [0, 0, 90], quat = [1, 0, 0, 0] }"),
        &["unknown field `quat`"],
    );
    assert_parse_error(
        &good_with("name = \"somewhere\"", "name = \"somewhere\"\nposition_tol = 1"),
        &["unknown field `position_tol`"],
    );
}

#[test]
fn unknown_dh_convention() {
    assert_parse_error(
        &good_with("dh = \"modified\"", "dh = \"craig\""),
        &["unknown variant `craig`", "standard", "modified"],
    );
}

#[test]
fn unknown_joint_kind() {
    assert_parse_error(
        &good_with("kind = \"prismatic\"", "kind = \"spherical\""),
        &["unknown variant `spherical`", "revolute", "prismatic"],
    );
}

#[test]
fn unknown_units() {
    assert_parse_error(&good_with("length_unit = \"m\"", "length_unit = \"inch\""), &["unknown variant `inch`", "mm"]);
    assert_parse_error(&good_with("angle_unit = \"deg\"", "angle_unit = \"grad\""), &["unknown variant `grad`", "rad"]);
}

#[test]
fn missing_required_keys() {
    assert_invalid(&good_with("length_unit = \"m\"\n", ""), "robot.length_unit", &["\"mm\""]);
    assert_invalid(&good_with("angle_unit = \"deg\"\n", ""), "robot.angle_unit", &["\"rad\""]);
    assert_parse_error(
        &good_with("{ kind = \"revolute\", alpha = -90, a = 0, d = 0 }", "{ kind = \"revolute\", alpha = -90, a = 0 }"),
        &["missing field `d`"],
    );
    assert_invalid(&good_with("dh = \"modified\"\n", ""), "robot.dh", &["standard", "modified"]);
}

#[test]
fn values_of_the_wrong_type_or_shape() {
    assert_parse_error(
        &good_with("limits = [-90, 90]", "limits = [-90]"),
        &["limits = [-90]", "expected exactly 2 numbers, found 1"],
    );
    assert_parse_error(&good_with("a = 0.15", "a = \"0.15\""), &["a = \"0.15\"", "expected f64"]);
    assert_parse_error(&good_with("xyz = [0, 0, 0.5]", "xyz = \"up\""), &["xyz = \"up\"", "expected a sequence"]);
}

/// A fixed-size array with too many entries must be refused, not silently truncated.
#[test]
fn arrays_with_extra_entries_are_refused() {
    assert_parse_error(&good_with("limits = [-90, 90]", "limits = [-90, 0, 90]"), &["limits"]);
    assert_parse_error(&good_with("xyz = [0, 0, 0.5]", "xyz = [0, 0, 0.5, 1]"), &["xyz"]);
}

// ---------------------------------------------------------------------------------------------
// Numbers out of their domain

#[test]
fn nan_is_refused() {
    assert_invalid(
        &good_with("theta = 0, limits", "theta = nan, limits"),
        "robot.joints[0].theta",
        &["NaN is not a finite number"],
    );
    assert_invalid(&good_with("d = 0.10 }", "d = nan }"), "robot.tool.d", &["NaN"]);
    assert_invalid(&good_with("q = [10, -20, 0.05]", "q = [10, nan, 0.05]"), "analysis[0].q", &["q[2]", "finite"]);
}

#[test]
fn infinity_is_refused() {
    assert_invalid(&good_with("a = 0.15", "a = inf"), "robot.joints[2].a", &["inf is not a finite number"]);
    assert_invalid(
        &good_with("alpha = -90, a = 0, d = 0 }", "alpha = -inf, a = 0, d = 0 }"),
        "robot.joints[1].alpha",
        &["-inf"],
    );
    assert_invalid(&good_with("limits = [-90, 90]", "limits = [-inf, 90]"), "robot.joints[0].limits", &["-inf"]);
    assert_invalid(&good_with("xyz = [0, 0, 0.5]", "xyz = [0, +inf, 0.5]"), "robot.base.xyz[1]", &["inf"]);
    let text = good_with("q = [10, -20, 0.05]", "position = [0.1, inf, 0]");
    assert_invalid(&text, "analysis[0].position[1]", &["inf"]);
}

/// A non-finite base rotation should be named as `robot.base.rpy[k]`; the message numbers the
/// six values of xyz and rpy together instead (rpy[1] is reported as `robot.base[4]`).
#[test]
fn nan_in_base_rpy_names_rpy() {
    assert_invalid(&good_with("rpy = [0, 0, 90]", "rpy = [0, nan, 90]"), "robot.base.rpy[1]", &["NaN"]);
}

#[test]
fn inverted_limits_are_refused() {
    assert_invalid(
        &good_with("limits = [-90, 90]", "limits = [90, -90]"),
        "robot.joints[0].limits",
        &["lower limit 90 is above upper limit -90", "[lower, upper]"],
    );
    assert_invalid(&good_with("limits = [0, 0.2]", "limits = [0.2, 0]"), "robot.joints[2].limits", &["0.2"]);
}

#[test]
fn home_outside_limits_or_of_wrong_length_is_refused() {
    let text = good_with("base = {", "home = [95, 0, 0.1]\nbase = {");
    assert_invalid(&text, "robot.home", &["joint 1", "outside its limits"]);
    let text = good_with("base = {", "home = [0, 0]\nbase = {");
    assert_invalid(&text, "robot.home", &["expected 3 joint values, found 2"]);
}

// ---------------------------------------------------------------------------------------------
// Joints

#[test]
fn empty_joint_list_is_refused() {
    let start = GOOD.find("joints = [").unwrap();
    let end = start + GOOD[start..].find("]\ntool").unwrap() + 1;
    let text = format!("{}joints = []{}", &GOOD[..start], &GOOD[end..]);
    assert_invalid(&text, "robot.joints", &["no joints"]);
}

#[test]
fn missing_joints_are_refused() {
    let start = GOOD.find("joints = [").unwrap();
    let end = start + GOOD[start..].find("]\ntool").unwrap() + 2;
    let text = format!("{}{}", &GOOD[..start], &GOOD[end..]);
    assert!(!text.contains("joints"));
    assert_invalid(&text, "robot.joints", &["no joints", "urdf"]);
}

#[test]
fn joints_and_urdf_together_are_refused() {
    let text = good_with("name = \"good\"", "name = \"good\"\nurdf = \"tilted.urdf\"");
    assert_invalid(&text, "robot", &["joints", "urdf", "not both"]);
}

#[test]
fn dh_keys_with_urdf_and_urdf_keys_with_dh_are_refused() {
    let urdf = "[robot]\nlength_unit = \"m\"\nangle_unit = \"rad\"\nurdf = \"tilted.urdf\"\nbase_link = \"base\"\n";
    assert_invalid(&format!("{urdf}tip_link = \"tool\"\ndh = \"standard\"\n"), "robot.urdf", &["dh", "tool"]);
    // Without `tip_link`, a tree with several leaves (tool and camera) names them.
    let e = error(urdf).to_string();
    assert!(e.contains("`tip_link` is not given") && e.contains("\"camera\"") && e.contains("\"tool\""), "{e}");
    assert_invalid(
        &good_with("name = \"good\"", "name = \"good\"\nbase_link = \"base\""),
        "robot.base_link",
        &["urdf"],
    );
    // and the valid URDF robot file works
    study(&format!("{urdf}tip_link = \"tool\"\n")).unwrap();
}

#[test]
fn a_missing_urdf_file_is_refused() {
    let text = "[robot]\nlength_unit = \"m\"\nangle_unit = \"rad\"\nurdf = \"no-such.urdf\"\nbase_link = \"a\"\ntip_link = \"b\"\n";
    let e = error(text);
    assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("no-such.urdf"), "{e}");
}

#[test]
fn q_of_the_wrong_length_is_refused() {
    let chain = study(GOOD).unwrap().scenario.chain().clone();
    let e = chain.q_from_file(&[1.0, 2.0]).unwrap_err();
    assert!(matches!(e, Error::JointCount { expected: 3, found: 2 }), "{e:?}");
    assert!(e.to_string().contains("expected 3 joint values, found 2"), "{e}");
    let e = chain.q_from_file(&[1.0, 2.0, 3.0, 4.0]).unwrap_err();
    assert!(matches!(e, Error::JointCount { expected: 3, found: 4 }), "{e:?}");
    // the same in an analysis entry names the entry
    assert_invalid(
        &good_with("q = [10, -20, 0.05]", "q = [10, -20]"),
        "analysis[0].q",
        &["expected 3 joint values, found 2"],
    );
    // an analysis entry takes exactly one of position and q
    assert_invalid(
        &good_with("q = [10, -20, 0.05]", "q = [10, -20, 0.05]\nposition = [0, 0, 0]"),
        "analysis[0]",
        &["position", "q"],
    );
}

// ---------------------------------------------------------------------------------------------
// Files

#[test]
fn malformed_toml_is_refused() {
    assert_parse_error("[robot\nname = \"x\"\n", &["line 1"]);
    assert_parse_error(&good_with("joints = [", "joints = [[,"), &["line 7"]);
    assert_parse_error("robot = 3\n", &["invalid type", "robot"]);
}

#[test]
fn a_missing_file_is_refused() {
    let path = data("no-such-study.toml");
    let e = Study::load(&path).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("no-such-study.toml"), "{e}");
}

#[test]
fn a_file_without_robot_is_refused() {
    assert_invalid("", "robot", &["[robot]", "include"]);
    assert_invalid("[[analysis]]\nposition = [0, 0, 0]\n", "robot", &["[robot]"]);
}

// ---------------------------------------------------------------------------------------------
// include

/// Reference: examples/fuzzy-3r.toml loaded directly.
#[test]
fn include_of_a_robot_file_works() {
    let direct = Study::load(&example("fuzzy-3r.toml")).unwrap();
    let s = Study::load(&data("include-3r.toml")).unwrap();
    assert_eq!(s.scenario.robot(), direct.scenario.robot());
    // the study's own analyses, not those of the included file
    assert_eq!(s.analyses.len(), 1);
    assert_eq!(s.analyses[0].name, "a configuration");
    let Target::Configuration(q) = &s.analyses[0].target else { panic!("{:?}", s.analyses[0]) };
    assert!((q[2] - 30f64.to_radians()).abs() < 1e-15);
    // the same from text: the include path is relative to the including file
    let path = example("virtual.toml");
    let s = Study::from_spec(parse_spec("include = \"fuzzy-3r.toml\"\n", &path).unwrap(), &path).unwrap();
    assert_eq!(s.scenario.robot(), direct.scenario.robot());
    // a URDF robot through include: the URDF path is relative to the included file
    let s = study("include = \"../../../../examples/ur5-urdf.toml\"\n").unwrap();
    assert_eq!(s.scenario.chain().dof(), 6);
}

#[test]
fn include_of_a_missing_file_is_refused() {
    let e = Study::load(&data("include-missing.toml")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("no-such-robot.toml"), "{e}");
}

#[test]
fn include_with_robot_or_of_a_file_without_robot_is_refused() {
    assert_invalid(&format!("include = \"../../../../examples/fuzzy-3r.toml\"\n{GOOD}"), "include", &["not both"]);
    // include-missing.toml has no [robot] (only an include of its own)
    assert_invalid("include = \"include-missing.toml\"\n", "include", &["include-missing.toml", "no [robot] section"]);
    // errors inside the included file name that file
    let e = error("include = \"virtual.toml\"\n");
    assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("virtual.toml"), "{e}");
    let e = error("include = \"tilted.urdf\"\n");
    assert!(matches!(e, Error::Parse { .. }) && e.to_string().contains("tilted.urdf"), "{e}");
}

// Bad inputs that were once accepted silently: two forms in one value (the first was used), an
// empty method list, two maps of one name (their files overwrote each other).
#[test]
fn once_silent_bad_inputs_are_refused() {
    assert_parse_error(
        &format!("{GOOD}\n[joint_error]\nall = {{ normal = {{ mean = 0, std = 0.1 }}, uniform = [0, 1] }}\n"),
        &["`uniform` is a second one"],
    );
    assert_invalid(&format!("{GOOD}\n[methods]\nmethods = []\n"), "methods.methods", &["at least one method"]);
    let map = "[[map]]\nname = \"m\"\nmetrics = [\"error\"]\nplane = \"xz\"\nrange = [-0.2, 0.2]\nstep = 0.1\n";
    assert_invalid(&format!("{GOOD}\n{map}{map}"), "map[1].name", &["also the name of map[0]", "rename"]);
}

/// Reproducer of an allocation abort: `samples = 10¹⁵` was taken and tried to allocate 11.7 TB
/// when the run started. Refused while the study is read, naming the number and the limit.
#[test]
fn too_many_samples_are_refused_up_front() {
    let limit = kinrel::reliability::mcs::MAX_SAMPLES.to_string();
    assert_invalid(
        &format!("{GOOD}\n[methods]\nsamples = 1000000000000000\n"),
        "methods.samples",
        &["1000000000000000", &limit],
    );
}

/// `alpha_levels = []` was accepted silently (the fuzzy method then had no level to solve).
#[test]
fn empty_alpha_levels_are_refused() {
    assert_invalid(&format!("{GOOD}\n[methods]\nalpha_levels = []\n"), "methods.alpha_levels", &["empty"]);
}

/// A link length of 1e308 was accepted: the pose error overflowed to NaN and the results printed
/// `null` with exit code 0. Lengths past `MAX_LENGTH` (1e100) are refused at the row that has one.
#[test]
fn overflowing_link_length_is_refused() {
    assert_invalid(
        &good_with("a = 0.15, d = 0.01", "a = 1e308, d = 0.01"),
        "robot.joints[2].a",
        &["1e308", "larger than 1e100", "overflow"],
    );
    assert_invalid(&good_with("a = 0, d = 0.10", "a = 0, d = -2e100"), "robot.tool.d", &["larger than 1e100"]);
}

/// A 500-joint DH chain went through `fk` and then ran the fuzzy method for hours (2500 clearance
/// variables). Chains past `MAX_JOINTS` are refused up front, naming the count and the limit.
#[test]
fn chains_past_the_joint_limit_are_refused() {
    let row = "  { kind = \"revolute\", alpha = 0, a = 0.01, d = 0 },\n";
    let text = format!(
        "[robot]\nname = \"long\"\ndh = \"standard\"\nlength_unit = \"m\"\nangle_unit = \"deg\"\njoints = [\n{}]\n",
        row.repeat(500)
    );
    assert_invalid(&text, "robot.joints", &["500 joints", &kinrel::mechanism::chain::MAX_JOINTS.to_string()]);
    // At the limit it is a robot.
    let text = text.replace(&row.repeat(500), &row.repeat(kinrel::mechanism::chain::MAX_JOINTS));
    assert_eq!(study(&text).unwrap().scenario.chain().dof(), kinrel::mechanism::chain::MAX_JOINTS);
}
