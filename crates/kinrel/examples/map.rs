//! A workspace map from a study: the crisp error and the dexterity of the fuzzy paper's 3R arm
//! over the xz plane (its Figs. 6 and 8), as CSV on standard output.
//!
//! `cargo run --release -p kinrel --example map > map.csv`

use std::path::Path;

use kinrel::analysis::workspace::{Grid, Metric, Plane, Shard, evaluate, metrics_at};
use kinrel::study::Study;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let study = Study::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/fuzzy-3r.toml"))?;
    let grid = Grid::new(Plane::Xz, 0.0, &[-0.27, 0.27], 0.03, false)?;
    let metrics = [Metric::Error, Metric::Dexterity];
    let nodes =
        evaluate(&grid, Shard::WHOLE, |k, p| metrics_at(&study.scenario, k, p, &metrics, &study.settings), &|_, _| {})?;
    println!("x,z,e_t,e_r,dexterity");
    for n in &nodes {
        let v: Vec<String> = n.coordinates.iter().chain(&n.values).map(f64::to_string).collect();
        println!("{}", v.join(","));
    }
    eprintln!("{} of {} nodes reachable", nodes.len(), grid.len());
    Ok(())
}
