#!/usr/bin/env bash
# Fourteenth session: finish the default S3 altaira (11 × 13) Newton grid begun in the twelfth
# session (run-session-12.sh, continued by run-session-13.sh). Two shards share the results folder;
# the unsharded run at the end finds every cell done and writes grid.csv, summary.json and the
# figures. Resumable: re-run the script after an interruption and finished cells are kept.
times=times-session-14.txt
source "$(dirname "$0")/lib.sh"
shards session/s3-altaira-eden-yavin-grid-newton.toml s3-altaira-eden-yavin-grid-newton 2
