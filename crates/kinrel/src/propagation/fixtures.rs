//! The papers' serial robots built in code, for the unit tests of this and the higher layers
//! (the integration tests load the same robots from `examples/`; `tests/builders.rs` checks that
//! both give equal chains and inputs).

use super::inputs::{Clearance, Inputs};
use crate::mechanism::{Chain, DhBuilder, DhConvention, DhRow};
use crate::uncertainty::Uncertain;
use crate::units::Units;

/// The fuzzy paper's 3R arm (Table I, modified DH, m and degrees) with its triangular clearances
/// on every joint (§4), as `examples/fuzzy-3r.toml`.
pub(crate) fn three_r() -> (Chain, Inputs) {
    let chain = DhBuilder::new(DhConvention::Modified, Units::M_DEG)
        .name("3R arm of the fuzzy paper, Table I")
        .revolute(DhRow::ZERO)
        .limits(-100.0, 90.0)
        .revolute(DhRow { alpha: -90.0, ..DhRow::ZERO })
        .limits(-90.0, 45.0)
        .revolute(DhRow { a: 0.15, d: 0.01, ..DhRow::ZERO })
        .limits(-90.0, 90.0)
        .tool(DhRow { alpha: -90.0, d: 0.10, ..DhRow::ZERO })
        .build()
        .unwrap();
    let t = |l: f64, m: f64, r: f64| Uncertain::triangular(l, m, r).unwrap();
    let deg = 1f64.to_radians();
    let clearance = Clearance {
        beta_xy: t(0.0, 0.05 * deg, 0.1 * deg),
        beta_z: t(0.0, 0.025 * deg, 0.05 * deg),
        gamma: t(0.0, 180.0 * deg, 360.0 * deg),
        b_xy: t(0.0, 0.5e-4, 1e-4),
        b_z: t(0.0, 0.5e-4, 1e-4),
    };
    let inputs = Inputs::builder(&chain).clearance_all(clearance).unwrap().build();
    (chain, inputs)
}

/// The SOFM paper's 6-DOF arm (Table 1, standard DH, mm and degrees) with its normal link
/// tolerances (Table 2) and joint errors N(0, 0.5°), as `examples/sofm-6dof-normal.toml`.
pub(crate) fn sofm_arm() -> (Chain, Inputs) {
    let mut b = DhBuilder::new(DhConvention::Standard, Units::MM_DEG);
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
    let chain = b.build().unwrap();
    let mut inputs =
        Inputs::builder(&chain).joint_error_all(Uncertain::normal(0.0, 0.5f64.to_radians()).unwrap()).unwrap();
    for (name, std) in [("a1", 0.04), ("a2", 0.32), ("a3", 0.07), ("d1", 0.33), ("d4", 0.31), ("d6", 0.07)] {
        inputs = inputs.link_error(name, Uncertain::normal(0.0, std).unwrap()).unwrap();
    }
    (chain.clone(), inputs.build())
}
