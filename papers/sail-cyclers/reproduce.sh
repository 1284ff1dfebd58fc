#!/usr/bin/env bash
# Regenerate a canonical results folder from its configuration and print how the new run
# differs from the committed one.
#
#   papers/sail-cyclers/reproduce.sh STUDY|all [--jobs N] [--out DIR]
#
# STUDY is a canonical study name or a unique prefix of one (s3-simple = s3-simple-earth-mars):
#   s1-earth s1-venus s1-eden                     S1 self-cycler grids
#   s2-simple-earth-mars s2-solar-earth-mars s2-altaira-eden-yavin   S2 stop-over extensions
#   s3-simple-earth-mars s3-solar-earth-mars s3-altaira-eden-yavin   S3 v∞ continuation grids
#   s4-mit                                         S4 multi-impulse comparator
#   s5-aldrin                                      S5 ballistic Aldrin-type reference and
#                                                  the Lambert chain searches of the S3 chains
#   real-dates                                     the real-date sweeps and comparisons
#                                                  (papers/real-dates)
# A grid study is run as N shards sharing the output folder (--jobs N, default 1; the
# results do not depend on N), then unsharded to write grid.csv, summary.json and the
# figures, then audited with `sailcycler audit --update` (every stored optimum re-solved
# from itself; a cell that falls is replaced by its re-solved point; continuation grids with
# `--carry`, which first gives a cell a tighter neighbour's lower point): exactly how the
# committed folder was made. The new folder goes to DIR/STUDY (default
# target/reproduce/STUDY). The comparison lists every cell whose reported objective or
# decision vector differs, ignoring wall times; the exit status is 1 when any does.
#
# Time on the 2-core machine (2 vCPU, 24 GiB), --jobs 2: README.md of this folder.
set -euo pipefail
script="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/$(basename "${BASH_SOURCE[0]}")"
root="$(cd "$(dirname "$script")/../.." && pwd)"
cd "$root"

grids=(s1-earth s1-venus s1-eden s2-simple-earth-mars s2-solar-earth-mars
  s2-altaira-eden-yavin s3-simple-earth-mars s3-solar-earth-mars s3-altaira-eden-yavin)
others=(s4-mit s5-aldrin real-dates)
real_dates=(aldrin-2000-2007 eme-2030-2045 cycler7-2030-2045 eme-open eme-closed eme-sails-sum)

usage() {
  sed -n '2,25p' "$script" | sed 's/^# \{0,1\}//'
  exit "${1:-0}"
}

study=""
jobs=1
out_root="target/reproduce"
while [ $# -gt 0 ]; do
  case "$1" in
    -h | --help) usage 0 ;;
    --jobs) jobs="${2:?--jobs needs a number}"; shift 2 ;;
    --jobs=*) jobs="${1#--jobs=}"; shift ;;
    --out) out_root="${2:?--out needs a folder}"; shift 2 ;;
    --out=*) out_root="${1#--out=}"; shift ;;
    -*) echo "error: unknown option $1 (see --help)" >&2; exit 2 ;;
    *)
      [ -z "$study" ] || { echo "error: one STUDY (or all), got '$study' and '$1'" >&2; exit 2; }
      study="$1"; shift ;;
  esac
done
[ -n "$study" ] || usage 2
if ! [[ "$jobs" =~ ^[1-9][0-9]*$ ]] || [ "$jobs" -gt 64 ]; then
  echo "error: --jobs = '$jobs': allowed 1 ..= 64" >&2
  exit 2
fi

resolve() { # a study name or unique prefix -> the canonical name
  local hits=()
  for s in "${grids[@]}" "${others[@]}"; do
    [[ "$s" == "$1"* ]] && hits+=("$s")
  done
  for s in "${hits[@]}"; do [ "$s" = "$1" ] && { echo "$s"; return; }; done
  if [ ${#hits[@]} -ne 1 ]; then
    echo "error: STUDY = '$1': allowed one of ${grids[*]} ${others[*]} all (or a unique prefix)" >&2
    exit 2
  fi
  echo "${hits[0]}"
}

# TARGET_CPU=x86-64-v3 builds for the CPU (same results bit for bit, docs/nlp.md) in its own
# target folder; it is recorded in each manifest.json
target_dir=target
if [ -n "${TARGET_CPU:-}" ]; then
  target_dir="target/cpu-$TARGET_CPU"
  export RUSTFLAGS="-C target-cpu=$TARGET_CPU" CARGO_TARGET_DIR="$target_dir"
fi
cargo build --release --quiet --bin sailcycler
commit="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet HEAD -- src Cargo.toml Cargo.lock 2>/dev/null || echo +changes)"
bin="$(mktemp -d)/sailcycler"
cp "$target_dir/release/sailcycler" "$bin" # a rebuild during a long run must not touch it

# run_grid CONFIG COMMITTED OUT: the study in $jobs shards, unsharded, audited, compared
run_grid() {
  local config="$1" committed="$2" out="$3"
  rm -rf "$out"
  mkdir -p "$out"
  local started=$SECONDS
  if [ "$jobs" -gt 1 ]; then
    for s in $(seq "$jobs"); do
      "$bin" study "$config" --out "$out" --shard "$s/$jobs" --quiet --no-figures &
    done
    wait
  fi
  "$bin" study "$config" --out "$out" --quiet
  local studied=$((SECONDS - started))
  # audit: a continuation grid with --carry (cells in dependency order, each first given a
  # tighter neighbour's lower point: one pass leaves it audited and monotone), the others
  # with --update
  local mode=--update
  grep -q '^kind = "continuation"' "$config" && mode=--carry
  "$bin" audit "$out" "$mode" --jobs "$jobs" --quiet || true
  local audited=$((SECONDS - started - studied))
  python3 papers/sail-cyclers/manifest.py "$out" --config "$config" --commit "$commit" \
    --cores "$jobs" --step "sailcycler study $config (--jobs $jobs)=$studied" \
    --step "sailcycler audit $mode --jobs $jobs=$audited"
  echo "$(basename "$out"): $((SECONDS - started)) s wall with --jobs $jobs"
  python3 papers/sail-cyclers/diff_cells.py "$committed" "$out" || rc=1
}

reproduce() {
  local s="$1" out="$out_root/$1"
  case "$s" in
    s4-mit)
      mkdir -p "$out"
      "$bin" mit papers/sail-cyclers/configs/s4-mit.toml --out "$out" --quiet
      python3 papers/sail-cyclers/diff_cells.py --json papers/sail-cyclers/results/s4-mit/solution.json "$out/solution.json" || rc=1
      ;;
    s5-aldrin)
      mkdir -p "$out"
      "$bin" ballistic --out "$out"
      python3 papers/sail-cyclers/diff_cells.py --json papers/sail-cyclers/results/s5-aldrin/ballistic.json "$out/ballistic.json" || rc=1
      for c in papers/sail-cyclers/configs/s5-chain-search/*.toml; do
        local n
        n="$(basename "$c" .toml)"
        "$bin" ballistic "$c" --out "$out/chain-search/$n" > /dev/null
        python3 papers/sail-cyclers/diff_cells.py --json \
          "papers/sail-cyclers/results/s5-aldrin/chain-search/$n/seeds.json" "$out/chain-search/$n/seeds.json" || rc=1
      done
      ;;
    real-dates)
      for r in "${real_dates[@]}"; do
        run_grid "papers/real-dates/configs/$r.toml" "papers/real-dates/results/$r" "$out/$r"
      done
      ;;
    *)
      run_grid "papers/sail-cyclers/configs/$s.toml" "papers/sail-cyclers/results/$s" "$out"
      ;;
  esac
}

rc=0
if [ "$study" = all ]; then
  for s in "${grids[@]}" "${others[@]}"; do reproduce "$s"; done
else
  name="$(resolve "$study")" || exit 2
  reproduce "$name"
fi
exit $rc
