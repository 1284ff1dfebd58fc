#!/usr/bin/env bash
# Sixteenth session (issue 10): the default S3 simple (9 × 13) grid with 32 trials per cell
# as in run-session-15-32.sh, with the feasible-first screen and the clock weight floor, from
# an empty folder with one binary, two shards sharing the folder; the unsharded run at the end
# finds every cell done and writes grid.csv, summary.json and the figures. Resumable: re-run
# the script after an interruption and finished cells are kept.
times=times-session-16.txt
source "$(dirname "$0")/lib.sh"
shards session/s3-simple-earth-mars-grid-32-clock.toml s3-simple-earth-mars-grid-32-clock 2
