#!/usr/bin/env bash
# Fifth session: the S3 grids rerun with the converging solve and the ballistic / MIT seeds
# (issue "true minimum β"). Resumable: re-run after an interruption and finished cells are kept.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet --bin sailcycler
dir="$(mktemp -d)"
cp target/release/sailcycler "$dir/"
run() { # config (relative to configs/) and results directory name
  /usr/bin/time -a -o papers/sail-cyclers/results/times-session-5.txt -f "$2: %e s wall" \
    "$dir/sailcycler" study "papers/sail-cyclers/configs/$1" --out "papers/sail-cyclers/results/$2" --quiet
}
# the coarse 3 × 3 grids of the three systems first (the relaxed cells in < 1 h), then the
# default grids
run session/s3-simple-earth-mars-coarse-seeds.toml s3-simple-earth-mars-coarse-seeds
run session/s3-solar-earth-mars-coarse-seeds.toml s3-solar-earth-mars-coarse-seeds
run session/s3-altaira-eden-yavin-coarse-seeds.toml s3-altaira-eden-yavin-coarse-seeds
run session/s3-simple-earth-mars-seeds.toml s3-simple-earth-mars-seeds
run session/s3-solar-earth-mars-seeds.toml s3-solar-earth-mars-seeds
run session/s3-altaira-eden-yavin-seeds.toml s3-altaira-eden-yavin-seeds
