#!/usr/bin/env python3
"""Write manifest.json of a results folder: how it was made.

    manifest.py DIR --config CONFIG --commit COMMIT --cores N [--step "COMMAND=WALL_S"]...
                [--note TEXT]

Records the study, its config, the build (commit, profile, CPU target, Ipopt/BLAS), the
defaults the cells were solved with (from DIR/study.toml), every step with its wall time,
the cores used and the machine, and the trial core-seconds summed over the cell files (each
trial's wall time: one core a trial). reproduce.sh writes one for every folder it makes.
"""
import argparse
import json
import os
import pathlib
import platform
import tomllib


def trial_core_seconds(cells):
    total = 0.0
    for f in sorted(cells.glob("*.json")):
        c = json.loads(f.read_text())
        total += sum(t.get("wall_time_s", 0.0) for t in c.get("trials", []))
    return total


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", type=pathlib.Path)
    ap.add_argument("--config", required=True)
    ap.add_argument("--commit", required=True)
    ap.add_argument("--cores", type=int, required=True)
    ap.add_argument("--step", action="append", default=[], help="COMMAND=WALL_SECONDS")
    ap.add_argument("--note", default=None)
    a = ap.parse_args()
    study = tomllib.loads((a.dir / "study.toml").read_text()) if (a.dir / "study.toml").exists() else {}
    solver = study.get("problem", {}).get("solver", {})
    steps = []
    for s in a.step:
        cmd, _, wall = s.rpartition("=")
        if not cmd or not wall:
            raise SystemExit(f"error: --step '{s}': allowed COMMAND=WALL_SECONDS")
        steps.append({"command": cmd, "wall_time_s": float(wall)})
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    manifest = {
        "study": study.get("study", {}).get("name"),
        "config": a.config,
        "build": {
            "commit": a.commit,
            "profile": "release",
            "target_cpu": os.environ.get("TARGET_CPU", "portable x86-64 (no -C target-cpu)"),
            "nlp_solver": "Ipopt 3.11.9 with MUMPS (Debian coinor-libipopt-dev), reference BLAS",
        },
        "defaults": {k: solver.get(k) for k in ("backend", "hessian", "steering_variables", "tol", "proximal_rounds")},
        "steps": steps,
        "wall_time_s": sum(s["wall_time_s"] for s in steps),
        "cores": a.cores,
        "machine": {"cpu": cpu, "logical_cores": os.cpu_count(), "system": platform.system()},
        "trial_core_seconds": round(trial_core_seconds(a.dir / "cells"), 1) if (a.dir / "cells").is_dir() else None,
    }
    if a.note:
        manifest["note"] = a.note
    (a.dir / "manifest.json.tmp").write_text(json.dumps(manifest, indent=2, ensure_ascii=False) + "\n")
    os.replace(a.dir / "manifest.json.tmp", a.dir / "manifest.json")


if __name__ == "__main__":
    main()
