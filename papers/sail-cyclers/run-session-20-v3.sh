#!/usr/bin/env bash
# Twentieth session (issue 10): rows v∞(Earth) = 0–2 km/s of the 32-trial default S3 simple grid
# with Ipopt as before, the binary built for x86-64-v3 and with the session's allocation-free
# stereographic Hessian transform; cell by cell against results/s3-simple-earth-mars-grid-32-reuse
# (bit for bit expected) and its cell times. Two shards, then unsharded for grid.csv and the
# figures. Resumable: re-run after an interruption and finished cells are kept.
times=times-session-20.txt
target_cpu=x86-64-v3
source "$(dirname "$0")/lib.sh"
shards session/s3-simple-earth-mars-rows-0-2-v3.toml s3-simple-earth-mars-rows-0-2-v3 2
