#!/usr/bin/env bash
# Processor-in-the-loop, closed loop (docs/firmware.md, "Closed loop"): the
# case's law in QEMU's Cortex-M3, the plant on the host, one exchange per
# sample (`smc run CASE --pil cortex-m3`).
# usage: pil.sh SMC WORK_DIR CASE double|float [--set KEY=VALUE...]
#   double: the closed-loop trajectory must equal the host's sampled run bit
#   for bit (trajectory.csv and host_trajectory.csv are the same bytes);
#   float: every column within 1e-2 of its scale (the firmware's newlib float
#   functions against the host's float emulation of the same law).
# usage: pil.sh SMC WORK_DIR --errors   the refusals: nothing written, exit 2
set -euo pipefail
smc=$1; work=$2; shift 2
rm -rf "$work"  # this test's own folder in the build tree
mkdir -p "$work/tmp"
export TMPDIR=$work/tmp  # smc's temporary smc-pil-* folder goes here, and must be gone after
if [ "$1" = "--errors" ]; then
  # a law that PIL does not run, an unknown target: exit 2, nothing written
  set +e
  "$smc" run cstr --pil cortex-m3 --no-figures --out "$work/cstr" >"$work/cstr.log" 2>&1; rc=$?
  set -e
  [ "$rc" = 2 ] || { echo "FAIL: --pil on cstr: exit $rc, not 2"; cat "$work/cstr.log"; exit 1; }
  grep -q "processor-in-the-loop runs the laws of systems wmr-ch4-hw" "$work/cstr.log" || { cat "$work/cstr.log"; exit 1; }
  [ ! -e "$work/cstr" ] || { echo "FAIL: --pil on cstr wrote $work/cstr"; exit 1; }
  set +e
  "$smc" run wmr-ch5-lemniscate-sta --pil stm32 --no-figures --out "$work/stm" >"$work/stm.log" 2>&1; rc=$?
  set -e
  [ "$rc" = 2 ] || { echo "FAIL: --pil stm32: exit $rc, not 2"; cat "$work/stm.log"; exit 1; }
  # QEMU missing from PATH: a clear error before any work, exit 2
  mkdir -p "$work/bin"
  for t in arm-none-eabi-g++ arm-none-eabi-size cmake ninja; do ln -sf "$(command -v $t)" "$work/bin/$t"; done
  set +e
  PATH=$work/bin "$smc" run wmr-ch5-lemniscate-sta --pil cortex-m3 --no-figures --out "$work/noqemu" >"$work/noqemu.log" 2>&1; rc=$?
  set -e
  [ "$rc" = 2 ] || { echo "FAIL: --pil without qemu-system-arm: exit $rc, not 2"; cat "$work/noqemu.log"; exit 1; }
  grep -q "needs qemu-system-arm on PATH" "$work/noqemu.log" || { cat "$work/noqemu.log"; exit 1; }
  [ ! -e "$work/noqemu" ] || { echo "FAIL: wrote $work/noqemu"; exit 1; }
  [ -z "$(ls -A "$TMPDIR")" ] || { echo "FAIL: left in TMPDIR: $(ls "$TMPDIR")"; exit 1; }
  echo "PASS: --pil refusals"
  exit 0
fi
case_name=$1; precision=$2; shift 2
"$smc" run "$case_name" --pil cortex-m3 --set controller.precision="$precision" "$@" --no-figures --out "$work/run" \
  | tee "$work/run.log"
grep -q "PIL cortex-m3 ($precision, QEMU)" "$work/run.log"
/usr/bin/python3 - "$work/run" "$precision" <<'PY'
import csv, json, sys
run, precision = sys.argv[1], sys.argv[2]
pil = json.load(open(run + '/pil.json'))
fw = pil['firmware']
assert fw['samples'] > 0 and fw['refused'] == 0, fw
assert 1000 < fw['instructions_per_step_mean'] <= fw['instructions_per_step_max'] < 200000, fw
assert pil['precision'] == precision, pil
def rows(f):
    with open(f) as h:
        r = csv.reader(h); head = next(r); return head, [[float(x) for x in l] for l in r]
hp, P = rows(run + '/trajectory.csv'); hh, H = rows(run + '/host_trajectory.csv')
assert hp == hh and len(P) == len(H) > 100, (len(P), len(H))
if precision == 'double':
    assert pil['host']['bit_identical'], pil['host']
    assert open(run + '/trajectory.csv', 'rb').read() == open(run + '/host_trajectory.csv', 'rb').read()
else:
    for j, c in enumerate(hp):
        scale = max(1e-3, max(abs(r[j]) for r in H))
        worst = max(abs(a[j] - b[j]) for a, b in zip(P, H))
        assert worst <= 1e-2 * scale, (c, worst, scale)
print(f"PASS: {len(P)} rows, {fw['samples']} samples, {fw['instructions_per_step_mean']:.0f} instructions per step")
PY
[ -z "$(ls -A "$TMPDIR")" ] || { echo "FAIL: left in TMPDIR: $(ls "$TMPDIR")"; exit 1; }
