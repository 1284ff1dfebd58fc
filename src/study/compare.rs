//! Two results folders of studies over the same cells, compared cell by cell
//! (`sailcycler compare`): open vs closed chains, one sail vs separate sails, a rerun vs the
//! run it replaces, one backend vs another.
//!
//! Cells are matched by their axis values (as `previous_run` matches them), so the grids
//! may differ: a sub-grid rerun compares with the cells of the full grid it shares, and the
//! rows carry A's keys. For each cell the reported value `v` of either study (β, or the
//! objective with separate sails) and the relative change `v_B / v_A − 1` are listed; with
//! separate sails each sail's β is listed too.

use super::outputs::axis_names;
use super::storage::{read_cell, CellResult};
use super::StudyConfig;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// One side of a comparison: a study's results folder.
#[derive(Debug, Clone)]
pub struct CompareSide {
    /// Label in tables and figures (e.g. `open`, `closed`).
    pub label: String,
    /// The folder (holding `study.toml` and `cells/`).
    pub dir: PathBuf,
    /// Its study.
    pub config: StudyConfig,
}

impl CompareSide {
    /// Read the study of the results folder `dir` (its `study.toml`).
    pub fn open(dir: &Path, label: &str) -> Result<Self> {
        let path = dir.join("study.toml");
        let text = std::fs::read_to_string(&path).map_err(|source| Error::Io {
            path: path.clone(),
            source,
        })?;
        Ok(Self {
            label: label.to_string(),
            dir: dir.to_path_buf(),
            config: StudyConfig::from_toml(&text)?,
        })
    }

    /// What the study minimises (`β`, or the separate sails' objective).
    pub fn objective(&self) -> &'static str {
        self.config.problem.sails.objective_label()
    }
}

/// One cell of both studies.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRow {
    /// Cell key.
    pub key: String,
    /// Grid index.
    pub index: (usize, usize),
    /// Axis values.
    pub axes: (f64, f64),
    /// Reported value (β or objective) of A and B; `None`: not finished or no feasible point.
    pub value: [Option<f64>; 2],
    /// Whether each reported solution passed the minimum-β stop test.
    pub converged: [Option<bool>; 2],
    /// `(β_out, β_in)` of each side with separate sails.
    pub sails: [Option<[f64; 2]>; 2],
}

impl CompareRow {
    /// `v_B / v_A − 1` when both are known.
    pub fn relative_change(&self) -> Option<f64> {
        match self.value {
            [Some(a), Some(b)] if a > 0.0 => Some(b / a - 1.0),
            _ => None,
        }
    }
}

/// The comparison of two studies' results.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// A (the reference) and B.
    pub sides: [CompareSide; 2],
    /// Names of the grid axes (grid.csv's column names).
    pub axis_names: (&'static str, &'static str),
    /// Every cell of A's study that B's study also defines (the same axis values), in A's
    /// order.
    pub rows: Vec<CompareRow>,
}

/// How two studies' cells compare: counts and the spread of the relative change.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareSummary {
    /// Cells defined by both studies.
    pub cells: usize,
    /// Cells with a value on both sides.
    pub both: usize,
    /// Of those, B lower than A by more than 1e-9 relative / higher by more than 1e-9.
    pub lower: usize,
    /// See `lower`.
    pub higher: usize,
    /// Smallest, median and largest `v_B / v_A − 1` over `both`.
    pub relative_change: Option<[f64; 3]>,
}

/// Compare the results folders `a` (the reference) and `b`, labelled `labels`. Their studies
/// must be of the same kind (the same axes) and share at least one cell's axis values; the
/// rows are A's cells that B also defines, in A's order, under A's keys.
pub fn compare(a: &Path, b: &Path, labels: [&str; 2]) -> Result<Comparison> {
    let sides = [
        CompareSide::open(a, labels[0])?,
        CompareSide::open(b, labels[1])?,
    ];
    let kinds = sides.clone().map(|s| axis_names(&s.config.study.kind));
    if kinds[0] != kinds[1] {
        return Err(Error::invalid(
            "study.kind",
            format!("{:?} vs {:?}", kinds[0], kinds[1]),
            "two studies of the same kind (the same grid axes)",
        ));
    }
    let cells_b = sides[1].config.cells()?;
    let mut rows = Vec::new();
    for ca in sides[0].config.cells()? {
        let Some(cb) = cells_b.iter().find(|c| c.axes == ca.axes) else {
            continue;
        };
        let results = [read_cell(a, &ca.key), read_cell(b, &cb.key)];
        let sails = |r: &Option<CellResult>, spec: &super::CellSpec| match r
            .as_ref()
            .and_then(|r| r.x.as_ref())
        {
            Some(x) => spec.class_betas(x),
            None => Ok(None),
        };
        rows.push(CompareRow {
            key: ca.key.clone(),
            index: ca.index,
            axes: ca.axes,
            value: [0, 1].map(|i| results[i].as_ref().and_then(|r| r.beta)),
            converged: [0, 1].map(|i| results[i].as_ref().and_then(|r| r.converged)),
            sails: [sails(&results[0], &ca)?, sails(&results[1], cb)?],
        });
    }
    if rows.is_empty() {
        return Err(Error::invalid(
            "cells",
            "none in common",
            "two studies that share at least one cell's axis values",
        ));
    }
    Ok(Comparison {
        sides,
        axis_names: kinds[0],
        rows,
    })
}

impl Comparison {
    /// Counts and the spread of the relative change.
    pub fn summary(&self) -> CompareSummary {
        let mut changes: Vec<f64> = self
            .rows
            .iter()
            .filter_map(|r| r.relative_change())
            .collect();
        changes.sort_by(f64::total_cmp);
        CompareSummary {
            cells: self.rows.len(),
            both: changes.len(),
            lower: changes.iter().filter(|&&c| c < -1e-9).count(),
            higher: changes.iter().filter(|&&c| c > 1e-9).count(),
            relative_change: (!changes.is_empty()).then(|| {
                [
                    changes[0],
                    changes[changes.len() / 2],
                    changes[changes.len() - 1],
                ]
            }),
        }
    }

    /// Whether either side has separate sails (then each sail's β is listed).
    fn has_sails(&self) -> bool {
        self.rows
            .iter()
            .any(|r| r.sails.iter().any(Option::is_some))
    }

    /// `compare.csv`: `key,i,j,<x>,<y>,value_<A>,value_<B>,relative_change,converged_<A>,
    /// converged_<B>` and, with separate sails, `beta_out_<side>,beta_in_<side>`.
    pub fn csv(&self) -> String {
        let [a, b] = [0, 1].map(|i| csv_label(&self.sides[i].label));
        let (xn, yn) = self.axis_names;
        let mut s = format!(
            "key,i,j,{xn},{yn},value_{a},value_{b},relative_change,converged_{a},converged_{b}"
        );
        let sails = self.has_sails();
        if sails {
            s.push_str(&format!(
                ",beta_out_{a},beta_in_{a},beta_out_{b},beta_in_{b}"
            ));
        }
        s.push('\n');
        let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.10}"));
        let yes = |c: Option<bool>| c.map_or("", |c| if c { "yes" } else { "no" });
        for r in &self.rows {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{}",
                r.key,
                r.index.0,
                r.index.1,
                r.axes.0,
                r.axes.1,
                num(r.value[0]),
                num(r.value[1]),
                r.relative_change()
                    .map_or(String::new(), |c| format!("{c:.6e}")),
                yes(r.converged[0]),
                yes(r.converged[1]),
            ));
            if sails {
                for side in r.sails {
                    s.push_str(&match side {
                        Some([o, i]) => format!(",{o:.10},{i:.10}"),
                        None => ",,".into(),
                    });
                }
            }
            s.push('\n');
        }
        s
    }

    /// A Markdown table of the cells (for a README) and the summary line.
    pub fn markdown(&self) -> String {
        let [a, b] = [&self.sides[0], &self.sides[1]];
        let (xn, yn) = self.axis_names;
        let sails = self.has_sails();
        let mut s = format!(
            "| cell | {xn} | {yn} | {} {} | {} {} | change |",
            a.label,
            a.objective(),
            b.label,
            b.objective()
        );
        if sails {
            s.push_str(" β_out / β_in |");
        }
        s.push('\n');
        s.push_str(if sails {
            "|---|---|---|---|---|---|---|\n"
        } else {
            "|---|---|---|---|---|---|\n"
        });
        let val = |v: Option<f64>, c: Option<bool>| match v {
            Some(v) => format!("{v:.6}{}", if c == Some(true) { "" } else { " (nc)" }),
            None => "—".into(),
        };
        for r in &self.rows {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} |",
                r.key,
                r.axes.0,
                r.axes.1,
                val(r.value[0], r.converged[0]),
                val(r.value[1], r.converged[1]),
                r.relative_change()
                    .map_or("—".into(), |c| format!("{:+.2} %", 100.0 * c)),
            ));
            if sails {
                let pairs: Vec<String> = r
                    .sails
                    .iter()
                    .flatten()
                    .map(|[o, i]| format!("{o:.6} / {i:.6}"))
                    .collect();
                s.push_str(&format!(" {} |", pairs.join("; ")));
            }
            s.push('\n');
        }
        let m = self.summary();
        s.push_str(&format!(
            "\n{} cells in common, {} with a value on both sides: {} lower and {} higher in {} than in {}",
            m.cells, m.both, m.lower, m.higher, b.label, a.label
        ));
        if let Some([lo, med, hi]) = m.relative_change {
            s.push_str(&format!(
                "; change min {:+.3} %, median {:+.3} %, max {:+.3} %",
                100.0 * lo,
                100.0 * med,
                100.0 * hi
            ));
        }
        s.push_str(". (nc): not converged (the stop test did not hold; an upper bound).\n");
        if a.objective() != b.objective() {
            s.push_str(&format!(
                "The two studies minimise different quantities ({} vs {}): the change compares \
                 them as they are; compare each sail's β with the one-sail β instead.\n",
                a.objective(),
                b.objective()
            ));
        }
        s
    }
}

/// A label as a CSV column suffix: letters, digits and `_` only.
fn csv_label(label: &str) -> String {
    label
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

#[cfg(feature = "plots")]
impl Comparison {
    /// Axis `axis` (0: x, 1: y) of the grid as a figure label with its unit.
    fn axis_description(&self, axis: usize) -> String {
        use super::StudyKind;
        match (&self.sides[0].config.study.kind, axis) {
            (StudyKind::Continuation { planets, .. }, i) => {
                format!("v∞ upper bound at {} [km/s]", planets[i])
            }
            (StudyKind::SelfCycler { .. }, 0) => "revisits per period Nℓ".into(),
            (StudyKind::SelfCycler { planet, .. }, _) => {
                format!("v∞ lower bound at {planet} [km/s]")
            }
            (StudyKind::Extension { .. }, _) => "synodic periods n_pairs".into(),
            (StudyKind::T0Sweep { .. }, _) => "departure slice start (year, TDB)".into(),
        }
    }

    /// Write the comparison's figure to `stem.{png,svg}`: over a two-dimensional grid a heatmap
    /// of the relative change `100 (v_B / v_A − 1)` [%]; over a line of cells (one axis
    /// constant: an extension, a departure sweep, a one-row grid) both sides' values against
    /// the varying axis, with each sail's β where a side has separate sails.
    pub fn write_figure(&self, stem: &Path) -> Result<()> {
        use crate::report::figure::{
            self, CellFormat, HeatmapAxis, HeatmapFigure, LinePlotFigure, Series,
        };
        let distinct = |f: fn(&CompareRow) -> f64| {
            let mut v: Vec<f64> = self.rows.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let (xs, ys) = (distinct(|r| r.axes.0), distinct(|r| r.axes.1));
        let [a, b] = [&self.sides[0], &self.sides[1]];
        let title = format!("{} vs {}", b.label, a.label);
        if xs.len() > 1 && ys.len() > 1 {
            let value = |x: f64, y: f64| {
                self.rows
                    .iter()
                    .find(|r| r.axes == (x, y))
                    .and_then(|r| r.relative_change())
                    .map(|c| 100.0 * c)
            };
            let values = ys
                .iter()
                .map(|&y| xs.iter().map(|&x| value(x, y)).collect())
                .collect();
            figure::heatmap(
                stem,
                &HeatmapFigure {
                    title: format!(
                        "{title}: {}({}) / {}({}) − 1",
                        b.objective(),
                        b.label,
                        a.objective(),
                        a.label
                    ),
                    size: (900, 700),
                    x: HeatmapAxis {
                        name: self.axis_description(0),
                        unit: String::new(),
                        values: xs,
                    },
                    y: HeatmapAxis {
                        name: self.axis_description(1),
                        unit: String::new(),
                        values: ys,
                    },
                    values,
                    colorbar_label: "change [%]".into(),
                    value_range: None,
                    annotate: Some(CellFormat::Fixed(2)),
                    missing_label: "missing on a side".into(),
                },
            )?;
            return Ok(());
        }
        // a line of cells: the varying axis (days of a departure sweep shown as years)
        let along_x = xs.len() > 1;
        let days = self.axis_names.0 == "slice_from_days";
        let coord = |r: &CompareRow| match (along_x, days) {
            (true, true) => 2000.0 + (r.axes.0 - 0.5) / 365.25,
            (true, false) => r.axes.0,
            (false, _) => r.axes.1,
        };
        let x_label = self.axis_description(if along_x { 0 } else { 1 });
        let mut series = Vec::new();
        for (i, side) in self.sides.iter().enumerate() {
            let points: Vec<[f64; 2]> = self
                .rows
                .iter()
                .filter_map(|r| r.value[i].map(|v| [coord(r), v]))
                .collect();
            series.push(Series {
                name: format!("{} ({})", side.label, side.objective()),
                points,
                joined: true,
            });
            for (class, k) in [("β_out", 0), ("β_in", 1)] {
                let points: Vec<[f64; 2]> = self
                    .rows
                    .iter()
                    .filter_map(|r| r.sails[i].map(|s| [coord(r), s[k]]))
                    .collect();
                if !points.is_empty() {
                    series.push(Series {
                        name: format!("{}: {class}", side.label),
                        points,
                        joined: true,
                    });
                }
            }
        }
        series.retain(|s| !s.points.is_empty());
        if series.is_empty() {
            return Err(Error::invalid(
                "cells",
                "no value on either side",
                "at least one finished feasible cell to plot",
            ));
        }
        figure::line_plot(
            stem,
            &LinePlotFigure {
                title,
                size: (900, 560),
                x_label,
                y_label: if a.objective() == b.objective() {
                    format!("minimum {}", a.objective())
                } else {
                    "minimum (β or objective: legend)".into()
                },
                series,
                log_y: false,
            },
        )?;
        Ok(())
    }
}
