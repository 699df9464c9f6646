//! Histogram of samples normalised as a density, with density curves over it (SOFM paper
//! Fig. 7b type: sampled error or limit-state values against fitted densities).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart::{below_title, draw_legend, legend_box, legend_line, padded};
use crate::error::{PlotError, Result, invalid};
use crate::output::{Figure, Rendered, render};
use crate::style::{Style, linear_tick, series_color};
use crate::validate::check_finite;

/// A named curve `(x, y)`, e.g. a density f(x) evaluated on a grid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Curve {
    /// Legend entry, e.g. `"max-entropy density"`.
    pub name: String,
    /// Points in drawing order (x in the samples' unit, y in 1/unit for densities).
    pub points: Vec<(f64, f64)>,
}

/// A vertical marker line, e.g. the allowed error δ.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Threshold {
    /// Position on the horizontal axis.
    pub value: f64,
    /// Legend entry, e.g. `"δ = 2.3 mm"`.
    pub label: String,
}

/// Samples to bin, and the densities to compare them with.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HistogramDensity {
    /// Figure title (may be empty).
    pub title: String,
    /// Horizontal axis description with unit, e.g. `"ε [mm]"` or `"Z [mm]"`.
    pub x_label: String,
    /// The samples (finite).
    pub samples: Vec<f64>,
    /// Number of bins; `None` = automatic (see [`histogram_bins`]).
    pub bins: Option<usize>,
    /// Density curves drawn over the histogram (may be empty).
    pub curves: Vec<Curve>,
    /// Optional vertical line.
    pub threshold: Option<Threshold>,
}

/// One histogram bin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bin {
    /// Lower edge (included).
    pub lo: f64,
    /// Upper edge (excluded, except for the last bin, which includes the largest sample).
    pub hi: f64,
    /// Samples in the bin.
    pub count: usize,
    /// count / (n · (hi − lo)): the bars integrate to 1.
    pub density: f64,
}

/// Largest number of bins [`histogram_bins`] accepts or chooses.
pub const MAX_BINS: usize = 10_000;

/// Equal-width bins over [min, max] of the samples, normalised as a density (Σ density·width = 1).
///
/// Automatic bin count: Freedman & Diaconis (1981), width 2·IQR·n^(−1/3), quartiles by linear
/// interpolation; Sturges (1926), ⌈log₂ n⌉ + 1, when the IQR is 0; clamped to 1..=200. All
/// samples equal: one bin of width 1 (or 2·10 % of |value|) centred on them.
///
/// # Errors
/// [`PlotError::EmptyData`] without samples, [`PlotError::NonFinite`],
/// [`PlotError::Invalid`] for `Some(0)` or more than [`MAX_BINS`] bins.
pub fn histogram_bins(samples: &[f64], bins: Option<usize>) -> Result<Vec<Bin>> {
    if samples.is_empty() {
        return Err(PlotError::EmptyData { what: "histogram samples", hint: "give at least one sample" });
    }
    check_finite("histogram samples", samples)?;
    if let Some(b) = bins
        && !(1..=MAX_BINS).contains(&b)
    {
        return Err(invalid("histogram bins", format!("{b} bins; give 1..={MAX_BINS}, or None for automatic")));
    }
    let mut sorted = samples.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let (min, max) = (sorted[0], sorted[n - 1]);
    if min == max {
        let half = if min == 0.0 { 0.5 } else { 0.1 * min.abs() };
        return Ok(vec![Bin { lo: min - half, hi: min + half, count: n, density: 1.0 / (2.0 * half) }]);
    }
    let count = bins.unwrap_or_else(|| {
        let iqr = quantile(&sorted, 0.75) - quantile(&sorted, 0.25);
        let auto = if iqr > 0.0 {
            ((max - min) / (2.0 * iqr * (n as f64).powf(-1.0 / 3.0))).ceil()
        } else {
            (n as f64).log2().ceil() + 1.0
        };
        (auto as usize).clamp(1, 200)
    });
    let width = (max - min) / count as f64;
    let mut counts = vec![0usize; count];
    for &v in &sorted {
        let k = (((v - min) / width).floor() as usize).min(count - 1);
        counts[k] += 1;
    }
    Ok(counts
        .into_iter()
        .enumerate()
        .map(|(k, c)| {
            let lo = min + k as f64 * width;
            let hi = if k + 1 == count { max } else { min + (k + 1) as f64 * width };
            Bin { lo, hi, count: c, density: c as f64 / (n as f64 * width) }
        })
        .collect())
}

/// The `p`-quantile of sorted data, linear interpolation between order statistics (Hyndman &
/// Fan, 1996, type 7).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let k = h.floor() as usize;
    let next = sorted[(k + 1).min(sorted.len() - 1)];
    sorted[k] + (h - k as f64) * (next - sorted[k])
}

impl HistogramDensity {
    fn check(&self) -> Result<Vec<Bin>> {
        let bins = histogram_bins(&self.samples, self.bins)?;
        for c in &self.curves {
            if c.points.is_empty() {
                return Err(PlotError::EmptyData {
                    what: "histogram curve points",
                    hint: "give each curve points or drop it",
                });
            }
            for (index, &(x, y)) in c.points.iter().enumerate() {
                if let Some(value) = [x, y].into_iter().find(|v| !v.is_finite()) {
                    return Err(PlotError::NonFinite { what: "histogram curve points", index, value });
                }
            }
        }
        if let Some(t) = &self.threshold
            && !t.value.is_finite()
        {
            return Err(PlotError::NonFinite { what: "histogram threshold", index: 0, value: t.value });
        }
        Ok(bins)
    }
}

/// Draws a density-normalised histogram of the samples with the given curves and optional
/// threshold line to `path` (PNG or SVG); SOFM paper Fig. 7b type. Written atomically.
///
/// # Errors
/// As [`histogram_bins`], [`PlotError::EmptyData`] / [`PlotError::NonFinite`] for curves and
/// the threshold, plus [`PlotError::UnknownExtension`], [`PlotError::Size`], [`PlotError::Io`],
/// [`PlotError::Render`].
pub fn histogram_density(data: &HistogramDensity, path: &Path, size: (u32, u32)) -> Result<()> {
    render(data, path, size)
}

impl Figure for HistogramDensity {
    fn validate(&self) -> Result<()> {
        self.check().map(|_| ())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, style: Style) -> Result<()> {
        let bins = self.check()?;
        let st = style;
        let area = below_title(root, &self.title, style)?;
        let mut lo = bins[0].lo;
        let mut hi = bins[bins.len() - 1].hi;
        let mut top = bins.iter().map(|b| b.density).fold(0.0, f64::max);
        for c in &self.curves {
            for &(x, y) in &c.points {
                lo = lo.min(x);
                hi = hi.max(x);
                top = top.max(y);
            }
        }
        if let Some(t) = &self.threshold {
            lo = lo.min(t.value);
            hi = hi.max(t.value);
        }
        let (x0, x1) = padded(lo, hi, 0.03, 1.0);
        let y1 = if top > 0.0 { top * 1.25 } else { 1.0 };
        let mut chart = ChartBuilder::on(&area)
            .margin(style.ipx(15))
            .margin_right(style.ipx(25))
            .x_label_area_size(style.ipx(60))
            .y_label_area_size(style.ipx(85))
            .build_cartesian_2d(x0..x1, 0.0..y1)
            .rendered()?;
        let (xs, ys) = (x1 - x0, y1);
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(BLACK.mix(0.12))
            .x_desc(&self.x_label)
            .y_desc("probability density")
            .label_style(style.tick())
            .axis_desc_style(style.label())
            .x_label_formatter(&|v| linear_tick(*v, xs))
            .y_label_formatter(&|v| linear_tick(*v, ys))
            .draw()
            .rendered()?;
        let fill = RGBColor(150, 150, 150).mix(0.45);
        let edge = RGBColor(90, 90, 90);
        chart
            .draw_series(bins.iter().map(|b| Rectangle::new([(b.lo, 0.0), (b.hi, b.density)], fill.filled())))
            .rendered()?
            .label(format!("samples (n = {}, {} bins)", self.samples.len(), bins.len()))
            .legend(move |p| legend_box(p, fill, edge, st));
        chart
            .draw_series(bins.iter().map(|b| Rectangle::new([(b.lo, 0.0), (b.hi, b.density)], edge.stroke_width(1))))
            .rendered()?;
        let w = style.line_width() + 1;
        for (k, c) in self.curves.iter().enumerate() {
            let color = series_color(k);
            chart
                .draw_series(LineSeries::new(c.points.iter().copied(), color.stroke_width(w)))
                .rendered()?
                .label(c.name.clone())
                .legend(move |p| legend_line(p, color, None, st, false));
        }
        if let Some(t) = &self.threshold {
            let color = RGBColor(0, 0, 0);
            chart
                .draw_series(DashedLineSeries::new(
                    [(t.value, 0.0), (t.value, y1)],
                    style.ipx(10),
                    style.ipx(6),
                    color.stroke_width(style.line_width()),
                ))
                .rendered()?
                .label(t.label.clone())
                .legend(move |p| legend_line(p, color, None, st, true));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight, style)
    }
}
