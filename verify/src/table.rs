//! The result table of the harness: one [`Row`] per Jacobian block, aggregated over every
//! case (random state, random leg, planet, …) in which the block was checked.
//!
//! A case passes a reference (AD or FD) when `max|analytic − ref| ≤ atol` **or**
//! `max|analytic − ref| / max|ref| ≤ rtol` ([`BlockCheck::passes_ad`],
//! [`BlockCheck::passes_fd`]); a row passes when every one of its cases passes both
//! references. The printed errors are the maxima over the cases.

use sailcycler::check::{BlockCheck, Thresholds};
use std::fmt::Write as _;

/// One Jacobian block, aggregated over all the cases it was checked in.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Family of checks, e.g. `rhs`, `leg`, `grid`, `ephemeris`.
    pub family: &'static str,
    /// Block name, e.g. `∂mc/∂x0`.
    pub block: String,
    /// Thresholds the block is judged by.
    pub thresholds: Thresholds,
    /// Number of cases.
    pub cases: usize,
    /// Maximum over the cases of max |analytic − AD|.
    pub abs_ad: f64,
    /// Maximum over the cases of max |analytic − AD| / max |AD|.
    pub rel_ad: f64,
    /// Maximum over the cases of max |analytic − FD|.
    pub abs_fd: f64,
    /// Maximum over the cases of max |analytic − FD| / max |FD|.
    pub rel_fd: f64,
    /// Labels of the cases that failed (against AD or FD).
    pub failures: Vec<String>,
}

impl Row {
    /// Whether every case passed both references.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

/// The table of rows, in the order their blocks were first seen.
#[derive(Debug, Clone, Default)]
pub struct Table {
    rows: Vec<Row>,
}

impl Table {
    /// Record one case of a block check under `family`, labelled `case` (used only to name
    /// failing cases).
    pub fn add(
        &mut self,
        family: &'static str,
        case: &str,
        check: &BlockCheck,
        thresholds: Thresholds,
    ) {
        let idx = match self
            .rows
            .iter()
            .position(|r| r.family == family && r.block == check.name)
        {
            Some(i) => i,
            None => {
                self.rows.push(Row {
                    family,
                    block: check.name.clone(),
                    thresholds,
                    cases: 0,
                    abs_ad: 0.0,
                    rel_ad: 0.0,
                    abs_fd: 0.0,
                    rel_fd: 0.0,
                    failures: Vec::new(),
                });
                self.rows.len() - 1
            }
        };
        let row = &mut self.rows[idx];
        assert_eq!(
            row.thresholds, thresholds,
            "one threshold set per block ({family} {})",
            check.name
        );
        row.cases += 1;
        // NaN must not hide behind f64::max: a NaN error is reported as NaN and fails below.
        let worst = |a: f64, b: f64| {
            if a.is_nan() || b.is_nan() {
                f64::NAN
            } else {
                a.max(b)
            }
        };
        row.abs_ad = worst(row.abs_ad, check.abs_ad);
        row.rel_ad = worst(row.rel_ad, check.rel_ad);
        row.abs_fd = worst(row.abs_fd, check.abs_fd);
        row.rel_fd = worst(row.rel_fd, check.rel_fd);
        let ad = check.passes_ad(&thresholds);
        let fd = check.passes_fd(&thresholds);
        if !(ad && fd) {
            let which = match (ad, fd) {
                (false, false) => "AD and FD",
                (false, true) => "AD",
                _ => "FD",
            };
            row.failures.push(format!(
                "{case} (vs {which}: abs/rel AD {:.1e}/{:.1e}, FD {:.1e}/{:.1e})",
                check.abs_ad, check.rel_ad, check.abs_fd, check.rel_fd
            ));
        }
    }

    /// The rows.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// Whether every row passed.
    pub fn all_passed(&self) -> bool {
        self.rows.iter().all(Row::passed)
    }

    /// The table as text: a header line, one line per row, then the failing cases.
    pub fn render(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:<10} {:<22} {:>5} | {:>9} {:>9} | {:>9} {:>9} | {:>15} {:>15} | result",
            "family",
            "block",
            "cases",
            "abs AD",
            "rel AD",
            "abs FD",
            "rel FD",
            "rtol/atol AD",
            "rtol/atol FD"
        );
        let _ = writeln!(s, "{}", "-".repeat(128));
        for r in &self.rows {
            let t = r.thresholds;
            let _ = writeln!(
                s,
                "{:<10} {:<22} {:>5} | {:>9.2e} {:>9.2e} | {:>9.2e} {:>9.2e} | {:>7.0e}/{:<7.0e} {:>7.0e}/{:<7.0e} | {}",
                r.family,
                r.block,
                r.cases,
                r.abs_ad,
                r.rel_ad,
                r.abs_fd,
                r.rel_fd,
                t.rtol_ad,
                t.atol_ad,
                t.rtol_fd,
                t.atol_fd,
                if r.passed() { "PASS" } else { "FAIL" }
            );
        }
        for r in self.rows.iter().filter(|r| !r.passed()) {
            let _ = writeln!(
                s,
                "\nFAIL {} {}: {} of {} cases",
                r.family,
                r.block,
                r.failures.len(),
                r.cases
            );
            for f in &r.failures {
                let _ = writeln!(s, "  {f}");
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(name: &str, abs_ad: f64, rel_ad: f64, abs_fd: f64, rel_fd: f64) -> BlockCheck {
        BlockCheck {
            name: name.into(),
            abs_ad,
            rel_ad,
            abs_fd,
            rel_fd,
        }
    }

    #[test]
    fn rows_aggregate_maxima_and_fail_on_any_failing_case() {
        let t = Thresholds::RHS;
        let mut table = Table::default();
        table.add("rhs", "a", &check("∂f/∂x", 1e-16, 1e-15, 1e-10, 1e-9), t);
        table.add("rhs", "b", &check("∂f/∂x", 2e-16, 3e-16, 3e-10, 2e-9), t);
        table.add("rhs", "a", &check("∂f/∂u", 1e-16, 1e-15, 1e-10, 1e-9), t);
        assert!(table.all_passed());
        let r = &table.rows()[0];
        assert_eq!(
            (r.cases, r.abs_ad, r.rel_ad, r.abs_fd, r.rel_fd),
            (2, 2e-16, 1e-15, 3e-10, 2e-9)
        );
        assert_eq!(table.rows().len(), 2);
        // abs and rel both above the AD thresholds in one case: the row fails, and says why
        table.add("rhs", "c", &check("∂f/∂u", 1e-6, 1e-6, 1e-10, 1e-9), t);
        assert!(!table.all_passed());
        let text = table.render();
        assert!(
            text.contains("FAIL rhs ∂f/∂u: 1 of 2 cases") && text.contains("c (vs AD:"),
            "{text}"
        );
    }

    #[test]
    fn nan_errors_fail_and_are_reported_as_nan() {
        let mut table = Table::default();
        table.add(
            "leg",
            "x",
            &check("∂mc/∂β", 0.0, 0.0, 0.0, 0.0),
            Thresholds::PROPAGATED,
        );
        table.add(
            "leg",
            "y",
            &check("∂mc/∂β", f64::NAN, f64::NAN, 0.0, 0.0),
            Thresholds::PROPAGATED,
        );
        assert!(!table.all_passed());
        assert!(table.rows()[0].abs_ad.is_nan());
    }
}
