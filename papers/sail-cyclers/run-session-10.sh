#!/usr/bin/env bash
# Tenth session: the Newton minimum-β solve with the exact Hessian of the Lagrangian (the
# default since the ninth session) resumes the S1 Venus grid (20 of 48 cells were solved with
# the coloured finite-difference Hessian), then S1 Eden.
times=times-session-10.txt
source "$(dirname "$0")/lib.sh"
run session/s1-venus-newton.toml s1-venus-newton
run session/s1-eden-newton.toml s1-eden-newton
