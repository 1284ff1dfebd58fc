//! A vertical colour bar — a colormap over a value range, its ticks and its label — drawn
//! in absolute pixels beside a plot (the heatmap's values, the trajectory's cone angle).

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;

use super::render::DrawResult;
use super::style::{tick_labeler, Theme};

/// What a colour bar shows.
pub(super) struct ColorBar<'a> {
    /// Values at the bottom and at the top of the bar.
    pub range: (f64, f64),
    /// Values to tick and label, inside `range`.
    pub ticks: Vec<f64>,
    /// Label along the bar, read bottom to top, e.g. "β (lightness number)".
    pub label: &'a str,
    /// The colour at the fraction `t ∈ [0, 1]` of the range.
    pub colormap: &'a dyn Fn(f64) -> RGBColor,
}

/// Pixel geometry of a colour bar.
struct Metrics {
    bar: i32,
    tick: i32,
    gap: i32,
}

impl Metrics {
    fn new(theme: &Theme) -> Self {
        Self {
            bar: theme.px(20.0) as i32,
            tick: theme.px(5.0) as i32,
            gap: theme.px(5.0) as i32,
        }
    }
}

/// Colour strips the bar is drawn from.
const STRIPS: usize = 128;

impl ColorBar<'_> {
    /// Width in pixels of the bar with its tick labels and its label.
    pub(super) fn width<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        theme: &Theme,
    ) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
        let m = Metrics::new(theme);
        let tick_text = self.tick_text();
        let mut labels = 0;
        for tick in &self.ticks {
            labels = labels.max(
                root.estimate_text_size(&tick_text(tick), &theme.tick_font())?
                    .0,
            );
        }
        let label = root.estimate_text_size(self.label, &theme.label_font())?.1;
        Ok((m.bar + m.tick + 3 * m.gap) as u32 + labels + label)
    }

    /// Draws the bar with its left edge at pixel column `x`, over the pixel rows `rows`
    /// (top to bottom), its tick labels right of it and its label right of those.
    pub(super) fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        x: i32,
        rows: Range<i32>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        let m = Metrics::new(theme);
        let (top, bottom) = (rows.start, rows.end);
        let height = f64::from(bottom - top);
        let row_of = |t: f64| bottom - (t * height).round() as i32;
        for k in 0..STRIPS {
            let (t0, t1) = (k as f64 / STRIPS as f64, (k + 1) as f64 / STRIPS as f64);
            root.draw(&Rectangle::new(
                [(x, row_of(t1)), (x + m.bar, row_of(t0))],
                (self.colormap)(0.5 * (t0 + t1)).filled(),
            ))?;
        }
        root.draw(&Rectangle::new(
            [(x, top), (x + m.bar, bottom)],
            BLACK.stroke_width(theme.px(1.0)),
        ))?;

        let (lo, hi) = self.range;
        let tick_text = self.tick_text();
        let font = theme.tick_font().pos(Pos::new(HPos::Left, VPos::Center));
        let mut labels = 0;
        for tick in &self.ticks {
            let y = row_of((tick - lo) / (hi - lo));
            root.draw(&PathElement::new(
                [(x + m.bar, y), (x + m.bar + m.tick, y)],
                BLACK.stroke_width(theme.px(1.0)),
            ))?;
            let text = tick_text(tick);
            labels = labels.max(root.estimate_text_size(&text, &font)?.0 as i32);
            root.draw_text(&text, &font, (x + m.bar + m.tick + m.gap, y))?;
        }
        // rotated a quarter turn counter-clockwise, its top (now facing left) at `label_x`
        let label_x = x + m.bar + m.tick + 3 * m.gap + labels;
        let font = theme
            .label_font()
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Top));
        root.draw_text(self.label, &font, (label_x, (top + bottom) / 2))
    }

    /// The tick label formatter: the decimals the range's tick step needs.
    fn tick_text(&self) -> impl Fn(&f64) -> String {
        tick_labeler(self.range)
    }
}
