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


def vehicles_in(d):
    n = 0
    while f"x{n + 1}1" in d.dtype.names:
        n += 1
    return n


def platoon(d, meta, run_dir):
    n = vehicles_in(d)
    t = d["t"]
    fig, ax = plt.subplots(3, 1, figsize=(7.5, 7.5), sharex=True)
    for k, lab in enumerate(("$x_{i1}$ spacing error (m)", "$x_{i2}$ speed error (m/s)", "$x_{i3}$ (kN)")):
        for i in range(1, n + 1):
            ax[k].plot(t, d[f"x{i}{k + 1}"], lw=0.9, label=f"car {i}")
        ax[k].set_ylabel(lab)
        ax[k].grid(True)
    ax[0].legend(fontsize=7, ncol=3)
    ax[0].set_title(f"Fig. 6.3: states (6.62)-(6.64) [{title_of(meta)}]")
    ax[-1].set_xlabel("t (s)")
    save(fig, run_dir, "fig6_3_states.png")
    for fig_no, col, ylab, name in (("6.4", "v", "speed (m/s)", "fig6_4_velocities.png"),
                                    ("6.5", "f", "force f_i (N)", "fig6_5_forces.png"),
                                    ("6.7", "u", "input u_i (N)", "fig6_7_inputs.png")):
        fig, ax = plt.subplots(figsize=(7.5, 4.5))
        for i in range(1, n + 1):
            ax.plot(t, d[f"{col}{i}"], lw=0.9, label=f"car {i}")
        ax.set_ylabel(ylab)
        ax.set_xlabel("t (s)")
        ax.grid(True)
        ax.legend(fontsize=7, ncol=3)
        ax.set_title(f"Fig. {fig_no} [{title_of(meta)}]")
        save(fig, run_dir, name)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for i in range(1, n + 1):
        line, = ax.plot(t, d[f"gap{i}"], lw=0.9, label=f"gap {i}")
        ax.plot(t, d[f"safe{i}"], "--", lw=0.8, color=line.get_color())
    ax.set_ylabel("distance (m); dashed: safe distance (6.61)")
    ax.set_xlabel("t (s)")
    ax.grid(True)
    ax.legend(fontsize=7, ncol=3)
    ax.set_title(f"Fig. 6.6: gaps and safe distances [{title_of(meta)}]")
    save(fig, run_dir, "fig6_6_gaps.png")


def cstr(d, meta, run_dir):
    t = d["t"]
    fig, ax = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    for i in (1, 2, 3):
        ax[0].plot(t, d[f"CA{i}"], label=f"$C_{{A{i}}}$")
        ax[1].plot(t, d[f"T{i}"], label=f"$T_{i}$")
    ax[0].set_ylabel("concentration (kmol/m$^3$)")
    ax[1].set_ylabel("temperature (K)")
    for a in ax:
        a.grid(True)
        a.legend(fontsize=8)
    ax[0].set_title(f"Fig. 6.1: CSTR states (3.89)-(3.94) [{title_of(meta)}]")
    ax[-1].set_xlabel("t (h)")
    save(fig, run_dir, "fig6_1_states.png")
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for i in (1, 2, 3):
        ax.plot(t, d[f"Q{i}"], label=f"$Q_{i}$")
    ax.set_ylabel("heat rate Q_i (kJ/h)")
    ax.set_xlabel("t (h)")
    ax.grid(True)
    ax.legend(fontsize=8)
    ax.set_title(f"Fig. 6.2: control inputs (6.28) [{title_of(meta)}]")
    save(fig, run_dir, "fig6_2_inputs.png")


PLOTS = {
    "cstr": cstr,
    "ahs-platoon": platoon,
    "wmr-ch5": wmr_ch5,
    "dc-motor-ch5": dc_motor,
    "double-integrator": double_integrator,
    "wmr-ch4": wmr_ch4,
    "wmr-ch4-hw": wmr_ch4,
}


def declared(d, meta, run_dir):
    """The figures a case declares (SystemDef::figures, in metrics.json): no
    per-case code here. Each figure stacks panels of columns against one."""
    for fig_spec in meta["figures"]:
        panels = fig_spec["panels"]
        fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.4 * len(panels) + 0.8), squeeze=False)
        for ax, p in zip(axes[:, 0], panels):
            for col in p["y"]:
                if col not in d.dtype.names:
                    print(f"plot_case.py: {fig_spec['file']}: no column {col!r} in trajectory.csv", file=sys.stderr)
                    return 1
                ax.plot(d[p["x"]], d[col], label=col)
            ax.set_xlabel(p["xlabel"])
            ax.set_ylabel(p["ylabel"])
            ax.grid(True)
            if len(p["y"]) > 1:
                ax.legend(fontsize=8)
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
