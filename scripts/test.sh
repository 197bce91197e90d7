#!/usr/bin/env bash
# All tests: install what is missing, build, run the test suite (CTest +
# GoogleTest, the Cortex-M3 compile check and firmware replays in QEMU), then
# build once more with clang-14 under AddressSanitizer +
# UndefinedBehaviorSanitizer (preset sanitize) and run the same suite there,
# together with about 60 s of libFuzzer on the scenario path (the harness
# shares that build's objects).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh default
ctest --preset default
bash scripts/build.sh sanitize
ctest --preset sanitize
