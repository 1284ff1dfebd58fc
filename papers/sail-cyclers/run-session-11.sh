#!/usr/bin/env bash
# Eleventh session: the default S3 simple grid (9 × 13) with the Newton minimum-β solve (exact
# Hessian) and every seed kind, queued at the end of the tenth session. Two shards share the
# results folder (cells of one anti-diagonal are independent; a cell waits for its neighbours'
# files), so the second core is not idle while one cell's last trial runs; the unsharded run
# at the end finds every cell done and writes grid.csv, summary.json and the figures.
# Resumable: re-run the script after an interruption and the finished cells are kept.
times=times-session-11.txt
source "$(dirname "$0")/lib.sh"
shards session/s3-simple-earth-mars-grid-newton.toml s3-simple-earth-mars-grid-newton 2
# then S2 (the simple p7 cell, solar and altaira; cells depend on each other in turn, so one
# shard) and the default solar and altaira grids with the same solve (each ~6–7 h on 2 cores)
run session/s2-simple-earth-mars-newton.toml s2-simple-earth-mars-newton
run session/s2-solar-earth-mars-newton.toml s2-solar-earth-mars-newton
run session/s2-altaira-eden-yavin-newton.toml s2-altaira-eden-yavin-newton
shards session/s3-solar-earth-mars-grid-newton.toml s3-solar-earth-mars-grid-newton 2
shards session/s3-altaira-eden-yavin-grid-newton.toml s3-altaira-eden-yavin-grid-newton 2
