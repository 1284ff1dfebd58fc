//! The figures of a study: β heatmap (S1, S3; axes as in the source paper, a labelled colour
//! bar, cells without a feasible solution crossed and explained), β vs n_pairs (S2), β vs
//! departure date (`t0_sweep`), trajectories (sail push and cone angle) and r(t) of chosen
//! cells.

use super::departure::Departure;
use super::{CellResult, CellSpec, StudyConfig, StudyKind};
use crate::config::{SailMode, SailsConfig};
use crate::error::{Error, Result};
use crate::report::figure::{self, CellFormat, HeatmapAxis, HeatmapFigure, LinePlotFigure, Series};
use crate::report::plots::write_solution_figures;
use std::path::Path;

/// Write the figures of the finished cells `results` of the study `cfg` to `<out>/figures/`.
pub(super) fn write_figures(cfg: &StudyConfig, out: &Path, results: &[CellResult]) -> Result<()> {
    let s = &cfg.study;
    let cells = cfg.cells()?;
    let fig_dir = out.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|source| Error::Io {
        path: fig_dir.clone(),
        source,
    })?;
    if let StudyKind::T0Sweep { .. } = s.kind {
        return departure_figures(cfg, &cells, &fig_dir, results);
    }
    let self_cycler = matches!(s.kind, StudyKind::SelfCycler { .. });
    let objective = cfg.problem.sails.objective_label();
    // the two axes of a grid study's heatmap (none for the extension's line of cells)
    let grid = match &s.kind {
        StudyKind::SelfCycler {
            n_legs,
            vinf_lower_km_s,
            ..
        } => Some((
            heatmap_axis("v∞ lower bound", "km/s", vinf_lower_km_s.clone()),
            heatmap_axis(
                "number of legs Nℓ",
                "",
                n_legs.iter().map(|&n| n as f64).collect(),
            ),
        )),
        StudyKind::Continuation {
            planets: [a, b],
            vinf_upper_a_km_s,
            vinf_upper_b_km_s,
            ..
        } => Some((
            heatmap_axis(&format!("v∞ cap at {a}"), "km/s", vinf_upper_a_km_s.clone()),
            heatmap_axis(&format!("v∞ cap at {b}"), "km/s", vinf_upper_b_km_s.clone()),
        )),
        StudyKind::Extension { .. } | StudyKind::T0Sweep { .. } => None,
    };
    match grid {
        Some((x, y)) => {
            // heatmap values[row j][col i]: self-cycler rows = n_legs (index.0), cols = v (index.1)
            let value = |col: usize, row: usize| {
                let idx = if self_cycler { (row, col) } else { (col, row) };
                results.iter().find(|r| r.index == idx).and_then(|r| r.beta)
            };
            let values = (0..y.values.len())
                .map(|row| (0..x.values.len()).map(|col| value(col, row)).collect())
                .collect();
            let hm = HeatmapFigure {
                title: format!("{}: minimum {}", s.name, objective),
                size: (950, 760),
                x,
                y,
                values,
                colorbar_label: colorbar_label(&cfg.problem.sails),
                value_range: None,
                annotate: Some(CellFormat::Fixed(4)),
                missing_label: "no feasible solution (no trial passed the independent validation)"
                    .into(),
            };
            figure::heatmap(fig_dir.join("beta_heatmap"), &hm)?;
            // example trajectories: the lowest and the highest feasible β
            let mut feasible: Vec<&CellResult> =
                results.iter().filter(|r| r.beta.is_some()).collect();
            feasible.sort_by(|a, b| {
                a.beta
                    .partial_cmp(&b.beta)
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            let mut chosen: Vec<&CellResult> = feasible.iter().take(1).copied().collect();
            if let Some(last) = feasible.last() {
                if chosen.first().is_none_or(|c| c.key != last.key) {
                    chosen.push(last);
                }
            }
            for r in chosen {
                cell_figure(&cells, r, &fig_dir, &s.name)?;
            }
        }
        None => {
            let points: Vec<[f64; 2]> = results
                .iter()
                .filter_map(|r| r.beta.map(|b| [r.axes.0, b]))
                .collect();
            if points.len() >= 2 {
                figure::line_plot(
                    fig_dir.join("beta_vs_n_pairs"),
                    &LinePlotFigure {
                        title: format!("{}: stop-over cyclers", s.name),
                        size: (800, 500),
                        x_label: "synodic periods n_pairs".into(),
                        y_label: format!("minimum {objective}"),
                        series: vec![Series {
                            name: objective.into(),
                            points,
                            joined: true,
                        }],
                        log_y: false,
                    },
                )?;
            }
            for r in results.iter().filter(|r| r.beta.is_some()) {
                cell_figure(&cells, r, &fig_dir, &s.name)?;
            }
        }
    }
    Ok(())
}

/// A heatmap axis over the grid `values` of the quantity `name` in `unit`.
fn heatmap_axis(name: &str, unit: &str, values: Vec<f64>) -> HeatmapAxis {
    HeatmapAxis {
        name: name.into(),
        unit: unit.into(),
        values,
    }
}

/// The colour-bar label of what `sails` minimise: the one sail's "β (lightness number)", or
/// the objective of separate sails ("max(β_out, β_in)", …).
fn colorbar_label(sails: &SailsConfig) -> String {
    match sails.mode {
        SailMode::Single => "β (lightness number)".into(),
        SailMode::PerClass => sails.objective_label().into(),
    }
}

/// The trajectory figures of the cell result `r` (nothing for a cell without a solution).
fn cell_figure(cells: &[CellSpec], r: &CellResult, dir: &Path, name: &str) -> Result<()> {
    let (Some(spec), Some(x), Some(beta)) = (cells.iter().find(|c| c.key == r.key), &r.x, r.beta)
    else {
        return Ok(());
    };
    let chain = spec.problem.to_chain()?;
    write_solution_figures(
        &chain,
        x,
        dir,
        &format!("cell_{}", r.key),
        &format!("{name}, cell {}: β = {beta:.5}", r.key),
    )
}

/// The figures of a `t0_sweep`: `beta_vs_departure` — every feasible slice's β at the
/// departure epoch of its solution (Julian year, TDB), joined in date order, the slices not
/// converged (β a validated upper bound) marked again — and the trajectory of the lowest-β
/// slice.
fn departure_figures(
    cfg: &StudyConfig,
    cells: &[CellSpec],
    dir: &Path,
    results: &[CellResult],
) -> Result<()> {
    let mut all = Vec::new();
    let mut open = Vec::new();
    for r in results {
        let (Some(spec), Some(x), Some(beta)) =
            (cells.iter().find(|c| c.key == r.key), &r.x, r.beta)
        else {
            continue;
        };
        let Some(d) = Departure::of(spec, x)? else {
            continue;
        };
        all.push([d.julian_year, beta]);
        if r.converged != Some(true) {
            open.push([d.julian_year, beta]);
        }
    }
    if all.is_empty() {
        return Ok(());
    }
    all.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let mut series = vec![Series {
        name: "lowest β of the slice".into(),
        points: all,
        joined: true,
    }];
    if !open.is_empty() {
        series.push(Series {
            name: "not converged (upper bound)".into(),
            points: open,
            joined: false,
        });
    }
    figure::line_plot(
        dir.join("beta_vs_departure"),
        &LinePlotFigure {
            title: format!(
                "{}: minimum {} by departure",
                cfg.study.name,
                cfg.problem.sails.objective_label()
            ),
            size: (900, 520),
            x_label: "departure (year, TDB)".into(),
            y_label: format!("minimum {}", cfg.problem.sails.objective_label()),
            series,
            log_y: false,
        },
    )?;
    let best = results.iter().filter(|r| r.beta.is_some()).min_by(|a, b| {
        a.beta
            .partial_cmp(&b.beta)
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    match best {
        Some(r) => cell_figure(cells, r, dir, &cfg.study.name),
        None => Ok(()),
    }
}
