"""Cross-check a ballistic (β ≈ 0, ≤ 1e-8) `solution.json` on the `solar-jpl` system with pykep.

Every leg of a β = 0 solution is a Kepler arc between two planet encounters, so it must be
the Lambert arc of pykep's own solver on pykep's own JPL low-precision ephemeris
(`pk.udpla.jpl_lp`, the same Standish elements as `system = "solar-jpl"`; pykep's MJD2000 of
these planets is counted from the same epoch as our `epoch_days`). For each leg it prints
pykep's v∞ at both ends beside ours (the Lambert branch closest to ours) and, at every flyby,
the turning angle against its maximum at r_p,min. Usage (pykep from benches/setup_pykep.sh):

    benches/.venv/bin/python benches/pykep_lambert_check.py results/<problem>/solution.json
"""
import json
import sys

import numpy as np
import pykep as pk


def main(path):
    s = json.load(open(path))
    # an interior-point optimum at the bound β = 0 sits at ~1e-11: no measurable sail force
    if s["system"] != "solar-jpl" or s["beta"] > 1e-8:
        sys.exit(f"{path}: needs a solar-jpl solution with beta <= 1e-8 (has {s['system']}, beta {s['beta']})")
    nodes = s["nodes"]
    planets = {n["planet"]: pk.planet(pk.udpla.jpl_lp(n["planet"].lower())) for n in nodes}

    def state(name, days):
        r, v = planets[name].eph(pk.epoch(days, pk.epoch.julian_type.MJD2000))
        return np.array(r), np.array(v)

    worst = 0.0
    for a, b in zip(nodes[:-1], nodes[1:]):
        r1, v1 = state(a["planet"], a["epoch_days"])
        r2, v2 = state(b["planet"], b["epoch_days"])
        tof_days = b["epoch_days"] - a["epoch_days"]
        lp = pk.lambert_problem(r1, r2, tof_days * 86400.0, pk.MU_SUN, False, 5)
        ours_out = np.array(a["v_inf_out_km_s"])
        ours_in = np.array(b["v_inf_in_km_s"])
        k = min(range(len(lp.v0)), key=lambda i: np.linalg.norm((np.array(lp.v0[i]) - v1) / 1e3 - ours_out))
        out = (np.array(lp.v0[k]) - v1) / 1e3
        arr = (np.array(lp.v1[k]) - v2) / 1e3
        d_out, d_in = np.linalg.norm(out - ours_out), np.linalg.norm(arr - ours_in)
        worst = max(worst, d_out, d_in)
        print(f"{a['planet']} {a['epoch_calendar'][:10]} -> {b['planet']} {b['epoch_calendar'][:10]}: "
              f"{tof_days:.2f} d, pykep Lambert branch {k} of {len(lp.v0)}")
        print(f"  v_inf departure: pykep {np.round(out, 4)} km/s, ours {np.round(ours_out, 4)}, |diff| {d_out * 1e3:.2f} m/s")
        print(f"  v_inf arrival:   pykep {np.round(arr, 4)} km/s, ours {np.round(ours_in, 4)}, |diff| {d_in * 1e3:.2f} m/s")
    for n in nodes[1:-1]:
        vin, vout = np.array(n["v_inf_in_km_s"]), np.array(n["v_inf_out_km_s"])
        turn = np.degrees(np.arccos(vin @ vout / np.linalg.norm(vin) / np.linalg.norm(vout)))
        print(f"{n['planet']} flyby: |v_inf| {np.linalg.norm(vin):.4f} / {np.linalg.norm(vout):.4f} km/s, "
              f"turning {turn:.3f} deg of {n['max_turning_angle_deg']:.3f} allowed at r_p,min {n['r_p_min_km']:.1f} km")
    print(f"largest v_inf difference: {worst * 1e3:.2f} m/s")


if __name__ == "__main__":
    main(sys.argv[1])
