//! Study outputs: `grid.csv`, `summary.json` (times, machine, monotonicity counts, the
//! lowest-β slice of a `t0_sweep`),
//! `solutions/<cell>.json` (each feasible cell's best solution in named units) and the
//! figures (`study/figures.rs`, feature `plots`); the merge of shard directories.

use super::departure::Departure;
use super::{cell_path, check_fingerprint, read_cell, CellResult, StudyConfig, StudyKind};
use crate::error::{Error, Result};
use crate::nlp::validate::validate;
use crate::report::output::{write_atomic, write_json};
use crate::report::solution::SolutionReport;
use serde::Serialize;
use std::path::Path;

/// Summary of a study (`summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct StudySummary {
    /// Study name.
    pub name: String,
    /// Kind (`self_cycler`, `extension`, `continuation`, `t0_sweep`).
    pub kind: &'static str,
    /// Cells in the study.
    pub cells: usize,
    /// Cells with a result file.
    pub finished: usize,
    /// Cells with a validated feasible solution.
    pub feasible: usize,
    /// Sum of the cells' wall times \[s\].
    pub total_cell_time_s: f64,
    /// Sum of the cells' solve core-seconds (`core_seconds` of the cell files that record
    /// it; absent when none does).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub total_core_seconds: Option<f64>,
    /// Continuation: cells whose own trials did worse than a neighbour's solution.
    pub solver_worse_than_neighbour: usize,
    /// Continuation: remaining violations of β(i,j) ≤ β(i−1,j), β(i,j) ≤ β(i,j−1).
    pub monotonicity_violations: usize,
    /// Machine: logical CPUs and CPU model.
    pub machine: String,
    /// `t0_sweep`: the lowest-β slice and the count of converged slices.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t0_sweep: Option<T0SweepSummary>,
}

/// The result of a `t0_sweep` over its slices (`summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct T0SweepSummary {
    /// Slices whose reported solution passed the minimum-β stop test.
    pub converged: usize,
    /// The feasible slice of lowest β (`None` if no slice has a feasible solution).
    pub minimum: Option<SliceMinimum>,
}

/// The lowest-β slice of a `t0_sweep`.
#[derive(Debug, Clone, Serialize)]
pub struct SliceMinimum {
    /// Cell key, `t0_YYYYMMDD`.
    pub key: String,
    /// Its reported β.
    pub beta: f64,
    /// Whether that solution passed the stop test.
    pub converged: Option<bool>,
    /// Its departure.
    pub departure: Departure,
}

fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!(
        "{} × {}",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        model
    )
}

/// Load every finished cell of the study in `out`.
pub fn load_results(cfg: &StudyConfig, out: &Path) -> Result<Vec<CellResult>> {
    Ok(cfg
        .cells()?
        .iter()
        .filter_map(|c| read_cell(out, &c.key))
        .collect())
}

/// The names of a study kind's two cell axes (grid.csv's `<x>,<y>` columns).
pub fn axis_names(kind: &StudyKind) -> (&'static str, &'static str) {
    match kind {
        StudyKind::SelfCycler { .. } => ("n_legs", "vinf_lower_km_s"),
        StudyKind::Extension { .. } => ("n_pairs", "unused"),
        StudyKind::Continuation { .. } => ("vinf_upper_a_km_s", "vinf_upper_b_km_s"),
        StudyKind::T0Sweep { .. } => ("slice_from_days", "unused"),
    }
}

/// Write `grid.csv`, `summary.json`, the solution reports and (`figures`, which needs the
/// `plots` feature) the figures from the cell files in `out`.
pub fn write_outputs(cfg: &StudyConfig, out: &Path, figures: bool) -> Result<StudySummary> {
    let cells = cfg.cells()?;
    let results = load_results(cfg, out)?;
    write_atomic(
        &out.join("grid.csv"),
        grid_csv(cfg, &cells, &results)?.as_bytes(),
    )?;
    let sweep = matches!(cfg.study.kind, StudyKind::T0Sweep { .. });
    let violations = if matches!(cfg.study.kind, StudyKind::Continuation { .. }) {
        monotonicity_violations(&results)
    } else {
        0
    };
    let summary = StudySummary {
        name: cfg.study.name.clone(),
        kind: cfg.study.kind.name(),
        cells: cells.len(),
        finished: results.len(),
        feasible: results.iter().filter(|r| r.beta.is_some()).count(),
        total_cell_time_s: results.iter().map(|r| r.wall_time_s).sum(),
        total_core_seconds: results
            .iter()
            .filter_map(|r| r.core_seconds)
            .reduce(|a, b| a + b),
        solver_worse_than_neighbour: results
            .iter()
            .filter(|r| r.source.starts_with("neighbour"))
            .count(),
        monotonicity_violations: violations,
        machine: machine(),
        t0_sweep: if sweep {
            Some(t0_sweep_summary(&cells, &results)?)
        } else {
            None
        },
    };
    write_json(&out.join("summary.json"), &summary)?;
    write_solutions(out, &cells, &results)?;
    if figures && !results.is_empty() {
        #[cfg(feature = "plots")]
        super::figures::write_figures(cfg, out, &results)?;
        #[cfg(not(feature = "plots"))]
        return Err(Error::invalid(
            "figures",
            "requested",
            "only in a build with the `plots` feature (--no-figures)",
        ));
    }
    Ok(summary)
}

/// The text of `grid.csv`: one row per finished cell (key, indices, axes, β or the
/// objective, stop status, MIT cross-model Δv, …); a departure sweep adds the slice and the
/// departure found, separate sails add each sail's β.
fn grid_csv(
    cfg: &StudyConfig,
    cells: &[super::CellSpec],
    results: &[CellResult],
) -> Result<String> {
    let (xn, yn) = axis_names(&cfg.study.kind);
    let sweep = matches!(cfg.study.kind, StudyKind::T0Sweep { .. });
    // With separate sails the minimised value is the objective (max, sum or weighted sum of
    // the two β), not a lightness number: the columns say so, and each sail's β follows.
    let per_class = cfg.problem.sails.mode == crate::config::SailMode::PerClass;
    let (obj, solver_obj) = if per_class {
        ("objective", "solver_objective")
    } else {
        ("beta", "solver_beta")
    };
    let mut csv = format!("key,i,j,{xn},{yn},{obj},{solver_obj},converged,status,source,max_violation,feasible_trials,trials,wall_time_s,core_seconds,mit_dv_m_s,sail_dv_m_s,dv_ratio");
    if sweep {
        csv.push_str(",slice_from,slice_to,departure,departure_days,departure_at_edge");
    }
    if per_class {
        csv.push_str(",beta_out,beta_in");
    }
    csv.push('\n');
    for r in results {
        let spec = cells.iter().find(|c| c.key == r.key);
        csv.push_str(&grid_row(r));
        if sweep {
            csv.push_str(&departure_columns(spec, r)?);
        }
        if per_class {
            let betas = match (spec, &r.x) {
                (Some(c), Some(x)) => c.class_betas(x)?,
                _ => None,
            };
            csv.push_str(&match betas {
                Some([o, i]) => format!(",{o:.10},{i:.10}"),
                None => ",,".to_string(),
            });
        }
        csv.push('\n');
    }
    Ok(csv)
}

/// The columns of `grid.csv` every study has, for the cell result `r`.
fn grid_row(r: &CellResult) -> String {
    let opt = |v: Option<f64>| v.map_or(String::new(), |b| format!("{b:.10}"));
    format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{:.2},{},{},{},{}",
        r.key,
        r.index.0,
        r.index.1,
        r.axes.0,
        r.axes.1,
        opt(r.beta),
        opt(r.solver_beta),
        r.converged
            .map_or("unknown", |c| if c { "yes" } else { "no" }),
        r.status,
        r.source,
        r.max_violation
            .map_or(String::new(), |v| format!("{v:.2e}")),
        r.feasible_trials,
        r.trials.len(),
        r.wall_time_s,
        r.core_seconds.map_or(String::new(), |s| format!("{s:.2}")),
        r.cross_model
            .map_or(String::new(), |c| format!("{:.1}", c.mit_dv_m_s)),
        r.cross_model
            .map_or(String::new(), |c| format!("{:.1}", c.sail_dv_m_s)),
        r.cross_model
            .map_or(String::new(), |c| format!("{:.3}", c.ratio)),
    )
}

/// The departure-sweep columns of `grid.csv`: the slice and the departure of its solution.
fn departure_columns(spec: Option<&super::CellSpec>, r: &CellResult) -> Result<String> {
    let [from, to] = spec
        .and_then(|c| c.problem.t0_window.clone())
        .unwrap_or_default();
    let departure = match (spec, &r.x) {
        (Some(c), Some(x)) => Departure::of(c, x)?,
        _ => None,
    };
    Ok(format!(
        ",{from},{to},{},{},{}",
        departure.as_ref().map_or("", |d| d.date.as_str()),
        departure
            .as_ref()
            .map_or(String::new(), |d| format!("{:.4}", d.days)),
        departure.as_ref().map_or("", |d| d.at_edge),
    ))
}

/// Continuation cells above a tighter neighbour: a cell (i, j) whose β exceeds that of
/// (i − 1, j) or (i, j − 1) by more than a relative 1e-9 (each such pair counts once). Every
/// point feasible at the tighter caps is feasible at the looser ones, so the true minimum
/// is monotone; a violation marks a cell that is not at its minimum.
fn monotonicity_violations(results: &[CellResult]) -> usize {
    let beta_at = |i: usize, j: usize| {
        results
            .iter()
            .find(|r| r.index == (i, j))
            .and_then(|r| r.beta)
    };
    let mut violations = 0;
    for r in results {
        let (i, j) = r.index;
        for nb in [(i.wrapping_sub(1), j), (i, j.wrapping_sub(1))] {
            if let (Some(b), Some(bn)) = (r.beta, beta_at(nb.0, nb.1)) {
                if b > bn * (1.0 + 1e-9) + 1e-12 {
                    violations += 1;
                }
            }
        }
    }
    violations
}

/// The converged slices and the lowest-β feasible slice of a `t0_sweep`.
fn t0_sweep_summary(cells: &[super::CellSpec], results: &[CellResult]) -> Result<T0SweepSummary> {
    let best = results.iter().filter(|r| r.beta.is_some()).min_by(|a, b| {
        a.beta
            .partial_cmp(&b.beta)
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let minimum = match best {
        Some(r) => {
            let spec = cells.iter().find(|c| c.key == r.key);
            match (spec, &r.x, r.beta) {
                (Some(c), Some(x), Some(beta)) => {
                    Departure::of(c, x)?.map(|departure| SliceMinimum {
                        key: r.key.clone(),
                        beta,
                        converged: r.converged,
                        departure,
                    })
                }
                _ => None,
            }
        }
        None => None,
    };
    Ok(T0SweepSummary {
        converged: results.iter().filter(|r| r.converged == Some(true)).count(),
        minimum,
    })
}

/// Write `solutions/<key>.json` — the `SolutionReport` (epochs, v∞ vectors, turning angles,
/// legs, controls, sail comparison, validation) — of every feasible cell whose report is
/// missing or older than its cell file.
fn write_solutions(out: &Path, cells: &[super::CellSpec], results: &[CellResult]) -> Result<()> {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    for r in results {
        let (Some(x), Some(spec)) = (&r.x, cells.iter().find(|c| c.key == r.key)) else {
            continue;
        };
        let path = out.join("solutions").join(format!("{}.json", r.key));
        if modified(&path) >= modified(&cell_path(out, &r.key)) {
            continue;
        }
        let chain = spec.problem.to_chain()?;
        let tol = &spec.problem.integrator;
        let validation = validate(&chain, x, tol.validation_tol, tol.feasibility_tol).ok();
        let report = SolutionReport::of_solution(&chain, &spec.problem, x, validation, None);
        write_json(&path, &report)?;
    }
    Ok(())
}

/// Merge the cell files of shard directories into `out` and write the outputs.
///
/// Every shard must hold the same study (`study.toml`) and only cells of it (fingerprints);
/// the merged cells are first collected in memory and written only when every shard has
/// been read, so a failed merge leaves `out` as it was. Files in a shard's `cells/` that are
/// not cells of the study, or duplicates of a cell already merged, are skipped and named in
/// the returned list. Unless `partial`, a cell missing from every shard (and from `out`) is
/// an error naming the missing cells.
pub fn merge(
    cfg: &StudyConfig,
    shards: &[&Path],
    out: &Path,
    figures: bool,
    partial: bool,
) -> Result<(StudySummary, Vec<String>)> {
    let cells = cfg.cells()?;
    let mut merged: Vec<(String, CellResult)> = Vec::new();
    let mut skipped = Vec::new();
    for dir in shards {
        let text = std::fs::read_to_string(dir.join("study.toml")).map_err(|source| Error::Io {
            path: dir.join("study.toml"),
            source,
        })?;
        let other: StudyConfig = toml::from_str(&text).map_err(|e| {
            Error::invalid("study.toml", e.message(), "the same study in every shard")
        })?;
        if &other != cfg {
            return Err(Error::invalid(
                format!("{}/study.toml", dir.display()),
                "a different study",
                "the same study file in every shard",
            ));
        }
        let listing = std::fs::read_dir(dir.join("cells")).map_err(|source| Error::Io {
            path: dir.join("cells"),
            source,
        })?;
        for entry in listing.filter_map(|e| e.ok()) {
            let path = entry.path();
            let key = path.file_stem().map(|k| k.to_string_lossy().into_owned());
            let cell = key
                .as_ref()
                .and_then(|k| cells.iter().find(|c| &c.key == k));
            let already =
                |k: &str| merged.iter().any(|(m, _)| m == k) || read_cell(out, k).is_some();
            match (cell, read_cell_file(&path)) {
                (Some(cell), Some(r)) if !already(&cell.key) => {
                    check_fingerprint(cell, &r, dir)?;
                    merged.push((cell.key.clone(), r));
                }
                (Some(_), Some(_)) => skipped.push(format!("{} (duplicate)", path.display())),
                (None, _) => skipped.push(format!("{} (not a cell of this study)", path.display())),
                (Some(_), None) => skipped.push(format!("{} (unreadable)", path.display())),
            }
        }
    }
    let missing: Vec<&str> = cells
        .iter()
        .filter(|c| read_cell(out, &c.key).is_none() && !merged.iter().any(|(k, _)| k == &c.key))
        .map(|c| c.key.as_str())
        .collect();
    if !missing.is_empty() && !partial {
        return Err(Error::invalid(
            "merge",
            format!("{} cells missing: {}", missing.len(), missing.join(", ")),
            "every cell in some shard (or --partial to merge what there is)",
        ));
    }
    for (key, r) in &merged {
        write_json(&cell_path(out, key), r)?;
    }
    write_atomic(&out.join("study.toml"), toml::to_string(cfg)?.as_bytes())?;
    Ok((write_outputs(cfg, out, figures)?, skipped))
}

/// A cell file at `path`, if it parses.
fn read_cell_file(path: &Path) -> Option<CellResult> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}
