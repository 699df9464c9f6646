//! Heatmap of a metric over a grid of workspace points (fuzzy paper Figs. 6, 8–10, 12–15).
//!
//! The pure part — colour range, cell rectangles and colours — is exposed ([`color_range`],
//! [`heatmap_cells`]) so that what a figure shows can be checked without looking at pixels.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::combinators::BindKeyPoints;
use plotters::prelude::*;

use crate::colormap::{Rgb, viridis};
use crate::error::{PlotError, Result, invalid};
use crate::output::{Figure, Rendered, render};
use crate::style::{Style, linear_tick, log_tick};
use crate::validate::{check_finite, check_increasing};

/// How metric values map onto the colour map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorScale {
    /// Colour position linear in the value.
    #[default]
    Linear,
    /// Colour position linear in log₁₀ of the value (for failure probabilities p_f spanning
    /// decades). Values ≤ 0 (e.g. p_f = 0: no failure among the samples) take the low-end colour.
    Log10,
}

/// A metric on a rectangular grid of nodes, e.g. the error e_t over an x–z section of the
/// workspace.
///
/// Node `(x[i], y[j])` has the value `values[j * x.len() + i]` (row-major, one row per y node,
/// rows from the first y node up). `None` marks an unreachable node; its cell stays white.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Heatmap {
    /// Figure title (may be empty: then no title is drawn).
    pub title: String,
    /// Horizontal axis description with unit, e.g. `"x [m]"`.
    pub x_label: String,
    /// Vertical axis description with unit, e.g. `"z [m]"`.
    pub y_label: String,
    /// Colour-bar title: the metric and its unit, e.g. `"e_t [m]"`, `"1/κ"`, `"p_f"`, `"α_f"`.
    pub value_label: String,
    /// x coordinates of the nodes, strictly increasing, in the unit of `x_label`.
    pub x: Vec<f64>,
    /// y coordinates of the nodes, strictly increasing, in the unit of `y_label`.
    pub y: Vec<f64>,
    /// Values, row-major (`x.len() * y.len()` entries), `None` = unreachable.
    pub values: Vec<Option<f64>>,
    /// Linear or logarithmic colour scale.
    pub scale: ColorScale,
    /// Fixed colour range `(low, high)`; `None` = the data's range. Values outside are clamped
    /// to the end colours (use a fixed range to compare several heatmaps).
    pub range: Option<(f64, f64)>,
    /// Draw one unit of x as long as one unit of y (for workspace sections in one length
    /// unit); the plot is then centred in the space left over.
    pub equal_aspect: bool,
}

/// The value range shown by the colour bar, and the map from values to colours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorRange {
    /// Value at the low end of the colour bar (> 0 for [`ColorScale::Log10`]).
    pub min: f64,
    /// Value at the high end of the colour bar (> `min`).
    pub max: f64,
    /// Linear or logarithmic.
    pub scale: ColorScale,
}

impl ColorRange {
    /// Position of `value` along the colour bar, in [0, 1] (clamped; ≤ 0 under a log scale → 0).
    ///
    /// Linear: `(v − min)/(max − min)`; log: `log(v/min)/log(max/min)` — the usual linear and
    /// logarithmic colour normalisations (as matplotlib's `Normalize` and `LogNorm`).
    pub fn position(&self, value: f64) -> f64 {
        let t = match self.scale {
            ColorScale::Linear => (value - self.min) / (self.max - self.min),
            ColorScale::Log10 if value <= 0.0 => 0.0,
            ColorScale::Log10 => (value / self.min).log10() / (self.max / self.min).log10(),
        };
        t.clamp(0.0, 1.0)
    }

    /// The value at position `t` ∈ [0, 1] of the colour bar (inverse of [`Self::position`]):
    /// `min + t·(max − min)`, or `min·(max/min)^t` on a log scale.
    pub fn value_at(&self, t: f64) -> f64 {
        match self.scale {
            ColorScale::Linear => self.min + t * (self.max - self.min),
            ColorScale::Log10 => self.min * (self.max / self.min).powf(t),
        }
    }

    /// The colour of `value`: viridis (van der Walt & Smith, 2015) at [`Self::position`].
    pub fn color(&self, value: f64) -> Rgb {
        viridis(self.position(value))
    }

    /// Values that get a labelled tick on the colour bar, ascending, all within [min, max].
    ///
    /// Linear: multiples of a "nice" step 1, 2 or 5 × 10ᵏ giving about five ticks (Heckbert,
    /// 1990, "Nice numbers for graph labels"). Log: the decades inside the range (every n-th
    /// decade when there are more than eight); when fewer than two decades fall inside, the
    /// 1-2-5 sequence.
    pub fn ticks(&self) -> Vec<f64> {
        let inside = |v: f64| v >= self.min * (1.0 - 1e-12) && v <= self.max * (1.0 + 1e-12);
        match self.scale {
            ColorScale::Linear => {
                let step = nice_step((self.max - self.min) / 5.0);
                let first = (self.min / step).ceil() as i64;
                let last = (self.max / step).floor() as i64;
                (first..=last).map(|k| k as f64 * step).map(|v| if v.abs() < step * 1e-9 { 0.0 } else { v }).collect()
            }
            ColorScale::Log10 => {
                let lo = self.min.log10().ceil() as i32;
                let hi = self.max.log10().floor() as i32;
                let decades = hi - lo + 1;
                if decades >= 2 {
                    let every = (decades + 7) / 8;
                    (lo..=hi).filter(|e| (e - lo) % every == 0).map(|e| 10f64.powi(e)).collect()
                } else {
                    let base = self.min.log10().floor() as i32;
                    (base..=base + 1)
                        .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
                        .filter(|&v| inside(v))
                        .collect()
                }
            }
        }
    }
}

/// The one of 1, 2, 5 × 10ᵏ nearest to `raw` on a log scale (Heckbert, 1990).
fn nice_step(raw: f64) -> f64 {
    let p = 10f64.powf(raw.log10().floor());
    let off = |s: f64| (s / raw).ln().abs();
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * p).fold(p, |best, s| if off(s) < off(best) { s } else { best })
}

/// One grid cell: the rectangle centred on its node, and what is drawn in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Node index along x.
    pub i: usize,
    /// Node index along y.
    pub j: usize,
    /// Left and right edge (x unit).
    pub x: [f64; 2],
    /// Bottom and top edge (y unit).
    pub y: [f64; 2],
    /// The node's value (`None` = unreachable).
    pub value: Option<f64>,
    /// Fill colour (`None` = left blank, i.e. white).
    pub color: Option<Rgb>,
}

/// Edges of the cells centred on `nodes`: halfway between neighbours, and half a spacing beyond
/// the end nodes. A single node gets the half-width `lone`.
fn cell_edges(nodes: &[f64], lone: f64) -> Vec<f64> {
    let n = nodes.len();
    if n == 1 {
        return vec![nodes[0] - lone, nodes[0] + lone];
    }
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(nodes[0] - 0.5 * (nodes[1] - nodes[0]));
    edges.extend(nodes.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    edges.push(nodes[n - 1] + 0.5 * (nodes[n - 1] - nodes[n - 2]));
    edges
}

/// Half-width of a cell along an axis with a single node: half the other axis' first spacing,
/// or 0.5 when both axes have one node.
fn lone_half_width(other: &[f64]) -> f64 {
    if other.len() >= 2 { 0.5 * (other[1] - other[0]) } else { 0.5 }
}

impl Heatmap {
    fn validate(&self) -> Result<()> {
        let (nx, ny) = (self.x.len(), self.y.len());
        if nx == 0 {
            return Err(PlotError::EmptyData { what: "heatmap x nodes", hint: "give at least one x node" });
        }
        if ny == 0 {
            return Err(PlotError::EmptyData { what: "heatmap y nodes", hint: "give at least one y node" });
        }
        check_finite("heatmap x", &self.x)?;
        check_finite("heatmap y", &self.y)?;
        check_increasing("heatmap x", &self.x)?;
        check_increasing("heatmap y", &self.y)?;
        if self.values.len() != nx * ny {
            return Err(invalid(
                "heatmap values",
                format!(
                    "{} values for {nx} x nodes × {ny} y nodes; give exactly {} (row-major, one row per y node)",
                    self.values.len(),
                    nx * ny
                ),
            ));
        }
        for (index, v) in self.values.iter().enumerate() {
            if let Some(v) = *v
                && !v.is_finite()
            {
                return Err(PlotError::NonFinite { what: "heatmap values", index, value: v });
            }
        }
        if self.values.iter().all(Option::is_none) {
            return Err(PlotError::EmptyData {
                what: "heatmap values (every node is None)",
                hint: "at least one node must carry a value",
            });
        }
        Ok(())
    }
}

/// The colour-bar range of a heatmap.
///
/// The fixed `range` if given, else the data's minimum and maximum (for [`ColorScale::Log10`],
/// of the values > 0). A constant field gets a range around its value (±5 %, ±1 for zero;
/// ×/÷ √10 on a log scale) so that it shows the middle colour.
///
/// # Errors
/// The data errors of [`heatmap`]; [`PlotError::Invalid`] for a fixed range that is not finite
/// and increasing (and > 0 for a log scale), or a log scale with no positive value.
pub fn color_range(data: &Heatmap) -> Result<ColorRange> {
    data.validate()?;
    let scale = data.scale;
    if let Some((min, max)) = data.range {
        if !(min.is_finite() && max.is_finite() && min < max) {
            return Err(invalid(
                "heatmap range",
                format!("({min}, {max}) must be finite with low < high, or None for the data's range"),
            ));
        }
        if scale == ColorScale::Log10 && min <= 0.0 {
            return Err(invalid("heatmap range", format!("a log colour scale needs low > 0, got {min}")));
        }
        return Ok(ColorRange { min, max, scale });
    }
    let shown = data.values.iter().flatten().copied().filter(|&v| scale == ColorScale::Linear || v > 0.0);
    let (min, max) = shown.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if min > max {
        return Err(invalid(
            "heatmap values",
            "a log colour scale needs at least one value > 0; use ColorScale::Linear for an all-zero field",
        ));
    }
    let (min, max) = if min < max {
        (min, max)
    } else {
        match scale {
            ColorScale::Linear => {
                let d = if min == 0.0 { 1.0 } else { 0.05 * min.abs() };
                (min - d, max + d)
            }
            ColorScale::Log10 => (min / 10f64.sqrt(), max * 10f64.sqrt()),
        }
    };
    Ok(ColorRange { min, max, scale })
}

/// The cells a heatmap draws: one rectangle per node, centred on it, with its colour.
///
/// Cells are listed row by row (`j` outer, `i` inner), like `values`. Edges lie halfway between
/// neighbouring nodes and half a spacing beyond the end nodes; `None` values give `color: None`.
///
/// # Errors
/// As [`color_range`].
pub fn heatmap_cells(data: &Heatmap) -> Result<Vec<Cell>> {
    let range = color_range(data)?;
    let xe = cell_edges(&data.x, lone_half_width(&data.y));
    let ye = cell_edges(&data.y, lone_half_width(&data.x));
    let nx = data.x.len();
    Ok(data
        .values
        .iter()
        .enumerate()
        .map(|(k, &value)| {
            let (i, j) = (k % nx, k / nx);
            Cell { i, j, x: [xe[i], xe[i + 1]], y: [ye[j], ye[j + 1]], value, color: value.map(|v| range.color(v)) }
        })
        .collect())
}

/// Draws a heatmap with a colour bar to `path` (PNG or SVG by extension) at `size` pixels.
///
/// Cells are rectangles centred on the nodes, coloured with viridis (van der Walt & Smith, 2015)
/// over [`color_range`]; unreachable nodes stay white. Layout after the workspace maps of the
/// fuzzy paper (Figs. 6, 8–10, 12–15): axes with units, the metric's name and unit above the
/// colour bar. Written atomically (temporary file, then rename).
///
/// # Errors
/// [`PlotError::UnknownExtension`], [`PlotError::Size`], [`PlotError::EmptyData`] (no nodes, no
/// value), [`PlotError::NonFinite`], [`PlotError::Invalid`] (lengths, node order, range),
/// [`PlotError::Io`], [`PlotError::Render`].
pub fn heatmap(data: &Heatmap, path: &Path, size: (u32, u32)) -> Result<()> {
    render(data, path, size)
}

impl Figure for Heatmap {
    fn validate(&self) -> Result<()> {
        color_range(self).map(|_| ())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, style: Style) -> Result<()> {
        let range = color_range(self)?;
        let cells = heatmap_cells(self)?;
        let area =
            if self.title.is_empty() { root.clone() } else { root.titled(&self.title, style.title()).rendered()? };
        let x0 = cells.first().map_or(0.0, |c| c.x[0]);
        let x1 = cells.last().map_or(1.0, |c| c.x[1]);
        let y0 = cells.first().map_or(0.0, |c| c.y[0]);
        let y1 = cells.last().map_or(1.0, |c| c.y[1]);
        let (w, h) = area.dim_in_pixel();
        let bar_width = style.ipx(150).min(w / 3);
        let (left, y_area, right) = (style.ipx(10), style.ipx(85), style.ipx(20));
        let (mut top, mut bottom) = (style.ipx(40), style.ipx(10));
        let x_area = style.ipx(70);
        let mut shift = 0;
        if self.equal_aspect {
            let pw = f64::from(w.saturating_sub(bar_width + left + y_area + right).max(1));
            let ph = f64::from(h.saturating_sub(top + bottom + x_area).max(1));
            let ppu = (pw / (x1 - x0)).min(ph / (y1 - y0));
            shift = ((pw - ppu * (x1 - x0)) / 2.0).floor() as u32;
            let extra_v = ((ph - ppu * (y1 - y0)) / 2.0).floor() as u32;
            top += extra_v;
            bottom += extra_v;
        }
        let (main, bar) = area.split_horizontally(w - bar_width - shift);
        let mut chart = ChartBuilder::on(&main)
            .margin_top(top)
            .margin_bottom(bottom)
            .margin_left(left + shift)
            .margin_right(right)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(x0..x1, y0..y1)
            .rendered()?;
        let (xs, ys) = (x1 - x0, y1 - y0);
        chart
            .configure_mesh()
            .disable_mesh()
            .set_all_tick_mark_size(style.ipx(5))
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(style.tick())
            .axis_desc_style(style.label())
            .x_labels(7)
            .y_labels(7)
            .x_label_formatter(&|v| linear_tick(*v, xs))
            .y_label_formatter(&|v| linear_tick(*v, ys))
            .draw()
            .rendered()?;
        chart
            .draw_series(cells.iter().filter_map(|c| {
                c.color.map(|col| Rectangle::new([(c.x[0], c.y[0]), (c.x[1], c.y[1])], RGBColor::from(col).filled()))
            }))
            .rendered()?;
        chart.draw_series(std::iter::once(Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))).rendered()?;

        draw_color_bar(&bar, &range, &self.value_label, style, top, bottom + x_area)
    }
}

/// The colour bar: a vertical strip of 256 slices in colour-position space with ticks at
/// [`ColorRange::ticks`], the metric label centred above it.
fn draw_color_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    range: &ColorRange,
    label: &str,
    style: Style,
    top: u32,
    bottom: u32,
) -> Result<()> {
    // Colour positions on an integer axis (plotters gives integer axes default formatting,
    // which key-point axes need); 10⁵ steps is far finer than a pixel.
    const STEPS: i32 = 100_000;
    let to_axis = |t: f64| (t * f64::from(STEPS)).round() as i32;
    let values = range.ticks();
    let ticks: Vec<i32> = values.iter().map(|&v| to_axis(range.position(v))).collect();
    let span = range.max - range.min;
    let labels: Vec<(i32, String)> = ticks
        .iter()
        .zip(&values)
        .map(|(&t, &v)| {
            let text = match range.scale {
                ColorScale::Linear => linear_tick(v, span),
                ColorScale::Log10 => log_tick(v),
            };
            (t, text)
        })
        .collect();
    let format = move |t: &i32| {
        labels.iter().min_by_key(|(k, _)| k.abs_diff(*t)).map(|(_, text)| text.clone()).unwrap_or_default()
    };
    let (w, _) = area.dim_in_pixel();
    let bar_px = style.ipx(28);
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_left(style.ipx(8))
        .margin_right(w.saturating_sub(style.ipx(8) + bar_px + style.ipx(100)))
        .set_label_area_size(LabelAreaPosition::Right, style.ipx(100))
        .build_cartesian_2d(0..1, (0..STEPS).with_key_points(ticks))
        .rendered()?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .set_all_tick_mark_size(style.ipx(5))
        .label_style(style.tick())
        .y_label_formatter(&format)
        .draw()
        .rendered()?;
    let n = 256;
    chart
        .draw_series((0..n).map(|k| {
            let (a, b) = (f64::from(k) / f64::from(n), f64::from(k + 1) / f64::from(n));
            let col = RGBColor::from(viridis(0.5 * (a + b)));
            Rectangle::new([(0, to_axis(a)), (1, to_axis(b))], col.filled())
        }))
        .rendered()?;
    chart.draw_series(std::iter::once(Rectangle::new([(0, 0), (1, STEPS)], BLACK.stroke_width(1)))).rendered()?;
    // Metric name and unit, centred over the strip.
    let (px0, py0) = chart.backend_coord(&(0, STEPS));
    let (px1, _) = chart.backend_coord(&(1, STEPS));
    let font = style.label().into_text_style(area);
    let font = font.pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Bottom,
    ));
    let (ox, oy) = area.get_base_pixel();
    area.draw_text(label, &font, (i32::midpoint(px0, px1) - ox, py0 - oy - style.ipx_i(10))).rendered()?;
    Ok(())
}
