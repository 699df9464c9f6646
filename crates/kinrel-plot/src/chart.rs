//! Shared drawing pieces of the line figures: legends, markers, dashed guide lines.

use plotters::coord::Shift;
use plotters::element::{ComposedElement, DashedPathElement};
use plotters::prelude::*;

use crate::error::Result;
use crate::output::Rendered;
use crate::style::Style;

/// Marker shapes, cycled per series so that series differ in shape as well as colour.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Marker {
    Circle,
    Square,
    Triangle,
    Cross,
    Diamond,
}

/// A legend sample: a (possibly dashed) line with a marker (possibly empty) in its middle.
pub(crate) type LegendSample<DB> =
    ComposedElement<(i32, i32), DB, DashedPathElement<std::vec::IntoIter<(i32, i32)>, u32>, Polygon<(i32, i32)>>;

/// A marker: filled outline polygon plus its edge, in pixel offsets around a data point `C`.
pub(crate) type MarkerElement<C, DB> = ComposedElement<C, DB, Polygon<(i32, i32)>, PathElement<(i32, i32)>>;

/// A legend sample for filled regions: fill and edge rectangles.
pub(crate) type LegendBox<DB> = ComposedElement<(i32, i32), DB, Rectangle<(i32, i32)>, Rectangle<(i32, i32)>>;

impl Marker {
    /// The `i`-th marker of the cycle.
    pub fn nth(i: usize) -> Self {
        [Self::Circle, Self::Square, Self::Triangle, Self::Cross, Self::Diamond][i % 5]
    }

    /// Outline of the marker around (0, 0) with radius `r` px, as one polygon (so that every
    /// marker has the same element type).
    fn vertices(self, r: i32) -> Vec<(i32, i32)> {
        let rf = f64::from(r);
        let ring = |n: u32, phase: f64, radius: f64| -> Vec<(i32, i32)> {
            (0..n)
                .map(|k| {
                    let a = phase + std::f64::consts::TAU * f64::from(k) / f64::from(n);
                    ((radius * a.cos()).round() as i32, (radius * a.sin()).round() as i32)
                })
                .collect()
        };
        match self {
            Self::Circle => ring(16, 0.0, rf),
            Self::Square => vec![(-r, -r), (r, -r), (r, r), (-r, r)],
            Self::Triangle => ring(3, -std::f64::consts::FRAC_PI_2, rf * 1.3),
            Self::Diamond => ring(4, 0.0, rf * 1.3),
            Self::Cross => {
                // An X of two bars of half-width w.
                let (l, w) = (rf * 1.2, (rf * 0.3).max(1.0));
                let c = std::f64::consts::FRAC_1_SQRT_2;
                let arm = |x: f64, y: f64| (((x - y) * c).round() as i32, ((x + y) * c).round() as i32);
                vec![
                    arm(-w, -l),
                    arm(w, -l),
                    arm(w, -w),
                    arm(l, -w),
                    arm(l, w),
                    arm(w, w),
                    arm(w, l),
                    arm(-w, l),
                    arm(-w, w),
                    arm(-l, w),
                    arm(-l, -w),
                    arm(-w, -w),
                ]
            }
        }
    }

    /// The filled marker at `at`, radius `r` px, with a thin outline of the same colour.
    pub fn element<DB: DrawingBackend, C>(self, at: C, r: i32, color: RGBColor) -> MarkerElement<C, DB> {
        let v = self.vertices(r);
        let mut outline = v.clone();
        outline.push(v[0]);
        EmptyElement::at(at) + Polygon::new(v, color.filled()) + PathElement::new(outline, color.stroke_width(1))
    }
}

/// A horizontal legend sample: a line segment, with the marker in its middle when given.
pub(crate) fn legend_line<DB: DrawingBackend>(
    (x, y): (i32, i32),
    color: RGBColor,
    marker: Option<Marker>,
    style: Style,
    dashed: bool,
) -> LegendSample<DB> {
    let len = style.ipx_i(28);
    let width = style.line_width();
    let (dash, gap) = if dashed { (style.ipx(6), style.ipx(4)) } else { (style.ipx(28), 0) };
    let shape = marker.map_or_else(
        || vec![(len / 2, 0)],
        |m| m.vertices(style.ipx_i(5)).into_iter().map(|(a, b)| (a + len / 2, b)).collect(),
    );
    EmptyElement::at((x, y))
        + DashedPathElement::new(vec![(0, 0), (len, 0)], dash, gap, color.stroke_width(width))
        + Polygon::new(shape, color.filled())
}

/// A legend sample for a filled region (histogram bars).
pub(crate) fn legend_box<DB: DrawingBackend>(
    (x, y): (i32, i32),
    fill: RGBAColor,
    edge: RGBColor,
    style: Style,
) -> LegendBox<DB> {
    let len = style.ipx_i(28);
    let h = style.ipx_i(7);
    EmptyElement::at((x, y))
        + Rectangle::new([(0, -h), (len, h)], fill.filled())
        + Rectangle::new([(0, -h), (len, h)], edge.stroke_width(1))
}

/// Draws the series labels of `chart` in a framed white box at `position`.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    style: Style,
) -> Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(style.legend())
        .legend_area_size(style.ipx(40))
        .margin(style.ipx(12))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.stroke_width(1))
        .draw()
        .rendered()
}

/// The area below the figure title (or all of `root` for an empty title).
pub(crate) fn below_title<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    style: Style,
) -> Result<DrawingArea<DB, Shift>> {
    if title.is_empty() { Ok(root.clone()) } else { root.titled(title, style.title()).rendered() }
}

/// `[lo, hi]` widened by `pad` × its length on both sides (a zero-length range by ±`fallback`).
pub(crate) fn padded(lo: f64, hi: f64, pad: f64, fallback: f64) -> (f64, f64) {
    let d = hi - lo;
    if d > 0.0 {
        (lo - pad * d, hi + pad * d)
    } else {
        let f = if lo == 0.0 { fallback } else { fallback * lo.abs() };
        (lo - f, hi + f)
    }
}
