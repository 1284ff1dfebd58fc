//! Figures of a solved transfer (feature `plots`):
//!
//! * `<name>_xy`: the x–y trajectory with the osculating orbits of the start and the target
//!   state (one revolution each, when elliptic), every sail segment coloured by its cone
//!   angle |a| with an arrow of its sail acceleration `β cos²a / r² n̂` at its mid-time, and
//!   the departure and arrival marked;
//! * `<name>_r`: the heliocentric distance r(t), departure and arrival marked;
//! * `<name>_steering`: the cone and clock angle of every segment against time (the
//!   zero-order hold drawn as steps), a negative cone shown as `(|a|, c + 180°)`, the same
//!   sail direction, so that `0 ≤ a ≤ 90°` and `0 ≤ c < 360°`.
//!
//! Lengths are in AU and times in days for a transfer of a star system
//! ([`TransferProblem::time_unit_days`] given), else in the problem's own units L and TU
//! (μ = 1); the push is in mm/s² or L/TU².

use super::nlp::{Point, TransferProblem};
use crate::dynamics::{sail_acceleration, SailControl};
use crate::error::Result;
use crate::kepler;
use crate::leg::Arc;
use crate::propagate::Tolerances;
use crate::report::figure::{
    self, LinePlotFigure, Marker, NamedCurve, RadiusFigure, SailLayer, SailSegment, Series,
    TrajectoryFigure,
};
use crate::report::plots::segment_samples;
use crate::units::{AU_KM, DAY_S};
use nalgebra::Vector6;
use std::path::Path;

/// Samples per zero-order-hold segment; even, so that one falls on each segment's mid-time
/// (a transfer's segments can span a revolution: TOPS P3 has 5 TU each).
const SAMPLES_PER_SEGMENT: usize = 64;

/// Points of an osculating orbit drawn over one revolution.
const ORBIT_POINTS: usize = 240;

/// The units the figures are drawn in.
struct FigureUnits {
    /// Name of the length unit on the axes.
    length: &'static str,
    /// Name of the time unit on the axes.
    time: &'static str,
    /// Time unit per problem time unit.
    time_scale: f64,
    /// Name of the acceleration unit of the push arrows.
    push: &'static str,
    /// Push unit per problem acceleration unit.
    push_scale: f64,
}

impl FigureUnits {
    fn of(problem: &TransferProblem) -> Self {
        match problem.time_unit_days() {
            Some(days) => {
                let tu_s = days * DAY_S;
                Self {
                    length: "AU",
                    time: "days",
                    time_scale: days,
                    push: "mm/s²",
                    push_scale: 1e3 * AU_KM * 1e3 / (tu_s * tu_s),
                }
            }
            None => Self {
                length: "L",
                time: "TU",
                time_scale: 1.0,
                push: "L/TU²",
                push_scale: 1.0,
            },
        }
    }
}

/// Write `<dir>/<name>_xy`, `<dir>/<name>_r` and `<dir>/<name>_steering` (PNG and SVG) of
/// the transfer `y` of `problem`.
pub fn write_transfer_figures(
    problem: &TransferProblem,
    y: &[f64],
    dir: &Path,
    name: &str,
    title: &str,
) -> Result<()> {
    let units = FigureUnits::of(problem);
    let point = problem.point(y);
    let input = point.input();
    let tol = Tolerances::new(1e-12);
    let (mut arc, backward) =
        crate::leg::sample(&problem.shape, &input, SAMPLES_PER_SEGMENT, &tol)?;
    arc.extend(backward);
    let times = &point.times;
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let segments = sail_segments(&point, &arc, &units)?;
    let ends = [
        ("D", "departure", t0, point.start.x),
        ("A", "arrival", t1, point.target.x),
    ];
    let xy = TrajectoryFigure {
        title: title.to_string(),
        size: (1300, 880),
        length_unit: units.length.into(),
        star_name: "central body".into(),
        planet_orbits: [("start", &point.start.x), ("target", &point.target.x)]
            .into_iter()
            .filter_map(|(label, x)| osculating_orbit(label, x))
            .collect(),
        legs: vec![],
        sail: Some(SailLayer {
            segments,
            push_unit: units.push.into(),
        }),
        encounters: ends
            .iter()
            .map(|(label, _, _, x)| Marker {
                label: (*label).into(),
                position: [x[0], x[1]],
            })
            .collect(),
        encounter_notes: ends
            .iter()
            .map(|(_, what, t, _)| {
                format!("{what}, t = {:.4} {}", t * units.time_scale, units.time)
            })
            .collect(),
        impulses: vec![],
    };
    figure::trajectory_xy(dir.join(format!("{name}_xy")), &xy)?;
    let radius = RadiusFigure {
        title: title.to_string(),
        size: (1000, 520),
        length_unit: units.length.into(),
        time_unit: units.time.into(),
        legs: vec![arc
            .iter()
            .map(|(t, s)| [t * units.time_scale, s.fixed_rows::<3>(0).norm()])
            .collect()],
        planet_radii: vec![],
        encounters: ends
            .iter()
            .map(|(_, label, t, x)| Marker {
                label: (*label).into(),
                position: [t * units.time_scale, x.fixed_rows::<3>(0).norm()],
            })
            .collect(),
    };
    figure::radius_vs_time(dir.join(format!("{name}_r")), &radius)?;
    let steering = steering_figure(&point, &units, title);
    figure::line_plot(dir.join(format!("{name}_steering")), &steering)?;
    Ok(())
}

/// The sail segments of the sampled `arc` of `point`: the samples within each segment, its
/// |cone| and its push `β cos²a / r² n̂` at the sample nearest its mid-time, in the figure's
/// units.
fn sail_segments(point: &Point, arc: &Arc, units: &FigureUnits) -> Result<Vec<SailSegment>> {
    let times = &point.times;
    let mut segments = Vec::with_capacity(point.controls.len());
    for (i, &[cone, clock]) in point.controls.iter().enumerate() {
        let (inside, mid) = segment_samples(arc, times[i], times[i + 1]);
        let Some(state) = mid else {
            continue;
        };
        let control = SailControl {
            cone,
            clock,
            beta: point.beta,
        };
        let push = sail_acceleration(&state, &control)? * units.push_scale;
        segments.push(SailSegment {
            points: inside.iter().map(|(_, s)| [s[0], s[1]]).collect(),
            cone_deg: cone.abs().to_degrees(),
            midpoint: [state[0], state[1]],
            push: [push[0], push[1]],
        });
    }
    Ok(segments)
}

/// The cone and clock angle of every segment of `point` against time, as steps.
fn steering_figure(point: &Point, units: &FigureUnits, title: &str) -> LinePlotFigure {
    let times = &point.times;
    let steps = |angle: &dyn Fn([f64; 2]) -> f64| -> Vec<[f64; 2]> {
        point
            .controls
            .iter()
            .enumerate()
            .flat_map(|(i, &c)| {
                let a = angle(face_forward(c)).to_degrees();
                [
                    [times[i] * units.time_scale, a],
                    [times[i + 1] * units.time_scale, a],
                ]
            })
            .collect()
    };
    LinePlotFigure {
        title: title.to_string(),
        size: (1000, 520),
        x_label: format!("t ({})", units.time),
        y_label: "angle (deg)".into(),
        series: vec![
            Series {
                name: "cone a".into(),
                points: steps(&|c: [f64; 2]| c[0]),
                joined: true,
            },
            Series {
                name: "clock c".into(),
                points: steps(&|c: [f64; 2]| c[1]),
                joined: true,
            },
        ],
        log_y: false,
    }
}

/// The steering `[cone, clock]` with a non-negative cone: `(a, c)` and `(−a, c + π)` point
/// the sail the same way (n̂ = cos a û_r + sin a (sin c û_t + cos c û_h)); the clock is
/// wrapped into `[0, 2π)`.
fn face_forward([cone, clock]: [f64; 2]) -> [f64; 2] {
    let tau = 2.0 * std::f64::consts::PI;
    if cone < 0.0 {
        [-cone, (clock + 0.5 * tau).rem_euclid(tau)]
    } else {
        [cone, clock.rem_euclid(tau)]
    }
}

/// The x–y points of one revolution of the osculating Kepler orbit (μ = 1) of `x`, named
/// `label`; `None` for an orbit that is not elliptic (or that the propagator refuses).
fn osculating_orbit(label: &str, x: &Vector6<f64>) -> Option<NamedCurve> {
    let r = x.fixed_rows::<3>(0).norm();
    let v2 = x.fixed_rows::<3>(3).norm_squared();
    let energy = 0.5 * v2 - 1.0 / r;
    if energy >= 0.0 {
        return None;
    }
    let a = -0.5 / energy;
    let period = 2.0 * std::f64::consts::PI * a.powf(1.5);
    let step = period / ORBIT_POINTS as f64;
    let mut points = vec![[x[0], x[1]]];
    let mut z = *x;
    for _ in 0..ORBIT_POINTS {
        z = kepler::propagate(&z, step, 1.0).ok()?;
        points.push([z[0], z[1]]);
    }
    Some(NamedCurve {
        name: label.into(),
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::face_forward;

    /// n̂ in the (û_r, û_t, û_h) frame.
    fn normal([a, c]: [f64; 2]) -> [f64; 3] {
        [a.cos(), a.sin() * c.sin(), a.sin() * c.cos()]
    }

    #[test]
    fn a_negative_cone_is_shown_as_the_same_sail_direction() {
        for i in 0..200 {
            let a = -1.5 + 3.0 * (i as f64 / 199.0);
            let c = -7.0 + 0.11 * i as f64;
            let [fa, fc] = face_forward([a, c]);
            assert!((0.0..=1.5).contains(&fa), "{a} → {fa}");
            assert!(
                (0.0..2.0 * std::f64::consts::PI).contains(&fc),
                "{c} → {fc}"
            );
            let (n, m) = (normal([a, c]), normal([fa, fc]));
            for k in 0..3 {
                assert!((n[k] - m[k]).abs() < 1e-12, "({a}, {c}): {n:?} vs {m:?}");
            }
        }
    }
}
