//! Stereographic steering coordinates of the NLP (`solver.steering_variables =
//! "stereographic"`, docs/nlp.md#stereographic-steering-coordinates).
//!
//! The chain's decision vector holds per segment the cone and clock angles `(a, c)`. The clock
//! is a polar angle: at the face-on cone `a = 0` it has no effect at all, near it a small
//! turn of the sail normal is a large change of `c`, and it is periodic, so a Newton step
//! along it can run through many turns (clock angles of 10⁵° in the committed stop-over
//! cells). Here the solver works instead with the stereographic projection of the sail normal
//! from the anti-sunward pole,
//!
//! ```text
//! p = w sin c,   q = w cos c,   w = tan(a/2)          (n̂ = ((1 − w²) û_r + 2p û_t + 2q û_h)/(1 + w²))
//! a = 2 atan w,  c = atan2(p, q)                       (w = √(p² + q²) ≤ 1)
//! ```
//!
//! a chart of the sunlit hemisphere without a polar point, in which the edge-on cone
//! `a = π/2` is the unit circle (not a point at infinity as for `tan a`, where the thrust
//! fades like `1/w²` and the iteration crawls outwards). The variables live in the box
//! `|p|, |q| ≤ 1.5` ([`DISK_BOUND`]); its parts beyond the circle are the **mirrored** normal
//! (`w → 1/w`, `c → c + π`): `a = π − 2 atan w`, `c = atan2(p, q) + π`, the same sail seen
//! from its other face, so every point of the box is a sail attitude of the chain's
//! `0 ≤ a ≤ π/2` and the chain itself is unchanged. The map is C¹ across the circle for the
//! dynamics (the acceleration's derivative along `a` vanishes at `a = π/2`); its second
//! derivative along `w` changes sign there.
//!
//! The NLP maps `y = (…, p, q, …)` to the chain's `x = (…, a, c, …)`; the constraint
//! Jacobian and the Hessian of the Lagrangian follow by the chain rule with the map's first
//! and second derivatives ([`SegmentMap`]):
//!
//! ```text
//! ∂g/∂y = ∂g/∂x M,                       M = ∂(a, c)/∂(p, q) per segment, identity elsewhere
//! ∇²_y L = Mᵀ ∇²_x L M + Σ_s (λᵀ ∂g/∂a_s) ∂²a_s/∂y² + (λᵀ ∂g/∂c_s) ∂²c_s/∂y²
//! ```
//!
//! With `u = 1 + w²`, `σ = 1` on the disk and `−1` beyond it, `a_w = 2σ/u`,
//! `a_ww = −4σ w/u²`:
//! ```text
//! ∂a/∂p = a_w p/w,  ∂a/∂q = a_w q/w,        ∂c/∂p = q/w²,  ∂c/∂q = −p/w²
//! ∂²a/∂p² = a_ww p²/w² + a_w q²/w³,  ∂²a/∂p∂q = (a_ww/w² − a_w/w³) pq,  ∂²a/∂q² = a_ww q²/w² + a_w p²/w³
//! ∂²c/∂p² = −2pq/w⁴,  ∂²c/∂p∂q = (p² − q²)/w⁴,  ∂²c/∂q² = 2pq/w⁴
//! ```
//! The clock factors grow like `1/w` and `1/w²` towards `w = 0`, where the chain's clock
//! column (`∝ sin a`) vanishes: the products are bounded, and a starting point keeps
//! `w ≥` [`MIN_RADIUS`] so that they are formed from non-zero factors.

use crate::chain::Chain;
use crate::scalar::Scalar;
use std::f64::consts::PI;

/// Half-width of the box `|p|, |q| ≤ 1.5` of the stereographic variables: it holds the unit
/// disk (the sunlit hemisphere) strictly inside, so that no edge-on attitude lies on a
/// bound (with a box of 1 an edge-on segment with an in-plane clock, `(p, q) = (±1, 0)`,
/// sat where the circle touches the box); beyond the circle the box holds mirrored normals
/// (`a ≥ π − 2 atan(1.5 √2) ≈ 50°`).
pub const DISK_BOUND: f64 = 1.5;

/// Smallest `w = √(p² + q²)` of a starting point (a face-on cone `a = 0` is moved to this
/// radius along its clock).
pub const MIN_RADIUS: f64 = 1e-8;

/// `(p, q)` of the cone and clock angles `(a, c)`: `w = tan(a/2)` (at least [`MIN_RADIUS`]).
pub fn to_stereographic(cone: f64, clock: f64) -> (f64, f64) {
    let w = (0.5 * cone).tan().max(MIN_RADIUS);
    let (s, c) = clock.sin_cos();
    (w * s, w * c)
}

/// `(a, c)` of `(p, q)`: `a = 2 atan w`, `c = atan2(p, q)` on the disk `w ≤ 1`; beyond it
/// the mirrored normal, `a = π − 2 atan w`, `c = atan2(p, q) + π`. Generic over [`Scalar`]:
/// with dual numbers it differentiates the map (the side of the circle is chosen on real
/// parts), the reference of [`SegmentMap`]'s hand-derived derivatives.
pub fn to_angles<D: Scalar>(p: D, q: D) -> (D, D) {
    let w = (p * p + q * q).sqrt();
    let c = p.atan2(q);
    if w.re() <= 1.0 {
        (w.atan() * 2.0, c)
    } else {
        (D::from(PI) - w.atan() * 2.0, c + PI)
    }
}

/// First and second derivatives of `(a, c)` with respect to `(p, q)` at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentMap {
    /// `M = [[∂a/∂p, ∂a/∂q], [∂c/∂p, ∂c/∂q]]`.
    pub jacobian: [[f64; 2]; 2],
    /// `∂²a/∂y²` as `[pp, pq, qq]`.
    pub cone_second: [f64; 3],
    /// `∂²c/∂y²` as `[pp, pq, qq]`.
    pub clock_second: [f64; 3],
}

impl SegmentMap {
    /// The map's derivatives at `(p, q)` (`w > 0`; the formulas of the module doc).
    pub fn at(p: f64, q: f64) -> Self {
        let w2 = p * p + q * q;
        let w = w2.sqrt();
        let u = 1.0 + w2;
        // da/dw and d²a/dw², mirrored beyond the disk
        let sign = if w <= 1.0 { 1.0 } else { -1.0 };
        let (aw, aww) = (sign * 2.0 / u, -sign * 4.0 * w / (u * u));
        let (w3, w4) = (w2 * w, w2 * w2);
        Self {
            jacobian: [[aw * p / w, aw * q / w], [q / w2, -p / w2]],
            cone_second: [
                aww * p * p / w2 + aw * q * q / w3,
                aww * p * q / w2 - aw * p * q / w3,
                aww * q * q / w2 + aw * p * p / w3,
            ],
            clock_second: [-2.0 * p * q / w4, (p * p - q * q) / w4, 2.0 * p * q / w4],
        }
    }
}

/// The steering slots of a chain and the bookkeeping that carries the chain's Jacobian and
/// Hessian of the Lagrangian over to the stereographic coordinates.
#[derive(Debug, Clone)]
pub struct StereographicCoordinates {
    /// `(cone slot, clock slot)` per segment (the cone slot holds `p`, the clock slot `q`).
    segments: Vec<(usize, usize)>,
    /// Segment of each slot (`usize::MAX`: not a steering slot).
    segment_of: Vec<usize>,
    /// Jacobian entries of each segment's two columns in one row: `(segment, entry of the
    /// cone column, entry of the clock column, row)`, by segment (within a segment in the
    /// Jacobian structure's order).
    jacobian_pairs: Vec<(usize, usize, usize, usize)>,
    /// The one to four terms `M_i[α] M_j[β] H_x(α, β)` of every Hessian entry `(i, j)`, entry
    /// after entry: those of entry `e` are `hessian_sources[hessian_offsets[e]..hessian_offsets[e + 1]]`.
    hessian_sources: Vec<Source>,
    hessian_offsets: Vec<usize>,
    /// Hessian entries of each segment's `(pp, pq, qq)` block (lower triangle: `(cone,
    /// cone)`, `(clock, cone)`, `(clock, clock)`).
    diagonal_blocks: Vec<[usize; 3]>,
}

/// One term of a transformed Hessian entry `H_y(i, j) = Σ M_i[α] M_j[β] H_x(α, β)`.
#[derive(Debug, Clone, Copy)]
struct Source {
    /// Entry of `H_x(α, β)` in the structure.
    entry: usize,
    /// The factor `M_i[α]` of the row index (None: a slot outside the steering, factor 1).
    left: Option<MapEntry>,
    /// The factor `M_j[β]` of the column index.
    right: Option<MapEntry>,
}

/// The entry `M[component][column]` of one segment's map: `∂(a or c)/∂(p or q)`.
#[derive(Debug, Clone, Copy)]
struct MapEntry {
    segment: u32,
    /// 0: the cone `a`, 1: the clock `c`.
    component: u8,
    /// 0: `p`, 1: `q`.
    column: u8,
}

impl StereographicCoordinates {
    /// The bookkeeping of `chain`'s Jacobian structure and lower-triangle Hessian structure
    /// ([`Chain::hessian_structure`], the one of both Hessian modes), which hold, with an
    /// entry of a steering slot, the entries of its segment partner.
    pub fn new(chain: &Chain) -> Self {
        let jacobian = chain.jacobian_structure();
        let hessian = chain.hessian_structure();
        let l = chain.layout();
        let n_var = l.len();
        let mut segments = Vec::new();
        let mut segment_of = vec![usize::MAX; n_var];
        for k in 0..chain.n_legs() {
            for i in 0..chain.shape.n_seg {
                let (a, c) = (l.cone(k, i), l.clock(k, i));
                segment_of[a] = segments.len();
                segment_of[c] = segments.len();
                segments.push((a, c));
            }
        }
        let mut entry_of = std::collections::HashMap::new();
        for (e, &(r, c)) in jacobian.iter().enumerate() {
            entry_of.insert((r, c), e);
        }
        let mut jacobian_pairs = Vec::new();
        for (e, &(r, c)) in jacobian.iter().enumerate() {
            let s = segment_of[c];
            if s != usize::MAX && segments[s].0 == c {
                let partner = entry_of
                    .get(&(r, segments[s].1))
                    .copied()
                    .expect("the chain's Jacobian holds both steering columns of a row");
                jacobian_pairs.push((s, e, partner, r));
            }
        }
        let mut hentry = std::collections::HashMap::new();
        for (e, &(i, j)) in hessian.iter().enumerate() {
            hentry.insert((i.max(j), i.min(j)), e);
        }
        let find = |i: usize, j: usize| {
            *hentry
                .get(&(i.max(j), i.min(j)))
                .expect("the chain's Hessian holds both steering slots of a segment")
        };
        // the x slots that a y slot mixes, with their map entries
        let sides = |i: usize| -> Vec<(usize, Option<MapEntry>)> {
            let s = segment_of[i];
            if s == usize::MAX {
                return vec![(i, None)];
            }
            let column = u8::from(segments[s].1 == i);
            let entry = |component| {
                Some(MapEntry {
                    segment: s as u32,
                    component,
                    column,
                })
            };
            vec![(segments[s].0, entry(0)), (segments[s].1, entry(1))]
        };
        let mut hessian_sources = Vec::with_capacity(4 * hessian.len());
        let mut hessian_offsets = Vec::with_capacity(hessian.len() + 1);
        hessian_offsets.push(0);
        for &(i, j) in &hessian {
            for (xi, left) in sides(i) {
                for (xj, right) in sides(j) {
                    hessian_sources.push(Source {
                        entry: find(xi, xj),
                        left,
                        right,
                    });
                }
            }
            hessian_offsets.push(hessian_sources.len());
        }
        // by segment, each segment's pairs in the structure's order (a stable sort), so that
        // `hessian` sums each segment's weights in one pass without a buffer
        jacobian_pairs.sort_by_key(|p| p.0);
        let diagonal_blocks = segments
            .iter()
            .map(|&(a, c)| [find(a, a), find(c, a), find(c, c)])
            .collect();
        Self {
            segments,
            segment_of,
            jacobian_pairs,
            hessian_sources,
            hessian_offsets,
            diagonal_blocks,
        }
    }

    /// Whether slot `i` holds a steering variable.
    pub fn is_steering(&self, i: usize) -> bool {
        self.segment_of[i] != usize::MAX
    }

    /// The chain's `x` of the NLP's `y`.
    pub fn to_chain(&self, y: &[f64]) -> Vec<f64> {
        let mut x = y.to_vec();
        for &(a, c) in &self.segments {
            (x[a], x[c]) = to_angles(y[a], y[c]);
        }
        x
    }

    /// The NLP's `y` of the chain's `x` ([`to_stereographic`] per segment).
    pub fn to_stereographic(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        for &(a, c) in &self.segments {
            (y[a], y[c]) = to_stereographic(x[a], x[c]);
        }
        y
    }

    /// The map's derivatives of every segment at `y`.
    pub fn maps(&self, y: &[f64]) -> Vec<SegmentMap> {
        self.segments
            .iter()
            .map(|&(a, c)| SegmentMap::at(y[a], y[c]))
            .collect()
    }

    /// `∂g/∂y` from the chain's `∂g/∂x` (values in the Jacobian structure's order).
    pub fn jacobian(&self, maps: &[SegmentMap], jac_x: &[f64], jac_y: &mut [f64]) {
        jac_y.copy_from_slice(jac_x);
        for &(s, ea, ec, _) in &self.jacobian_pairs {
            let m = &maps[s].jacobian;
            let (ja, jc) = (jac_x[ea], jac_x[ec]);
            jac_y[ea] = ja * m[0][0] + jc * m[1][0];
            jac_y[ec] = ja * m[0][1] + jc * m[1][1];
        }
    }

    /// `∇²_y L` from the chain's `∇²_x L` (lower triangle, the structure's order), with the
    /// curvature of the map weighted by `λᵀ ∂g/∂(a, c)` from the chain's Jacobian `jac_x`.
    pub fn hessian(
        &self,
        maps: &[SegmentMap],
        jac_x: &[f64],
        lambda: &[f64],
        h_x: &[f64],
        h_y: &mut [f64],
    ) {
        let factor = |side: Option<MapEntry>| match side {
            None => 1.0,
            Some(e) => maps[e.segment as usize].jacobian[e.component as usize][e.column as usize],
        };
        for (out, range) in h_y.iter_mut().zip(self.hessian_offsets.windows(2)) {
            *out = self.hessian_sources[range[0]..range[1]]
                .iter()
                .map(|t| factor(t.left) * factor(t.right) * h_x[t.entry])
                .sum();
        }
        // λᵀ ∂g/∂(a, c) of each segment (its pairs are contiguous in `jacobian_pairs`)
        let mut pairs = self.jacobian_pairs.iter().peekable();
        for (s, (block, map)) in self.diagonal_blocks.iter().zip(maps).enumerate() {
            let mut lj = [0.0; 2];
            while let Some(&(_, ea, ec, r)) = pairs.next_if(|p| p.0 == s) {
                lj[0] += lambda[r] * jac_x[ea];
                lj[1] += lambda[r] * jac_x[ec];
            }
            for (e, (da, dc)) in block
                .iter()
                .zip(map.cone_second.iter().zip(&map.clock_second))
            {
                h_y[*e] += lj[0] * da + lj[1] * dc;
            }
        }
    }
}
