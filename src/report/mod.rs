//! Reporting: turning study results into artefacts for papers.
//!
//! - [`figure`]: publication-quality PNG and SVG figures from plain data.

pub mod figure;
