#!/usr/bin/env bash
# Configure (once) and build a CMake preset: scripts/build.sh [default|sanitize] [TARGET...]
set -euo pipefail
preset=${1:-default}
shift || true
cd "$(dirname "$0")/.."
# configure when there is no build yet, or when the presets changed since
if [ ! -f "build/$preset/build.ninja" ] || [ CMakePresets.json -nt "build/$preset/CMakeCache.txt" ]; then
  cmake --preset "$preset" >/dev/null
fi
if [ $# -gt 0 ]; then
  cmake --build --preset "$preset" --target "$@"
else
  cmake --build --preset "$preset"
fi
