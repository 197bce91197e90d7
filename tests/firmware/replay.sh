#!/usr/bin/env bash
# Host-in-the-loop replay of a case's law on a Cortex-M3 in QEMU (docs/firmware.md):
#   1. the host runs the case sampled and records its controller tape;
#   2. `smc export` writes the firmware project; it is built with
#      arm-none-eabi-gcc in the given precision (and once with the board hooks);
#   3. QEMU's lm3s6965evb runs the image on the tape (semihosting, -icount);
#   4. tools/compare_tape.py compares every output with the host's: bit for bit
#      (double) or within the tolerance (float), and reports the cost.
# usage: replay.sh SMC SRC_DIR WORK_DIR CASE double|float [--set KEY=VALUE...] [compare options...]
#   (--set: overrides of the host run and of the export, e.g. a sample time)
set -euo pipefail
smc=$1; src=$2; work=$3; case_name=$4; precision=$5; shift 5
sets=(); compare=()
while [ $# -gt 0 ]; do
  if [ "$1" = --set ]; then sets+=(--set "$2"); shift 2; else compare+=("$1"); shift; fi
done
for tool in arm-none-eabi-g++ qemu-system-arm; do
  command -v "$tool" >/dev/null || { echo "FAIL: $tool not found (scripts/setup.sh installs it)"; exit 1; }
done
rm -rf "$work"  # this test's own folder in the build tree
mkdir -p "$work"
"$smc" run "$case_name" --set sim.mode=sampled "${sets[@]}" --controller-tape --no-figures --out "$work/host" >/dev/null
"$smc" export "$case_name" "${sets[@]}" --target cortex-m3 --out "$work/fw" >/dev/null
for hooks in replay board; do
  cmake -S "$work/fw" -B "$work/fw/build-$hooks" -G Ninja -DCMAKE_TOOLCHAIN_FILE=cortex-m3/arm-none-eabi.cmake \
    -DSMC_PRECISION="$precision" -DSMC_HOOKS="$hooks" >/dev/null
  cmake --build "$work/fw/build-$hooks" >"$work/build-$hooks.log" 2>&1 || { cat "$work/build-$hooks.log"; exit 1; }
done
elf=$work/fw/build-replay/firmware.elf
heap=$(arm-none-eabi-nm -C "$elf" | grep -E ' (malloc|free|calloc|realloc|_sbrk|_malloc_r|operator new)' || true)
[ -z "$heap" ] || { echo "FAIL: the firmware links heap functions:"; echo "$heap"; exit 1; }
# the correctly rounding double add/sub (firmware/CMakeLists.txt, SMC_CORRECT_DADD) must be the ones linked
# (when the image uses them at all: the float build may not)
for f in __aeabi_dadd __aeabi_dsub; do
  if arm-none-eabi-nm "$elf" | grep -q " W $f\$"; then
    echo "FAIL: $f is the weakened ARMv7-M one, not libgcc's soft-fp version"; exit 1
  fi
done
echo "== $case_name, $precision: arm-none-eabi-size (text = flash code+constants, data+bss = RAM)"
arm-none-eabi-size "$elf" "$work/fw/build-board/firmware.elf"
echo "== largest static stack frames (-fstack-usage)"
cat "$work"/fw/build-replay/CMakeFiles/firmware.dir/src/*.su | sort -t$'\t' -k2 -n -r | head -4
cd "$work/host"
timeout 600 qemu-system-arm -M lm3s6965evb -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -icount shift=7 -kernel "$elf"
/usr/bin/python3 "$src/tools/compare_tape.py" controller_tape.bin firmware_out.bin --json "$work/report.json" "${compare[@]}"
