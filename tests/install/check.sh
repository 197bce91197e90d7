#!/usr/bin/env bash
# The CMake package as a user meets it: install this build into a fresh
# prefix, then configure, build and run the out-of-tree example
# examples/pendulum against that prefix alone (find_package(smc)), and run
# the installed smc tool.
#   check.sh SOURCE_DIR BUILD_DIR WORK_DIR CXX BUILD_TYPE CXX_FLAGS LINKER_FLAGS
set -euo pipefail
src=$1 build=$2 work=$3 cxx=$4 type=$5 cxxflags=$6 ldflags=$7
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/lib/cmake/smc/smcConfig.cmake"
test -f "$work/prefix/include/smc/design/linear.hpp"
"$work/prefix/bin/smc" list > /dev/null
cmake -S "$src/examples/pendulum" -B "$work/example" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE="$type" -DCMAKE_CXX_FLAGS="$cxxflags" \
  -DCMAKE_EXE_LINKER_FLAGS="$ldflags" > "$work/configure.log"
# the example sees the installed headers only, never this source tree
if grep -q -- "-I$src" "$work/example/build.ninja"; then
  echo "FAIL: the example's build includes the source tree" >&2
  exit 1
fi
cmake --build "$work/example" > "$work/build.log"
"$work/example/pendulum" "$work/pendulum.csv"
test "$(head -1 "$work/pendulum.csv")" = "t,theta,omega,s,u"
# the installed Python module, where Debian's python3 looks under a prefix
mod=$(ls "$work"/prefix/lib/python3*/dist-packages/smc.*.so 2>/dev/null || true)
if [ -n "$mod" ]; then
  PYTHONPATH=$(dirname "$mod") /usr/bin/python3 -c "import smc; assert smc.cases(); print('python module:', smc.__file__)"
fi
echo "PASS: installed package, out-of-tree example"
