//! Output format by file extension, size checks, and atomic writing of a drawn figure.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{PlotError, Result};
use crate::font;

/// Smallest accepted figure side in pixels: below this labels and margins no longer fit.
pub const MIN_SIDE: u32 = 200;
/// Largest accepted figure side in pixels.
pub const MAX_SIDE: u32 = 16384;

/// File format of a figure, chosen by the path's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Raster image (`.png`, any letter case).
    Png,
    /// Vector image (`.svg`, any letter case).
    Svg,
}

impl Format {
    /// The format named by `path`'s extension (`.png` or `.svg`, case-insensitive).
    ///
    /// # Errors
    /// [`PlotError::UnknownExtension`] for any other or a missing extension.
    pub fn from_path(path: &Path) -> Result<Self> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("png") => Ok(Self::Png),
            Some("svg") => Ok(Self::Svg),
            _ => Err(PlotError::UnknownExtension { path: path.to_path_buf() }),
        }
    }

    fn extension(self) -> &'static str {
        match self {
            Self::Png => "png",
            Self::Svg => "svg",
        }
    }
}

/// A figure that checks its data and draws itself on any plotters back end.
pub(crate) trait Figure {
    /// Checks the data once, before any file is touched.
    fn validate(&self) -> Result<()>;
    /// Draws on `root` (already white); `scale` is the text scale factor of [`Style`].
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, style: crate::style::Style) -> Result<()>;
}

/// Converts plotters' drawing errors into [`PlotError::Render`].
pub(crate) trait Rendered<T> {
    /// The value, or the drawing error as [`PlotError::Render`].
    fn rendered(self) -> Result<T>;
}

impl<T, E: std::error::Error + Send + Sync> Rendered<T> for std::result::Result<T, DrawingAreaErrorKind<E>> {
    fn rendered(self) -> Result<T> {
        self.map_err(|e| PlotError::Render(e.to_string()))
    }
}

/// Checks a requested figure size against [`MIN_SIDE`]..=[`MAX_SIDE`].
pub(crate) fn check_size(size: (u32, u32)) -> Result<()> {
    let ok = |s: u32| (MIN_SIDE..=MAX_SIDE).contains(&s);
    if ok(size.0) && ok(size.1) {
        Ok(())
    } else {
        Err(PlotError::Size { width: size.0, height: size.1, min: MIN_SIDE, max: MAX_SIDE })
    }
}

/// Validates, draws and writes `figure` to `path` atomically.
///
/// Order: format from the extension, size, data, fonts; then the figure is drawn into a temporary
/// file in the destination's directory (name `.<file>.<pid>-<n>.tmp.<ext>`) which is renamed onto
/// `path` only when complete, so readers never see a half-written figure and a failure leaves any
/// previous file untouched.
pub(crate) fn render(figure: &impl Figure, path: &Path, size: (u32, u32)) -> Result<()> {
    let format = Format::from_path(path)?;
    check_size(size)?;
    figure.validate()?;
    font::ensure_registered()?;
    let style = crate::style::Style::for_size(size);
    let tmp = temporary_sibling(path, format);
    let written = write_to(figure, &tmp, format, size, style);
    let result = written
        .and_then(|()| fs::rename(&tmp, path).map_err(|source| PlotError::Io { path: path.to_path_buf(), source }));
    if result.is_err() {
        // Best effort: the temporary may not exist (e.g. the directory is missing).
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn write_to(
    figure: &impl Figure,
    tmp: &Path,
    format: Format,
    size: (u32, u32),
    style: crate::style::Style,
) -> Result<()> {
    let io_err = |source| PlotError::Io { path: tmp.to_path_buf(), source };
    // Reserve the temporary name first: a missing or read-only directory becomes an I/O error
    // here, with its path, rather than an opaque encoder error later.
    fs::OpenOptions::new().write(true).create_new(true).open(tmp).map_err(io_err)?;
    match format {
        Format::Png => {
            let root = BitMapBackend::new(tmp, size).into_drawing_area();
            root.fill(&WHITE).rendered()?;
            figure.draw(&root, style)?;
            root.present().rendered()?;
        }
        Format::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                root.fill(&WHITE).rendered()?;
                figure.draw(&root, style)?;
                root.present().rendered()?;
            }
            fs::write(tmp, text).map_err(io_err)?;
        }
    }
    Ok(())
}

fn temporary_sibling(path: &Path, format: Format) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path.file_name().map_or_else(|| "figure".into(), |s| s.to_string_lossy().into_owned());
    let file = format!(".{name}.{}-{n}.tmp.{}", std::process::id(), format.extension());
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(file),
        _ => PathBuf::from(file),
    }
}
