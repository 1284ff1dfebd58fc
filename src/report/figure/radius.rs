//! Heliocentric distance against time, one curve per leg.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::legend::{self, Entry, Swatch};
use super::render::{render_both, Draw, DrawResult};
use super::style::{
    axis_label, draw_frame, draw_marker, draw_marker_label, padded_range, series_color, style_mesh,
    tick_labeler, titled, Layout, Shape, Theme, ENCOUNTER_COLOR, REFERENCE_GREY,
};
use super::{check_markers, check_polyline, FigureError, Marker, NamedValue};

/// Input of [`radius_vs_time`].
#[derive(Debug, Clone, PartialEq)]
pub struct RadiusFigure {
    /// Title above the plot; empty for none.
    pub title: String,
    /// Canvas size in pixels (width, height).
    pub size: (u32, u32),
    /// Unit of r as the axis names it ("AU", or "L" for a problem in its own length unit).
    pub length_unit: String,
    /// Unit of the time axis as shown, e.g. "days" or "days since 2000-01-01 TDB"; the
    /// axis reads "t (`<unit>`)".
    pub time_unit: String,
    /// One curve per leg: points `[t, r]`, t in `time_unit`, r in AU.
    pub legs: Vec<Vec<[f64; 2]>>,
    /// Planet orbit radii in AU, drawn as labelled horizontal dashed grey lines.
    pub planet_radii: Vec<NamedValue>,
    /// Encounters at `[t, r]`, drawn as filled black circles with their labels.
    pub encounters: Vec<Marker>,
}

/// Writes `<stem>.png` and `<stem>.svg`: r(t) in AU, one colour per leg.
///
/// # Errors
/// [`FigureError::Empty`] without legs, [`FigureError::Invalid`] for a leg of fewer
/// than two points or a too-small canvas, [`FigureError::NonFinite`] for any NaN or
/// infinite number, and I/O or rendering errors naming the file.
pub fn radius_vs_time(stem: impl AsRef<Path>, figure: &RadiusFigure) -> Result<(), FigureError> {
    figure.validate()?;
    render_both(stem.as_ref(), figure.size, figure)
}

impl RadiusFigure {
    fn validate(&self) -> Result<(), FigureError> {
        if self.legs.is_empty() {
            return Err(FigureError::Empty {
                what: "radius figure has no legs".into(),
            });
        }
        for (i, leg) in self.legs.iter().enumerate() {
            check_polyline(&format!("leg {}", i + 1), leg, 2)?;
        }
        if let Some(p) = self.planet_radii.iter().find(|p| !p.value.is_finite()) {
            return Err(FigureError::NonFinite {
                what: format!("orbit radius of \"{}\"", p.name),
            });
        }
        check_markers("encounter", &self.encounters)
    }

    fn points(&self) -> impl Iterator<Item = &[f64; 2]> {
        self.legs
            .iter()
            .flatten()
            .chain(self.encounters.iter().map(|m| &m.position))
    }

    /// The time axis: the data's range padded by 4 %, its right end moved out as far as needed
    /// for every encounter's label, `label_widths[i]` pixels right of encounter `i`, to fit in
    /// a plot `width` pixels wide.
    fn time_range(&self, width: f64, label_widths: &[f64]) -> (f64, f64) {
        let (lo, mut hi) = padded_range(self.points().map(|p| p[0]), 0.04);
        for (marker, &room) in self.encounters.iter().zip(label_widths) {
            // (hi − t) / (hi − lo) · width ≥ room
            if room < width {
                let t = marker.position[0];
                hi = hi.max((t * width - room * lo) / (width - room));
            }
        }
        (lo, hi)
    }

    fn legend_entries(&self, theme: &Theme) -> Vec<Entry> {
        let mut entries = legend::leg_entries(self.legs.len(), theme.px(2.2));
        if !self.encounters.is_empty() {
            entries.push(Entry {
                label: "encounter".into(),
                swatch: Swatch::Point {
                    shape: Shape::Circle,
                    color: ENCOUNTER_COLOR,
                },
            });
        }
        entries
    }
}

impl Draw for RadiusFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let theme = Theme::new(root.dim_in_pixel());
        let layout = Layout::new(&theme);
        let body = titled(root, &self.title, &theme)?;
        let entries = self.legend_entries(&theme);
        let legend_space = legend::reserved_space(root, &entries, &theme, layout.margin)?;
        // Planet names stand right of the frame, level with their lines.
        let label_font = theme
            .small_font()
            .color(&RGBColor(0x50, 0x50, 0x50))
            .pos(Pos::new(HPos::Left, VPos::Center));
        let pad = theme.px(5.0);
        let mut label_space = 0;
        for planet in &self.planet_radii {
            label_space =
                label_space.max(root.estimate_text_size(&planet.name, &label_font)?.0 + pad);
        }
        let plot_width = body
            .dim_in_pixel()
            .0
            .saturating_sub(2 * layout.margin + label_space + legend_space + layout.y_label_area);
        let font = theme.small_font();
        let offset = theme.px(6.0) as i32;
        let mut label_widths = Vec::with_capacity(self.encounters.len());
        for marker in &self.encounters {
            let width = root.estimate_text_size(&marker.label, &font)?.0;
            label_widths.push(f64::from(width) + f64::from(offset));
        }
        let t = self.time_range(f64::from(plot_width), &label_widths);
        let r = padded_range(
            self.points()
                .map(|p| p[1])
                .chain(self.planet_radii.iter().map(|p| p.value)),
            0.06,
        );
        let mut chart = ChartBuilder::on(&body)
            .margin(layout.margin)
            .margin_right(layout.margin + label_space + legend_space)
            .x_label_area_size(layout.x_label_area)
            .y_label_area_size(layout.y_label_area)
            .build_cartesian_2d(t.0..t.1, r.0..r.1)?;
        let (x_desc, y_desc) = (
            axis_label("t", &self.time_unit),
            axis_label("r", &self.length_unit),
        );
        let (t_ticks, r_ticks) = (tick_labeler(t), tick_labeler(r));
        style_mesh(
            &mut chart.configure_mesh(),
            &theme,
            (&x_desc, &y_desc),
            &t_ticks,
            &r_ticks,
        )
        .draw()?;

        let right_edge = chart.plotting_area().get_pixel_range().0.end;
        for planet in &self.planet_radii {
            chart.draw_series(DashedLineSeries::new(
                [(t.0, planet.value), (t.1, planet.value)],
                theme.px(8.0),
                theme.px(5.0),
                REFERENCE_GREY.stroke_width(theme.px(1.3)),
            ))?;
            let y = chart.backend_coord(&(t.0, planet.value)).1;
            root.draw_text(&planet.name, &label_font, (right_edge + pad as i32, y))?;
        }
        for (i, leg) in self.legs.iter().enumerate() {
            chart.draw_series(LineSeries::new(
                leg.iter().map(|p| (p[0], p[1])),
                series_color(i).stroke_width(theme.px(2.2)),
            ))?;
        }
        for marker in &self.encounters {
            let pixel = chart.backend_coord(&(marker.position[0], marker.position[1]));
            draw_marker(root, Shape::Circle, pixel, theme.px(4.5), ENCOUNTER_COLOR)?;
            draw_marker_label(root, &marker.label, pixel, offset, &font, right_edge)?;
        }

        let (x_range, y_range) = chart.plotting_area().get_pixel_range();
        let origin = (
            x_range.end + (label_space + layout.margin) as i32,
            y_range.start,
        );
        draw_frame(root, (x_range, y_range), &theme)?;
        legend::draw(root, origin, &entries, &theme)
    }
}
