#!/usr/bin/env bash
# Second session: the default grids of docs/studies.md (S3 9 × 13 / 11 × 13 with 2 trials per cell,
# S1 6 × 8 with a neighbour warm start + 1 default guess per cell), and the S2 simple
# Earth–Mars extension with the default 32 trials.
# Resumable: re-run after an interruption and finished cells are kept.
times=times-session-4.txt
source "$(dirname "$0")/lib.sh"
run session/s3-simple-earth-mars-grid.toml s3-simple-earth-mars-grid
run session/s3-solar-earth-mars-grid.toml s3-solar-earth-mars-grid
run session/s1-earth-grid.toml s1-earth-grid
run s2-simple-earth-mars.toml s2-simple-earth-mars-32
run session/s1-venus-grid.toml s1-venus-grid
run session/s1-eden-grid.toml s1-eden-grid
run session/s3-altaira-eden-yavin-grid.toml s3-altaira-eden-yavin-grid
