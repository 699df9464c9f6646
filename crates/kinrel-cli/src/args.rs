//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Kinematic reliability of robotic manipulators: joint clearances, actuator errors and link
/// tolerances, propagated to the end effector.
#[derive(Debug, Parser)]
#[command(name = "kinrel", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run everything a study file asks for and write the results to a folder.
    Run(RunArgs),
    /// Forward kinematics: the end-effector pose at joint values.
    Fk(FkArgs),
    /// Inverse kinematics: joint values that reach a position (and orientation).
    Ik(IkArgs),
    /// The end-effector pose error at the nominal (modal/mean) inputs, and which inputs matter.
    Error(ErrorArgs),
}

/// The error model of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// First-order adjoint propagation (the papers' model).
    Linear,
    /// Exact perturbed forward kinematics.
    Exact,
}

impl From<ModelArg> for kinrel::propagation::ModelKind {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Linear => Self::Linear,
            ModelArg::Exact => Self::Exact,
        }
    }
}

/// Where a command evaluates: a position (solved by inverse kinematics) or joint values.
#[derive(Debug, Args)]
#[group(required = true, multiple = false)]
pub struct Where {
    /// End-effector (platform) position x,y,z in the length unit.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list)]
    pub position: Option<List>,
    /// Joint values in the file's units (serial robots).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list)]
    pub q: Option<List>,
}

/// `kinrel error`.
#[derive(Debug, Args)]
pub struct ErrorArgs {
    /// The study file.
    pub study: PathBuf,
    #[command(flatten)]
    pub at: Where,
    /// Error model (default linear).
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Same as `--model exact`.
    #[arg(long, conflicts_with = "model")]
    pub exact: bool,
    #[command(flatten)]
    pub common: Common,
}

/// Options shared by every command.
#[derive(Debug, Args)]
pub struct Common {
    /// Print one JSON document on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `kinrel run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The study file.
    pub study: PathBuf,
    /// Output folder (default: out/<study file stem>/).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Replace a folder that kinrel did not make.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub common: Common,
}

/// `kinrel fk`.
#[derive(Debug, Args)]
pub struct FkArgs {
    /// The robot or study file.
    pub robot: PathBuf,
    /// Joint values in the file's units, comma-separated (e.g. `--q -2.8,-29,-14.3`).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list)]
    pub q: List,
    #[command(flatten)]
    pub common: Common,
}

/// `kinrel ik`.
#[derive(Debug, Args)]
pub struct IkArgs {
    /// The robot or study file.
    pub robot: PathBuf,
    /// Target position x,y,z in the length unit.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list)]
    pub position: List,
    /// Target orientation as roll,pitch,yaw in the angle unit (URDF order), or as a 3×3 rotation
    /// matrix by rows (9 numbers); position-only when absent.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list)]
    pub orientation: Option<List>,
    /// Warm start: joint values in the file's units; solutions nearest to it come first.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list)]
    pub from: Option<List>,
    /// Number of starts of the multi-start search.
    #[arg(long)]
    pub starts: Option<usize>,
    /// Seed of the start points.
    #[arg(long)]
    pub seed: Option<u64>,
    #[command(flatten)]
    pub common: Common,
}

/// A comma-separated list of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct List(pub Vec<f64>);

/// Parses `1,-2.5,3e-4` into numbers; refuses empty items, words, NaN and infinities.
pub fn parse_list(s: &str) -> Result<List, String> {
    let mut out = Vec::new();
    for (i, item) in s.split(',').enumerate() {
        let t = item.trim();
        let v: f64 = t.parse().map_err(|_| {
            format!("item {} (`{t}`) is not a number; write numbers separated by commas, e.g. 0.2,0,-0.1", i + 1)
        })?;
        if !v.is_finite() {
            return Err(format!("item {} (`{t}`) is not a finite number", i + 1));
        }
        out.push(v);
    }
    Ok(List(out))
}
