#!/usr/bin/env bash
# Sixteenth session (issue 10), the stop-over cells of the 32-trial default S3 simple grid
# (results/s3-simple-earth-mars-grid-32), each study a closed part of its continuation and
# compared cell by cell with it. Resumable: re-run after an interruption and finished cells
# are kept.
#   run-session-16.sh          the row v∞(Earth) ≤ 0 with the feasible-first screen alone
#   run-session-16.sh clock    the row and the column v∞(Mars) ≤ 0 with the clock weight
#                              floor 1e-4 as well, the two side by side (2 × 2 trial processes
#                              on 2 cores, the load of the fifteenth session's two shards);
#                              stopped after 5 cells in the session (papers README)
times=times-session-16.txt
source "$(dirname "$0")/lib.sh"
if [[ "${1:-}" == clock ]]; then
  run session/s3-simple-stopover-row-32-clock.toml s3-simple-stopover-row-32-clock &
  run session/s3-simple-stopover-column-32-clock.toml s3-simple-stopover-column-32-clock &
  wait
else
  run session/s3-simple-stopover-row-32-feasible-first.toml s3-simple-stopover-row-32-feasible-first
fi
