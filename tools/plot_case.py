"""Draw a run's figures (matplotlib, Agg backend, one process for all).

Usage: /usr/bin/python3 tools/plot_case.py RUN_DIR [--formats=png,pdf,svg] [--data=FILE.npy]
       (smc run calls it with --wait and hands it the rest on stdin)

Re-plots a run folder smc wrote: reads RUN_DIR/trajectory.csv (or, with
--data, the .npy file smc run hands it) and RUN_DIR/metrics.json (or
failure.json), and writes RUN_DIR/figures/NAME.EXT for each declared figure
and each format (default png). What to draw is declared by the case
(SystemDef::figures in C++, copied into metrics.json): panels of columns
against a column, x-y planes, start markers, straight lines; this script has
no code for any particular case.

Speed (smc run draws every figure of a run in well under a second): no
pyplot, fixed margins instead of tight_layout (which draws each figure
twice), and time series of more points than the figure has pixels reduced
to each pixel column's first, minimum, maximum and last point (the drawn
line is the same).
"""
import json
import os
import sys

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

DPI = 110
FORMATS = ("png", "pdf", "svg")


class Columns(dict):
    """Column name -> numpy array; .names in file order."""

    def __init__(self, names, arrays):
        super().__init__(zip(names, arrays))
        self.names = list(names)


def read_csv(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return Columns(names, [a[:, i] for i in range(len(names))])


def load(run_dir, data_file=None):
    if data_file:
        a = np.load(data_file)
        data = Columns(a.dtype.names, [a[n] for n in a.dtype.names])
    else:
        data = read_csv(os.path.join(run_dir, "trajectory.csv"))
    meta = {}
    for name in ("metrics.json", "failure.json"):
        p = os.path.join(run_dir, name)
        if os.path.exists(p):
            with open(p) as f:
                meta = json.load(f)
            break
    return data, meta


def save(fig, run_dir, name, formats):
    os.makedirs(os.path.join(run_dir, "figures"), exist_ok=True)
    stem = os.path.splitext(name)[0]
    for ext in formats:
        fig.savefig(os.path.join(run_dir, "figures", f"{stem}.{ext}"), dpi=DPI)


def reduce_for_drawing(x, y, pixels):
    """At most 4 points per pixel column of a series whose x is sorted: each
    column's first point, its lowest and highest values (at the column's
    middle) and its last point, so the drawn line covers the same pixels.
    Other series, and short ones, are drawn whole."""
    n = len(x)
    if n <= 4 * pixels or not (np.isfinite(x).all() and np.all(np.diff(x) >= 0)) or x[-1] == x[0]:
        return x, y
    col = np.minimum(((x - x[0]) * (pixels / (x[-1] - x[0]))).astype(np.int64), pixels - 1)
    start = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
    end = np.r_[start[1:], n] - 1
    lo, hi = np.fmin.reduceat(y, start), np.fmax.reduceat(y, start)
    mid = 0.5 * (x[start] + x[end])
    xs = np.stack([x[start], mid, mid, x[end]], axis=1).ravel()
    ys = np.stack([y[start], lo, hi, y[end]], axis=1).ravel()
    return xs, ys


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


def draw_panel(ax, d, p, series, pixels):
    """One panel: its series, then the optional start markers, straight
    lines (y = slope x + intercept across the data's x range) and equal axes."""
    for x, col, label, style, colour in series:
        colour_kw = {"color": colour} if colour else {}  # else the style's own colour ("k--") or the cycle
        xs, ys = reduce_for_drawing(d[x], d[col], pixels)
        line = ax.plot(xs, ys, style, lw=0.9, label=label, **colour_kw)[0]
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


def declared(d, meta, run_dir, formats=("png",)):
    """The figures a case declares (SystemDef::figures, in metrics.json): no
    per-case code here. Each figure stacks panels of columns against one."""
    names = d.names
    for fig_spec in meta["figures"]:
        panels = fig_spec["panels"]
        share = len({p["x"] for p in panels}) == 1 and not any(p.get("xs") for p in panels)
        xy = len(panels) == 1 and panels[0].get("equal_aspect")
        w, h = (6.5, 6) if xy else (7.5, 2.4 * len(panels) + 1.2)
        fig = Figure(figsize=(w, h))
        FigureCanvasAgg(fig)
        # fixed margins in inches (tight_layout would draw the figure twice):
        # tick labels and a two-line y label on the left, the x label below
        gap = 0.55 if share else 0.75
        fig.subplots_adjust(left=1.0 / w, right=1 - 0.15 / w, top=1 - 0.35 / h, bottom=0.55 / h,
                            hspace=gap * len(panels) / max(h - 0.9, 1.0))
        axes = fig.subplots(len(panels), 1, squeeze=False, sharex=share)
        pixels = int(w * DPI)
        for ax, p in zip(axes[:, 0], panels):
            series = expand(p, names)
            missing = [c for s in series for c in s[:2] if c not in names]
            if not series or missing:
                missing = missing or [c for c in p["y"] if c not in names] or p["y"]
                print(f"plot_case.py: {fig_spec['file']}: no column {missing[0]!r} in trajectory.csv", file=sys.stderr)
                return 1
            draw_panel(ax, d, p, series, pixels)
            if not share:
                ax.set_xlabel(p["xlabel"])
        axes[-1, 0].set_xlabel(panels[-1]["xlabel"])
        # an explicit y: matplotlib then skips placing titles above each
        # axes' tick labels, a layout pass per axes per save
        for ax in axes[1:, 0]:
            ax.set_title("", y=1.0)
        axes[0, 0].set_title(f"{fig_spec['title']} [{title_of(meta)}]", y=1.0)
        save(fig, run_dir, fig_spec["file"], formats)
    return 0


def warm_up():
    """Draw a small figure with what the real ones use (text, mathtext,
    ticks, a legend) while the run simulates: fonts load and mathtext's
    parser is built before the data comes."""
    fig = Figure(figsize=(2, 2))
    canvas = FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], "-", label="$x_{i1}$")
    ax.plot([0, 1], [1, 0], "k--", label="b")
    ax.set_ylabel("$x_{i1}$ (m)")
    ax.set_title("t", y=1.0)
    ax.legend(fontsize=7)
    ax.grid(True)
    canvas.draw()


def main(argv):
    run_dir, formats, data_file = None, ["png"], None
    if "--wait" in argv:
        # smc run starts this script before simulating, so that the imports
        # above overlap the run; the rest of the arguments come on stdin, one
        # per line, ending with an empty line. EOF: the run drew no figures.
        argv = [a for a in argv if a != "--wait"]
        warm_up()
        for line in sys.stdin:
            if not line.strip():
                break
            argv.append(line.rstrip("\n"))
        else:
            return 0
    for a in argv:
        if a.startswith("--formats="):
            formats = [f for f in a.split("=", 1)[1].split(",") if f]
            bad = [f for f in formats if f not in FORMATS]
            if bad or not formats:
                print(f"plot_case.py: --formats: {bad[0] if bad else '(none)'} is not one of {', '.join(FORMATS)}",
                      file=sys.stderr)
                return 2
        elif a.startswith("--data="):
            data_file = a.split("=", 1)[1]
        elif run_dir is None and not a.startswith("-"):
            run_dir = a
        else:
            print(f"plot_case.py: unknown argument {a!r}\n{__doc__}", file=sys.stderr)
            return 2
    if run_dir is None:
        print(__doc__, file=sys.stderr)
        return 2
    d, meta = load(run_dir, data_file)
    if not meta.get("figures"):
        print(f"plot_case.py: {run_dir}: the case declares no figures (metrics.json has no 'figures')", file=sys.stderr)
        return 1
    return declared(d, meta, run_dir, formats)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
