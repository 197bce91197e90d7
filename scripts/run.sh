#!/usr/bin/env bash
# The main job: install what is missing, build, and run the default case
# (`smc run`, into ./out/). Arguments are passed to `smc run`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh default smc smc_python >/dev/null  # the tool and the Python module
exec ./build/default/smc run "$@"
