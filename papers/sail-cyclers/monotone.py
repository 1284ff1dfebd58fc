#!/usr/bin/env python3
"""Carry the solutions of a v∞-continuation grid forward after a backward sweep.

    python3 papers/sail-cyclers/monotone.py RESULTS_DIR

In a continuation study (`kind = "continuation"`) cell (i, j) has looser v∞ bounds than
(i − 1, j) and (i, j − 1), so their solutions are feasible in it (the forward pass keeps them
as candidates). A backward sweep can lower a cell below its looser neighbours; this pass
visits the cells in forward order and gives every cell whose β is above a tighter
neighbour's that neighbour's solution (`source = "neighbour <key>"`, `converged = false`),
so the grid is monotone again. `sailcycler audit --update` then re-solves those points
(they are not minima of the looser cell) — reproduce.sh runs both. Other study kinds are
left as they are. Prints the cells it changed.
"""
import json
import os
import pathlib
import sys
import tomllib


def main(results):
    results = pathlib.Path(results)
    study = tomllib.loads((results / "study.toml").read_text())["study"]
    if study.get("kind") != "continuation":
        print(f"{results}: 0 cells carried forward (kind {study.get('kind')}, not a continuation grid)")
        return
    cells = {}
    for f in (results / "cells").glob("*.json"):
        c = json.loads(f.read_text())
        cells[tuple(c["index"])] = (f, c)
    changed = []
    for i, j in sorted(cells, key=lambda t: (t[0] + t[1], t[0])):
        f, c = cells[(i, j)]
        if c.get("beta") is None:
            continue
        best = None
        for n in [(i - 1, j), (i, j - 1)]:
            nb = cells.get(n, (None, None))[1]
            if nb and nb.get("beta") is not None and nb["beta"] < c["beta"] * (1 - 1e-9) - 1e-12:
                if best is None or nb["beta"] < best["beta"]:
                    best = nb
        if best is None:
            continue
        c.update(beta=best["beta"], x=best["x"], source=f"neighbour {best['key']}",
                 status="neighbour solution", converged=False, max_violation=best["max_violation"])
        tmp = f.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(c, indent=2) + "\n")
        os.replace(tmp, f)
        changed.append(c["key"])
    print(f"{results}: {len(changed)} cells carried forward" + (f": {' '.join(changed)}" if changed else ""))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1])
