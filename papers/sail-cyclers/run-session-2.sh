#!/usr/bin/env bash
# Second batch of the first session's studies (run after run-session.sh; resumable).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet --bin sailcycler --example multistart_timing
dir="$(mktemp -d)"
cp target/release/sailcycler target/release/examples/multistart_timing "$dir/"
for s in s2-solar-earth-mars s3-solar-earth-mars s2-altaira-eden-yavin s3-altaira-eden-yavin; do
  /usr/bin/time -f "$s: %e s wall" "$dir/sailcycler" study "papers/sail-cyclers/configs/session/$s.toml" \
    --out "papers/sail-cyclers/results/$s"
done
/usr/bin/time -f "multistart timing: %e s wall" "$dir/multistart_timing" \
  papers/sail-cyclers/configs/session/s2-simple-earth-mars.toml \
  papers/sail-cyclers/results/s2-simple-earth-mars/cells/p7.json \
  papers/sail-cyclers/results/multistart-timing.json
