#!/usr/bin/env bash
# All tests: install what is missing, build, run the test suite (CTest +
# GoogleTest, the Cortex-M3 compile check), then again under
# AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh default
ctest --preset default
bash scripts/build.sh asan
ctest --preset asan
