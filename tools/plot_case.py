"""Draw a run's figures from its trajectory.csv (matplotlib, Agg backend).

Usage: /usr/bin/python3 plot_case.py RUN_DIR
Reads RUN_DIR/trajectory.csv and RUN_DIR/metrics.json (or failure.json),
writes RUN_DIR/figures/*.png named after the thesis figures. What to draw is
declared by the case (SystemDef::figures in C++, copied into metrics.json):
panels of columns against a column, x-y planes, start markers, straight
lines; this script has no code for any particular case.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(run_dir):
    data = np.genfromtxt(os.path.join(run_dir, "trajectory.csv"), delimiter=",", names=True)
    meta = {}
    for name in ("metrics.json", "failure.json"):
        p = os.path.join(run_dir, name)
        if os.path.exists(p):
            with open(p) as f:
                meta = json.load(f)
            break
    return data, meta


def save(fig, run_dir, name):
    os.makedirs(os.path.join(run_dir, "figures"), exist_ok=True)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "figures", name), dpi=110)
    plt.close(fig)


def title_of(meta):
    return meta.get("case", "")


def expand(panel, names):
    """The series of a declared panel: (x column, column, label, style,
    colour) with every "{i}" family drawn for i = 1, 2, ... while its column
    exists; the series of one i share the colour C(i-1)."""
    ys = panel["y"]
    labels = panel.get("labels") or ys
    styles = panel.get("styles") or ["-"] * len(ys)
    xs = panel.get("xs") or [panel["x"]] * len(ys)
    if len(labels) != len(ys) or len(styles) != len(ys) or len(xs) != len(ys):
        raise ValueError("labels, styles and xs must be as many as the columns")
    if not any("{i}" in y for y in ys):
        return [(x, y, lab, sty, None) for x, y, lab, sty in zip(xs, ys, labels, styles)]
    out = []
    i = 1
    while ys[0].replace("{i}", str(i)) in names:
        for x, y, lab, sty in zip(xs, ys, labels, styles):
            col = y.replace("{i}", str(i))
            if col in names:
                out.append((x.replace("{i}", str(i)), col, lab.replace("{i}", str(i)), sty, f"C{(i - 1) % 10}"))
        i += 1
    return out


def draw_panel(ax, d, p, series):
    """One panel: its series, then the optional start markers, straight
    lines (y = slope x + intercept across the data's x range) and equal axes."""
    for x, col, label, style, colour in series:
        colour_kw = {"color": colour} if colour else {}  # else the style's own colour ("k--") or the cycle
        line = ax.plot(d[x], d[col], style, lw=0.9, label=label, **colour_kw)[0]
        if p.get("start_markers"):
            ax.plot(d[x][0], d[col][0], "o", color=line.get_color(), ms=5)
    for ln in p.get("lines", []):
        xs = np.concatenate([d[x] for x, _, _, _, _ in series])
        lo, hi = min(xs.min(), -0.1), max(xs.max(), 0.1)
        gx = np.linspace(lo, hi, 50)
        ax.plot(gx, ln["slope"] * gx + ln["intercept"], ln.get("style", "k--"), lw=1, label=ln["label"])
    if p.get("equal_aspect"):
        ax.set_aspect("equal", "datalim")
    ax.set_ylabel(p["ylabel"])
    ax.grid(True)
    if len(series) + len(p.get("lines", [])) > 1:
        ax.legend(fontsize=7, ncol=3 if len(series) > 4 else 1)


def declared(d, meta, run_dir):
    """The figures a case declares (SystemDef::figures, in metrics.json): no
    per-case code here. Each figure stacks panels of columns against one."""
    names = d.dtype.names
    for fig_spec in meta["figures"]:
        panels = fig_spec["panels"]
        share = len({p["x"] for p in panels}) == 1 and not any(p.get("xs") for p in panels)
        xy = len(panels) == 1 and panels[0].get("equal_aspect")
        size = (6.5, 6) if xy else (7.5, 2.4 * len(panels) + 1.2)
        fig, axes = plt.subplots(len(panels), 1, figsize=size, squeeze=False, sharex=share)
        for ax, p in zip(axes[:, 0], panels):
            series = expand(p, names)
            missing = [c for s in series for c in s[:2] if c not in names]
            if not series or missing:
                missing = missing or [c for c in p["y"] if c not in names] or p["y"]
                print(f"plot_case.py: {fig_spec['file']}: no column {missing[0]!r} in trajectory.csv", file=sys.stderr)
                return 1
            draw_panel(ax, d, p, series)
            if not share:
                ax.set_xlabel(p["xlabel"])
        axes[-1, 0].set_xlabel(panels[-1]["xlabel"])
        axes[0, 0].set_title(f"{fig_spec['title']} [{title_of(meta)}]")
        save(fig, run_dir, fig_spec["file"])
    return 0


def main():
    run_dir = sys.argv[1]
    d, meta = load(run_dir)
    if not meta.get("figures"):
        print(f"plot_case.py: {run_dir}: the case declares no figures (metrics.json has no 'figures')", file=sys.stderr)
        return 1
    return declared(d, meta, run_dir)


if __name__ == "__main__":
    sys.exit(main())
