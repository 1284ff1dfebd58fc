//! The cells of a study: their problems, keys, dependencies and fingerprints.

use super::multistart;
use super::spec::{StudyConfig, StudyKind};
use crate::config::{ProblemConfig, TimeSpec, VinfBounds};
use crate::error::{Error, Result};

/// One cell of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct CellSpec {
    /// Stable key, e.g. `n3_v1.5`, `p4`, `a2_b3`, `t0_20030101`.
    pub key: String,
    /// Grid index (i, j).
    pub index: (usize, usize),
    /// Axis values (x, y) in the study's units.
    pub axes: (f64, f64),
    /// The cell's problem.
    pub problem: ProblemConfig,
    /// Keys of the cells it is warm-started from.
    pub deps: Vec<String>,
}

impl CellSpec {
    /// `(β_out, β_in)` of the decision vector `x` of this cell's chain with separate sails;
    /// `None` with a single sail (without building the chain).
    pub fn class_betas(&self, x: &[f64]) -> Result<Option<[f64; 2]>> {
        if self.problem.sails.mode == crate::config::SailMode::Single {
            return Ok(None);
        }
        Ok(self.problem.to_chain()?.class_betas(x))
    }
}

/// Version of the cell-file format, part of every fingerprint.
pub const RESULT_FORMAT: u32 = 3;

/// Fingerprint of a cell, `v3:` and the FNV-1a hash (hex) of the result format, the cell key
/// and the chain the cell's problem defines — system, planet sequence, leg shape (n_seg,
/// cut), T_max, v∞ bounds per node, r_p,min/μ per node, t0 window, shortest leg, β bound,
/// per-class sails and their objective, periodic closure —
/// every number written exactly (its bit pattern). The operational settings (guess, solver,
/// integrator) do not enter, and neither does the spelling of the problem file: changing
/// the trials, the solver, or how a configuration serialises keeps the finished cells;
/// changing the problem does not. A problem that does not build a chain (refused before
/// any cell runs) is fingerprinted by its error.
pub fn cell_fingerprint(cell: &CellSpec) -> String {
    use std::fmt::Write;
    let mut text = format!("{RESULT_FORMAT}|{}", cell.key);
    let bits = |v: f64| format!("{:016x}", v.to_bits());
    match cell.problem.to_chain() {
        Ok(c) => {
            let _ = write!(text, "|{}|", c.system.name);
            for p in &c.planets {
                let _ = write!(text, "{},", p.name);
            }
            let _ = write!(
                text,
                "|{}|{}|{}|{}|{}|{}|{}",
                c.shape.n_seg,
                bits(c.shape.cut),
                bits(c.t_max),
                bits(c.t0_window.0),
                bits(c.t0_window.1),
                bits(c.min_leg_duration),
                bits(c.beta_max)
            );
            for (s, b) in c.speed_bounds.iter().zip(&c.bodies) {
                let _ = write!(
                    text,
                    "|{},{},{}",
                    bits(s.lower),
                    bits(s.upper),
                    bits(b.rp_over_mu)
                );
            }
            // (a single sail and an open chain add nothing: their fingerprints are those of
            // the chains before these options existed)
            if let crate::chain::Sails::PerClass(objective) = &c.sails {
                let _ = write!(text, "|sails {objective:?}");
            }
            if let Some(k) = &c.closure {
                let _ = write!(
                    text,
                    "|closure {},{},{}",
                    k.synodic_periods,
                    bits(k.cycle_time),
                    bits(k.mean_motion)
                );
            }
        }
        Err(e) => {
            let _ = write!(text, "|invalid: {e}");
        }
    }
    format!("v{RESULT_FORMAT}:{:016x}", multistart::key_hash(&text))
}

fn pair_sequence(a: &str, b: &str, n: usize) -> Vec<String> {
    let mut s = Vec::with_capacity(2 * n + 1);
    for _ in 0..n {
        s.push(a.to_string());
        s.push(b.to_string());
    }
    s.push(a.to_string());
    s
}

fn fmt_v(v: f64) -> String {
    let s = format!("{v}");
    s.replace('-', "m")
}

impl StudyConfig {
    /// All cells in dependency order (every cell after the cells it depends on); the study
    /// is validated first ([`StudyConfig::validate`]) and every cell's problem after.
    pub fn cells(&self) -> Result<Vec<CellSpec>> {
        self.validate()?;
        let cells = match &self.study.kind {
            StudyKind::SelfCycler {
                planet,
                n_legs,
                vinf_lower_km_s,
                warm_from_neighbours,
            } => self.self_cycler_cells(planet, n_legs, vinf_lower_km_s, *warm_from_neighbours)?,
            StudyKind::Extension {
                planets: [a, b],
                n_pairs_max,
            } => self.extension_cells(a, b, *n_pairs_max)?,
            StudyKind::Continuation {
                planets: [a, b],
                n_pairs,
                vinf_upper_a_km_s: va,
                vinf_upper_b_km_s: vb,
                ..
            } => self.continuation_cells(a, b, *n_pairs, va, vb)?,
            StudyKind::T0Sweep { .. } => self.t0_sweep_cells()?,
        };
        for c in &cells {
            c.problem
                .to_chain()
                .map_err(|e| Error::invalid(format!("cell {}", c.key), e, "a valid problem"))?;
        }
        Ok(cells)
    }

    /// The `[problem]` template with the cell's planet sequence and `t_max`, its v∞ bounds
    /// cleared (each kind sets its own).
    fn cell_problem(&self, sequence: Vec<String>, t_max: TimeSpec) -> ProblemConfig {
        let mut p = self.problem.clone();
        p.sequence = sequence;
        p.t_max = Some(t_max);
        p.vinf.clear();
        p
    }

    /// S1: one cell per (N_legs, v∞ lower bound), key `n{N}_v{v}`, flight time one orbital
    /// period; with neighbour warm starts cell (n, v_j) depends on (n, v_{j−1}).
    fn self_cycler_cells(
        &self,
        planet: &str,
        n_legs: &[usize],
        vinf_lower_km_s: &[f64],
        warm: bool,
    ) -> Result<Vec<CellSpec>> {
        if n_legs.is_empty() || vinf_lower_km_s.is_empty() || n_legs.contains(&0) {
            return Err(Error::invalid(
                "study.n_legs / study.vinf_lower_km_s",
                "empty or 0",
                "non-empty lists, n_legs ≥ 1",
            ));
        }
        let key = |n: usize, v: f64| format!("n{n}_v{}", fmt_v(v));
        let mut cells = Vec::new();
        // column-major: the rows (Nℓ) are independent chains along v∞, so round-robin
        // shards work on different rows at once
        for (j, &v) in vinf_lower_km_s.iter().enumerate() {
            for (i, &n) in n_legs.iter().enumerate() {
                let sequence = vec![planet.to_string(); n + 1];
                let mut p = self.cell_problem(sequence, TimeSpec::OrbitalPeriods(1.0));
                p.vinf.insert(
                    planet.to_string(),
                    VinfBounds {
                        lower_km_s: v,
                        upper_km_s: None,
                    },
                );
                let deps = if warm && j > 0 {
                    vec![key(n, vinf_lower_km_s[j - 1])]
                } else {
                    vec![]
                };
                cells.push(CellSpec {
                    key: key(n, v),
                    index: (i, j),
                    axes: (n as f64, v),
                    problem: p,
                    deps,
                });
            }
        }
        Ok(cells)
    }

    /// S2: the ballistic A–B cycler extended to n = 2…n_pairs_max pairs (key `p{n}`, v∞ = 0
    /// at both planets, n synodic periods); level n depends on level n − 1.
    fn extension_cells(&self, a: &str, b: &str, n_pairs_max: usize) -> Result<Vec<CellSpec>> {
        if n_pairs_max < 2 {
            return Err(Error::invalid(
                "study.n_pairs_max",
                n_pairs_max,
                "an integer ≥ 2",
            ));
        }
        let mut cells = Vec::new();
        for n in 2..=n_pairs_max {
            let mut p =
                self.cell_problem(pair_sequence(a, b, n), TimeSpec::SynodicPeriods(n as f64));
            for planet in [a, b] {
                p.vinf.insert(
                    planet.to_string(),
                    VinfBounds {
                        lower_km_s: 0.0,
                        upper_km_s: Some(0.0),
                    },
                );
            }
            let deps = if n > 2 {
                vec![format!("p{}", n - 1)]
            } else {
                vec![]
            };
            cells.push(CellSpec {
                key: format!("p{n}"),
                index: (n - 2, 0),
                axes: (n as f64, 0.0),
                problem: p,
                deps,
            });
        }
        Ok(cells)
    }

    /// S3: one cell per pair of v∞ caps (v_a\[i\], v_b\[j\]), key `a{i}_b{j}`, ordered by
    /// anti-diagonal i + j; cell (i, j) depends on (i − 1, j) and (i, j − 1).
    fn continuation_cells(
        &self,
        a: &str,
        b: &str,
        n: usize,
        va: &[f64],
        vb: &[f64],
    ) -> Result<Vec<CellSpec>> {
        let increasing =
            |v: &[f64]| !v.is_empty() && v.windows(2).all(|w| w[0] < w[1]) && v[0] >= 0.0;
        if !increasing(va) || !increasing(vb) {
            return Err(Error::invalid(
                "study.vinf_upper_a_km_s / vinf_upper_b_km_s",
                "",
                "non-empty, strictly increasing lists of bounds ≥ 0 km/s",
            ));
        }
        let mut order: Vec<(usize, usize)> = (0..va.len())
            .flat_map(|i| (0..vb.len()).map(move |j| (i, j)))
            .collect();
        order.sort_by_key(|&(i, j)| (i + j, i));
        let cap = |upper: f64| VinfBounds {
            lower_km_s: 0.0,
            upper_km_s: Some(upper),
        };
        let mut cells = Vec::new();
        for (i, j) in order {
            let mut p =
                self.cell_problem(pair_sequence(a, b, n), TimeSpec::SynodicPeriods(n as f64));
            p.vinf.insert(a.to_string(), cap(va[i]));
            p.vinf.insert(b.to_string(), cap(vb[j]));
            let mut deps = vec![];
            if i > 0 {
                deps.push(format!("a{}_b{j}", i - 1));
            }
            if j > 0 {
                deps.push(format!("a{i}_b{}", j - 1));
            }
            cells.push(CellSpec {
                key: format!("a{i}_b{j}"),
                index: (i, j),
                axes: (va[i], vb[j]),
                problem: p,
                deps,
            });
        }
        Ok(cells)
    }

    /// Departure sweep: one cell per departure slice (the `[problem]` chain with the slice
    /// as its t0 window), each depending on the slice before it.
    fn t0_sweep_cells(&self) -> Result<Vec<CellSpec>> {
        let slices = self.departure_slices()?.expect("a t0_sweep has slices");
        let mut previous: Option<String> = None;
        let mut cells = Vec::new();
        for (k, slice) in slices.iter().enumerate() {
            let mut p = self.problem.clone();
            p.t0_window = Some([slice.from.clone(), slice.to.clone()]);
            p.t0_window_days = None;
            cells.push(CellSpec {
                key: slice.key(),
                index: (k, 0),
                axes: (slice.from_days, 0.0),
                problem: p,
                deps: previous.iter().cloned().collect(),
            });
            previous = Some(slice.key());
        }
        Ok(cells)
    }
}
