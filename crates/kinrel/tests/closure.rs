//! Closed-chain mechanisms by their loop closure: the Delta (examples/delta.toml) and the
//! Stewart–Gough platform (examples/stewart.toml). Each test names its reference and tolerance.

use kinrel::analysis::reliability::{Method, analyze, model_at, resolve};
use kinrel::analysis::scenario::Target;
use kinrel::mechanism::closed::ClosedChain;
use kinrel::propagation::inputs::Inputs;
use kinrel::propagation::{ModelKind, PoseErrorModel};
use kinrel::reliability::context::RunContext;
use kinrel::se3::Twist;
use kinrel::study::Study;
use nalgebra::{DMatrix, DVector, Vector3};

fn dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn example(name: &str) -> Study {
    Study::load(&dir().join(name)).unwrap()
}

/// The Stewart platform's tilted pose of [`cases`]: roll, pitch, yaw of 4°, −3° and 6°.
const STEWART_RPY: [f64; 3] = [4.0, -3.0, 6.0];

/// The two examples with a pose away from home each: the Delta's platform position (it
/// commands translation only), the Stewart platform's position and a tilted orientation (it
/// commands the whole pose).
fn cases() -> [(Study, Target); 2] {
    [
        (example("delta.toml"), Target::Position(Vector3::new(100.0, 50.0, -900.0))),
        (
            example("stewart.toml"),
            Target::Pose { position: Vector3::new(80.0, -40.0, 760.0), rpy: STEWART_RPY.map(f64::to_radians) },
        ),
    ]
}

/// The inputs' nominal values with every magnitude scaled by `s` (directions γ kept).
fn scaled_nominal(study: &Study, s: f64) -> Vec<f64> {
    study
        .scenario
        .parameters()
        .iter()
        .map(|p| if p.name.ends_with("gamma") { p.value.nominal() } else { p.value.nominal() * s })
        .collect()
}

/// The step of a central difference: 1e-5 rad, or 1e-3 mm (the examples' length unit). The
/// closure is solved to its rounding floor (~1e-12 mm on a 1 m mechanism), so these steps keep the
/// rounding below 1e-8 relative and the truncation (h/L)² below 1e-10.
fn step(p: &kinrel::propagation::inputs::InputParameter) -> f64 {
    match p.dimension {
        kinrel::units::Dimension::Angle => 1e-5,
        kinrel::units::Dimension::Length => 1e-3,
    }
}

#[test]
fn zero_inputs_give_zero_error() {
    // Reference: the nominal mechanism itself (no crisp offsets in the examples): δX = 0, linear
    // exactly, exact to the closure's rounding floor (1e-12 mm, 1e-14 rad).
    for (study, p) in cases() {
        let sc = &study.scenario;
        let pose = resolve(sc, &p).unwrap();
        let x = vec![0.0; sc.parameters().len()];
        for kind in [ModelKind::Linear, ModelKind::Exact] {
            let m = model_at(sc, &pose, kind).unwrap();
            let e = m.pose_error(&x);
            assert!(e.fixed_rows::<3>(0).norm() < 1e-14 && e.fixed_rows::<3>(3).norm() < 1e-12, "{kind:?} {e:?}");
        }
    }
}

#[test]
fn stewart_actuator_errors_match_the_leg_jacobian() {
    // Reference: the Stewart platform's inverse Jacobian in closed form (Merlet 2006, §3.1):
    // δl_i = u_i · (δt + δr × r_i), u_i the unit leg vector, r_i = P_i − c; so δX = J⁻¹ δl with
    // J's rows [(r_i × u_i)ᵀ, u_iᵀ]. Geometry read from the limbs' frames at the IK solution.
    // Tolerance 1e-9 relative.
    let study = example("stewart.toml");
    let sc = &study.scenario;
    let mech = sc.closed_chain().unwrap();
    let pose = resolve(sc, &Target::Position(Vector3::new(80.0, -40.0, 760.0))).unwrap();
    let theta = pose.q.clone().unwrap();
    let c = mech.platform_pose(&theta).translation.vector;
    let mut j = DMatrix::zeros(6, 6);
    for (i, limb) in mech.limbs.iter().enumerate() {
        let f = limb.chain.frames(&mech.limb_q(i, &theta));
        let b = f.joints[0].translation.vector;
        let pt = f.joints[3].translation.vector; // the spherical joint's centre
        let u = (pt - b).normalize();
        let r = pt - c;
        let ru = r.cross(&u);
        for k in 0..3 {
            j[(i, k)] = ru[k];
            j[(i, 3 + k)] = u[k];
        }
    }
    let jinv = j.try_inverse().unwrap();
    let lin = model_at(sc, &pose, ModelKind::Linear).unwrap();
    let names: Vec<&str> = sc.parameters().iter().map(|p| p.name.as_str()).collect();
    for (i, &g) in mech.actuated.iter().enumerate() {
        let k = names.iter().position(|n| *n == format!("joint {} error", mech.joints[g].name)).unwrap();
        let mut x = vec![0.0; names.len()];
        x[k] = 1.0;
        let got = lin.pose_error(&x);
        let want = jinv.column(i);
        let err = (0..6).map(|r| (got[r] - want[r]).abs()).fold(0.0, f64::max);
        assert!(err < 1e-9 * want.norm(), "leg {}: {got:?} against {want:?}", i + 1);
    }
}

#[test]
fn delta_actuator_errors_translate_the_platform_as_the_closed_form_says() {
    // Reference: the Delta's Jacobian in closed form (Clavel; Tsai 1999 §4.6): the forearm keeps
    // its length, s_i · (δE_i − δP) = 0 with s_i = E_i − P_i, δE_i = (a_i × (E_i − B_i)) δθ_i,
    // δP = δt; the platform does not rotate (the translational axis arrangement). Tolerance:
    // rotation ≤ 1e-12 × the translation (rad per mm), translation 1e-9 relative.
    let study = example("delta.toml");
    let sc = &study.scenario;
    let mech = sc.closed_chain().unwrap();
    let pose = resolve(sc, &Target::Position(Vector3::new(150.0, -80.0, -950.0))).unwrap();
    let theta = pose.q.clone().unwrap();
    let mut jx = DMatrix::zeros(3, 3);
    let mut jq = DVector::zeros(3);
    for (i, limb) in mech.limbs.iter().enumerate() {
        let f = limb.chain.frames(&mech.limb_q(i, &theta));
        let b = f.joints[0].translation.vector;
        let a = f.joints[0].rotation * Vector3::z();
        let e = f.joints[1].translation.vector;
        let p = f.joints[3].translation.vector;
        let s = e - p;
        for k in 0..3 {
            jx[(i, k)] = s[k];
        }
        jq[i] = s.dot(&a.cross(&(e - b)));
    }
    let lin = model_at(sc, &pose, ModelKind::Linear).unwrap();
    let ex = model_at(sc, &pose, ModelKind::Exact).unwrap();
    let names: Vec<&str> = sc.parameters().iter().map(|p| p.name.as_str()).collect();
    let jxinv = jx.try_inverse().unwrap();
    for (i, &g) in mech.actuated.iter().enumerate() {
        let k = names.iter().position(|n| *n == format!("joint {} error", mech.joints[g].name)).unwrap();
        let mut x = vec![0.0; names.len()];
        x[k] = 1.0;
        let got = lin.pose_error(&x);
        let want = jxinv.column(i) * jq[i];
        let dt = got.fixed_rows::<3>(3).into_owned();
        assert!((dt - &want).norm() < 1e-9 * want.norm(), "limb {}: {dt:?} against {want:?}", i + 1);
        assert!(got.fixed_rows::<3>(0).norm() < 1e-12 * want.norm(), "limb {} rotates: {got:?}", i + 1);
        // The exact closure keeps the platform's orientation too, at a finite actuator error.
        x[k] = 0.01f64.to_radians();
        let e = ex.pose_error(&x);
        assert!(e.fixed_rows::<3>(0).norm() < 1e-13, "limb {} rotates the exact platform: {e:?}", i + 1);
    }
}

#[test]
fn linear_against_exact_falls_as_s_squared() {
    // Reference: the exact closure; with every input magnitude scaled by s the difference is
    // O(s²): a ratio of 50–200 per decade of s.
    for (study, p) in cases() {
        let sc = &study.scenario;
        let pose = resolve(sc, &p).unwrap();
        let lin = model_at(sc, &pose, ModelKind::Linear).unwrap();
        let ex = model_at(sc, &pose, ModelKind::Exact).unwrap();
        let diff = |s: f64| {
            let x = scaled_nominal(&study, s);
            (lin.pose_error(&x) - ex.pose_error(&x)).norm()
        };
        let (d0, d1, d2) = (diff(4.0), diff(0.4), diff(0.04));
        for (a, b) in [(d0, d1), (d1, d2)] {
            let ratio = a / b;
            assert!(
                (50.0..=200.0).contains(&ratio),
                "{}: ratio {ratio} ({d0:e}, {d1:e}, {d2:e})",
                study.path.display()
            );
        }
    }
}

#[test]
fn linear_columns_equal_central_differences_of_the_exact_closure() {
    // Reference: central differences of the exact closure solution at x = 0 (every input but the
    // directions γ, whose columns vanish there), steps of `step`; tolerance 1e-7 relative to the
    // column, plus 1e-7 of the largest column: the rounding of the closure solve over the step.
    for (study, p) in cases() {
        let sc = &study.scenario;
        let pose = resolve(sc, &p).unwrap();
        let lin = model_at(sc, &pose, ModelKind::Linear).unwrap();
        let ex = model_at(sc, &pose, ModelKind::Exact).unwrap();
        let n = sc.parameters().len();
        let x = vec![0.0; n];
        let j = lin.input_jacobian(&x, &vec![1.0; n]);
        let largest = (0..n).map(|k| j.column(k).norm()).fold(0.0, f64::max);
        for (k, param) in sc.parameters().iter().enumerate() {
            if param.name.ends_with("gamma") {
                continue;
            }
            let h = step(param);
            let mut xp = x.clone();
            xp[k] = h;
            let mut xm = x.clone();
            xm[k] = -h;
            let d: Twist = (ex.pose_error(&xp) - ex.pose_error(&xm)) / (2.0 * h);
            let err = (d - j.column(k)).norm();
            assert!(
                err <= 1e-7 * (j.column(k).norm() + largest),
                "{} {}: {d:?} against {:?}",
                study.path.display(),
                param.name,
                j.column(k).as_slice()
            );
        }
    }
}

#[test]
fn exact_jacobian_equals_central_differences() {
    // Reference: central differences of the exact closure at the nominal inputs, steps of `step`
    // (the analytic derivative is the implicit function theorem's); tolerance 1e-6 relative to
    // the column plus the largest column (the derivative moves over the step).
    for (study, p) in cases() {
        let sc = &study.scenario;
        let pose = resolve(sc, &p).unwrap();
        let ex = model_at(sc, &pose, ModelKind::Exact).unwrap();
        let x0 = scaled_nominal(&study, 1.0);
        let j = ex.input_jacobian(&x0, &vec![1.0; x0.len()]);
        let largest = (0..x0.len()).map(|k| j.column(k).norm()).fold(0.0, f64::max);
        for (k, param) in sc.parameters().iter().enumerate() {
            let h = step(param);
            let mut xp = x0.clone();
            xp[k] += h;
            let mut xm = x0.clone();
            xm[k] -= h;
            let d = (ex.pose_error(&xp) - ex.pose_error(&xm)) / (2.0 * h);
            let err = (d - j.column(k)).norm();
            assert!(err <= 1e-6 * (d.norm() + largest), "{}: {d:?} against {:?}", param.name, j.column(k).as_slice());
        }
    }
}

#[test]
fn limb_tips_at_the_ik_solution_agree_with_each_branch_read_alone() {
    // Reference: each branch read alone from the URDF as a serial chain (`chain_from_urdf`),
    // its FK at the IK joint values: every tip sits where the platform puts it (T_i = T_1 O_i) and
    // the commanded coordinates are the target, to 1e-12 of the mechanism's size.
    for (study, p) in cases() {
        let sc = &study.scenario;
        let mech = sc.closed_chain().unwrap();
        let theta = resolve(sc, &p).unwrap().q.unwrap();
        let urdf = if mech.limbs.len() == 3 { "delta.urdf" } else { "stewart.urdf" };
        let tol = 1e-12 * mech.size;
        let mut t1 = None;
        for (i, limb) in mech.limbs.iter().enumerate() {
            let alone =
                kinrel::mechanism::urdf::chain_from_urdf(&dir().join(urdf), "base", &limb.tip, mech.units).unwrap();
            let q = mech.limb_q(i, &theta);
            let t = alone.pose(&q);
            let t1 = *t1.get_or_insert(t);
            let want = t1 * mech.offsets[i];
            let d = kinrel::se3::pose_difference(&t, &want);
            assert!(d.fixed_rows::<3>(3).norm() < tol && d.fixed_rows::<3>(0).norm() < 1e-12, "limb {i}: {d:?}");
        }
        let t1 = t1.unwrap();
        let want = p.platform().unwrap();
        let at = t1.translation.vector;
        assert!((at - want.position).norm() < tol, "{at:?} against {p:?}");
        if let Some([r, pi, y]) = want.rpy {
            let d = (t1.rotation * kinrel::se3::rpy(r, pi, y).inverse()).angle();
            assert!(d < 1e-12, "platform orientation {d} rad from the target");
        }
    }
}

#[test]
fn same_seed_same_bits_whatever_the_threads() {
    // Reference: the same Monte Carlo run on one and on two threads (exact closure model).
    let study = example("delta.toml");
    let mut settings = study.settings.clone();
    settings.mcs.samples = 4000;
    let at = Target::Position(Vector3::new(100.0, 50.0, -900.0));
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| analyze(&study.scenario, &at, &[Method::Mcs], &settings, &RunContext::new()).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.results[0].pf.map(f64::to_bits), b.results[0].pf.map(f64::to_bits));
    assert!(a.results[0].pf.is_some_and(|p| p > 0.0 && p < 1.0));
}

/// The Delta study's text with `edit` applied.
fn delta_with(edit: impl Fn(String) -> String) -> kinrel::Result<Study> {
    let text = std::fs::read_to_string(dir().join("delta.toml")).unwrap();
    Study::from_toml(&edit(text), &dir().join("delta-edited.toml"))
}

#[test]
fn bad_descriptions_are_clear_errors() {
    // A tip that is not a link of the tree.
    let e = delta_with(|t| t.replace("\"limb3_tip\"]", "\"limb9_tip\"]")).unwrap_err().to_string();
    assert!(e.contains("limb9_tip") && e.contains("not a link"), "{e}");
    // An actuated joint no limb has.
    let e = delta_with(|t| t.replace("\"limb3_act\"]", "\"limb3_motor\"]")).unwrap_err().to_string();
    assert!(e.contains("limb3_motor") && e.contains("parallel.actuated"), "{e}");
    // Too few tips: the mechanism moves with its actuators locked.
    let e =
        delta_with(|t| t.replace(", \"limb3_tip\"]", "]").replace(", \"limb3_act\"]", "]")).unwrap_err().to_string();
    assert!(e.contains("under-constrained"), "{e}");
    // Too many actuators: the closure has more equations than passive joints.
    let e = delta_with(|t| t.replace("\"limb3_act\"]", "\"limb3_act\", \"limb3_elbow2\"]")).unwrap_err().to_string();
    assert!(e.contains("over-constrained") && e.contains("model = \"paper\""), "{e}");
    // Commanded coordinates not as many as actuators.
    let e = delta_with(|t| t.replace("commanded = \"translation\"", "commanded = \"pose\"")).unwrap_err().to_string();
    assert!(e.contains("parallel.commanded") && e.contains("6 commanded coordinates for 3"), "{e}");
    let e = delta_with(|t| t.replace("commanded = \"translation\"", "commanded = [\"x\", \"y\", \"w\"]"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("parallel.commanded") && e.contains("`w`"), "{e}");
    // A bad [design] section is named at load, as in a serial study (it was accepted before).
    let e = delta_with(|t| t + "[design]\ntarget_pf = 1e-3\nbounds = [1, 0.5]\n").unwrap_err().to_string();
    assert!(e.contains("design.bounds"), "{e}");
    // Two maps of one name (their files would overwrite each other).
    let e = delta_with(|t| t.replace("name = \"pf-xy\"", "name = \"error-xy\"")).unwrap_err().to_string();
    assert!(e.contains("map[1].name") && e.contains("overwrite"), "{e}");
    // The fuzzy paper's CPM in the closure model: over-constrained, pointing to the paper's model.
    let text = std::fs::read_to_string(dir().join("fuzzy-cpm.toml")).unwrap();
    let text = text.replace("[parallel]\n", "[parallel]\nmodel = \"closure\"\n");
    let e = Study::from_toml(&text, &dir().join("cpm-closure.toml")).unwrap_err().to_string();
    assert!(e.contains("over-constrained") && e.contains("model = \"paper\""), "{e}");
}

#[test]
fn unreachable_poses_name_the_limb() {
    let study = example("delta.toml");
    let e = resolve(&study.scenario, &Target::Position(Vector3::new(0.0, 0.0, -3000.0))).unwrap_err().to_string();
    assert!(e.contains("out of reach") && e.contains("limb"), "{e}");
}

#[test]
fn a_mechanism_that_cannot_assemble_is_counted_not_a_crash() {
    // Clearances of 400 mm on a 1 m mechanism: many perturbed mechanisms cannot close. Monte
    // Carlo counts them as failures and says how many.
    let study =
        delta_with(|t| t.replace("b_xy    = { uniform = [0, 0.005] }", "b_xy    = { uniform = [0, 400] }")).unwrap();
    let mut settings = study.settings.clone();
    settings.mcs.samples = 2000;
    let at = Target::Position(Vector3::new(0.0, 0.0, -900.0));
    let r = analyze(&study.scenario, &at, &[Method::Mcs], &settings, &RunContext::new()).unwrap();
    let notes = r.results[0].notes.join(" ");
    assert!(notes.contains("cannot be assembled"), "{notes}");
    assert!(r.results[0].pf.is_some_and(|p| p > 0.5), "{:?}", r.results[0].pf);
}

#[test]
fn joint_errors_on_passive_joints_are_refused() {
    let mech: &ClosedChain = &example("delta.toml").scenario.closed_chain().unwrap().clone();
    let table = mech.joint_table();
    let passive = mech.passive[0];
    let inputs = Inputs::builder(&table)
        .joint_error(passive, kinrel::uncertainty::Uncertain::normal(0.0, 1e-3).unwrap())
        .unwrap()
        .build();
    let e = kinrel::analysis::scenario::Scenario::closed(mech.clone(), inputs).unwrap_err().to_string();
    assert!(e.contains("passive"), "{e}");
}

#[test]
fn the_delta_pick_cycle_as_a_series_system() {
    // Reference: probability bounds of a series system, max_i P_i ≤ P_path ≤ min(1, Σ P_i), with
    // three standard errors of the Monte Carlo estimates; and each point's IK continued along the
    // path reaches its point (1e-12 of the size).
    let study = example("delta.toml");
    let path = study.tool_path.clone().unwrap();
    let mut settings = study.settings.clone();
    settings.mcs.samples = 20_000;
    let r = kinrel::analysis::reliability::analyze_path(
        &study.scenario,
        &path,
        &[Method::Mcs],
        &settings,
        &RunContext::new(),
    )
    .unwrap();
    let pts: Vec<f64> = r.points.iter().map(|p| p.results[0].pf.unwrap()).collect();
    let series = r.series.unwrap().pf.unwrap();
    let se = |p: f64| 3.0 * (p * (1.0 - p) / 20_000.0).sqrt();
    let max = pts.iter().copied().fold(0.0, f64::max);
    assert!(series >= max - se(max) && series <= pts.iter().sum::<f64>().min(1.0) + se(series), "{series} {pts:?}");
    let mech = study.scenario.closed_chain().unwrap();
    for (pt, want) in r.points.iter().zip(&path.points) {
        assert!((pt.pose.position - want).norm() < 1e-12 * mech.size, "{:?} against {want:?}", pt.pose.position);
    }
}

/// The Stewart study's text with `edit` applied.
fn stewart_with(edit: impl Fn(String) -> String) -> kinrel::Result<Study> {
    let text = std::fs::read_to_string(dir().join("stewart.toml")).unwrap();
    Study::from_toml(&edit(text), &dir().join("stewart-edited.toml"))
}

#[test]
fn platform_orientations_are_held_where_commanded_and_refused_elsewhere() {
    // Reference: the commanded pose itself: the platform frame at the IK solution has the target's
    // rotation R = Rz(yaw) Ry(pitch) Rx(roll) to 1e-12 rad, in an analysis, along a path and over
    // a map's nodes; a mechanism that commands no angle, and a serial robot, refuse one naming
    // the field.
    let study = example("stewart.toml");
    let mech = study.scenario.closed_chain().unwrap();
    let tilted = study.analyses.iter().find(|a| a.name == "tilted").unwrap();
    let want = kinrel::se3::rpy(4f64.to_radians(), -3f64.to_radians(), 6f64.to_radians());
    let Target::Pose { rpy, .. } = tilted.target else { panic!("{:?}", tilted.target) };
    assert_eq!(rpy, STEWART_RPY.map(f64::to_radians));
    let theta = resolve(&study.scenario, &tilted.target).unwrap().q.unwrap();
    assert!((mech.platform_pose(&theta).rotation * want.inverse()).angle() < 1e-12);
    // The report of the analysis (as `run` writes it) at that pose.
    let r =
        kinrel::analysis::output::AnalysisReport::new(&study.scenario, "tilted", &tilted.target, &[], &study.settings)
            .unwrap();
    assert!(r.error.is_some_and(|e| e.e_t > 0.0));
    // A path holding the orientation: every point's platform has it.
    let path = stewart_with(|t| {
        t + "[path]\npoints = [[0, 0, 700], [40, 0, 720], [80, -40, 760]]\norientation = { rpy = [4, -3, 6] }\n"
    })
    .unwrap();
    for q in kinrel::analysis::reliability::path_poses(&path.scenario, path.tool_path.as_ref().unwrap()).unwrap() {
        let rot = mech.platform_pose(q.q.as_ref().unwrap()).rotation;
        assert!((rot * want.inverse()).angle() < 1e-12, "{q:?}");
    }
    // A map node at the orientation.
    let node = Target::Pose { position: Vector3::new(50.0, 50.0, 700.0), rpy };
    let m = kinrel::analysis::workspace::metrics_at_target(
        &study.scenario,
        0,
        &node,
        &[kinrel::analysis::workspace::Metric::Error],
        &study.settings,
    )
    .unwrap()
    .unwrap();
    assert!(m[0] > 0.0 && m[0].is_finite());
    let map = stewart_with(|t| {
        t + "[[map]]\nname = \"m\"\nmetrics = [\"error\"]\nplane = \"xy\"\noffset = 700\nrange = [-50, 50]\nstep = 50\n\
             orientation = [0, 5, 0]\n"
    })
    .unwrap();
    assert_eq!(map.maps[0].orientation, Some([0.0, 5f64.to_radians(), 0.0]));
    // Refusals: the Delta commands translation only; a serial robot takes none.
    let e = delta_with(|t| t.replace("position = [0, 0, -900]", "position = [0, 0, -900]\norientation = [0, 0, 5]"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("analysis[0].orientation") && e.contains("commands no platform angle"), "{e}");
    let delta = example("delta.toml");
    let e = resolve(&delta.scenario, &Target::Pose { position: Vector3::new(0.0, 0.0, -800.0), rpy: [0.0; 3] })
        .unwrap_err()
        .to_string();
    assert!(e.contains("orientation") && e.contains("x, y, z only"), "{e}");
    let e = delta_with(|t| t + "[[map]]\nname = \"m\"\nmetrics = [\"error\"]\nplane = \"xy\"\noffset = -800\nrange = [-50, 50]\nstep = 50\norientation = [0, 0, 5]\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("map[2].orientation") && e.contains("commands platform angles"), "{e}");
    let ur5 = example("ur5.toml");
    let e = resolve(&ur5.scenario, &Target::Pose { position: Vector3::new(300.0, 100.0, 300.0), rpy: [0.0; 3] })
        .unwrap_err()
        .to_string();
    assert!(e.contains("orientation") && e.contains("closed-chain"), "{e}");
    let e = Study::from_toml(
        &(std::fs::read_to_string(dir().join("ur5.toml")).unwrap()
            + "[[analysis]]\nposition = [300, 100, 300]\norientation = [0, 0, 0]\n"),
        &dir().join("ur5-edited.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains(".orientation"), "{e}");
}

#[test]
fn form_is_and_subset_on_the_exact_closure() {
    // Reference: a 1e5-sample Monte Carlo of the exact closure (standard error from its count);
    // importance sampling and subset simulation lie within 3 combined standard errors of it (their
    // own from their stated 95 % intervals). FORM on the exact closure converges (the closure is
    // solved iteratively, smooth only to its residual: the search stops at that noise floor) to
    // the β of FORM on the linear closure within 1 % (the models differ at second order).
    // Reproducer: FORM on the exact closure stalled at ‖u − (α·u)α‖ ≈ 1.8e-6 against a tolerance
    // of 1e-6 and no start converged.
    let study = example("delta.toml");
    let at = Target::Position(Vector3::new(0.0, 0.0, -900.0));
    let mut s = study.settings.clone();
    s.e_max = Some(0.08);
    s.mcs.samples = 100_000;
    s.subset.samples_per_level = 2000;
    let methods = [Method::Mcs, Method::Form, Method::Is, Method::Subset];
    let r = analyze(&study.scenario, &at, &methods, &s, &RunContext::new()).unwrap();
    let by = |m: &str| r.results.iter().find(|x| x.method == m).unwrap().clone();
    let mcs = by("mcs");
    let p0 = mcs.pf.unwrap();
    let se0 = (p0 * (1.0 - p0) / 100_000.0).sqrt();
    for m in ["is", "subset"] {
        let x = by(m);
        let (pf, [a, b]) = (x.pf.unwrap(), x.pf_ci95.unwrap());
        let se = 0.5 * (b - a) / 1.96;
        assert!((pf - p0).abs() <= 3.0 * (se * se + se0 * se0).sqrt(), "{m}: {pf} [{a}, {b}] against mcs {p0} ± {se0}");
    }
    let form = by("form");
    let mut lin = s.clone();
    lin.model = Some(ModelKind::Linear);
    let rl = analyze(&study.scenario, &at, &[Method::Form], &lin, &RunContext::new()).unwrap();
    let (b_ex, b_lin) = (form.beta.unwrap(), rl.results[0].beta.unwrap());
    assert!((b_ex - b_lin).abs() <= 1e-2 * b_lin, "exact β {b_ex} against linear {b_lin}");
}

#[test]
fn the_certified_fuzzy_maximum_bounds_the_closure_error_over_the_support() {
    // Reference: the linear closure error sampled over the α = 0 cut (every input in its
    // support: magnitudes at their upper ends or uniform in them, directions γ uniform, signed
    // errors at either end or uniform; 20 000 points by a fixed LCG). The certified maximum
    // e_α0 is the linear model's supremum with a rigorous bound: no sample may exceed it (to
    // 1e-9 relative), nor may a coordinate ascent from the best sample, which comes within 2 %
    // of it.
    let text = std::fs::read_to_string(dir().join("delta.toml")).unwrap();
    let text = text
        .replace("beta_xy = { uniform = [0, 0.01] }", "beta_xy = { triangular = [0, 0.005, 0.01] }")
        .replace("gamma   = { uniform = [0, 360] }", "gamma   = { triangular = [0, 180, 360] }")
        .replace("b_xy    = { uniform = [0, 0.005] }", "b_xy    = { triangular = [0, 0.0025, 0.005] }")
        .replace("b_z     = { uniform = [0, 0.005] }", "b_z     = { triangular = [0, 0.0025, 0.005] }");
    let study = Study::from_toml(&text, &dir().join("delta-fuzzy.toml")).unwrap();
    let sc = &study.scenario;
    let at = Target::Position(Vector3::new(100.0, 50.0, -900.0));
    let r = analyze(sc, &at, &[Method::Fuzzy], &study.settings, &RunContext::new()).unwrap();
    let fz = &r.results[0];
    let e0 = fz.e_alpha0.unwrap();
    assert!(fz.optimizer.as_deref().is_some_and(|o| o.contains("certified")), "{:?}", fz.optimizer);
    let lin = model_at(sc, &resolve(sc, &at).unwrap(), ModelKind::Linear).unwrap();
    let params = sc.parameters();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let error = |x: &[f64]| lin.pose_error(x).fixed_rows::<3>(3).norm();
    let mut sampled: f64 = 0.0;
    let mut best = Vec::new();
    for k in 0..20_000 {
        let x: Vec<f64> = params
            .iter()
            .map(|p| {
                let (lo, hi) = p.value.support();
                let u = next();
                if p.name.ends_with("gamma") || k % 2 == 0 {
                    lo + (hi - lo) * u
                } else if u < 0.5 {
                    if lo < 0.0 { lo } else { hi }
                } else {
                    hi
                }
            })
            .collect();
        let e = error(&x);
        if e > sampled {
            sampled = e;
            best = x;
        }
    }
    assert!(sampled <= e0 * (1.0 + 1e-9), "a sample {sampled} above the certified maximum {e0}");
    // An independent local search from the best sample: coordinate ascent over each input's
    // ends and, for the directions, 72 angles, until no coordinate improves.
    let mut climbed = sampled;
    for _ in 0..20 {
        let before = climbed;
        for (i, p) in params.iter().enumerate() {
            let (lo, hi) = p.value.support();
            let candidates: Vec<f64> = if p.name.ends_with("gamma") {
                (0..72).map(|k| lo + (hi - lo) * f64::from(k) / 72.0).collect()
            } else {
                vec![lo, hi, 0.5 * (lo + hi)]
            };
            for c in candidates {
                let old = best[i];
                best[i] = c;
                let e = error(&best);
                if e > climbed { climbed = e } else { best[i] = old }
            }
        }
        if climbed <= before * (1.0 + 1e-12) {
            break;
        }
    }
    assert!(climbed <= e0 * (1.0 + 1e-9), "the local search's {climbed} above the certified maximum {e0}");
    assert!(climbed >= 0.98 * e0, "the local search's {climbed} far below the certified {e0} (sampled {sampled})");
}

#[test]
fn iso9283_of_a_closed_chain_from_its_exact_closure() {
    use kinrel::analysis::iso9283::{IsoOptions, PoseSet, TestCube, ToolOrientation, cube_poses, simulate};
    // Reference 1, link tolerances only (clearances and actuator errors removed): every cycle of a
    // built robot attains the same pose, so RP_l = 0 exactly, and robot 1's AP_P is the exact
    // closure's ‖δp‖ at its as-built deviations (1e-12 relative).
    let study = delta_with(|t| {
        let t = t.replace("actuator_error = { triangular = [-0.005, 0, 0.005] }\n", "");
        let start = t.find("[clearance]").unwrap();
        let end = t[start..].find("[link_error]").unwrap() + start;
        format!("{}{}", &t[..start], &t[end..])
    })
    .unwrap();
    let sc = &study.scenario;
    let opts = IsoOptions { robots: 4, cycles: 5, ..IsoOptions::default() };
    let poses = PoseSet::Targets(study.named_analyses()).resolve(sc).unwrap();
    let r = simulate(sc, &poses, &opts, &RunContext::new()).unwrap();
    for (pose, res) in poses.iter().zip(&r.poses) {
        let ex = model_at(
            sc,
            &resolve(sc, &study.analyses.iter().find(|a| a.name == pose.name).unwrap().target).unwrap(),
            ModelKind::Exact,
        )
        .unwrap();
        let mut x = vec![0.0; sc.parameters().len()];
        for &(i, v) in &r.as_built {
            x[i] = v;
        }
        let dp = ex.pose_error(&x).fixed_rows::<3>(3).norm();
        let robot1 = &res.robots[0];
        assert!(robot1.rp_l == 0.0, "{}: RP_l {}", pose.name, robot1.rp_l);
        assert!((robot1.ap_p - dp).abs() <= 1e-12 * dp, "{}: AP_P {} against ‖δp‖ {dp}", pose.name, robot1.ap_p);
    }
    // Reference 2, the test cube of a Stewart platform held at a tilted orientation: P1–P5 are
    // the cube's points at that orientation (the IK's residual bound, 1e-12 of the mechanism's
    // size in mm and 1e-12 rad, with a factor 2 for the two parts of the residual), and the clearances make every
    // pose's repeatability positive and finite.
    let study = example("stewart.toml");
    let sc = &study.scenario;
    let mech = sc.closed_chain().unwrap();
    let o = kinrel::se3::rpy(0.02, -0.03, 0.05);
    let cube = TestCube::new(Vector3::new(0.0, 0.0, 720.0), 60.0, kinrel::se3::rpy(0.0, 0.0, 0.1)).unwrap();
    let poses = cube_poses(sc, &cube, &ToolOrientation::Given(o)).unwrap();
    for (p, want) in poses.iter().zip(cube.positions()) {
        let t = mech.platform_pose(&p.q);
        let tol = 2e-12 * mech.size;
        assert!((t.translation.vector - want).norm() < tol, "{}: {:?} want {want:?}", p.name, t.translation.vector);
        assert!((t.rotation * o.inverse()).angle() < 2e-12, "{}", p.name);
    }
    let r = simulate(sc, &poses, &opts, &RunContext::new()).unwrap();
    assert!(r.poses.iter().all(|p| p.robots.iter().all(|c| c.rp_l > 0.0 && c.rp_l.is_finite())));
    // The Delta commands no angle: a command orientation is refused.
    let delta = example("delta.toml");
    let cube = TestCube::new(Vector3::new(0.0, 0.0, -900.0), 100.0, kinrel::se3::rpy(0.0, 0.0, 0.0)).unwrap();
    let e = cube_poses(&delta.scenario, &cube, &ToolOrientation::Given(o)).unwrap_err().to_string();
    assert!(e.contains("tool_orientation"), "{e}");
    assert_eq!(cube_poses(&delta.scenario, &cube, &ToolOrientation::ReachedAtP1).unwrap().len(), 5);
}
