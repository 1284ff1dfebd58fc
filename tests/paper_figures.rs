//! The paper's figures keep their layers: a sail trajectory shows one push arrow per pushing
//! segment and the cone-angle colour bar, its encounters are listed with body and date, r(t)
//! labels the encounters with their body, and the study heatmaps carry the source paper's axis
//! labels, the labelled colour bar and the key of the cells without a feasible solution.
//!
//! Set `SAILCYCLER_FIGURE_DIR=/some/dir` to keep copies of the figures for looking at.
#![cfg(feature = "plots")]

#[path = "common/circle.rs"]
mod circle;
use circle::circle;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

use sailcycler::config::ProblemConfig;
use sailcycler::nlp::guess::default_guess;
use sailcycler::report::figure::{
    trajectory_xy, Marker, NamedCurve, SailLayer, SailSegment, TrajectoryFigure,
};
use sailcycler::report::plots::write_solution_figures;
use sailcycler::study::{outputs::write_outputs, StudyConfig};

/// The fill of the push arrows' heads in the SVG (the figures' `SAIL_PUSH_COLOR`).
const PUSH_FILL: &str = "fill=\"#C62828\"";

/// The label of the cone-angle colour bar.
const CONE_LABEL: &str = "cone angle a (deg)";

/// Number of push-arrow heads in `svg`: filled polygons of the push colour.
fn push_arrows(svg: &str) -> usize {
    svg.split("<polygon")
        .skip(1)
        .filter(|element| {
            element
                .split("/>")
                .next()
                .is_some_and(|e| e.contains(PUSH_FILL))
        })
        .count()
}

/// Reads `<stem>.svg` (after checking `<stem>.png` exists) and keeps copies of both if
/// `SAILCYCLER_FIGURE_DIR` is set.
fn read_svg(stem: &Path) -> String {
    let png = stem.with_extension("png");
    assert!(png.is_file(), "{} not written", png.display());
    if let Some(dir) = std::env::var_os("SAILCYCLER_FIGURE_DIR") {
        for ext in ["png", "svg"] {
            let file = stem.with_extension(ext);
            std::fs::copy(&file, PathBuf::from(&dir).join(file.file_name().unwrap())).unwrap();
        }
    }
    std::fs::read_to_string(stem.with_extension("svg")).expect("SVG written")
}

/// Half a transfer ellipse from 1 AU to 1.52 AU cut into `n` segments, each pushing radially
/// outward with β cos²a / r² at its cone angle a, the last one edge-on (no push).
fn sail_transfer(n: usize) -> SailLayer {
    let (a, e) = (1.26, 0.26 / 1.26);
    // position at eccentric anomaly `u`
    let at = |u: f64| [a * (u.cos() - e), a * (1.0 - e * e).sqrt() * u.sin()];
    let segments = (0..n)
        .map(|i| {
            let (e0, e1) = (
                TAU / 2.0 * i as f64 / n as f64,
                TAU / 2.0 * (i + 1) as f64 / n as f64,
            );
            let points = (0..=8)
                .map(|q| at(e0 + (e1 - e0) * q as f64 / 8.0))
                .collect();
            let mid = at(0.5 * (e0 + e1));
            let r = mid[0].hypot(mid[1]);
            let cone_deg = if i + 1 == n { 90.0 } else { 10.0 * i as f64 };
            let push = 0.05 * cone_deg.to_radians().cos().powi(2) / (r * r);
            let push = if i + 1 == n { 0.0 } else { push };
            SailSegment {
                points,
                cone_deg,
                midpoint: mid,
                push: [push * mid[0] / r, push * mid[1] / r],
            }
        })
        .collect();
    SailLayer {
        segments,
        push_unit: "mm/s²".into(),
    }
}

fn sail_figure(n: usize) -> TrajectoryFigure {
    let layer = sail_transfer(n);
    let first = layer.segments[0].points[0];
    let last = *layer.segments[n - 1].points.last().unwrap();
    TrajectoryFigure {
        title: "Earth–Mars sail transfer".into(),
        size: (1100, 800),
        length_unit: "AU".into(),
        star_name: "Sun".into(),
        planet_orbits: vec![
            NamedCurve {
                name: "Earth".into(),
                points: circle(1.0, 256),
            },
            NamedCurve {
                name: "Mars".into(),
                points: circle(1.52, 256),
            },
        ],
        legs: vec![],
        sail: Some(layer),
        encounters: vec![
            Marker {
                label: "E0".into(),
                position: first,
            },
            Marker {
                label: "M1".into(),
                position: last,
            },
        ],
        encounter_notes: vec!["Earth, 2030-10-21".into(), "Mars, 2031-06-02".into()],
        impulses: vec![],
    }
}

#[test]
fn sail_trajectory_has_a_push_arrow_per_pushing_segment_and_the_cone_colour_bar() {
    let dir = tempfile::tempdir().unwrap();
    let n = 9;
    let stem = dir.path().join("sail_transfer");
    trajectory_xy(&stem, &sail_figure(n)).unwrap();
    let svg = read_svg(&stem);
    // n − 1 pushing segments (the edge-on one has none) and the legend's sample arrow
    assert_eq!(push_arrows(&svg), n - 1 + 1, "push arrows");
    for text in [
        CONE_LABEL,
        "sail arc (colour: cone angle)",
        "sail push (max 0.050 mm/s²)",
        "Earth orbit",
        "Mars orbit",
        "Earth, 2030-10-21",
        "Mars, 2031-06-02",
        "x (AU)",
    ] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }

    // without the sail layer: neither arrows nor colour bar
    let mut figure = sail_figure(n);
    figure.legs = figure
        .sail
        .take()
        .unwrap()
        .segments
        .into_iter()
        .map(|s| s.points)
        .collect();
    let stem = dir.path().join("no_sail");
    trajectory_xy(&stem, &figure).unwrap();
    let svg = read_svg(&stem);
    assert_eq!(push_arrows(&svg), 0);
    assert!(!svg.contains(CONE_LABEL));
}

#[test]
fn encounter_notes_must_be_one_per_encounter() {
    let mut figure = sail_figure(3);
    figure.encounter_notes.pop();
    let err = trajectory_xy("/nonexistent/never", &figure).unwrap_err();
    assert!(err.to_string().contains("encounter notes"), "{err}");
}

/// A chain of `examples/<name>.toml` and its seeded default guess.
fn example_start(name: &str) -> (sailcycler::chain::Chain, Vec<f64>) {
    let path = format!("{}/examples/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let cfg = ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let chain = cfg.to_chain().unwrap();
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
    let x = default_guess(&chain, &cfg.guess, &mut rng);
    (chain, x)
}

#[test]
fn solution_figures_show_every_segments_push_and_date_the_encounters() {
    let (chain, x) = example_start("earth_mars_jpl_2030");
    let dir = tempfile::tempdir().unwrap();
    write_solution_figures(&chain, &x, dir.path(), "eme", "E–M–E start").unwrap();
    let xy = read_svg(&dir.path().join("eme_xy"));
    let segments = chain.n_legs() * chain.shape.n_seg;
    assert_eq!(
        push_arrows(&xy),
        segments + 1,
        "one arrow per segment and the legend's"
    );
    assert!(xy.contains(CONE_LABEL));
    let epochs = chain.node_epochs(&x);
    for (planet, &t) in chain.planets.iter().zip(&epochs) {
        let date = chain.system.calendar_date(t).unwrap();
        let note = format!("{}, {}", planet.name, &date[..10]);
        assert!(xy.contains(&note), "xy figure lacks the note {note:?}");
    }
    let r = read_svg(&dir.path().join("eme_r"));
    for label in [
        "E0 Earth",
        "M1 Mars",
        "E2 Earth",
        "t (days since 2000-01-01 TDB)",
    ] {
        assert!(r.contains(label), "r(t) figure lacks {label:?}");
    }
}

/// Writes a cell file for every cell of `cfg` into `out/cells`: the cell's seeded default
/// guess as its solution with β = 0.01 (1 + i + 2j) at index (i, j), none for the cells in
/// `infeasible`.
fn write_cells(cfg: &StudyConfig, out: &Path, infeasible: &[&str]) {
    std::fs::create_dir_all(out.join("cells")).unwrap();
    for cell in cfg.cells().unwrap() {
        let chain = cell.problem.to_chain().unwrap();
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(5);
        let feasible = !infeasible.contains(&cell.key.as_str());
        let beta = 0.01 * (1 + cell.index.0 + 2 * cell.index.1) as f64;
        let x = feasible.then(|| default_guess(&chain, &cell.problem.guess, &mut rng));
        let result = serde_json::json!({
            "key": cell.key,
            "index": cell.index,
            "axes": cell.axes,
            "beta": feasible.then_some(beta),
            "solver_beta": feasible.then_some(beta),
            "source": if feasible { "trial 0" } else { "none" },
            "status": "Solve_Succeeded",
            "max_violation": feasible.then_some(1e-12),
            "feasible_trials": usize::from(feasible),
            "wall_time_s": 1.0,
            "trials": [],
            "x": x,
        });
        let path = out.join("cells").join(format!("{}.json", cell.key));
        std::fs::write(path, serde_json::to_string(&result).unwrap()).unwrap();
    }
}

/// Writes the outputs of the study `toml` with the cells of [`write_cells`] and returns the
/// figures folder.
fn study_figures(toml: &str, infeasible: &[&str], out: &Path) -> PathBuf {
    let cfg = StudyConfig::from_toml(toml).unwrap();
    write_cells(&cfg, out, infeasible);
    write_outputs(&cfg, out, true).unwrap();
    out.join("figures")
}

#[test]
fn continuation_heatmap_is_labelled_as_in_the_paper() {
    let toml = r#"[study]
kind = "continuation"
name = "S3 test"
planets = ["Earth", "Mars"]
n_pairs = 1
vinf_upper_a_km_s = [2.0, 4.0]
vinf_upper_b_km_s = [2.0, 4.0, 6.0]
trials = 1
[problem]
system = "simple"
n_seg = 4
"#;
    let dir = tempfile::tempdir().unwrap();
    let figures = study_figures(toml, &["a0_b0"], dir.path());
    let heatmap = read_svg(&figures.join("beta_heatmap"));
    for text in [
        "v∞ cap at Earth (km/s)",
        "v∞ cap at Mars (km/s)",
        "β (lightness number)",
        "no feasible solution",
    ] {
        assert!(heatmap.contains(text), "heatmap lacks {text:?}");
    }
    // the trajectories of the lowest- and highest-β cells keep their sail layer
    for key in ["a1_b0", "a1_b2"] {
        let xy = read_svg(&figures.join(format!("cell_{key}_xy")));
        assert_eq!(push_arrows(&xy), 2 * 4 + 1, "cell {key}: push arrows");
        assert!(xy.contains(CONE_LABEL), "cell {key}: no colour bar");
    }
}

#[test]
fn self_cycler_heatmap_is_labelled_as_in_the_paper() {
    let toml = r#"[study]
kind = "self_cycler"
name = "S1 test"
planet = "Earth"
n_legs = [3, 4]
vinf_lower_km_s = [0.5, 1.0]
trials = 1
[problem]
system = "simple"
n_seg = 3
"#;
    let dir = tempfile::tempdir().unwrap();
    let figures = study_figures(toml, &["n4_v1"], dir.path());
    let heatmap = read_svg(&figures.join("beta_heatmap"));
    for text in [
        "v∞ lower bound (km/s)",
        "number of legs Nℓ",
        "β (lightness number)",
        "no feasible solution",
    ] {
        assert!(heatmap.contains(text), "heatmap lacks {text:?}");
    }
}
