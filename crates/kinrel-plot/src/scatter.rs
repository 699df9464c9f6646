//! End positions in three side-by-side planes xy, xz, yz (SOFM paper Figs. 7–9).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart::{Marker, below_title, draw_legend, legend_line, padded};
use crate::error::{PlotError, Result};
use crate::output::{Figure, Rendered, render};
use crate::style::{Style, linear_tick, series_color};

/// Sampled 3-D points (e.g. perturbed end-effector positions) and an optional nominal point.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScatterPlanes {
    /// Figure title (may be empty).
    pub title: String,
    /// Length unit for the axis labels, e.g. `"mm"` (labels read `x [mm]`, …).
    pub unit: String,
    /// The points `[x, y, z]` (finite).
    pub points: Vec<[f64; 3]>,
    /// The nominal point, marked with a cross.
    pub nominal: Option<[f64; 3]>,
    /// One scale for every axis of every panel (so clouds keep their true shape and the panels
    /// compare); when the spreads differ by more than 20× this is dropped as not sensible and
    /// each axis gets its own range.
    pub equal_aspect: bool,
}

/// Widest spread ratio between axes for which [`ScatterPlanes::equal_aspect`] is honoured.
const MAX_ASPECT_RATIO: f64 = 20.0;

impl ScatterPlanes {
    fn check(&self) -> Result<()> {
        if self.points.is_empty() {
            return Err(PlotError::EmptyData { what: "scatter points", hint: "give at least one point" });
        }
        for (index, p) in self.points.iter().enumerate() {
            if let Some(&value) = p.iter().find(|v| !v.is_finite()) {
                return Err(PlotError::NonFinite { what: "scatter points", index, value });
            }
        }
        if let Some(p) = self.nominal
            && let Some(&value) = p.iter().find(|v| !v.is_finite())
        {
            return Err(PlotError::NonFinite { what: "scatter nominal point", index: 0, value });
        }
        Ok(())
    }

    /// Per axis: (centre, half-width) of the data, nominal point included, padded by 8 %.
    fn extents(&self) -> [(f64, f64); 3] {
        let mut out = [(0.0, 0.0); 3];
        for (a, slot) in out.iter_mut().enumerate() {
            let values = self.points.iter().map(|p| p[a]).chain(self.nominal.map(|p| p[a]));
            let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
            let (lo, hi) = padded(lo, hi, 0.08, 0.5);
            *slot = (0.5 * (lo + hi), 0.5 * (hi - lo));
        }
        out
    }
}

/// Draws the points projected on the xy, xz and yz planes, side by side, to `path` (PNG or SVG);
/// SOFM paper Figs. 7–9. A wide size such as 1500×520 suits three panels. Written atomically.
///
/// # Errors
/// [`PlotError::EmptyData`] (no points), [`PlotError::NonFinite`], plus
/// [`PlotError::UnknownExtension`], [`PlotError::Size`], [`PlotError::Io`], [`PlotError::Render`].
pub fn scatter_planes(data: &ScatterPlanes, path: &Path, size: (u32, u32)) -> Result<()> {
    render(data, path, size)
}

impl Figure for ScatterPlanes {
    fn validate(&self) -> Result<()> {
        self.check()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, style: Style) -> Result<()> {
        self.check()?;
        let area = below_title(root, &self.title, style)?;
        let ext = self.extents();
        let (min_half, max_half) = ext.iter().fold((f64::INFINITY, 0.0f64), |(l, h), e| (l.min(e.1), h.max(e.1)));
        let (margin, x_area, y_area) = (style.ipx(12), style.ipx(60), style.ipx(85));
        let panels = area.split_evenly((1, 3));
        let (pw, ph) = panels[0].dim_in_pixel();
        let plot_w = f64::from(pw.saturating_sub(2 * margin + y_area).max(1));
        let plot_h = f64::from(ph.saturating_sub(2 * margin + x_area).max(1));
        let equal = (self.equal_aspect && max_half <= MAX_ASPECT_RATIO * min_half).then(|| {
            // One length per pixel everywhere. x is only horizontal, z only vertical, y is
            // horizontal (yz) and vertical (xy): the scale must fit each in its directions.
            let per_px =
                (2.0 * ext[0].1 / plot_w).max(2.0 * ext[1].1 / plot_w.min(plot_h)).max(2.0 * ext[2].1 / plot_h);
            (0.5 * per_px * plot_w, 0.5 * per_px * plot_h)
        });
        self.draw_panels(&panels, &ext, equal, style)
    }
}

impl ScatterPlanes {
    fn draw_panels<DB: DrawingBackend>(
        &self,
        panels: &[DrawingArea<DB, Shift>],
        ext: &[(f64, f64); 3],
        equal: Option<(f64, f64)>,
        style: Style,
    ) -> Result<()> {
        let (margin, x_area, y_area) = (style.ipx(12), style.ipx(60), style.ipx(85));
        let names = ["x", "y", "z"];
        let st = style;
        let color = series_color(0);
        let nominal_color = series_color(1);
        let r = style.ipx_i(2);
        for (k, ((a, b), panel)) in [(0usize, 1usize), (0, 2), (1, 2)].into_iter().zip(panels).enumerate() {
            let (ha, hb) = equal.unwrap_or((ext[a].1, ext[b].1));
            let (xa, xb) = (ext[a].0 - ha, ext[a].0 + ha);
            let (ya, yb) = (ext[b].0 - hb, ext[b].0 + hb);
            let mut chart = ChartBuilder::on(panel)
                .margin(margin)
                .x_label_area_size(x_area)
                .y_label_area_size(y_area)
                .build_cartesian_2d(xa..xb, ya..yb)
                .rendered()?;
            let (sx, sy) = (xb - xa, yb - ya);
            chart
                .configure_mesh()
                .light_line_style(WHITE)
                .bold_line_style(BLACK.mix(0.12))
                .set_all_tick_mark_size(style.ipx(5))
                .x_labels(5)
                .y_labels(6)
                .x_desc(format!("{} [{}]", names[a], self.unit))
                .y_desc(format!("{} [{}]", names[b], self.unit))
                .label_style(style.tick())
                .axis_desc_style(style.label())
                .x_label_formatter(&|v| linear_tick(*v, sx))
                .y_label_formatter(&|v| linear_tick(*v, sy))
                .draw()
                .rendered()?;
            chart
                .draw_series(self.points.iter().map(|p| Circle::new((p[a], p[b]), r, color.mix(0.35).filled())))
                .rendered()?
                .label(format!("samples (n = {})", self.points.len()))
                .legend(move |p| legend_line(p, color, Some(Marker::Circle), st, false));
            if let Some(p) = self.nominal {
                chart
                    .draw_series(std::iter::once(Marker::Cross.element((p[a], p[b]), style.ipx_i(8), nominal_color)))
                    .rendered()?
                    .label("nominal")
                    .legend(move |p| legend_line(p, nominal_color, Some(Marker::Cross), st, false));
            }
            if k == 0 {
                draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, style)?;
            }
        }
        Ok(())
    }
}
