//! The figures of `kinrel run`, drawn with `kinrel-plot` from results in file units.

use std::path::Path;

use anyhow::Context;
use kinrel::analysis::report::MethodResult;

/// The membership function of a fuzzy error with e_max and the Eq. 17 line (fuzzy paper Figs. 3, 7a).
pub fn membership(cuts: &[[f64; 3]], e_max: f64, r: &MethodResult, unit: &str, file: &Path) -> anyhow::Result<()> {
    let data = kinrel_plot::Membership {
        title: "Fuzzy error and failure possibility".into(),
        error_label: format!("error [{unit}]"),
        cuts: cuts.to_vec(),
        e_max,
        alpha_f: r.alpha_f,
    };
    kinrel_plot::membership(&data, file, kinrel_plot::DEFAULT_SIZE)
        .with_context(|| format!("cannot draw {}", file.display()))
}

/// The Monte Carlo histogram of the error with the limit and the densities the moment methods
/// imply (SOFM paper Fig. 7b type).
pub fn histogram(
    values: &[f64],
    e_max: f64,
    unit: &str,
    curves: &[(String, Vec<(f64, f64)>)],
    file: &Path,
) -> anyhow::Result<()> {
    let data = kinrel_plot::HistogramDensity {
        title: "Monte Carlo error".into(),
        x_label: format!("error [{unit}]"),
        samples: values.to_vec(),
        bins: None,
        curves: curves
            .iter()
            .map(|(name, points)| kinrel_plot::Curve { name: name.clone(), points: points.clone() })
            .collect(),
        threshold: Some(kinrel_plot::Threshold { value: e_max, label: "e_max".into() }),
    };
    kinrel_plot::histogram_density(&data, file, kinrel_plot::DEFAULT_SIZE)
        .with_context(|| format!("cannot draw {}", file.display()))
}

/// Pf at each point of a path, one line per method (SOFM paper Figs. 4–6), from the path JSON.
pub fn path_pf(path: &kinrel::analysis::output::PathReport, file: &Path) -> anyhow::Result<()> {
    let lines: Vec<kinrel_plot::NamedSeries> = path
        .table
        .iter()
        .map(|m| kinrel_plot::NamedSeries {
            name: m.method.clone(),
            values: m.pf.iter().map(|v| v.unwrap_or(f64::NAN)).collect(),
        })
        .filter(|s| s.values.iter().all(|v| v.is_finite()))
        .collect();
    let positive = lines.iter().flat_map(|l| &l.values).any(|v| *v > 0.0);
    let data = kinrel_plot::PathSeries {
        title: format!("P_f along {}", path.path),
        x_label: "point on the path".into(),
        y_label: "P_f".into(),
        x: kinrel_plot::SeriesX::Index,
        lines,
        log_y: false,
    };
    if !positive || data.lines.is_empty() {
        return Ok(());
    }
    kinrel_plot::series(&data, file, kinrel_plot::DEFAULT_SIZE)
        .with_context(|| format!("cannot draw {}", file.display()))
}

/// End positions in the xy, xz and yz planes (SOFM paper Figs. 7–9).
pub fn scatter(points: Vec<[f64; 3]>, nominal: [f64; 3], unit: &str, file: &Path) -> anyhow::Result<()> {
    let data = kinrel_plot::ScatterPlanes {
        title: "End positions (Monte Carlo)".into(),
        unit: unit.to_owned(),
        points,
        nominal: Some(nominal),
        equal_aspect: true,
    };
    kinrel_plot::scatter_planes(&data, file, (1500, 520)).with_context(|| format!("cannot draw {}", file.display()))
}
