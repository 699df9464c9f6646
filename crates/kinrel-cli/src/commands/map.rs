//! `kinrel map` (a metric over a workspace grid) and `kinrel merge` (join shards).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use kinrel::analysis::reliability::Settings;
use kinrel::analysis::scenario::Target;
use kinrel::analysis::workspace::{self, Grid, GridValue, Metric, Plane, Shard};
use kinrel::study::Study;

use crate::args::{MapArgs, MergeArgs};
use crate::commands::analyze::{progress_bar, settings};

/// Writes `text` to `path` atomically: a temporary file in the same folder, then a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let name = path.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// Checks that `file` can be written (its folder exists or can be made, and is a folder) before
/// any work is done.
pub fn check_writable(file: &Path) -> anyhow::Result<()> {
    if file.is_dir() {
        bail!("{} is a folder: give a file name", file.display());
    }
    let dir = file.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create {}, the folder of {}", dir.display(), file.display()))?;
    Ok(())
}

/// Parses `--metric a,b`.
pub fn parse_metrics(s: &str) -> anyhow::Result<Vec<Metric>> {
    crate::commands::analyze::parse_names(s)
}

/// The CSV text of a map: header (axes, then metric columns), one row per reachable node in
/// grid order. Numbers are written in Rust's shortest round-trip form.
pub fn csv_text(plane: Plane, metrics: &[Metric], values: &[GridValue]) -> String {
    let mut header: Vec<&str> = plane.axis_names();
    for m in metrics {
        header.extend_from_slice(m.columns());
    }
    let mut s = header.join(",");
    s.push('\n');
    for v in values {
        let row: Vec<String> = v.coordinates.iter().chain(&v.values).map(ToString::to_string).collect();
        s += &row.join(",");
        s.push('\n');
    }
    s
}

/// A computed map, for figures and `run`.
pub struct MapResult {
    /// The grid.
    pub grid: Grid,
    /// The metrics.
    pub metrics: Vec<Metric>,
    /// The reachable nodes.
    pub values: Vec<GridValue>,
}

/// Computes a map; a closed chain's platform holds `orientation` (roll, pitch, yaw in radians)
/// at every node where given.
pub fn compute(
    study: &Study,
    grid: Grid,
    metrics: Vec<Metric>,
    shard: Shard,
    settings: &Settings,
    orientation: Option<[f64; 3]>,
    quiet: bool,
) -> anyhow::Result<MapResult> {
    let pb = progress_bar(quiet, "map");
    let progress = |done: usize, total: usize| {
        pb.set_length(total as u64);
        pb.set_position(done as u64);
    };
    let values = workspace::evaluate(
        &grid,
        shard,
        |k, p| workspace::metrics_at_target(&study.scenario, k, &Target::at(*p, orientation), &metrics, settings),
        &progress,
    )?;
    pb.finish_and_clear();
    Ok(MapResult { grid, metrics, values })
}

/// The column names of a map's metrics with their units (for figures).
pub fn column_labels(study: &Study, metrics: &[Metric]) -> Vec<(String, String)> {
    let u = study.scenario.chain().units;
    let mut out = Vec::new();
    for m in metrics {
        for &c in m.columns() {
            let label = match c {
                "e_t" | "e_alpha0" | "e_at_pf" | "e_at_pf_lo" | "e_at_pf_hi" => format!("{c} [{}]", u.length.symbol()),
                "e_r" => format!("e_r [{}]", u.angle.symbol()),
                "dexterity" => "1/κ(J)".to_owned(),
                "pf" => "p_f".to_owned(),
                "pf_is" => "p_f (importance sampling)".to_owned(),
                "pf_subset" => "p_f (subset simulation)".to_owned(),
                other => other.to_owned(),
            };
            out.push((c.to_owned(), label));
        }
    }
    out
}

/// Draws one heatmap per metric column; `path` is used as is for one column, else
/// `stem-<column>.ext`. Returns the files written.
pub fn figures(study: &Study, map: &MapResult, path: &Path, log_scale: bool) -> anyhow::Result<Vec<PathBuf>> {
    let labels = column_labels(study, &map.metrics);
    let names = map.grid.plane.axis_names();
    if map.grid.nodes.len() != 2 {
        bail!("figures are drawn for planes (xy, xz, yz); write a 3-D box with --csv");
    }
    let unit = study.scenario.chain().units.length.symbol();
    let (nx, ny) = (map.grid.nodes[0].len(), map.grid.nodes[1].len());
    let mut files = Vec::new();
    for (c, (col, label)) in labels.iter().enumerate() {
        let mut cells = vec![None; nx * ny];
        for v in &map.values {
            let v_c = v.values[c];
            if v_c.is_finite() {
                cells[v.k] = Some(v_c);
            }
        }
        let file = if labels.len() == 1 {
            path.to_owned()
        } else {
            let stem = path.file_stem().map_or_else(|| "map".into(), |s| s.to_string_lossy().into_owned());
            let ext = path.extension().map_or_else(|| "png".into(), |s| s.to_string_lossy().into_owned());
            path.with_file_name(format!("{stem}-{col}.{ext}"))
        };
        let h = kinrel_plot::Heatmap {
            x: map.grid.nodes[0].clone(),
            y: map.grid.nodes[1].clone(),
            values: cells,
            x_label: format!("{} [{unit}]", names[0]),
            y_label: format!("{} [{unit}]", names[1]),
            title: format!("{} — {}", study.scenario.chain().name, label),
            value_label: label.clone(),
            scale: if log_scale && matches!(col.as_str(), "pf" | "pf_is" | "pf_subset") {
                kinrel_plot::ColorScale::Log10
            } else {
                kinrel_plot::ColorScale::Linear
            },
            range: None,
            equal_aspect: true,
        };
        kinrel_plot::heatmap(&h, &file, kinrel_plot::DEFAULT_SIZE)
            .with_context(|| format!("cannot draw {}", file.display()))?;
        files.push(file);
    }
    Ok(files)
}

/// Runs `kinrel map`.
pub fn run(a: &MapArgs) -> anyhow::Result<()> {
    if a.output.is_none() && a.csv.is_none() {
        bail!("say where the map goes: -o FILE.png|svg and/or --csv FILE.csv");
    }
    let study = Study::load(&a.study)?;
    let metrics = parse_metrics(&a.metric)?;
    let plane: Plane = a.plane.parse()?;
    let grid = Grid::new(plane, a.offset, &a.range.0, a.step, a.force)?;
    let shard: Shard = a.shard.as_deref().map_or(Ok(Shard::WHOLE), str::parse)?;
    if shard != Shard::WHOLE && a.output.is_some() {
        bail!("a shard holds part of the map: write it with --csv and draw the merged CSV's figure with `kinrel run`");
    }
    // Every output is checked before any node is computed (the CSV was written, then -o failed).
    if let Some(out) = &a.output {
        kinrel_plot::Format::from_path(out).with_context(|| format!("-o {}", out.display()))?;
        if grid.nodes.len() != 2 {
            bail!(
                "-o {}: figures are drawn for planes (xy, xz, yz), not a 3-D {} box: write the box with --csv",
                out.display(),
                a.plane
            );
        }
    }
    for file in a.csv.iter().chain(&a.output) {
        check_writable(file)?;
    }
    let rpy = crate::commands::analyze::platform_rpy(&study, a.platform.orientation.as_ref())?;
    let s = settings(&study, &a.methods)?;
    let map = compute(&study, grid, metrics, shard, &s, rpy, a.methods.quiet)?;
    if map.values.is_empty() && !a.allow_empty {
        bail!(
            "no node of the grid is reachable: the {} plane at offset {} with range {:?} misses the workspace \
             (check the range and the offset, or pass --allow-empty)",
            a.plane,
            a.offset,
            a.range.0
        );
    }
    if let Some(csv) = &a.csv {
        let mut text = csv_text(plane, &map.metrics, &map.values);
        if shard != Shard::WHOLE {
            // What `kinrel merge` checks: every part of one grid, each once.
            let range: Vec<String> = a.range.0.iter().map(ToString::to_string).collect();
            let grid = format!(
                "plane={} offset={} range={} step={} nodes={} metrics={}",
                a.plane,
                a.offset,
                range.join(","),
                a.step,
                map.grid.len(),
                a.metric
            );
            text.insert_str(0, &format!("{PART_TAG}{}/{} of {grid}\n", shard.index(), shard.count()));
        }
        write_atomic(csv, text.as_bytes())?;
        eprintln!("wrote {} ({} of {} nodes reachable)", csv.display(), map.values.len(), map.grid.len());
    }
    if let Some(out) = &a.output {
        for f in figures(&study, &map, out, a.log_scale)? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

/// The first line of a shard's CSV starts with this, then `i/N of <grid>`.
pub const PART_TAG: &str = "# kinrel map part ";

/// The parts' tags name one grid and every part `1/N … N/N` once (parts written without tags,
/// by an earlier version, are taken as they are, but not mixed with tagged ones).
fn check_parts(tags: &[(usize, usize, String, &std::path::Path)], parts: usize) -> anyhow::Result<()> {
    let Some((_, n, grid, first)) = tags.first() else { return Ok(()) };
    if tags.len() != parts {
        bail!(
            "some parts have no `{PART_TAG}i/N` first line and some do: merge the parts of one `kinrel map --shard` run"
        );
    }
    for (i, m, g, p) in tags {
        if g != grid || m != n {
            bail!(
                "{} is part {i}/{m} of `{g}`, {} part of {n} of `{grid}`: merge the parts of one grid",
                p.display(),
                first.display()
            );
        }
    }
    let mut seen = vec![None; *n];
    for (i, _, _, p) in tags {
        if let Some(q) = seen[i - 1].replace(*p) {
            bail!("{} and {} are both part {i}/{n}: merge each shard once", q.display(), p.display());
        }
    }
    let missing: Vec<String> =
        seen.iter().enumerate().filter(|(_, s)| s.is_none()).map(|(i, _)| format!("{}/{n}", i + 1)).collect();
    if !missing.is_empty() {
        let (s, verb) = if missing.len() == 1 { ("", "is") } else { ("s", "are") };
        bail!(
            "part{s} {} {verb} missing ({} of {n} parts given): merge every part of the map, writing the missing \
             one{s} with `kinrel map --shard`",
            missing.join(", "),
            tags.len()
        );
    }
    Ok(())
}

/// Runs `kinrel merge`: the parts must share one header and (for parts written by this version)
/// one grid, and be every part `1/N … N/N` once; every row has the header's columns; rows are
/// sorted into grid order (last axis slowest) and must not repeat.
pub fn merge(a: &MergeArgs) -> anyhow::Result<()> {
    let mut header: Option<String> = None;
    let mut rows: Vec<(Vec<f64>, String)> = Vec::new();
    // (index, count, grid) of each part that says which it is.
    let mut tags: Vec<(usize, usize, String, &std::path::Path)> = Vec::new();
    for part in &a.parts {
        let text = std::fs::read_to_string(part).with_context(|| format!("cannot read {}", part.display()))?;
        let mut lines = text.lines().peekable();
        let mut line_no = 1;
        if let Some(tag) = lines.peek().and_then(|l| l.strip_prefix(PART_TAG)) {
            let parsed = tag.split_once(" of ").and_then(|(ij, grid)| {
                let (i, n) = ij.split_once('/')?;
                Some((i.parse::<usize>().ok()?, n.parse::<usize>().ok()?, grid.to_owned()))
            });
            let Some((i, n, grid)) = parsed.filter(|(i, n, _)| (1..=*n).contains(i)) else {
                bail!("{} line 1: `{tag}` is not `i/N of <grid>`: the part was changed by hand", part.display());
            };
            tags.push((i, n, grid, part));
            lines.next();
            line_no = 2;
        }
        let h = lines.next().with_context(|| format!("{} is empty: not a map CSV", part.display()))?;
        match &header {
            None => header = Some(h.to_owned()),
            Some(h0) if h0 != h => {
                bail!(
                    "{} has the header `{h}`, the first part `{h0}`: parts of one map share their columns",
                    part.display()
                )
            }
            Some(_) => {}
        }
        let axes = h.split(',').take_while(|c| matches!(*c, "x" | "y" | "z")).count();
        if axes == 0 {
            bail!("{} does not start with coordinate columns (x, y, z): not a map CSV", part.display());
        }
        let columns = h.split(',').count();
        for (i, line) in lines.enumerate() {
            if line.is_empty() {
                continue;
            }
            let n = line_no + 1 + i;
            let fields = line.split(',').count();
            if fields != columns {
                bail!(
                    "{} line {n}: {fields} values, the header `{h}` has {columns} columns: the part is truncated \
                     or was changed; write it again with `kinrel map --shard`",
                    part.display()
                );
            }
            let coords: Vec<f64> = line
                .split(',')
                .take(axes)
                .map(str::parse)
                .collect::<Result<_, _>>()
                .with_context(|| format!("{} line {n}: malformed coordinates", part.display()))?;
            rows.push((coords.into_iter().rev().collect(), line.to_owned()));
        }
    }
    check_parts(&tags, a.parts.len())?;
    rows.sort_by(|a, b| {
        a.0.iter().zip(&b.0).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal)
    });
    if let Some(w) = rows.windows(2).find(|w| w[0].0 == w[1].0) {
        bail!("the node `{}` appears in two parts: merge each shard once", w[0].1);
    }
    let mut out = header.unwrap_or_default();
    out.push('\n');
    for (_, line) in &rows {
        out += line;
        out.push('\n');
    }
    write_atomic(&a.output, out.as_bytes())?;
    eprintln!("wrote {} ({} rows from {} parts)", a.output.display(), rows.len(), a.parts.len());
    Ok(())
}
