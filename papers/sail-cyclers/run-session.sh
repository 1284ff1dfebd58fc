#!/usr/bin/env bash
# Runs the reduced studies of the first session one after another (resumable: re-run it
# after an interruption). Usage: bash papers/sail-cyclers/run-session.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
# run a private copy: rebuilding the crate while a long study runs must not touch it
bin="$(mktemp -d)/sailcycler"
cp target/release/sailcycler "$bin"
for s in s1-earth s1-venus s1-eden s2-simple-earth-mars s3-simple-earth-mars; do
  /usr/bin/time -f "$s: %e s wall" "$bin" study "papers/sail-cyclers/configs/session/$s.toml" \
    --out "papers/sail-cyclers/results/$s"
done
