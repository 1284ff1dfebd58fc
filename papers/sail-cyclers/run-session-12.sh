#!/usr/bin/env bash
# Twelfth session: the default S3 solar (9 × 13) and altaira (11 × 13) grids with the Newton
# minimum-β solve and every seed kind, started in the eleventh session (run-session-11.sh has
# the simple grid and S2 before them). Two shards share each results folder (cells of one
# anti-diagonal are independent; a cell waits for its neighbours' files); the unsharded run
# at the end of each grid finds every cell done and writes grid.csv, summary.json and the
# figures. Resumable: re-run the script after an interruption and finished cells are kept.
times=times-session-12.txt
source "$(dirname "$0")/lib.sh"
shards() { # config, results directory name, number of shards
  for s in $(seq "$3"); do
    /usr/bin/time -a -o "papers/sail-cyclers/results/$times" -f "$2 shard $s/$3: %e s wall" \
      "$bin" study "papers/sail-cyclers/configs/$1" --out "papers/sail-cyclers/results/$2" \
      --shard "$s/$3" --quiet &
  done
  wait
  run "$1" "$2"
}
shards session/s3-solar-earth-mars-grid-newton.toml s3-solar-earth-mars-grid-newton 2
shards session/s3-altaira-eden-yavin-grid-newton.toml s3-altaira-eden-yavin-grid-newton 2
