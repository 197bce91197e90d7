#!/usr/bin/env bash
# Bare-metal compile check: the core layer and the chapter-4 controller with
# arm-none-eabi-g++ for a Cortex-M3, no exceptions, no RTTI; then the object
# must reference no heap allocation and no exception machinery.
set -euo pipefail
src_dir=$1; out_dir=$2
CXX=${ARM_CXX:-arm-none-eabi-g++}
NM=${ARM_NM:-arm-none-eabi-nm}
command -v "$CXX" >/dev/null || { echo "FAIL: $CXX not found (scripts/setup.sh installs gcc-arm-none-eabi)"; exit 1; }
mkdir -p "$out_dir"
obj="$out_dir/firmware_check.o"
"$CXX" -std=c++20 -mcpu=cortex-m3 -mthumb -fno-exceptions -fno-rtti -O2 \
  -Wall -Wextra -Werror -DEIGEN_NO_MALLOC -DNDEBUG \
  -I"$src_dir/include" -isystem /usr/include/eigen3 \
  -c "$src_dir/tests/baremetal/firmware_check.cpp" -o "$obj"
undef=$("$NM" -u -C "$obj" || true)
echo "undefined symbols of the Cortex-M3 object:"; echo "$undef" | sed 's/^/  /'
bad=$(echo "$undef" | grep -E 'operator new|operator delete|malloc|calloc|realloc|free\b|__cxa_throw|__cxa_allocate_exception|__gxx_personality|printf|puts|fwrite' || true)
if [ -n "$bad" ]; then echo "FAIL: the firmware object needs heap, exceptions or I/O:"; echo "$bad"; exit 1; fi
for sym in smc_control_step smc_di_step smc_jacobian smc_plant_step smc_ch8_step; do
  "$NM" -C "$obj" | grep -q " T $sym" || { echo "FAIL: $sym not defined"; exit 1; }
done
echo "PASS: core + chapter-4 controller + chapter-6 plants and domains + chapter-8 law build for cortex-m3 without heap, exceptions or I/O"
