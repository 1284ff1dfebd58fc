//! The study file: the `[study]` table and the problem template, and their validation.
//!
//! The `[study]` table is one flat TOML table (the format of `docs/studies.md`): the settings
//! every study has and those of its `kind`. It is read as written ([`StudyTable`], so that
//! TOML errors keep their line and field) and then typed ([`StudySpec`] with a [`StudyKind`]
//! that holds exactly the fields of its kind); a field of another kind is refused by name.

use super::slices::{departure_slices, DepartureSlice};
use crate::config::{ProblemConfig, Screening};
use crate::error::{Error, Result};
use crate::nlp::guess::PerturbationSizes;
use crate::system::StarSystem;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Which study, with the fields of its grid (written back as the `kind` and the fields of
/// the `[study]` table).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum StudyKind {
    /// S1: one planet, `Nℓ × v∞_lower` grid.
    SelfCycler {
        /// The planet.
        planet: String,
        /// Revisit counts Nℓ.
        n_legs: Vec<usize>,
        /// Lower v∞ bounds [km/s].
        vinf_lower_km_s: Vec<f64>,
        /// Warm-start cell (Nℓ, v∞_j) from the solution of (Nℓ, v∞_{j−1}) (default true).
        /// That solution violates the raised v∞ bound only slightly, so it is a far better
        /// start than a default guess at large v∞; `false` solves every cell from default
        /// guesses alone (cells independent).
        warm_from_neighbours: bool,
    },
    /// S2: stop-over cyclers of planets A, B from 2 up to `n_pairs_max` synodic periods.
    Extension {
        /// Planets A, B.
        planets: [String; 2],
        /// Largest n_pairs.
        n_pairs_max: usize,
    },
    /// S3: `(v∞_upper(A), v∞_upper(B))` grid from the stop-over cycler.
    Continuation {
        /// Planets A, B.
        planets: [String; 2],
        /// Pairs n of (A → B)ⁿ → A.
        n_pairs: usize,
        /// v∞ upper bounds at A [km/s] (axis i).
        vinf_upper_a_km_s: Vec<f64>,
        /// v∞ upper bounds at B [km/s] (axis j).
        vinf_upper_b_km_s: Vec<f64>,
        /// Two-way sweeps after the forward pass (default 0; see
        /// [`sweep`](super::sweep)): backward from (i + 1, j), (i, j + 1), then forward again,
        /// until a sweep improves no cell or this many sweeps are done.
        sweeps: usize,
    },
    /// Departure-epoch scan of the chain of the `[problem]` template: the departure range
    /// `[departure_from, departure_to]` (TDB dates) is cut into consecutive slices of
    /// `slice_days` (the last one ends at `departure_to` and may be shorter); slice k is
    /// one cell whose problem is the template with `t0_window` = the slice, so each cell
    /// finds the lowest β for departures within its slice.
    T0Sweep {
        /// First departure date of the range (TDB, `YYYY-MM-DD` or `YYYY-MM-DDThh:mm:ss`).
        departure_from: String,
        /// Last departure date of the range (TDB), after `departure_from`.
        departure_to: String,
        /// Width of a slice in whole days, `1 ≤ slice_days ≤ departure_to − departure_from`.
        slice_days: i64,
    },
}

impl StudyKind {
    /// The `kind` of the study file: `self_cycler`, `extension`, `continuation` or
    /// `t0_sweep`.
    pub fn name(&self) -> &'static str {
        match self {
            StudyKind::SelfCycler { .. } => KindName::SelfCycler,
            StudyKind::Extension { .. } => KindName::Extension,
            StudyKind::Continuation { .. } => KindName::Continuation,
            StudyKind::T0Sweep { .. } => KindName::T0Sweep,
        }
        .name()
    }
}

/// The `[study]` table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudySpec {
    /// Kind of study, with its grid.
    #[serde(flatten)]
    pub kind: StudyKind,
    /// Name (used in titles and file names).
    pub name: String,
    /// Trials per cell (N_multi, default 32).
    pub trials: usize,
    /// Perturbation sizes of the multi-start.
    pub perturbation: PerturbationSizes,
    /// Additional trials per cell from seeded default guesses (default 0: warm starts and
    /// their perturbations only; a cell without a warm start runs `trials + fresh_trials`
    /// default guesses). The continuation from the stop-over cycler tends to stay in its
    /// solution family; fresh starts can reach the near-ballistic family at large v∞ bounds.
    pub fresh_trials: usize,
    /// Stop a cell's multi-start early: trials run in batches of this many, and the cell stops
    /// after a batch that did not lower the best β (0, the default: run every trial). See
    /// `multistart::run_cell_on`; each cell records how many trials it skipped.
    pub stale_trials: usize,
    /// Screen each cell's trials before their full solves (`screen = { iterations = 100,
    /// keep = 2 }`; absent: solve every trial): `config::Screening`. Each cell records how
    /// many trials it screened out.
    pub screen: Option<Screening>,
    /// Optional cell file (e.g. `…/cells/p7.json` of an extension study) whose solution
    /// warm-starts the cells without dependencies — the stop-over cycler of a continuation.
    pub initial_solution: Option<PathBuf>,
    /// Seed kinds of every cell's multi-start (default `["continuation"]`): `continuation`
    /// (the dependency cells' solutions, or `initial_solution`), `ballistic` (the ballistic
    /// Aldrin-type chain of Lambert arcs; skipped where its v∞ exceed the cell's bounds by
    /// more than [`BALLISTIC_SEED_SLACK_KM_S`]), `mit` (the
    /// multi-impulse optimum of the cell's own chain, impulses turned into steering). Trials
    /// start from each seed once, then from seeded perturbations of them in turn.
    pub seeds: Vec<SeedKind>,
    /// Optional results folder of an earlier run over the same chains (its grid may differ:
    /// cells are matched by their axis values): each cell's earlier solution is re-validated
    /// and kept as a candidate (reported if it is still the lowest validated β), so a rerun is
    /// never worse than the run before.
    pub previous_run: Option<PathBuf>,
}

impl StudySpec {
    /// Two-way sweeps after the forward pass (`sweeps` of a continuation, else 0).
    pub fn sweeps(&self) -> usize {
        match self.kind {
            StudyKind::Continuation { sweeps, .. } => sweeps,
            _ => 0,
        }
    }
}

/// The `kind` field of the `[study]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum KindName {
    SelfCycler,
    Extension,
    Continuation,
    T0Sweep,
}

impl KindName {
    /// As written in the file.
    fn name(self) -> &'static str {
        match self {
            KindName::SelfCycler => "self_cycler",
            KindName::Extension => "extension",
            KindName::Continuation => "continuation",
            KindName::T0Sweep => "t0_sweep",
        }
    }
}

/// The `[study]` table as it stands in the file: every field of every kind (see
/// [`StudySpec`] and [`StudyKind`] for their meaning); [`StudySpec::try_from`] types it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyTable {
    kind: KindName,
    name: String,
    #[serde(default = "default_trials")]
    trials: usize,
    planet: Option<String>,
    #[serde(default)]
    n_legs: Vec<usize>,
    #[serde(default)]
    vinf_lower_km_s: Vec<f64>,
    #[serde(default)]
    planets: Vec<String>,
    n_pairs_max: Option<usize>,
    n_pairs: Option<usize>,
    #[serde(default)]
    vinf_upper_a_km_s: Vec<f64>,
    #[serde(default)]
    vinf_upper_b_km_s: Vec<f64>,
    #[serde(default)]
    perturbation: PerturbationSizes,
    #[serde(default)]
    fresh_trials: usize,
    #[serde(default)]
    stale_trials: usize,
    screen: Option<Screening>,
    warm_from_neighbours: Option<bool>,
    initial_solution: Option<PathBuf>,
    #[serde(default = "default_seeds")]
    seeds: Vec<SeedKind>,
    previous_run: Option<PathBuf>,
    #[serde(default)]
    sweeps: usize,
    departure_from: Option<String>,
    departure_to: Option<String>,
    slice_days: Option<i64>,
}

impl TryFrom<StudyTable> for StudySpec {
    type Error = Error;

    /// Type the table: the fields its kind needs must be there, and no field of another
    /// kind may be set (an empty list and `sweeps = 0` count as absent, as the study files
    /// recorded in results folders write them).
    fn try_from(t: StudyTable) -> Result<Self> {
        let of = |kinds: &[KindName]| kinds.contains(&t.kind);
        use KindName::{Continuation as C, Extension as E, SelfCycler as S, T0Sweep as T};
        // the value of a field that is set (an empty list counts as absent)
        fn opt<T: std::fmt::Debug>(v: &Option<T>) -> Option<String> {
            v.as_ref().map(|v| format!("{v:?}"))
        }
        fn list<T: std::fmt::Debug>(v: &[T]) -> Option<String> {
            (!v.is_empty()).then(|| format!("{v:?}"))
        }
        for (field, value, kinds) in [
            ("study.planet", opt(&t.planet), &[S][..]),
            ("study.n_legs", list(&t.n_legs), &[S]),
            ("study.vinf_lower_km_s", list(&t.vinf_lower_km_s), &[S]),
            (
                "study.warm_from_neighbours",
                opt(&t.warm_from_neighbours),
                &[S],
            ),
            ("study.planets", list(&t.planets), &[E, C]),
            ("study.n_pairs_max", opt(&t.n_pairs_max), &[E]),
            ("study.n_pairs", opt(&t.n_pairs), &[C]),
            ("study.vinf_upper_a_km_s", list(&t.vinf_upper_a_km_s), &[C]),
            ("study.vinf_upper_b_km_s", list(&t.vinf_upper_b_km_s), &[C]),
            (
                "study.sweeps",
                (t.sweeps > 0).then(|| t.sweeps.to_string()),
                &[C],
            ),
            ("study.departure_from", opt(&t.departure_from), &[T]),
            ("study.departure_to", opt(&t.departure_to), &[T]),
            ("study.slice_days", opt(&t.slice_days), &[T]),
        ] {
            if let (Some(value), false) = (value, of(kinds)) {
                let names: Vec<String> =
                    kinds.iter().map(|k| format!("\"{}\"", k.name())).collect();
                return Err(Error::invalid(
                    field,
                    value,
                    format!(
                        "absent unless kind = {} (this study is kind = \"{}\")",
                        names.join(" or "),
                        t.kind.name()
                    ),
                ));
            }
        }
        let two_planets = || match t.planets.as_slice() {
            [a, b] if a != b => Ok([a.clone(), b.clone()]),
            p => Err(Error::invalid(
                "study.planets",
                format!("{p:?}"),
                "two different planet names [A, B]",
            )),
        };
        let required = |field: &str, n: Option<usize>, allowed: &str| {
            n.ok_or_else(|| Error::invalid(field, "missing", allowed))
        };
        let kind = match t.kind {
            KindName::SelfCycler => StudyKind::SelfCycler {
                planet: t
                    .planet
                    .clone()
                    .ok_or_else(|| Error::invalid("study.planet", "missing", "a planet name"))?,
                n_legs: t.n_legs.clone(),
                vinf_lower_km_s: t.vinf_lower_km_s.clone(),
                warm_from_neighbours: t.warm_from_neighbours.unwrap_or(true),
            },
            KindName::Extension => StudyKind::Extension {
                planets: two_planets()?,
                n_pairs_max: required("study.n_pairs_max", t.n_pairs_max, "an integer ≥ 2")?,
            },
            KindName::Continuation => StudyKind::Continuation {
                planets: two_planets()?,
                n_pairs: required("study.n_pairs", t.n_pairs, "an integer ≥ 1")?,
                vinf_upper_a_km_s: t.vinf_upper_a_km_s.clone(),
                vinf_upper_b_km_s: t.vinf_upper_b_km_s.clone(),
                sweeps: t.sweeps,
            },
            KindName::T0Sweep => {
                let date = |field: &str, v: &Option<String>| {
                    v.clone().ok_or_else(|| {
                        Error::invalid(field, "missing", "a TDB date \"YYYY-MM-DD\"")
                    })
                };
                StudyKind::T0Sweep {
                    departure_from: date("study.departure_from", &t.departure_from)?,
                    departure_to: date("study.departure_to", &t.departure_to)?,
                    slice_days: t.slice_days.ok_or_else(|| {
                        Error::invalid("study.slice_days", "missing", "a whole number of days ≥ 1")
                    })?,
                }
            }
        };
        Ok(StudySpec {
            kind,
            name: t.name,
            trials: t.trials,
            perturbation: t.perturbation,
            fresh_trials: t.fresh_trials,
            stale_trials: t.stale_trials,
            screen: t.screen,
            initial_solution: t.initial_solution,
            seeds: t.seeds,
            previous_run: t.previous_run,
        })
    }
}

/// A kind of starting point of a study cell (see [`StudySpec::seeds`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SeedKind {
    /// Solutions of the cells this cell depends on.
    Continuation,
    /// The ballistic Aldrin-type cycler (simple Earth–Mars chains).
    Ballistic,
    /// The MIT optimum of the cell's chain.
    Mit,
    /// The solution of the same cell in `previous_run` (re-solved from, not only kept as a
    /// candidate).
    Previous,
}

/// A ballistic seed is used only where its excess speeds exceed the cell's upper bounds by
/// at most this much [km/s].
pub const BALLISTIC_SEED_SLACK_KM_S: f64 = 2.0;

fn default_seeds() -> Vec<SeedKind> {
    vec![SeedKind::Continuation]
}

fn default_trials() -> usize {
    32
}

/// A study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "StudyFile")]
pub struct StudyConfig {
    /// The study.
    pub study: StudySpec,
    /// The problem template.
    pub problem: ProblemConfig,
}

/// A study file as it stands in the file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    study: StudyTable,
    problem: ProblemConfig,
}

impl TryFrom<StudyFile> for StudyConfig {
    type Error = Error;
    fn try_from(f: StudyFile) -> Result<Self> {
        Ok(StudyConfig {
            study: f.study.try_into()?,
            problem: f.problem,
        })
    }
}

impl StudyConfig {
    /// Parse a study file.
    pub fn from_toml(text: &str) -> Result<Self> {
        let file: StudyFile = toml::from_str(text).map_err(|e| {
            Error::invalid(
                "study file",
                e.message().to_string() + &crate::config::span_hint(text, e.span()),
                "a valid study TOML (see `sailcycler study --help`)",
            )
        })?;
        let cfg = StudyConfig::try_from(file)?;
        cfg.cells()?;
        Ok(cfg)
    }

    /// The departure slices of a `t0_sweep` (see [`departure_slices`]); `None` for the
    /// other kinds.
    pub fn departure_slices(&self) -> Result<Option<Vec<DepartureSlice>>> {
        let StudyKind::T0Sweep {
            departure_from,
            departure_to,
            slice_days,
        } = &self.study.kind
        else {
            return Ok(None);
        };
        let system = StarSystem::by_name(&self.problem.system)?;
        departure_slices(&system, departure_from, departure_to, *slice_days).map(Some)
    }

    /// The fields of the problem template that every cell sets would be silently
    /// overwritten, so they are refused; those a kind takes from the template must be there.
    /// Grid kinds set the sequence, T_max and v∞ bounds from their axes; a `t0_sweep` takes
    /// them from the template (it must give `sequence` and `t_max`) and sets the t0 window;
    /// every kind takes its starts from `study.seeds`, not `guess.warm_start`.
    fn check_template(&self) -> Result<()> {
        let t = &self.problem;
        let sweep = matches!(self.study.kind, StudyKind::T0Sweep { .. });
        let vinf_names: Vec<&String> = t.vinf.keys().collect();
        let cell_sets = if sweep {
            "absent: every cell of a t0_sweep sets its t0 window (the slice); the starts come \
             from study.seeds"
        } else {
            "absent: every cell of a study sets it (the sequence, T_max and v∞ bounds from the \
             study axes; the starts from study.seeds)"
        };
        for (field, set, value, kind_sets) in [
            (
                "problem.sequence",
                !t.sequence.is_empty(),
                format!("{:?}", t.sequence),
                !sweep,
            ),
            (
                "problem.t_max",
                t.t_max.is_some(),
                t.t_max.map(|t| t.to_string()).unwrap_or_default(),
                !sweep,
            ),
            (
                "problem.vinf",
                !t.vinf.is_empty(),
                format!("{vinf_names:?}"),
                !sweep,
            ),
            (
                "problem.t0_window",
                t.t0_window.is_some(),
                format!("{:?}", t.t0_window),
                sweep,
            ),
            (
                "problem.t0_window_days",
                t.t0_window_days.is_some(),
                format!("{:?}", t.t0_window_days),
                sweep,
            ),
            (
                "problem.guess.warm_start",
                t.guess.warm_start != crate::config::GuessConfig::default().warm_start,
                format!("\"{}\"", t.guess.warm_start),
                true,
            ),
        ] {
            if set && kind_sets {
                return Err(Error::invalid(field, value, cell_sets));
            }
        }
        if let Some(s) = &t.guess.screen {
            return Err(Error::invalid(
                "problem.guess.screen",
                format!("{{ iterations = {}, keep = {} }}", s.iterations, s.keep),
                "absent: a study screens its cells' trials by study.screen",
            ));
        }
        if sweep {
            for (field, missing) in [
                ("problem.sequence", t.sequence.is_empty()),
                ("problem.t_max", t.t_max.is_none()),
            ] {
                if missing {
                    return Err(Error::invalid(
                        field,
                        "missing",
                        "set in the template: a t0_sweep scans the departure of the \
                         template's chain",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Check the `[study]` table and the settings of the problem template (the cells' own
    /// problems are checked by [`StudyConfig::cells`]).
    pub fn validate(&self) -> Result<()> {
        let s = &self.study;
        use crate::config::{MAX_LEGS, MAX_TRIALS};
        for (field, n) in [
            ("study.trials", s.trials),
            ("study.fresh_trials", s.fresh_trials),
            ("study.stale_trials", s.stale_trials),
        ] {
            let lo = u64::from(field == "study.trials");
            crate::config::count(field, n as u64, lo, MAX_TRIALS as u64)?;
        }
        if let Some(sc) = &s.screen {
            sc.validate("study.screen")?;
        }
        let (axes, pairs): (Vec<(&str, &Vec<f64>)>, _) = match &s.kind {
            StudyKind::SelfCycler {
                n_legs,
                vinf_lower_km_s,
                ..
            } => {
                let mut legs = n_legs.clone();
                legs.sort();
                if let Some(w) = legs.windows(2).find(|w| w[0] == w[1]) {
                    return Err(Error::invalid(
                        "study.n_legs",
                        w[0],
                        "distinct values (a grid axis)",
                    ));
                }
                if let Some(n) = n_legs.iter().find(|n| **n > MAX_LEGS) {
                    return Err(Error::invalid(
                        "study.n_legs",
                        n,
                        format!("at most {MAX_LEGS} legs"),
                    ));
                }
                (vec![("study.vinf_lower_km_s", vinf_lower_km_s)], None)
            }
            StudyKind::Extension { n_pairs_max, .. } => {
                (vec![], Some(("study.n_pairs_max", *n_pairs_max)))
            }
            StudyKind::Continuation {
                n_pairs,
                vinf_upper_a_km_s,
                vinf_upper_b_km_s,
                sweeps,
                ..
            } => {
                if *sweeps > 100 {
                    return Err(Error::invalid(
                        "study.sweeps",
                        sweeps,
                        "an integer in [0, 100]",
                    ));
                }
                (
                    vec![
                        ("study.vinf_upper_a_km_s", vinf_upper_a_km_s),
                        ("study.vinf_upper_b_km_s", vinf_upper_b_km_s),
                    ],
                    Some(("study.n_pairs", *n_pairs)),
                )
            }
            StudyKind::T0Sweep { .. } => {
                self.departure_slices()?;
                (vec![], None)
            }
        };
        for (field, axis) in axes {
            if let Some(v) = axis
                .iter()
                .find(|v| !(v.is_finite() && **v >= 0.0 && **v <= 100.0))
            {
                return Err(Error::invalid(field, v, "values in [0, 100] km/s"));
            }
            if axis.len() > 200 {
                return Err(Error::invalid(field, axis.len(), "at most 200 values"));
            }
            let mut sorted = axis.clone();
            sorted.sort_by(f64::total_cmp);
            if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
                return Err(Error::invalid(field, w[0], "distinct values (a grid axis)"));
            }
        }
        if let Some((field, n)) = pairs.filter(|(_, n)| *n == 0 || 2 * n > MAX_LEGS) {
            return Err(Error::invalid(
                field,
                n,
                format!("an integer in [1, {}]", MAX_LEGS / 2),
            ));
        }
        self.problem.validate_settings()?;
        self.check_template()?;
        if s.seeds.contains(&SeedKind::Previous) && s.previous_run.is_none() {
            return Err(Error::invalid(
                "study.seeds",
                "\"previous\"",
                "only together with study.previous_run (the folder whose cells seed the trials)",
            ));
        }
        Ok(())
    }
}
