#!/usr/bin/env bash
# Thirteenth session, beside the altaira grid of run-session-13.sh: the relaxed corner of the
# solar grid with every seed kind (configs/session/s3-solar-earth-mars-relaxed.toml), to settle
# whether a solar sail cycler below the coarse grid's β = 0.014272 exists near the MIT family.
# Resumable like the other scripts.
times=times-session-13.txt
source "$(dirname "$0")/lib.sh"
run session/s3-solar-earth-mars-relaxed.toml s3-solar-earth-mars-relaxed
