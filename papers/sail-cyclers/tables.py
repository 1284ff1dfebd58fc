#!/usr/bin/env python3
"""Markdown tables of a canonical results folder, as in README.md of this folder.

    python3 papers/sail-cyclers/tables.py RESULTS_DIR [EARLIER_DIR]

Prints the β grid (S1: Nℓ × v∞ lower bound; S3: v∞ cap at A × v∞ cap at B; S2: β per
n_pairs; t0 sweeps: β per slice), with `†` on cells whose reported point did not pass the
minimum-β stop test, and one summary line: cells, converged, the lowest β and its cell, the
audit (audit.json) and, with EARLIER_DIR (a results folder of the same cells, e.g. an input
folder), how many cells are lower or higher than there.
"""
import csv
import json
import pathlib
import sys


def rows(d):
    with open(d / "grid.csv") as f:
        return list(csv.DictReader(f))


def main(d, earlier=None):
    r = rows(d)
    cols = list(r[0].keys())
    x, y = cols[3], cols[4]
    beta = "beta" if "beta" in cols else "objective"
    cell = {(float(c[x]), float(c[y])): c for c in r}
    xs = sorted({k[0] for k in cell})
    ys = sorted({k[1] for k in cell})

    def fmt(c):
        if c is None or not c[beta]:
            return "—"
        return f"{float(c[beta]):.5f}" + ("" if c["converged"] == "yes" else "†")

    if len(ys) > 1 and len(xs) > 1:
        print(f"| {x} \\ {y} | " + " | ".join(f"{v:g}" for v in ys) + " |")
        print("|---|" + "---|" * len(ys))
        for a in xs:
            print(f"| {a:g} | " + " | ".join(fmt(cell.get((a, b))) for b in ys) + " |")
    else:
        axis = x if len(xs) > 1 else y
        print(f"| {axis} | β |")
        print("|---|---|")
        for c in r:
            print(f"| {c[axis] if axis != 'slice_from_days' else c['key']} | {fmt(c)} |")
    feasible = [c for c in r if c[beta]]
    best = min(feasible, key=lambda c: float(c[beta]))
    conv = sum(1 for c in r if c["converged"] == "yes")
    line = f"\n{len(r)} cells, {conv} converged, lowest β {float(best[beta]):.6f} ({best['key']})"
    a = d / "audit.json"
    if a.exists():
        au = json.loads(a.read_text())
        line += f"; audit: {au['passed']} pass, {au['fell']} fall, {au['infeasible']} infeasible, {au['updated']} updated"
    if earlier:
        old = {}
        for f in (earlier / "cells").glob("*.json"):
            c = json.loads(f.read_text())
            old[c["key"]] = c.get("beta")
        lower = higher = 0
        gains = []
        for c in feasible:
            o = old.get(c["key"])
            if o is None:
                continue
            b = float(c[beta])
            if b < o * (1 - 1e-9):
                lower += 1
                gains.append(b / o - 1)
            elif b > o * (1 + 1e-9):
                higher += 1
        line += f"; against {earlier.name}: {lower} lower (down to {min(gains, default=0):+.2%}), {higher} higher"
    print(line)


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    main(pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]) if len(sys.argv) == 3 else None)
