"""The table of docs/robustness.md from the summaries of tools/robustness.sh:
python3 tools/robustness_table.py OUT CASE... (Markdown on stdout)."""
import json
import os
import sys


def frac(c):
    if c is None:
        return "n/a"
    return f"{c['count']}/{c['of']}"


def q(s, col, key, fmt="{:.3g}"):
    v = s["quantiles"].get(col, {}).get(key)
    return "n/a" if v is None else fmt.format(v)


out, cases = sys.argv[1], sys.argv[2:]
print("| case | samples | completed | in domain | reached within `\\|\\|sigma0\\|\\|/eta` | safe spacing "
      "| converged (2 %) | no violation | reaching time median / max | final error median / max "
      "| min domain margin | min spacing margin (m) | max realisation excess |")
print("| --- " * 13 + "|")
for c in cases:
    s = json.load(open(os.path.join(out, c, "summary.json")))
    r = s["robustness"]
    tu = s.get("time_unit", "s")
    print(f"| {c} | {s['samples']} | {frac(r['completed'])} | {frac(r['stayed_in_domain'])} "
          f"| {frac(r['reached_within_bound'])} | {frac(r['safe_spacing'])} | {frac(r['converged'])} "
          f"| {frac(r['no_violation'])} | {q(s, 'reaching_time', 'median')} / {q(s, 'reaching_time', 'max')} {tu} "
          f"| {q(s, 'final_error', 'median')} / {q(s, 'final_error', 'max')} | {q(s, 'domain_margin', 'min')} "
          f"| {q(s, 'min_spacing_margin', 'min')} | {q(s, 'realisation_excess', 'max')} |")
