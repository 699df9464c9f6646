//! Workspace grids: planes (xy, xz, yz at an offset) or 3-D boxes of end-effector positions,
//! split into interleaved shards for runs on several machines, evaluated in parallel.
//!
//! Grid nodes along an axis are `lo + k·h`, k = 0, 1, …, up to and including `hi` (within
//! 1e-9·h). Node `k` of the whole grid is `(i_0, i_1[, i_2])` with the first axis varying fastest;
//! shard `i/N` takes the nodes with `k mod N = i − 1`, so shards are interleaved and balanced.
//! Results carry `k`, so merging shards and sorting by `k` gives exactly the unsharded result.

use nalgebra::Vector3;

use super::reliability::{Method, Settings, analyze_pose, model_at, resolve};
use super::scenario::{Scenario, Target};
use crate::error::{Error, Result, invalid};
use crate::par::prelude::*;
use crate::reliability::context::RunContext;

/// The largest grid evaluated without `force`.
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// The most nodes one evaluation holds (a node's result takes about 100 bytes, so this is about
/// 2 GB), even with `force`: a larger grid is computed in shards.
pub const MAX_EVALUATED_NODES: usize = 20_000_000;

/// A plane of the base frame, or the whole 3-D box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Plane {
    /// The xy plane at z = offset.
    Xy,
    /// The xz plane at y = offset.
    Xz,
    /// The yz plane at x = offset.
    Yz,
    /// A 3-D box (no offset).
    Xyz,
}

impl Plane {
    /// The coordinate indices (0 = x, 1 = y, 2 = z) the grid spans.
    pub fn axes(self) -> &'static [usize] {
        match self {
            Self::Xy => &[0, 1],
            Self::Xz => &[0, 2],
            Self::Yz => &[1, 2],
            Self::Xyz => &[0, 1, 2],
        }
    }

    /// The axis names, e.g. `["x", "z"]`.
    pub fn axis_names(self) -> Vec<&'static str> {
        self.axes().iter().map(|&a| ["x", "y", "z"][a]).collect()
    }

    /// The coordinate the offset sets (none for a box).
    pub fn normal(self) -> Option<usize> {
        match self {
            Self::Xy => Some(2),
            Self::Xz => Some(1),
            Self::Yz => Some(0),
            Self::Xyz => None,
        }
    }
}

impl std::str::FromStr for Plane {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "xy" => Ok(Self::Xy),
            "xz" => Ok(Self::Xz),
            "yz" => Ok(Self::Yz),
            "xyz" => Ok(Self::Xyz),
            _ => Err(invalid("plane", format!("unknown plane `{s}`: use xy, xz, yz or xyz (a 3-D box)"))),
        }
    }
}

/// A validated grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The plane.
    pub plane: Plane,
    /// The fixed coordinate of a plane.
    pub offset: f64,
    /// The nodes of each spanned axis.
    pub nodes: Vec<Vec<f64>>,
}

fn axis_nodes(lo: f64, hi: f64, h: f64, field: &str) -> Result<Vec<f64>> {
    if !(lo.is_finite() && hi.is_finite()) || lo > hi {
        return Err(invalid(field, format!("range [{lo}, {hi}] must be finite with lo ≤ hi")));
    }
    let n = ((hi - lo) / h + 1e-9).floor();
    if n > MAX_GRID_POINTS as f64 {
        return Err(invalid(field, format!("range [{lo}, {hi}] with step {h} has more than {MAX_GRID_POINTS} nodes")));
    }
    // Rounded to a few digits below the step, so that nodes print as written (0.03, not
    // 0.030000000000000002) and every shard computes the same positions.
    let digits = ((-h.log10()).ceil().max(0.0) as usize + 6).min(17);
    Ok((0..=n as usize).map(|k| round_to(lo + k as f64 * h, digits)).collect())
}

fn round_to(v: f64, digits: usize) -> f64 {
    format!("{v:.digits$}").parse().unwrap_or(v)
}

impl Grid {
    /// A grid on `plane` at `offset`; `range` is `[lo, hi]` (every axis) or one pair per axis;
    /// `step` is the node spacing (> 0); grids over [`MAX_GRID_POINTS`] need `force`.
    pub fn new(plane: Plane, offset: f64, range: &[f64], step: f64, force: bool) -> Result<Self> {
        if !(step > 0.0 && step.is_finite()) {
            return Err(invalid("step", format!("step {step} must be a positive number in the length unit")));
        }
        if !offset.is_finite() {
            return Err(invalid("offset", "the offset must be a finite number"));
        }
        let dims = plane.axes().len();
        let pairs: Vec<(f64, f64)> = match range.len() {
            2 => vec![(range[0], range[1]); dims],
            n if n == 2 * dims => range.chunks(2).map(|c| (c[0], c[1])).collect(),
            n => {
                return Err(invalid(
                    "range",
                    format!("{n} numbers given: write lo,hi (every axis) or one lo,hi pair per axis ({dims} axes)"),
                ));
            }
        };
        let names = plane.axis_names();
        let nodes = pairs
            .iter()
            .zip(&names)
            .map(|(&(lo, hi), name)| axis_nodes(lo, hi, step, &format!("range ({name})")))
            .collect::<Result<Vec<_>>>()?;
        let grid = Self { plane, offset, nodes };
        if grid.len() > MAX_GRID_POINTS && !force {
            return Err(invalid(
                "step",
                format!(
                    "the grid has {} points (more than {MAX_GRID_POINTS}): use a larger step, a smaller range, \
                     --shard, or --force",
                    grid.len()
                ),
            ));
        }
        Ok(grid)
    }

    /// Number of nodes (saturating at `usize::MAX`).
    pub fn len(&self) -> usize {
        self.nodes.iter().map(Vec::len).fold(1, usize::saturating_mul)
    }

    /// Whether the grid has no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The distance from `point` to the nearest point of the grid's rectangle (box).
    pub fn distance_to(&self, point: &Vector3<f64>) -> f64 {
        let mut d2 = 0.0;
        if let Some(n) = self.plane.normal() {
            d2 += (point[n] - self.offset).powi(2);
        }
        for (&a, axis) in self.plane.axes().iter().zip(&self.nodes) {
            let (lo, hi) = (axis.first().copied().unwrap_or(0.0), axis.last().copied().unwrap_or(0.0));
            d2 += (point[a] - point[a].clamp(lo, hi)).powi(2);
        }
        d2.sqrt()
    }

    /// For a serial `chain`: `Some((distance, reach))` when the whole grid lies farther from the
    /// base than the chain's reach bound ([`crate::mechanism::Chain::reach`]), so that no node can be reachable;
    /// the check costs nothing, so a map that misses the workspace is refused before any work.
    pub fn misses_reach(&self, chain: &crate::mechanism::Chain) -> Option<(f64, f64)> {
        let d = self.distance_to(&chain.base.translation.vector);
        let r = chain.reach();
        (d > r * (1.0 + 1e-9)).then_some((d, r))
    }

    /// The grid coordinates of node `k` (one per spanned axis).
    pub fn coordinates(&self, k: usize) -> Vec<f64> {
        let mut rest = k;
        self.nodes
            .iter()
            .map(|axis| {
                let i = rest % axis.len();
                rest /= axis.len();
                axis[i]
            })
            .collect()
    }

    /// The position of node `k`.
    pub fn position(&self, k: usize) -> Vector3<f64> {
        let mut p = Vector3::zeros();
        if let Some(n) = self.plane.normal() {
            p[n] = self.offset;
        }
        for (&a, c) in self.plane.axes().iter().zip(self.coordinates(k)) {
            p[a] = c;
        }
        p
    }
}

/// A named map to compute: a grid, its metrics and their settings (one `[[map]]` of a study).
#[derive(Debug, Clone, PartialEq)]
pub struct MapRequest {
    /// A name, used for the file names (`<name>.csv`, `<name>-<column>.png`).
    pub name: String,
    /// The grid.
    pub grid: Grid,
    /// The metrics.
    pub metrics: Vec<Metric>,
    /// Monte Carlo samples per node (overrides the run's).
    pub samples: Option<u64>,
    /// Colour scale of the figures: logarithmic (for small probabilities).
    pub log_scale: bool,
    /// The platform orientation (roll, pitch, yaw, radians) held at every node of a closed
    /// chain's map ([`Target::Pose`]); `None`: positions only.
    pub orientation: Option<[f64; 3]>,
}

/// Part `index` (1-based) of `count` interleaved parts of a grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// The whole grid.
    pub const WHOLE: Self = Self { index: 1, count: 1 };

    /// Part `index` of `count` (`"i/N"` parses to it too).
    ///
    /// # Errors
    /// Not `1 ≤ index ≤ count`.
    pub fn new(index: usize, count: usize) -> Result<Self> {
        if index == 0 || index > count {
            return Err(crate::error::input("shard", format!("{index}/{count} is not a shard: give 1 ≤ i ≤ N")));
        }
        Ok(Self { index, count })
    }

    /// Which part, from 1.
    pub fn index(self) -> usize {
        self.index
    }

    /// Number of parts.
    pub fn count(self) -> usize {
        self.count
    }

    /// Whether node `k` belongs to this shard.
    pub fn contains(self, k: usize) -> bool {
        k % self.count == self.index - 1
    }
}

impl std::str::FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = || invalid("shard", format!("`{s}` is not a shard: write i/N with 1 ≤ i ≤ N, e.g. 3/8"));
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) =
            (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

/// One evaluated node.
#[derive(Debug, Clone, PartialEq)]
pub struct GridValue {
    /// The node's index in the whole grid.
    pub k: usize,
    /// Its grid coordinates.
    pub coordinates: Vec<f64>,
    /// The metric values.
    pub values: Vec<f64>,
}

/// Evaluates `f` at every node of `shard` in parallel, in node order. `f(k, p)` returns `None`
/// for a node out of reach (left out of the result). `progress(done, total)` is called as nodes
/// finish (from worker threads).
pub fn evaluate<F>(grid: &Grid, shard: Shard, f: F, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<Vec<GridValue>>
where
    F: Fn(usize, &Vector3<f64>) -> Result<Option<Vec<f64>>> + Sync,
{
    // The shard's nodes are k = index − 1 + j·count, j = 0, 1, …: counted, not listed.
    let (first, step) = (shard.index() - 1, shard.count());
    let total = grid.len().saturating_sub(first).div_ceil(step);
    if total > MAX_EVALUATED_NODES {
        let parts = grid.len().div_ceil(MAX_EVALUATED_NODES).max(step + 1);
        return Err(invalid(
            "step",
            format!(
                "the grid has {} nodes and this part {total}, more than the {MAX_EVALUATED_NODES} one run holds \
                 (about 100 bytes each): use a larger step or a smaller range, or split it with --shard i/{parts} \
                 and join the parts with `kinrel merge`",
                grid.len()
            ),
        ));
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let out: Vec<Option<GridValue>> = (0..total)
        .into_par_iter()
        .map(|j| {
            let k = first + j * step;
            let p = grid.position(k);
            let r = f(k, &p)?;
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(n, total);
            Ok(r.map(|values| GridValue { k, coordinates: grid.coordinates(k), values }))
        })
        .collect::<Result<_>>()?;
    Ok(out.into_iter().flatten().collect())
}

/// A quantity mapped over the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Metric {
    /// The crisp pose error at the nominal inputs: `e_t` and `e_r` (fuzzy paper Figs. 6, 12).
    Error,
    /// Local dexterity 1/κ of the translational Jacobian (fuzzy paper Fig. 8).
    Dexterity,
    /// The probability of failure by Monte Carlo (Figs. 9, 14).
    Pf,
    /// The failure possibility: `alpha_f` (exact crossing), `alpha_f_linear` (Eq. 17) and
    /// `e_alpha0` (Figs. 10, 15).
    AlphaF,
    /// The error the design can promise at the target probability of failure (`e_at_pf` by
    /// Monte Carlo: `P(ε > e_at_pf) = P`), with its distribution-free 95 % interval.
    EAtPf,
    /// The probability of failure by importance sampling on FORM's design points, with its CoV:
    /// small probabilities at a cost per node of a few thousand evaluations.
    PfIs,
    /// The probability of failure by subset simulation, with its CoV.
    PfSubset,
}

impl Metric {
    /// The CSV columns of the metric.
    pub fn columns(self) -> &'static [&'static str] {
        match self {
            Self::Error => &["e_t", "e_r"],
            Self::Dexterity => &["dexterity"],
            Self::Pf => &["pf"],
            Self::AlphaF => &["alpha_f", "alpha_f_linear", "e_alpha0"],
            Self::EAtPf => &["e_at_pf", "e_at_pf_lo", "e_at_pf_hi"],
            Self::PfIs => &["pf_is", "pf_is_cov"],
            Self::PfSubset => &["pf_subset", "pf_subset_cov"],
        }
    }
}

impl std::str::FromStr for Metric {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "error" => Ok(Self::Error),
            "dexterity" => Ok(Self::Dexterity),
            "pf" => Ok(Self::Pf),
            "alpha_f" | "alpha-f" => Ok(Self::AlphaF),
            "e_at_pf" | "e-at-pf" => Ok(Self::EAtPf),
            "pf_is" | "pf-is" => Ok(Self::PfIs),
            "pf_subset" | "pf-subset" => Ok(Self::PfSubset),
            _ => Err(invalid(
                "metric",
                format!("unknown metric `{s}`: use error, dexterity, pf, pf_is, pf_subset, alpha_f or e_at_pf"),
            )),
        }
    }
}

/// The seed of node `k`'s Monte Carlo streams: a fixed mix of the run's seed and the node index,
/// so that a node gives the same numbers whether the grid is sharded or not.
pub fn node_seed(seed: u64, k: usize) -> u64 {
    let mut z = seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The metrics at grid node `k` (position `p`), in file units, or `None` where the position is
/// out of reach (inverse kinematics within the joint limits finds no configuration). Monte
/// Carlo streams are seeded per node ([`node_seed`]), so a map gives the same numbers sharded or
/// whole; with [`evaluate`] it makes a map.
///
/// # Errors
/// A metric the scenario cannot give (dexterity of a parallel manipulator) or a failing method.
///
/// # Examples
/// The crisp error map of the fuzzy paper's Fig. 6, coarsely:
/// ```
/// use kinrel::prelude::*;
/// use kinrel::analysis::workspace::evaluate;
/// # let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/fuzzy-3r.toml");
/// let study = kinrel::study::Study::load(&path)?;
/// let grid = Grid::new(Plane::Xz, 0.0, &[-0.27, 0.27], 0.09, false)?;
/// let f = |k, p: &nalgebra::Vector3<f64>| metrics_at(&study.scenario, k, p, &[Metric::Error], &study.settings);
/// let nodes = evaluate(&grid, Shard::WHOLE, f, &|_, _| {})?;
/// assert!(!nodes.is_empty() && nodes.len() < grid.len()); // some nodes are out of reach
/// assert!(nodes.iter().all(|n| n.values[0] > 0.0)); // e_t at the nominal clearances
/// # Ok::<(), kinrel::Error>(())
/// ```
pub fn metrics_at(
    scenario: &Scenario,
    k: usize,
    p: &Vector3<f64>,
    metrics: &[Metric],
    settings: &Settings,
) -> Result<Option<Vec<f64>>> {
    metrics_at_target(scenario, k, &Target::Position(*p), metrics, settings)
}

/// [`metrics_at`] at any target: a position, or a closed chain's platform pose
/// ([`Target::Pose`], the platform held at one orientation over the map).
///
/// # Errors
/// As [`metrics_at`]; a target the scenario does not take (an orientation of a mechanism that
/// commands none).
pub fn metrics_at_target(
    scenario: &Scenario,
    k: usize,
    target: &Target,
    metrics: &[Metric],
    settings: &Settings,
) -> Result<Option<Vec<f64>>> {
    let pose = match resolve(scenario, target) {
        Ok(pose) => pose,
        Err(Error::Unreachable { .. }) => return Ok(None),
        Err(e) => return Err(e),
    };
    let units = scenario.chain().units;
    let mut out = Vec::new();
    for &m in metrics {
        match m {
            Metric::Error => {
                let kind = settings.model.unwrap_or(crate::propagation::ModelKind::Linear);
                let model = model_at(scenario, &pose, kind)?;
                let params = scenario.parameters();
                let x: Vec<f64> = params.iter().map(|p| p.value.nominal()).collect();
                let dp = crate::propagation::PoseErrorModel::pose_error(&model, &x);
                out.push(crate::propagation::ErrorKind::Translation.of(&dp));
                out.push(units.angle.from_rad(crate::propagation::ErrorKind::Rotation.of(&dp)));
            }
            Metric::Dexterity => {
                if let (Some(mech), Some(theta)) = (scenario.closed_chain(), &pose.q) {
                    out.push(mech.dexterity(theta).dexterity);
                    continue;
                }
                let Some(q) = &pose.q else {
                    return Err(invalid(
                        "metric",
                        "dexterity maps are for serial robots (a Cartesian parallel manipulator has J = I)",
                    ));
                };
                out.push(scenario.chain().dexterity(q, crate::mechanism::JacobianKind::Translational).dexterity);
            }
            Metric::Pf | Metric::AlphaF | Metric::EAtPf | Metric::PfIs | Metric::PfSubset => {
                if m == Metric::EAtPf && settings.target_pf.is_none() {
                    return Err(invalid(
                        "metric",
                        "an e_at_pf map needs a target probability of failure: give --target-pf P (or --reliability R)",
                    ));
                }
                let mut s = settings.clone();
                if m != Metric::EAtPf {
                    s.target_pf = None; // the other metrics do not keep the samples a quantile needs
                }
                s.mcs.seed = node_seed(settings.mcs.seed, k);
                s.fuzzy.seed = node_seed(settings.fuzzy.seed, k);
                // A map shows α_f and e_α0: the right branch alone decides them.
                s.fuzzy.left_branch = false;
                if m == Metric::AlphaF {
                    // Levels 0 and 1 (always present) bracket the crossing; no intermediate levels.
                    s.fuzzy.alpha_levels = Vec::new();
                }
                let method = match m {
                    Metric::AlphaF => Method::Fuzzy,
                    Metric::PfIs => Method::Is,
                    Metric::PfSubset => Method::Subset,
                    _ => Method::Mcs,
                };
                let r = analyze_pose(scenario, pose.clone(), &[method], &s, &RunContext::new())?;
                let mut res = r.results[0].clone();
                res.to_file_units(units, r.response, scenario.parameters());
                if m == Metric::Pf {
                    out.push(res.pf.unwrap_or(f64::NAN));
                } else if matches!(m, Metric::PfIs | Metric::PfSubset) {
                    out.extend([res.pf.unwrap_or(f64::NAN), res.cov.unwrap_or(f64::NAN)]);
                } else if m == Metric::EAtPf {
                    let [lo, hi] = res.e_at_pf_ci95.unwrap_or([f64::NAN; 2]);
                    out.extend([res.e_at_pf.unwrap_or(f64::NAN), lo, hi]);
                } else {
                    out.extend([
                        res.alpha_f.unwrap_or(f64::NAN),
                        res.alpha_f_linear.unwrap_or(f64::NAN),
                        res.e_alpha0.unwrap_or(f64::NAN),
                    ]);
                }
            }
        }
    }
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nodes_include_hi_and_first_axis_is_fastest() {
        // 0, 0.1, …, 0.3 (0.3 within 1e-9·h of 3·0.1); [-0.2, 0.2] with 0.2: 3 nodes.
        let g = Grid::new(Plane::Xz, 0.5, &[0.0, 0.3, -0.2, 0.2], 0.1, false).unwrap();
        assert_eq!(g.nodes[0].len(), 4);
        assert_eq!(g.nodes[1].len(), 5);
        assert_eq!(g.len(), 20);
        assert_eq!(g.coordinates(1), vec![0.1, -0.2]);
        assert_eq!(g.position(5), Vector3::new(0.1, 0.5, -0.1));
    }

    // Reproducer of an allocation abort: `map --step 1e-6 --force` over [-0.27, 0.27]² listed
    // its 2.9e11 nodes (540001² of them) before computing one. The evaluation is refused naming
    // the counts and the shard that fits, without calling the metric once.
    #[test]
    fn grids_too_large_to_hold_are_refused_before_computing() {
        let g = Grid::new(Plane::Xz, 0.0, &[-0.27, 0.27], 1e-6, true).unwrap();
        assert_eq!(g.len(), 540_001 * 540_001);
        let called = std::sync::atomic::AtomicBool::new(false);
        let f = |_: usize, _: &Vector3<f64>| {
            called.store(true, std::sync::atomic::Ordering::Relaxed);
            Ok(None)
        };
        let e = evaluate(&g, Shard::WHOLE, f, &|_, _| {}).unwrap_err().to_string();
        assert!(e.contains("291601080001 nodes") && e.contains("--shard i/14581"), "{e}");
        assert!(!called.load(std::sync::atomic::Ordering::Relaxed));
        // A part small enough is evaluated node by node, in node order: shard 2 of 3 of a 4 × 5
        // grid holds nodes 1, 4, 7, …, 19 (k ≡ 1 mod 3).
        let small = Grid::new(Plane::Xz, 0.5, &[0.0, 0.3, -0.2, 0.2], 0.1, false).unwrap();
        let got = evaluate(&small, Shard::new(2, 3).unwrap(), |k, _| Ok(Some(vec![k as f64])), &|_, _| {}).unwrap();
        let ks: Vec<usize> = got.iter().map(|v| v.k).collect();
        assert_eq!(ks, vec![1, 4, 7, 10, 13, 16, 19]);
    }

    #[test]
    fn shards_partition_the_grid() {
        let s: Shard = "2/3".parse().unwrap();
        assert!(s.contains(1) && s.contains(4) && !s.contains(0));
        assert_eq!(Shard::new(2, 3).unwrap(), s);
        assert!(Shard::new(0, 0).is_err() && Shard::new(4, 3).is_err());
        for bad in ["0/3", "4/3", "1/0", "x", "1/2/3"] {
            assert!(bad.parse::<Shard>().unwrap_err().to_string().contains("i/N"), "{bad}");
        }
    }

    #[test]
    fn bad_grids_are_refused() {
        assert!(Grid::new(Plane::Xy, 0.0, &[0.0, 1.0], 0.0, false).unwrap_err().to_string().contains("step"));
        assert!(Grid::new(Plane::Xy, 0.0, &[0.0, 1.0], -1.0, false).is_err());
        assert!(Grid::new(Plane::Xy, 0.0, &[1.0, 0.0], 0.1, false).unwrap_err().to_string().contains("lo ≤ hi"));
        assert!(Grid::new(Plane::Xy, 0.0, &[0.0, 1.0, 2.0], 0.1, false).is_err());
        let e = Grid::new(Plane::Xyz, 0.0, &[0.0, 1.0], 0.001, false).unwrap_err().to_string();
        assert!(e.contains("--force"), "{e}");
        assert!("xw".parse::<Plane>().is_err());
    }
}
