//! x–y projection of a multi-leg trajectory with planet orbits, at equal aspect: legs
//! coloured by index, or sail arcs coloured by cone angle (with a colour bar) and their push
//! arrows; encounters tagged on the plot and listed with their notes beside it.

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{self, Entry, Swatch};
use super::render::{render_both, Draw, DrawResult};
use super::sail::{cone_color, cone_colorbar, cone_colormap, Arrow, SailLayer, LONGEST_ARROW};
use super::style::{
    axis_label, draw_arrow, draw_frame, draw_marker, draw_marker_label, series_color, style_mesh,
    tick_labeler, titled, Layout, Shape, Theme, ENCOUNTER_COLOR, IMPULSE_COLOR, ORBIT_GREY,
    SAIL_PUSH_COLOR, STAR_COLOR,
};
use super::{check_markers, check_polyline, FigureError, Marker, NamedCurve};

/// Input of [`trajectory_xy`]. All coordinates are heliocentric x, y in
/// [`TrajectoryFigure::length_unit`] (AU for the star systems).
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFigure {
    /// Title above the plot; empty for none.
    pub title: String,
    /// Canvas size in pixels (width, height); the plot itself is always square.
    pub size: (u32, u32),
    /// Unit of every coordinate, as the axes name it ("AU", or "L" for a problem in its own
    /// length unit).
    pub length_unit: String,
    /// Legend name of the star drawn at the origin (e.g. "Sun"); empty to leave it out
    /// of the legend (it is drawn anyway).
    pub star_name: String,
    /// Planet orbits, drawn as thin light-grey closed curves with distinct dash patterns
    /// (legend "`<name>` orbit").
    pub planet_orbits: Vec<NamedCurve>,
    /// The spacecraft path, one polyline per leg, coloured by leg index; may be empty.
    pub legs: Vec<Vec<[f64; 2]>>,
    /// Sail arcs: each segment's path coloured by its cone angle (with a colour bar) and an
    /// arrow of its sail acceleration; `None` for a trajectory without a sail.
    pub sail: Option<SailLayer>,
    /// Encounters, drawn as filled black circles with their labels ("E0", "M1"); markers
    /// that coincide share one label ("E0/E8").
    pub encounters: Vec<Marker>,
    /// Empty, or one note per encounter (e.g. "Earth, 2030-10-21"), listed beside the plot
    /// after the encounter's label.
    pub encounter_notes: Vec<String>,
    /// Impulses of an impulsive comparator, drawn as red triangles; may be empty.
    pub impulses: Vec<Marker>,
}

/// Writes `<stem>.png` and `<stem>.svg`: the x–y projection of a trajectory.
///
/// Both axes span the same range and the plotting area is square, so circles look
/// round. Legs are numbered from 1 in the legend ("leg 1", …); with more legs than
/// palette colours they share one legend row. Sail segments are coloured by cone angle
/// (viridis, face-on darkest) with the colour bar "cone angle a (deg)" right of the plot;
/// every segment with a non-zero push gets one arrow (a shaft and a filled head) from its
/// midpoint, the longest 8 % of the plot's side, the others in proportion (one that rounds
/// to no length at all is left out), and the legend names the longest arrow's acceleration. The encounter notes are listed in a box
/// under the legend.
///
/// # Errors
/// [`FigureError::Empty`] with neither legs, sail segments nor orbits,
/// [`FigureError::Invalid`] for a curve of fewer than two points or a too-small canvas,
/// [`FigureError::DimensionMismatch`] for notes that are not one per encounter,
/// [`FigureError::NonFinite`] for any NaN or infinite number, and I/O or rendering errors
/// naming the file.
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

/// The lower-left and upper-right corners of a view, in AU.
type View = ([f64; 2], [f64; 2]);

/// Lower-left and upper-right corner of the square view holding `points` and the origin,
/// with a margin of 3 % of the span on every side.
fn square_view<'a>(points: impl Iterator<Item = &'a [f64; 2]>) -> View {
    let (mut lo, mut hi) = ([0.0f64; 2], [0.0f64; 2]);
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

/// The labels of `markers` at their pixels, the labels of markers less than `near` pixels
/// apart (in x and in y; coinciding or overlapping labels) joined into one ("E0/E8") at the
/// first's pixel.
fn merged_labels(markers: &[((i32, i32), &str)], near: i32) -> Vec<((i32, i32), String)> {
    let mut out: Vec<((i32, i32), String)> = Vec::new();
    for &(pixel, label) in markers {
        let close = |p: &(i32, i32)| (p.0 - pixel.0).abs() < near && (p.1 - pixel.1).abs() < near;
        match out.iter_mut().find(|(p, _)| close(p)) {
            Some((_, text)) if !label.is_empty() => {
                text.push('/');
                text.push_str(label);
            }
            Some(_) => {}
            None => out.push((pixel, label.to_string())),
        }
    }
    out
}

impl TrajectoryFigure {
    fn validate(&self) -> Result<(), FigureError> {
        if self.legs.is_empty() && self.planet_orbits.is_empty() && self.sail_segment_count() == 0 {
            return Err(FigureError::Empty {
                what: "trajectory figure has neither legs, sail segments nor planet orbits".into(),
            });
        }
        for orbit in &self.planet_orbits {
            check_polyline(&format!("orbit \"{}\"", orbit.name), &orbit.points, 2)?;
        }
        for (i, leg) in self.legs.iter().enumerate() {
            check_polyline(&format!("leg {}", i + 1), leg, 2)?;
        }
        if let Some(sail) = &self.sail {
            sail.validate()?;
        }
        if !self.encounter_notes.is_empty() && self.encounter_notes.len() != self.encounters.len() {
            return Err(FigureError::DimensionMismatch {
                what: "encounter notes (one per encounter or none)".into(),
                expected: self.encounters.len(),
                found: self.encounter_notes.len(),
            });
        }
        check_markers("encounter", &self.encounters)?;
        check_markers("impulse", &self.impulses)
    }

    fn sail_segment_count(&self) -> usize {
        self.sail.as_ref().map_or(0, |s| s.segments.len())
    }

    /// Every drawn point but the arrow tips.
    fn points(&self) -> impl Iterator<Item = &[f64; 2]> {
        let sail = self.sail.iter().flat_map(|s| &s.segments);
        self.planet_orbits
            .iter()
            .flat_map(|o| o.points.iter())
            .chain(self.legs.iter().flatten())
            .chain(sail.flat_map(|s| s.points.iter()))
            .chain(self.encounters.iter().map(|m| &m.position))
            .chain(self.impulses.iter().map(|m| &m.position))
    }

    /// The square view holding everything, and the push arrows `(tail, tip)`: the longest
    /// [`LONGEST_ARROW`] of the side of the view without them (the view then grows to hold
    /// their tips).
    fn view_and_arrows(&self) -> (View, Vec<Arrow>) {
        let (lo, hi) = square_view(self.points());
        let arrows = match &self.sail {
            Some(sail) => sail.arrows(LONGEST_ARROW * (hi[0] - lo[0])),
            None => Vec::new(),
        };
        let view = square_view(self.points().chain(arrows.iter().map(|a| &a.1)));
        (view, arrows)
    }

    fn legend_entries(&self, theme: &Theme, with_arrows: bool) -> Vec<Entry> {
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
            label: format!("{} orbit", o.name),
            swatch: Swatch::Line {
                color: ORBIT_GREY,
                width: theme.px(1.5),
                dash: orbit_dash(i),
                marker: None,
            },
        }));
        if !self.legs.is_empty() {
            entries.extend(legend::leg_entries(self.legs.len(), theme.px(2.2)));
        }
        if let Some(sail) = self.sail.as_ref().filter(|s| !s.segments.is_empty()) {
            entries.push(Entry {
                label: "sail arc (colour: cone angle)".into(),
                swatch: Swatch::Gradient(cone_colormap),
            });
            if with_arrows {
                entries.push(Entry {
                    label: sail.push_label(),
                    swatch: Swatch::Arrow(SAIL_PUSH_COLOR),
                });
            }
        }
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

    /// The list of encounters beside the plot: each one's label and note.
    fn encounter_key(&self) -> Vec<Entry> {
        (self.encounters.iter().zip(&self.encounter_notes))
            .map(|(marker, note)| Entry {
                label: note.clone(),
                swatch: Swatch::Tag(marker.label.clone()),
            })
            .collect()
    }
}

impl Draw for TrajectoryFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let theme = Theme::new(root.dim_in_pixel());
        let layout = Layout::new(&theme);
        let body = titled(root, &self.title, &theme)?;
        let ((lo, hi), arrows) = self.view_and_arrows();
        let entries = self.legend_entries(&theme, !arrows.is_empty());
        let key = self.encounter_key();
        let legend_space = legend::reserved_space(
            root,
            &[&entries[..], &key[..]].concat(),
            &theme,
            layout.margin,
        )?;
        let colorbar = (self.sail_segment_count() > 0).then(cone_colorbar);
        let bar_space = match &colorbar {
            Some(bar) => bar.width(root, &theme)? + layout.margin,
            None => 0,
        };
        let right_space = legend_space + bar_space;

        // Fit the largest square plotting area, centred, beside the colour bar and legend.
        let (w, h) = body.dim_in_pixel();
        let avail_w = w.saturating_sub(layout.y_label_area + 2 * layout.margin + right_space);
        let avail_h = h.saturating_sub(layout.x_label_area + 2 * layout.margin);
        let side = avail_w.min(avail_h);
        let (extra_w, extra_h) = (avail_w - side, avail_h - side);
        let mut chart = ChartBuilder::on(&body)
            .margin_left(layout.margin + extra_w / 2)
            .margin_right(layout.margin + right_space + extra_w - extra_w / 2)
            .margin_top(layout.margin + extra_h / 2)
            .margin_bottom(layout.margin + extra_h - extra_h / 2)
            .x_label_area_size(layout.x_label_area)
            .y_label_area_size(layout.y_label_area)
            .build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])?;
        // the two axes span the same length but not the same values, so plotters may tick
        // them with different steps: one labeler each
        let (x_ticks, y_ticks) = (tick_labeler((lo[0], hi[0])), tick_labeler((lo[1], hi[1])));
        let (x_desc, y_desc) = (
            axis_label("x", &self.length_unit),
            axis_label("y", &self.length_unit),
        );
        style_mesh(
            &mut chart.configure_mesh(),
            &theme,
            (&x_desc, &y_desc),
            &x_ticks,
            &y_ticks,
        )
        .draw()?;

        self.draw_curves(&mut chart, &theme)?;
        for (tail, tip) in &arrows {
            draw_arrow(
                root,
                chart.backend_coord(&(tail[0], tail[1])),
                chart.backend_coord(&(tip[0], tip[1])),
                theme.px(1.5),
                theme.px(8.0),
                SAIL_PUSH_COLOR,
            )?;
        }
        self.draw_markers(root, &chart, &theme)?;

        let (x_range, y_range) = chart.plotting_area().get_pixel_range();
        draw_frame(root, (x_range.clone(), y_range.clone()), &theme)?;
        if let Some(bar) = &colorbar {
            bar.draw(
                root,
                x_range.end + layout.margin as i32,
                y_range.clone(),
                &theme,
            )?;
        }
        let origin = (
            x_range.end + (bar_space + layout.margin) as i32,
            y_range.start,
        );
        let bottom = root.dim_in_pixel().1 as i32 - layout.margin as i32;
        legend::draw_stacked(root, origin, &[&entries, &key], bottom, &theme)
    }
}

impl TrajectoryFigure {
    /// Planet orbits (light grey, dashed by index), legs (coloured by index) and sail
    /// segments (coloured by cone angle).
    fn draw_curves<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        theme: &Theme,
    ) -> DrawResult<DB> {
        for (i, orbit) in self.planet_orbits.iter().enumerate() {
            let closed = orbit.points.iter().chain(orbit.points.first());
            let points = closed.map(|p| (p[0], p[1]));
            let style = ORBIT_GREY.stroke_width(theme.px(1.2));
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
        for segment in self.sail.iter().flat_map(|s| &s.segments) {
            chart.draw_series(LineSeries::new(
                segment.points.iter().map(|p| (p[0], p[1])),
                cone_color(segment.cone_deg).stroke_width(theme.px(2.6)),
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
        let right_edge = chart.plotting_area().get_pixel_range().0.end;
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
            let pixels: Vec<((i32, i32), &str)> = markers
                .iter()
                .map(|m| (to_pixel(&m.position), m.label.as_str()))
                .collect();
            for (pixel, _) in &pixels {
                draw_marker(root, shape, *pixel, radius, color)?;
            }
            for (pixel, label) in merged_labels(&pixels, theme.px(12.0) as i32) {
                draw_marker_label(root, &label, pixel, offset, &font, right_edge)?;
            }
        }
        Ok(())
    }
}
