//! The embedded DejaVu Sans fonts, registered once with plotters' `ab_glyph` text back end.
//!
//! Embedding the fonts keeps figure rendering free of system font libraries (no fontconfig):
//! the same bytes are used on every machine, so text metrics and layout are reproducible.
//! Licence: `assets/LICENSE-DejaVu.txt` (Bitstream Vera / Arev licence).

use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::error::{PlotError, Result};

/// DejaVu Sans 2.37, regular weight.
static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
/// DejaVu Sans 2.37, bold weight.
static DEJAVU_SANS_BOLD: &[u8] = include_bytes!("../assets/DejaVuSans-Bold.ttf");

/// Font family name every figure uses; registered to the embedded DejaVu Sans.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the embedded fonts under [`FAMILY`] (once per process; later calls are free).
pub(crate) fn ensure_registered() -> Result<()> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            for (name, style, bytes) in [
                (FAMILY, FontStyle::Normal, DEJAVU_SANS),
                (FAMILY, FontStyle::Bold, DEJAVU_SANS_BOLD),
                ("DejaVu Sans", FontStyle::Normal, DEJAVU_SANS),
                ("DejaVu Sans", FontStyle::Bold, DEJAVU_SANS_BOLD),
            ] {
                plotters::style::register_font(name, style, bytes)
                    .map_err(|_| format!("the embedded font for {name:?} ({}) does not parse", style.as_str()))?;
            }
            Ok(())
        })
        .clone()
        .map_err(PlotError::Render)
}
