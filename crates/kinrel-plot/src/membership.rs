//! Membership function μ(e) of a fuzzy error with the failure possibility α_f (fuzzy paper
//! §3.3, Eqs. 15–17, Figs. 3 and 7a).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart::{Marker, below_title, draw_legend, legend_line, padded};
use crate::error::{PlotError, Result, invalid};
use crate::output::{Figure, Rendered, render};
use crate::style::{Style, linear_tick, series_color};

/// The α-cuts of a fuzzy error and the allowed error e_max.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Membership {
    /// Figure title (may be empty).
    pub title: String,
    /// Error axis description with unit, e.g. `"e [mm]"`.
    pub error_label: String,
    /// α-cuts `[α, e_left(α), e_right(α)]`, any order; α ∈ [0, 1], one cut at α = 0 (the
    /// support, needed by Eq. 17), e_left ≤ e_right (up to rounding, 1e-9 relative), cuts nested (a higher α lies inside).
    pub cuts: Vec<[f64; 3]>,
    /// Allowed error e_max (same unit as the cuts).
    pub e_max: f64,
    /// The exact failure possibility α_f = sup{α : e_right(α) > e_max} if known (e.g. from a
    /// bisection on the model); `None` = interpolated from the cuts by [`membership_crossings`].
    pub alpha_f: Option<f64>,
}

/// Where the membership figure marks the failure possibility.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossings {
    /// e_right at α = 0: the largest error of the support, e_α0.
    pub e_alpha0: f64,
    /// α_f of Eq. 17: `(e_α0 − e_max)/e_α0` if e_α0 > e_max, else 0 — where the straight line
    /// from (e_α0, 0) to (0, 1) crosses e = e_max.
    pub alpha_f_linear: f64,
    /// Exact α_f: the given one, else where the right branch (linear between cuts) crosses
    /// e_max (0 when e_α0 ≤ e_max; the highest cut's α when even that cut exceeds e_max).
    pub alpha_f: f64,
}

impl Membership {
    /// The cuts sorted by ascending α, after checking them.
    fn sorted_cuts(&self) -> Result<Vec<[f64; 3]>> {
        if self.cuts.is_empty() {
            return Err(PlotError::EmptyData {
                what: "membership cuts", hint: "give the α-cuts [α, e_left, e_right]"
            });
        }
        for (k, c) in self.cuts.iter().enumerate() {
            if let Some(&value) = c.iter().find(|v| !v.is_finite()) {
                return Err(PlotError::NonFinite { what: "membership cuts", index: k, value });
            }
            if !(0.0..=1.0).contains(&c[0]) {
                return Err(invalid("membership cuts", format!("cut {k} has α = {}, outside [0, 1]", c[0])));
            }
            if c[1] > c[2] + 1e-9 * c[2].abs().max(c[1].abs()) {
                return Err(invalid(
                    "membership cuts",
                    format!("cut {k} has e_left = {} > e_right = {}; give [α, e_left, e_right]", c[1], c[2]),
                ));
            }
        }
        if !self.e_max.is_finite() {
            return Err(PlotError::NonFinite { what: "membership e_max", index: 0, value: self.e_max });
        }
        if let Some(a) = self.alpha_f
            && !(a.is_finite() && (0.0..=1.0).contains(&a))
        {
            return Err(invalid("membership alpha_f", format!("{a} must lie in [0, 1], or be None")));
        }
        let mut cuts = self.cuts.clone();
        cuts.sort_by(|a, b| a[0].total_cmp(&b[0]));
        if cuts[0][0] != 0.0 {
            return Err(invalid(
                "membership cuts",
                format!("the lowest cut has α = {}; include the support (α = 0), which Eq. 17 needs", cuts[0][0]),
            ));
        }
        if let Some(w) = cuts.windows(2).find(|w| w[1][0] == w[0][0]) {
            return Err(invalid("membership cuts", format!("two cuts at α = {}; give each α once", w[0][0])));
        }
        if let Some(w) = cuts
            .windows(2)
            .find(|w| w[1][1] < w[0][1] - 1e-12 * w[0][1].abs() || w[1][2] > w[0][2] + 1e-12 * w[0][2].abs())
        {
            return Err(invalid(
                "membership cuts",
                format!("the cut at α = {} is not inside the cut at α = {}; α-cuts must be nested", w[1][0], w[0][0]),
            ));
        }
        if cuts[0][2] <= 0.0 {
            return Err(invalid("membership cuts", "e_right at α = 0 must be > 0 for the Eq. 17 line"));
        }
        Ok(cuts)
    }
}

/// The failure possibilities marked in the figure (fuzzy paper Eq. 17 and its exact form).
///
/// `alpha_f_linear` is Eq. 17, `(e_α0 − e_max)/e_α0` for e_α0 > e_max and 0 otherwise; the
/// exact `alpha_f` is the given value or, failing that, sup{α : e_right(α) > e_max} with
/// e_right linear between the cuts (right branches are monotone since cuts are nested).
///
/// # Errors
/// [`PlotError::EmptyData`] without cuts; [`PlotError::NonFinite`]; [`PlotError::Invalid`] for
/// α outside [0, 1], e_left > e_right, no cut at α = 0, repeated α, cuts not nested, e_α0 ≤ 0.
pub fn membership_crossings(data: &Membership) -> Result<Crossings> {
    let cuts = data.sorted_cuts()?;
    let e_alpha0 = cuts[0][2];
    let alpha_f_linear = if e_alpha0 > data.e_max { (e_alpha0 - data.e_max) / e_alpha0 } else { 0.0 };
    let alpha_f = data.alpha_f.unwrap_or_else(|| {
        if e_alpha0 <= data.e_max {
            return 0.0;
        }
        let top = cuts[cuts.len() - 1];
        if top[2] > data.e_max {
            return top[0];
        }
        cuts.windows(2)
            .find(|w| w[0][2] > data.e_max && w[1][2] <= data.e_max)
            .map_or(0.0, |w| w[0][0] + (w[0][2] - data.e_max) / (w[0][2] - w[1][2]) * (w[1][0] - w[0][0]))
    });
    Ok(Crossings { e_alpha0, alpha_f_linear, alpha_f })
}

/// Draws the membership function μ(e), the allowed error and α_f to `path` (PNG or SVG).
///
/// The fuzzy number's outline (left branch e_left(α) up, right branch e_right(α) down, α on the
/// vertical axis; fuzzy paper §3.3, Eq. 15, Figs. 3, 7a), a vertical line at e_max, the Eq. 17
/// line from (e_α0, 0) to (0, 1), and both crossings with e_max marked (exact α_f and the
/// Eq. 17 value), with a legend. Written atomically.
///
/// # Errors
/// As [`membership_crossings`], plus [`PlotError::UnknownExtension`], [`PlotError::Size`],
/// [`PlotError::Io`], [`PlotError::Render`].
pub fn membership(data: &Membership, path: &Path, size: (u32, u32)) -> Result<()> {
    render(data, path, size)
}

impl Figure for Membership {
    fn validate(&self) -> Result<()> {
        membership_crossings(self).map(|_| ())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, style: Style) -> Result<()> {
        let cuts = self.sorted_cuts()?;
        let cross = membership_crossings(self)?;
        let st = style;
        let area = below_title(root, &self.title, style)?;
        let e_lo = cuts[0][1].min(0.0);
        let e_hi = cross.e_alpha0.max(self.e_max);
        let (x0, x1) = padded(e_lo, e_hi, 0.06, 1.0);
        let x0 = if e_lo >= 0.0 { 0.0 } else { x0 };
        let mut chart = ChartBuilder::on(&area)
            .margin(style.ipx(15))
            .margin_right(style.ipx(25))
            .x_label_area_size(style.ipx(60))
            .y_label_area_size(style.ipx(75))
            .build_cartesian_2d(x0..x1, 0.0..1.08)
            .rendered()?;
        let span = x1 - x0;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(BLACK.mix(0.12))
            .x_desc(&self.error_label)
            .y_desc("membership μ(e) = α")
            .label_style(style.tick())
            .axis_desc_style(style.label())
            .x_label_formatter(&|v| linear_tick(*v, span))
            .y_label_formatter(&|v| linear_tick(*v, 1.0))
            .draw()
            .rendered()?;
        let w = style.line_width();
        let outline_color = series_color(0);
        let outline: Vec<(f64, f64)> =
            cuts.iter().map(|c| (c[1], c[0])).chain(cuts.iter().rev().map(|c| (c[2], c[0]))).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(outline.clone(), outline_color.mix(0.12).filled())))
            .rendered()?;
        chart
            .draw_series(LineSeries::new(outline, outline_color.stroke_width(w + 1)))
            .rendered()?
            .label("μ(e) from the α-cuts")
            .legend(move |p| legend_line(p, outline_color, None, st, false));

        let line_color = series_color(1);
        chart
            .draw_series(DashedLineSeries::new(
                [(cross.e_alpha0, 0.0), (0.0, 1.0)],
                style.ipx(10),
                style.ipx(6),
                line_color.stroke_width(w),
            ))
            .rendered()?
            .label("linear membership (Eq. 17)")
            .legend(move |p| legend_line(p, line_color, None, st, true));

        let e_color = RGBColor(0, 0, 0);
        chart
            .draw_series(LineSeries::new([(self.e_max, 0.0), (self.e_max, 1.08)], e_color.stroke_width(w)))
            .rendered()?
            .label(format!("e_max = {}", short(self.e_max)))
            .legend(move |p| legend_line(p, e_color, None, st, false));

        let r = style.ipx_i(6);
        for (alpha, color, marker, name) in [
            (cross.alpha_f, series_color(2), Marker::Circle, "α_f"),
            (cross.alpha_f_linear, line_color, Marker::Square, "α_f (Eq. 17)"),
        ] {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, alpha), (self.e_max, alpha)],
                    style.ipx(4),
                    style.ipx(4),
                    color.stroke_width(1),
                ))
                .rendered()?;
            chart
                .draw_series(std::iter::once(marker.element((self.e_max, alpha), r, color)))
                .rendered()?
                .label(format!("{name} = {alpha:.4}"))
                .legend(move |p| legend_line(p, color, Some(marker), st, false));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight, style)
    }
}

/// A number in at most four significant digits, for legends.
fn short(v: f64) -> String {
    if v != 0.0 && !(1e-3..1e5).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}
