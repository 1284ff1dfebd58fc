#!/usr/bin/env python3
"""Print the markdown tables of papers/sail-cyclers/README.md from the study results.

Usage: python3 papers/sail-cyclers/make_tables.py [results-dir]
Reads <results>/<study>/grid.csv and summary.json of every study found.
"""
import csv
import json
import sys
from pathlib import Path

root = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parent / "results")


def grid_table(rows, xkey, ykey, xlabel, ylabel):
    xs = sorted({float(r[xkey]) for r in rows})
    ys = sorted({float(r[ykey]) for r in rows})
    cell = {(float(r[xkey]), float(r[ykey])): r for r in rows}
    out = [f"| {ylabel} \\ {xlabel} | " + " | ".join(f"{x:g}" for x in xs) + " |",
           "|---|" + "---|" * len(xs)]
    for y in ys:
        vals = []
        for x in xs:
            r = cell.get((x, y))
            if r is None:
                vals.append("·")
            elif r["beta"]:
                mark = "*" if r["source"].startswith("neighbour") else ""
                vals.append(f"{float(r['beta']):.4f}{mark}")
            else:
                vals.append("✗")
        out.append(f"| {y:g} | " + " | ".join(vals) + " |")
    return "\n".join(out)


def second_session_first(path):
    """Default-grid runs of the second session first, then the reduced first-session runs."""
    return (not (path.name.endswith("-grid") or path.name.endswith("-32")), path.name)


for study in sorted((p for p in root.iterdir() if (p / "grid.csv").exists()), key=second_session_first):
    rows = list(csv.DictReader(open(study / "grid.csv")))
    summary = json.load(open(study / "summary.json"))
    print(f"### {summary['name']} (`{study.name}`)\n")
    print(f"{summary['finished']}/{summary['cells']} cells finished, {summary['feasible']} feasible, "
          f"cell time {summary['total_cell_time_s'] / 60:.1f} min on {summary['machine']}; "
          f"monotonicity violations: {summary['monotonicity_violations']}, "
          f"cells taken from a neighbour: {summary['solver_worse_than_neighbour']}.\n")
    kind = summary["kind"]
    if kind == "self_cycler":
        print(grid_table(rows, "vinf_lower_km_s", "n_legs", "v∞ lower [km/s]", "Nℓ"))
    elif kind == "continuation":
        print(grid_table(rows, "vinf_upper_a_km_s", "vinf_upper_b_km_s", "v∞ upper A [km/s]", "v∞ upper B [km/s]"))
    else:
        print("| n_pairs | β | status | feasible trials | time [s] |\n|---|---|---|---|---|")
        for r in rows:
            beta = f"{float(r['beta']):.5f}" if r["beta"] else "✗"
            print(f"| {r['n_pairs']} | {beta} | {r['status']} | {r['feasible_trials']}/{r['trials']} | {float(r['wall_time_s']):.0f} |")
    print()
