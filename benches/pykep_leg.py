#!/usr/bin/env python3
"""Side-by-side benchmark: one ZOH solar-sail leg evaluated with ESA's pykep 3.

Setup (once, idempotent):

    bash benches/setup_pykep.sh

That script creates the git-ignored virtualenv ``benches/.venv`` (python3.11 -m venv),
``pip install pykep==3.0.1 numpy`` and patches the 3.0.1 wheel: the wheel ships without
four JSON data files that ``pykep/trajopt/gym/__init__.py`` reads at import time, so
``import pykep`` raises FileNotFoundError until they exist. The setup script creates them
as empty ``{}`` objects (taking the names from the FileNotFoundError, which are
``_tops_cr3bp.json``, ``_tops_twobody.json``, ``_tops_ss.json``, ``_tops_mee.json`` under
``site-packages/pykep/trajopt/gym/tops/``). Only pykep's TOPS benchmark gym uses them;
nothing used here does.

Run (from the repository root, < ~1 minute):

    benches/.venv/bin/python benches/pykep_leg.py [--quick] [--out PATH]

What it does (pykep is only *called* here; none of its code is copied):

* Benchmark leg (docs/dynamics.md, docs/leg.md): mu = 1, beta = 0.05 (pykep's sail parameter ``c``, i.e.
  heyoka parameter p2), x0 = [1,0,0,0,1,0], x1 = [-1.3,0.6,0.02,-0.3,-0.75,0.01],
  10 segments, cone a = 0.6 rad and clock c = 1.2 rad on every segment, uniform
  grid over [0, 5] TU, cut 0.5 (5 forward, 5 backward segments).
* pykep API: ``pk.ta.get_zoh_ss(tol)`` / ``pk.ta.get_zoh_ss_var(tol)`` (heyoka Taylor
  integrators, parameters ``[alpha(cone), beta(clock), c(lightness)]``; the variational
  one carries variations w.r.t. the 6 initial conditions and p0, p1 only);
  ``pk.leg.zoh(state0, controls, state1, tgrid, cut, tas=(ta, ta_var),
  dim_dynamics=6, dim_controls=2)`` with controls laid out ``[cone_0, clock_0, cone_1,
  clock_1, ...]`` and the global c set beforehand in ``ta.pars[2]`` and
  ``ta_var.pars[2]``; ``leg.compute_mismatch_constraints()`` and
  ``leg.compute_mc_grad()`` -> (dmc/dx0 6x6, dmc/dx1 6x6, dmc/dcontrols 6x20,
  dmc/dtgrid 6x11).
* Checks pykep's sail RHS against our own numpy transcription of docs/dynamics.md (frame and
  angle convention), and the whole leg against an independent scipy DOP853
  integration of our RHS (which also fixes the mismatch sign: pykep returns
  mc = x_fwd - x_bck, sailcycler uses mc = x_bck - x_fwd).
* Times (a) mismatch only, (b) mismatch + all gradients (and gradients alone) at
  heyoka tolerances 1e-6, 1e-10 and 1e-16 (reference), and the accuracy of the
  tol 1e-6 / 1e-10 gradients against the tol 1e-16 ones.
* Writes ``benches/pykep_leg_results.json`` with everything, gradient blocks given in
  both pykep's sign and sailcycler's sign, with row/column meaning named.

Crash workaround. The pykep 3.0.1 wheel bundles its own copy of libheyoka (in
``pykep.libs``, built against boost 1.91) next to the one of heyoka 7.10.1 (in
``heyoka.libs``, boost 1.88). ``pk.ta.get_zoh_ss`` returns an integrator built by
pykep's copy but wrapped by heyoka's Python type. Destroying such an object (when
it goes out of scope, or at interpreter shutdown) segfaults/aborts, often but not
always. That is what we see; the two-library mismatch is our best guess at the
cause, not a proven one. Compiling pykep's expressions with ``heyoka.cfunc`` segfaults too. So this
script never lets an integrator be destroyed (module-level cache) and leaves through
``os._exit(0)`` after flushing its output. The legs' own computations run entirely
inside pykep's C++ and were checked against an independent integration (see below).
"""

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import timeit

import numpy as np

try:
    import heyoka as hy
    import pykep as pk
except FileNotFoundError as exc:  # the missing tops/*.json of the 3.0.1 wheel
    sys.exit(f"import pykep failed ({exc}); run `bash benches/setup_pykep.sh` first")
except ImportError as exc:
    sys.exit(f"import pykep failed ({exc}); run `bash benches/setup_pykep.sh` and use "
             "benches/.venv/bin/python")

# --------------------------------------------------------------------------------------
# Benchmark definition (sailcycler convention: cone a, clock c, lightness beta)
# --------------------------------------------------------------------------------------
MU = 1.0
BETA = 0.05
X0 = np.array([1.0, 0.0, 0.0, 0.0, 1.0, 0.0])
X1 = np.array([-1.3, 0.6, 0.02, -0.3, -0.75, 0.01])
NSEG = 10
CONE = 0.6
CLOCK = 1.2
T0, TF = 0.0, 5.0
CUT = 0.5
TGRID = np.linspace(T0, TF, NSEG + 1)

TOLS = [1e-6, 1e-10, 1e-16]
TIGHT = 1e-16

STATE_NAMES = ["x", "y", "z", "vx", "vy", "vz"]
MC_ROWS = "mismatch component i in [x, y, z, vx, vy, vz] (row index i)"


# --------------------------------------------------------------------------------------
# Our dynamics (docs/dynamics.md), written independently in numpy
# --------------------------------------------------------------------------------------
def rhs_ours(x, cone, clock, beta, mu=MU):
    r = np.asarray(x[:3], float)
    v = np.asarray(x[3:6], float)
    rn = np.linalg.norm(r)
    h = np.cross(r, v)
    u_r = r / rn
    u_h = h / np.linalg.norm(h)
    u_t = np.cross(u_h, u_r)
    n = (np.cos(cone) * u_r + np.sin(cone) * np.sin(clock) * u_t
         + np.sin(cone) * np.cos(clock) * u_h)
    acc = -mu * r / rn**3 + beta * np.cos(cone) ** 2 / rn**2 * n
    return np.concatenate([v, acc])


def map_angles_to_pykep(cone, clock):
    """sailcycler (cone, clock) -> pykep zoh_ss parameters (p0, p1).

    Verified by check_dynamics(): pykep's zoh_ss uses the same RTN frame
    (R = r/|r|, N = h/|h|, T = N x R) and n = cos(p0) R + sin(p0) sin(p1) T +
    sin(p0) cos(p1) N, i.e. identical to docs/dynamics.md, so the map is the identity."""
    return cone, clock


# --------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------
# Integrator objects returned by pk.ta.get_* are never allowed to be destroyed: see the
# "crash workaround" note in the module docstring. They are cached here (a leg copies
# the integrators it is given, so one pair per (tol, beta) suffices) and the script
# leaves through os._exit().
_KEEPALIVE = {}


def make_tas(tol, beta=BETA):
    key = (tol, beta)
    if key not in _KEEPALIVE:
        ta = pk.ta.get_zoh_ss(tol)
        ta_var = pk.ta.get_zoh_ss_var(tol)
        ta.pars[2] = beta
        ta_var.pars[2] = beta
        _KEEPALIVE[key] = (ta, ta_var)
    return _KEEPALIVE[key]


def pk_controls(cone=CONE, clock=CLOCK, nseg=NSEG):
    p0, p1 = map_angles_to_pykep(cone, clock)
    return [p0, p1] * nseg


def make_leg(tol, beta=BETA, x0=X0, x1=X1, controls=None, tgrid=TGRID):
    ta, ta_var = make_tas(tol, beta)
    if controls is None:
        controls = pk_controls()
    return pk.leg.zoh(list(x0), list(controls), list(x1), list(tgrid), CUT, (ta, ta_var),
                      dim_dynamics=6, dim_controls=2)


def time_call(fn, target_s=0.05, repeat=31):
    """Median / min per-call time in microseconds over `repeat` timeit runs."""
    fn()  # warm-up
    t = timeit.Timer(fn)
    number = 1
    while True:
        dt = t.timeit(number)
        if dt >= target_s / 4 or number >= 1 << 20:
            break
        number *= 2
    number = max(1, int(number * target_s / max(dt, 1e-9)))
    runs = np.array(t.repeat(repeat=repeat, number=number)) / number * 1e6
    return {"median_us": float(np.median(runs)), "min_us": float(np.min(runs)),
            "number": number, "repeat": repeat}


def block_error(approx, ref):
    approx = np.asarray(approx, float)
    ref = np.asarray(ref, float)
    d = np.abs(approx - ref)
    scale = np.max(np.abs(ref))
    if scale < 1e-12:  # reference is zero to rounding (e.g. dmc_dt0: autonomous dynamics)
        return {"max_abs": float(np.max(d)), "max_rel_normwise": None,
                "max_rel_elementwise": None, "note": "reference block is ~0 (max|ref| = "
                f"{scale:.1e}); relative errors undefined"}
    mask = np.abs(ref) >= 1e-6 * scale
    rel_elem = float(np.max(d[mask] / np.abs(ref[mask]))) if mask.any() else 0.0
    return {"max_abs": float(np.max(d)),
            "max_rel_normwise": float(np.max(d) / scale) if scale > 0 else float(np.max(d)),
            "max_rel_elementwise": rel_elem}


def nested(a):
    return np.asarray(a, float).tolist()


# --------------------------------------------------------------------------------------
# 1. Dynamics / convention check
# --------------------------------------------------------------------------------------
def check_dynamics():
    # NB: compiling pykep's expressions with heyoka.cfunc segfaults in this install
    # (pykep.libs and heyoka.libs each bundle their own libheyoka), so the RHS is read
    # off the integrator itself: after one step with write_tc=True, tc[:, 1] = f(x(t0)).
    ta = pk.ta.get_zoh_ss(TIGHT)
    _KEEPALIVE["dynamics_check"] = ta
    sys_ = pk.ta.zoh_ss_dyn()
    _KEEPALIVE["dynamics_check_sys"] = sys_
    rng = np.random.default_rng(12345)
    cases = [(X0, CONE, CLOCK), (X1, CONE, CLOCK),
             (np.array([1.0, 0.0, 0.0, 0.0, 1.0, 0.0]), 0.6, 1.2)]
    for _ in range(5):
        r = rng.normal(size=3)
        v = rng.normal(size=3)
        cases.append((np.concatenate([r, v]), rng.uniform(0, np.pi / 2),
                      rng.uniform(-np.pi, np.pi)))
    out = []
    max_tc = 0.0
    for x, a, c in cases:
        ours = rhs_ours(x, a, c, BETA)
        p0, p1 = map_angles_to_pykep(a, c)
        # (i) first Taylor coefficient of one integrator step == f(x0)
        ta.time = 0.0
        ta.state[:] = x
        ta.pars[:] = [p0, p1, BETA]
        ta.step(write_tc=True)
        f_tc = np.array(ta.tc[:, 1])
        e_tc = float(np.max(np.abs(f_tc - ours)))
        max_tc = max(max_tc, e_tc)
        out.append({"state": nested(x), "cone": a, "clock": c, "f_ours": nested(ours),
                    "f_pykep_taylor_tc1": nested(f_tc), "max_abs_diff": e_tc})
    # what the alternative convention (clock measured from u_t) would give at x0,
    # to show the check is discriminating
    alt = rhs_ours(X1, CONE, np.pi / 2 - CLOCK, BETA)
    ta.time = 0.0
    ta.state[:] = X1
    ta.pars[:] = [CONE, CLOCK, BETA]
    ta.step(write_tc=True)
    alt_diff = float(np.max(np.abs(np.array(ta.tc[:, 1]) - alt)))
    # sign: radial component of pykep's sail acceleration at X1
    sail_pk = np.array(ta.tc[3:6, 1]) + X1[:3] / np.linalg.norm(X1[:3]) ** 3
    radial = float(sail_pk @ (X1[:3] / np.linalg.norm(X1[:3])))
    return {"method": "first Taylor coefficient tc[:,1] of one pk.ta.get_zoh_ss(1e-16) "
                      "step (= f at the step's initial state) vs our numpy RHS",
            "cases": out, "max_abs_diff_taylor_tc": max_tc,
            "diff_if_clock_were_measured_from_u_t": alt_diff,
            "pykep_sail_acc_radial_component_at_x1": radial,
            "pykep_expression_vx": str(sys_[3][1])}


# --------------------------------------------------------------------------------------
# 2. Independent leg check (scipy DOP853 on our RHS) + sign of the mismatch
# --------------------------------------------------------------------------------------
def independent_leg():
    from scipy.integrate import solve_ivp
    nf = int(np.floor(CUT * NSEG))

    def prop(x, ta_, tb_):
        s = solve_ivp(lambda t, y: rhs_ours(y, CONE, CLOCK, BETA), (ta_, tb_), x,
                      method="DOP853", rtol=1e-13, atol=1e-15)
        return s.y[:, -1]

    xf = X0.copy()
    for i in range(nf):
        xf = prop(xf, TGRID[i], TGRID[i + 1])
    xb = X1.copy()
    for i in range(NSEG - 1, nf - 1, -1):
        xb = prop(xb, TGRID[i + 1], TGRID[i])
    return xf, xb


# --------------------------------------------------------------------------------------
# 3. Finite-difference helpers at tight tolerance
# --------------------------------------------------------------------------------------
def mc_of(leg):
    return np.array(leg.compute_mismatch_constraints())


def fd_dbeta(h=1e-4):
    """d mc / d beta (pykep does not provide it): Richardson-extrapolated central FD."""
    def d(hh):
        mp = mc_of(make_leg(TIGHT, beta=BETA + hh))
        mm = mc_of(make_leg(TIGHT, beta=BETA - hh))
        return (mp - mm) / (2 * hh)
    d1, d2 = d(h), d(h / 2)
    return (4 * d2 - d1) / 3, float(np.max(np.abs(d2 - d1)))


def fd_check_blocks(grads, h=1e-6):
    """Central FD of pykep's own tight mismatch vs its analytic/variational blocks."""
    leg = make_leg(TIGHT)
    base = dict(x0=np.array(X0), x1=np.array(X1), u=np.array(pk_controls()),
                t=np.array(TGRID))
    out = {}
    for name, key, setter in (("dmc_dx0", "x0", "state0"), ("dmc_dx1", "x1", "state1"),
                              ("dmc_dcontrols", "u", "controls"),
                              ("dmc_dtgrid", "t", "tgrid")):
        v = base[key]
        J = np.zeros((6, len(v)))
        for j in range(len(v)):
            vp, vm = v.copy(), v.copy()
            vp[j] += h
            vm[j] -= h
            setattr(leg, setter, list(vp))
            mp = mc_of(leg)
            setattr(leg, setter, list(vm))
            mm = mc_of(leg)
            J[:, j] = (mp - mm) / (2 * h)
        setattr(leg, setter, list(v))
        out[name] = float(np.max(np.abs(J - grads[name])))
    return out


# --------------------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------------------
def machine_info():
    cpu = platform.processor()
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name"):
                cpu = line.split(":", 1)[1].strip()
    except OSError:
        pass
    return {"cpu": cpu, "nproc": os.cpu_count(), "platform": platform.platform(),
            "python": sys.version.split()[0], "numpy": np.__version__,
            "pykep": getattr(pk, "__version__", "3.0.1"), "heyoka": hy.__version__,
            "loadavg_1_5_15_at_start": list(os.getloadavg())}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="short timing runs")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "pykep_leg_results.json"))
    args = ap.parse_args()
    target_s, repeat = (0.01, 7) if args.quick else (0.02, 61)
    np.set_printoptions(precision=17, linewidth=140)

    info = machine_info()
    print(f"pykep {info['pykep']}  heyoka {info['heyoka']}  python {info['python']}  "
          f"cpu: {info['cpu']} ({info['nproc']} cpus)")

    # ---- dynamics convention ----
    dyn = check_dynamics()
    print("\n[1] Sail dynamics: pykep zoh_ss vs our docs/dynamics.md RHS "
          f"({len(dyn['cases'])} states incl. random ones)")
    print(f"    max |f_pykep - f_ours| (Taylor coeff. tc[:,1]) = {dyn['max_abs_diff_taylor_tc']:.3e}")
    print(f"    (for contrast, clock measured from u_t instead of u_h would differ by "
          f"{dyn['diff_if_clock_were_measured_from_u_t']:.3e})")
    print(f"    sail acceleration radial component at x1 = "
          f"{dyn['pykep_sail_acc_radial_component_at_x1']:+.6e} (>= 0: pushes outward)")
    print("    => same frame and angles: pykep (p0, p1) = (cone, clock), p2 = c = beta")

    # ---- per-tolerance evaluation ----
    res = {}
    for tol in TOLS:
        leg = make_leg(tol)
        mc = mc_of(leg)
        g = leg.compute_mc_grad()
        grads = {"dmc_dx0": np.array(g[0]), "dmc_dx1": np.array(g[1]),
                 "dmc_dcontrols": np.array(g[2]), "dmc_dtgrid": np.array(g[3])}
        # chain rule for the uniform grid t_i = t0 + (i/n) T
        w = np.arange(NSEG + 1) / NSEG
        grads["dmc_dT"] = grads["dmc_dtgrid"] @ w
        grads["dmc_dt0"] = grads["dmc_dtgrid"].sum(axis=1)

        def f_mc(leg=leg):
            leg.compute_mismatch_constraints()

        def f_both(leg=leg):
            leg.compute_mismatch_constraints()
            leg.compute_mc_grad()

        def f_grad(leg=leg):
            leg.compute_mc_grad()

        timing = {"mc_only": time_call(f_mc, target_s, repeat),
                  "mc_plus_grad": time_call(f_both, target_s, repeat),
                  "grad_only": time_call(f_grad, target_s, repeat)}
        res[tol] = {"mc": mc, "grads": grads, "timing": timing}

    ref = res[TIGHT]
    for tol in TOLS:
        r = res[tol]
        r["acc"] = {"mc": block_error(r["mc"], ref["mc"])}
        for k in ref["grads"]:
            r["acc"][k] = block_error(r["grads"][k], ref["grads"][k])

    # ---- independent checks at tight tolerance ----
    xf, xb = independent_leg()
    mc_pk = ref["mc"]
    d_fwd_minus_bck = float(np.max(np.abs(mc_pk - (xf - xb))))
    d_bck_minus_fwd = float(np.max(np.abs(mc_pk - (xb - xf))))
    dbeta, dbeta_rich = fd_dbeta()
    fdchk = fd_check_blocks(ref["grads"])

    print("\n[2] Leg check: scipy DOP853 (rtol 1e-13) on our RHS, 5 fwd + 5 bck segments")
    print(f"    max |mc_pykep - (x_fwd - x_bck)| = {d_fwd_minus_bck:.3e}")
    print(f"    max |mc_pykep - (x_bck - x_fwd)| = {d_bck_minus_fwd:.3e}")
    print("    => pykep mc = x_fwd - x_bck = -(sailcycler mc); every block below flips sign")
    print("    pykep tight gradients vs central FD of pykep's tight mismatch (h=1e-6): "
          + ", ".join(f"{k} {v:.1e}" for k, v in fdchk.items()))

    # ---- tables ----
    print("\n[3] Timings per call (µs), pykep.leg.zoh, 10 segments, "
          f"timeit repeat={repeat}")
    print(f"    {'tol':>7} | {'mc only':>19} | {'mc + all grads':>19} | {'grads only':>19}")
    print(f"    {'':>7} | {'median':>9} {'min':>9} | {'median':>9} {'min':>9} | "
          f"{'median':>9} {'min':>9}")
    for tol in TOLS:
        t = res[tol]["timing"]
        print(f"    {tol:7.0e} | " + " | ".join(
            f"{t[k]['median_us']:9.1f} {t[k]['min_us']:9.1f}"
            for k in ("mc_only", "mc_plus_grad", "grad_only")))

    print(f"\n[4] Accuracy vs tol {TIGHT:.0e} (max abs / max rel. elementwise / "
          "max abs ÷ max|ref|)")
    blocks = ["mc", "dmc_dx0", "dmc_dx1", "dmc_dcontrols", "dmc_dtgrid", "dmc_dT"]
    print(f"    {'block':>14} | " + " | ".join(f"{'tol ' + format(t, '.0e'):^29}"
                                              for t in TOLS if t != TIGHT))
    for b in blocks:
        row = []
        for tol in TOLS:
            if tol == TIGHT:
                continue
            a = res[tol]["acc"][b]
            row.append(f"{a['max_abs']:9.2e} {a['max_rel_elementwise']:9.2e} "
                       f"{a['max_rel_normwise']:9.2e}")
        print(f"    {b:>14} | " + " | ".join(row))

    print(f"\n[5] Mismatch at tol {TIGHT:.0e}")
    print("    pykep      (x_fwd - x_bck):", " ".join(repr(float(v)) for v in mc_pk))
    print("    sailcycler (x_bck - x_fwd):", " ".join(repr(float(-v)) for v in mc_pk))
    print("    scipy DOP853 our RHS (x_bck - x_fwd):", " ".join(f"{v:.15e}" for v in xb - xf))
    print("    dmc/dbeta (sailcycler sign; central FD + Richardson at tol 1e-16, "
          "pykep has no beta variations):",
          " ".join(f"{v:.12e}" for v in -dbeta))

    # ---- JSON ----
    cols = {
        "dmc_dx0": "x0 component j in [x, y, z, vx, vy, vz]",
        "dmc_dx1": "x1 component j in [x, y, z, vx, vy, vz]",
        "dmc_dcontrols": "column 2*s = cone of segment s, column 2*s+1 = clock of segment s "
                         "(s = 0..9, segment s spans [tgrid[s], tgrid[s+1]])",
        "dmc_dtgrid": "grid node t_i, i = 0..10 (t_0 = leg start, t_10 = leg end)",
        "dmc_dT": "vector (6): d mc / d T for the uniform grid t_i = t0 + (i/10) T, derived "
                  "by us from dmc_dtgrid by the chain rule (not a pykep output)",
        "dmc_dt0": "vector (6): d mc / d t0 with T fixed (whole grid shifted) = sum over "
                   "dmc_dtgrid columns, derived by us (not a pykep output)",
    }

    def blocks_json(grads, sign):
        return {k: {"rows": MC_ROWS if grads[k].ndim == 2 else MC_ROWS.replace(
                    " (row index i)", " (vector index i)"),
                    "cols": cols[k], "shape": list(grads[k].shape),
                    "data": nested(sign * grads[k])} for k in grads}

    out = {
        "description": "pykep 3.0.1 evaluation of one ZOH solar-sail leg (docs/leg.md)",
        "generated_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(),
        "machine": info,
        "problem": {"mu": MU, "beta": BETA, "x0": nested(X0), "x1": nested(X1),
                    "nseg": NSEG, "cone_rad": CONE, "clock_rad": CLOCK,
                    "tgrid": nested(TGRID), "cut": CUT,
                    "nseg_fwd": int(np.floor(CUT * NSEG)),
                    "nseg_bck": NSEG - int(np.floor(CUT * NSEG))},
        "pykep_api": {
            "integrators": "pk.ta.get_zoh_ss(tol), pk.ta.get_zoh_ss_var(tol); "
                           "heyoka pars = [p0 cone, p1 clock, p2 c]; set ta.pars[2] = "
                           "ta_var.pars[2] = beta before building the leg; the variational "
                           "integrator has variations w.r.t. x (6) and p0, p1 only",
            "leg": "pk.leg.zoh(state0, controls, state1, tgrid, cut, tas=(ta, ta_var), "
                   "dim_dynamics=6, dim_controls=2); controls = [cone_0, clock_0, ..., "
                   "cone_9, clock_9]",
            "mismatch": "leg.compute_mismatch_constraints() -> 6 (x_fwd - x_bck)",
            "gradients": "leg.compute_mc_grad() -> (dmc/dx0 6x6, dmc/dx1 6x6, "
                         "dmc/dcontrols 6x20, dmc/dtgrid 6x11)",
            "tolerance": "heyoka tol (used as both abs. and rel. tolerance), same for ta "
                         "and ta_var",
        },
        "convention": {
            "frame": "identical: u_r = r/|r|, u_h = (r x v)/|r x v|, u_t = u_h x u_r; "
                     "n = cos p0 u_r + sin p0 sin p1 u_t + sin p0 cos p1 u_h; "
                     "a = p2 cos^2(p0)/|r|^2 n",
            "angle_map": "pykep p0 = cone, p1 = clock, p2 = c = beta (identity)",
            "mismatch_sign": "pykep mc = x_fwd - x_bck; sailcycler mc = x_bck - x_fwd; "
                             "sailcycler = -1 * pykep for mc and every gradient block",
        },
        "dynamics_check": dyn,
        "independent_leg_check": {
            "method": "scipy DOP853 rtol 1e-13 atol 1e-15 on our numpy RHS",
            "x_fwd_at_match": nested(xf), "x_bck_at_match": nested(xb),
            "max_abs_diff_pykep_mc_vs_xfwd_minus_xbck": d_fwd_minus_bck,
            "max_abs_diff_pykep_mc_vs_xbck_minus_xfwd": d_bck_minus_fwd,
        },
        "fd_check_of_tight_gradients": {
            "method": "central FD (h=1e-6) of pykep's tol-1e-16 mismatch, max abs diff "
                      "vs compute_mc_grad blocks", "max_abs_diff": fdchk},
        "dmc_dbeta_fd_tight": {
            "note": "not provided by pykep (no variations w.r.t. c); central FD "
                    "h=1e-4 and 5e-5 with Richardson extrapolation at tol 1e-16",
            "rows": MC_ROWS.replace(" (row index i)", " (vector index i)"),
            "sailcycler_sign": nested(-dbeta), "pykep_sign": nested(dbeta),
            "richardson_step_diff": dbeta_rich},
        "accuracy_definition": {
            "reference": f"tol {TIGHT:g}",
            "max_abs": "max_ij |A_ij - R_ij|",
            "max_rel_elementwise": "max over |R_ij| >= 1e-6 max|R| of |A_ij - R_ij|/|R_ij|",
            "max_rel_normwise": "max_ij |A_ij - R_ij| / max_ij |R_ij|",
        },
        "results": {},
    }
    for tol in TOLS:
        r = res[tol]
        out["results"][f"{tol:.0e}"] = {
            "tol": tol,
            "timing_us_per_call": r["timing"],
            "mismatch_pykep_sign": nested(r["mc"]),
            "mismatch_sailcycler_sign": nested(-r["mc"]),
            "gradients_sailcycler_sign": blocks_json(r["grads"], -1.0),
            "gradients_pykep_sign": blocks_json(r["grads"], 1.0),
            "accuracy_vs_tight": r["acc"],
        }
    out["machine"]["loadavg_1_5_15_at_end"] = list(os.getloadavg())
    with open(args.out, "w") as fh:
        json.dump(out, fh, indent=1)
    print(f"\nwrote {os.path.relpath(args.out)}")


if __name__ == "__main__":
    main()
    # Skip interpreter teardown: destroying pykep-created heyoka integrators crashes
    # with this wheel combination (see module docstring).
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)
