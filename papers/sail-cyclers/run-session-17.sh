#!/usr/bin/env bash
# Seventeenth session (issue 10). Resumable: re-run after an interruption and finished cells
# are kept.
#   run-session-17.sh        the stop-over row a0_b7 … a0_b12 of the 32-trial default S3 simple
#                            grid, continued from the lower a0_b7 cycler the sixteenth session
#                            found (the grid's values there are too high; papers README)
#   run-session-17.sh grid   the whole 32-trial default grid in the stereographic steering
#                            coordinates, two shards (the fifteenth session's layout), then
#                            unsharded for grid.csv and the figures
times=times-session-17.txt
source "$(dirname "$0")/lib.sh"
if [[ "${1:-}" == grid ]]; then
  shards session/s3-simple-earth-mars-grid-32-stereographic.toml s3-simple-earth-mars-grid-32-stereographic 2
else
  run session/s3-simple-stopover-row-32-from-lower.toml s3-simple-stopover-row-32-from-lower
fi
