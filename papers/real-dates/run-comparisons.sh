#!/usr/bin/env bash
# The closure and separate-sail comparisons of papers/real-dates/README.md (≈ 45 min on 2 shared cores).
# Order: the open run first (default guesses and the continuation), then the closed run seeded
# by it, then the open run again from scratch with the closed solutions as seeds and candidates
# (every closed cycler is an open one, so open ≤ closed must hold cell by cell), then the
# closed run again from scratch seeded by those open solutions, then the
# separate sails seeded and bounded by the final one-sail run; then the comparison tables and
# figures. Resumable: a finished cell is kept (except the deliberate --fresh rerun).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet --bin sailcycler
bin=${SAILCYCLER_BIN:-target/release/sailcycler}
r=papers/real-dates/results
c=papers/real-dates/configs
run() { /usr/bin/time -a -o $r/times.txt -f "$1${2:+ ($2)}: %e s wall" $bin study $c/$1.toml --out $r/$1 --quiet ${2:+--$2}; }
run eme-open
run eme-closed
run eme-open fresh
run eme-closed fresh
run eme-sails-sum
$bin compare $r/eme-open $r/eme-closed --labels open,closed --out $r/compare-closure
$bin compare $r/eme-open $r/eme-sails-sum --labels "one sail,separate sails" --out $r/compare-sails
