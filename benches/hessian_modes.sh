#!/usr/bin/env bash
# Minimum-β solve variants side by side, one trial each, on the example problems and on
# re-solves of committed study cells: β, stop reason, rounds, iterations, Hessian evaluations,
# wall time. Prints a Markdown table (benches/NLP.md). Builds with `--features ripopt`.
#   MATRIX = hessian (default): Newton (coloured finite-difference Hessian of the Lagrangian)
#            vs quasi-Newton (L-BFGS), with Ipopt and with ripopt;
#   MATRIX = warm: the Newton solve (finite-difference Hessian) with and without the
#            primal-dual warm start of the proximal rounds (solver.warm_multipliers), with
#            Ipopt and with ripopt;
#   MATRIX = exact: the exact Hessian of the Lagrangian (second-order leg sensitivities)
#            vs the finite-difference one with Ipopt, and the exact one with ripopt.
# The two study cases warm-start from committed S3 cells; SOLAR_CELL and ALTAIRA_CELL override
# those solution files (paths from the repository root; defaults: the coarse-seeds a2_b2 cells).
# Usage: MATRIX=warm benches/hessian_modes.sh [OUT_DIR]   (~40 min on 2 cores; resumable in OUT_DIR)
set -euo pipefail
matrix="${MATRIX:-hessian}"
cd "$(dirname "$0")/.."
R=papers/sail-cyclers/results
solar_cell="${SOLAR_CELL:-$R/s3-solar-earth-mars-coarse-seeds/cells/a2_b2.json}"
altaira_cell="${ALTAIRA_CELL:-$R/s3-altaira-eden-yavin-coarse-seeds/cells/a2_b2.json}"
for f in "$solar_cell" "$altaira_cell"; do
  [ -e "$f" ] || { echo "warm-start cell $f not found (set SOLAR_CELL / ALTAIRA_CELL)" >&2; exit 2; }
done
cargo build --release --quiet --features ripopt --bin sailcycler
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
# a private copy: later builds must not replace the binary under a running benchmark
bin="$out/sailcycler"
cp target/release/sailcycler "$bin"
seq14='["Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth"]'
seq16='["Eden", "Yavin", "Eden", "Yavin", "Eden", "Yavin", "Eden", "Yavin", "Eden", "Yavin", "Eden", "Yavin", "Eden", "Yavin", "Eden", "Yavin", "Eden"]'
# problem FILE SYSTEM SEQUENCE SYNODIC_PERIODS PLANET_A UPPER_A PLANET_B UPPER_B: the relaxed
# corner of an S3 chain (n_seg 10, r_p ≥ 1.1 R, v∞ caps in km/s)
problem() {
  cat > "$1" <<TOML
system = "$2"
sequence = $3
n_seg = 10
cut = 0.5
t_max = { synodic_periods = $4 }
r_p_min = { rule = "radius_factor", factor = 1.1 }
[vinf.$5]
upper_km_s = $6
[vinf.$7]
upper_km_s = $8
TOML
}
problem "$out/solar-8-12.toml" solar "$seq14" 7 Earth 8.0 Mars 12.0
problem "$out/altaira-10-12.toml" altaira "$seq16" 8 Eden 10.0 Yavin 12.0
# name | problem file | warm start
cases=(
  "Earth self-cycler (3 legs), default guess|examples/earth_self_cycler.toml|default"
  "Earth–Mars stop-over (2 legs), default guess|examples/earth_mars_stopover.toml|default"
  "near-ballistic Earth–Mars (14 legs), MIT seed|examples/earth_mars_near_ballistic.toml|mit"
  "solar Earth–Mars 8/12 km/s (14 legs), from the coarse-seeds a2_b2 cell|$out/solar-8-12.toml|$solar_cell"
  "altaira Eden–Yavin 10/12 km/s (16 legs), from the coarse-seeds a2_b2 cell|$out/altaira-10-12.toml|$altaira_cell"
)
# variants: "column 1|column 2|[solver] lines"
case "$matrix" in
  hessian) variants=(
      "ipopt|limited-memory|backend = \"ipopt\"\nhessian = \"limited-memory\""
      "ipopt|finite-difference|backend = \"ipopt\"\nhessian = \"finite-difference\""
      "ripopt|limited-memory|backend = \"ripopt\"\nhessian = \"limited-memory\""
      "ripopt|finite-difference|backend = \"ripopt\"\nhessian = \"finite-difference\"") ;
    head="| problem | backend | Hessian |" ;;
  warm) variants=(
      "ipopt|off|backend = \"ipopt\"\nwarm_multipliers = false"
      "ipopt|on|backend = \"ipopt\"\nwarm_multipliers = true"
      "ripopt|off|backend = \"ripopt\"\nwarm_multipliers = false"
      "ripopt|on|backend = \"ripopt\"\nwarm_multipliers = true") ;
    head="| problem | backend | warm multipliers |" ;;
  exact) variants=(
      "ipopt|finite-difference|backend = \"ipopt\"\nhessian = \"finite-difference\""
      "ipopt|exact|backend = \"ipopt\"\nhessian = \"exact\""
      "ripopt|exact|backend = \"ripopt\"\nhessian = \"exact\"") ;
    head="| problem | backend | Hessian |" ;;
  *) echo "MATRIX must be hessian, warm or exact, not '$matrix'" >&2; exit 2 ;;
esac
echo "$head β | stop | rounds | iterations | Hessian evaluations | wall [s] |"
echo "|---|---|---|---|---|---|---|---|---|"
i=0
for c in "${cases[@]}"; do
  IFS='|' read -r name file warm <<<"$c"
  for v in "${variants[@]}"; do
    IFS='|' read -r col1 col2 lines <<<"$v"
    i=$((i + 1))
    p="$out/$matrix-case$i.toml"
    { cat "$file"; printf '\n[solver]\n%b\n' "$lines"; } > "$p"
    # resumable: a case with a result is not run again
    [ -e "$out/$matrix-case$i/solution.json" ] ||
      "$bin" solve "$p" --trials 1 --warm-start "$warm" --out "$out/$matrix-case$i" >/dev/null 2>&1 || true
    python3 - "$out/$matrix-case$i/solution.json" "$name" "$col1" "$col2" <<'PY'
import json, sys
path, name, col1, col2 = sys.argv[1:]
try:
    d = json.load(open(path))
except OSError:
    print(f"| {name} | {col1} | {col2} | no feasible trial | | | | | |"); sys.exit()
t = d["solver"]["trials"][0]
h = sum(r.get("hessians", 0) for r in t["history"])
print(f"| {name} | {col1} | {col2} | {t['beta']:.7f} | {t['stop']} | {t['rounds']} | {t['iterations']} | {h} | {t['wall_time_s']:.1f} |")
PY
  done
done
