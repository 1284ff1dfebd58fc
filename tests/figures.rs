//! Figure module: every figure type is written as PNG and SVG from synthetic data,
//! and bad input is refused with a clear error.
//!
//! Set `SAILCYCLER_FIGURE_DIR=/some/dir` to keep copies of the figures for looking at.

#[path = "common/circle.rs"]
mod circle;
use circle::circle;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

use sailcycler::report::figure::{
    heatmap, line_plot, radius_vs_time, trajectory_xy, CellFormat, FigureError, HeatmapAxis,
    HeatmapFigure, LinePlotFigure, Marker, NamedCurve, NamedValue, RadiusFigure, Series,
    TrajectoryFigure,
};

const EARTH_AU: f64 = 1.0;
const MARS_AU: f64 = 1.52;

/// Earth–Mars transfer ellipse (perihelion 1 AU, aphelion 1.52 AU), one revolution
/// sampled in eccentric anomaly: `[t_days, r, x, y]`.
fn ellipse_samples(n: usize) -> Vec<[f64; 4]> {
    let a = 0.5 * (EARTH_AU + MARS_AU);
    let e = (MARS_AU - EARTH_AU) / (MARS_AU + EARTH_AU);
    let b = a * (1.0 - e * e).sqrt();
    let period_days = 365.25 * a.powf(1.5);
    (0..=n)
        .map(|k| {
            let ecc = TAU * k as f64 / n as f64;
            let mean = ecc - e * ecc.sin();
            [
                period_days * mean / TAU,
                a * (1.0 - e * ecc.cos()),
                a * (ecc.cos() - e),
                b * ecc.sin(),
            ]
        })
        .collect()
}

/// The samples split into `legs` consecutive legs sharing their end points.
fn split<T: Copy>(samples: &[T], legs: usize) -> Vec<Vec<T>> {
    let per = (samples.len() - 1) / legs;
    (0..legs)
        .map(|l| {
            let end = if l + 1 == legs {
                samples.len()
            } else {
                (l + 1) * per + 1
            };
            samples[l * per..end].to_vec()
        })
        .collect()
}

fn orbits() -> Vec<NamedCurve> {
    vec![
        NamedCurve {
            name: "Earth".into(),
            points: circle(EARTH_AU, 256),
        },
        NamedCurve {
            name: "Mars".into(),
            points: circle(MARS_AU, 256),
        },
    ]
}

fn trajectory_figure(n_legs: usize) -> TrajectoryFigure {
    let samples = ellipse_samples(360);
    let legs: Vec<Vec<[f64; 2]>> = split(&samples, n_legs)
        .into_iter()
        .map(|leg| leg.iter().map(|s| [s[2], s[3]]).collect())
        .collect();
    let half = samples.len() / 2;
    TrajectoryFigure {
        title: format!("Earth–Mars cycler, {n_legs} legs"),
        size: (1000, 760),
        length_unit: "AU".into(),
        star_name: "Sun".into(),
        planet_orbits: orbits(),
        sail: None,
        encounter_notes: vec![],
        encounters: vec![
            Marker {
                label: "E0".into(),
                position: [samples[0][2], samples[0][3]],
            },
            Marker {
                label: "M1".into(),
                position: [samples[half][2], samples[half][3]],
            },
        ],
        impulses: legs
            .iter()
            .skip(1)
            .map(|leg| Marker {
                label: String::new(),
                position: leg[0],
            })
            .collect(),
        legs,
    }
}

fn radius_figure() -> RadiusFigure {
    let samples = ellipse_samples(360);
    let legs = split(&samples, 3)
        .into_iter()
        .map(|leg| leg.iter().map(|s| [s[0], s[1]]).collect())
        .collect();
    let at = |k: usize| [samples[k][0], samples[k][1]];
    RadiusFigure {
        title: "Heliocentric distance".into(),
        size: (1000, 600),
        length_unit: "AU".into(),
        time_unit: "days".into(),
        legs,
        planet_radii: vec![
            NamedValue {
                name: "Earth".into(),
                value: EARTH_AU,
            },
            NamedValue {
                name: "Mars".into(),
                value: MARS_AU,
            },
        ],
        encounters: vec![
            Marker {
                label: "E0".into(),
                position: at(0),
            },
            Marker {
                label: "M1".into(),
                position: at(180),
            },
            Marker {
                label: "E2".into(),
                position: at(360),
            },
        ],
    }
}

fn heatmap_figure() -> HeatmapFigure {
    let x = vec![3.0, 4.0, 5.0, 6.0, 7.0];
    let y = vec![2.0, 3.0, 4.0, 5.0];
    let values = y
        .iter()
        .enumerate()
        .map(|(j, vy)| {
            x.iter()
                .enumerate()
                .map(|(i, vx)| match (i, j) {
                    (0, 0) | (4, 2) => None,
                    _ => Some(0.08 / (1.0 + 0.15 * vx + 0.1 * vy)),
                })
                .collect()
        })
        .collect();
    HeatmapFigure {
        title: "Minimum lightness number".into(),
        size: (900, 650),
        x: HeatmapAxis {
            name: "v∞ upper Earth".into(),
            unit: "km/s".into(),
            values: x,
        },
        y: HeatmapAxis {
            name: "v∞ upper Mars".into(),
            unit: "km/s".into(),
            values: y,
        },
        values,
        colorbar_label: "β".into(),
        value_range: None,
        annotate: Some(CellFormat::Fixed(4)),
        missing_label: "no solution".into(),
    }
}

fn convergence_figure() -> LinePlotFigure {
    let history = |rate: f64, start: f64| Series {
        name: format!("rate {rate}"),
        points: (0..15).map(|k| [k as f64, start * rate.powi(k)]).collect(),
        joined: true,
    };
    LinePlotFigure {
        title: "SCP convergence".into(),
        size: (900, 600),
        x_label: "iteration".into(),
        y_label: "constraint violation".into(),
        series: vec![history(0.3, 1.0), history(0.5, 3.0), history(0.1, 0.2)],
        log_y: true,
    }
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |r: std::ops::Range<usize>| u32::from_be_bytes(bytes[r].try_into().unwrap());
    (be(16..20), be(20..24))
}

/// Checks both files of `stem` and keeps copies if `SAILCYCLER_FIGURE_DIR` is set.
fn check_outputs(stem: &Path, size: (u32, u32), svg_texts: &[&str]) {
    let png = std::fs::read(stem.with_extension("png")).expect("PNG written");
    assert!(png.len() > 1000, "PNG suspiciously small");
    assert_eq!(png_size(&png), size);
    let svg = std::fs::read_to_string(stem.with_extension("svg")).expect("SVG written");
    assert!(svg.starts_with("<svg"), "not an SVG");
    for text in svg_texts {
        assert!(svg.contains(text), "SVG lacks the text {text:?}");
    }
    if let Some(dir) = std::env::var_os("SAILCYCLER_FIGURE_DIR") {
        for ext in ["png", "svg"] {
            let file = stem.with_extension(ext);
            std::fs::copy(&file, PathBuf::from(&dir).join(file.file_name().unwrap())).unwrap();
        }
    }
}

#[test]
fn trajectory_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("trajectory");
    let figure = trajectory_figure(3);
    trajectory_xy(&stem, &figure).unwrap();
    check_outputs(
        &stem,
        figure.size,
        &["x (AU)", "y (AU)", "Earth", "Mars", "leg 3", "E0", "M1"],
    );
}

#[test]
fn trajectory_with_many_legs_collapses_legend() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("trajectory_many_legs");
    let mut figure = trajectory_figure(12);
    figure.size = (800, 800);
    trajectory_xy(&stem, &figure).unwrap();
    check_outputs(&stem, figure.size, &["x (AU)", "legs 1–12"]);
    let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
    assert!(!svg.contains("leg 11"), "legend was not collapsed");
}

#[test]
fn radius_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("radius");
    let figure = radius_figure();
    radius_vs_time(&stem, &figure).unwrap();
    check_outputs(&stem, figure.size, &["t (days)", "r (AU)", "Mars", "E2"]);
}

#[test]
fn heatmap_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("heatmap");
    let figure = heatmap_figure();
    heatmap(&stem, &figure).unwrap();
    check_outputs(
        &stem,
        figure.size,
        &[
            "v∞ upper Earth (km/s)",
            "v∞ upper Mars (km/s)",
            "β",
            "no solution",
        ],
    );
}

#[test]
fn dense_uneven_heatmap_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("heatmap_dense");
    let x: Vec<f64> = (0..14).map(|i| 0.5 * f64::from(i).powf(1.3)).collect();
    let y: Vec<f64> = (0..10).map(|j| 1.0 + 0.25 * f64::from(j)).collect();
    let values = y
        .iter()
        .map(|vy| {
            x.iter()
                .map(|vx| (vx + vy < 9.0).then(|| 1e-3 * (1.0 + vx * vy)))
                .collect()
        })
        .collect();
    let figure = HeatmapFigure {
        title: String::new(),
        size: (1100, 700),
        x: HeatmapAxis {
            name: "Δt".into(),
            unit: "years".into(),
            values: x,
        },
        y: HeatmapAxis {
            name: "a".into(),
            unit: String::new(),
            values: y,
        },
        values,
        colorbar_label: "β".into(),
        value_range: Some((0.0, 0.05)),
        annotate: Some(CellFormat::Scientific(1)),
        missing_label: "failed".into(),
    };
    heatmap(&stem, &figure).unwrap();
    check_outputs(&stem, figure.size, &["Δt (years)", "failed"]);
}

#[test]
fn log_line_plot_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("convergence");
    let figure = convergence_figure();
    line_plot(&stem, &figure).unwrap();
    check_outputs(
        &stem,
        figure.size,
        &["iteration", "constraint violation", "rate 0.5"],
    );
}

#[test]
fn linear_line_plot_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("beta_vs_pairs");
    let figure = LinePlotFigure {
        title: "β against number of encounter pairs".into(),
        size: (800, 560),
        x_label: "n_pairs".into(),
        y_label: "β".into(),
        series: vec![Series {
            name: String::new(),
            points: vec![[1.0, 0.052], [2.0, 0.041], [3.0, 0.037], [4.0, 0.036]],
            joined: true,
        }],
        log_y: false,
    };
    line_plot(&stem, &figure).unwrap();
    check_outputs(&stem, figure.size, &["n_pairs", "β"]);
}

#[test]
fn stem_keeps_dots_in_file_name() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("fig.v2");
    line_plot(&stem, &convergence_figure()).unwrap();
    assert!(dir.path().join("fig.v2.png").is_file());
    assert!(dir.path().join("fig.v2.svg").is_file());
}

#[test]
fn empty_heatmap_is_refused() {
    let mut figure = heatmap_figure();
    figure.x.values.clear();
    figure.values = vec![Vec::new(); figure.y.values.len()];
    let err = heatmap("/nonexistent/never", &figure).unwrap_err();
    assert!(matches!(err, FigureError::Empty { .. }), "{err}");
    assert!(err.to_string().contains("no values"), "{err}");
}

#[test]
fn mismatched_heatmap_grid_is_refused() {
    let mut figure = heatmap_figure();
    figure.values[2].pop();
    let err = heatmap("/nonexistent/never", &figure).unwrap_err();
    match err {
        FigureError::DimensionMismatch {
            expected, found, ..
        } => assert_eq!((expected, found), (5, 4)),
        other => panic!("wrong error: {other}"),
    }

    let mut figure = heatmap_figure();
    figure.values.pop();
    let err = heatmap("/nonexistent/never", &figure).unwrap_err();
    assert!(
        matches!(err, FigureError::DimensionMismatch { .. }),
        "{err}"
    );
}

#[test]
fn non_finite_values_are_refused() {
    let mut figure = heatmap_figure();
    figure.values[1][1] = Some(f64::NAN);
    let err = heatmap("/nonexistent/never", &figure).unwrap_err();
    assert!(matches!(err, FigureError::NonFinite { .. }), "{err}");
    assert!(err.to_string().contains("values[1][1]"), "{err}");

    let mut figure = trajectory_figure(3);
    figure.legs[1][4][0] = f64::INFINITY;
    let err = trajectory_xy("/nonexistent/never", &figure).unwrap_err();
    assert!(err.to_string().contains("leg 2"), "{err}");

    let mut figure = radius_figure();
    figure.planet_radii[0].value = f64::NAN;
    let err = radius_vs_time("/nonexistent/never", &figure).unwrap_err();
    assert!(matches!(err, FigureError::NonFinite { .. }), "{err}");

    let mut figure = convergence_figure();
    figure.series[0].points[3][1] = f64::NAN;
    let err = line_plot("/nonexistent/never", &figure).unwrap_err();
    assert!(matches!(err, FigureError::NonFinite { .. }), "{err}");
}

#[test]
fn other_bad_input_is_refused() {
    let mut figure = convergence_figure();
    figure.series[1].points[0][1] = 0.0;
    let err = line_plot("/nonexistent/never", &figure).unwrap_err();
    assert!(err.to_string().contains("log axis"), "{err}");

    let mut figure = heatmap_figure();
    figure.y.values.swap(0, 1);
    let err = heatmap("/nonexistent/never", &figure).unwrap_err();
    assert!(err.to_string().contains("strictly increasing"), "{err}");

    let mut figure = trajectory_figure(3);
    figure.legs.clear();
    figure.planet_orbits.clear();
    let err = trajectory_xy("/nonexistent/never", &figure).unwrap_err();
    assert!(matches!(err, FigureError::Empty { .. }), "{err}");

    let mut figure = radius_figure();
    figure.size = (0, 600);
    let err = radius_vs_time("/nonexistent/never", &figure).unwrap_err();
    assert!(err.to_string().contains("too small"), "{err}");
}

#[test]
fn unwritable_path_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("missing_dir").join("plot");
    let err = line_plot(&stem, &convergence_figure()).unwrap_err();
    assert!(matches!(err, FigureError::Io { .. }), "{err}");
    assert!(err.to_string().contains("missing_dir/plot.png"), "{err}");
}
