#!/usr/bin/env python3
"""Build an input folder holding, for every cell of a grid, the lowest-β validated solution
that any earlier run of the same chain found for it.

    python3 merge_best.py OUT GRID_DIR RUN_DIR...

GRID_DIR is a results folder of the full grid (its study.toml, keys and fingerprints are kept);
RUN_DIR are results folders of runs over the same chain and bounds (full grids, sub-grids,
corners), matched to the grid's cells by their axis values. A candidate counts when its run
validated it (max_violation ≤ 1e-8). The earlier runs are kept under the git tag
lab-notebook-2026-12 (`git archive lab-notebook-2026-12 papers/sail-cyclers/results | tar -x`).
Each cell's `source` names the run and cell it came from.
"""
import json
import pathlib
import shutil
import sys


def cells(d):
    for f in sorted((pathlib.Path(d) / "cells").glob("*.json")):
        yield json.loads(f.read_text())


def main(out, grid, runs):
    out, grid = pathlib.Path(out), pathlib.Path(grid)
    (out / "cells").mkdir(parents=True, exist_ok=True)
    shutil.copy(grid / "study.toml", out / "study.toml")
    best = {}
    for run in [grid, *runs]:
        name = pathlib.Path(run).name
        for c in cells(run):
            if c.get("beta") is None or c.get("x") is None:
                continue
            if (c.get("max_violation") or 1.0) > 1e-8:
                continue
            k = tuple(c["axes"])
            if k not in best or c["beta"] < best[k][0]["beta"]:
                best[k] = (c, name)
    taken = {}
    for g in cells(grid):
        c, name = best[tuple(g["axes"])]
        merged = dict(g)
        for field in ("beta", "solver_beta", "status", "max_violation", "converged", "x", "cross_model"):
            merged[field] = c.get(field)
        merged["source"] = f"{name} cell {c['key']} ({c['source']})"
        merged["trials"] = c.get("trials", [])
        (out / "cells" / f"{g['key']}.json").write_text(json.dumps(merged, indent=2) + "\n")
        taken[name] = taken.get(name, 0) + 1
    print(f"{out}: {sum(taken.values())} cells; from " + ", ".join(f"{n} {k}" for n, k in sorted(taken.items())))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
