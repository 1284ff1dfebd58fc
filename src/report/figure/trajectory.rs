//! x–y projection of a multi-leg trajectory with planet orbits, at equal aspect.

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{self, Entry, Swatch};
use super::render::{render_both, Draw, DrawResult};
use super::style::{
    draw_frame, draw_marker, draw_marker_label, series_color, style_mesh, tick_labeler, titled,
    Layout, Shape, Theme, ENCOUNTER_COLOR, IMPULSE_COLOR, REFERENCE_GREY, STAR_COLOR,
};
use super::{check_markers, check_polyline, FigureError, Marker, NamedCurve};

/// Input of [`trajectory_xy`]. All coordinates are heliocentric x, y in AU.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFigure {
    /// Title above the plot; empty for none.
    pub title: String,
    /// Canvas size in pixels (width, height); the plot itself is always square.
    pub size: (u32, u32),
    /// Legend name of the star drawn at the origin (e.g. "Sun"); empty to leave it out
    /// of the legend (it is drawn anyway).
    pub star_name: String,
    /// Planet orbits, drawn as thin grey closed curves with distinct dash patterns.
    pub planet_orbits: Vec<NamedCurve>,
    /// The spacecraft path, one polyline per leg, coloured by leg index.
    pub legs: Vec<Vec<[f64; 2]>>,
    /// Encounters, drawn as filled black circles with their labels ("E0", "M1").
    pub encounters: Vec<Marker>,
    /// Impulses of an impulsive comparator, drawn as red triangles; may be empty.
    pub impulses: Vec<Marker>,
}

/// Writes `<stem>.png` and `<stem>.svg`: the x–y projection of a trajectory.
///
/// Both axes span the same range and the plotting area is square, so circles look
/// round. Legs are numbered from 1 in the legend ("leg 1", …); with more legs than
/// palette colours they share one legend row.
///
/// # Errors
/// [`FigureError::Empty`] with neither legs nor orbits, [`FigureError::Invalid`] for a
/// curve of fewer than two points or a too-small canvas, [`FigureError::NonFinite`]
/// for any NaN or infinite coordinate, and I/O or rendering errors naming the file.
pub fn trajectory_xy(stem: impl AsRef<Path>, figure: &TrajectoryFigure) -> Result<(), FigureError> {
    figure.validate()?;
    render_both(stem.as_ref(), figure.size, figure)
}

/// The chart of the x–y plot.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Dash pattern (dash, gap) in pixels at scale 1 of planet orbit `index`.
fn orbit_dash(index: usize) -> Option<(f64, f64)> {
    [None, Some((8.0, 4.0)), Some((2.5, 3.0)), Some((12.0, 3.0))][index % 4]
}

impl TrajectoryFigure {
    fn validate(&self) -> Result<(), FigureError> {
        if self.legs.is_empty() && self.planet_orbits.is_empty() {
            return Err(FigureError::Empty {
                what: "trajectory figure has neither legs nor planet orbits".into(),
            });
        }
        for orbit in &self.planet_orbits {
            check_polyline(&format!("orbit \"{}\"", orbit.name), &orbit.points, 2)?;
        }
        for (i, leg) in self.legs.iter().enumerate() {
            check_polyline(&format!("leg {}", i + 1), leg, 2)?;
        }
        check_markers("encounter", &self.encounters)?;
        check_markers("impulse", &self.impulses)
    }

    /// Lower-left and upper-right corner of the square view holding everything.
    fn square_view(&self) -> ([f64; 2], [f64; 2]) {
        let points = self
            .planet_orbits
            .iter()
            .flat_map(|o| o.points.iter())
            .chain(self.legs.iter().flatten())
            .chain(self.encounters.iter().map(|m| &m.position))
            .chain(self.impulses.iter().map(|m| &m.position))
            .chain(std::iter::once(&[0.0, 0.0]));
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let half = 0.5 * (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9) * 1.06;
        let center = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        (
            [center[0] - half, center[1] - half],
            [center[0] + half, center[1] + half],
        )
    }

    fn legend_entries(&self, theme: &Theme) -> Vec<Entry> {
        let mut entries = Vec::new();
        if !self.star_name.is_empty() {
            entries.push(Entry {
                label: self.star_name.clone(),
                swatch: Swatch::Point {
                    shape: Shape::Circle,
                    color: STAR_COLOR,
                },
            });
        }
        entries.extend(self.planet_orbits.iter().enumerate().map(|(i, o)| Entry {
            label: o.name.clone(),
            swatch: Swatch::Line {
                color: REFERENCE_GREY,
                width: theme.px(1.5),
                dash: orbit_dash(i),
                marker: None,
            },
        }));
        entries.extend(legend::leg_entries(self.legs.len(), theme.px(2.2)));
        for (markers, label, shape, color) in [
            (
                &self.encounters,
                "encounter",
                Shape::Circle,
                ENCOUNTER_COLOR,
            ),
            (&self.impulses, "impulse", Shape::Triangle, IMPULSE_COLOR),
        ] {
            if !markers.is_empty() {
                entries.push(Entry {
                    label: label.into(),
                    swatch: Swatch::Point { shape, color },
                });
            }
        }
        entries
    }
}

impl Draw for TrajectoryFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let theme = Theme::new(root.dim_in_pixel());
        let layout = Layout::new(&theme);
        let body = titled(root, &self.title, &theme)?;
        let entries = self.legend_entries(&theme);
        let legend_space = legend::reserved_space(root, &entries, &theme, layout.margin)?;

        // Fit the largest square plotting area, centred, beside the legend.
        let (w, h) = body.dim_in_pixel();
        let avail_w = w.saturating_sub(layout.y_label_area + 2 * layout.margin + legend_space);
        let avail_h = h.saturating_sub(layout.x_label_area + 2 * layout.margin);
        let side = avail_w.min(avail_h);
        let (extra_w, extra_h) = (avail_w - side, avail_h - side);
        let (lo, hi) = self.square_view();
        let mut chart = ChartBuilder::on(&body)
            .margin_left(layout.margin + extra_w / 2)
            .margin_right(layout.margin + legend_space + extra_w - extra_w / 2)
            .margin_top(layout.margin + extra_h / 2)
            .margin_bottom(layout.margin + extra_h - extra_h / 2)
            .x_label_area_size(layout.x_label_area)
            .y_label_area_size(layout.y_label_area)
            .build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])?;
        let ticks = tick_labeler((lo[0], hi[0]));
        style_mesh(
            &mut chart.configure_mesh(),
            &theme,
            ("x [AU]", "y [AU]"),
            &ticks,
            &ticks,
        )
        .draw()?;

        self.draw_curves(&mut chart, &theme)?;
        self.draw_markers(root, &chart, &theme)?;

        let (x_range, y_range) = chart.plotting_area().get_pixel_range();
        let origin = (x_range.end + layout.margin as i32, y_range.start);
        draw_frame(root, (x_range, y_range), &theme)?;
        legend::draw(root, origin, &entries, &theme)
    }
}

impl TrajectoryFigure {
    /// Planet orbits (grey, dashed by index) and legs (coloured by index).
    fn draw_curves<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        for (i, orbit) in self.planet_orbits.iter().enumerate() {
            let closed = orbit.points.iter().chain(orbit.points.first());
            let points = closed.map(|p| (p[0], p[1]));
            let style = REFERENCE_GREY.stroke_width(theme.px(1.5));
            match orbit_dash(i) {
                Some((on, off)) => chart.draw_series(DashedLineSeries::new(
                    points,
                    theme.px(on),
                    theme.px(off),
                    style,
                ))?,
                None => chart.draw_series(LineSeries::new(points, style))?,
            };
        }
        for (i, leg) in self.legs.iter().enumerate() {
            chart.draw_series(LineSeries::new(
                leg.iter().map(|p| (p[0], p[1])),
                series_color(i).stroke_width(theme.px(2.2)),
            ))?;
        }
        Ok(())
    }

    /// Star, impulses and encounters, drawn in pixels on `root` above the curves.
    fn draw_markers<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        chart: &Chart<'_, DB>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        let to_pixel = |p: &[f64; 2]| chart.backend_coord(&(p[0], p[1]));
        let star = to_pixel(&[0.0, 0.0]);
        draw_marker(root, Shape::Circle, star, theme.px(7.0), STAR_COLOR)?;
        root.draw(&Circle::new(
            star,
            theme.px(7.0),
            BLACK.stroke_width(theme.px(1.0)),
        ))?;
        let font = theme.small_font();
        let offset = theme.px(6.0) as i32;
        for (markers, shape, color, radius) in [
            (
                &self.impulses,
                Shape::Triangle,
                IMPULSE_COLOR,
                theme.px(5.5),
            ),
            (
                &self.encounters,
                Shape::Circle,
                ENCOUNTER_COLOR,
                theme.px(4.5),
            ),
        ] {
            for marker in markers {
                let pixel = to_pixel(&marker.position);
                draw_marker(root, shape, pixel, radius, color)?;
                draw_marker_label(root, &marker.label, pixel, offset, &font)?;
            }
        }
        Ok(())
    }
}
