#!/usr/bin/env bash
# Nineteenth session (issue 10): the 32-trial default S3 simple grid again, with kept trials
# taking over their screening solves (the same IPOPT runs: every cell must equal
# results/s3-simple-earth-mars-grid-32-default bit for bit), two shards as in the eighteenth
# session, then unsharded for grid.csv and the figures. Resumable: re-run after an
# interruption and finished cells are kept.
times=times-session-19.txt
source "$(dirname "$0")/lib.sh"
shards session/s3-simple-earth-mars-grid-32-reuse.toml s3-simple-earth-mars-grid-32-reuse 2
