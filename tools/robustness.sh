#!/usr/bin/env bash
# The robustness table of docs/robustness.md: 1000 admissible samples (seed 1)
# of every case with an uncertainty model, then the table from their
# summaries. Usage: tools/robustness.sh [SMC] [OUT] [SAMPLES]
set -euo pipefail
cd "$(dirname "$0")/.."
smc=${1:-build/default/smc}
out=${2:-out/robustness}
n=${3:-1000}
cases=(wmr-ch5-lemniscate-uncertain wmr-ch5-corner-uncertain wmr-ch5-experiment-uncertain cart-pole cstr
       ahs-platoon6 grf-interconnected3 ch8-platoon3 ch8-platoon3-eps0.01)
mkdir -p "$out"
for c in "${cases[@]}"; do
  if [ -f "$out/$c/summary.json" ]; then continue; fi
  if [ -d "$out/$c" ]; then resume=--resume; else resume=; fi
  /usr/bin/time -f "$c: %e s wall, %M kB max RSS" "$smc" sweep "$c" --samples "$n" --seed 1 --out "$out/$c" $resume \
    >"$out/$c.log" 2>&1 || { tail -3 "$out/$c.log"; exit 1; }
  tail -1 "$out/$c.log"
done
/usr/bin/python3 tools/robustness_table.py "$out" "${cases[@]}"
