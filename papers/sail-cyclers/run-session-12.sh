#!/usr/bin/env bash
# Twelfth session: the default S3 solar (9 × 13) and altaira (11 × 13) grids with the Newton
# minimum-β solve and every seed kind, started in the eleventh session (run-session-11.sh has
# the simple grid and S2 before them). Two shards share each results folder (cells of one
# anti-diagonal are independent; a cell waits for its neighbours' files); the unsharded run
# at the end of each grid finds every cell done and writes grid.csv, summary.json and the
# figures. Resumable: re-run the script after an interruption and finished cells are kept.
times=times-session-12.txt
source "$(dirname "$0")/lib.sh"
shards session/s3-solar-earth-mars-grid-newton.toml s3-solar-earth-mars-grid-newton 2
shards session/s3-altaira-eden-yavin-grid-newton.toml s3-altaira-eden-yavin-grid-newton 2
