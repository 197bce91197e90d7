#!/usr/bin/env bash
# Host-in-the-loop replay of a case's law on a Cortex-M3 in QEMU (docs/firmware.md):
#   1. the host runs the case sampled and records its controller tape;
#   2. `smc export` writes the firmware project; it is built with
#      arm-none-eabi-gcc in the given precision (and once with the board hooks);
#   3. QEMU's lm3s6965evb runs the image on the tape (semihosting, -icount);
#   4. tools/compare_tape.py compares every output with the host's: bit for bit
#      (double) or within the tolerance (float), and reports the cost.
# usage: replay.sh SMC SRC_DIR WORK_DIR CASE double|float [--set KEY=VALUE...] [--subsystems N] [compare options...]
#   --set: overrides of the host run and of the export, e.g. a sample time;
#   --subsystems N: a decentralised law, one image per subsystem (-DSMC_SUBSYSTEM=i),
#   image i replayed on controller_tape_i.bin, each compared on its own
set -euo pipefail
smc=$1; src=$2; work=$3; case_name=$4; precision=$5; shift 5
sets=(); compare=(); subsystems=0
while [ $# -gt 0 ]; do
  case "$1" in
    --set) sets+=(--set "$2"); shift 2 ;;
    --subsystems) subsystems=$2; shift 2 ;;
    *) compare+=("$1"); shift ;;
  esac
done
for tool in arm-none-eabi-g++ qemu-system-arm; do
  command -v "$tool" >/dev/null || { echo "FAIL: $tool not found (scripts/setup.sh installs it)"; exit 1; }
done
rm -rf "$work"  # this test's own folder in the build tree
mkdir -p "$work"
"$smc" run "$case_name" --set sim.mode=sampled "${sets[@]}" --controller-tape --no-figures --out "$work/host" >/dev/null
"$smc" export "$case_name" "${sets[@]}" --target cortex-m3 --out "$work/fw" >/dev/null
# images: (hooks, subsystem) pairs; a decentralised law's replay images only (its board
# image differs from a centralised law's by the law header alone, which the replay builds compile)
if [ "$subsystems" -gt 0 ]; then
  images=(); for i in $(seq 1 "$subsystems"); do images+=("replay $i"); done
else
  images=("board 0" "replay 0")
fi
for img in "${images[@]}"; do
  read -r hooks sub <<<"$img"
  b=$work/fw/build-$hooks-$sub
  cmake -S "$work/fw" -B "$b" -G Ninja -DCMAKE_TOOLCHAIN_FILE=cortex-m3/arm-none-eabi.cmake \
    -DSMC_PRECISION="$precision" -DSMC_HOOKS="$hooks" -DSMC_SUBSYSTEM="$sub" >/dev/null
  cmake --build "$b" >"$work/build-$hooks-$sub.log" 2>&1 || { cat "$work/build-$hooks-$sub.log"; exit 1; }
done
if [ "$subsystems" -gt 0 ]; then  # an image of a decentralised law must say whose it is
  b=$work/fw/build-none
  cmake -S "$work/fw" -B "$b" -G Ninja -DCMAKE_TOOLCHAIN_FILE=cortex-m3/arm-none-eabi.cmake \
    -DSMC_PRECISION="$precision" >/dev/null
  if cmake --build "$b" >"$work/build-none.log" 2>&1; then
    echo "FAIL: the decentralised law built without -DSMC_SUBSYSTEM"; exit 1
  fi
  grep -q 'configure with -DSMC_SUBSYSTEM=i' "$work/build-none.log" || { cat "$work/build-none.log"; exit 1; }
fi
first=$([ "$subsystems" -gt 0 ] && echo 1 || echo 0)
for sub in $(if [ "$subsystems" -gt 0 ]; then seq 1 "$subsystems"; else echo 0; fi); do
  elf=$work/fw/build-replay-$sub/firmware.elf
  heap=$(arm-none-eabi-nm -C "$elf" | grep -E ' (malloc|free|calloc|realloc|_sbrk|_malloc_r|operator new)' || true)
  [ -z "$heap" ] || { echo "FAIL: the firmware links heap functions:"; echo "$heap"; exit 1; }
  # the correctly rounding double add/sub (firmware/CMakeLists.txt, SMC_CORRECT_DADD) must be the ones linked
  # (when the image uses them at all: the float build may not)
  for f in __aeabi_dadd __aeabi_dsub; do
    if arm-none-eabi-nm "$elf" | grep -q " W $f\$"; then
      echo "FAIL: $f is the weakened ARMv7-M one, not libgcc's soft-fp version"; exit 1
    fi
  done
  if [ "$sub" = "$first" ]; then
    echo "== $case_name, $precision: arm-none-eabi-size (text = flash code+constants, data+bss = RAM)"
    arm-none-eabi-size "$elf" $([ "$sub" = 0 ] && echo "$work/fw/build-board-0/firmware.elf")
    echo "== largest static stack frames (-fstack-usage)"
    cat "$work/fw/build-replay-$sub"/CMakeFiles/firmware.dir/src/*.su | sort -t$'\t' -k2 -n -r | sed -n '1,4p'  # sed reads all: head's early exit would SIGPIPE sort under pipefail
  fi
  if [ "$sub" = 0 ]; then tape=controller_tape.bin out=firmware_out.bin report=$work/report.json
  else tape=controller_tape_$sub.bin out=firmware_out_$sub.bin report=$work/report_$sub.json; echo "== subsystem $sub"; fi
  (cd "$work/host" && timeout 600 qemu-system-arm -M lm3s6965evb -nographic -monitor none -serial none \
     -semihosting-config enable=on,target=native -icount shift=7 -kernel "$elf")
  (cd "$work/host" && /usr/bin/python3 "$src/tools/compare_tape.py" "$tape" "$out" --json "$report" "${compare[@]}")
done
