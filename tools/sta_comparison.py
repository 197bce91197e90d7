#!/usr/bin/python3
"""The comparison tables of docs/super-twisting.md: first-order SMC with sign,
with a boundary layer, and the super-twisting algorithm, each sampled at the
case's 100 Hz, on the chapter-5 robot and on the six-car platoon.

    /usr/bin/python3 tools/sta_comparison.py SMC_BINARY OUT_DIR   (Markdown on stdout)

Each row is one `smc run` (its command is printed under the table); the
columns come from its metrics.json and trajectory.csv. OUT_DIR is created and
holds the runs.
"""
import csv
import json
import os
import subprocess
import sys

smc, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)


def run(name, case, sets):
    d = os.path.join(out, name)
    cmd = [smc, "run", case, "--no-figures", "--force", "--out", d] + [a for s in sets for a in ("--set", s)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    m = json.load(open(os.path.join(d, "metrics.json")))
    with open(os.path.join(d, "trajectory.csv")) as f:
        r = csv.reader(f)
        head = next(r)
        rows = [[float(x) for x in l] for l in r]
    return m, head, rows, " ".join(["smc run", case] + [a for s in sets for a in ("--set", s)])


def tail_max(head, rows, cols, t0, norm=False):
    idx = [head.index(c) for c in cols]
    best = 0.0
    for r in rows:
        if r[0] >= t0:
            v = sum(r[i] ** 2 for i in idx) ** 0.5 if norm else max(abs(r[i]) for i in idx)
            best = max(best, v)
    return best


def fmt(v, f="{:.3g}"):
    return "n/a" if v is None else f.format(v)


commands = []

print("### The chapter-5 robot (lemniscate, matched and mismatched uncertainty, 100 Hz)\n")
print("| law | reaching time (s) | position error after 2 s, rms / max (m) | max `\\|\\|sigma\\|\\|` after 2 s "
      "| max \\|v\\| (m/s) | max \\|omega\\| (rad/s) | chattering index (1/s) |")
print("| --- " * 7 + "|")
ch5 = [
    ("first order, unit vector `sigma/\\|\\|sigma\\|\\|` (the ideal (5.27))", "wmr-ch5-lemniscate-uncertain",
     ["sim.mode=sampled", "controller.switching=unit-vector"]),
    ("first order, sign per channel", "wmr-ch5-lemniscate-uncertain", ["sim.mode=sampled", "controller.switching=sign"]),
    ("first order, boundary layer eps = 0.01 (the thesis's)", "wmr-ch5-lemniscate-uncertain", ["sim.mode=sampled"]),
    ("super-twisting, Levant's gains for L = 15 (wmr-ch5-lemniscate-sta)", "wmr-ch5-lemniscate-sta", []),
    ("super-twisting, k1 = 5, k2 = 6 (below Levant's conditions for the measured L)", "wmr-ch5-lemniscate-sta",
     ["controller.sta_k1=5", "controller.sta_k2=6"]),
]
for i, (label, case, sets) in enumerate(ch5):
    m, head, rows, cmd = run(f"ch5_{i}", case, sets)
    commands.append(cmd)
    u = m["max_abs_u_columns"]
    print(f"| {label} | {fmt(m.get('reaching_time'))} | {fmt(m['pos_err_rms_after_2s'])} / {fmt(m['pos_err_max_after_2s'])} "
          f"| {fmt(tail_max(head, rows, ['sigma1', 'sigma2'], 2.0, norm=True))} | {fmt(u['v'])} | {fmt(u['omega'])} "
          f"| {fmt(m.get('chattering_index'))} |")

print("\n### The six-car platoon (printed bounds, 100 Hz)\n")
print("| law | reaching time (s) | settled (2 %) at (s) | final `\\|\\|x\\|\\|` | max \\|sigma_i\\| after 5 s "
      "| min spacing margin (m) | max \\|u_i\\| (N) | chattering index (1/s) |")
print("| --- " * 8 + "|")
p6 = [
    ("first order, sign (eps = 1e-9)", "ahs-platoon6", ["sim.mode=sampled", "controller.eps=1e-9"]),
    ("first order, boundary layer eps = 0.05 (the thesis's)", "ahs-platoon6", ["sim.mode=sampled"]),
    ("super-twisting, k1 = 20, k2 = 60 (ahs-platoon6-sta)", "ahs-platoon6-sta", []),
]
for i, (label, case, sets) in enumerate(p6):
    m, head, rows, cmd = run(f"p6_{i}", case, sets)
    commands.append(cmd)
    print(f"| {label} | {fmt(m.get('reaching_time'))} | {fmt(m.get('settling_time_2pct'))} | {fmt(m['final_state_norm'])} "
          f"| {fmt(tail_max(head, rows, [f'sigma{k}' for k in range(1, 7)], 5.0))} | {fmt(m['min_spacing_margin'])} "
          f"| {fmt(m['max_abs_u'])} | {fmt(m.get('chattering_index'))} |")

print("\nThe runs, in the order of the rows:\n")
for c in commands:
    print(f"    {c}")
