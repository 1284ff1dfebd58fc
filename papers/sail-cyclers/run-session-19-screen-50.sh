#!/usr/bin/env bash
# Nineteenth session (issue 10): a cheaper screen measured on rows v∞(Earth) = 0–2 km/s of the
# 32-trial default S3 simple grid (screen cap 50 instead of 100 iterations, everything else as
# results/s3-simple-earth-mars-grid-32-default), two shards, then unsharded for grid.csv and
# the figures. Resumable: re-run after an interruption and finished cells are kept.
times=times-session-19.txt
source "$(dirname "$0")/lib.sh"
shards session/s3-simple-earth-mars-rows-0-2-screen-50.toml s3-simple-earth-mars-rows-0-2-screen-50 2
