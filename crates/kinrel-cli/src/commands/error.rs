//! `kinrel error`: the pose error at the nominal inputs.

use anyhow::{Context, bail};
use kinrel::analysis::output::ErrorReport;
use kinrel::analysis::pose::{ContributionBasis, PoseErrorReport, configuration_for, parallel_error, serial_error};
use kinrel::propagation::parallel::Readings;
use kinrel::propagation::{ErrorKind, ModelKind};
use kinrel::study::Study;
use kinrel::units::Units;
use nalgebra::Vector3;
use serde::Serialize;

use crate::args::ErrorArgs;
use crate::output::{fmt_list, fmt_num, print_json};

/// One input's contribution, file units.
#[derive(Debug, Serialize)]
struct ContributionOut {
    name: String,
    contribution: f64,
}

/// One uncertain input at its nominal value, file units.
#[derive(Debug, Serialize)]
struct InputOut {
    name: String,
    nominal: f64,
    scale: f64,
}

/// The JSON document of `kinrel error`.
#[derive(Debug, Serialize)]
struct ErrorOut {
    model: ModelKind,
    /// Serial: the configuration used (file units); parallel: absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    q: Option<Vec<f64>>,
    /// Parallel: each limb's configuration (file units).
    #[serde(skip_serializing_if = "Option::is_none")]
    limbs: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    readings: Option<Readings>,
    position: [f64; 3],
    /// Closed chains: the platform's roll, pitch, yaw (angle unit, URDF order).
    #[serde(skip_serializing_if = "Option::is_none")]
    orientation: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ik_residual: Option<f64>,
    dp: [f64; 6],
    e_t: f64,
    e_r: f64,
    response: ErrorKind,
    contribution_basis: ContributionBasis,
    contributions: Vec<ContributionOut>,
    inputs: Vec<InputOut>,
    length_unit: &'static str,
    angle_unit: &'static str,
}

fn finish(
    model: ModelKind,
    r: &PoseErrorReport,
    units: Units,
    params: &[kinrel::propagation::inputs::InputParameter],
    position: [f64; 3],
) -> ErrorOut {
    let resp_dim = r.response.dimension();
    let contributions = r
        .contributions
        .iter()
        .map(|c| ContributionOut { name: c.name.clone(), contribution: units.to_file(resp_dim, c.value) })
        .collect();
    let inputs = params
        .iter()
        .map(|p| InputOut {
            name: p.name.clone(),
            nominal: units.to_file(p.dimension, p.value.nominal()),
            scale: units.to_file(p.dimension, p.value.scale()),
        })
        .collect();
    let e = ErrorReport::new(r, units);
    ErrorOut {
        model,
        q: None,
        limbs: None,
        readings: None,
        position,
        orientation: None,
        ik_residual: None,
        dp: e.dp,
        e_t: e.e_t,
        e_r: e.e_r,
        response: r.response,
        contribution_basis: r.basis,
        contributions,
        inputs,
        length_unit: units.length.symbol(),
        angle_unit: units.angle.symbol(),
    }
}

/// Runs `kinrel error`.
pub fn run(a: &ErrorArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.study)?;
    let model: ModelKind = if a.exact { ModelKind::Exact } else { a.model.map_or(ModelKind::Linear, Into::into) };
    let response = study.scenario.limit().map_or(ErrorKind::Translation, |l| l.error);
    let chain = study.scenario.chain();
    let units = chain.units;
    if study.scenario.closed_chain().is_none() {
        // refuses an orientation: only a closed chain takes one
        crate::commands::analyze::platform_rpy(&study, a.platform.orientation.as_ref())?;
    }
    let out = if let Some(mech) = study.scenario.closed_chain() {
        let at = crate::commands::analyze::at_of(&study, &a.at, &a.platform)?;
        let Some(target) = at.platform() else {
            bail!("a closed-chain study is evaluated at a platform --position x,y,z, not at --q")
        };
        let theta = mech.inverse(&target, None)?;
        let inputs = study.scenario.inputs();
        let r = kinrel::analysis::pose::closed_error(mech, inputs, &theta, model, response)?;
        let pos = mech.platform_pose(&theta).translation.vector;
        let mut out = finish(model, &r, units, &inputs.parameters, [pos.x, pos.y, pos.z]);
        out.q = Some(chain.q_to_file(&theta));
        out.orientation = Some(mech.platform_rpy(&theta).map(|v| units.angle.from_rad(v)));
        out
    } else if let Some(par) = study.scenario.parallel_manipulator() {
        let Some(p) = &a.at.position else {
            bail!("a parallel study is evaluated at a platform --position x,y,z, not at --q")
        };
        if p.0.len() != 3 {
            bail!("--position takes three numbers x,y,z, found {}", p.0.len());
        }
        let p = Vector3::new(p.0[0], p.0[1], p.0[2]);
        let (r, m) = parallel_error(par, &p, model, response)?;
        let mut out = finish(model, &r, units, par.parameters(), [p.x, p.y, p.z]);
        out.limbs = Some(m.configurations.iter().map(|q| par.limb().q_to_file(q)).collect());
        out.readings = Some(par.readings());
        out
    } else {
        let (q, ik_residual) = match (&a.at.position, &a.at.q) {
            (Some(p), _) => {
                if p.0.len() != 3 {
                    bail!("--position takes three numbers x,y,z, found {}", p.0.len());
                }
                let (q, res) =
                    configuration_for(chain, &study.scenario.robot().home, &Vector3::new(p.0[0], p.0[1], p.0[2]))?;
                (q, Some(res))
            }
            (None, Some(q)) => {
                let q = chain.q_from_file(&q.0).context("--q")?;
                chain.check_limits(&q).context("--q")?;
                (q, None)
            }
            (None, None) => bail!("give --position x,y,z or --q"),
        };
        let r = serial_error(chain, study.scenario.inputs(), &q, model, response)?;
        let pos = chain.pose(&q).translation.vector;
        let mut out = finish(model, &r, units, &study.scenario.inputs().parameters, [pos.x, pos.y, pos.z]);
        out.q = Some(chain.q_to_file(&q));
        out.ik_residual = ik_residual;
        out
    };
    if a.common.json {
        return print_json(&out);
    }
    if let Some(q) = &out.q {
        crate::outln!("q        = {}", fmt_list(q));
    }
    if let Some(limbs) = &out.limbs {
        for (i, q) in limbs.iter().enumerate() {
            crate::outln!("limb {} q = {}", i + 1, fmt_list(q));
        }
    }
    crate::outln!("position = {} {}", fmt_list(&out.position), out.length_unit);
    if let Some(o) = &out.orientation {
        crate::outln!("rpy      = {} {}", fmt_list(o), out.angle_unit);
    }
    crate::outln!("model    = {:?}", out.model);
    crate::outln!("dp       = {} ([δr] {}, [δt] {})", fmt_list(&out.dp), out.angle_unit, out.length_unit);
    crate::outln!("e_t      = {} {}", fmt_num(out.e_t), out.length_unit);
    crate::outln!("e_r      = {} {}", fmt_num(out.e_r), out.angle_unit);
    if !out.contributions.is_empty() {
        crate::outln!("contributions ({:?}):", out.contribution_basis);
        for c in &out.contributions {
            crate::outln!("  {:<28} {}", c.name, fmt_num(c.contribution));
        }
    }
    Ok(())
}
