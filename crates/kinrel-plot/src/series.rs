//! Failure probability (or any metric) along a path, one named series per method (SOFM paper
//! Figs. 4–6: Pf of MCS, FOSM, FORM and SOFM at the points of a trajectory).

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::chart::{Marker, below_title, draw_legend, legend_line, padded};
use crate::error::{PlotError, Result, invalid};
use crate::output::{Figure, Rendered, render};
use crate::style::{Style, linear_tick, log_tick, series_color};
use crate::validate::check_finite;

/// What the horizontal axis shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum SeriesX {
    /// The point index 1, 2, …, n.
    #[default]
    Index,
    /// A parameter per point (e.g. time [s], arc length [mm]); finite, drawn in the given order.
    Values(Vec<f64>),
    /// A name per point (e.g. `"A"`, `"B"`), shown as tick labels at 1, 2, …, n.
    Labels(Vec<String>),
}

/// One named series, e.g. `"mcs"` with its Pf at each point.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NamedSeries {
    /// Legend entry (method name).
    pub name: String,
    /// One value per point (finite; on a log axis values ≤ 0 are left out, leaving a gap).
    pub values: Vec<f64>,
}

/// Several series over the same points.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PathSeries {
    /// Figure title (may be empty).
    pub title: String,
    /// Horizontal axis description, e.g. `"point on the path"` or `"t [s]"`.
    pub x_label: String,
    /// Vertical axis description, e.g. `"P_f"`.
    pub y_label: String,
    /// Horizontal positions.
    pub x: SeriesX,
    /// The series (at least one), all of the same length.
    pub lines: Vec<NamedSeries>,
    /// Logarithmic vertical axis (for probabilities spanning decades).
    pub log_y: bool,
}

impl PathSeries {
    /// Checks the data; returns the x position of every point.
    fn positions(&self) -> Result<Vec<f64>> {
        let Some(first) = self.lines.first() else {
            return Err(PlotError::EmptyData { what: "series lines", hint: "give at least one named series" });
        };
        let n = first.values.len();
        if n == 0 {
            return Err(PlotError::EmptyData { what: "series values", hint: "give each series one value per point" });
        }
        for line in &self.lines {
            if line.values.len() != n {
                return Err(invalid(
                    "series values",
                    format!(
                        "series {:?} has {} values, {:?} has {n}; give every series one value per point",
                        line.name,
                        line.values.len(),
                        first.name
                    ),
                ));
            }
            check_finite("series values", &line.values)?;
        }
        if self.log_y && self.lines.iter().all(|l| l.values.iter().all(|&v| v <= 0.0)) {
            return Err(invalid("series values", "a log axis needs at least one value > 0; set log_y = false"));
        }
        let xs: Vec<f64> = match &self.x {
            SeriesX::Index => (1..=n).map(|i| i as f64).collect(),
            SeriesX::Labels(labels) => {
                if labels.len() != n {
                    return Err(invalid(
                        "series x labels",
                        format!("{} labels for {n} points; give one per point", labels.len()),
                    ));
                }
                (1..=n).map(|i| i as f64).collect()
            }
            SeriesX::Values(v) => {
                if v.len() != n {
                    return Err(invalid(
                        "series x values",
                        format!("{} x values for {n} points; give one per point", v.len()),
                    ));
                }
                check_finite("series x values", v)?;
                v.clone()
            }
        };
        Ok(xs)
    }
}

/// Draws the series with markers and lines to `path` (PNG or SVG), optional log-y axis; SOFM
/// paper Figs. 4–6. Written atomically.
///
/// # Errors
/// [`PlotError::EmptyData`] (no series, no points), [`PlotError::NonFinite`],
/// [`PlotError::Invalid`] (lengths differ, log axis with nothing > 0), plus
/// [`PlotError::UnknownExtension`], [`PlotError::Size`], [`PlotError::Io`], [`PlotError::Render`].
pub fn series(data: &PathSeries, path: &Path, size: (u32, u32)) -> Result<()> {
    render(data, path, size)
}

impl Figure for PathSeries {
    fn validate(&self) -> Result<()> {
        self.positions().map(|_| ())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, style: Style) -> Result<()> {
        let xs = self.positions()?;
        let area = below_title(root, &self.title, style)?;
        let (xmin, xmax) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let (x0, x1) = match self.x {
            SeriesX::Values(_) => padded(xmin, xmax, 0.04, 1.0),
            _ => (xmin - 0.5, xmax + 0.5),
        };
        let shown = |v: f64| !self.log_y || v > 0.0;
        let (ymin, ymax) = self
            .lines
            .iter()
            .flat_map(|l| l.values.iter().copied())
            .filter(|&v| shown(v))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (margin, right, x_area, y_area) = (style.ipx(15), style.ipx(25), style.ipx(60), style.ipx(90));
        if self.log_y {
            let (lo, hi) = if ymin < ymax { (ymin, ymax) } else { (ymin / 10.0, ymax * 10.0) };
            let decades = (hi / lo).log10().max(1.0);
            let (lo, hi) = (lo / 10f64.powf(0.1 * decades), hi * 10f64.powf(0.35 * decades));
            let mut chart = ChartBuilder::on(&area)
                .margin(margin)
                .margin_right(right)
                .x_label_area_size(x_area)
                .y_label_area_size(y_area)
                .build_cartesian_2d(x0..x1, (lo..hi).log_scale())
                .rendered()?;
            self.draw_on(&mut chart, &|v| log_tick(*v), &xs, (lo, hi), style, &area)
        } else {
            let (lo, hi) = padded(ymin, ymax, 0.08, 1.0);
            let (lo, hi) = (if ymin >= 0.0 { lo.max(0.0) } else { lo }, hi + 0.25 * (hi - lo));
            let span = hi - lo;
            let mut chart = ChartBuilder::on(&area)
                .margin(margin)
                .margin_right(right)
                .x_label_area_size(x_area)
                .y_label_area_size(y_area)
                .build_cartesian_2d(x0..x1, lo..hi)
                .rendered()?;
            self.draw_on(&mut chart, &|v| linear_tick(*v, span), &xs, (lo, hi), style, &area)
        }
    }
}

impl PathSeries {
    /// Mesh, hand-placed index/label ticks, the series and the legend, on either y axis.
    fn draw_on<'a, DB: DrawingBackend + 'a, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
        y_format: &dyn Fn(&f64) -> String,
        xs: &[f64],
        (y0, y1): (f64, f64),
        style: Style,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<()>
    where
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let grid = BLACK.mix(0.12);
        let st = style;
        let by_index = !matches!(self.x, SeriesX::Values(_));
        let x_span = xs.iter().fold(0.0f64, |m, &v| m.max(v.abs())).max(1e-300);
        let x_format = |v: &f64| linear_tick(*v, x_span);
        {
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(WHITE)
                .bold_line_style(grid)
                .set_all_tick_mark_size(style.ipx(5))
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .label_style(style.tick())
                .axis_desc_style(style.label())
                .y_label_formatter(y_format)
                .x_label_formatter(&x_format);
            if by_index {
                mesh.x_labels(0);
            }
            mesh.draw().rendered()?;
        }
        if by_index {
            // Ticks at whole point numbers, thinned to at most ~12 labels.
            let n = xs.len();
            let every = n.div_ceil(12).max(1);
            let (bx, by) = area.get_base_pixel();
            let tick = style.ipx_i(5);
            let font = style.tick().into_text_style(area).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ));
            for (k, &x) in xs.iter().enumerate().filter(|(k, _)| k % every == 0 || *k + 1 == n) {
                chart.draw_series(LineSeries::new([(x, y0), (x, y1)], grid)).rendered()?;
                let (px, py) = chart.backend_coord(&(x, y0));
                let (px, py) = (px - bx, py - by);
                area.draw(&PathElement::new(vec![(px, py), (px, py + tick)], BLACK.stroke_width(1))).rendered()?;
                let text = match &self.x {
                    SeriesX::Labels(labels) => labels[k].clone(),
                    _ => format!("{}", k + 1),
                };
                area.draw_text(&text, &font, (px, py + 2 * tick)).rendered()?;
            }
        }
        let w = style.line_width();
        let r = style.ipx_i(5);
        for (k, line) in self.lines.iter().enumerate() {
            let color = series_color(k);
            let marker = Marker::nth(k);
            // Split at values a log axis cannot show.
            let mut segment: Vec<(f64, f64)> = Vec::new();
            let mut segments = Vec::new();
            for (&x, &v) in xs.iter().zip(&line.values) {
                if !self.log_y || v > 0.0 {
                    segment.push((x, v));
                } else if !segment.is_empty() {
                    segments.push(std::mem::take(&mut segment));
                }
            }
            if !segment.is_empty() {
                segments.push(segment);
            }
            for seg in &segments {
                chart.draw_series(LineSeries::new(seg.iter().copied(), color.stroke_width(w))).rendered()?;
            }
            chart
                .draw_series(segments.iter().flatten().map(|&p| marker.element(p, r, color)))
                .rendered()?
                .label(line.name.clone())
                .legend(move |p| legend_line(p, color, Some(marker), st, false));
        }
        draw_legend(chart, SeriesLabelPosition::UpperRight, style)
    }
}
