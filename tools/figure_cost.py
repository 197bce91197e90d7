#!/usr/bin/python3
"""What drawing the figures adds to a run: wall time of `smc run CASE` minus
that of `smc run CASE --no-figures`, the median of REPEAT runs of each, for
every built-in case (or the ones named).

    tools/figure_cost.py SMC_BINARY [--repeat=N] [CASE ...]

Prints one line per case and the range and median over them. A measurement,
not a test: the numbers depend on the machine and its load.
"""
import statistics
import subprocess
import sys
import tempfile
import time


def wall(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if p.returncode not in (0, 1):  # 1: the run failed (a case may), figures are still drawn
        sys.exit(f"figure_cost.py: {' '.join(cmd)} exited {p.returncode}:\n{p.stderr}")
    return dt


def main(argv):
    smc, repeat, names = argv[0], 5, []
    for a in argv[1:]:
        if a.startswith("--repeat="):
            repeat = int(a.split("=", 1)[1])
        else:
            names.append(a)
    if not names:
        out = subprocess.run([smc, "list"], capture_output=True, text=True, check=True).stdout
        names = [line.split()[0] for line in out.splitlines() if line.strip()]
    costs = []
    with tempfile.TemporaryDirectory() as d:
        for c in names:
            with_f, without = [], []
            for k in range(repeat):
                without.append(wall([smc, "run", c, "--no-figures", "--out", f"{d}/n{k}"]))
                with_f.append(wall([smc, "run", c, "--out", f"{d}/f{k}"]))
            cost = statistics.median(with_f) - statistics.median(without)
            costs.append(cost)
            print(f"{c:34s} run {statistics.median(without):6.3f} s   figures add {cost:6.3f} s")
    print(f"figures add {min(costs):.3f}-{max(costs):.3f} s, median {statistics.median(costs):.3f} s "
          f"over {len(costs)} cases")


if __name__ == "__main__":
    main(sys.argv[1:])
