#!/usr/bin/env bash
# Thirteenth session: the solar relaxed corner (v∞ ≤ 8 / 12 km/s) solved from its MIT optimum
# with β free and capped at 0.0145 (above the best known 0.014272: the control), 0.014, 0.012,
# 0.010 and 0.008 (configs/beta-cap/*.toml, 2 trials each):
# each trial's line and the exit status go to results/beta-cap/<config>.log (a cap with no
# feasible trial exits non-zero: that is the finding, not a failure of the script), the
# solution of a feasible run to results/beta-cap/<config>/. CAPS="0.010" runs only that cap.
times=times-session-13.txt
source "$(dirname "$0")/lib.sh"
mkdir -p papers/sail-cyclers/results/beta-cap
for cap in ${CAPS:-free 0.0145 0.014 0.012 0.010 0.008}; do
  name=solar-8-12-cap-$cap
  log=papers/sail-cyclers/results/beta-cap/$name.log
  status=0
  /usr/bin/time -a -o "papers/sail-cyclers/results/$times" -f "beta-cap/$name: %e s wall" \
    "$bin" solve "papers/sail-cyclers/configs/beta-cap/$name.toml" \
    --out "papers/sail-cyclers/results/beta-cap/$name" > "$log" 2>&1 || status=$?
  echo "exit status $status" >> "$log"
done
# the MIT optimum these runs start from, with its impulses (where the impulsive optimum puts
# its Δv: docs of the thirteenth session in papers/sail-cyclers/README.md)
"$bin" mit papers/sail-cyclers/configs/beta-cap/solar-8-12-cap-free.toml --warm-start search \
  --out papers/sail-cyclers/results/beta-cap/mit-solar-8-12 -q
