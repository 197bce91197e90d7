#!/usr/bin/env bash
# Fuzz smc's scenario path for a bounded time: run_fuzz.sh FUZZER SOURCE_DIR WORK_DIR SECONDS
# The corpus starts from cases/*.yaml and tests/fuzz/regressions/; findings
# (crash-*, timeout-*, leak-*, oom-*) are left in WORK_DIR/findings and fail the test:
# add each one to tests/fuzz/regressions/ once fixed.
set -euo pipefail
fuzzer=$1 src=$2 work=$3 seconds=$4
rm -rf "$work/corpus" "$work/findings"
mkdir -p "$work/corpus" "$work/findings"
cp "$src"/cases/*.yaml "$src"/tests/fuzz/regressions/* "$work/corpus/"
# -timeout: a single input taking more than 10 s is a hang finding
"$fuzzer" "$work/corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2560 -max_len=4096 \
  -dict="$src/tests/fuzz/scenario.dict" -artifact_prefix="$work/findings/" -print_final_stats=1 2>"$work/fuzz.log" || {
  tail -60 "$work/fuzz.log"
  echo "FAIL: the fuzzer found an input that crashes, aborts or hangs smc: $(ls "$work/findings")"
  exit 1
}
grep -E "stat::number_of_executed_units|cov:" "$work/fuzz.log" | tail -3
echo "PASS: fuzzing for ${seconds} s found nothing"
