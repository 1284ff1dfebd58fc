#!/usr/bin/env bash
# Fifteenth session (issue 10): the default S3 simple (9 × 13) grid with 32 trials per cell,
# screened to 8 full solves with the stale-batch stop, end to end with one binary (the
# fourteenth session's 5 cells were removed first, so the wall time is one run's). Two
# shards share the results folder; the unsharded run at the end finds every cell done and
# writes grid.csv, summary.json and the figures. Resumable: re-run the script after an interruption and finished cells are kept.
times=times-session-15.txt
source "$(dirname "$0")/lib.sh"
shards session/s3-simple-earth-mars-grid-32.toml s3-simple-earth-mars-grid-32 2
