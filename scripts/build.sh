#!/usr/bin/env bash
# Configure (once) and build a CMake preset: scripts/build.sh [default|asan] [TARGET...]
set -euo pipefail
preset=${1:-default}
shift || true
cd "$(dirname "$0")/.."
if [ ! -f "build/$preset/build.ninja" ]; then
  cmake --preset "$preset" >/dev/null
fi
if [ $# -gt 0 ]; then
  cmake --build --preset "$preset" --target "$@"
else
  cmake --build --preset "$preset"
fi
