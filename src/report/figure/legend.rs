//! A legend box drawn beside (not over) the plotting area.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::render::DrawResult;
use super::style::{draw_arrow, draw_marker, series_color, Shape, Theme, MAX_LEG_ENTRIES};

/// The sample drawn left of a legend label.
#[derive(Debug, Clone)]
pub(super) enum Swatch {
    /// A line sample, dashed as `(dash, gap)` pixels at scale 1, with an optional marker.
    Line {
        color: RGBColor,
        width: u32,
        dash: Option<(f64, f64)>,
        marker: Option<Shape>,
    },
    /// One short segment per palette colour, for a collapsed list of `n` legs.
    Palette(usize),
    /// A lone marker.
    Point { shape: Shape, color: RGBColor },
    /// A line coloured along its length by a colormap of `t ∈ [0, 1]` (a path coloured by
    /// a quantity shown on a colour bar).
    Gradient(fn(f64) -> RGBColor),
    /// An arrow pointing right.
    Arrow(RGBColor),
    /// A short text in place of the sample, e.g. the tag "E0" of a listed encounter.
    Tag(String),
}

/// One legend row.
#[derive(Debug, Clone)]
pub(super) struct Entry {
    pub label: String,
    pub swatch: Swatch,
}

/// Legend rows for `n` legs coloured by index: one per leg, or a single row when
/// there are more legs than palette colours.
pub(super) fn leg_entries(n: usize, width: u32) -> Vec<Entry> {
    if n > MAX_LEG_ENTRIES {
        return vec![Entry {
            label: format!("legs 1–{n}"),
            swatch: Swatch::Palette(n),
        }];
    }
    (0..n)
        .map(|i| Entry {
            label: format!("leg {}", i + 1),
            swatch: Swatch::Line {
                color: series_color(i),
                width,
                dash: None,
                marker: None,
            },
        })
        .collect()
}

/// Pixel geometry of a legend.
struct Metrics {
    pad: i32,
    sample: i32,
    gap: i32,
    row: i32,
}

impl Metrics {
    fn new(theme: &Theme) -> Self {
        Self {
            pad: theme.px(8.0) as i32,
            sample: theme.px(30.0) as i32,
            gap: theme.px(7.0) as i32,
            row: theme.px(22.0) as i32,
        }
    }
}

/// Horizontal space to reserve beside a chart for the legend of `entries`: its width plus
/// one margin, or 0 without entries.
pub(super) fn reserved_space<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    theme: &Theme,
    margin: u32,
) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
    Ok(match width(root, entries, theme)? {
        0 => 0,
        w => w + margin,
    })
}

/// Width in pixels the legend for `entries` needs (0 when there are none).
pub(super) fn width<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    theme: &Theme,
) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
    if entries.is_empty() {
        return Ok(0);
    }
    let font = theme.legend_font();
    let mut text = 0;
    for entry in entries {
        text = text.max(root.estimate_text_size(&entry.label, &font)?.0);
    }
    let m = Metrics::new(theme);
    Ok(text + (2 * m.pad + m.sample + m.gap) as u32)
}

/// Draws the legend with its top-left corner at the absolute pixel `origin`.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    origin: (i32, i32),
    entries: &[Entry],
    theme: &Theme,
) -> DrawResult<DB> {
    draw_stacked(root, origin, &[entries], i32::MAX, theme)
}

/// Draws one legend box per non-empty group of entries, stacked downwards from the absolute
/// pixel `origin` with a gap between them, all as wide as the widest. Rows are drawn closer
/// (down to the text height) where needed for the boxes to end above the pixel row `bottom`.
pub(super) fn draw_stacked<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    origin: (i32, i32),
    groups: &[&[Entry]],
    bottom: i32,
    theme: &Theme,
) -> DrawResult<DB> {
    let m = Metrics::new(theme);
    let mut w = 0;
    for group in groups {
        w = w.max(width(root, group, theme)? as i32);
    }
    let groups: Vec<&[Entry]> = groups.iter().copied().filter(|g| !g.is_empty()).collect();
    let rows: i32 = groups.iter().map(|g| g.len() as i32).sum();
    let boxes = groups.len() as i32;
    let fitting = (bottom.saturating_sub(origin.1) - boxes * 4 * m.pad) / rows.max(1);
    let text_height = root.estimate_text_size("Ég", &theme.legend_font())?.1 as i32;
    let row = m.row.min(fitting).max(text_height);
    let (x0, mut y0) = origin;
    for entries in groups {
        let h = 2 * m.pad + row * entries.len() as i32;
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + w, y0 + h)],
            ShapeStyle::from(&RGBColor(0xb0, 0xb0, 0xb0)).stroke_width(theme.px(1.0)),
        ))?;
        let font = theme.legend_font().pos(Pos::new(HPos::Left, VPos::Center));
        for (i, entry) in entries.iter().enumerate() {
            let y = y0 + m.pad + row * i as i32 + row / 2;
            let x = x0 + m.pad;
            draw_swatch(root, &entry.swatch, (x, y), m.sample, theme)?;
            root.draw_text(&entry.label, &font, (x + m.sample + m.gap, y))?;
        }
        y0 += h + 2 * m.pad;
    }
    Ok(())
}

fn draw_swatch<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    swatch: &Swatch,
    (x, y): (i32, i32),
    length: i32,
    theme: &Theme,
) -> DrawResult<DB> {
    let marker_radius = theme.px(4.5);
    match swatch {
        Swatch::Line {
            color,
            width,
            dash,
            marker,
        } => {
            let style = color.stroke_width(*width);
            let ends = [(x, y), (x + length, y)];
            match dash {
                Some((on, off)) => root.draw(&DashedPathElement::new(
                    ends,
                    theme.px(*on),
                    theme.px(*off),
                    style,
                ))?,
                None => root.draw(&PathElement::new(ends, style))?,
            }
            match marker {
                Some(shape) => {
                    draw_marker(root, *shape, (x + length / 2, y), marker_radius, *color)
                }
                None => Ok(()),
            }
        }
        Swatch::Palette(n) => {
            let segments = (*n).min(MAX_LEG_ENTRIES) as i32;
            for k in 0..segments {
                let (a, b) = (x + length * k / segments, x + length * (k + 1) / segments);
                root.draw(&PathElement::new(
                    [(a, y), (b, y)],
                    series_color(k as usize).stroke_width(theme.px(3.0)),
                ))?;
            }
            Ok(())
        }
        Swatch::Point { shape, color } => {
            draw_marker(root, *shape, (x + length / 2, y), marker_radius, *color)
        }
        Swatch::Gradient(colormap) => {
            const PIECES: i32 = 12;
            for k in 0..PIECES {
                let (a, b) = (x + length * k / PIECES, x + length * (k + 1) / PIECES);
                let t = (f64::from(k) + 0.5) / f64::from(PIECES);
                root.draw(&PathElement::new(
                    [(a, y), (b, y)],
                    colormap(t).stroke_width(theme.px(3.0)),
                ))?;
            }
            Ok(())
        }
        Swatch::Arrow(color) => draw_arrow(
            root,
            (x, y),
            (x + length, y),
            theme.px(1.6),
            theme.px(8.0),
            *color,
        ),
        Swatch::Tag(text) => {
            let font = theme.small_font().pos(Pos::new(HPos::Center, VPos::Center));
            root.draw_text(text, &font, (x + length / 2, y))
        }
    }
}
