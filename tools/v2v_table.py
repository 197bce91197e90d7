#!/usr/bin/python3
"""The tables of docs/v2v.md from a sweep over network.tau and network.p
(`smc sweep ahs-platoon6-v2v --set network.tau=... --set network.p=...`):

    /usr/bin/python3 tools/v2v_table.py SWEEP_DIR   (Markdown on stdout)

For each (tau, p): the median and worst of the smallest spacing margin, the
median settling time (2 %) and how many settled, the median final error and
string stability gain, over the sweep's draws (the same draws in every cell:
common random numbers, docs/sweeps.md). p = 1 is the decentralised law
(nothing arrives; tested bit for bit against network.v2v = off).
"""
import csv
import statistics
import sys

rows = list(csv.DictReader(open(sys.argv[1] + "/sweep.csv")))
taus = sorted({float(r["network.tau"]) for r in rows})
ps = sorted({float(r["network.p"]) for r in rows})


def cell(tau, p, col):
    return [float(r[col]) for r in rows
            if float(r["network.tau"]) == tau and float(r["network.p"]) == p and r[col] not in ("", "nan")]


def n_of(tau, p):
    return sum(1 for r in rows if float(r["network.tau"]) == tau and float(r["network.p"]) == p)


def table(title, f):
    print(f"\n{title}\n")
    print("| tau (s) \\ p | " + " | ".join(f"{p:g}" + (" (decentralised)" if p == 1 else "") for p in ps) + " |")
    print("| --- " * (len(ps) + 1) + "|")
    for t in taus:
        print(f"| {t:g} | " + " | ".join(f(t, p) for p in ps) + " |")


def med(xs, fmt="{:.4g}"):
    return fmt.format(statistics.median(xs)) if xs else "n/a"


table("Smallest spacing margin (m), median / worst over the draws",
      lambda t, p: f"{med(cell(t, p, 'min_spacing_margin'))} / {min(cell(t, p, 'min_spacing_margin')):.4g}")
table("Settling time (2 %, s), median over the draws that settled, and how many settled",
      lambda t, p: f"{med(cell(t, p, 'settling_time'))} ({len(cell(t, p, 'settling_time'))}/{n_of(t, p)})")
table("Final error ||x(T)||, median",
      lambda t, p: med(cell(t, p, 'final_error')))
table("String stability gain (largest follower/predecessor peak ratio of |x_i1|), median",
      lambda t, p: med(cell(t, p, 'string_stability_gain')))
