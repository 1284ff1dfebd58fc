#!/usr/bin/env bash
# Fifth session: the S3 grids rerun with the converging solve and the ballistic / MIT seeds
# (issue "true minimum β"). Resumable: re-run after an interruption and finished cells are kept.
times=times-session-5.txt
source "$(dirname "$0")/lib.sh"
# the coarse 3 × 3 grids of the three systems first (the relaxed cells in < 1 h), then the
# default grids
run session/s3-simple-earth-mars-coarse-seeds.toml s3-simple-earth-mars-coarse-seeds
run session/s3-solar-earth-mars-coarse-seeds.toml s3-solar-earth-mars-coarse-seeds
run session/s3-altaira-eden-yavin-coarse-seeds.toml s3-altaira-eden-yavin-coarse-seeds
run session/s3-simple-earth-mars-seeds.toml s3-simple-earth-mars-seeds
run session/s3-solar-earth-mars-seeds.toml s3-solar-earth-mars-seeds
run session/s3-altaira-eden-yavin-seeds.toml s3-altaira-eden-yavin-seeds
