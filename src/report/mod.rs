//! Reporting: turning study results into artefacts for papers.
//!
//! - [`figure`]: publication-quality PNG and SVG figures from plain data.
//! - [`output`]: atomic file writes (JSON, CSV).
//! - [`solution`]: `solution.json` of one solved chain; [`plots`]: its figures.

pub mod figure;
pub mod output;
pub mod plots;
pub mod solution;
