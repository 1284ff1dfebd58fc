#!/usr/bin/env python3
"""Replay "stop hopeless trials early" rules on recorded S3 32-trial grid cells.

    python3 benches/trial_skipping.py [OUT_DIR]     (benches/NLP.md, "Skipping trials")

Reads the recorded runs from the lab-notebook commit 827137787cd5 (tag lab-notebook-2026-12,
extracted with `git archive` into OUT_DIR/data; default OUT_DIR: a temporary folder) and
writes OUT_DIR/tables.md and OUT_DIR/cells.csv. No solve is run.

Data:
  rows-0-2-v3      39 cells (v_inf(Earth) caps 0-2 km/s), 32 trials, screen 100 it / keep 8,
                   stereographic, screens taken over; every trial records its screen
                   (rank, beta, feasible, status, iterations). Bit for bit the rows 0-2 of
                   grid-32-reuse (checked below).
  grid-32-reuse    117 cells, same settings; kept trials' screens NOT recorded.
  rows-0-2-screen-50  39 cells, screen cut at 50 iterations (a measured variant, own screens).

Cost model of one trial (no new solve; outcomes of a run trial assumed unchanged):
  screened-out trial: its record is its screen (iterations, wall_time_s).
  kept trial, screen taken over (screen stopped before the 100-iteration cap for a reason of its
    own): `iterations`/`wall_time_s` include the screen (solve_from_round adds the given round).
    full part = iterations - screen iterations.
  kept trial, screen capped (Maximum_Iterations_Exceeded / CpuTime, or 'start' at the cap):
    the full solve restarted from scratch; the screen is extra: cost = screen + iterations.
  Screen wall of kept trials is not recorded: estimated as screen iterations x the cell's
  wall per iteration over its screened-out trials.
Skipping a kept trial saves its full part only (its screen has already run). A skipped kept
trial is reported with its screening outcome, like a screened-out one (it can still be the
cell's best if validated feasible).

Writes tables.md and cells.csv next to this script.
"""
import csv
import glob
import json
import os
import statistics as st
import sys

import subprocess
import tempfile

LAB_NOTEBOOK = "827137787cd5"
RUNS = ["s3-simple-earth-mars-grid-32-reuse", "s3-simple-earth-mars-rows-0-2-v3",
        "s3-simple-earth-mars-rows-0-2-screen-50"]
HERE = sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="trial-skipping-")
RES = os.path.join(HERE, "data/papers/sail-cyclers/results")


def extract():
    """The recorded runs from the lab-notebook commit, into HERE/data (once)."""
    if all(os.path.isdir(os.path.join(RES, r)) for r in RUNS):
        return
    os.makedirs(os.path.join(HERE, "data"), exist_ok=True)
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    paths = [f"papers/sail-cyclers/results/{r}" for r in RUNS]
    archive = subprocess.run(["git", "-C", repo, "archive", LAB_NOTEBOOK, *paths],
                             check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", os.path.join(HERE, "data")], input=archive, check=True)
CAP = 100
TOL_ABS = 1e-6
MARGINS = [0.005, 0.01, 0.02, 0.05, 0.10, 0.20]


def load(folder):
    cells = {}
    for p in glob.glob(os.path.join(RES, folder, "cells/*.json")):
        d = json.load(open(p))
        cells[d["key"]] = d
    return cells


def order_key(k):
    a, b = k.split("_")
    return (int(a[1:]), int(b[1:]))


def capped(screen, cap):
    s = screen["status"]
    if s in ("Maximum_Iterations_Exceeded", "Maximum_CpuTime_Exceeded"):
        return True
    return s == "start" and screen["iterations"] >= cap


def analyse_cell(d, cap=CAP):
    """Per-trial cost split and screen data of one cell with recorded screens."""
    trials = d["trials"]
    so = [t for t in trials if t["stop"] == "screened"]
    kept = [t for t in trials if t["stop"] != "screened"]
    it_so = sum(t["iterations"] for t in so)
    w_so = sum(t["wall_time_s"] for t in so)
    rate = w_so / it_so if it_so else st.median(
        t["wall_time_s"] / max(t["iterations"], 1) for t in kept)
    K = []
    for t in kept:
        s = t["screen"]
        take = not capped(s, cap)
        sit = s["iterations"]
        sw = sit * rate
        if take:
            assert t["iterations"] >= sit, (d["key"], t["trial"])
            full_it = t["iterations"] - sit
            full_w = max(t["wall_time_s"] - sw, 0.0)
        else:
            full_it = t["iterations"]
            full_w = t["wall_time_s"]
        K.append(dict(trial=t["trial"], rank=s["rank"], sbeta=s["beta"], sfeas=s["feasible"],
                      beta=t["beta"], feas=t["feasible"], stop=t["stop"], take=take,
                      screen_it=sit, screen_w=sw, full_it=full_it, full_w=full_w))
    K.sort(key=lambda k: k["rank"])
    # outcomes available without a full solve: every screen (validated flag from its record)
    screens = {t["trial"]: (t["screen"]["beta"], t["screen"]["feasible"]) for t in trials}
    return dict(key=d["key"], beta=d["beta"], source=d["source"], so=so, kept=K,
                it_so=it_so, w_so=w_so, rate=rate, screens=screens,
                cell_wall=d["wall_time_s"],
                trial_wall=sum(t["wall_time_s"] for t in trials))


def best_of(c, run):
    """Cell best beta when only the kept trials in `run` (trial indices) do their full solve."""
    vals = []
    for k in c["kept"]:
        if k["trial"] in run:
            if k["feas"]:
                vals.append(k["beta"])
        elif k["sfeas"]:
            vals.append(k["sbeta"])
    for t in c["so"]:
        if t["feasible"]:
            vals.append(t["beta"])
    return min(vals) if vals else float("inf")


def best_screen(c):
    f = [k["sbeta"] for k in c["kept"] if k["sfeas"]]
    return min(f) if f else None


# ---- rules: each returns the set of kept trials that run their full solve -------------
def rule_all(c):
    return {k["trial"] for k in c["kept"]}


SEEDS = 5  # at most 5 unperturbed warm starts per cell (ballistic, MIT, previous, 2 neighbours)


def protected(k, protect):
    """protect: False; True = unperturbed seeds (trial < SEEDS); "capped" = screens that hit the
    cap (their beta is the start's or a cut iterate); "both"."""
    if protect in (True, "both") and k["trial"] < SEEDS:
        return True
    return protect in ("capped", "both") and not k["take"]


def rule_margin(m, infeasible_run=True, protect=False):
    def f(c):
        b = best_screen(c)
        out = set()
        for k in c["kept"]:
            if protected(k, protect):
                out.add(k["trial"])
            elif not k["sfeas"]:
                if infeasible_run:
                    out.add(k["trial"])
            elif b is None or k["sbeta"] <= (1 + m) * b:
                out.add(k["trial"])
        return out
    return f


def rule_keep(n):
    return lambda c: {k["trial"] for k in c["kept"] if k["rank"] < n}


def rule_bound(m, batch=1, infeasible_run=True, dedup=None, protect=False):
    """Kept trials in screen order, `batch` at a time; skip a trial whose (feasible) screen beta
    is above (1+m) x the best final beta of the trials finished before its batch. With `dedup`,
    also skip a trial whose screen beta is within rel. `dedup` of a trial already run."""
    def f(c):
        run, best, ran_sb = set(), float("inf"), []
        ks = c["kept"]
        for i in range(0, len(ks), batch):
            done = []
            for k in ks[i:i + batch]:
                if protected(k, protect):
                    done.append(k)
                    continue
                if not k["sfeas"]:
                    if not infeasible_run:
                        continue
                elif best < float("inf") and k["sbeta"] > (1 + m) * best:
                    continue
                if dedup is not None and k["sfeas"] and any(
                        abs(k["sbeta"] - s) <= dedup * abs(s) for s in ran_sb):
                    continue
                done.append(k)
            for k in done:
                run.add(k["trial"])
                if k["sfeas"]:
                    ran_sb.append(k["sbeta"])
                if k["feas"]:
                    best = min(best, k["beta"])
        return run
    return f


def rule_dedup(delta):
    return rule_bound(float("inf"), 1, True, delta)


def rule_oracle(c):
    """Lower bound: only the winning kept trial runs (not a realisable rule)."""
    w = int(c["source"].split()[1])
    return {k["trial"] for k in c["kept"] if k["trial"] == w}


def replay(cells, rule):
    tot_it = sum(cost(c)[0] for c in cells)
    tot_w = sum(cost(c)[1] for c in cells)
    s_it = s_w = 0.0
    worse = []
    lost_winner = 0
    lower = 0
    for c in cells:
        run = rule(c)
        for k in c["kept"]:
            if k["trial"] not in run:
                s_it += k["full_it"]
                s_w += k["full_w"]
        b = best_of(c, run)
        w = int(c["source"].split()[1])
        if w in {k["trial"] for k in c["kept"]} and w not in run:
            lost_winner += 1
        d = b - c["beta"]
        if d > 0:
            worse.append((d, d / c["beta"], c["key"]))
        elif d < 0:
            lower += 1
    worse.sort(reverse=True)
    return dict(it=s_it, w=s_w, fit=s_it / tot_it, fw=s_w / tot_w, worse=worse,
                worse6=[x for x in worse if x[0] > TOL_ABS], lost=lost_winner, lower=lower)


def cost(c):
    """(iterations, trial-seconds) of a cell, kept screens included once."""
    it = c["it_so"] + sum(k["screen_it"] + k["full_it"] for k in c["kept"])
    w = c["w_so"] + sum(k["screen_w"] + k["full_w"] for k in c["kept"])
    return it, w


def simulate_two_threads(durations):
    """Greedy list schedule on 2 threads, in the given order; returns the makespan."""
    a = b = 0.0
    for x in durations:
        if a <= b:
            a += x
        else:
            b += x
    return max(a, b)


def fmt_pct(x):
    return f"{100 * x:.1f} %"


def main():
    extract()
    out = []
    P = out.append
    v3 = load("s3-simple-earth-mars-rows-0-2-v3")
    reuse = load("s3-simple-earth-mars-grid-32-reuse")
    s50 = load("s3-simple-earth-mars-rows-0-2-screen-50")
    # identity check v3 vs the 117-cell grid's rows 0-2
    ndiff = 0
    for k, d in v3.items():
        r = reuse[k]
        ndiff += d["beta"] != r["beta"] or d["source"] != r["source"]
        for a, b in zip(d["trials"], r["trials"]):
            ndiff += (a["beta"], a["iterations"], a["stop"]) != (b["beta"], b["iterations"], b["stop"])
    P(f"Check: rows-0-2-v3 vs grid-32-reuse rows 0-2: {ndiff} differing cell/trial records "
      f"(beta, iterations, stop) over {len(v3)} cells.\n")

    cells = [analyse_cell(v3[k]) for k in sorted(v3, key=order_key)]

    # ---- Q1: where the cost goes --------------------------------------------------------
    rows = []
    for c in cells:
        K = c["kept"]
        ks_it = sum(k["screen_it"] for k in K)
        ks_w = sum(k["screen_w"] for k in K)
        kf_it = sum(k["full_it"] for k in K)
        kf_w = sum(k["full_w"] for k in K)
        ncap = sum(not k["take"] for k in K)
        tot_it, tot_w = cost(c)
        # 2-thread schedule model of the trial phases (screens; kept in 2 batches of 4 by index)
        scr = [t["wall_time_s"] for t in c["so"]] + [k["screen_w"] for k in K]
        byidx = sorted(K, key=lambda k: k["trial"])
        ph = simulate_two_threads(sorted(scr, reverse=True))
        for i in range(0, len(byidx), 4):
            ph += simulate_two_threads([k["full_w"] for k in byidx[i:i + 4]])
        rows.append(dict(cell=c["key"], so_it=c["it_so"], so_w=c["w_so"], ks_it=ks_it, ks_w=ks_w,
                         kf_it=kf_it, kf_w=kf_w, tot_it=tot_it, tot_w=tot_w, n_capped_kept=ncap,
                         cell_wall=c["cell_wall"], sum_trial_wall=c["trial_wall"],
                         sched_est=ph, overhead_est=c["cell_wall"] - ph))
    with open(os.path.join(HERE, "cells.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items()})
    T = {k: sum(r[k] for r in rows) for k in rows[0] if k != "cell"}
    P("## Q1 Cost split, rows 0-2 (39 cells, rows-0-2-v3)\n")
    P("| part | iterations | share | trial-seconds | share |")
    P("|---|---|---|---|---|")
    for name, a, b in [("screens of screened-out trials (24/cell)", "so_it", "so_w"),
                       ("screens of kept trials (8/cell; wall estimated)", "ks_it", "ks_w"),
                       ("full solves of kept trials (beyond the screen)", "kf_it", "kf_w")]:
        P(f"| {name} | {T[a]:,.0f} | {fmt_pct(T[a] / T['tot_it'])} | {T[b]:,.0f} | {fmt_pct(T[b] / T['tot_w'])} |")
    P(f"| total | {T['tot_it']:,.0f} | | {T['tot_w']:,.0f} | |\n")
    P(f"Kept trials whose screen hit the cap (re-solved, screen paid twice): {T['n_capped_kept']} of "
      f"{8 * len(cells)}. Sum of cell wall_time_s {T['cell_wall']:,.0f} s; sum of trial walls "
      f"{T['sum_trial_wall']:,.0f} s (ratio {T['sum_trial_wall'] / T['cell_wall']:.2f}: trials run 2 at a time, so "
      f"cell wall minus trial walls is negative in every cell). 2-thread list-schedule model of the trial "
      f"phases: {T['sched_est']:,.0f} s, leaving {T['overhead_est']:,.0f} s "
      f"({fmt_pct(T['overhead_est'] / T['cell_wall'])}) non-trial overhead "
      f"(per cell median {st.median(r['overhead_est'] for r in rows):.1f} s, range "
      f"{min(r['overhead_est'] for r in rows):.1f} to {max(r['overhead_est'] for r in rows):.1f} s).\n")
    P("Per cell (iterations; trial-seconds in cells.csv):\n")
    P("| cell | screened-out screens | kept screens | kept full | total | full share | cell wall [s] | overhead est. [s] |")
    P("|---|---|---|---|---|---|---|---|")
    for r in rows:
        P(f"| {r['cell']} | {r['so_it']} | {r['ks_it']} | {r['kf_it']} | {r['tot_it']} | "
          f"{fmt_pct(r['kf_it'] / r['tot_it'])} | {r['cell_wall']:.0f} | {r['overhead_est']:.0f} |")
    P("")
    # stop-over vs regular
    so_cells = [r for r in rows if r["cell"].startswith("a0_") or r["cell"].endswith("_b0")]
    P(f"Stop-over cells (a0_*, *_b0): {len(so_cells)} of {len(rows)}, "
      f"{fmt_pct(sum(r['tot_it'] for r in so_cells) / T['tot_it'])} of the iterations, "
      f"{fmt_pct(sum(r['cell_wall'] for r in so_cells) / T['cell_wall'])} of the cell wall.\n")

    # whole grid (117 cells): recorded parts only
    g_so_it = g_so_w = g_k_it = g_k_w = g_cw = g_tw = 0
    g_nk = 0
    for d in reuse.values():
        for t in d["trials"]:
            if t["stop"] == "screened":
                g_so_it += t["iterations"]
                g_so_w += t["wall_time_s"]
            else:
                g_k_it += t["iterations"]
                g_k_w += t["wall_time_s"]
                g_nk += 1
        g_cw += d["wall_time_s"]
        g_tw += sum(t["wall_time_s"] for t in d["trials"])
    per_kept_screen = T["ks_it"] / (8 * len(cells))
    capped_share = T["n_capped_kept"] / (8 * len(cells))
    est_ks = per_kept_screen * g_nk
    est_inside = (T["ks_it"] - sum(k["screen_it"] for c in cells for k in c["kept"] if not k["take"])) \
        / (8 * len(cells)) * g_nk
    est_extra = est_ks - est_inside
    P("## Q1 Whole 117-cell grid (grid-32-reuse; kept screens not recorded)\n")
    P("| part | iterations | trial-seconds |")
    P("|---|---|---|")
    P(f"| screened-out trials' screens (2 808) | {g_so_it:,} | {g_so_w:,.0f} |")
    P(f"| kept trials as recorded (936; includes taken-over screens) | {g_k_it:,} | {g_k_w:,.0f} |")
    P(f"| kept screens, estimate at rows 0-2's {per_kept_screen:.1f} it/kept trial | ~{est_ks:,.0f} "
      f"(~{est_inside:,.0f} inside the recorded kept iterations, ~{est_extra:,.0f} extra for capped screens) | |")
    g_tot = g_so_it + g_k_it + est_extra
    g_full = g_k_it - est_inside
    P(f"| total (estimate) | ~{g_tot:,.0f} | |")
    P(f"\nWhole grid: screens ~{fmt_pct((g_so_it + est_ks) / g_tot)} of the iterations, kept full solves "
      f"beyond the screen ~{fmt_pct(g_full / g_tot)}; cell wall {g_cw:,.0f} s, sum of trial walls {g_tw:,.0f} s.\n")

    # ---- Q2: winners -------------------------------------------------------------------
    P("## Q2 Winning trial per cell (rows 0-2)\n")
    P("| cell | winner | screen rank | winner screened β / best screened β − 1 | winner screened β / cell β − 1 | cell β |")
    P("|---|---|---|---|---|---|")
    ranks = []
    rel_best = []
    for c in cells:
        w = int(c["source"].split()[1])
        t = [t for t in v3[c["key"]]["trials"] if t["trial"] == w][0]
        s = t["screen"]
        b = best_screen(c)
        ranks.append(s["rank"])
        rb = (s["beta"] / b - 1) if (b and s["feasible"]) else float("nan")
        rel_best.append(rb)
        P(f"| {c['key']} | {w} ({'kept' if t['stop'] != 'screened' else 'screened out'}) | {s['rank']} | "
          f"{rb:.2e} | {s['beta'] / c['beta'] - 1:.2e} | {c['beta']:.7f} |")
    P("")
    hist = {r: ranks.count(r) for r in sorted(set(ranks))}
    P(f"Winner's screen rank, count of cells: {hist}. Winner's screened β above the best screened β: "
      f"max {max(rel_best):.2e}, cells with > 0.5 %: {sum(x > 0.005 for x in rel_best)}, > 1 %: "
      f"{sum(x > 0.01 for x in rel_best)}, > 2 %: {sum(x > 0.02 for x in rel_best)}.\n")
    gw = [int(d["source"].split()[1]) for d in reuse.values()]
    P(f"Whole grid (117 cells): winner index ≥ 16 in {sum(x >= 16 for x in gw)} cells; "
      f"winner screened out in {sum(1 for d in reuse.values() if [t for t in d['trials'] if t['trial'] == int(d['source'].split()[1])][0]['stop'] == 'screened')} cells.\n")

    # ---- Q3: rules ------------------------------------------------------------------------
    def table(title, rules, cl=cells):
        P(f"### {title}\n")
        P("| rule | iterations saved | share | trial-s saved | share | cells worse (any) | worse > 1e-6 | max Δβ abs | max Δβ rel | winner skipped |")
        P("|---|---|---|---|---|---|---|---|---|---|")
        res = []
        for name, r in rules:
            x = replay(cl, r)
            mx = x["worse"][0] if x["worse"] else (0, 0, "-")
            P(f"| {name} | {x['it']:,.0f} | {fmt_pct(x['fit'])} | {x['w']:,.0f} | {fmt_pct(x['fw'])} | "
              f"{len(x['worse'])} | {len(x['worse6'])} | {mx[0]:.2e} | {fmt_pct(mx[1])} | {x['lost']} |")
            res.append((title.split(".")[0] + " " + name, x))
        P("")
        return res

    P("## Q3 Rules replayed on rows 0-2 (39 cells, rows-0-2-v3)\n")
    P("Share = fraction of the 39 cells' total iterations / trial-seconds (Q1). 'winner skipped': cells "
      "whose recorded winner does not run (its point, hence the continuation downstream, changes even if β stays within 1e-6).\n")
    allres = []
    allres += table("a. keep kept trials with screened β ≤ (1+m) × best screened β (infeasible screens: run)",
                    [(f"m = {m * 100:g} %", rule_margin(m)) for m in MARGINS])
    allres += table("a (larger m)", [(f"m = {m * 100:g} %", rule_margin(m)) for m in [0.3, 0.45, 0.5, 1.0]])
    allres += table("a'. same, infeasible kept screens skipped",
                    [(f"m = {m * 100:g} %", rule_margin(m, False)) for m in MARGINS])
    allres += table("b. keep fewer", [("keep 8 (as run)", rule_all), ("keep 6", rule_keep(6)), ("keep 4", rule_keep(4))])
    allres += table("c. bound from the best finished full trial, one at a time in screen order",
                    [(f"m = {m * 100:g} %", rule_bound(m)) for m in [0.0] + MARGINS])
    allres += table("c (larger m)", [(f"m = {m * 100:g} %", rule_bound(m)) for m in [0.3, 0.45, 0.5, 1.0]])
    allres += table("c2. same, batches of 2 (two cores busy; bound updated between batches)",
                    [(f"m = {m * 100:g} %", rule_bound(m, 2)) for m in [0.0] + MARGINS])
    allres += table("d1. skip duplicates: screened β within rel. δ of an already-run kept trial's",
                    [(f"δ = {d:g}", rule_dedup(d)) for d in [1e-10, 1e-9, 1e-8, 1e-7, 1e-6]])
    allres += table("d2. c (sequential) + duplicates δ = 1e-8",
                    [(f"m = {m * 100:g} %", rule_bound(m, 1, True, 1e-8)) for m in [0.0] + MARGINS])
    allres += table("d5. a / c with the unperturbed seeds (trials 0-4) always run in full",
                    [(f"a m = {m * 100:g} %", rule_margin(m, True, True)) for m in [0.005, 0.02, 0.05, 0.2]] +
                    [(f"c m = {m * 100:g} %", rule_bound(m, 1, True, None, True)) for m in [0.0, 0.005, 0.02, 0.05, 0.2]])
    allres += table("d6. a / c with kept trials whose screen hit the cap always run in full (bound on self-stopped screens only)",
                    [(f"a m = {m * 100:g} %", rule_margin(m, True, "capped")) for m in [0.005, 0.01, 0.02, 0.05]] +
                    [(f"c m = {m * 100:g} %", rule_bound(m, 1, True, None, "capped")) for m in [0.0, 0.005, 0.01, 0.02, 0.05]] +
                    [(f"c + seeds m = {m * 100:g} %", rule_bound(m, 1, True, None, "both")) for m in [0.0, 0.005, 0.01, 0.02]])
    allres += table("d3. oracle: only the winning kept trial runs (bound of any trial-skipping rule)",
                    [("oracle", rule_oracle)])

    # d7: mid-solve abort of losing kept trials (not replayable: no per-round history recorded)
    tot_it = sum(cost(c)[0] for c in cells)
    P("### d7. Bound for aborting losing full solves mid-way (not replayable: cell files hold no per-round or per-iteration history)\n")
    P("| abort non-winning kept trials after X iterations of their full solve (oracle) | iterations saved | share |")
    P("|---|---|---|")
    for X in [100, 200, 500, 1000]:
        sv = sum(max(0, k["full_it"] - X) for c in cells for k in c["kept"]
                 if k["trial"] != int(c["source"].split()[1]))
        P(f"| X = {X} | {sv:,.0f} | {fmt_pct(sv / tot_it)} |")
    long_ = [k for c in cells for k in c["kept"] if k["full_it"] > 1000]
    P(f"\nKept trials with > 1000 full-solve iterations: {len(long_)} of {8 * len(cells)}, "
      f"{sum(k['full_it'] for k in long_):,.0f} iterations ({fmt_pct(sum(k['full_it'] for k in long_) / tot_it)} of the total); "
      f"{sum(1 for c in cells for k in c['kept'] if k['full_it'] > 1000 and k['trial'] == int(c['source'].split()[1]))} of them are cell winners.\n")

    # details of worse cells for the principal rules
    P("Cells made worse (Δβ abs, rel), selected rules:\n")
    for name, r in [("a m=0.5 %", rule_margin(0.005)), ("a m=2 %", rule_margin(0.02)),
                    ("keep 6", rule_keep(6)), ("keep 4", rule_keep(4)),
                    ("c m=0", rule_bound(0.0)), ("c m=0.5 %", rule_bound(0.005)),
                    ("d1 δ=1e-8", rule_dedup(1e-8))]:
        x = replay(cells, r)
        P(f"* {name}: " + (", ".join(f"{k} +{a:.2e} ({100 * b:.3f} %)" for a, b, k in x["worse"]) or "none"))
    P("")

    # screen-50 run: same replay on its own screens (second sample) + measured comparison
    c50 = [analyse_cell(s50[k], cap=50) for k in sorted(s50, key=order_key)]
    t50 = sum(cost(c)[0] for c in c50)
    P("## Q3 d4. Screen cut at 50 iterations (rows-0-2-screen-50, measured run, not a replay)\n")
    cw50 = sum(d["wall_time_s"] for d in s50.values())
    cwv3 = sum(reuse[k]["wall_time_s"] for k in v3)
    dif = [(s50[k]["beta"] - v3[k]["beta"]) for k in v3]
    P(f"Iterations {t50:,.0f} vs {T['tot_it']:,.0f} ({t50 / T['tot_it']:.2f}); cell wall {cw50:,.0f} vs {cwv3:,.0f} s "
      f"({cw50 / cwv3:.2f}; both default build, grid-32-reuse rows 0-2 as reference). β higher in {sum(x > TOL_ABS for x in dif)} cells "
      f"(max +{max(dif):.2e}), lower in {sum(x < -TOL_ABS for x in dif)}, within 1e-6 in "
      f"{sum(abs(x) <= TOL_ABS for x in dif)}. Since its cells continue from different neighbours, these are "
      f"not trial-level comparisons.\n")
    table("Rules replayed on the screen-50 run's own records (second sample)",
          [("a m = 0.5 %", rule_margin(0.005)), ("a m = 2 %", rule_margin(0.02)),
           ("c m = 0", rule_bound(0.0)), ("c m = 0.5 %", rule_bound(0.005)),
           ("d1 δ = 1e-8", rule_dedup(1e-8)), ("keep 4", rule_keep(4)), ("oracle", rule_oracle)], c50)

    # ---- Q4: best safe rule ----------------------------------------------------------------
    safe = [(n, x) for n, x in allres if not x["worse6"] and "oracle" not in n and "as run" not in n]
    P("## Q4 Rules losing no cell by more than 1e-6 (rows 0-2), by iterations saved\n")
    seen = set()
    P("| rule | iterations saved | trial-seconds saved | cells worse at all | winner skipped |")
    P("|---|---|---|---|---|")
    for n, x in sorted(safe, key=lambda y: -y[1]["fit"])[:12]:
        P(f"| {n} | {fmt_pct(x['fit'])} | {fmt_pct(x['fw'])} | {len(x['worse'])} | {x['lost']} |")
    P("")
    P("Smallest safe margin (no cell worse by > 1e-6), scanned in steps of 0.5 %:\n")
    best_safe = None
    for name, mk, cl in [("a", rule_margin, cells), ("c", rule_bound, cells),
                         ("c2", lambda m: rule_bound(m, 2), cells),
                         ("c+d1", lambda m: rule_bound(m, 1, True, 1e-8), cells),
                         ("a, seeds run", lambda m: rule_margin(m, True, True), cells),
                         ("c, seeds run", lambda m: rule_bound(m, 1, True, None, True), cells),
                         ("a, capped run", lambda m: rule_margin(m, True, "capped"), cells),
                         ("c, capped run", lambda m: rule_bound(m, 1, True, None, "capped"), cells),
                         ("c2, capped run", lambda m: rule_bound(m, 2, True, None, "capped"), cells),
                         ("c, capped + seeds run", lambda m: rule_bound(m, 1, True, None, "both"), cells),
                         ("a on screen-50 sample", rule_margin, c50),
                         ("c, capped run, on screen-50 sample", lambda m: rule_bound(m, 1, True, None, "capped"), c50),
                         ("c, capped + seeds run, on screen-50 sample", lambda m: rule_bound(m, 1, True, None, "both"), c50),
                         ("c on screen-50 sample", rule_bound, c50)]:
        for i in range(0, 202):
            m = i * 0.005
            x = replay(cl, mk(m))
            if i == 201:
                P(f"* {name}: none up to m = 100 % (at 100 %: worse > 1e-6 in " +
                  ", ".join(f"{k} +{a:.2e}" for a, b, k in x["worse6"]) + ")")
                break
            if not x["worse6"]:
                P(f"* {name}: m = {100 * m:.1f} %: saves {fmt_pct(x['fit'])} of the iterations, "
                  f"{fmt_pct(x['fw'])} of the trial-seconds; cells worse at all {len(x['worse'])}, winner skipped {x['lost']}")
                if cl is cells and (best_safe is None or x["fw"] > best_safe[2]["fw"]):
                    best_safe = (name, m, x)
                break
    P("")
    x = replay(c50, rule_bound(0.13, 1, True, None, True))
    P(f"Out-of-sample check of 'c, seeds run, m = 13 %' on the screen-50 run's records: saves {fmt_pct(x['fit'])} "
      f"of its iterations; worse > 1e-6 in " + (", ".join(f"{k} +{a:.2e} ({100 * b:.3f} %)" for a, b, k in x["worse6"]) or "no cell") + ".\n")
    # halving arithmetic (proportional model: cell time = overhead + trial-seconds scaled)
    O = T["overhead_est"] / T["cell_wall"]
    S_ = (1 - O) * (T["so_w"] + T["ks_w"]) / T["tot_w"]
    F_ = (1 - O) * T["kf_w"] / T["tot_w"]
    P(f"Cell-time model (rows 0-2): overhead {fmt_pct(O)}, screens {fmt_pct(S_)}, kept full solves {fmt_pct(F_)} "
      f"(trial-second shares scaled by 1 − overhead).\n")
    orc = replay(cells, rule_oracle)
    for label, fw in [("no skipping", 0.0),
                      ("a / c, m = 45 %", replay(cells, rule_bound(0.45))["fw"]),
                      (f"best safe rule ({best_safe[0]}, m = {100 * best_safe[1]:.1f} %)", best_safe[2]["fw"]),
                      ("oracle (winner only)", orc["fw"])]:
        saved = (1 - O) * fw
        need_S = 0.5 - O - (F_ - saved)
        P(f"* {label}: cell time saved ≈ {fmt_pct(saved)}; to reach half, screens must drop from "
          f"{fmt_pct(S_)} to {fmt_pct(need_S)} of today's cell time (×{need_S / S_:.2f}, i.e. "
          f"{fmt_pct(1 - need_S / S_)} cheaper screens).")
    P("")
    # whole grid oracle, approximate (kept screens not recorded beyond rows 0-2)
    inside = (T["ks_it"] - sum(k["screen_it"] for c in cells for k in c["kept"] if not k["take"])) / (8 * len(cells))
    nonwin = sum(t["iterations"] for d in reuse.values() for t in d["trials"]
                 if t["stop"] != "screened" and t["trial"] != int(d["source"].split()[1]))
    nw_n = sum(1 for d in reuse.values() for t in d["trials"]
               if t["stop"] != "screened" and t["trial"] != int(d["source"].split()[1]))
    orc_g = nonwin - inside * nw_n
    P(f"Whole 117-cell grid, oracle (winner only), approximate: ~{orc_g:,.0f} of ~{g_tot:,.0f} iterations "
      f"(~{fmt_pct(orc_g / g_tot)}); recorded kept iterations of non-winners {nonwin:,} over {nw_n} trials, minus "
      f"~{inside:.1f} taken-over screen iterations each (rows 0-2 mean).\n")
    P("## Per cell: cost (iterations) and winner (rows 0-2)\n")
    P("| cell | screened-out screens | kept screens | kept full solves | total | cell wall [s] | winner (screen rank) | winner screen vs best screen | winner screen vs cell β |")
    P("|---|---|---|---|---|---|---|---|---|")
    for r, c in zip(rows, cells):
        w = int(c["source"].split()[1])
        k = [k for k in c["kept"] if k["trial"] == w][0]
        b = best_screen(c)
        vs = f"{100 * (k['sbeta'] / b - 1):+.3f} %" if k["sfeas"] else "infeasible screen"
        P(f"| {c['key']} | {r['so_it']} | {r['ks_it']} | {r['kf_it']} | {r['tot_it']} | {r['cell_wall']:.0f} | "
          f"{w} ({k['rank']}) | {vs} | {100 * (k['sbeta'] / c['beta'] - 1):+.3f} % |")
    P(f"| total | {T['so_it']:,} | {T['ks_it']:,} | {T['kf_it']:,} | {T['tot_it']:,} | {T['cell_wall']:,.0f} | | | |")
    P("")
    P("## Summary table (rows 0-2; last two columns: the same rule replayed on the screen-50 run)\n")
    P("| rule | iterations saved | trial-s saved | cells worse: any / > 1e-6 | largest loss (abs, rel, cell) | screen-50: iterations saved | screen-50: cells > 1e-6 (rel. loss of the largest) |")
    P("|---|---|---|---|---|---|---|")
    summary = [("a m=0.5%", rule_margin(0.005)), ("a m=1%", rule_margin(0.01)), ("a m=2%", rule_margin(0.02)),
               ("a m=5%", rule_margin(0.05)), ("a m=10%", rule_margin(0.10)), ("a m=20%", rule_margin(0.20)),
               ("a m=45%", rule_margin(0.45)), ("b keep 6", rule_keep(6)), ("b keep 4", rule_keep(4)),
               ("c m=0", rule_bound(0)), ("c m=0.5%", rule_bound(0.005)), ("c m=1%", rule_bound(0.01)),
               ("c m=2%", rule_bound(0.02)), ("c m=5%", rule_bound(0.05)), ("c m=10%", rule_bound(0.10)),
               ("c m=20%", rule_bound(0.20)), ("c m=45%", rule_bound(0.45)), ("c2 (pairs) m=0.5%", rule_bound(0.005, 2)),
               ("d1 duplicates δ=1e-8", rule_dedup(1e-8)),
               ("d5 c, seeds 0-4 always run, m=2%", rule_bound(0.02, 1, True, None, True)),
               ("d5 c, seeds 0-4 always run, m=13%", rule_bound(0.13, 1, True, None, True)),
               ("d6 c, capped screens always run, m=2%", rule_bound(0.02, 1, True, None, "capped")),
               ("oracle (winner only)", rule_oracle)]
    for n, r in summary:
        x = replay(cells, r)
        y = replay(c50, r)
        mx = x["worse6"][0] if x["worse6"] else (0, 0, "-")
        my = y["worse6"][0] if y["worse6"] else (0, 0, "-")
        P(f"| {n} | {fmt_pct(x['fit'])} | {fmt_pct(x['fw'])} | {len(x['worse'])} / {len(x['worse6'])} | "
          f"{mx[0]:.1e}, {100 * mx[1]:.2f} %, {mx[2]} | {fmt_pct(y['fit'])} | {len(y['worse6'])} ({100 * my[1]:.2f} %) |")
    P("")
    open(os.path.join(HERE, "tables.md"), "w").write("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    sys.exit(main())
