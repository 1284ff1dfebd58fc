//! The decision vector of the multi-leg chain, slot by slot (docs/nlp.md). Domain code never
//! indexes the flat vector by hand: it asks the [`Layout`].
//!
//! ```text
//! [ β | t0 | leg 0 … leg N−1 | boundary 0 … boundary N−1 ]
//! leg k      = [ (cone_i, clock_i) for i < n | T_k | w_0 … w_{n−2} ]      (3n slots)
//! boundary k = [ v⁺_k, d̂⁺_k (3) | v⁻_{k+1}, d̂⁻_{k+1} (3) ]               (8 slots)
//! ```
//! The last softmax logit of each leg is pinned to 0 (the gauge of docs/leg.md) and has no slot.

/// Index map of the decision vector of a chain with `n_legs` legs of `n_seg` segments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Number of legs N.
    pub n_legs: usize,
    /// Segments per leg n.
    pub n_seg: usize,
}

impl Layout {
    /// Slots per leg: 2n controls, the duration, n − 1 free logits.
    pub fn leg_len(&self) -> usize {
        3 * self.n_seg
    }
    /// Total number of variables.
    pub fn len(&self) -> usize {
        2 + self.n_legs * (self.leg_len() + 8)
    }
    /// Whether the layout is empty (never, for a valid chain).
    pub fn is_empty(&self) -> bool {
        self.n_legs == 0
    }
    /// Slot of β.
    pub fn beta(&self) -> usize {
        0
    }
    /// Slot of the start epoch t0.
    pub fn t0(&self) -> usize {
        1
    }
    fn leg(&self, k: usize) -> usize {
        debug_assert!(k < self.n_legs);
        2 + k * self.leg_len()
    }
    /// Slot of the cone angle of segment `i` of leg `k`.
    pub fn cone(&self, k: usize, i: usize) -> usize {
        self.leg(k) + 2 * i
    }
    /// Slot of the clock angle of segment `i` of leg `k`.
    pub fn clock(&self, k: usize, i: usize) -> usize {
        self.leg(k) + 2 * i + 1
    }
    /// Slot of the duration T_k.
    pub fn duration(&self, k: usize) -> usize {
        self.leg(k) + 2 * self.n_seg
    }
    /// Slot of the free logit `w_i`, `i < n − 1`, of leg `k`.
    pub fn logit(&self, k: usize, i: usize) -> usize {
        debug_assert!(i + 1 < self.n_seg);
        self.leg(k) + 2 * self.n_seg + 1 + i
    }
    fn boundary(&self, k: usize) -> usize {
        2 + self.n_legs * self.leg_len() + 8 * k
    }
    /// Slot of the departure excess speed `v⁺` at node `j < N` (its direction follows in the
    /// next three slots).
    pub fn v_out(&self, j: usize) -> usize {
        debug_assert!(j < self.n_legs);
        self.boundary(j)
    }
    /// Slot of the arrival excess speed `v⁻` at node `j ≥ 1` (direction in the next three).
    pub fn v_in(&self, j: usize) -> usize {
        debug_assert!(j >= 1 && j <= self.n_legs);
        self.boundary(j - 1) + 4
    }
}

/// Rows of the constraint vector.
///
/// ```text
/// [ mc of leg 0 … N−1 (6 each) | flyby eq, ineq at each flyby node | |d̂|² − 1 (2N) | Σ T_k ]
/// ```
/// Flyby nodes are the intermediate nodes whose excess speed is not fixed at zero; at an
/// instantaneous stop-over (v∞ ≡ 0) the flyby rows would be identically zero with a zero
/// gradient, which breaks IPOPT's constraint qualification, so they are left out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rows {
    /// Number of legs N.
    pub n_legs: usize,
    /// Intermediate nodes (1 ≤ j ≤ N − 1) that carry flyby constraints, increasing.
    pub flyby_nodes: Vec<usize>,
}

impl Rows {
    fn n_flyby(&self) -> usize {
        self.flyby_nodes.len()
    }
    /// First mismatch row of leg `k`.
    pub fn mismatch(&self, k: usize) -> usize {
        6 * k
    }
    /// Flyby energy equality at flyby node `j` (panics if `j` is not a flyby node).
    pub fn flyby_equality(&self, j: usize) -> usize {
        let pos = self
            .flyby_nodes
            .iter()
            .position(|&f| f == j)
            .expect("a flyby node");
        6 * self.n_legs + 2 * pos
    }
    /// Flyby turning inequality at intermediate node `j`.
    pub fn flyby_inequality(&self, j: usize) -> usize {
        self.flyby_equality(j) + 1
    }
    /// Direction norm of `d̂⁺_j` (j < N).
    pub fn norm_out(&self, j: usize) -> usize {
        6 * self.n_legs + 2 * self.n_flyby() + 2 * j
    }
    /// Direction norm of `d̂⁻_j` (j ≥ 1).
    pub fn norm_in(&self, j: usize) -> usize {
        self.norm_out(j - 1) + 1
    }
    /// The flight-time row `Σ T_k ≤ T_max`.
    pub fn total_time(&self) -> usize {
        6 * self.n_legs + 2 * self.n_flyby() + 2 * self.n_legs
    }
    /// Number of constraints.
    pub fn len(&self) -> usize {
        self.total_time() + 1
    }
    /// Whether there are no rows (never).
    pub fn is_empty(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_slot_is_used_exactly_once() {
        for (n_legs, n_seg) in [(1, 1), (2, 3), (5, 10)] {
            let l = Layout { n_legs, n_seg };
            let mut used = vec![0; l.len()];
            used[l.beta()] += 1;
            used[l.t0()] += 1;
            for k in 0..n_legs {
                for i in 0..n_seg {
                    used[l.cone(k, i)] += 1;
                    used[l.clock(k, i)] += 1;
                }
                used[l.duration(k)] += 1;
                for i in 0..n_seg - 1 {
                    used[l.logit(k, i)] += 1;
                }
            }
            for j in 0..n_legs {
                for d in 0..4 {
                    used[l.v_out(j) + d] += 1;
                    used[l.v_in(j + 1) + d] += 1;
                }
            }
            assert!(used.iter().all(|&u| u == 1), "{used:?}");
            let r = Rows {
                n_legs,
                flyby_nodes: (1..n_legs).collect(),
            };
            let mut rows = vec![0; r.len()];
            for k in 0..n_legs {
                for d in 0..6 {
                    rows[r.mismatch(k) + d] += 1;
                }
                rows[r.norm_out(k)] += 1;
                rows[r.norm_in(k + 1)] += 1;
            }
            for j in 1..n_legs {
                rows[r.flyby_equality(j)] += 1;
                rows[r.flyby_inequality(j)] += 1;
            }
            rows[r.total_time()] += 1;
            assert!(rows.iter().all(|&u| u == 1), "{rows:?}");
        }
    }
}
