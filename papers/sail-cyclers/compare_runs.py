#!/usr/bin/env python3
"""Markdown table of one study run against earlier runs of the same chains, cell by cell
(cells matched by their v∞ bounds): β, whether the minimum-β stop test held, where the
reported solution comes from, the sail-vs-MIT Δv check, and the earlier runs' β.

    python3 papers/sail-cyclers/compare_runs.py NEW_DIR OLD_DIR [OLD_DIR …]
"""
import glob
import json
import os
import sys


def cells(d):
    out = {}
    for f in glob.glob(os.path.join(d, "cells", "*.json")):
        with open(f) as fh:
            r = json.load(fh)
        out[tuple(r["axes"])] = r
    return out


def fmt(b):
    return "✗" if b is None else f"{b:.5f}"


def main(new, olds):
    n = cells(new)
    o = [cells(d) for d in olds]
    head = ["v∞ bounds A / B [km/s]", "β (this run)", "converged", "source", "MIT Δv [m/s]",
            "sail Δv [m/s]"] + [f"β `{os.path.basename(d.rstrip('/'))}`" for d in olds] + ["gain vs best earlier"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for axes in sorted(n):
        r = n[axes]
        earlier = [c.get(axes, {}).get("beta") for c in o]
        known = [b for b in earlier if b is not None]
        gain = "" if not known or r["beta"] is None else f"{min(known) / r['beta']:.3f}×"
        cm = r.get("cross_model") or {}
        conv = {True: "yes", False: "no", None: "–"}[r.get("converged")]
        row = [f"{axes[0]:g} / {axes[1]:g}", fmt(r["beta"]), conv, r["source"],
               f"{cm['mit_dv_m_s']:.0f}" if cm else "", f"{cm['sail_dv_m_s']:.0f}" if cm else ""]
        row += [fmt(b) for b in earlier] + [gain]
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
