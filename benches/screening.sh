#!/usr/bin/env bash
# Is a short first round a good predictor of a trial's final β? (benches/NLP.md, "Screening
# as a predictor".) For the relaxed 7-pair Earth–Mars cell (v∞ ≤ 8/12 km/s, n_seg 10) of
# the simple and the solar model, 8 fresh default-guess trials: once cut at 100 IPOPT
# iterations in one round (the screening solve of `screen = { iterations = 100, … }`), once
# solved in full. Trials on one thread, so their wall times compare. Prints both logs
# (β, stop, iterations, wall per trial). Usage: benches/screening.sh [OUT_DIR]   (~30 min)
set -uo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin sailcycler
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
bin="$out/sailcycler"
cp target/release/sailcycler "$bin"
seq14='["Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth", "Mars", "Earth"]'
for system in simple solar; do
  cat > "$out/$system-full.toml" <<TOML
system = "$system"
sequence = $seq14
n_seg = 10
cut = 0.5
t_max = { synodic_periods = 7 }
r_p_min = { rule = "radius_factor", factor = 1.1 }
[vinf.Earth]
upper_km_s = 8.0
[vinf.Mars]
upper_km_s = 12.0
[guess]
trials = 8
TOML
  { cat "$out/$system-full.toml"; printf '[solver]\nmax_iter = 100\nround_max_iter = 100\nproximal_rounds = 1\n'; } \
    > "$out/$system-screen.toml"
  for run in screen full; do
    # the screening run ends without a validated trial (exit status 1): its log is the result
    RAYON_NUM_THREADS=1 "$bin" solve "$out/$system-$run.toml" --out "$out/$system-$run" \
      > "$out/$system-$run.log" 2>&1
    echo "== $system, $run"; grep "trial " "$out/$system-$run.log"
  done
done
