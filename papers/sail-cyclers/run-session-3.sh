#!/usr/bin/env bash
# Third batch of the first session: the reduced S3 grid with fresh default-guess trials.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet --bin sailcycler
dir="$(mktemp -d)"
cp target/release/sailcycler "$dir/"
s=s3-simple-earth-mars-fresh
/usr/bin/time -f "$s: %e s wall" "$dir/sailcycler" study "papers/sail-cyclers/configs/session/$s.toml" \
  --out "papers/sail-cyclers/results/$s"
s=s3-solar-earth-mars-fresh
/usr/bin/time -f "$s: %e s wall" "$dir/sailcycler" study "papers/sail-cyclers/configs/session/$s.toml" \
  --out "papers/sail-cyclers/results/$s"
