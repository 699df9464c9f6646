//! The library face against the study parser: robots, inputs and parallel manipulators built in
//! code with the checked builders equal the ones the bundled studies describe, give the same
//! numbers bit for bit for the same seed, and whatever the parser refuses the builders refuse.
//!
//! References: the example studies (`examples/*.toml`) read by the parser, an independent path to
//! the same objects; `PartialEq` of chains, inputs and manipulators; the methods' results
//! compared with `==` (same seed, same bits).

mod common;

use kinrel::analysis::reliability::{Method, Settings, analyze};
use kinrel::analysis::scenario::{Robot, Scenario, Target};
use kinrel::mechanism::{Chain, DhBuilder, DhConvention, DhRow};
use kinrel::propagation::inputs::{Clearance, Inputs, InputsBuilder};
use kinrel::propagation::parallel::{ActuatorJacobian, Combine, Elbow, Limb, Parallel, Readings, Rotate, Sharing};
use kinrel::reliability::context::RunContext;
use kinrel::reliability::event::Limit;
use kinrel::se3::{Iso3, rpy};
use kinrel::study::{Study, parse_spec};
use kinrel::uncertainty::Uncertain;
use kinrel::units::Units;
use nalgebra::{Point3, Translation3};
use proptest::prelude::*;

use common::{load_example, proptest_config};

const THETA_A: [f64; 6] = [15.94, -87.43, -2.62, 0.0, 90.06, 61.68];

/// The SOFM paper's arm (Table 1) in code, as `examples/sofm-6dof-normal.toml` describes it.
fn sofm_chain() -> Chain {
    let mut b = DhBuilder::new(DhConvention::Standard, Units::MM_DEG).name("6-DOF arm of the SOFM paper, Table 1");
    for (a, d, alpha) in [
        (40.0, 330.0, -90.0),
        (315.0, 0.0, 0.0),
        (70.0, 0.0, -90.0),
        (0.0, 310.0, 90.0),
        (0.0, 0.0, -90.0),
        (0.0, 70.0, 0.0),
    ] {
        b = b.revolute(DhRow { a, d, alpha, theta: 0.0 });
    }
    b.build().unwrap()
}

/// Its inputs: N(0, 0.5°) on every joint value and the normal link tolerances of Table 2 (mm).
fn sofm_inputs(chain: &Chain) -> Inputs {
    let mut b = Inputs::builder(chain).joint_error_all(Uncertain::normal(0.0, 0.5f64.to_radians()).unwrap()).unwrap();
    for (name, std) in [("a1", 0.04), ("a2", 0.32), ("a3", 0.07), ("d1", 0.33), ("d4", 0.31), ("d6", 0.07)] {
        b = b.link_error(name, Uncertain::normal(0.0, std).unwrap()).unwrap();
    }
    b.build()
}

// Reference: the study parser's objects. The chain (every joint, link parameter and transform)
// and the inputs (names, values, roles, x order) must be equal, and MCS, FOSM, FORM and SOFM at
// point A must give identical results with the same settings.
#[test]
fn the_sofm_arm_in_code_equals_the_study() {
    let study = load_example("sofm-6dof-normal.toml");
    let chain = sofm_chain();
    assert_eq!(&chain, study.scenario.chain());
    let inputs = sofm_inputs(&chain);
    assert_eq!(&inputs, study.scenario.inputs());
    let q: Vec<f64> = THETA_A.iter().map(|v| v.to_radians()).collect();
    let robot = Robot::new(chain, Some(q.clone())).unwrap();
    assert_eq!(&robot, study.scenario.robot());
    let scenario = Scenario::serial(robot, inputs).unwrap().with_limit(Limit::translation(2.8).unwrap());
    let mut settings = Settings::default();
    settings.mcs.samples = 20_000;
    let methods = [Method::Mcs, Method::Fosm, Method::Form, Method::Sofm];
    let at = Target::Configuration(q);
    let ctx = RunContext::new();
    let a = analyze(&scenario, &at, &methods, &settings, &ctx).unwrap();
    let b = analyze(&study.scenario, &at, &methods, &settings, &ctx).unwrap();
    for (x, y) in a.results.iter().zip(&b.results) {
        let (mut x, mut y) = (x.clone(), y.clone());
        (x.seconds, y.seconds) = (0.0, 0.0);
        assert_eq!(x, y, "{}", x.method);
    }
    assert!(a.results[0].pf.unwrap() > 0.8, "{:?}", a.results[0].pf);
}

// Reference: the parser's CPM (`examples/fuzzy-cpm.toml`): limbs, φ_i from the reference pose,
// shared passive clearances, actuator errors; equal as values.
#[test]
fn the_cpm_in_code_equals_the_study() {
    let study = load_example("fuzzy-cpm.toml");
    let limb = DhBuilder::new(DhConvention::Modified, Units::M_DEG)
        .name("CPM limb of the fuzzy paper (actuator + Table II)")
        .prismatic(DhRow::ZERO)
        .revolute(DhRow::ZERO)
        .revolute(DhRow { a: 0.077, ..DhRow::ZERO })
        .revolute(DhRow { a: 0.077, ..DhRow::ZERO })
        .tool(DhRow { a: 0.022, ..DhRow::ZERO })
        .build()
        .unwrap();
    let reference = Point3::new(0.069, 0.089, 0.089);
    let limbs: Vec<Limb> = [[0.0f64, 0.0, 0.0], [90.0, 0.0, 0.0], [0.0, 90.0, 0.0]]
        .iter()
        .map(|r| {
            let frame = Iso3::from_parts(
                Translation3::identity(),
                rpy(r[0].to_radians(), r[1].to_radians(), r[2].to_radians()),
            );
            let local = frame.inverse_transform_point(&reference);
            Limb { frame, phi: local.y.atan2(local.x), elbow: Elbow::Positive }
        })
        .collect();
    let t = |l: f64, m: f64, r: f64| Uncertain::triangular(l, m, r).unwrap();
    let deg = 1f64.to_radians();
    let passive = Clearance {
        beta_xy: t(0.0, 0.05 * deg, 0.1 * deg),
        gamma: t(0.0, 180.0 * deg, 360.0 * deg),
        b_xy: t(0.0, 0.5e-4, 1e-4),
        b_z: t(0.0, 0.5e-4, 1e-4),
        ..Clearance::NONE
    };
    let readings = Readings {
        rotate: Rotate::After,
        combine: Combine::SignedMin,
        clearances: Sharing::Shared,
        actuator_jacobian: ActuatorJacobian::Identity,
    };
    let clearances = [None, Some(passive), Some(passive), Some(passive)];
    let par = Parallel::new(&limb, limbs, 0, readings, &clearances, Some(t(0.0, 0.5e-4, 1e-4))).unwrap();
    assert_eq!(&par, study.scenario.parallel_manipulator().unwrap());
    assert_eq!(&limb, study.scenario.chain());
}

// The checks of the library, without a file: each names the joint and the parameter.
#[test]
fn builders_refuse_bad_input_naming_it() {
    let chain = sofm_chain();
    let bad = Clearance { b_xy: Uncertain::uniform(-2e-5, -1e-5).unwrap(), ..Clearance::NONE };
    let e = Inputs::builder(&chain).clearance(1, bad).unwrap_err().to_string();
    assert!(e.contains("joint 2 b_xy") && e.contains("magnitude"), "{e}");
    let e = Inputs::builder(&chain).clearance(9, Clearance::NONE).unwrap_err().to_string();
    assert!(e.contains("joint index 9") && e.contains("6 joints"), "{e}");
    let e = Inputs::builder(&chain).clearance("elbow", Clearance::NONE).unwrap_err().to_string();
    assert!(e.contains("`elbow`"), "{e}");
    let e = Inputs::builder(&chain).link_error("a9", Uncertain::normal(0.0, 1.0).unwrap()).unwrap_err().to_string();
    assert!(e.contains("link a9") && e.contains("no DH parameter"), "{e}");
    let e = Inputs::builder(&chain).joint_error(0, Uncertain::Normal { mean: 0.0, std: -1.0 }).unwrap_err().to_string();
    assert!(e.contains("joint 1 error") && e.contains("std"), "{e}");
    assert!(Limit::translation(0.0).unwrap_err().to_string().contains("e_max"));
    assert!(Limit::rotation(f64::NAN).is_err());
    let e = DhBuilder::new(DhConvention::Standard, Units::M_RAD)
        .revolute(DhRow { a: f64::INFINITY, ..DhRow::ZERO })
        .build()
        .unwrap_err()
        .to_string();
    assert!(e.contains("joint 1 a"), "{e}");
    let e = DhBuilder::new(DhConvention::Standard, Units::M_RAD)
        .revolute(DhRow::ZERO)
        .limits(1.0, -1.0)
        .build()
        .unwrap_err()
        .to_string();
    assert!(e.contains("joint 1 limits"), "{e}");
    assert!(DhBuilder::new(DhConvention::Standard, Units::M_RAD).build().is_err());
    assert!(
        DhBuilder::new(DhConvention::Standard, Units::M_RAD).limits(0.0, 1.0).revolute(DhRow::ZERO).build().is_err()
    );
    // a model with the wrong number of joint values, or inputs of another chain, is an error
    let inputs = sofm_inputs(&chain);
    assert!(kinrel::propagation::exact::ExactModel::new(&chain, &inputs, &[0.1]).is_err());
    assert!(Robot::new(chain.clone(), Some(vec![0.0; 2])).is_err());
    let three = DhBuilder::new(DhConvention::Standard, Units::M_RAD).revolute(DhRow::ZERO).build().unwrap();
    assert!(Scenario::serial(Robot::new(three, None).unwrap(), inputs).is_err());
}

/// An uncertain value of any form with numbers in [−2, 2] (orders and signs random).
fn any_value() -> impl Strategy<Value = (String, Uncertain)> {
    let n = || -2.0f64..2.0;
    prop_oneof![
        n().prop_map(|v| (format!("{v:?}"), Uncertain::Crisp(v))),
        (n(), n(), n()).prop_map(|(a, b, c)| (
            format!("{{ triangular = [{a:?}, {b:?}, {c:?}] }}"),
            Uncertain::Triangular([a, b, c])
        )),
        (n(), n()).prop_map(|(a, b)| (format!("{{ uniform = [{a:?}, {b:?}] }}"), Uncertain::Uniform([a, b]))),
        (n(), n()).prop_map(|(a, b)| (format!("{{ interval = [{a:?}, {b:?}] }}"), Uncertain::Interval([a, b]))),
        (n(), n()).prop_map(|(m, s)| (
            format!("{{ normal = {{ mean = {m:?}, std = {s:?} }} }}"),
            Uncertain::Normal { mean: m, std: s }
        )),
        (n(), n(), n(), 0.0f64..8.0).prop_map(|(m, s, k, c)| (
            format!("{{ moments = {{ mean = {m:?}, std = {s:?}, skewness = {k:?}, kurtosis = {c:?} }} }}"),
            Uncertain::Moments { mean: m, std: s, skewness: k, kurtosis: c, family: None }
        )),
    ]
}

/// A one-joint study (m, rad) with `section` added.
fn study(section: &str) -> Result<Study, kinrel::Error> {
    let text = format!(
        "[robot]\ndh = \"standard\"\nlength_unit = \"m\"\nangle_unit = \"rad\"\n\
         joints = [{{ kind = \"revolute\", a = 0.5, d = 0, alpha = 0 }}]\n{section}"
    );
    let path = std::path::Path::new("in-memory.toml");
    Study::from_spec(parse_spec(&text, path)?, path)
}

proptest! {
    #![proptest_config(proptest_config(256))]

    // Reference: the parser. A clearance parameter or a joint error it accepts, the builder
    // accepts with equal inputs; one it refuses, the builder refuses.
    #[test]
    fn the_builder_refuses_what_the_parser_refuses(k in 0usize..5, (text, value) in any_value(), joint_error in any::<bool>()) {
        let chain = DhBuilder::new(DhConvention::Standard, Units::M_RAD).revolute(DhRow { a: 0.5, ..DhRow::ZERO }).build().unwrap();
        let (parsed, built) = if joint_error {
            (study(&format!("[joint_error]\nall = {text}\n")), Inputs::builder(&chain).joint_error(0, value).map(InputsBuilder::build))
        } else {
            let name = ["beta_z", "beta_xy", "gamma", "b_xy", "b_z"][k];
            let mut v = Clearance::NONE.values();
            v[k] = value;
            (study(&format!("[clearance]\n{name} = {text}\n")), Inputs::builder(&chain).clearance(0, Clearance::from_values(v)).map(InputsBuilder::build))
        };
        match (parsed, built) {
            (Ok(s), Ok(i)) => prop_assert_eq!(s.scenario.inputs(), &i),
            (Err(_), Err(_)) => {}
            (p, b) => prop_assert!(false, "parser {:?} but builder {:?} for {}", p.map(|_| ()), b.map(|_| ()), text),
        }
    }
}
