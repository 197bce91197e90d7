#!/usr/bin/env bash
# The build enforces the layers: a header of one layer that includes a layer
# above it does not compile against its layer's include root
# (build/layers/LAYER, see CMakeLists.txt). check.sh CXX LAYER_ROOTS
set -uo pipefail
cxx=$1 roots=$2
flags=(-std=c++20 -isystem /usr/include/eigen3 -fsyntax-only -x c++)
try() {  # try LAYER HEADER -> exit status of compiling '#include HEADER' against LAYER's root
  echo "#include \"$2\"" | "$cxx" "${flags[@]}" -I"$roots/$1" - 2>/dev/null
}
fail=0
# allowed: each layer sees itself and the layers below
for pair in "core smc/core/types.hpp" "model smc/core/types.hpp" "control smc/model/unicycle.hpp" \
            "design smc/control/grf_smc.hpp" "sim smc/design/linear.hpp"; do
  set -- $pair
  try "$1" "$2" || { echo "FAIL: layer $1 cannot include $2"; fail=1; }
done
# forbidden: an include of a layer above
for pair in "core smc/model/unicycle.hpp" "model smc/control/grf_smc.hpp" "control smc/design/linear.hpp" \
            "control smc/sim/simulate.hpp" "design smc/sim/simulate.hpp"; do
  set -- $pair
  try "$1" "$2" && { echo "FAIL: layer $1 may include $2, a layer above it"; fail=1; }
done
[ $fail -eq 0 ] && echo "PASS: layers include only themselves and the layers below"
exit $fail
