#!/usr/bin/env bash
# Seventh session (resumes the sixth-session runs, cheapest studies first): the Newton minimum-β solve (IPOPT with the coloured finite-difference Hessian
# of the Lagrangian, now the default) on the coarse S3 grids and every S1 and S2 study, each cell
# also re-solved from its earlier answer. Resumable: re-run after an interruption and finished
# cells are kept. (s2-simple-earth-mars-lbfgs and s1-earth-lbfgs were run first in the session
# with the then-default quasi-Newton solve: configs session/*-lbfgs.toml.)
times=times-session-7.txt
source "$(dirname "$0")/lib.sh"
# S2 first (a few continuation levels each), then S1 Venus and Eden, then the S3 coarse grids
run session/s2-simple-earth-mars-newton.toml s2-simple-earth-mars-newton
run session/s2-solar-earth-mars-newton.toml s2-solar-earth-mars-newton
run session/s2-altaira-eden-yavin-newton.toml s2-altaira-eden-yavin-newton
run session/s1-venus-newton.toml s1-venus-newton
run session/s1-eden-newton.toml s1-eden-newton
run session/s3-simple-earth-mars-coarse-newton.toml s3-simple-earth-mars-coarse-newton
run session/s3-solar-earth-mars-coarse-newton.toml s3-solar-earth-mars-coarse-newton
run session/s3-altaira-eden-yavin-coarse-newton.toml s3-altaira-eden-yavin-coarse-newton
