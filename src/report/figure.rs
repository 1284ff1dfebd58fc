//! Publication-quality figures (PNG and SVG) drawn from plain data.
//!
//! Every drawing function takes an output path *stem* and writes both `<stem>.png`
//! and `<stem>.svg` (the extension is appended, so a stem such as `fig.v2` is kept
//! whole). The inputs are plain structs of numbers and strings with no dependence on
//! the rest of the crate, so callers convert their own results into them.
//!
//! | function | figure |
//! | --- | --- |
//! | [`trajectory_xy`] | x–y projection of a multi-leg trajectory with planet orbits; sail arcs coloured by cone angle with push arrows ([`SailLayer`]) |
//! | [`radius_vs_time`] | heliocentric distance against time, one curve per leg |
//! | [`heatmap`] | a value over a 2-D parameter grid with a colour bar, infeasible cells marked |
//! | [`line_plot`] | general multi-series y(x) plot, optionally with a log y axis |
//!
//! Sizes are in pixels (at least 100 × 100); the SVG has the same displayed size.
//! Fonts, line widths and marker sizes scale with the smaller side of the canvas
//! (reference 600 px), so a larger canvas gives a sharper raster of the same figure.
//! Rasters are drawn 3× oversized and box-filtered down (plotters' bitmap backend does
//! not anti-alias); SVGs keep the 3× coordinates behind their `viewBox`. Text uses the
//! system `sans-serif` font through fontconfig (DejaVu Sans on Debian), which must
//! cover the characters used (DejaVu has Greek, "∞", "Δ", "−").

mod colorbar;
mod colormap;
mod heatmap;
mod legend;
mod line;
mod radius;
mod render;
mod sail;
mod style;
mod trajectory;

use std::path::PathBuf;

pub use heatmap::{heatmap, CellFormat, HeatmapAxis, HeatmapFigure};
pub use line::{line_plot, LinePlotFigure, Series};
pub use radius::{radius_vs_time, RadiusFigure};
pub use sail::{SailLayer, SailSegment};
pub use trajectory::{trajectory_xy, TrajectoryFigure};

/// A named open or closed curve of `[x, y]` points.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedCurve {
    /// Name shown in the legend (e.g. "Earth").
    pub name: String,
    /// Points in plot units; a planet orbit is drawn closed (last point joined to the first).
    pub points: Vec<[f64; 2]>,
}

/// A labelled point, e.g. an encounter ("E0", "M1") or an impulse.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Text drawn next to the marker; may be empty.
    pub label: String,
    /// Position `[x, y]` in plot units.
    pub position: [f64; 2],
}

/// A named constant value, e.g. a planet's orbit radius drawn as a horizontal line.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedValue {
    /// Label drawn next to the line (e.g. "Mars").
    pub name: String,
    /// The value in plot units.
    pub value: f64,
}

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The input has nothing to draw where something is required.
    #[error("empty input: {what}")]
    Empty {
        /// What is empty.
        what: String,
    },
    /// Array sizes do not agree.
    #[error("dimension mismatch: {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which array.
        what: String,
        /// Required length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A NaN or infinite number where a finite one is required.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where the value was found.
        what: String,
    },
    /// Input that is finite and of the right size but still unusable.
    #[error("invalid input: {reason}")]
    Invalid {
        /// What is wrong.
        reason: String,
    },
    /// Writing an output file failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The drawing backend or the PNG encoder failed.
    #[error("cannot render {}: {message}", path.display())]
    Render {
        /// The file being rendered.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// Checks that every coordinate of `points` is finite.
fn check_points(what: &str, points: &[[f64; 2]]) -> Result<(), FigureError> {
    match points
        .iter()
        .position(|p| !p[0].is_finite() || !p[1].is_finite())
    {
        Some(i) => Err(FigureError::NonFinite {
            what: format!("{what}, point {i}"),
        }),
        None => Ok(()),
    }
}

/// Checks that `points` is finite and has at least `min` points.
fn check_polyline(what: &str, points: &[[f64; 2]], min: usize) -> Result<(), FigureError> {
    if points.len() < min {
        return Err(FigureError::Invalid {
            reason: format!("{what} has {} points, needs at least {min}", points.len()),
        });
    }
    check_points(what, points)
}

/// Checks that every marker position is finite.
fn check_markers(what: &str, markers: &[Marker]) -> Result<(), FigureError> {
    match markers
        .iter()
        .find(|m| !m.position[0].is_finite() || !m.position[1].is_finite())
    {
        Some(m) => Err(FigureError::NonFinite {
            what: format!("{what} marker \"{}\"", m.label),
        }),
        None => Ok(()),
    }
}
