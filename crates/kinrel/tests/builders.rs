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
use kinrel::propagation::papers;
use kinrel::reliability::context::RunContext;
use kinrel::reliability::event::Limit;
use kinrel::study::{Study, parse_spec};
use kinrel::uncertainty::Uncertain;
use kinrel::units::Units;
use proptest::prelude::*;

use common::{load_example, proptest_config};

const THETA_A: [f64; 6] = [15.94, -87.43, -2.62, 0.0, 90.06, 61.68];

/// The SOFM paper's arm (Table 1) with its inputs, in code.
fn sofm() -> (Chain, Inputs) {
    papers::sofm_arm().unwrap()
}

// Reference: the study parser's objects. The chain (every joint, link parameter and transform)
// and the inputs (names, values, roles, x order) must be equal, and MCS, FOSM, FORM and SOFM at
// point A must give identical results with the same settings.
#[test]
fn the_sofm_arm_in_code_equals_the_study() {
    let study = load_example("sofm-6dof-normal.toml");
    let (chain, inputs) = sofm();
    assert_eq!(&chain, study.scenario.chain());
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

// Reference: the parser's CPM (`examples/fuzzy-cpm.toml`) and 3R arm (`examples/fuzzy-3r.toml`):
// limbs, φ_i from the reference pose, clearances, actuator errors; equal as values.
#[test]
fn the_fuzzy_papers_robots_in_code_equal_the_studies() {
    let study = load_example("fuzzy-cpm.toml");
    let (limb, par) = papers::cpm(papers::CPM_READINGS).unwrap();
    assert_eq!(&par, study.scenario.parallel_manipulator().unwrap());
    assert_eq!(&limb, study.scenario.chain());
    let study = load_example("fuzzy-3r.toml");
    let (chain, inputs) = papers::three_r().unwrap();
    assert_eq!((&chain, &inputs), (study.scenario.chain(), study.scenario.inputs()));
}

// The checks of the library, without a file: each names the joint and the parameter.
#[test]
fn builders_refuse_bad_input_naming_it() {
    let (chain, inputs) = sofm();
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
