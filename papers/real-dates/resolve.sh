#!/usr/bin/env bash
# The fixed-point check of the 7-synodic 2030-2045 sweep (papers/real-dates/README.md, (c)):
# re-solve the lowest slice and the unconverged slice from their own reported solutions
# (problem written back from each solution's `config` by json2toml.py), 2 trials each, and
# the unconverged slice a second time from the first re-solve. Outputs in
# results/cycler7-resolve/ (solution.json of each run; logs).
set -euo pipefail
cd "$(dirname "$0")"
cargo build --release --quiet --bin sailcycler
bin=../../target/release/sailcycler
sweep=results/cycler7-2030-2045/solutions
out=results/cycler7-resolve
work="$(mktemp -d)"
for s in 06:t0_20341231 13:t0_20411229; do
  n=${s%%:*}; k=${s#*:}
  python3 json2toml.py "$sweep/$k.json" > "$work/s$n.toml"
  "$bin" solve "$work/s$n.toml" --warm-start "$sweep/$k.json" --trials 2 --out "$out/out$n" \
    2>&1 | tee "$out/log$n.txt"
done
"$bin" solve "$work/s13.toml" --warm-start "$out/out13/solution.json" --trials 2 --out "$out/out13b" \
  2>&1 | tee "$out/log13b.txt"
