#!/usr/bin/env bash
# Tenth session: the Newton minimum-β solve with the exact Hessian of the Lagrangian (the
# default since the ninth session) resumes the S1 Venus grid (20 of 48 cells were solved with
# the coloured finite-difference Hessian), then S1 Eden and the three coarse S3 grids.
times=times-session-10.txt
source "$(dirname "$0")/lib.sh"
run session/s1-venus-newton.toml s1-venus-newton
run session/s1-eden-newton.toml s1-eden-newton
# then the S3 simple coarse grid, from the two cells of -coarse-newton-first2 (copied in)
run session/s3-simple-earth-mars-coarse-newton.toml s3-simple-earth-mars-coarse-newton
run session/s3-solar-earth-mars-coarse-newton.toml s3-solar-earth-mars-coarse-newton
run session/s3-altaira-eden-yavin-coarse-newton.toml s3-altaira-eden-yavin-coarse-newton
# then the default S3 simple grid with the same solve (not reached in the tenth session)
run session/s3-simple-earth-mars-grid-newton.toml s3-simple-earth-mars-grid-newton
