//! Shared look of all figures: text sizes scaled with the figure, the series palette, markers,
//! and tick-label formatting.

use plotters::style::{FontDesc, FontStyle, IntoFont, RGBColor};

use crate::font::FAMILY;

/// Text sizes and line widths for one figure size.
///
/// At 800×600 px: title 24 px, axis labels 20 px, tick labels 18 px, legend 17 px (all ≥ 14 px).
/// Other sizes scale with √(area / 800·600), clamped to [0.75, 4].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Style {
    /// Text scale factor relative to 800×600.
    pub scale: f64,
}

impl Style {
    /// The style of a figure of `size` pixels.
    pub fn for_size(size: (u32, u32)) -> Self {
        let area = f64::from(size.0) * f64::from(size.1);
        Self { scale: (area / (800.0 * 600.0)).sqrt().clamp(0.75, 4.0) }
    }

    /// `px` at 800×600, scaled.
    pub fn px(self, px: f64) -> f64 {
        px * self.scale
    }

    /// `px` at 800×600, scaled and rounded to whole pixels (for layout sizes).
    pub fn ipx(self, px: u32) -> u32 {
        self.px(f64::from(px)).round() as u32
    }

    /// `px` at 800×600, scaled and rounded, as a signed pixel offset.
    pub fn ipx_i(self, px: u32) -> i32 {
        i32::try_from(self.ipx(px)).unwrap_or(i32::MAX)
    }

    /// Figure title font (bold).
    pub fn title(self) -> FontDesc<'static> {
        (FAMILY, self.px(24.0)).into_font().style(FontStyle::Bold)
    }

    /// Axis description font.
    pub fn label(self) -> FontDesc<'static> {
        (FAMILY, self.px(20.0)).into_font()
    }

    /// Tick label font.
    pub fn tick(self) -> FontDesc<'static> {
        (FAMILY, self.px(18.0)).into_font()
    }

    /// Legend font.
    pub fn legend(self) -> FontDesc<'static> {
        (FAMILY, self.px(17.0)).into_font()
    }

    /// Width of data lines in pixels.
    pub fn line_width(self) -> u32 {
        self.ipx(2).max(1)
    }
}

/// Colours for named series: the Okabe–Ito palette (Okabe & Ito, 2008), colour-blind safe,
/// without its yellow (too light on white).
pub(crate) const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(0, 0, 0),       // black
];

/// Colour of the `i`-th series (cycles through [`PALETTE`]).
pub(crate) fn series_color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Formats a linear-axis tick `v` for an axis whose visible span is `span`.
///
/// Plain decimals with just enough digits to tell neighbouring ticks apart when the magnitudes
/// are moderate; scientific notation (`1.5e-6`) for very small or very large numbers.
pub(crate) fn linear_tick(v: f64, span: f64) -> String {
    if v == 0.0 || v.abs() < 1e-9 * span.abs() {
        return "0".into();
    }
    let big = v.abs().max(span.abs());
    if !(1e-3..1e5).contains(&big) {
        let digits = if span > 0.0 { ((big / (span / 20.0)).log10().ceil().max(0.0) as usize).min(6) } else { 2 };
        return trim_exponent(&format!("{v:.digits$e}"));
    }
    // Ticks are never closer than ~span/20: that many decimals separate them; trailing zeros
    // are dropped so that 0.25 and 0.5 both read naturally.
    let step = span / 20.0;
    let decimals = if step > 0.0 { ((-step.log10().floor()).max(0.0) as usize).min(12) } else { 3 };
    let s = format!("{v:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// Formats a log-axis tick as a power of ten with Unicode superscripts (`10⁻³`) when `v` is an
/// exact decade, else in short scientific notation.
pub(crate) fn log_tick(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return String::new();
    }
    let e = v.log10();
    if (e - e.round()).abs() < 1e-9 {
        let e = e.round() as i64;
        return match e {
            0 => "1".into(),
            1 => "10".into(),
            _ => format!("10{}", superscript(e)),
        };
    }
    trim_exponent(&format!("{v:.1e}"))
}

fn superscript(e: i64) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for c in e.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// `1.50e-6` → `1.5e-6`, `2.00e3` → `2e3`.
fn trim_exponent(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        _ => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: hand-written expected strings for the formatting rules above.
    #[test]
    fn tick_labels() {
        assert_eq!(linear_tick(0.25, 1.0), "0.25");
        assert_eq!(linear_tick(0.5, 1.0), "0.5");
        assert_eq!(linear_tick(0.0, 1.0), "0");
        assert_eq!(linear_tick(2.5, 10.0), "2.5");
        assert_eq!(linear_tick(40.0, 100.0), "40");
        assert_eq!(linear_tick(0.012, 0.02), "0.012");
        assert_eq!(linear_tick(1.5e-6, 1e-6), "1.5e-6");
        assert_eq!(log_tick(1e-3), "10⁻³");
        assert_eq!(log_tick(1.0), "1");
        assert_eq!(log_tick(100.0), "10²");
        assert_eq!(log_tick(0.5), "5e-1");
    }
}
