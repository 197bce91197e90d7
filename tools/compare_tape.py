#!/usr/bin/python3
"""Compare a firmware replay (firmware_out.bin) with the host's controller tape
(controller_tape.bin), and report what the step costs on the target.

  compare_tape.py TAPE FIRMWARE_OUT --exact            every output bit-identical (double build)
  compare_tape.py TAPE FIRMWARE_OUT --rtol R --atol A  |fw - host| <= A + R |host| (float build)
  [--json FILE]  the report as JSON (instructions per step, budget share, stack)

Instructions per step come from SysTick under QEMU's -icount (docs/firmware.md):
ticks per instruction = (ticks of the large calibration loop - of the small one)
/ (2 x the iteration difference); a step's instructions = (its ticks - an empty
step's ticks) / that ratio. Exit 1 when the outputs disagree, 2 on a bad file.
"""
import argparse, json, math, struct, sys

def read_tape(path):
    b = open(path, "rb").read()
    if b[:8] != b"SMCTAPE1":
        sys.exit(f"{path}: not a controller tape")
    law = b[8:32].rstrip(b"\0").decode()
    n_in, n_out, count, names_bytes = struct.unpack_from("<IIQI", b, 32)
    names = b[56:56 + names_bytes].split(b"\0")[: n_in + n_out]
    names = [n.decode() for n in names]
    off = 56 + names_bytes
    w = n_in + n_out
    recs = [struct.unpack_from(f"<{w}d", b, off + 8 * w * i) for i in range(count)]
    return law, names[:n_in], names[n_in:], recs

def read_out(path):
    b = open(path, "rb").read()
    if b[:8] != b"SMCOUT01":
        sys.exit(f"{path}: not a firmware output (no SMCOUT01 header): did the firmware run?")
    law = b[8:32].rstrip(b"\0").decode()
    n_out, real_bytes = struct.unpack_from("<II", b, 32)
    end = b.rfind(b"SMCEND01")
    if end < 0:
        sys.exit(f"{path}: no trailer: the firmware stopped before the end of the tape")
    w = n_out + 1
    count = (end - 40) // (8 * w)
    recs = [struct.unpack_from(f"<{w}d", b, 40 + 8 * w * i) for i in range(count)]
    records, failures, calib_iters, small, large, empty, stack, _ = struct.unpack_from("<8I", b, end + 8)
    return law, n_out, real_bytes, recs, dict(records=records, failures=failures, calib_iterations=calib_iters,
                                               calib_small=small, calib_large=large, empty=empty, stack=stack)

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tape"); ap.add_argument("out")
    ap.add_argument("--exact", action="store_true")
    ap.add_argument("--rtol", type=float, default=0.0); ap.add_argument("--atol", type=float, default=0.0)
    ap.add_argument("--clock-hz", type=float, default=84e6); ap.add_argument("--rate-hz", type=float, default=100.0)
    ap.add_argument("--json")
    a = ap.parse_args()
    law, ins, outs, tape = read_tape(a.tape)
    flaw, n_out, real_bytes, fw, tr = read_out(a.out)
    if flaw != law or n_out != len(outs):
        sys.exit(f"{a.out}: law {flaw} with {n_out} outputs, the tape's is {law} with {len(outs)}")
    if len(fw) != len(tape) or tr["records"] != len(tape):
        print(f"FAIL: the firmware computed {len(fw)} samples, the tape has {len(tape)}"); return 1
    n_in = len(ins)
    worst = {o: (0.0, -1) for o in outs}
    mismatches = 0
    first = None
    for i, (t, f) in enumerate(zip(tape, fw)):
        for k, o in enumerate(outs):
            h, v = t[n_in + k], f[k]
            err = abs(h - v)
            if a.exact:
                bad = struct.pack("<d", h) != struct.pack("<d", v)
            else:
                bad = not (err <= a.atol + a.rtol * abs(h))
            if err > worst[o][0]: worst[o] = (err, i)
            if bad:
                mismatches += 1
                if first is None: first = (i, o, h, v)
    ratio = (tr["calib_large"] - tr["calib_small"]) / (2.0 * tr["calib_iterations"])
    insns = [(f[n_out] - tr["empty"]) / ratio for f in fw]
    mean, mx = sum(insns) / len(insns), max(insns)
    budget = a.clock_hz / a.rate_hz
    rep = dict(law=law, precision="double" if real_bytes == 8 else "float", samples=len(tape),
               law_refused=tr["failures"], exact=a.exact, rtol=a.rtol, atol=a.atol, mismatches=mismatches,
               max_abs_error={o: worst[o][0] for o in outs}, ticks_per_instruction=ratio,
               instructions_per_step_mean=mean, instructions_per_step_max=mx,
               budget_cycles=budget, budget_share_of_max=mx / budget, stack_bytes=tr["stack"])
    print(f"{law} ({rep['precision']}): {len(tape)} samples replayed, {tr['failures']} refused by the law")
    print(f"  outputs: {'bit-identical required' if a.exact else f'|fw - host| <= {a.atol:g} + {a.rtol:g} |host|'}: "
          f"{mismatches} mismatches")
    for o in outs:
        print(f"    {o:>8}: max |fw - host| = {worst[o][0]:.3e} (sample {worst[o][1]})")
    if first:
        i, o, h, v = first
        print(f"  first mismatch: sample {i} (t = {tape[i][0]:.6f}), {o}: host {h!r}, firmware {v!r}")
    print(f"  instructions per step: mean {mean:.0f}, max {mx:.0f} (SysTick {ratio:.4f} ticks/instruction)")
    print(f"  share of the {a.rate_hz:g} Hz budget at {a.clock_hz/1e6:g} MHz ({budget:.0f} cycles), "
          f"counting one cycle per instruction: {100 * mx / budget:.2f} % (max step)")
    print(f"  stack high-water mark: {tr['stack']} bytes")
    if a.json:
        json.dump(rep, open(a.json, "w"), indent=1)
    print("PASS" if mismatches == 0 else "FAIL")
    return 0 if mismatches == 0 else 1

if __name__ == "__main__":
    sys.exit(main())
