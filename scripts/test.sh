#!/usr/bin/env bash
# All tests: install what is missing, build, run the test suite (CTest +
# GoogleTest, the Cortex-M3 compile check), then again under
# AddressSanitizer + UndefinedBehaviorSanitizer, then the libFuzzer harness
# for about 60 s (preset fuzz, clang).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh default
ctest --preset default
bash scripts/build.sh asan
ctest --preset asan
bash scripts/build.sh fuzz smc_fuzz
ctest --preset fuzz
