//! Shared look: font sizes, line widths, the leg palette and marker shapes.

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::render::DrawResult;

/// Sizes derived from the canvas so that a larger canvas is the same figure, sharper.
#[derive(Debug, Clone, Copy)]
pub(super) struct Theme {
    scale: f64,
}

impl Theme {
    /// Theme for a canvas of `size` pixels; 600 px on the smaller side is scale 1.
    pub(super) fn new(size: (u32, u32)) -> Self {
        Self {
            scale: f64::from(size.0.min(size.1)) / 600.0,
        }
    }

    /// `base` pixels at scale 1, scaled, at least 1.
    pub(super) fn px(&self, base: f64) -> u32 {
        (base * self.scale).round().max(1.0) as u32
    }

    fn font(&self, base: f64) -> TextStyle<'static> {
        TextStyle::from(("sans-serif", base * self.scale).into_font())
    }

    pub(super) fn title_font(&self) -> TextStyle<'static> {
        self.title_font_scaled(1.0)
    }

    /// The title font at `factor` times its size (a long title shrunk to fit).
    fn title_font_scaled(&self, factor: f64) -> TextStyle<'static> {
        self.font(23.0 * factor)
    }

    /// Axis descriptions ("x (AU)").
    pub(super) fn label_font(&self) -> TextStyle<'static> {
        self.font(20.0)
    }

    /// Tick numbers.
    pub(super) fn tick_font(&self) -> TextStyle<'static> {
        self.font(17.0)
    }

    pub(super) fn legend_font(&self) -> TextStyle<'static> {
        self.font(17.0)
    }

    /// Marker labels and cell annotations.
    pub(super) fn small_font(&self) -> TextStyle<'static> {
        self.font(15.0)
    }
}

/// Leg colours: Tableau 10 with its grey (kept for planet orbits) replaced by indigo.
const LEG_PALETTE: [RGBColor; 10] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x39, 0x3b, 0x79),
    RGBColor(0xbc, 0xbd, 0x22),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// Largest number of legs listed one by one in a legend; more share one entry.
pub(super) const MAX_LEG_ENTRIES: usize = LEG_PALETTE.len();

/// Colour of leg (or series) `index`, cycling through the palette.
pub(super) fn series_color(index: usize) -> RGBColor {
    LEG_PALETTE[index % LEG_PALETTE.len()]
}

/// Colour of the star at the origin.
pub(super) const STAR_COLOR: RGBColor = RGBColor(0xf5, 0xa3, 0x00);
/// Encounter markers.
pub(super) const ENCOUNTER_COLOR: RGBColor = BLACK;
/// Impulse markers.
pub(super) const IMPULSE_COLOR: RGBColor = RGBColor(0xc0, 0x00, 0x00);
/// Reference lines (planet orbit radii in r(t)).
pub(super) const REFERENCE_GREY: RGBColor = RGBColor(0x80, 0x80, 0x80);
/// Planet orbits in the x–y plane: lighter than the reference lines, behind the trajectory.
pub(super) const ORBIT_GREY: RGBColor = RGBColor(0xa8, 0xa8, 0xa8);
/// Sail-push arrows: a red that the viridis colours of the path never take.
pub(super) const SAIL_PUSH_COLOR: RGBColor = RGBColor(0xc6, 0x28, 0x28);
/// Grid lines.
pub(super) const GRID_GREY: RGBColor = RGBColor(0xe0, 0xe0, 0xe0);

/// Shape of a point marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Shape {
    Circle,
    Triangle,
    Square,
    Diamond,
}

impl Shape {
    /// Marker shape of series `index`, cycling.
    pub(super) fn of_series(index: usize) -> Self {
        [Self::Circle, Self::Square, Self::Triangle, Self::Diamond][index % 4]
    }
}

/// Draws a filled marker of `radius` pixels centred on the absolute pixel `center`
/// (`area` must be the root area, whose coordinates are absolute pixels).
pub(super) fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    shape: Shape,
    center: (i32, i32),
    radius: u32,
    color: RGBColor,
) -> DrawResult<DB> {
    let (x, y) = center;
    let r = radius as i32;
    let outline = ShapeStyle::from(&WHITE).stroke_width((radius / 5).max(1));
    match shape {
        Shape::Circle => {
            area.draw(&Circle::new(center, radius, color.filled()))?;
            area.draw(&Circle::new(center, radius, outline))
        }
        Shape::Triangle => {
            // Equilateral, pointing up, centred on its centroid.
            let h = (f64::from(radius) * 1.5) as i32;
            let half = (f64::from(radius) * 1.3) as i32;
            let pts = vec![
                (x, y - h * 2 / 3 - 1),
                (x - half, y + h / 3 + 1),
                (x + half, y + h / 3 + 1),
            ];
            area.draw(&Polygon::new(pts.clone(), color.filled()))?;
            area.draw(&PathElement::new(
                [pts.as_slice(), &pts[..1]].concat(),
                outline,
            ))
        }
        Shape::Square => {
            let s = r * 9 / 10;
            area.draw(&Rectangle::new(
                [(x - s, y - s), (x + s, y + s)],
                color.filled(),
            ))?;
            area.draw(&Rectangle::new([(x - s, y - s), (x + s, y + s)], outline))
        }
        Shape::Diamond => {
            let s = r * 13 / 10;
            let pts = vec![(x, y - s), (x + s, y), (x, y + s), (x - s, y), (x, y - s)];
            area.draw(&Polygon::new(pts.clone(), color.filled()))?;
            area.draw(&PathElement::new(pts, outline))
        }
    }
}

/// Draws an arrow from the absolute pixel `tail` to `tip` on `area` (the root area): a shaft
/// of `width` pixels and a filled head (one polygon) whose length is a third of the arrow's,
/// at most `max_head` pixels, so that a short arrow stays an arrow.
pub(super) fn draw_arrow<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    tail: (i32, i32),
    tip: (i32, i32),
    width: u32,
    max_head: u32,
    color: RGBColor,
) -> DrawResult<DB> {
    let (dx, dy) = (f64::from(tip.0 - tail.0), f64::from(tip.1 - tail.1));
    let length = dx.hypot(dy);
    if length == 0.0 {
        return Ok(());
    }
    let (ux, uy) = (dx / length, dy / length);
    let head = (length / 3.0).min(f64::from(max_head));
    let half = 0.5 * head;
    let base = (f64::from(tip.0) - ux * head, f64::from(tip.1) - uy * head);
    let pixel = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
    area.draw(&PathElement::new(
        [tail, pixel(base.0, base.1)],
        color.stroke_width(width),
    ))?;
    area.draw(&Polygon::new(
        vec![
            tip,
            pixel(base.0 - uy * half, base.1 + ux * half),
            pixel(base.0 + uy * half, base.1 - ux * half),
        ],
        color.filled(),
    ))
}

/// Draws `text` with its left end just up and right of the pixel `anchor`, or with its right
/// end just up and left of it where it would otherwise reach past the pixel column
/// `right_edge` (the plot's frame).
pub(super) fn draw_marker_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    anchor: (i32, i32),
    offset: i32,
    font: &TextStyle,
    right_edge: i32,
) -> DrawResult<DB> {
    if text.is_empty() {
        return Ok(());
    }
    let width = area.estimate_text_size(text, font)?.0 as i32;
    let y = anchor.1 - offset / 2;
    if anchor.0 + offset + width > right_edge {
        let style = font.pos(Pos::new(HPos::Right, VPos::Bottom));
        area.draw_text(text, &style, (anchor.0 - offset, y))
    } else {
        let style = font.pos(Pos::new(HPos::Left, VPos::Bottom));
        area.draw_text(text, &style, (anchor.0 + offset, y))
    }
}

/// Chart area and plotting geometry shared by the x–y type figures.
#[derive(Debug, Clone, Copy)]
pub(super) struct Layout {
    /// Outer margin around a chart.
    pub margin: u32,
    /// Height of the x tick-and-description area.
    pub x_label_area: u32,
    /// Width of the y tick-and-description area.
    pub y_label_area: u32,
}

impl Layout {
    pub(super) fn new(theme: &Theme) -> Self {
        Self {
            margin: theme.px(14.0),
            x_label_area: theme.px(56.0),
            y_label_area: theme.px(76.0),
        }
    }
}

/// An axis description: `"name (unit)"`, or just `name` without a unit.
pub(super) fn axis_label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// `[min, max]` of `values`, widened by `pad` of its span on both sides, never empty.
pub(super) fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(1.0) {
        let half = 0.5 * lo.abs().max(1.0);
        return (lo - half, hi + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// Applies the common look (fonts, grid, tick counts) to a mesh and names its axes.
///
/// `x_ticks` and `y_ticks` format the tick labels (see [`tick_labeler`]).
pub(super) fn style_mesh<'m, 'a, 'b, X, Y, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    theme: &Theme,
    (x_desc, y_desc): (&str, &str),
    x_ticks: &'b dyn Fn(&f64) -> String,
    y_ticks: &'b dyn Fn(&f64) -> String,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
    DB: DrawingBackend,
{
    mesh.x_desc(x_desc)
        .x_label_formatter(x_ticks)
        .y_label_formatter(y_ticks)
        .y_desc(y_desc)
        .label_style(theme.tick_font())
        .axis_desc_style(theme.label_font())
        .axis_style(BLACK.stroke_width(theme.px(1.0)))
        .bold_line_style(GRID_GREY.stroke_width(theme.px(1.0)))
        .light_line_style(TRANSPARENT)
        .set_all_tick_mark_size(theme.px(5.0))
        .x_labels(8)
        .y_labels(8)
}

/// Draws `title` at the top of `root` and returns the area below it.
pub(super) fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    theme: &Theme,
) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    let area = root.margin(theme.px(8.0), 0, 0, 0);
    if title.is_empty() {
        return Ok(area);
    }
    // a title wider than the figure is drawn smaller, never clipped
    let font = theme.title_font();
    let available = 0.96 * f64::from(area.dim_in_pixel().0);
    let width = f64::from(area.estimate_text_size(title, &font)?.0);
    if width > available {
        area.titled(title, theme.title_font_scaled(available / width))
    } else {
        area.titled(title, font)
    }
}

/// Draws a thin black frame around a chart's plotting area, given as the absolute
/// pixel ranges of `ChartContext::plotting_area().get_pixel_range()`.
pub(super) fn draw_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (x, y): (std::ops::Range<i32>, std::ops::Range<i32>),
    theme: &Theme,
) -> DrawResult<DB> {
    root.draw(&Rectangle::new(
        [(x.start, y.start), (x.end - 1, y.end - 1)],
        BLACK.stroke_width(theme.px(1.0)),
    ))
}

/// Number of tick labels asked of each axis.
pub(super) const TICKS_PER_AXIS: usize = 8;

/// Tick label formatter for a linear axis spanning `range`: as many decimals as the
/// tick step needs (the same for every tick) and a true minus sign.
pub(super) fn tick_labeler(range: (f64, f64)) -> impl Fn(&f64) -> String {
    let decimals = (-tick_step(range, TICKS_PER_AXIS).log10().floor()).clamp(0.0, 12.0) as usize;
    move |v: &f64| with_minus_sign(format!("{v:.decimals$}"))
}

/// The values plotters would tick on `range` with at most `max_points` ticks: the multiples
/// of its tick step inside the range (an end within 1e-9 steps of a multiple counts as on it).
pub(super) fn nice_ticks(range: (f64, f64), max_points: usize) -> Vec<f64> {
    let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
    let step = tick_step((lo, hi), max_points);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// The tick spacing plotters chooses for at most `max_points` ticks on `range`
/// (the search of its `compute_f64_key_points`: steps of 1, 2 or 5 × 10^k).
fn tick_step(range: (f64, f64), max_points: usize) -> f64 {
    let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
    if (hi - lo).abs() < f64::EPSILON {
        return 1.0;
    }
    let count = |step: f64| {
        let left = (lo / step).ceil() * step;
        let right = (hi / step).floor() * step;
        (1.0 + (right - left) / step).round() as usize
    };
    let mut step = 10f64.powf((hi - lo).log10().floor());
    if 1 + ((hi - lo) / step).floor() as usize > max_points {
        step *= 10.0;
    }
    loop {
        let decade = step;
        for divisor in [2.0, 5.0, 10.0] {
            if count(decade / divisor) > max_points {
                return step;
            }
            step = decade / divisor;
        }
    }
}

/// Replaces a leading hyphen by U+2212 and drops it from a rounded zero.
pub(super) fn with_minus_sign(text: String) -> String {
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| matches!(c, '0' | '.')) => rest.to_string(),
        Some(rest) => format!("\u{2212}{rest}"),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_steps_match_plotters_choice() {
        assert_eq!(tick_step((1.5, 5.5), 8), 1.0);
        assert_eq!(tick_step((-1.69, 1.69), 8), 0.5);
        assert!((tick_step((0.0314, 0.0457), 8) - 0.002).abs() < 1e-12);
        assert_eq!(tick_step((-10.0, 530.0), 8), 100.0);
    }

    #[test]
    fn nice_ticks_are_the_step_multiples_in_range() {
        let ticks = nice_ticks((0.0, 0.3), 8);
        let expected = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3];
        assert_eq!(ticks.len(), expected.len());
        assert!(ticks
            .iter()
            .zip(expected)
            .all(|(t, e)| (t - e).abs() < 1e-12));
        assert_eq!(nice_ticks((1.5, 5.5), 8), [2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn tick_labels() {
        let f = tick_labeler((-1.69, 1.69));
        assert_eq!(f(&-1.5), "\u{2212}1.5");
        assert_eq!(f(&0.0), "0.0");
        assert_eq!(f(&-0.0000001), "0.0");
        assert_eq!(tick_labeler((1.5, 5.5))(&3.0), "3");
    }
}
