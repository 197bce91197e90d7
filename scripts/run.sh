#!/usr/bin/env bash
# The main job: install what is missing, build the smc command (only what
# `smc run` needs: the Python module is `scripts/build.sh default smc_python`,
# and scripts/test.sh builds everything), and run the default case
# (`smc run`, into ./out/). Arguments are passed to `smc run`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh default smc >/dev/null
exec ./build/default/smc run "$@"
