#!/usr/bin/env bash
# Eighteenth session (issue 10): the 32-trial default S3 simple grid with the new defaults
# (stereographic steering coordinates, box |p|, |q| <= 1.5), two shards (the fifteenth and
# seventeenth sessions' layout), then unsharded for grid.csv and the figures. Resumable:
# re-run after an interruption and finished cells are kept.
times=times-session-18.txt
source "$(dirname "$0")/lib.sh"
shards session/s3-simple-earth-mars-grid-32-default.toml s3-simple-earth-mars-grid-32-default 2
