//! A value over a two-parameter grid, coloured by viridis, with a colour bar; every grid
//! value ticked at its cell's centre, missing cells crossed and explained under the plot.

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::colorbar::ColorBar;
use super::colormap::{viridis, wants_dark_text};
use super::render::{render_both, Draw, DrawResult};
use super::style::{
    axis_label, draw_frame, nice_ticks, style_mesh, titled, with_minus_sign, Layout, Theme,
    TICKS_PER_AXIS,
};
use super::FigureError;

/// One axis of a [`HeatmapFigure`]: the grid values and how the axis is labelled.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatmapAxis {
    /// Quantity, e.g. "v∞ upper Earth".
    pub name: String,
    /// Unit, e.g. "km/s"; the axis reads "name (unit)", or just "name" if empty.
    pub unit: String,
    /// Grid values at the cell centres, strictly increasing; need not be evenly spaced
    /// (cell edges lie halfway between neighbours).
    pub values: Vec<f64>,
}

impl HeatmapAxis {
    fn description(&self) -> String {
        axis_label(&self.name, &self.unit)
    }

    /// The grid values to tick, each with its label: every value, or every k-th so that at
    /// most [`MAX_GRID_TICKS`] remain; labels with the fewest decimals (at most 3) that show
    /// every value exactly, the same for all.
    fn ticks(&self) -> Vec<(f64, String)> {
        let exact = |d: usize| {
            let scale = 10f64.powi(d as i32);
            self.values
                .iter()
                .all(|v| ((v * scale).round() - v * scale).abs() < 1e-6)
        };
        let decimals = (0..3).find(|&d| exact(d)).unwrap_or(3);
        let every = self.values.len().div_ceil(MAX_GRID_TICKS);
        (self.values.iter().step_by(every))
            .map(|&v| (v, with_minus_sign(format!("{v:.decimals$}"))))
            .collect()
    }

    /// Cell edges: midpoints between neighbours, mirrored at both ends.
    fn edges(&self) -> Vec<f64> {
        let v = &self.values;
        if v.len() == 1 {
            let half = 0.5 * v[0].abs().max(1.0);
            return vec![v[0] - half, v[0] + half];
        }
        let n = v.len();
        std::iter::once(v[0] - 0.5 * (v[1] - v[0]))
            .chain(v.windows(2).map(|w| 0.5 * (w[0] + w[1])))
            .chain(std::iter::once(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2])))
            .collect()
    }

    fn validate(&self, which: &str) -> Result<(), FigureError> {
        if self.values.is_empty() {
            return Err(FigureError::Empty {
                what: format!("heatmap {which} axis \"{}\" has no values", self.name),
            });
        }
        if self.values.iter().any(|v| !v.is_finite()) {
            return Err(FigureError::NonFinite {
                what: format!("heatmap {which} axis \"{}\"", self.name),
            });
        }
        if self.values.windows(2).any(|w| w[1] <= w[0]) {
            return Err(FigureError::Invalid {
                reason: format!(
                    "heatmap {which} axis \"{}\" values are not strictly increasing",
                    self.name
                ),
            });
        }
        Ok(())
    }
}

/// How cell values are printed inside the cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellFormat {
    /// Fixed point with this many decimals, e.g. `Fixed(3)` → "0.042".
    Fixed(usize),
    /// Scientific with this many decimals in the mantissa, e.g. `Scientific(1)` → "4.2e-2".
    Scientific(usize),
}

impl CellFormat {
    fn format(self, v: f64) -> String {
        match self {
            Self::Fixed(d) => format!("{v:.d$}"),
            Self::Scientific(d) => format!("{v:.d$e}"),
        }
    }
}

/// Input of [`heatmap`].
#[derive(Debug, Clone, PartialEq)]
pub struct HeatmapFigure {
    /// Title above the plot; empty for none.
    pub title: String,
    /// Canvas size in pixels (width, height).
    pub size: (u32, u32),
    /// Horizontal axis (columns).
    pub x: HeatmapAxis,
    /// Vertical axis (rows).
    pub y: HeatmapAxis,
    /// Cell values, row-major: `values[j][i]` is at `(x.values[i], y.values[j])`.
    /// `None` marks a failed or infeasible cell, drawn grey with a cross.
    pub values: Vec<Vec<Option<f64>>>,
    /// Colour bar label, e.g. "β".
    pub colorbar_label: String,
    /// Value range mapped onto the colormap; `None` for the range of the finite cells.
    pub value_range: Option<(f64, f64)>,
    /// Print each cell's value inside it, in this format; `None` for no annotation.
    pub annotate: Option<CellFormat>,
    /// Legend text for the grey crossed cells, e.g. "no feasible solution"; shown under
    /// the plot when some cell is `None`.
    pub missing_label: String,
}

/// The absolute pixel columns and rows of a plotting area.
type PixelRanges = (Range<i32>, Range<i32>);

/// Most grid values ticked on a heatmap axis.
const MAX_GRID_TICKS: usize = 16;

/// Writes `<stem>.png` and `<stem>.svg`: a heatmap with colour bar.
///
/// # Errors
/// [`FigureError::Empty`] for an axis without values, [`FigureError::DimensionMismatch`]
/// when `values` is not `y.values.len()` rows of `x.values.len()`,
/// [`FigureError::NonFinite`] for a NaN or infinite axis, cell or range value,
/// [`FigureError::Invalid`] for axis values not strictly increasing, an empty value
/// range or a too-small canvas, and I/O or rendering errors naming the file.
pub fn heatmap(stem: impl AsRef<Path>, figure: &HeatmapFigure) -> Result<(), FigureError> {
    figure.validate()?;
    render_both(stem.as_ref(), figure.size, figure)
}

/// Fill of a crossed (missing) cell and colour of its cross.
const MISSING_FILL: RGBColor = RGBColor(0xd9, 0xd9, 0xd9);
const MISSING_CROSS: RGBColor = RGBColor(0x70, 0x70, 0x70);

impl HeatmapFigure {
    fn validate(&self) -> Result<(), FigureError> {
        self.x.validate("x")?;
        self.y.validate("y")?;
        if self.values.len() != self.y.values.len() {
            return Err(FigureError::DimensionMismatch {
                what: "heatmap rows (values.len() vs y.values.len())".into(),
                expected: self.y.values.len(),
                found: self.values.len(),
            });
        }
        for (j, row) in self.values.iter().enumerate() {
            if row.len() != self.x.values.len() {
                return Err(FigureError::DimensionMismatch {
                    what: format!("heatmap row {j} (values[{j}].len() vs x.values.len())"),
                    expected: self.x.values.len(),
                    found: row.len(),
                });
            }
            if let Some(i) = row.iter().position(|v| v.is_some_and(|v| !v.is_finite())) {
                return Err(FigureError::NonFinite {
                    what: format!("heatmap cell values[{j}][{i}] (use None for a failed cell)"),
                });
            }
        }
        if let Some((lo, hi)) = self.value_range {
            if !lo.is_finite() || !hi.is_finite() {
                return Err(FigureError::NonFinite {
                    what: "heatmap value_range".into(),
                });
            }
            if hi <= lo {
                return Err(FigureError::Invalid {
                    reason: format!("heatmap value_range ({lo}, {hi}) is empty"),
                });
            }
        }
        Ok(())
    }

    fn has_missing(&self) -> bool {
        self.values.iter().flatten().any(Option::is_none)
    }

    /// The value range of the colour scale, never empty.
    fn color_range(&self) -> (f64, f64) {
        if let Some(range) = self.value_range {
            return range;
        }
        let (lo, hi) = self
            .values
            .iter()
            .flatten()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi > lo {
            (lo, hi)
        } else {
            let half = 0.5 * lo.abs().max(1e-12);
            (lo - half, hi + half)
        }
    }

    /// The colour bar of the cell values.
    fn colorbar(&self) -> ColorBar<'_> {
        let range = self.color_range();
        ColorBar {
            range,
            ticks: nice_ticks(range, TICKS_PER_AXIS),
            label: &self.colorbar_label,
            colormap: &viridis,
        }
    }

    /// The cells, their axes and annotations on `area`, leaving `right_space` pixels free
    /// right of the plot; returns the plot's absolute pixel ranges.
    fn draw_cells<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        right_space: u32,
        theme: &Theme,
    ) -> Result<PixelRanges, DrawingAreaErrorKind<DB::ErrorType>> {
        let layout = Layout::new(theme);
        let (xe, ye) = (self.x.edges(), self.y.edges());
        let mut chart = ChartBuilder::on(area)
            .margin(layout.margin)
            .margin_right(layout.margin + right_space)
            .x_label_area_size(layout.x_label_area)
            .y_label_area_size(layout.y_label_area)
            .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])?;
        let (x_desc, y_desc) = (self.x.description(), self.y.description());
        let none = |_: &f64| String::new();
        // no ticks of plotters' own: the grid values are ticked at the cell centres below
        style_mesh(
            &mut chart.configure_mesh(),
            theme,
            (&x_desc, &y_desc),
            &none,
            &none,
        )
        .x_labels(0)
        .y_labels(0)
        .disable_mesh()
        .draw()?;

        let (lo, hi) = self.color_range();
        let cross = MISSING_CROSS.stroke_width(theme.px(1.5));
        for (j, row) in self.values.iter().enumerate() {
            for (i, value) in row.iter().enumerate() {
                let (x0, x1, y0, y1) = (xe[i], xe[i + 1], ye[j], ye[j + 1]);
                let fill = value.map_or(MISSING_FILL, |v| viridis((v - lo) / (hi - lo)));
                chart.draw_series([Rectangle::new([(x0, y0), (x1, y1)], fill.filled())])?;
                chart.draw_series([Rectangle::new(
                    [(x0, y0), (x1, y1)],
                    WHITE.stroke_width(theme.px(1.0)),
                )])?;
                let (a, b) = (
                    chart.backend_coord(&(x0, y0)),
                    chart.backend_coord(&(x1, y1)),
                );
                let cell = ((b.0 - a.0).abs(), (a.1 - b.1).abs());
                let center = ((a.0 + b.0) / 2, (a.1 + b.1) / 2);
                match (value, self.annotate) {
                    (None, _) => {
                        let s = (f64::from(cell.0.min(cell.1)) * 0.18) as i32;
                        draw_cross(root, center, s, cross)?;
                    }
                    (Some(v), Some(format)) => {
                        let ink = if wants_dark_text(fill) { BLACK } else { WHITE };
                        let text = format.format(*v);
                        let font = fitted_font(root, &text, cell, theme)?;
                        let font = font.color(&ink).pos(Pos::new(HPos::Center, VPos::Center));
                        root.draw_text(&text, &font, center)?;
                    }
                    (Some(_), None) => {}
                }
            }
        }
        let (x_range, y_range) = chart.plotting_area().get_pixel_range();
        let to_pixel = |x: f64, y: f64| chart.backend_coord(&(x, y));
        self.draw_grid_ticks(root, (&x_range, &y_range), to_pixel, theme)?;
        draw_frame(root, (x_range.clone(), y_range.clone()), theme)?;
        Ok((x_range, y_range))
    }

    /// Tick marks and labels of the grid values at the cell centres, below and left of the
    /// plot whose absolute pixel ranges are `(x, y)`; `to_pixel` maps grid values to pixels.
    /// A label that would overlap the one before it is left out (its tick mark stays).
    fn draw_grid_ticks<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (x, y): (&Range<i32>, &Range<i32>),
        to_pixel: impl Fn(f64, f64) -> (i32, i32),
        theme: &Theme,
    ) -> DrawResult<DB> {
        let (tick, gap) = (theme.px(5.0) as i32, theme.px(3.0) as i32);
        let style = BLACK.stroke_width(theme.px(1.0));
        let (left, bottom) = (x.start, y.end - 1);
        let below = theme.tick_font().pos(Pos::new(HPos::Center, VPos::Top));
        let mut free_from = i32::MIN;
        for (v, text) in self.x.ticks() {
            let px = to_pixel(v, self.y.values[0]).0;
            root.draw(&PathElement::new(
                [(px, bottom), (px, bottom + tick)],
                style,
            ))?;
            let half = root.estimate_text_size(&text, &below)?.0 as i32 / 2;
            if px - half >= free_from {
                root.draw_text(&text, &below, (px, bottom + tick + gap))?;
                free_from = px + half + gap;
            }
        }
        let beside = theme.tick_font().pos(Pos::new(HPos::Right, VPos::Center));
        let mut free_above = i32::MAX;
        for (v, text) in self.y.ticks() {
            let py = to_pixel(self.x.values[0], v).1;
            root.draw(&PathElement::new([(left - tick, py), (left, py)], style))?;
            let half = root.estimate_text_size(&text, &beside)?.1 as i32 / 2;
            if py + half <= free_above {
                root.draw_text(&text, &beside, (left - tick - gap, py))?;
                free_above = py - half - gap;
            }
        }
        Ok(())
    }

    /// The key of the crossed cells, left-aligned at pixel column `x` and centred on row `y`.
    fn draw_missing_key<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (x, y): (i32, i32),
        theme: &Theme,
    ) -> DrawResult<DB> {
        let s = theme.px(9.0) as i32;
        let cx = x + s;
        root.draw(&Rectangle::new(
            [(cx - s, y - s), (cx + s, y + s)],
            MISSING_FILL.filled(),
        ))?;
        let cross = MISSING_CROSS.stroke_width(theme.px(1.5));
        draw_cross(root, (cx, y), s * 6 / 10, cross)?;
        let font = theme.legend_font().pos(Pos::new(HPos::Left, VPos::Center));
        root.draw_text(
            &self.missing_label,
            &font,
            (cx + s + theme.px(6.0) as i32, y),
        )
    }
}

/// The annotation font, shrunk if needed so that `text` fits in a cell of `cell` pixels.
fn fitted_font<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    cell: (i32, i32),
    theme: &Theme,
) -> Result<TextStyle<'static>, DrawingAreaErrorKind<DB::ErrorType>> {
    let font = theme.small_font();
    let (w, h) = root.estimate_text_size(text, &font)?;
    let fit = (0.85 * f64::from(cell.0) / f64::from(w.max(1)))
        .min(0.7 * f64::from(cell.1) / f64::from(h.max(1)));
    if fit >= 1.0 {
        return Ok(font);
    }
    let size = (font.font.get_size() * fit).max(1.0);
    Ok(TextStyle::from(("sans-serif", size).into_font()))
}

impl Draw for HeatmapFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let theme = Theme::new(root.dim_in_pixel());
        let layout = Layout::new(&theme);
        let body = titled(root, &self.title, &theme)?;
        let colorbar = self.colorbar();
        let bar_space = colorbar.width(root, &theme)? + layout.margin;
        // a row under the plot for the key of the crossed cells
        let key_height = if self.has_missing() {
            theme.px(30.0)
        } else {
            0
        };
        let (_, h) = body.dim_in_pixel();
        let (cells, key) = body.split_vertically(h.saturating_sub(key_height));
        let (x, y) = self.draw_cells(root, &cells, bar_space, &theme)?;
        colorbar.draw(root, x.end + layout.margin as i32, y, &theme)?;
        if key_height > 0 {
            let (_, top) = key.get_base_pixel();
            let row = top + key_height as i32 / 2 - theme.px(4.0) as i32;
            self.draw_missing_key(root, (x.start, row), &theme)?;
        }
        Ok(())
    }
}

/// The "×" of a missing cell: two diagonals of half-length `s` pixels about `centre`.
fn draw_cross<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    centre: (i32, i32),
    s: i32,
    style: ShapeStyle,
) -> DrawResult<DB> {
    let (cx, cy) = centre;
    root.draw(&PathElement::new(
        [(cx - s, cy - s), (cx + s, cy + s)],
        style,
    ))?;
    root.draw(&PathElement::new(
        [(cx - s, cy + s), (cx + s, cy - s)],
        style,
    ))?;
    Ok(())
}
