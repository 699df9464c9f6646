//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{ArgMatches, Args, FromArgMatches, Parser, Subcommand};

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
    Run(Deferred<RunArgs>),
    /// Forward kinematics: the end-effector pose at joint values.
    Fk(Deferred<FkArgs>),
    /// Inverse kinematics: joint values that reach a position (and orientation).
    Ik(Deferred<IkArgs>),
    /// The end-effector pose error at the nominal (modal/mean) inputs, and which inputs matter.
    Error(Deferred<ErrorArgs>),
    /// Reliability at one pose: probability of failure (MCS, FOSM, FORM, SOFM) or failure possibility (fuzzy).
    Analyze(Deferred<AnalyzeArgs>),
    /// Which input matters at one pose: Sobol' indices of the error, and dPf/dt per input tolerance (score function, FORM).
    Sensitivity(Deferred<SensitivityArgs>),
    /// Reliability along the study's [path]: every method at every point, and the path as a whole.
    Path(Deferred<PathArgs>),
    /// A metric over a plane or box of the workspace: CSV and/or a heatmap.
    Map(Deferred<MapArgs>),
    /// Join the CSV parts of a sharded map into the unsharded result.
    Merge(Deferred<MergeArgs>),
    /// Design questions: the largest common scale of a group of tolerances that keeps Pf ≤ P.
    Design(Deferred<DesignArgs>),
    /// ISO 9283 pose accuracy (AP) and repeatability (RP) from simulation: a robot as built and a population of built robots.
    Iso9283(Deferred<Iso9283Args>),
}

/// A subcommand's arguments, built only when that subcommand is parsed (clap's
/// `Command::defer`): the tree of every subcommand's arguments and help texts took ~0.2 ms of a
/// 1.1 ms start (a fifth of `kinrel fk`'s whole run), though one command runs. The same
/// arguments, help and errors (the tests below compare every subcommand's help and a usage error
/// with the eager tree's); reads through to the arguments (`Deref`).
#[derive(Debug, Clone)]
pub struct Deferred<T>(pub T);

impl<T> std::ops::Deref for Deferred<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

impl<T: Args> Args for Deferred<T> {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        cmd.defer(|c| keep_about(c, T::augment_args))
    }
    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        cmd.defer(|c| keep_about(c, T::augment_args_for_update))
    }
    fn group_id() -> Option<clap::Id> {
        T::group_id()
    }
}

/// `augment(cmd)` with `cmd`'s own about texts kept: an arguments struct's derive sets its doc
/// comment as the about, which the subcommand's (set after it when eager) must override.
fn keep_about(cmd: clap::Command, augment: fn(clap::Command) -> clap::Command) -> clap::Command {
    let (about, long) = (cmd.get_about().cloned(), cmd.get_long_about().cloned());
    let c = augment(cmd);
    let c = match about {
        Some(a) => c.about(a),
        None => c.about(None::<&'static str>),
    };
    match long {
        Some(l) => c.long_about(l),
        None => c.long_about(None::<&'static str>),
    }
}

impl<T: FromArgMatches> FromArgMatches for Deferred<T> {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches(m).map(Deferred)
    }
    fn from_arg_matches_mut(m: &mut ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches_mut(m).map(Deferred)
    }
    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches(m)
    }
    fn update_from_arg_matches_mut(&mut self, m: &mut ArgMatches) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches_mut(m)
    }
}

/// `kinrel design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// The study file.
    pub study: PathBuf,
    /// End-effector (platform) position x,y,z in the length unit (default: the study's [[analysis]] poses).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list, conflicts_with = "q")]
    pub position: Option<List>,
    /// Joint values in the file's units (serial robots).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list)]
    pub q: Option<List>,
    /// Every point of the study's [path] (the answer is the smallest point's).
    #[arg(long, conflicts_with_all = ["position", "q"])]
    pub path: bool,
    /// With --path: the whole path as a series system (the tool fails anywhere on it; MCS).
    #[arg(long, requires = "path")]
    pub series: bool,
    /// The region of the study's [[map]] of this name: the scale of its worst reachable node.
    #[arg(long, conflicts_with_all = ["position", "q", "path"])]
    pub map: Option<String>,
    /// The inputs scaled together: clearance, joint_error, link_error, all, or input names
    /// (`joint 2 b_xy`, or `joint 2` for all of joint 2's inputs), comma-separated. Without it:
    /// the tolerance allocation of the study's [design] section.
    #[arg(long)]
    pub scale: Option<String>,
    /// The deciding method: mcs (default), fosm, fosm-scalar, form, sofm, sofm-paper, fuzzy.
    #[arg(long)]
    pub method: Option<String>,
    /// Fuzzy method: the failure possibility to keep, α_f ≤ A.
    #[arg(long, conflicts_with = "worst_case")]
    pub target_alpha: Option<f64>,
    /// Fuzzy method: keep the certified worst case e_α0 ≤ e_max.
    #[arg(long)]
    pub worst_case: bool,
    /// Samples of the verifying Monte Carlo (default: --samples).
    #[arg(long)]
    pub verify_samples: Option<u64>,
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub common: Common,
}

/// `kinrel iso9283`.
#[derive(Debug, Args)]
pub struct Iso9283Args {
    /// The study file (its [iso9283] section, else every [[analysis]] pose with the defaults).
    pub study: PathBuf,
    /// Built robots of the population (default: [iso9283] robots, else 100).
    #[arg(long)]
    pub robots: Option<usize>,
    /// Cycles per robot, at least 2 (default: [iso9283] cycles, else 30, the standard's).
    #[arg(long)]
    pub cycles: Option<usize>,
    /// Seed of the random streams (default: [iso9283] seed, else [methods] seed, else 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Do not show a progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub common: Common,
}

/// `kinrel map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    /// The study file.
    pub study: PathBuf,
    /// Metrics, comma-separated: error (e_t, e_r), dexterity (1/κ), pf (MCS), pf_is (importance sampling: pf_is,
    /// pf_is_cov), pf_subset (subset simulation: pf_subset, pf_subset_cov), alpha_f (alpha_f, alpha_f_linear,
    /// e_alpha0), e_at_pf (with --target-pf).
    #[arg(long)]
    pub metric: String,
    /// The plane: xy, xz, yz, or xyz for a 3-D box.
    #[arg(long, default_value = "xz")]
    pub plane: String,
    /// The fixed coordinate of the plane (length unit).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub offset: f64,
    /// lo,hi for every axis, or one lo,hi pair per axis (length unit).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list)]
    pub range: List,
    /// Node spacing (length unit); nodes are lo + k·step up to and including hi.
    #[arg(long, allow_hyphen_values = true)]
    pub step: f64,
    /// Figure file (.png or .svg); with several metric columns, one file per column (FILE-<column>.ext).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// CSV file: the plane's axes, then one column per metric value; unreachable nodes are left out.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Compute only part i of N interleaved parts (e.g. 3/8); join parts with `kinrel merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Allow grids larger than the default limit.
    #[arg(long)]
    pub force: bool,
    /// Write an empty map instead of failing when no node is reachable.
    #[arg(long)]
    pub allow_empty: bool,
    /// Colour the figures of the probability columns (pf, pf_is, pf_subset) on a log10 scale
    /// (as `[[map]] log_scale` in `kinrel run`); other columns stay linear.
    #[arg(long)]
    pub log_scale: bool,
    #[command(flatten)]
    pub platform: PlatformOrientation,
    #[command(flatten)]
    pub methods: MethodArgs,
}

/// `kinrel merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The CSV parts written by `kinrel map --shard i/N --csv …`.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged CSV file.
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
}

/// Settings of the reliability methods, shared by `analyze`, `path` and `map`.
#[derive(Debug, Args, Default)]
pub struct MethodArgs {
    /// Monte Carlo samples (exactly this many unless --target-cov is given; default 100000).
    #[arg(long, allow_hyphen_values = true)]
    pub samples: Option<u64>,
    /// Stop Monte Carlo once the coefficient of variation of Pf is at most this.
    #[arg(long, allow_hyphen_values = true)]
    pub target_cov: Option<f64>,
    /// Seed of the random streams (same seed, same bits, whatever the thread count).
    #[arg(long)]
    pub seed: Option<u64>,
    /// The failure limit e_max, overriding the study's [limit] (length unit, or angle unit for a rotation limit).
    #[arg(long, allow_hyphen_values = true)]
    pub e_max: Option<f64>,
    /// Error model (default: exact for probabilistic methods, linear for fuzzy).
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// How probabilistic methods sample fuzzy inputs: triangular (their distribution) or uniform (on the α = 0 support).
    #[arg(long)]
    pub sample_fuzzy_as: Option<String>,
    /// Fuzzy optimiser: auto (certified where possible), de-paper (the paper's DE settings) or de (robust global search).
    #[arg(long)]
    pub optimizer: Option<String>,
    /// Fuzzy α levels, comma-separated in [0, 1] (default 0,0.1,…,1).
    #[arg(long, value_parser = parse_list)]
    pub alpha_levels: Option<List>,
    /// Fuzzy α-cut reading: literal (default) or null-core.
    #[arg(long)]
    pub alpha_cut: Option<String>,
    /// FORM: number of starts.
    #[arg(long)]
    pub form_starts: Option<usize>,
    /// Check every approximate method (fosm, form, sorm, sofm) by importance sampling or subset simulation on a small budget, and say whether it agrees.
    #[arg(long)]
    pub verify: bool,
    /// Subset simulation: samples per level (default 2000).
    #[arg(long)]
    pub subset_samples: Option<usize>,
    /// Subset simulation: conditional sampler, pcn (preconditioned Crank–Nicolson, default) or mma (modified Metropolis, component-wise).
    #[arg(long)]
    pub subset_sampler: Option<String>,
    /// The error each method can promise at this probability of failure: `e_at_pf` with
    /// P(ε > e_at_pf) = P (MCS, FOSM, FORM, SOFM), e.g. 1e-3.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "reliability")]
    pub target_pf: Option<f64>,
    /// The same as a reliability R = 1 − P, e.g. 0.999.
    #[arg(long, allow_hyphen_values = true)]
    pub reliability: Option<f64>,
    /// Do not show a progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `kinrel analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// The study file.
    pub study: PathBuf,
    #[command(flatten)]
    pub at: Where,
    #[command(flatten)]
    pub platform: PlatformOrientation,
    /// Methods, comma-separated: mcs, fosm, fosm-scalar, form, sofm, sofm-paper, fuzzy
    /// (default: mcs,is,fosm,form,sofm for random inputs; fuzzy,mcs for fuzzy inputs).
    #[arg(long)]
    pub method: Option<String>,
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Write the Monte Carlo responses (one per line) to this file, for histograms.
    #[arg(long)]
    pub export_samples: Option<PathBuf>,
    #[command(flatten)]
    pub common: Common,
}

/// `kinrel sensitivity`.
#[derive(Debug, Args)]
pub struct SensitivityArgs {
    /// The study file.
    pub study: PathBuf,
    #[command(flatten)]
    pub at: Where,
    #[command(flatten)]
    pub platform: PlatformOrientation,
    /// Methods, comma-separated: sobol, score, form (default: the study's [sensitivity], else all
    /// three; sobol alone without a limit).
    #[arg(long)]
    pub method: Option<String>,
    /// Sobol' base samples N (N·(2 + inputs + groups) model runs) and the score's Monte Carlo samples (default: [sensitivity] samples, else [methods] samples, else 100000).
    #[arg(long)]
    pub samples: Option<u64>,
    /// Seed of the random streams and FORM's starts (same seed, same bits, whatever the thread count).
    #[arg(long)]
    pub seed: Option<u64>,
    /// The failure limit e_max, overriding the study's [limit] (length unit, or angle unit for a rotation limit).
    #[arg(long, allow_hyphen_values = true)]
    pub e_max: Option<f64>,
    /// Bootstrap replicates of the Sobol' 95 % intervals (default 200; 0: no intervals).
    #[arg(long)]
    pub bootstrap: Option<usize>,
    /// Error model (default exact).
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// How fuzzy inputs are sampled: triangular (their distribution) or uniform (on the α = 0 support).
    #[arg(long)]
    pub sample_fuzzy_as: Option<String>,
    /// FORM: number of starts.
    #[arg(long)]
    pub form_starts: Option<usize>,
    /// Do not show a progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub common: Common,
}

/// `kinrel path`.
#[derive(Debug, Args)]
pub struct PathArgs {
    /// The study file (with a [path] section).
    pub study: PathBuf,
    /// Methods, comma-separated (default: mcs,is,fosm,form,sofm).
    #[arg(long)]
    pub method: Option<String>,
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub common: Common,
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

/// The platform orientation of a closed chain that commands platform angles.
#[derive(Debug, Args)]
pub struct PlatformOrientation {
    /// Closed chains commanding platform angles: the platform's roll,pitch,yaw in the angle unit
    /// (URDF order), held with --position (at every node of a map); home's when absent.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_list)]
    pub orientation: Option<List>,
}

/// `kinrel error`.
#[derive(Debug, Args)]
pub struct ErrorArgs {
    /// The study file.
    pub study: PathBuf,
    #[command(flatten)]
    pub at: Where,
    #[command(flatten)]
    pub platform: PlatformOrientation,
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
    /// Refuse joint values outside the joint limits (without it they are computed, with a warning).
    #[arg(long)]
    pub strict: bool,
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// An arguments struct's derive.
    type Augment = fn(clap::Command) -> clap::Command;

    // Reference: the eager tree, each subcommand's arguments built by clap's derive at once
    // with the subcommand's about texts set after them (what `Cli::parse` built before the
    // deferral). Every subcommand's `--help` and its error for an unknown option render the
    // same text through the deferred tree.
    #[test]
    fn deferred_subcommands_render_as_the_eager_tree() {
        let lazy = Cli::command();
        let eager = |name: &'static str, augment: Augment| {
            let sub = lazy.find_subcommand(name).unwrap();
            let (about, long) = (sub.get_about().cloned(), sub.get_long_about().cloned());
            let mut c = augment(clap::Command::new(name));
            c = if let Some(a) = about { c.about(a) } else { c };
            c = if let Some(l) = long { c.long_about(l) } else { c.long_about(None::<&'static str>) };
            clap::Command::new("kinrel").subcommand(c)
        };
        let pairs: [(&'static str, Augment); 11] = [
            ("run", RunArgs::augment_args),
            ("fk", FkArgs::augment_args),
            ("ik", IkArgs::augment_args),
            ("error", ErrorArgs::augment_args),
            ("analyze", AnalyzeArgs::augment_args),
            ("sensitivity", SensitivityArgs::augment_args),
            ("path", PathArgs::augment_args),
            ("map", MapArgs::augment_args),
            ("merge", MergeArgs::augment_args),
            ("design", DesignArgs::augment_args),
            ("iso9283", Iso9283Args::augment_args),
        ];
        assert_eq!(lazy.get_subcommands().count(), pairs.len());
        for (name, augment) in pairs {
            for args in [vec!["kinrel", name, "--help"], vec!["kinrel", name, "--no-such-option"]] {
                let want = eager(name, augment).try_get_matches_from(&args).unwrap_err().render().to_string();
                let got = Cli::try_parse_from(&args).unwrap_err().render().to_string();
                assert_eq!(got, want, "{args:?}");
                assert!(got.len() > 40, "{got}");
            }
        }
    }
}
