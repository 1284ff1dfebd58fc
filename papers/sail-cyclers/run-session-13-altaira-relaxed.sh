#!/usr/bin/env bash
# Thirteenth session, beside the altaira default grid of run-session-13.sh: its relaxed corner
# with every seed kind (configs/session/s3-altaira-eden-yavin-relaxed.toml). Resumable like
# the other scripts.
times=times-session-13.txt
source "$(dirname "$0")/lib.sh"
run session/s3-altaira-eden-yavin-relaxed.toml s3-altaira-eden-yavin-relaxed
