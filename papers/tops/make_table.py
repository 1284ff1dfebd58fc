"""The side-by-side table of papers/tops/run_side_by_side.sh from its results folder."""

import json
import os
import sys

out = sys.argv[1]
pk = json.load(open(os.path.join(out, "pykep.json")))
tools = []
for h in ("exact", "lbfgs"):
    rows = json.load(open(os.path.join(out, f"ours-{h}", "summary.json")))
    tools.append((f"sailcycler ({h} Hessian)", {r["problem"]: r for r in rows}))
tools.append(("pykep 3.0.1 + pygmo IPOPT", pk["problems"]))


def fmt(v, p):
    return "–" if v is None else f"{v:.{p}f}"


print(f"{pk['trials']} random starts per problem and tool, IPOPT max_iter {pk['max_iter']}, "
      f"success = validated mismatch ≤ 1e-8 in every component.\n")
print("| problem | tool | success | best T | median T | median iterations | median wall per success [s] |")
print("|---|---|---|---|---|---|---|")
for name in sorted(pk["problems"]):
    for label, rows in tools:
        r = rows[name]
        n = r.get("trials", pk["trials"])
        print(f"| {name} | {label} | {r['feasible']}/{n} | {fmt(r['best'], 6)} | {fmt(r['median'], 6)} "
              f"| {fmt(r['median_iterations'], 0)} | {fmt(r['median_wall_s'], 3)} |")
