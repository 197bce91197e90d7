#!/usr/bin/env python3
"""Per-file edge coverage of a libFuzzer campaign, from its -print_coverage=1 log.

usage: fuzz_coverage.py FUZZ.LOG [PREFIX ...]

libFuzzer prints one line per instrumented function when the run ends:
  COVERED_FUNC: hits: H edges: C/N NAME FILE:LINE
  UNCOVERED_FUNC: hits: 0 edges: 0/N NAME FILE:LINE
This sums C and N over the functions of each source file and prints the
files whose path contains one of PREFIX (default: the scenario-building
and simulation code: cases/, smc/sim/ headers, src/sim/), with totals.
Note: code that runs once before libFuzzer observes coverage (static
initialisation, the registry built on the first, empty input) shows as
uncovered.
"""
import re
import sys
from collections import defaultdict

LINE = re.compile(r"^(UN)?COVERED_FUNC: hits: (\d+) edges: (\d+)/(\d+) (.*) (\S+?):(\d+)\s*$")


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    prefixes = argv[2:] or ["/cases/", "/smc/sim/", "/src/sim/"]  # headers: include/smc/sim or build/*/layers/sim/smc/sim
    files = defaultdict(lambda: [0, 0, 0, 0])  # covered edges, edges, covered funcs, funcs
    with open(argv[1], errors="replace") as f:
        for line in f:
            m = LINE.match(line.strip())
            if not m:
                continue
            path = m.group(6)
            rec = files[path]
            rec[0] += int(m.group(3))
            rec[1] += int(m.group(4))
            rec[2] += 0 if m.group(1) else 1
            rec[3] += 1
    if not files:
        print(f"{argv[1]}: no COVERED_FUNC/UNCOVERED_FUNC lines (was the fuzzer run with -print_coverage=1?)",
              file=sys.stderr)
        return 1
    for prefix in prefixes:
        rows = sorted((p, r) for p, r in files.items() if prefix in p)
        if not rows:
            continue
        ce = sum(r[0] for _, r in rows)
        te = sum(r[1] for _, r in rows)
        print(f"\n{prefix}: {ce}/{te} edges ({100.0 * ce / max(te, 1):.1f} %)")
        print(f"  {'file':<48} {'edges':>12} {'%':>6} {'functions':>10}")
        for p, r in rows:
            short = p[p.index(prefix) + 1:]
            print(f"  {short:<48} {r[0]:>5}/{r[1]:<6} {100.0 * r[0] / max(r[1], 1):>6.1f} {r[2]:>4}/{r[3]:<5}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
