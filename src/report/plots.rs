//! Figures of one solved chain: the x–y trajectory — planet orbits, each sail segment coloured
//! by its cone angle with an arrow of its sail acceleration, encounters tagged and listed with
//! their body and date — and r(t) with the encounters labelled by body; the x–y figure of an MIT
//! solution (impulses marked).

use super::figure::{
    self, Marker, NamedCurve, NamedValue, RadiusFigure, SailLayer, SailSegment, TrajectoryFigure,
};
use crate::chain::Chain;
use crate::dynamics::{sail_acceleration, SailControl};
use crate::error::Result;
use crate::kepler;
use crate::leg::Arc;
use crate::mit::{sv6, vec3, MitProblem};
use crate::propagate::Tolerances;
use crate::system::{Planet, StarSystem};
use nalgebra::Vector6;
use std::path::Path;

/// Samples per zero-order-hold segment of the plotted legs; even, so that one falls on each
/// segment's mid-time, where its push arrow starts.
const SAMPLES_PER_SEGMENT: usize = 12;

/// Write `<dir>/<name>_xy.{png,svg}` and `<dir>/<name>_r.{png,svg}` for decision vector `x`:
/// the x–y figure shows every sail segment coloured by its cone angle with an arrow of its
/// sail acceleration (in mm/s²), and lists every encounter with its body and date; r(t) labels
/// the encounters with their tag and body.
pub fn write_solution_figures(
    chain: &Chain,
    x: &[f64],
    dir: &Path,
    name: &str,
    title: &str,
) -> Result<()> {
    let tol = Tolerances::new(1e-12);
    let legs = chain.sample_trajectory(x, SAMPLES_PER_SEGMENT, &tol)?;
    let u = chain.system.units();
    let mut radii: Vec<NamedValue> = Vec::new();
    for p in &chain.planets {
        if !radii.iter().any(|r| r.name == p.name) {
            radii.push(NamedValue {
                name: p.name.to_string(),
                value: p.elements.a,
            });
        }
    }
    let epochs = chain.node_epochs(x);
    let xy = TrajectoryFigure {
        title: title.to_string(),
        size: (1300, 880),
        length_unit: "AU".into(),
        star_name: "star".into(),
        planet_orbits: planet_orbits(&chain.planets),
        legs: vec![],
        sail: Some(sail_layer(chain, x, &legs)?),
        encounters: encounter_markers(&chain.planets, &epochs),
        encounter_notes: encounter_notes(&chain.system, &chain.planets, &epochs),
        impulses: vec![],
    };
    figure::trajectory_xy(dir.join(format!("{name}_xy")), &xy)?;
    let rt = RadiusFigure {
        title: title.to_string(),
        size: (1000, 520),
        length_unit: "AU".into(),
        time_unit: time_unit(&chain.system),
        legs: legs
            .iter()
            .map(|leg| {
                leg.iter()
                    .map(|(t, s)| [u.nd_to_days(*t), s.fixed_rows::<3>(0).norm()])
                    .collect()
            })
            .collect(),
        planet_radii: radii,
        encounters: (0..epochs.len())
            .map(|j| {
                let planet = &chain.planets[j];
                Marker {
                    label: format!("{} {}", encounter_label(planet, j), planet.name),
                    position: [u.nd_to_days(epochs[j]), planet.state_at(epochs[j]).r.norm()],
                }
            })
            .collect(),
    };
    figure::radius_vs_time(dir.join(format!("{name}_r")), &rt)?;
    Ok(())
}

/// The sail layer of the sampled `legs` of `x`: per leg and segment, the samples within the
/// segment's time span, its cone angle, and the sail acceleration `β cos²a/r² n̂` (in mm/s²)
/// at the sample nearest its mid-time, with the leg's own β.
fn sail_layer(chain: &Chain, x: &[f64], legs: &[Arc]) -> Result<SailLayer> {
    let mm_s2 = 1e3 * chain.system.units().acceleration_m_s2();
    let mut segments = Vec::new();
    for (k, arc) in legs.iter().enumerate() {
        let lv = chain.leg_vars(x, k);
        let beta = x[chain.sail_slot(k)];
        for (i, &[cone, clock]) in lv.controls.iter().enumerate() {
            let (inside, mid) = segment_samples(arc, lv.times[i], lv.times[i + 1]);
            let Some(state) = mid else {
                continue;
            };
            let push = sail_acceleration(&state, &SailControl { cone, clock, beta })? * mm_s2;
            segments.push(SailSegment {
                points: inside.iter().map(|(_, s)| [s[0], s[1]]).collect(),
                cone_deg: cone.to_degrees(),
                midpoint: [state[0], state[1]],
                push: [push[0], push[1]],
            });
        }
    }
    Ok(SailLayer {
        segments,
        push_unit: "mm/s²".into(),
    })
}

/// The samples of a segment and the state at the one nearest its mid-time.
pub type SegmentSamples<'a> = (Vec<&'a (f64, Vector6<f64>)>, Option<Vector6<f64>>);

/// The samples of `arc` within the segment `[start, end]` (with a relative slack of 1e-9 at
/// its ends), and the state of the one nearest its mid-time (`None`: no sample inside).
pub fn segment_samples(arc: &Arc, start: f64, end: f64) -> SegmentSamples<'_> {
    let slack = 1e-9 * (1.0 + end.abs());
    let inside: Vec<&(f64, Vector6<f64>)> = arc
        .iter()
        .filter(|(t, _)| *t >= start - slack && *t <= end + slack)
        .collect();
    let mid = 0.5 * (start + end);
    let nearest = inside
        .iter()
        .min_by(|a, b| (a.0 - mid).abs().total_cmp(&(b.0 - mid).abs()))
        .map(|s| s.1);
    (inside, nearest)
}

/// The label of encounter `j` of `planet`: its initial and the node index (`E0`, `M1`, …).
fn encounter_label(planet: &Planet, j: usize) -> String {
    format!("{}{}", &planet.name[..1], j)
}

/// The x–y markers of the encounters of `planets` at the node `epochs`.
fn encounter_markers(planets: &[Planet], epochs: &[f64]) -> Vec<Marker> {
    planets
        .iter()
        .zip(epochs)
        .enumerate()
        .map(|(j, (pl, &t))| {
            let s = pl.state_at(t);
            Marker {
                label: encounter_label(pl, j),
                position: [s.r[0], s.r[1]],
            }
        })
        .collect()
}

/// The note of each encounter of `planets` at the node `epochs`: the body and the date, as in
/// `solution.json` — the TDB calendar date where `system` has a calendar ("Earth,
/// 2001-09-03"), else the day since its epoch ("Eden, day 612").
fn encounter_notes(system: &StarSystem, planets: &[Planet], epochs: &[f64]) -> Vec<String> {
    let u = system.units();
    planets
        .iter()
        .zip(epochs)
        .map(|(pl, &t)| match system.calendar_date(t) {
            Some(date) => format!("{}, {}", pl.name, calendar_day(&date)),
            None => format!("{}, day {:.0}", pl.name, u.nd_to_days(t)),
        })
        .collect()
}

/// The day of a calendar date "YYYY-MM-DDThh:mm:ss… TDB": "YYYY-MM-DD".
fn calendar_day(date: &str) -> &str {
    date.split('T').next().unwrap_or(date)
}

/// The unit of the r(t) time axis: days since the system's epoch, named by its calendar date
/// where it has one.
fn time_unit(system: &StarSystem) -> String {
    match system.calendar_date(0.0) {
        Some(epoch) => format!("days since {} TDB", calendar_day(&epoch)),
        None => "days since the epoch".into(),
    }
}

/// The x–y orbits of the distinct planets of `planets` (240 points a revolution), in order of
/// first appearance.
pub fn planet_orbits(planets: &[Planet]) -> Vec<NamedCurve> {
    let mut out: Vec<NamedCurve> = Vec::new();
    for pl in planets {
        if out.iter().any(|o| o.name == pl.name) {
            continue;
        }
        let per = pl.period();
        let points = (0..=240).map(|i| {
            let s = pl.state_at(per * i as f64 / 240.0);
            [s.r[0], s.r[1]]
        });
        out.push(NamedCurve {
            name: pl.name.to_string(),
            points: points.collect(),
        });
    }
    out
}

/// Sample a Kepler arc from `y` over `dt` in `n` steps, appending x–y points.
pub fn sample_arc(
    y: &Vector6<f64>,
    dt: f64,
    n: usize,
    pts: &mut Vec<[f64; 2]>,
) -> Result<Vector6<f64>> {
    let mut z = *y;
    for _ in 0..n {
        z = kepler::propagate(&z, dt / n as f64, 1.0)?;
        pts.push([z[0], z[1]]);
    }
    Ok(z)
}

/// The MIT trajectory figure: legs, encounters (listed with their body and date), impulses
/// (labelled with |Δv| in m/s when above 1 m/s).
pub fn mit_figure(p: &MitProblem, x: &[f64], stem: &Path, title: &str) -> Result<()> {
    let u = p.chain.system.units();
    let t = p.node_epochs(x);
    let mut legs = Vec::new();
    let mut impulses = Vec::new();
    for k in 0..p.n_legs() {
        let h = x[p.duration(k)] / p.n_seg as f64;
        let s = p.chain.planets[k].state_at(t[k]);
        let mut y = sv6(s.r, s.v + vec3(x, p.v_out(k)));
        let mut pts = vec![[y[0], y[1]]];
        for i in 0..=p.n_seg {
            let dt = if i == 0 || i == p.n_seg { 0.5 * h } else { h };
            y = sample_arc(&y, dt, 40, &mut pts)?;
            if i < p.n_seg {
                let dv = vec3(x, p.impulse(k, i));
                let m = 1000.0 * u.nd_to_kms(dv.norm());
                if m > 1.0 {
                    impulses.push(Marker {
                        label: format!("{m:.0}"),
                        position: [y[0], y[1]],
                    });
                }
                for d in 0..3 {
                    y[3 + d] += dv[d];
                }
            }
        }
        legs.push(pts);
    }
    let fig = TrajectoryFigure {
        title: title.to_string(),
        size: (1100, 850),
        length_unit: "AU".into(),
        star_name: "star".into(),
        planet_orbits: planet_orbits(&p.chain.planets),
        legs,
        sail: None,
        encounters: encounter_markers(&p.chain.planets, &t),
        encounter_notes: encounter_notes(&p.chain.system, &p.chain.planets, &t),
        impulses,
    };
    figure::trajectory_xy(stem, &fig)?;
    Ok(())
}
