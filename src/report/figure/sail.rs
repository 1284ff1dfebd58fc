//! The sail layer of a trajectory figure: the path of each zero-order-hold segment coloured
//! by its cone angle, with an arrow of the sail acceleration at the segment's midpoint.

use plotters::style::RGBColor;

use super::colorbar::ColorBar;
use super::colormap::viridis;
use super::{check_points, check_polyline, FigureError};

/// One constant-attitude segment of a sail arc.
#[derive(Debug, Clone, PartialEq)]
pub struct SailSegment {
    /// The path flown in the segment, `[x, y]` in AU (at least two points).
    pub points: Vec<[f64; 2]>,
    /// Cone angle `a` of the segment in degrees: 0 face-on (full push), 90 edge-on (none).
    pub cone_deg: f64,
    /// Where the push arrow starts: the position at the segment's mid-time, `[x, y]` in AU.
    pub midpoint: [f64; 2],
    /// The sail acceleration at `midpoint` projected into the x–y plane, in the
    /// [`SailLayer::push_unit`]; the arrow's length is proportional to its magnitude.
    pub push: [f64; 2],
}

/// The sail arcs of a trajectory figure.
#[derive(Debug, Clone, PartialEq)]
pub struct SailLayer {
    /// Every segment of every sail arc, in any order.
    pub segments: Vec<SailSegment>,
    /// Unit of [`SailSegment::push`], e.g. "mm/s²"; the legend gives the longest arrow's
    /// acceleration in it.
    pub push_unit: String,
}

/// A push arrow `(tail, tip)` in AU.
pub(super) type Arrow = ([f64; 2], [f64; 2]);

/// Label of the cone-angle colour bar.
pub(super) const CONE_LABEL: &str = "cone angle a (deg)";

/// Length of the longest push arrow as a fraction of the side of the plotted square.
pub(super) const LONGEST_ARROW: f64 = 0.08;

/// Fraction of viridis used for cone angles: its last tenth (yellow) is too faint a line
/// on white.
const CONE_VIRIDIS_SPAN: f64 = 0.9;

/// The colour of the fraction `t ∈ [0, 1]` of the cone-angle range, 0 face-on (dark
/// purple) to 1 edge-on (yellow-green): the harder the sail pushes, the darker the path.
pub(super) fn cone_colormap(t: f64) -> RGBColor {
    viridis(CONE_VIRIDIS_SPAN * t.clamp(0.0, 1.0))
}

/// The colour of a segment flown at cone angle `cone_deg` (clamped into 0 … 90°).
pub(super) fn cone_color(cone_deg: f64) -> RGBColor {
    cone_colormap(cone_deg / 90.0)
}

/// The colour bar of the cone angle, 0 … 90° ticked every 15°.
pub(super) fn cone_colorbar() -> ColorBar<'static> {
    ColorBar {
        range: (0.0, 90.0),
        ticks: (0..=6).map(|k| 15.0 * f64::from(k)).collect(),
        label: CONE_LABEL,
        colormap: &cone_colormap,
    }
}

impl SailLayer {
    pub(super) fn validate(&self) -> Result<(), FigureError> {
        for (i, s) in self.segments.iter().enumerate() {
            let what = format!("sail segment {i}");
            check_polyline(&what, &s.points, 2)?;
            check_points(&what, &[s.midpoint, s.push])?;
            if !s.cone_deg.is_finite() {
                return Err(FigureError::NonFinite {
                    what: format!("{what} cone angle"),
                });
            }
        }
        Ok(())
    }

    /// Magnitude of the longest push (0 without segments or pushes).
    pub(super) fn longest_push(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| s.push[0].hypot(s.push[1]))
            .fold(0.0, f64::max)
    }

    /// The arrows `(tail, tip)` in AU, the longest `length` AU long, of every segment with
    /// a non-zero push.
    pub(super) fn arrows(&self, length: f64) -> Vec<Arrow> {
        let longest = self.longest_push();
        if longest == 0.0 {
            return Vec::new();
        }
        let scale = length / longest;
        self.segments
            .iter()
            .filter(|s| s.push != [0.0, 0.0])
            .map(|s| {
                let m = s.midpoint;
                (m, [m[0] + scale * s.push[0], m[1] + scale * s.push[1]])
            })
            .collect()
    }

    /// The legend label of the push arrows, naming the longest arrow's acceleration.
    pub(super) fn push_label(&self) -> String {
        format!(
            "sail push (max {} {})",
            significant(self.longest_push()),
            self.push_unit
        )
    }
}

/// `v > 0` to two significant digits: fixed point down to 0.001, scientific below.
fn significant(v: f64) -> String {
    if v >= 1e-3 {
        let decimals = (1.0 - v.log10().floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.1e}").replace("e-", "e\u{2212}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_significant_digits() {
        assert_eq!(significant(0.0317), "0.032");
        assert_eq!(significant(1.26), "1.3");
        assert_eq!(significant(42.0), "42");
        assert_eq!(significant(2.5e-5), "2.5e\u{2212}5");
    }

    #[test]
    fn face_on_is_darkest() {
        assert_eq!(cone_color(0.0), viridis(0.0));
        assert_eq!(cone_color(90.0), viridis(CONE_VIRIDIS_SPAN));
        assert_eq!(cone_color(120.0), cone_color(90.0));
    }
}
