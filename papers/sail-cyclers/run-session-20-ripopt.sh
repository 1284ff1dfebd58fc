#!/usr/bin/env bash
# Twentieth session (issue 10): the ripopt backend on rows v∞(Earth) = 0–2 km/s of the 32-trial
# default S3 simple grid (everything else as results/s3-simple-earth-mars-grid-32-default), two
# shards, then unsharded for grid.csv and the figures. Built for x86-64-v3: ripopt's sparse
# LDLᵀ (feral) calls its AVX2 kernels without enabling the target feature, so in a baseline
# x86-64 build every SIMD operation is an out-of-line call (benches/NLP.md, twentieth
# session). Resumable: re-run after an interruption and finished cells are kept.
times=times-session-20.txt
features=ripopt
target_cpu=x86-64-v3
source "$(dirname "$0")/lib.sh"
shards session/s3-simple-earth-mars-rows-0-2-ripopt.toml s3-simple-earth-mars-rows-0-2-ripopt 2
