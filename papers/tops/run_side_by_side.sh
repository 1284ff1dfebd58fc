#!/usr/bin/env bash
# The TOPS solar-sail problems P0–P5 solved by sailcycler and by pykep 3.0.1 + pygmo's
# IPOPT on this machine in one run, the same random starts per problem for both tools.
#
#   bash papers/tops/run_side_by_side.sh [TRIALS] [MAX_ITER]      # from the repository root
#
# Writes papers/tops/results/{ours-exact,ours-lbfgs}/ (one report per problem and
# summary.json), papers/tops/results/pykep.json and papers/tops/results/table.md.
set -euo pipefail
trials="${1:-10}"
max_iter="${2:-500}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
venv=benches/.venv
py="$venv/bin/python"
if [[ ! -x "$py" ]]; then
    "${PYTHON311:-python3.11}" -m venv "$venv"
fi
"$venv/bin/pip" show pykep 2>/dev/null | grep -q '^Version: 3\.0\.1$' || "$venv/bin/pip" install --quiet "pykep==3.0.1" numpy
"$venv/bin/pip" show pygmo >/dev/null 2>&1 || "$venv/bin/pip" install --quiet "pygmo==2.20.0"
# the 3.0.1 wheel ships without pykep/trajopt/gym/tops/*.json: install the solar-sail data
# from papers/tops/data and empty placeholders for the other three (not used here)
site="$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
tops="$site/pykep/trajopt/gym/tops"
mkdir -p "$tops"
cp papers/tops/data/_tops_ss.json "$tops/_tops_ss.json"
for f in _tops_cr3bp _tops_twobody _tops_mee; do
    [[ -f "$tops/$f.json" ]] || echo '{}' > "$tops/$f.json"
done
cargo build --release --quiet
# a copy of the binary, so that a rebuild during the run does not change the tool
bin="$(mktemp -d)/sailcycler"
cp target/release/sailcycler "$bin"
out=papers/tops/results
mkdir -p "$out"
for h in exact lbfgs; do
    nice "$bin" tops all --trials "$trials" --max-iter "$max_iter" \
        --hessian "$h" --out "$out/ours-$h" | tee "$out/ours-$h.md"
done
nice "$py" papers/tops/pykep_tops.py --trials "$trials" --max-iter "$max_iter" \
    --out "$out/pykep.json" | tee "$out/pykep.md"
"$py" papers/tops/make_table.py "$out" > "$out/table.md"
cat "$out/table.md"
