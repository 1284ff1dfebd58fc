# Shared by the run-session-*.sh scripts (they set `times` and source this file): builds the
# release binary, copies it to a private folder (rebuilding the crate while a long study runs
# must not touch it) and defines `run CONFIG DIR`, the study of configs/CONFIG into
# results/DIR with its wall time appended to results/$times, and `shards CONFIG DIR N`, the
# same study in N shards sharing the folder, then unsharded to write grid.csv and figures.
# Studies resume: re-run a script after an interruption and finished cells are kept.
# A script may set, before sourcing: `features` (cargo features of the binary, e.g. "ripopt")
# and `target_cpu` (e.g. "x86-64-v3": built with `-C target-cpu=…` in target/cpu-<target_cpu>,
# so that the usual target folder is left alone).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
target_dir=target
if [ -n "${target_cpu:-}" ]; then
  target_dir="target/cpu-$target_cpu"
  export RUSTFLAGS="-C target-cpu=$target_cpu" CARGO_TARGET_DIR="$target_dir"
fi
cargo build --release --quiet --bin sailcycler ${features:+--features "$features"}
bin="$(mktemp -d)/sailcycler"
cp "$target_dir/release/sailcycler" "$bin"
run() { # config (relative to configs/) and results directory name
  /usr/bin/time -a -o "papers/sail-cyclers/results/$times" -f "$2: %e s wall" \
    "$bin" study "papers/sail-cyclers/configs/$1" --out "papers/sail-cyclers/results/$2" --quiet
}
shards() { # config, results directory name, number of shards
  for s in $(seq "$3"); do
    /usr/bin/time -a -o "papers/sail-cyclers/results/$times" -f "$2 shard $s/$3: %e s wall" \
      "$bin" study "papers/sail-cyclers/configs/$1" --out "papers/sail-cyclers/results/$2" \
      --shard "$s/$3" --quiet &
  done
  wait
  run "$1" "$2"
}
