#!/usr/bin/env bash
# The Slurm test, on the one-node cluster of .ci/slurm/setup.sh (run that first):
#
#  1. continuation.toml (cells that wait for other slices' cells) in one process into A, and
#     with `sailcycler slurm --slices 3` into B; once B's merge job has finished, B equals A;
#  2. rows.toml (independent slices) in one process into A2, and with `sailcycler slurm
#     --slices 3` into C with slice 2 cancelled before it starts (the jobs are submitted
#     held, task 2 cancelled, the rest released): the merge job is cancelled by Slurm
#     (afterok can no longer hold), `sailcycler status C` reports slice 2 missing and exits
#     3; the same command again submits only slice 2 and the merge; then C equals A2.
#
# "Equals" is `diff -r` over cells/, solutions/, grid.csv, summary.json and study.toml after
# .ci/slurm/normalise.py has removed the fields that carry wall times (`wall_time_s` and `core_seconds` of each
# cell and trial, grid.csv's timing columns, summary.json's totals), which
# differ between any two runs; everything else, β, every trial and decision vector
# included, must be byte for byte the same.
#
#   bash .ci/slurm/test.sh      # from anywhere; builds target/release/sailcycler first
#   SAILCYCLER_BIN=/path/to/sailcycler bash .ci/slurm/test.sh   # that binary, no build
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
root=$PWD
bin=${SAILCYCLER_BIN:-}
if [[ -z $bin ]]; then
    cargo build --release --bin sailcycler --quiet
    bin=$root/target/release/sailcycler
fi
here=$root/.ci/slurm
work=$(mktemp -d /tmp/sailcycler-slurm.XXXXXX)
passed=0
started=$SECONDS
note() { echo "slurm test [$((SECONDS - started)) s]: $*"; }
fail() {
    echo "slurm test FAILED: $*" >&2
    squeue >&2 || true
    for f in "$work"/*/slurm/logs/*; do
        [[ -f $f ]] && { echo "--- $f" >&2; cat "$f" >&2; }
    done
    echo "slurm: $passed passed, 1 failed"
    exit 1
}

# the latest submission's array and merge job ids from DIR/slurm/jobs.json
job_id() { # DIR array_job|merge_job
    python3 -c 'import json, sys
s = json.load(open(sys.argv[1] + "/slurm/jobs.json"))["submissions"][-1][sys.argv[2]]
print(s or "")' "$1" "$2"
}

# the states of job $1 (every task of an array), one a line
states() {
    scontrol show job -o "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 || true
}

# wait (at most $2 s) until no task of job $1 is queued or running; print its last states
wait_job() {
    local id=$1 limit=$2 t0=$SECONDS s
    while ((SECONDS - t0 < limit)); do
        s=$(states "$id")
        if ! grep -qE 'PENDING|RUNNING|CONFIGURING|COMPLETING|SUSPENDED|REQUEUE' <<<"$s"; then
            echo "$s" | sort -u | tr '\n' ' '
            return 0
        fi
        sleep 2
    done
    fail "job $id still queued or running after $limit s: $(states "$id" | tr '\n' ' ')"
}

same() { # REFERENCE RESULT
    rm -rf "$work/n1" "$work/n2"
    python3 "$here/normalise.py" "$1" "$work/n1"
    python3 "$here/normalise.py" "$2" "$work/n2"
    diff -r "$work/n1" "$work/n2" || fail "$2 differs from $1 (wall times removed)"
}

sinfo -h -N -o '%T' | grep -qE 'idle|mixed|allocated' || fail "no idle Slurm node (run .ci/slurm/setup.sh)"

# 1. cells waiting for other slices' cells, in one shared folder
note "continuation study in one process"
"$bin" study "$here/continuation.toml" --out "$work/A" --quiet --no-figures
note "continuation study as 3 slices on Slurm"
"$bin" slurm "$here/continuation.toml" --out "$work/B" --slices 3 --time 10
merge=$(job_id "$work/B" merge_job)
end=$(wait_job "$merge" 240)
[[ $end == "COMPLETED " ]] || fail "merge job $merge of B ended $end"
"$bin" status "$work/B" || fail "status B after the merge"
[[ -f $work/B/figures/beta_heatmap.png ]] || fail "the merge job drew no figures"
same "$work/A" "$work/B"
passed=$((passed + 1))
note "B equals A"

# 2. a cancelled slice, its status, the re-submission of that slice alone
note "rows study in one process"
"$bin" study "$here/rows.toml" --out "$work/A2" --quiet --no-figures
note "rows study as 3 slices on Slurm, slice 2 cancelled"
"$bin" slurm "$here/rows.toml" --out "$work/C" --slices 3 --time 10 --extra-sbatch=--hold
array=$(job_id "$work/C" array_job)
merge=$(job_id "$work/C" merge_job)
scancel "${array}_2"
scontrol release "$array" "$merge"
end=$(wait_job "$array" 180)
note "array $array ended: $end"
end=$(wait_job "$merge" 120)
[[ $end == "CANCELLED " ]] || fail "merge job $merge of C ended $end, not CANCELLED (a slice was cancelled)"
set +e
"$bin" status "$work/C" | tee "$work/status-C.txt"
code=${PIPESTATUS[0]}
set -e
[[ $code -eq 3 ]] || fail "status C exited $code, not 3 (incomplete)"
grep -q 'slice 2/3: 0 of 2 done, missing' "$work/status-C.txt" || fail "status C does not name slice 2"
grep -q 'slice 1/3: 2 of 2 done$' "$work/status-C.txt" || fail "status C: slice 1 not done"
passed=$((passed + 1))
note "re-submitting C"
"$bin" slurm "$here/rows.toml" --out "$work/C" --slices 3 --time 10 | tee "$work/resubmit-C.txt"
grep -q 'slices with missing cells: 2$' "$work/resubmit-C.txt" || fail "the re-submission is not slice 2 alone"
grep -q '^#SBATCH --array=2$' "$work/C/slurm/array.sbatch" || fail "array.sbatch of the re-submission"
merge=$(job_id "$work/C" merge_job)
end=$(wait_job "$merge" 240)
[[ $end == "COMPLETED " ]] || fail "merge job $merge of the re-submitted C ended $end"
"$bin" status "$work/C" || fail "status C after the re-submission"
same "$work/A2" "$work/C"
passed=$((passed + 1))
note "C equals A2"

# nothing missing: a third submission submits only the merge job
"$bin" slurm "$here/rows.toml" --out "$work/C" --slices 3 --time 10 | tee "$work/again-C.txt"
grep -q 'every cell is done: no slice submitted, only the merge job' "$work/again-C.txt" || fail "a complete folder still submitted slices"
merge=$(job_id "$work/C" merge_job)
end=$(wait_job "$merge" 120)
[[ $end == "COMPLETED " ]] || fail "the merge-only job $merge ended $end"
same "$work/A2" "$work/C"
passed=$((passed + 1))
rm -rf "$work"
note "done"
echo "slurm: $passed passed, 0 failed"
