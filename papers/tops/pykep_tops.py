"""pykep 3.0.1's own TOPS solar-sail problems solved with pygmo's IPOPT (defaults).

For each problem: N random starts (pygmo populations of one individual drawn uniformly
within the problem's bounds, seeds SEED+k), one `pygmo.ipopt()` evolve each, with
pygmo's defaults (the problem has no Hessians, so IPOPT runs its limited-memory
quasi-Newton method). A start succeeds when the final point's mismatch, evaluated by the
problem's own fitness (heyoka, tol 1e-16), is at most 1e-8 in every component.
Per problem: success rate, best and median objective over the successes, IPOPT
iterations (parsed from IPOPT's own summary line) and wall time per successful solve.

    benches/.venv/bin/python papers/tops/pykep_tops.py --trials 20 --seed 0 --out papers/tops/results/pykep.json
    ... --min-time 0.5     # the time of flight freed to [0.5 T, T] and minimised

Every start runs in a child process of this script (`--worker`), because pykep 3.0.1
crashes the process (segmentation fault) on some starts; such a start counts as a failure
with status "crashed (signal N)".

Only pykep's and pygmo's public API is used.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import pygmo as pg
import pykep as pk

FEASIBILITY_TOL = 1e-8


def solve_once(prob, seed, max_iter):
    """One random start and one IPOPT run; returns a dict of the outcome."""
    pop = pg.population(prob, size=1, seed=seed)
    ip = pg.ipopt()
    ip.set_integer_option("print_level", 5)
    ip.set_integer_option("max_iter", max_iter)
    algo = pg.algorithm(ip)
    # IPOPT prints to the C stdout: capture file descriptor 1 to read its iteration count
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+") as log:
        os.dup2(log.fileno(), 1)
        try:
            t0 = time.perf_counter()
            pop = algo.evolve(pop)
            wall = time.perf_counter() - t0
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
        log.seek(0)
        text = log.read()
    m = re.findall(r"Number of Iterations\.+:\s*(\d+)", text)
    iterations = int(m[-1]) if m else None
    status = re.findall(r"EXIT: (.*)", text)
    x = pop.champion_x
    f = prob.fitness(x)
    ceq = np.abs(np.asarray(f[1 : 1 + prob.get_nec()]))
    return {
        "seed": seed,
        "status": status[-1].strip() if status else "?",
        "iterations": iterations,
        "wall_s": wall,
        "objective": float(f[0]),
        "max_mismatch": float(ceq.max()),
        "feasible": bool(ceq.max() <= FEASIBILITY_TOL),
        "x": [float(v) for v in x],
    }


def make_problem(name, min_time):
    """pykep's TOPS solar-sail problem `name` (time of flight freed to [f T, T] with `min_time` = f)."""
    udp = pk.trajopt.gym.tops_ss(name)
    if min_time is not None:
        hi = udp.udp.tof_bounds[1]
        udp.udp.tof_bounds = [min_time * hi, hi]
    return pg.problem(udp)


def run_in_child(name, seed, args):
    """One start in a child process; a crash is a failed start."""
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", name, "--seed", str(seed),
           "--max-iter", str(args.max_iter), "--out", "-"]
    if args.min_time is not None:
        cmd += ["--min-time", str(args.min_time)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"seed": seed, "status": f"crashed (signal {-p.returncode})" if p.returncode < 0
                else f"failed (exit {p.returncode})", "iterations": None, "wall_s": None,
                "objective": None, "max_mismatch": None, "feasible": False, "x": None}
    return json.loads(p.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--problems", default="P0,P1,P2,P3,P4,P5")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-iter", type=int, default=500)
    ap.add_argument("--min-time", type=float, default=None)
    ap.add_argument("--out", required=True)
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker is not None:
        r = solve_once(make_problem(args.worker, args.min_time), args.seed, args.max_iter)
        print(json.dumps(r))
        return
    results = {"pykep": "3.0.1", "pygmo": pg.__version__, "trials": args.trials,
               "seed": args.seed, "max_iter": args.max_iter, "min_time": args.min_time,
               "problems": {}}
    print("| problem | feasible / trials | best T | median T | median iterations | median wall [s] |")
    print("|---|---|---|---|---|---|")
    for name in args.problems.split(","):
        runs = [run_in_child(name, args.seed + k, args) for k in range(args.trials)]
        ok = [r for r in runs if r["feasible"]]
        med = lambda v: statistics.median(v) if v else None
        row = {
            "feasible": len(ok),
            "best": min((r["objective"] for r in ok), default=None),
            "median": med([r["objective"] for r in ok]),
            "median_iterations": med([r["iterations"] for r in ok if r["iterations"] is not None]),
            "median_wall_s": med([r["wall_s"] for r in ok]),
            "runs": runs,
        }
        results["problems"][name] = row
        fmt = lambda v, p: "-" if v is None else f"{v:.{p}f}"
        print(f"| {name} | {len(ok)}/{args.trials} | {fmt(row['best'], 6)} | {fmt(row['median'], 6)} "
              f"| {fmt(row['median_iterations'], 0)} | {fmt(row['median_wall_s'], 3)} |", flush=True)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump(results, fh, indent=1)


if __name__ == "__main__":
    main()
