#!/usr/bin/env bash
# The decentralisation compile-fail test: a law that reads another
# subsystem's state must be rejected by the compiler, for that reason; the
# same code reading only x_i must compile and run.
set -uo pipefail
src=$1; out=$2; cxx=${CXX:-c++}
mkdir -p "$out"
flags=(-std=c++20 -I"$src/include" -isystem /usr/include/eigen3 -fsyntax-only)
"$cxx" -std=c++20 -I"$src/include" -isystem /usr/include/eigen3 "$src/tests/compile_fail/local_law_compiles.cpp" -o "$out/ok" \
  && "$out/ok" || { echo "FAIL: the local law does not compile or run"; exit 1; }
msg=$("$cxx" "${flags[@]}" "$src/tests/compile_fail/reads_other_subsystem.cpp" 2>&1) && { echo "FAIL: a law reading x_j compiled"; exit 1; }
echo "$msg" | grep -q "decentralised: the law of subsystem i may read only" || { echo "FAIL: wrong error:"; echo "$msg" | head -20; exit 1; }
msg=$("$cxx" "${flags[@]}" "$src/tests/compile_fail/local_state_has_no_neighbours.cpp" 2>&1) && { echo "FAIL: LocalState gave a neighbour"; exit 1; }
echo "$msg" | grep -q "neighbour" || { echo "FAIL: wrong error:"; echo "$msg" | head -20; exit 1; }
echo "PASS: reading another subsystem's state in a decentralised law is a compile error"
