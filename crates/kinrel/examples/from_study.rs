//! A study file read by the library: every `[[analysis]]` of the SOFM paper's arm with the
//! methods its `[methods]` names, then its `[path]` — what `kinrel run` computes, without the
//! files and figures.
//!
//! `cargo run --release -p kinrel --example from_study [STUDY]` (default
//! `examples/sofm-6dof-arbitrary.toml`)

use std::path::PathBuf;

use kinrel::analysis::reliability::{analyze, analyze_path};
use kinrel::reliability::context::RunContext;
use kinrel::study::Study;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/sofm-6dof-arbitrary.toml"),
        PathBuf::from,
    );
    let study = Study::load(&path)?;
    let methods = study.methods_or_default();
    let ctx = RunContext::new();
    for an in &study.analyses {
        let r = analyze(&study.scenario, &an.target, &methods, &study.settings, &ctx)?;
        println!("{}:", an.name);
        for m in &r.results {
            println!("  {:<5} pf = {:.4}", m.method, m.pf.or(m.alpha_f).unwrap_or(f64::NAN));
        }
    }
    if let Some(p) = &study.tool_path {
        let probabilistic: Vec<_> = methods.iter().copied().filter(|m| m.name() != "fuzzy").collect();
        let r = analyze_path(&study.scenario, p, &probabilistic, &study.settings, &ctx)?;
        println!("path `{}`: {} points", p.name, r.points.len());
        if let Some(series) = &r.series {
            println!(
                "  the whole path fails with probability {:.4} (MCS, series system)",
                series.pf.unwrap_or(f64::NAN)
            );
        }
    }
    Ok(())
}
