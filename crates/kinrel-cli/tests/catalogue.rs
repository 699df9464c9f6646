//! The catalogue of bad inputs: study files changed in one place and command lines a user or a
//! script can write, each run through the binary. Every case must be refused with exit code 1
//! (2 for a usage error the argument parser reports), without a panic, and with a message that
//! names the field, option or file at fault (the needles of the case).
//!
//! Reference of every study case: examples/fuzzy-3r.toml, valid as shipped, with one edit.

mod common;

use std::path::{Path, PathBuf};

use common::{example, kinrel, tmp};

/// How a case's study is made from the reference study.
enum Edit {
    /// The reference with `from` replaced by `to` (which must occur).
    Replace(&'static str, &'static str),
    /// The reference with this text in front.
    Prepend(&'static str),
    /// The reference with this text after it.
    Append(&'static str),
    /// The reference's `[robot]` and uncertain inputs (no analysis, methods or maps) and this.
    Inputs(&'static str),
    /// This text alone.
    Alone(String),
    /// No study: the command line is the case.
    None,
}

/// One bad input: a name, the study edit, the command line (`{s}` is the study), the exit code
/// and the needles of the message.
struct Case(&'static str, Edit, &'static [&'static str], i32, &'static [&'static str]);

const FK: &[&str] = &["fk", "{s}", "--q", "0,0,0"];

/// `fk` of a six-joint robot.
const FK6: &[&str] = &["fk", "{s}", "--q", "0,0,0,0,0,0"];

/// A robot from the UR5's URDF (copied next to the cases).
const UR5: &str = "[robot]\nurdf = \"ur5.urdf\"\ntip_link = \"tool0\"\n";

/// The arm with mimic joints of examples/mimic-arm.urdf (copied next to the cases): `forearm`
/// mimics `elbow`, `slide` mimics `shoulder`; three independent joints.
const MIMIC: &str = "[robot]\nurdf = \"mimic-arm.urdf\"\nbase_link = \"base\"\ntip_link = \"tool\"\n";

/// A Delta robot from its URDF tree (copied next to the cases), as a closed chain; `{P}`, `{A}`
/// and `{C}` are its platform tips, actuated joints and commanded coordinates.
const DELTA: &str = "[robot]\nurdf = \"delta.urdf\"\nlength_unit = \"mm\"\nangle_unit = \"deg\"\n[parallel]\n\
    platform = [{P}]\nactuated = [{A}]\ncommanded = {C}\n[clearance]\nb_xy = { uniform = [0, 0.005] }\n";

/// [`DELTA`] with its parts (the working ones where `None`) and `extra` after it.
fn delta(p: Option<&str>, a: Option<&str>, c: Option<&str>, extra: &str) -> String {
    DELTA
        .replace("{P}", p.unwrap_or("\"limb1_tip\", \"limb2_tip\", \"limb3_tip\""))
        .replace("{A}", a.unwrap_or("\"limb1_act\", \"limb2_act\", \"limb3_act\""))
        .replace("{C}", c.unwrap_or("\"translation\""))
        + extra
}

/// A map section, as a study writes it.
const MAP: &str = "\n[[map]]\nname = \"m\"\nmetrics = [\"error\"]\nplane = \"xz\"\nrange = [-0.2, 0.2]\nstep = 0.1\n";

fn cases() -> Vec<Case> {
    use Edit::{Alone, Append, Inputs, None, Prepend, Replace};
    let deep = format!(
        "[path]\ncurve = {{ x = \"{}t{}\", y = \"0\", z = \"0\", t = {{ from = 0, to = 1, count = 3 }} }}\n",
        "(".repeat(300),
        ")".repeat(300)
    );
    let long = format!(
        "[path]\ncurve = {{ x = \"{}\", y = \"0\", z = \"0\", t = {{ from = 0, to = 1, count = 3 }} }}\n",
        vec!["t"; 3000].join("+")
    );
    let many = format!(
        "[robot]\nname = \"long\"\ndh = \"standard\"\nlength_unit = \"m\"\nangle_unit = \"deg\"\njoints = [\n{}]\n",
        "  { kind = \"revolute\", alpha = 0, a = 0.01, d = 0 },\n".repeat(65)
    );
    let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
    vec![
        // The robot.
        Case("unknown top-level key", Prepend("bogus = 1\n"), FK, 1, &["bogus"]),
        Case("unknown robot key", Replace("dh = \"modified\"", "dh = \"modified\"\nwheels = 4"), FK, 1, &["wheels"]),
        Case("unknown DH convention", Replace("dh = \"modified\"", "dh = \"weird\""), FK, 1, &["dh", "weird"]),
        Case(
            "unknown length unit",
            Replace("length_unit = \"m\"", "length_unit = \"furlong\""),
            FK,
            1,
            &["length_unit", "furlong"],
        ),
        Case(
            "unknown angle unit",
            Replace("angle_unit = \"deg\"", "angle_unit = \"grad\""),
            FK,
            1,
            &["angle_unit", "grad"],
        ),
        Case("no length unit for DH rows", Replace("length_unit = \"m\"\n", ""), FK, 1, &["robot.length_unit"]),
        Case(
            "unknown joint kind",
            Replace("{ kind = \"revolute\", alpha = 0,   a = 0,", "{ kind = \"spherical\", alpha = 0,   a = 0,"),
            FK,
            1,
            &["kind", "spherical"],
        ),
        Case("NaN link length", Replace("a = 0.15, d = 0.01", "a = nan, d = 0.01"), FK, 1, &["robot.joints[2].a"]),
        Case(
            "link length 1e308",
            Replace("a = 0.15, d = 0.01", "a = 1e308, d = 0.01"),
            FK,
            1,
            &["robot.joints[2].a", "1e100"],
        ),
        Case(
            "inverted limits",
            Replace("limits = [-100, 90]", "limits = [90, -100]"),
            FK,
            1,
            &["robot.joints[0].limits"],
        ),
        Case("three limits", Replace("limits = [-100, 90]", "limits = [-100, 0, 90]"), FK, 1, &["limits"]),
        Case("no joints", Replace("joints = [", "joints_ = ["), FK, 1, &["joints"]),
        Case(
            "infinite tool offset",
            Replace("tool = { alpha = -90, a = 0, d = 0.10", "tool = { alpha = -90, a = 0, d = inf"),
            FK,
            1,
            &["robot.tool.d"],
        ),
        Case("65 joints", Alone(many), &["fk", "{s}", "--q", "0"], 1, &["robot.joints", "64"]),
        // Closed chains.
        Case(
            "platform tip not in the tree",
            Alone(delta(Some("\"limb1_tip\", \"limb2_tip\", \"limb9_tip\""), Option::None, Option::None, "")),
            &["fk", "{s}", "--q", "0,0,0"],
            1,
            &["limb9_tip"],
        ),
        Case(
            "actuated joint on no limb",
            Alone(delta(Option::None, Some("\"limb1_act\", \"limb2_act\", \"limb3_motor\""), Option::None, "")),
            &["fk", "{s}", "--q", "0,0,0"],
            1,
            &["parallel.actuated", "limb3_motor"],
        ),
        Case(
            "over-constrained closed chain",
            Alone(delta(
                Option::None,
                Some("\"limb1_act\", \"limb2_act\", \"limb3_act\", \"limb3_elbow2\""),
                Option::None,
                "",
            )),
            &["fk", "{s}", "--q", "0,0,0,0"],
            1,
            &["parallel", "over-constrained"],
        ),
        Case(
            "commanded coordinates not as many as actuators",
            Alone(delta(Option::None, Option::None, Some("\"pose\""), "")),
            &["fk", "{s}", "--q", "0,0,0"],
            1,
            &["parallel.commanded"],
        ),
        Case(
            "unknown parallel model",
            Alone(
                delta(Option::None, Option::None, Option::None, "")
                    .replace("[parallel]\n", "[parallel]\nmodel = \"magic\"\n"),
            ),
            &["fk", "{s}", "--q", "0,0,0"],
            1,
            &["parallel.model", "magic"],
        ),
        Case(
            "tip_link on a closed chain",
            Alone(
                delta(Option::None, Option::None, Option::None, "")
                    .replace("angle_unit = \"deg\"\n", "angle_unit = \"deg\"\ntip_link = \"limb1_tip\"\n"),
            ),
            &["fk", "{s}", "--q", "0,0,0"],
            1,
            &["robot.tip_link"],
        ),
        Case(
            "joint error on a passive joint",
            Alone(delta(
                Option::None,
                Option::None,
                Option::None,
                "[joint_error.joint]\nlimb1_elbow1 = { normal = [0, 0.01] }\n",
            )),
            &["fk", "{s}", "--q", "0,0,0"],
            1,
            &["limb1_elbow1", "passive"],
        ),
        Case(
            "closed chain fk with the wrong number of actuator values",
            Alone(delta(Option::None, Option::None, Option::None, "")),
            &["fk", "{s}", "--q", "0,0"],
            1,
            &["--q", "3 actuated"],
        ),
        Case(
            "closed chain analysed at joint values",
            Alone(delta(Option::None, Option::None, Option::None, "[limit]\ne_max = 0.1\n")),
            &["analyze", "{s}", "--q", "0,0,0"],
            1,
            &["closed-chain", "position"],
        ),
        Case("not TOML", Alone("this is [ not toml".into()), FK, 1, &["line 1"]),
        Case("include of a missing file", Alone("include = \"nowhere.toml\"\n".into()), FK, 1, &["nowhere.toml"]),
        Case("URDF file missing", Alone("[robot]\nurdf = \"none.urdf\"\n".into()), FK, 1, &["none.urdf"]),
        Case(
            "URDF tip link missing",
            Alone("[robot]\nurdf = \"ur5.urdf\"\nbase_link = \"base_link\"\ntip_link = \"hand\"\n".into()),
            FK,
            1,
            &["tip_link", "hand"],
        ),
        // The uncertain inputs and the limit.
        Case(
            "two distribution keys",
            Replace(
                "beta_xy = { triangular = [0, 0.05, 0.1] }",
                "beta_xy = { triangular = [0, 0.05, 0.1], uniform = [0, 0.1] }",
            ),
            FK,
            1,
            &["beta_xy"],
        ),
        Case(
            "triangular out of order",
            Replace("beta_xy = { triangular = [0, 0.05, 0.1] }", "beta_xy = { triangular = [0.1, 0.05, 0] }"),
            FK,
            1,
            &["beta_xy"],
        ),
        Case(
            "unknown distribution",
            Replace("beta_xy = { triangular = [0, 0.05, 0.1] }", "beta_xy = { cauchy = [0, 1] }"),
            FK,
            1,
            &["beta_xy", "cauchy"],
        ),
        Case("negative e_max", Replace("e_max = 1e-3", "e_max = -1"), FK, 1, &["e_max"]),
        Case(
            "unknown error kind",
            Replace("error = \"translation\"", "error = \"sideways\""),
            FK,
            1,
            &["error", "sideways"],
        ),
        // Inputs by joint name, and link errors by name (DH and URDF).
        Case(
            "unknown DH joint key",
            Inputs("[joint_error.joint]\n9 = 0.1\n"),
            FK,
            1,
            &["joint_error.joint.9", "1 to 3"],
        ),
        Case(
            "URDF-style link error on a DH robot",
            Inputs("[link_error]\nelbow_joint.xyz.x = 0.1\n"),
            FK,
            1,
            &["link_error.elbow_joint.xyz.x", "DH parameter"],
        ),
        Case(
            "unknown URDF joint in joint_error",
            Alone(format!("{UR5}[joint_error.joint]\nelbow = 0.1\n")),
            FK6,
            1,
            &["joint_error.joint.elbow", "elbow_joint"],
        ),
        Case(
            "unknown URDF joint in clearance",
            Alone(format!("{UR5}[clearance.joint.wrist_9_joint]\nb_xy = 0.01\n")),
            FK6,
            1,
            &["clearance.joint.wrist_9_joint", "wrist_3_joint"],
        ),
        Case(
            "URDF joint given by number and name",
            Alone(format!("{UR5}[joint_error.joint]\n3 = 0.1\nelbow_joint = 0.2\n")),
            FK6,
            1,
            &["joint_error.joint", "given twice"],
        ),
        Case(
            "joint error on a mimic joint",
            Alone(format!("{MIMIC}[joint_error.joint]\nforearm = 0.1\n")),
            FK,
            1,
            &["joint_error.joint.forearm", "mimics joint `elbow`", "give the error on `elbow`"],
        ),
        Case(
            "every joint's value on a robot with mimic joints",
            Alone(MIMIC.to_owned()),
            &["fk", "{s}", "--q", "0,0,0,0,0"],
            1,
            &["--q", "one per independent joint", "\"forearm\", \"slide\"] mimic others"],
        ),
        Case(
            "unknown URDF origin joint",
            Alone(format!("{UR5}[link_error]\nelbow.xyz.x = 0.1\n")),
            FK6,
            1,
            &["link_error.elbow.xyz.x", "shoulder_pan_joint"],
        ),
        Case(
            "unknown URDF origin coordinate",
            Alone(format!("{UR5}[link_error]\nelbow_joint.xyz.w = 0.1\n")),
            FK6,
            1,
            &["link_error.elbow_joint.xyz.w", "rpy.roll"],
        ),
        Case(
            "bad URDF origin tolerance",
            Alone(format!("{UR5}[link_error]\nelbow_joint.rpy.roll = {{ normal = {{ mean = 0, sigma = 1 }} }}\n")),
            FK6,
            1,
            &["link_error.elbow_joint.rpy.roll", "sigma"],
        ),
        Case(
            "empty URDF origin table",
            Alone(format!("{UR5}[link_error.elbow_joint]\n")),
            FK6,
            1,
            &["link_error.elbow_joint", "empty"],
        ),
        // [methods].
        Case(
            "10^15 samples",
            Replace("samples = 150000", "samples = 1000000000000000"),
            FK,
            1,
            &["methods.samples", "100000000000"],
        ),
        Case("fractional samples", Replace("samples = 150000", "samples = 1.5"), FK, 1, &["samples"]),
        Case(
            "empty alpha levels",
            Replace("seed = 1", "seed = 1\nalpha_levels = []"),
            FK,
            1,
            &["methods.alpha_levels"],
        ),
        Case(
            "alpha level 2",
            Replace("seed = 1", "seed = 1\nalpha_levels = [0, 2]"),
            FK,
            1,
            &["methods.alpha_levels[1]"],
        ),
        Case("empty methods", Replace("methods = [\"fuzzy\", \"mcs\"]", "methods = []"), FK, 1, &["methods.methods"]),
        Case(
            "unknown method",
            Replace("methods = [\"fuzzy\", \"mcs\"]", "methods = [\"fuzzy\", \"bogus\"]"),
            FK,
            1,
            &["methods.methods", "bogus"],
        ),
        Case(
            "unknown optimizer",
            Replace("seed = 1", "seed = 1\noptimizer = \"bogus\""),
            FK,
            1,
            &["methods.optimizer"],
        ),
        Case(
            "unknown alpha cut",
            Replace("seed = 1", "seed = 1\nalpha_cut = \"bogus\""),
            FK,
            1,
            &["methods.alpha_cut"],
        ),
        Case(
            "unknown fuzzy sampling",
            Replace("seed = 1", "seed = 1\nsample_fuzzy_as = \"gaussian\""),
            FK,
            1,
            &["sample_fuzzy_as"],
        ),
        Case("negative seed", Replace("seed = 1", "seed = -1"), FK, 1, &["seed"]),
        Case("unknown model", Replace("model = \"linear\"", "model = \"quadratic\""), FK, 1, &["model", "quadratic"]),
        // [[map]] and [[analysis]].
        Case("two maps of one name", Append(leak(format!("{MAP}{MAP}"))), FK, 1, &["map", "`m`"]),
        Case("unknown map plane", Append(leak(MAP.replace("\"xz\"", "\"qq\""))), FK, 1, &["plane", "qq"]),
        Case("map step 0", Append(leak(MAP.replace("step = 0.1", "step = 0"))), FK, 1, &["step"]),
        Case("map range of one number", Append(leak(MAP.replace("[-0.2, 0.2]", "[1]"))), FK, 1, &["range"]),
        Case(
            "unknown map metric",
            Append(leak(MAP.replace("[\"error\"]", "[\"colour\"]"))),
            FK,
            1,
            &["metrics", "colour"],
        ),
        Case(
            "map beyond the reach",
            Append(leak(MAP.replace("plane = \"xz\"", "plane = \"xz\"\noffset = 5"))),
            &["run", "{s}", "-o", "{d}/out"],
            1,
            &["[[map]] `m`", "misses the workspace"],
        ),
        Case(
            "NaN analysis position",
            Replace("position = [0.2, 0, 0]", "position = [nan, 0, 0]"),
            FK,
            1,
            &["analysis[0].position[0]"],
        ),
        Case(
            "position and q",
            Replace("position = [0.2, 0, 0]", "position = [0.2, 0, 0]\nq = [0, 0, 0]"),
            FK,
            1,
            &["analysis[0]"],
        ),
        Case("analysis q of 2 values", Replace("position = [0.2, 0, 0]", "q = [0, 0]"), FK, 1, &["analysis[0]"]),
        // [path].
        Case(
            "unknown function in a curve",
            Inputs("[path]\ncurve = { x = \"sinus(t)\", y = \"0\", z = \"0\", t = { from = 0, to = 1, count = 3 } }\n"),
            FK,
            1,
            &["path.curve.x", "sinus"],
        ),
        Case("curve nested 300 deep", Inputs(leak(deep)), FK, 1, &["path.curve.x", "256 levels"]),
        Case("curve of 3000 terms", Inputs(leak(long)), FK, 1, &["path.curve.x", "4096"]),
        Case("no path points", Inputs("[path]\npoints = []\n"), FK, 1, &["path.points"]),
        Case(
            "curve count 0",
            Inputs("[path]\ncurve = { x = \"t\", y = \"0\", z = \"0\", t = { from = 0, to = 1, count = 0 } }\n"),
            FK,
            1,
            &["path.curve.t.count"],
        ),
        Case(
            "curve step 0",
            Inputs("[path]\ncurve = { x = \"t\", y = \"0\", z = \"0\", t = { from = 0, to = 1, step = 0 } }\n"),
            FK,
            1,
            &["path.curve.t.step"],
        ),
        Case(
            "curve not finite",
            Inputs("[path]\ncurve = { x = \"1/t\", y = \"0\", z = \"0\", t = { from = 0, to = 1, count = 3 } }\n"),
            FK,
            1,
            &["path.curve", "t = 0"],
        ),
        // Command lines (usage errors: exit code 2).
        Case("no command", None, &[], 2, &["Usage"]),
        Case("unknown command", None, &["frobnicate"], 2, &["frobnicate"]),
        Case("fk without --q", None, &["fk", "{g}"], 2, &["--q"]),
        Case("empty list item", None, &["fk", "{g}", "--q", "1,,2"], 2, &["--q", "item 2"]),
        Case("NaN in a list", None, &["fk", "{g}", "--q", "1,nan,2"], 2, &["--q", "finite"]),
        Case(
            "negative --samples",
            None,
            &["analyze", "{g}", "--q", "0,0,0", "--samples", "-5"],
            2,
            &["--samples", "-5"],
        ),
        Case("--samples 1e15", None, &["analyze", "{g}", "--q", "0,0,0", "--samples", "1e15"], 2, &["--samples"]),
        Case("unknown option", None, &["fk", "{g}", "--q", "0,0,0", "--bogus"], 2, &["--bogus"]),
        Case(
            "unknown --model",
            None,
            &["analyze", "{g}", "--q", "0,0,0", "--model", "weird"],
            2,
            &["--model", "weird"],
        ),
        // Command lines refused by the commands (exit code 1).
        Case("two joint values for three", None, &["fk", "{g}", "--q", "0,0"], 1, &["--q", "3 joint values"]),
        Case(
            "10^15 samples on the command line",
            None,
            &["analyze", "{g}", "--q", "0,0,0", "--samples", "1000000000000000"],
            1,
            &["samples", "100000000000"],
        ),
        Case(
            "a billion IK starts",
            None,
            &["ik", "{g}", "--position", "0.2,0,0", "--starts", "1000000000"],
            1,
            &["starts", "100000"],
        ),
        Case("zero IK starts", None, &["ik", "{g}", "--position", "0.2,0,0", "--starts", "0"], 1, &["--starts"]),
        Case("IK position of two numbers", None, &["ik", "{g}", "--position", "0.2,0"], 1, &["--position", "3"]),
        Case("unknown --method", None, &["analyze", "{g}", "--q", "0,0,0", "--method", "bogus"], 1, &["bogus"]),
        Case(
            "negative --e-max",
            None,
            &["analyze", "{g}", "--q", "0,0,0", "--method", "fuzzy", "--e-max", "-1"],
            1,
            &["e_max"],
        ),
        Case(
            "--target-cov 0",
            None,
            &["analyze", "{g}", "--q", "0,0,0", "--method", "mcs", "--target-cov", "0"],
            1,
            &["target_cov"],
        ),
        Case(
            "--alpha-levels 2",
            None,
            &["analyze", "{g}", "--q", "0,0,0", "--method", "fuzzy", "--alpha-levels", "2"],
            1,
            &["alpha"],
        ),
        Case(
            "unknown --sample-fuzzy-as",
            None,
            &["analyze", "{g}", "--q", "0,0,0", "--sample-fuzzy-as", "gaussian"],
            1,
            &["sample", "gaussian"],
        ),
        Case(
            "--form-starts 0",
            None,
            &[
                "analyze",
                "{g}",
                "--q",
                "10,10,10",
                "--method",
                "form",
                "--form-starts",
                "0",
                "--sample-fuzzy-as",
                "uniform",
            ],
            1,
            &["starts"],
        ),
        Case(
            "map --step 0",
            None,
            &[
                "map",
                "{g}",
                "--metric",
                "error",
                "--plane",
                "xz",
                "--range",
                "-0.2,0.2",
                "--step",
                "0",
                "--csv",
                "{d}/m.csv",
            ],
            1,
            &["step"],
        ),
        Case(
            "map --shard 0/3",
            None,
            &[
                "map",
                "{g}",
                "--metric",
                "error",
                "--plane",
                "xz",
                "--range",
                "-0.2,0.2",
                "--step",
                "0.1",
                "--shard",
                "0/3",
                "--csv",
                "{d}/m.csv",
            ],
            1,
            &["shard", "0/3"],
        ),
        Case(
            "map -o of a JPEG",
            None,
            &[
                "map",
                "{g}",
                "--metric",
                "error",
                "--plane",
                "xz",
                "--range",
                "-0.2,0.2",
                "--step",
                "0.1",
                "-o",
                "{d}/m.jpg",
            ],
            1,
            &["-o", "m.jpg"],
        ),
        Case(
            "unknown --plane",
            None,
            &[
                "map",
                "{g}",
                "--metric",
                "error",
                "--plane",
                "qq",
                "--range",
                "-0.2,0.2",
                "--step",
                "0.1",
                "--csv",
                "{d}/m.csv",
            ],
            1,
            &["plane", "qq"],
        ),
        Case(
            "unknown --metric",
            None,
            &[
                "map",
                "{g}",
                "--metric",
                "colour",
                "--plane",
                "xz",
                "--range",
                "-0.2,0.2",
                "--step",
                "0.1",
                "--csv",
                "{d}/m.csv",
            ],
            1,
            &["colour"],
        ),
        Case(
            "--range of one number",
            None,
            &[
                "map",
                "{g}",
                "--metric",
                "error",
                "--plane",
                "xz",
                "--range",
                "1",
                "--step",
                "0.1",
                "--csv",
                "{d}/m.csv",
            ],
            1,
            &["range"],
        ),
        Case(
            "map of 2.9e11 nodes with --force",
            None,
            &[
                "map",
                "{g}",
                "--metric",
                "error",
                "--plane",
                "xz",
                "--range",
                "-0.27,0.27",
                "--step",
                "1e-6",
                "--force",
                "--csv",
                "{d}/m.csv",
            ],
            1,
            &["step", "--shard"],
        ),
        Case(
            "map without an output",
            None,
            &["map", "{g}", "--metric", "error", "--plane", "xz", "--range", "-0.2,0.2", "--step", "0.1"],
            1,
            &["-o", "--csv"],
        ),
        Case("merge of a missing part", None, &["merge", "{d}/nope.csv", "-o", "{d}/x.csv"], 1, &["nope.csv"]),
        Case("missing study", None, &["fk", "{d}/nope.toml", "--q", "0"], 1, &["nope.toml"]),
        Case("path without [path]", None, &["path", "{g}"], 1, &["path"]),
    ]
}

/// The reference study's `[robot]` and inputs (through `[limit]`), without what follows.
fn robot_and_inputs(base: &str) -> &str {
    &base[..base.find("[methods]").unwrap()]
}

fn study_text(base: &str, edit: &Edit) -> Option<String> {
    Some(match edit {
        Edit::Replace(from, to) => {
            assert!(base.contains(from), "`{from}` is not in the reference study");
            base.replacen(from, to, 1)
        }
        Edit::Prepend(t) => format!("{t}{base}"),
        Edit::Append(t) => format!("{base}{t}"),
        Edit::Inputs(t) => format!("{}\n{t}", robot_and_inputs(base)),
        Edit::Alone(t) => t.clone(),
        Edit::None => return None,
    })
}

fn fill(arg: &str, study: Option<&Path>, good: &Path, dir: &Path) -> String {
    let s = study.map_or_else(String::new, |p| p.display().to_string());
    arg.replace("{s}", &s).replace("{g}", &good.display().to_string()).replace("{d}", &dir.display().to_string())
}

#[test]
fn every_bad_input_is_refused_naming_its_field() {
    let base = std::fs::read_to_string(example("fuzzy-3r.toml")).unwrap();
    let dir = tmp("catalogue");
    let good = dir.join("good.toml");
    std::fs::write(&good, &base).unwrap();
    std::fs::copy(example("ur5.urdf"), dir.join("ur5.urdf")).unwrap();
    std::fs::copy(example("delta.urdf"), dir.join("delta.urdf")).unwrap();
    std::fs::copy(example("mimic-arm.urdf"), dir.join("mimic-arm.urdf")).unwrap();
    let all = cases();
    assert!(all.len() >= 60, "the catalogue has {} cases", all.len());
    let mut failures = Vec::new();
    for (i, Case(name, edit, args, code, needles)) in all.iter().enumerate() {
        let study: Option<PathBuf> = study_text(&base, edit).map(|t| {
            let p = dir.join(format!("case{i}.toml"));
            std::fs::write(&p, t).unwrap();
            p
        });
        let argv: Vec<String> = args.iter().map(|a| fill(a, study.as_deref(), &good, &dir)).collect();
        let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
        let out = kinrel(&argv);
        let err = String::from_utf8_lossy(&out.stderr);
        let missing: Vec<&&str> = needles.iter().filter(|n| !err.contains(**n)).collect();
        if out.status.code() != Some(*code) || !missing.is_empty() || err.contains("panicked") {
            failures
                .push(format!("{name}: exit {:?} (expected {code}), missing {missing:?} in: {err}", out.status.code()));
        }
    }
    assert!(failures.is_empty(), "{} of {} cases:\n{}", failures.len(), all.len(), failures.join("\n"));
    std::fs::remove_dir_all(&dir).ok();
}
