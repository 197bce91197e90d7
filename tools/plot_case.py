"""Draw a run's figures (matplotlib, Agg backend, one process for all).

Usage: /usr/bin/python3 tools/plot_case.py RUN_DIR [--formats=png,pdf,svg] [--data=FILE.npy]
       (smc run calls it with --wait and hands it the rest on stdin)
       /usr/bin/python3 tools/plot_case.py RUN_DIR --compare=RUN2 --out=DIR [--formats=...]
       (smc compare: RUN_DIR's figures with RUN2's columns overlaid, dashed, into DIR/figures)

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


GREEK = ("sigma", "Sigma", "Phi", "phi", "Psi", "psi", "mu", "delta", "eta", "theta", "omega", "xi", "alpha",
         "beta", "gamma", "lambda", "rho", "tau")


def tex_label(label):
    """A legend label that is a bare column name, in the TeX the axis labels
    use: sigma1 -> $\\sigma_{1}$, x21 -> $x_{21}$, Phi -> $\\Phi$ (a label the
    case wrote itself is kept)."""
    import re
    if "$" in label or " " in label:
        return label
    m = re.fullmatch(r"([A-Za-z]+?)_?(\d*)", label)
    if not m:
        return label
    name, sub = m.groups()
    if name in GREEK:
        name = "\\" + name
    elif len(name) > 1:
        return label  # a word ("gap", "vr"): left as it is
    return f"${name}_{{{sub}}}$" if sub else f"${name}$"


def mark_events(ax, meta, x):
    """The time a run breaks a declared condition (metrics.json
    "violations"), marked on every time axis: where the safety is lost."""
    if x != "t":
        return
    for v in meta.get("violations", []):
        if isinstance(v.get("t"), (int, float)):
            ax.axvline(v["t"], color="r", lw=1.0, ls=":", label=f"{v['condition']} broken")


def reaching_inset(ax, d, p, series, meta):
    """A sliding function's reaching phase, when it fills less than 6 % of
    the time axis: an inset of [0, 4 t_r] (t_r the reaching time), so the
    transient the theory bounds by ||sigma0||/eta is visible."""
    tr = meta.get("reaching_time")
    if p.get("no_inset") or p.get("x", "t") != "t" or not isinstance(tr, (int, float)) or tr <= 0 or "t" not in d:
        return
    if not any(col.lower().startswith("sigma") or "sigma" in col.lower() for _, col, _, _, _ in series):
        return
    t = d["t"]
    if t[-1] <= 0 or tr > 0.06 * t[-1]:
        return
    hi = min(t[-1], 4.0 * tr)
    ins = ax.inset_axes([0.55, 0.45, 0.42, 0.5])
    k = t <= hi
    for x, col, _, style, colour in series:
        ins.plot(t[k], d[col][k], style, lw=0.8, **({"color": colour} if colour else {}))
    ins.axvline(tr, color="0.4", lw=0.8, ls="--")
    ins.set_title(f"reaching phase: t = {tr:.3g}", fontsize=8, y=1.0)
    ins.tick_params(labelsize=7)
    ins.grid(True)
    return ins


def draw_panel(ax, d, p, series, pixels, other=None, meta=None):
    """One panel: its series, then the optional start markers, straight
    lines (y = slope x + intercept across the data's x range) and equal axes.
    other = (data, label, label of d): a second run's same columns, dashed in
    the same colour (smc compare)."""
    series = [(x, col, tex_label(label), style, colour) for x, col, label, style, colour in series]
    for x, col, label, style, colour in series:
        colour_kw = {"color": colour} if colour else {}  # else the style's own colour ("k--") or the cycle
        xs, ys = reduce_for_drawing(d[x], d[col], pixels)
        line = ax.plot(xs, ys, style, lw=0.9, label=label if other is None else f"{label} ({other[2]})",
                       **colour_kw)[0]
        if p.get("start_markers"):
            ax.plot(d[x][0], d[col][0], "o", color=line.get_color(), ms=5)
        if other is not None and x in other[0] and col in other[0]:
            xs2, ys2 = reduce_for_drawing(other[0][x], other[0][col], pixels)
            ax.plot(xs2, ys2, "--", lw=1.1, color=line.get_color(), label=f"{label} ({other[1]})")
    for ln in p.get("lines", []):
        xs = np.concatenate([d[x] for x, _, _, _, _ in series])
        lo, hi = min(xs.min(), -0.1), max(xs.max(), 0.1)
        gx = np.linspace(lo, hi, 50)
        ax.plot(gx, ln["slope"] * gx + ln["intercept"], ln.get("style", "k--"), lw=1, label=ln["label"])
    if p.get("equal_aspect"):
        ax.set_aspect("equal", "datalim")
    events, inset = 0, None
    if meta is not None:
        before = len(ax.lines)
        mark_events(ax, meta, p.get("x", "t"))
        events = len(ax.lines) - before
        if other is None:
            inset = reaching_inset(ax, d, p, series, meta)
    ax.set_ylabel(p["ylabel"], fontsize=10)
    ax.tick_params(labelsize=9)
    ax.grid(True)
    if len(series) + len(p.get("lines", [])) + events > 1 or other is not None:
        ax.legend(fontsize=8.5, ncol=3 if len(series) > 4 else 1, **({"loc": "lower left"} if inset else {}))


def declared(d, meta, run_dir, formats=("png",), other=None):
    """The figures a case declares (SystemDef::figures, in metrics.json): no
    per-case code here. Each figure stacks panels of columns against one."""
    names = d.names
    figures = list(meta["figures"])
    # every case gets a figure of its sliding functions: when no declared
    # panel draws a sigma column, one is added (sigma.png), with the
    # reaching inset where the reaching phase is short
    import re
    sig = [n for n in names if re.fullmatch(r"sigma\d*", n)]
    drawn = {y for f in figures for p in f["panels"] for y in p["y"]}
    if sig and not any(y.startswith("sigma") for y in drawn) and "t" in names:
        tu = meta.get("time_unit", "s")
        panels = [{"x": "t", "y": sig, "xlabel": f"t ({tu})", "ylabel": "$\\sigma$ (units: metrics.json)"}]
        tr = meta.get("reaching_time")
        if isinstance(tr, (int, float)) and 0 < tr < 0.25 * d["t"][-1]:  # the reaching phase, on its own axis
            panels.append(dict(panels[0], zoom_to=4.0 * tr, xlabel=f"t ({tu}), the reaching phase"))
            panels[0]["no_inset"] = True
        figures.append({"file": "sigma.png", "title": "sliding functions", "panels": panels})
    for fig_spec in figures:
        panels = fig_spec["panels"]
        share = (len({p["x"] for p in panels}) == 1 and not any(p.get("xs") for p in panels)
                 and not any("zoom_to" in p for p in panels))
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
            if "zoom_to" in p:  # the reaching phase: the first 4 t_r only, the reaching time marked
                k = d["t"] <= p["zoom_to"]
                dz = Columns(names, [d[n][k] for n in names])
                draw_panel(ax, dz, p, series, pixels, other, None)
                ax.axvline(meta["reaching_time"], color="0.4", lw=0.8, ls="--",
                           label=f"reached, t = {meta['reaching_time']:.3g}")
                ax.legend(fontsize=8.5)
            else:
                draw_panel(ax, d, p, series, pixels, other, meta)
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
    compare, out = None, None
    for a in argv:
        if a.startswith("--compare="):
            compare = a.split("=", 1)[1]
        elif a.startswith("--out="):
            out = a.split("=", 1)[1]
        elif a.startswith("--formats="):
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
    if compare is not None:  # smc compare: RUN_DIR's declared figures, RUN2 overlaid, into OUT/figures
        d2, _ = load(compare)
        names = (os.path.basename(os.path.normpath(run_dir)), os.path.basename(os.path.normpath(compare)))
        if names[0] == names[1]:
            names = (run_dir, compare)
        if not meta.get("figures"):
            print(f"plot_case.py: {run_dir}: the case declares no figures", file=sys.stderr)
            return 1
        return declared(d, meta, out or run_dir, formats, other=(d2, names[1], names[0]))
    if not meta.get("figures"):
        print(f"plot_case.py: {run_dir}: the case declares no figures (metrics.json has no 'figures')", file=sys.stderr)
        return 1
    return declared(d, meta, run_dir, formats)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
