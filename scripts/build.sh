#!/usr/bin/env bash
# Configure (once) and build a CMake preset: scripts/build.sh [default|asan]
set -euo pipefail
preset=${1:-default}
cd "$(dirname "$0")/.."
if [ ! -f "build/$preset/build.ninja" ]; then
  cmake --preset "$preset" >/dev/null
fi
cmake --build --preset "$preset"
