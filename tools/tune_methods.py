#!/usr/bin/python3
"""The measurement behind `smc tune`'s choice of method (docs/synthesis.md):
every method on the same problems, the evaluations, seconds and margin each
needs, as a Markdown table.

    /usr/bin/python3 tools/tune_methods.py build/default/smc OUT_DIR
"""
import json
import os
import subprocess
import sys

PROBLEMS = [
    ("CSTR, Q_1..Q_3, Theorem 6.1 on C_A <= 200 (3 keys, no constraint)",
     ["cstr", "--set", "domain.CA_max=200", "--params", "design.Q1=0.1:10", "--params", "design.Q2=0.1:10",
      "--params", "design.Q3=0.1:10", "--maximize", "Theorem 6.1"],
     ["cobyla", "bobyqa", "mma", "slsqp", "sdp"]),
    ("chapter 7, beta and c, Theorem 7.1 (2 keys, infeasible)",
     ["grf-interconnected3", "--params", "design.beta=0.01:100", "--params", "design.c=0.01:1000",
      "--maximize", "Theorem 7.1"],
     ["cobyla", "bobyqa", "mma", "slsqp"]),
    ("platoon, the two poles, Theorem 6.1 with the spacing (6.61) required (2 keys, a constraint along the run)",
     ["ahs-platoon6", "--params", "design.pole1=-5:-0.2", "--params", "design.pole2=-30:-2",
      "--maximize", "Theorem 6.1", "--require", "Safety spacing (6.61)"],
     ["cobyla", "bobyqa", "mma", "slsqp"]),
    ("platoon, Q_1..Q_6 at the tuned poles, Theorem 6.1 (6 keys)",
     ["ahs-platoon6", "--set", "design.pole1=-0.909751", "--set", "design.pole2=-70.3935"]
     + sum([["--params", f"design.Q{i}=0.01:1000"] for i in range(1, 7)], [])
     + ["--maximize", "Theorem 6.1"],
     ["cobyla", "bobyqa", "sdp"]),
]


def main():
    smc, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    print("| problem | method | evaluations | seconds | margin (sampled) | verdict |")
    print("| --- | --- | --- | --- | --- | --- |")
    for k, (title, args, methods) in enumerate(PROBLEMS):
        for m in methods:
            d = os.path.join(out, f"p{k}-{m}")
            cmd = [smc, "tune"] + args + ["--method", m, "--evaluations", "400", "--no-figures", "--force", "--out", d]
            if m == "sdp":
                cmd.append("--certify")
            r = subprocess.run(cmd, capture_output=True, text=True)
            t = json.load(open(os.path.join(d, "tune.json")))
            margin = t["conditions"][0]["margin"] if t["conditions"] else None
            verdict = "holds" if r.returncode == 0 else "no design found" if r.returncode == 1 else f"exit {r.returncode}"
            if m == "sdp" and r.returncode == 0:
                verdict = "proved"
            print(f"| {title if m == methods[0] else ''} | {m} | {t['evaluations']} | {t['seconds']:.1f} | "
                  f"{margin:.4g} | {verdict} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
