#!/usr/bin/env python3
"""Copy the deterministic part of a study's results folder for a byte-for-byte comparison.

    normalise.py SRC DST

Writes DST/cells/*.json, DST/solutions/*.json, DST/grid.csv, DST/summary.json and
DST/study.toml from SRC. Every file is copied unchanged except for the fields that carry
wall times, which differ between any two runs of the same study: `wall_time_s` (of a cell
and of each of its trials) and `core_seconds` in cells/*.json, the `wall_time_s` and
`core_seconds` columns of grid.csv and `total_cell_time_s` and `total_core_seconds` in
summary.json are removed. JSON is re-serialised with its key order
kept, so the rest of each file compares exactly.
"""
import csv
import io
import json
import pathlib
import shutil
import sys


def strip(value, keys):
    if isinstance(value, dict):
        return {k: strip(v, keys) for k, v in value.items() if k not in keys}
    if isinstance(value, list):
        return [strip(v, keys) for v in value]
    return value


def write_json(src, dst, keys):
    data = json.loads(src.read_text())
    dst.write_text(json.dumps(strip(data, keys), indent=2, ensure_ascii=False) + "\n")


def main(src, dst):
    src, dst = pathlib.Path(src), pathlib.Path(dst)
    for sub in ("cells", "solutions"):
        (dst / sub).mkdir(parents=True, exist_ok=True)
        for f in sorted((src / sub).glob("*.json")):
            timed = {"wall_time_s", "core_seconds"}
            write_json(f, dst / sub / f.name, timed if sub == "cells" else set())
    write_json(src / "summary.json", dst / "summary.json",
               {"total_cell_time_s", "total_core_seconds"})
    rows = list(csv.reader(io.StringIO((src / "grid.csv").read_text())))
    drop = {i for i, name in enumerate(rows[0]) if name in ("wall_time_s", "core_seconds")}
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    for r in rows:
        w.writerow([v for i, v in enumerate(r) if i not in drop])
    (dst / "grid.csv").write_text(out.getvalue())
    shutil.copyfile(src / "study.toml", dst / "study.toml")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
