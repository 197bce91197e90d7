"""Figures of a sweep (smc sweep, docs/sweeps.md): run by smc as
/usr/bin/python3 plot_sweep.py DIR FORMATS, reading DIR/summary.json and
DIR/sweep.csv, writing DIR/figures/sweep_*.{png,pdf,svg}."""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def column(rows, name):
    out = []
    for r in rows:
        v = r.get(name, "")
        out.append(float(v) if v not in ("", None) else math.nan)
    return out


def finite(xs):
    return [x for x in xs if math.isfinite(x)]


def save(fig, figdir, stem, formats):
    for f in formats:
        fig.savefig(os.path.join(figdir, stem + "." + f), dpi=120)
    plt.close(fig)


def main():
    d, formats = sys.argv[1], [f for f in sys.argv[2].split(",") if f]
    with open(os.path.join(d, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(d, "sweep.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    figdir = os.path.join(d, "figures")
    os.makedirs(figdir, exist_ok=True)
    name = s["definition"]["case"]
    tu = s.get("time_unit", "s")
    n = s["samples"]

    # reaching time against the bound ||sigma0||/eta (5.32), where the case has one
    tr, tb = column(rows, "reaching_time"), column(rows, "reaching_bound")
    ratio = [a / b for a, b in zip(tr, tb) if math.isfinite(a) and math.isfinite(b) and b > 0]
    if ratio or finite(tr):
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        if ratio:
            ax.hist(ratio, bins=40, color="C0")
            ax.axvline(1.0, color="k", ls="--", label=r"the bound $\|\sigma_0\|/\eta$")
            ax.set_xlabel(r"reaching time / $(\|\sigma_0\|/\eta)$")
            ax.legend()
        else:
            ax.hist(finite(tr), bins=40, color="C0")
            ax.set_xlabel(f"reaching time ({tu})")
        ax.set_ylabel("samples")
        ax.set_title(f"{name}: reaching time, {len(finite(tr))} of {n} samples reached")
        fig.tight_layout()
        save(fig, figdir, "sweep_reaching_time", formats)

    # the error envelope over the samples
    env = s.get("error_envelope", {})
    t = env.get("t", [])
    if t and any(v is not None for v in env.get("median", [])):
        def arr(k):
            return [math.nan if v is None else v for v in env[k]]
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        ax.fill_between(t, arr("min"), arr("max"), color="C0", alpha=0.15, label="min-max")
        ax.fill_between(t, arr("p05"), arr("p95"), color="C0", alpha=0.35, label="5-95 %")
        ax.plot(t, arr("median"), color="C0", label="median")
        pos = [v for v in arr("max") if math.isfinite(v) and v > 0]
        if pos and max(pos) / max(min(pos), 1e-300) > 100:
            ax.set_yscale("log")
        ax.set_xlabel(f"t ({tu})")
        ax.set_ylabel("||e|| (" + ", ".join(env.get("columns", [])) + ")")
        ax.set_title(f"{name}: error envelope over {n} samples")
        ax.legend()
        fig.tight_layout()
        save(fig, figdir, "sweep_error_envelope", formats)

    # margins: the domain's (relative) and the safe spacing's (m)
    panels = [(c, lab) for c, lab in (("domain_margin", "domain margin (1 centre, 0 boundary)"),
                                      ("min_spacing_margin", "spacing margin (m)")) if finite(column(rows, c))]
    if panels:
        fig, axes = plt.subplots(1, len(panels), figsize=(6.4 * len(panels) / 1.3, 4.0), squeeze=False)
        for ax, (c, lab) in zip(axes[0], panels):
            ax.hist(finite(column(rows, c)), bins=40, color="C1")
            ax.axvline(0.0, color="k", ls="--")
            ax.set_xlabel(lab)
            ax.set_ylabel("samples")
        fig.suptitle(f"{name}: margins over {n} samples")
        fig.tight_layout()
        save(fig, figdir, "sweep_margins", formats)


if __name__ == "__main__":
    main()
