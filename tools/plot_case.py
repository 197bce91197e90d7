"""Draw a run's figures from its trajectory.csv (matplotlib, Agg backend).

Usage: /usr/bin/python3 plot_case.py RUN_DIR
Reads RUN_DIR/trajectory.csv and RUN_DIR/metrics.json (or failure.json),
writes RUN_DIR/figures/*.png named after the thesis figures.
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


def double_integrator(d, meta, run_dir):
    p = meta.get("parameters", {})
    c = p.get("controller.c", 1.0)
    fig, ax = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    ax[0].plot(d["t"], d["x1"], label="$x_1$")
    ax[0].plot(d["t"], d["x2"], label="$x_2$")
    ax[0].set_ylabel("state")
    ax[0].legend()
    ax[0].grid(True)
    ax[0].set_title(f"Fig. 3.5: time response, (3.13) with (3.14) [{title_of(meta)}]")
    ax[1].plot(d["t"], d["u"], lw=0.6, color="C2")
    ax[1].set_ylabel("u")
    ax[1].set_xlabel("t (s)")
    ax[1].grid(True)
    save(fig, run_dir, "fig3_5_time.png")

    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(d["x1"], d["x2"], label="trajectory")
    xs = np.linspace(min(d["x1"].min(), -0.1), max(d["x1"].max(), 0.1), 50)
    ax.plot(xs, -c * xs, "k--", lw=1, label=f"sliding line $x_2 = -{c:g} x_1$")
    ax.plot(d["x1"][0], d["x2"][0], "o", color="C3", label="x(0)")
    ax.set_xlabel("$x_1$")
    ax.set_ylabel("$x_2$")
    ax.grid(True)
    ax.legend()
    ax.set_title(f"Fig. 3.6: phase portrait [{title_of(meta)}]")
    save(fig, run_dir, "fig3_6_phase.png")


def xy_figure(d, meta, run_dir, fig_no, name, ref_label="reference $q_r$", robot_label="robot $q$"):
    fig, ax = plt.subplots(figsize=(6.5, 6))
    ax.plot(d["qrx"], d["qry"], "k--", lw=1.2, label=ref_label)
    ax.plot(d["qx"], d["qy"], color="C0", label=robot_label)
    ax.plot(d["qx"][0], d["qy"][0], "o", color="C3", label="robot start")
    ax.plot(d["qrx"][0], d["qry"][0], "s", color="k", label="reference start")
    ax.set_aspect("equal", "datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"Fig. {fig_no}: x-y plane [{title_of(meta)}]")
    save(fig, run_dir, name)


def wmr_ch4(d, meta, run_dir):
    fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for a, col, lab in zip(ax, ("xe", "ye", "thetae"), ("$x_e$ (m)", "$y_e$ (m)", r"$\theta_e$ (rad)")):
        a.plot(d["t"], d[col])
        a.set_ylabel(lab)
        a.grid(True)
    ax[0].set_title(f"Fig. 4.11: tracking errors (4.5) [{title_of(meta)}]")
    ax[-1].set_xlabel("t (s)")
    save(fig, run_dir, "fig4_11_errors.png")

    xy_figure(d, meta, run_dir, "4.12", "fig4_12_xy.png")

    hw = "wR" in d.dtype.names
    n = 4 if hw else 2
    fig, ax = plt.subplots(n, 1, figsize=(7, 2.2 * n + 1), sharex=True)
    ax[0].plot(d["t"], d["v"], label="v commanded (4.14)")
    ax[1].plot(d["t"], d["omega"], label=r"$\omega$ commanded (4.14)")
    if hw:
        ax[0].plot(d["t"], d["v_actual"], lw=0.8, label="v of the wheels (4.3)")
        ax[1].plot(d["t"], d["omega_actual"], lw=0.8, label=r"$\omega$ of the wheels (4.3)")
        ax[2].plot(d["t"], d["wR"], label="$w_R$")
        ax[2].plot(d["t"], d["wL"], label="$w_L$")
        ax[2].plot(d["t"], d["wR_set"], "--", lw=0.8, label="$w_R^*$")
        ax[2].plot(d["t"], d["wL_set"], "--", lw=0.8, label="$w_L^*$")
        ax[2].set_ylabel("motor (rev/s)")
        ax[3].plot(d["t"], d["uR"], label="$u_R$")
        ax[3].plot(d["t"], d["uL"], label="$u_L$")
        ax[3].set_ylabel("voltage (V)")
    ax[0].set_ylabel("v (m/s)")
    ax[1].set_ylabel(r"$\omega$ (rad/s)")
    for a in ax:
        a.grid(True)
        a.legend(loc="best", fontsize=8)
    ax[0].set_title(f"Fig. 4.13: velocities [{title_of(meta)}]")
    ax[-1].set_xlabel("t (s)")
    save(fig, run_dir, "fig4_13_velocities.png")


CH5_FIGURES = {
    # curve -> [(x-y, errors, controls) figure numbers]
    "lemniscate": [("5_1", "5_2", "5_3")],
    "corner": [("5_4", "5_5", "5_6"), ("5_12", "5_13", "5_14")],
    "experiment": [("5_9", "5_10", "5_11")],
}


def wmr_ch5(d, meta, run_dir):
    p = meta.get("parameters", {})
    curve = p.get("reference.curve", "lemniscate")
    for fxy, ferr, fu in CH5_FIGURES.get(curve, [("5_1", "5_2", "5_3")]):
        xy_figure(d, meta, run_dir, fxy.replace("_", "."), f"fig{fxy}_xy.png",
                  "reference $q_r$ (5.34)", "robot $q$ (5.33)")

        fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
        for a, col, lab in zip(ax, ("x1", "x21", "x22"), ("$x_1$ (m)", "$x_{21}$ (m)", "$x_{22}$ (rad)")):
            a.plot(d["t"], d[col])
            a.set_ylabel(lab)
            a.grid(True)
        ax[0].set_title(f"Fig. {ferr.replace('_', '.')}: tracking errors (5.35) [{title_of(meta)}]")
        ax[-1].set_xlabel("t (s)")
        save(fig, run_dir, f"fig{ferr}_errors.png")

        fig, ax = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
        ax[0].plot(d["t"], d["v"], label="v (5.56)")
        ax[0].plot(d["t"], d["vr"], "k--", lw=0.8, label="$v_r$")
        ax[1].plot(d["t"], d["omega"], label=r"$\omega$ (5.56)")
        ax[1].plot(d["t"], d["omegar"], "k--", lw=0.8, label=r"$\omega_r$")
        ax[0].set_ylabel("v (m/s)")
        ax[1].set_ylabel(r"$\omega$ (rad/s)")
        for a in ax:
            a.grid(True)
            a.legend(loc="best", fontsize=8)
        ax[0].set_title(f"Fig. {fu.replace('_', '.')}: control (v, omega) [{title_of(meta)}]")
        ax[-1].set_xlabel("t (s)")
        save(fig, run_dir, f"fig{fu}_controls.png")


def dc_motor(d, meta, run_dir):
    kind = meta.get("parameters", {}).get("setpoint.kind", "constant")
    fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    ax[0].plot(d["t"], d["w_set"], "k--", lw=1, label="set-point")
    ax[0].plot(d["t"], d["w_m"], label=r"$\omega_m$ (5.62)")
    ax[0].set_ylabel("speed (rad/s)")
    ax[1].plot(d["t"], d["u_v"], color="C2", label="$u_v$")
    ax[1].set_ylabel("voltage (V)")
    ax[2].plot(d["t"], d["i_m"], color="C1", label="$i_m$")
    ax[2].set_ylabel("current (A)")
    for a in ax:
        a.grid(True)
        a.legend(loc="best", fontsize=8)
    ax[0].set_title(f"Fig. 5.8: motor speed loop, {kind} set-point [{title_of(meta)}]")
    ax[-1].set_xlabel("t (s)")
    save(fig, run_dir, f"fig5_8_motor_{kind}.png")


PLOTS = {
    "wmr-ch5": wmr_ch5,
    "dc-motor-ch5": dc_motor,
    "double-integrator": double_integrator,
    "wmr-ch4": wmr_ch4,
    "wmr-ch4-hw": wmr_ch4,
}


def expand(panel, names):
    """The series of a declared panel: (column, label, style, colour) with
    every "{i}" family drawn for i = 1, 2, ... while its column exists; the
    series of one i share the colour C(i-1)."""
    ys = panel["y"]
    labels = panel.get("labels") or ys
    styles = panel.get("styles") or ["-"] * len(ys)
    if len(labels) != len(ys) or len(styles) != len(ys):
        raise ValueError("labels and styles must be as many as the columns")
    out = []
    if not any("{i}" in y for y in ys):
        return [(y, lab, sty, None) for y, lab, sty in zip(ys, labels, styles)]
    i = 1
    while ys[0].replace("{i}", str(i)) in names:
        for y, lab, sty in zip(ys, labels, styles):
            col = y.replace("{i}", str(i))
            if col in names:
                out.append((col, lab.replace("{i}", str(i)), sty, f"C{(i - 1) % 10}"))
        i += 1
    return out


def declared(d, meta, run_dir):
    """The figures a case declares (SystemDef::figures, in metrics.json): no
    per-case code here. Each figure stacks panels of columns against one."""
    for fig_spec in meta["figures"]:
        panels = fig_spec["panels"]
        share = len({p["x"] for p in panels}) == 1
        fig, axes = plt.subplots(len(panels), 1, figsize=(7.5, 2.4 * len(panels) + 1.2), squeeze=False, sharex=share)
        for ax, p in zip(axes[:, 0], panels):
            series = expand(p, d.dtype.names)
            if not series or any(col not in d.dtype.names for col, _, _, _ in series):
                missing = [c for c in p["y"] if c not in d.dtype.names] or p["y"]
                print(f"plot_case.py: {fig_spec['file']}: no column {missing[0]!r} in trajectory.csv", file=sys.stderr)
                return 1
            for col, label, style, colour in series:
                ax.plot(d[p["x"]], d[col], style, color=colour, lw=0.9, label=label)
            ax.set_ylabel(p["ylabel"])
            if not share:
                ax.set_xlabel(p["xlabel"])
            ax.grid(True)
            if len(series) > 1:
                ax.legend(fontsize=7, ncol=3 if len(series) > 4 else 1)
        axes[-1, 0].set_xlabel(panels[-1]["xlabel"])
        axes[0, 0].set_title(f"{fig_spec['title']} [{title_of(meta)}]")
        save(fig, run_dir, fig_spec["file"])
    return 0


def main():
    run_dir = sys.argv[1]
    d, meta = load(run_dir)
    system = meta.get("system")
    if meta.get("figures"):
        return declared(d, meta, run_dir)
    if system not in PLOTS:
        print(f"plot_case.py: no figures for system {system!r}", file=sys.stderr)
        return 1
    PLOTS[system](d, meta, run_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
