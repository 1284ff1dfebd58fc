//! Hand-derived second derivatives of the sail acceleration, for the second-order
//! sensitivities of a segment ([`crate::propagate::propagate_adjoint_second_order`], which
//! uses their contraction with an adjoint, [`ContractedSecond`]).
//!
//! With `ρ = |r|`, `h = r×v`, `η = |h|` and the coefficients `k̃ = (k_r − 1, k_t, k_h)`
//! ([`Steering::sail_rth`], gravity folded into the radial one) the acceleration is a sum of
//! three products of a coefficient, a scalar and a vector:
//! ```text
//! v' = Σ_j k̃_j s_j w_j,   (s_1, w_1) = (ρ⁻³, r),  (s_2, w_2) = (η⁻¹ρ⁻³, h×r),  (s_3, w_3) = (η⁻¹ρ⁻², h)
//! ```
//! (`û_r = r/ρ`, `û_t = (h×r)/(ηρ)`, `û_h = h/η`). Along directions `a`, `b` of
//! `z = (r, v, u)`, `u = (cone, clock, β)`, with `z_a = (r_a, v_a, u_a)`, write `λ_a = ρ_a/ρ`,
//! `ν_a = η_a/η` for the logarithmic derivatives of `ρ` and `η`:
//! ```text
//! λ_a  = û_r·r_a / ρ,                          λ_ab = r_a·r_b/ρ² − 2 λ_a λ_b
//! h_a  = r_a×v + r×v_a,                        h_ab = r_a×v_b + r_b×v_a
//! ν_a  = h·h_a / η²,                           ν_ab = (h_a·h_b + h·h_ab)/η² − 2 ν_a ν_b
//! s_j = η^{m_j} ρ^{n_j}, (m, n)_j = (0, −3), (−1, −3), (−1, −2):
//!   L_ja = m_j ν_a + n_j λ_a,  s_ja = s_j L_ja,  s_jab = s_j (L_ja L_jb + m_j ν_ab + n_j λ_ab)
//! w_1a = r_a,            w_1ab = 0
//! w_2a = h_a×r + h×r_a,  w_2ab = h_ab×r + h_a×r_b + h_b×r_a
//! w_3a = h_a,            w_3ab = h_ab
//! k̃_ja = (∂k_j/∂u) u_a,  k̃_jab = u_aᵀ (∂²k_j/∂u²) u_b          (Steering::sail_rth_du, sail_rth_duu)
//! P_j = k̃_j s_j,  P_ja = k̃_ja s_j + k̃_j s_ja,  P_jab = k̃_jab s_j + k̃_ja s_jb + k̃_jb s_ja + k̃_j s_jab
//! ∂²v'/∂z_a∂z_b = Σ_j P_jab w_j + P_ja w_jb + P_jb w_ja + P_j w_jab
//! ```
//! The position rows of `f` (`r' = v`) are linear, so these are all second derivatives of
//! `f(x; u)`. Checked against hyper-dual and dual differentiation of [`super::steered_rhs`]
//! and [`super::steered_rhs_jacobians`] in `tests/properties.rs`.

use super::{frame_and_inverse_radius, SailControl, Steering};
use crate::error::Result;
use crate::scalar::Scalar;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// `(m_j, n_j)` of `s_j = η^{m_j} ρ^{n_j}`.
const POWERS: [(f64, f64); 3] = [(0.0, -3.0), (-1.0, -3.0), (-1.0, -2.0)];

impl<D: Scalar> Steering<D> {
    /// `∂² sail_rth / ∂u²`, `u = (cone, clock, β)`: one symmetric 3×3 per component
    /// `(r, t, h)`. With `g = cos³a`, `q = cos²a sin a` (`k_r = β g`, `k_t = β q sin c`,
    /// `k_h = β q cos c`; `k` is linear in β):
    /// ```text
    /// g'  = −3 cos²a sin a,          g'' = 3 cos a (2 sin²a − cos²a)
    /// q'  = cos a (cos²a − 2 sin²a), q'' = sin a (2 sin²a − 7 cos²a)
    /// ∂²k_r: aa β g'', aβ g'                               (others 0)
    /// ∂²k_t: aa β q'' sin c, ac β q' cos c, aβ q' sin c, cc −β q sin c, cβ q cos c
    /// ∂²k_h: aa β q'' cos c, ac −β q' sin c, aβ q' cos c, cc −β q cos c, cβ −q sin c
    /// ```
    pub fn sail_rth_duu(&self) -> [Matrix3<D>; 3] {
        let (sa, ca) = self.cone_sc;
        let (sc, cc) = self.clock_sc;
        let beta = self.control.beta;
        let (s2, c2) = (sa * sa, ca * ca);
        let g1 = -(c2 * sa * 3.0);
        let g2 = ca * (s2 * 2.0 - c2) * 3.0;
        let q = c2 * sa;
        let q1 = ca * (c2 - s2 * 2.0);
        let q2 = sa * (s2 * 2.0 - c2 * 7.0);
        let z = D::from(0.0);
        let sym =
            |aa: D, ac: D, ab: D, cc_: D, cb: D| Matrix3::new(aa, ac, ab, ac, cc_, cb, ab, cb, z);
        [
            sym(beta * g2, z, g1, z, z),
            sym(
                beta * q2 * sc,
                beta * q1 * cc,
                q1 * sc,
                -(beta * q * sc),
                q * cc,
            ),
            sym(
                beta * q2 * cc,
                -(beta * q1 * sc),
                q1 * cc,
                -(beta * q * cc),
                -(q * sc),
            ),
        ]
    }
}

/// The second derivatives `∂²v'/∂z_a∂z_b` of the acceleration along `N` directions
/// `z_a = (r_a, v_a, u_a)` (the columns of a 9 × N matrix), for all pairs `(a, b)`: the
/// first-order quantities of each direction are computed once in [`Self::new`], each pair
/// costs one [`Self::pair`]. Fixed size, no heap allocation.
#[derive(Debug, Clone, Copy)]
pub struct AccelerationSecond<D: Scalar, const N: usize> {
    r: Vector3<D>,
    h: Vector3<D>,
    inv_r2: D,
    inv_h2: D,
    /// `w_j` and `P_j`, `s_j`.
    w: [Vector3<D>; 3],
    p: [D; 3],
    s: [D; 3],
    ra: [Vector3<D>; N],
    va: [Vector3<D>; N],
    ha: [Vector3<D>; N],
    w2a: [Vector3<D>; N],
    lam: [D; N],
    nu: [D; N],
    /// `k̃_ja` and `P_ja` per direction.
    ka: [[D; 3]; N],
    pa: [[D; 3]; N],
    /// `(∂²k_j/∂u²) u_a` per direction and component.
    kuu_a: [[Vector3<D>; 3]; N],
    ua: [Vector3<D>; N],
}

impl<D: Scalar, const N: usize> AccelerationSecond<D, N> {
    /// The first-order quantities at `x` under steering `s` (`kuu` = [`Steering::sail_rth_duu`],
    /// passed in so a propagation computes it once per segment) along the columns of `dirs`
    /// (rows `r` 0–2, `v` 3–5, `u` 6–8). Errors where the orbital frame is singular.
    #[inline(always)]
    pub fn new(
        x: &SVector<D, 6>,
        s: &Steering<D>,
        kuu: &[Matrix3<D>; 3],
        dirs: &SMatrix<D, 9, N>,
    ) -> Result<Self> {
        let (_, inv_rn, inv_hn) = frame_and_inverse_radius(x)?;
        let r = Vector3::new(x[0], x[1], x[2]);
        let v = Vector3::new(x[3], x[4], x[5]);
        let h = r.cross(&v);
        let inv_r2 = inv_rn * inv_rn;
        let inv_h2 = inv_hn * inv_hn;
        let [kr, kt, kh] = s.sail_rth;
        let k = [kr - D::from(1.0), kt, kh];
        let sv = [inv_r2 * inv_rn, inv_hn * inv_r2 * inv_rn, inv_hn * inv_r2];
        let w = [r, h.cross(&r), h];
        let p = [k[0] * sv[0], k[1] * sv[1], k[2] * sv[2]];
        let z3 = Vector3::from_element(D::from(0.0));
        let z = D::from(0.0);
        let mut out = Self {
            r,
            h,
            inv_r2,
            inv_h2,
            w,
            p,
            s: sv,
            ra: [z3; N],
            va: [z3; N],
            ha: [z3; N],
            w2a: [z3; N],
            lam: [z; N],
            nu: [z; N],
            ka: [[z; 3]; N],
            pa: [[z; 3]; N],
            kuu_a: [[z3; 3]; N],
            ua: [z3; N],
        };
        for a in 0..N {
            let d = dirs.column(a);
            let ra = Vector3::new(d[0], d[1], d[2]);
            let va = Vector3::new(d[3], d[4], d[5]);
            let ua = Vector3::new(d[6], d[7], d[8]);
            let ha = ra.cross(&v) + r.cross(&va);
            let lam = r.dot(&ra) * inv_r2;
            let nu = h.dot(&ha) * inv_h2;
            let ka = s.sail_rth_du * ua;
            for j in 0..3 {
                let (m, n) = POWERS[j];
                let l = nu * m + lam * n;
                out.ka[a][j] = ka[j];
                out.pa[a][j] = sv[j] * (ka[j] + k[j] * l);
                out.kuu_a[a][j] = kuu[j] * ua;
            }
            out.ra[a] = ra;
            out.va[a] = va;
            out.ha[a] = ha;
            out.w2a[a] = ha.cross(&r) + h.cross(&ra);
            out.lam[a] = lam;
            out.nu[a] = nu;
            out.ua[a] = ua;
        }
        Ok(out)
    }

    /// `∂²v'/∂z_a∂z_b` (symmetric in `a`, `b`).
    #[inline]
    pub fn pair(&self, a: usize, b: usize) -> Vector3<D> {
        self.pair_with::<true>(a, b)
    }

    /// [`Self::pair`] for a direction `a` without a control part (`u_a = 0`, e.g. a column of
    /// the state transition matrix): then `k̃_ja = 0` and `k̃_jab = 0`, and the terms they
    /// multiply are skipped — the same value, bit for bit, as [`Self::pair`] gives (they
    /// only add exact zeros), for ≈ 11 % fewer operations. (With `u_b = 0` as well the one
    /// remaining `k̃_jb` term is an exact zero.)
    #[inline]
    pub fn pair_without_control(&self, a: usize, b: usize) -> Vector3<D> {
        debug_assert!(self.ua[a].iter().all(|c| c.re() == 0.0));
        self.pair_with::<false>(a, b)
    }

    #[inline(always)]
    fn pair_with<const CONTROL_A: bool>(&self, a: usize, b: usize) -> Vector3<D> {
        let (la, lb) = (self.lam[a], self.lam[b]);
        let (na, nb) = (self.nu[a], self.nu[b]);
        let lab = self.ra[a].dot(&self.ra[b]) * self.inv_r2 - la * lb * 2.0;
        let hab = self.ra[a].cross(&self.va[b]) + self.ra[b].cross(&self.va[a]);
        let nab = (self.ha[a].dot(&self.ha[b]) + self.h.dot(&hab)) * self.inv_h2 - na * nb * 2.0;
        let wa = [self.ra[a], self.w2a[a], self.ha[a]];
        let wb = [self.ra[b], self.w2a[b], self.ha[b]];
        let w2ab =
            hab.cross(&self.r) + self.ha[a].cross(&self.ra[b]) + self.ha[b].cross(&self.ra[a]);
        let pab = self.p_ab::<CONTROL_A>(a, b, lab, nab);
        let mut acc = self.w[1] * D::from(0.0);
        for j in 0..3 {
            acc += self.w[j] * pab[j] + wb[j] * self.pa[a][j] + wa[j] * self.pa[b][j];
        }
        acc += w2ab * self.p[1] + hab * self.p[2];
        acc
    }

    /// `P_jab` (j = 1, 2, 3) of the pair `(a, b)`, given its `λ_ab` and `ν_ab`; with
    /// `CONTROL_A = false` (`u_a = 0`, so `k̃_ja = k̃_jab = 0`) the sums without their zero terms.
    #[inline(always)]
    fn p_ab<const CONTROL_A: bool>(&self, a: usize, b: usize, lab: D, nab: D) -> [D; 3] {
        let (la, lb) = (self.lam[a], self.lam[b]);
        let (na, nb) = (self.nu[a], self.nu[b]);
        let mut out = [D::from(0.0); 3];
        for (j, &(m, n)) in POWERS.iter().enumerate() {
            let lja = na * m + la * n;
            let ljb = nb * m + lb * n;
            let ljab = nab * m + lab * n;
            let s = self.s[j];
            let k = self.p[j]; // k̃_j s_j
            let kb = self.ka[b][j];
            out[j] = if CONTROL_A {
                let ka = self.ka[a][j];
                let kab = self.ua[a].dot(&self.kuu_a[b][j]);
                kab * s + (ka * ljb + kb * lja) * s + k * (lja * ljb + ljab)
            } else {
                (kb * lja) * s + k * (lja * ljb + ljab)
            };
        }
        out
    }
}

/// `ℓ·∂²v'/∂z_a∂z_b` for one weight `ℓ` (the velocity part of an adjoint) and all pairs of
/// the directions of an [`AccelerationSecond`]: its [`AccelerationSecond::pair`] contracted
/// with `ℓ` in about a third of the operations. With `q = r×ℓ` the triple products move every
/// cross product of a pair into per-direction vectors,
/// ```text
/// ℓ·h_ab = r_a·(v_b×ℓ) + r_b·(v_a×ℓ),   ℓ·(h_ab×r) = r_a·(v_b×q) + r_b·(v_a×q),
/// ℓ·(h_a×r_b) = r_b·(ℓ×h_a),             h·h_ab = r_a·(v_b×h) + r_b·(v_a×h),
/// ℓ·∂²v'/∂z_a∂z_b = Σ_j [P_jab (ℓ·w_j) + P_ja (ℓ·w_jb) + P_jb (ℓ·w_ja)] + r_a·N_b + r_b·N_a,
/// N_a = P_2 (v_a×q + ℓ×h_a) + P_3 (v_a×ℓ)
/// ```
/// (the last two terms are `P_2 ℓ·w_2ab + P_3 ℓ·w_3ab`), so a pair costs six 3-vector dot
/// products and the scalar sums.
#[derive(Debug, Clone, Copy)]
pub struct ContractedSecond<'a, D: Scalar, const N: usize> {
    second: &'a AccelerationSecond<D, N>,
    /// `ℓ·w_j`.
    lw: [D; 3],
    /// `ℓ·w_ja` per direction.
    lwa: [[D; 3]; N],
    /// `v_a×h` and `N_a` per direction.
    vh: [Vector3<D>; N],
    n: [Vector3<D>; N],
}

impl<D: Scalar, const N: usize> AccelerationSecond<D, N> {
    /// The contraction of every pair with the weight `l` ([`ContractedSecond`]).
    #[inline(always)]
    pub fn contract(&self, l: &Vector3<D>) -> ContractedSecond<'_, D, N> {
        let q = self.r.cross(l);
        let z3 = Vector3::from_element(D::from(0.0));
        let z = D::from(0.0);
        let mut out = ContractedSecond {
            second: self,
            lw: [l.dot(&self.w[0]), l.dot(&self.w[1]), l.dot(&self.w[2])],
            lwa: [[z; 3]; N],
            vh: [z3; N],
            n: [z3; N],
        };
        for a in 0..N {
            let va = self.va[a];
            out.lwa[a] = [l.dot(&self.ra[a]), l.dot(&self.w2a[a]), l.dot(&self.ha[a])];
            out.vh[a] = va.cross(&self.h);
            out.n[a] = (va.cross(&q) + l.cross(&self.ha[a])) * self.p[1] + va.cross(l) * self.p[2];
        }
        out
    }
}

impl<D: Scalar, const N: usize> ContractedSecond<'_, D, N> {
    /// `ℓ·∂²v'/∂z_a∂z_b` (symmetric in `a`, `b`).
    #[inline]
    pub fn pair(&self, a: usize, b: usize) -> D {
        self.pair_with::<true>(a, b)
    }

    /// [`Self::pair`] for a direction `a` without a control part (`u_a = 0`), skipping the
    /// terms that vanish (as [`AccelerationSecond::pair_without_control`]).
    #[inline]
    pub fn pair_without_control(&self, a: usize, b: usize) -> D {
        debug_assert!(self.second.ua[a].iter().all(|c| c.re() == 0.0));
        self.pair_with::<false>(a, b)
    }

    #[inline(always)]
    fn pair_with<const CONTROL_A: bool>(&self, a: usize, b: usize) -> D {
        let s2 = self.second;
        let (ra, rb) = (&s2.ra[a], &s2.ra[b]);
        let (la, lb) = (s2.lam[a], s2.lam[b]);
        let (na, nb) = (s2.nu[a], s2.nu[b]);
        let lab = ra.dot(rb) * s2.inv_r2 - la * lb * 2.0;
        let h_hab = ra.dot(&self.vh[b]) + rb.dot(&self.vh[a]);
        let nab = (s2.ha[a].dot(&s2.ha[b]) + h_hab) * s2.inv_h2 - na * nb * 2.0;
        let pab = s2.p_ab::<CONTROL_A>(a, b, lab, nab);
        let mut acc = ra.dot(&self.n[b]) + rb.dot(&self.n[a]);
        for (j, &p) in pab.iter().enumerate() {
            acc += p * self.lw[j] + s2.pa[a][j] * self.lwa[b][j] + s2.pa[b][j] * self.lwa[a][j];
        }
        acc
    }
}

/// `∂²v'/∂z_p∂z_q` at `x`, `u` along the two directions `p`, `q` of `z = (r, v, cone, clock, β)`
/// (a convenience over [`AccelerationSecond`] for checks).
pub fn acceleration_second<D: Scalar>(
    x: &SVector<D, 6>,
    u: &SailControl<D>,
    p: &SVector<D, 9>,
    q: &SVector<D, 9>,
) -> Result<Vector3<D>> {
    let s = Steering::new(u);
    let dirs = SMatrix::<D, 9, 2>::from_columns(&[*p, *q]);
    Ok(AccelerationSecond::new(x, &s, &s.sail_rth_duu(), &dirs)?.pair(0, 1))
}
