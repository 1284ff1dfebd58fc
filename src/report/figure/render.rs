//! Rendering one figure description to both a PNG and an SVG file.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::FigureError;

/// Result of drawing onto a backend `DB`.
pub(super) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A figure that can draw itself onto any plotters backend.
pub(super) trait Draw {
    /// Draws the whole figure onto `root`, which is already filled white.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Draws `figure` at `size` pixels and writes `<stem>.png` and `<stem>.svg`.
pub(super) fn render_both(
    stem: &Path,
    size: (u32, u32),
    figure: &impl Draw,
) -> Result<(), FigureError> {
    if size.0 < 100 || size.1 < 100 {
        return Err(FigureError::Invalid {
            reason: format!("canvas {}×{} px is too small (min 100×100)", size.0, size.1),
        });
    }
    let png_path = with_suffix(stem, "png");
    let png = render_png(&png_path, size, figure)?;
    write_file(&png_path, &png)?;

    let svg_path = with_suffix(stem, "svg");
    let svg = render_svg(&svg_path, size, figure)?;
    write_file(&svg_path, svg.as_bytes())
}

/// `stem` with `.ext` appended (not replacing any dot already in the file name).
fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut name = OsString::from(stem.as_os_str());
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}

/// Both backends draw on integer pixel coordinates and the bitmap one without
/// anti-aliasing, so figures are drawn this many times larger than asked: the PNG is
/// box-filtered down (anti-aliasing lines and markers) and the SVG keeps the large
/// coordinates behind a `viewBox` at the asked size (smooth curves).
const OVERSAMPLE: u32 = 3;

fn render_png(path: &Path, size: (u32, u32), figure: &impl Draw) -> Result<Vec<u8>, FigureError> {
    let big = (size.0 * OVERSAMPLE, size.1 * OVERSAMPLE);
    let mut pixels = vec![255u8; big.0 as usize * big.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, big).into_drawing_area();
        draw_on(path, &root, figure)?;
    }
    let pixels = downsample(&pixels, size, OVERSAMPLE as usize);
    let mut encoded = Vec::new();
    let mut encoder = png::Encoder::new(&mut encoded, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder
        .write_header()
        .and_then(|mut writer| {
            writer.write_image_data(&pixels)?;
            writer.finish()
        })
        .map_err(|e| render_error(path, e))?;
    Ok(encoded)
}

/// Averages each `factor`×`factor` block of the RGB image `big` into one pixel of an
/// image of `size`.
fn downsample(big: &[u8], size: (u32, u32), factor: usize) -> Vec<u8> {
    let (w, h) = (size.0 as usize, size.1 as usize);
    let big_row = w * factor * 3;
    let mut out = vec![0u8; w * h * 3];
    let area = (factor * factor) as u32;
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let sum: u32 = (0..factor)
                    .flat_map(|dy| (0..factor).map(move |dx| (dy, dx)))
                    .map(|(dy, dx)| {
                        u32::from(big[(y * factor + dy) * big_row + (x * factor + dx) * 3 + c])
                    })
                    .sum();
                out[(y * w + x) * 3 + c] = ((sum + area / 2) / area) as u8;
            }
        }
    }
    out
}

fn render_svg(path: &Path, size: (u32, u32), figure: &impl Draw) -> Result<String, FigureError> {
    let big = (size.0 * OVERSAMPLE, size.1 * OVERSAMPLE);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, big).into_drawing_area();
        draw_on(path, &root, figure)?;
    }
    // Show the oversampled drawing at the asked size; the viewBox keeps its coordinates.
    let drawn = format!("<svg width=\"{}\" height=\"{}\" ", big.0, big.1);
    let shown = format!("<svg width=\"{}\" height=\"{}\" ", size.0, size.1);
    match svg.strip_prefix(&drawn) {
        Some(rest) => Ok(shown + rest),
        None => Err(render_error(path, "unexpected SVG header from plotters")),
    }
}

fn draw_on<DB: DrawingBackend>(
    path: &Path,
    root: &DrawingArea<DB, Shift>,
    figure: &impl Draw,
) -> Result<(), FigureError> {
    root.fill(&WHITE)
        .and_then(|()| figure.draw(root))
        .and_then(|()| root.present())
        .map_err(|e| render_error(path, e))
}

fn render_error(path: &Path, error: impl std::fmt::Display) -> FigureError {
    FigureError::Render {
        path: path.to_path_buf(),
        message: error.to_string(),
    }
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), FigureError> {
    std::fs::write(path, bytes).map_err(|source| FigureError::Io {
        path: path.to_path_buf(),
        source,
    })
}
