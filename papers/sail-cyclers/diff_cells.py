#!/usr/bin/env python3
"""Compare a regenerated results folder with the committed one (used by reproduce.sh).

    diff_cells.py COMMITTED_DIR NEW_DIR       cells/<key>.json of two study folders
    diff_cells.py --json COMMITTED NEW        two JSON files (solution.json, ballistic.json)

Wall times (keys ending in `time_s`, `core_seconds`) are ignored; everything else — β, the
decision vector, every trial's status, β and iterations — must be equal to the bit. A
trial's `rounds` (recorded by newer builds only) are compared when both files have them. Prints
one line per differing cell with the committed and new objective and exits 1 when any
differ (2 when a folder is missing).
"""
import json
import pathlib
import sys

IGNORED_SUFFIXES = ("time_s", "core_seconds")
# fields older cell files lack: compared only when both sides carry them
RECORDED_LATER = {"rounds"}


def strip(v):
    """The JSON value `v` without its wall-time fields."""
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if not k.endswith(IGNORED_SUFFIXES)}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v


def first_difference(a, b, path="$"):
    """The JSON path of the first difference between `a` and `b` (None if equal)."""
    if type(a) is not type(b):
        return path
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if (k not in a or k not in b) and k in RECORDED_LATER:
                continue
            if k not in a or k not in b:
                return f"{path}.{k}"
            d = first_difference(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path} (length {len(a)} vs {len(b)})"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if a == b else path


def compare_json(committed, new):
    a, b = (strip(json.loads(pathlib.Path(p).read_text())) for p in (committed, new))
    d = first_difference(a, b)
    if d is None:
        print(f"{new}: identical to {committed} (wall times ignored)")
        return 0
    print(f"{new}: differs from {committed} first at {d}")
    return 1


def compare_dirs(committed, new):
    c_dir, n_dir = pathlib.Path(committed) / "cells", pathlib.Path(new) / "cells"
    for d in (c_dir, n_dir):
        if not d.is_dir():
            print(f"error: {d} is not a folder", file=sys.stderr)
            return 2
    keys = sorted({p.stem for p in c_dir.glob("*.json")} | {p.stem for p in n_dir.glob("*.json")})
    same, differ = 0, []
    for k in keys:
        cp, np_ = c_dir / f"{k}.json", n_dir / f"{k}.json"
        if not cp.exists() or not np_.exists():
            differ.append(f"  {k}: only in {'the new run' if np_.exists() else 'the committed folder'}")
            continue
        a, b = (strip(json.loads(p.read_text())) for p in (cp, np_))
        d = first_difference(a, b)
        if d is None:
            same += 1
            continue
        ba, bb = a.get("beta"), b.get("beta")
        change = f"{bb / ba - 1:+.2e}" if ba and bb else "n/a"
        differ.append(f"  {k}: committed β {ba}, new β {bb} (relative {change}); first difference at {d}")
    print(f"{new}: {same} of {len(keys)} cells identical to {committed} (wall times ignored)")
    for line in differ:
        print(line)
    return 1 if differ else 0


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) == 3 and args[0] == "--json":
        sys.exit(compare_json(args[1], args[2]))
    if len(args) == 2:
        sys.exit(compare_dirs(*args))
    print(__doc__, file=sys.stderr)
    sys.exit(2)
