"""smc run's MATLAB and figure outputs, checked from Python the way a user
reads them: trajectory.mat with scipy.io.loadmat against trajectory.csv,
the metrics struct against metrics.json, every figure format, re-plotting
with tools/plot_case.py, and bad formats refused. Run by CTest
(python_outputs) with Debian's /usr/bin/python3 -m pytest; SMC_BINARY and
SMC_SOURCE_DIR come from CTest's environment."""
import json
import os
import subprocess

import numpy as np
import pytest
import scipy.io

SMC = os.environ["SMC_BINARY"]
SRC = os.environ["SMC_SOURCE_DIR"]


def run(*args, check=True):
    p = subprocess.run([SMC, "run", *args], capture_output=True, text=True)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def read_csv(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    return names, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


@pytest.fixture(scope="module")
def cstr_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "cstr"
    run("cstr", "--set", "sim.T=5", "--format", "csv,mat", "--figures", "png,pdf,svg", "--out", str(out))
    return out


def test_mat_has_one_variable_per_column_equal_to_the_csv(cstr_run):
    names, csv = read_csv(cstr_run / "trajectory.csv")
    m = scipy.io.loadmat(cstr_run / "trajectory.mat")
    assert [str(c[0]) for c in m["columns"][0]] == names
    for i, n in enumerate(names):
        v = m[n]
        assert v.shape == (csv.shape[0], 1), n
        # the CSV has 15 significant digits, the MAT file every bit
        np.testing.assert_allclose(v[:, 0], csv[:, i], rtol=1e-14, atol=1e-300, err_msg=n)


def test_mat_metrics_struct_equals_metrics_json(cstr_run):
    meta = json.load(open(cstr_run / "metrics.json"))
    m = scipy.io.loadmat(cstr_run / "trajectory.mat", squeeze_me=True, struct_as_record=False)["metrics"]
    checked = 0
    for k, v in meta.items():
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            continue
        got = getattr(m, k)
        if isinstance(v, str):
            assert got == v, k
        else:
            assert float(got) == pytest.approx(float(v), rel=0, abs=0), k
        checked += 1
    assert checked >= 5
    # nested objects become structs, keys made identifiers ("sim.T" -> sim_T)
    assert float(m.parameters.sim_T) == 5.0


def test_every_column_has_its_unit_and_meaning_in_json_and_mat(cstr_run):
    names, _ = read_csv(cstr_run / "trajectory.csv")
    cols = json.load(open(cstr_run / "metrics.json"))["columns"]
    assert [c["name"] for c in cols] == names
    units = {c["name"]: c["unit"] for c in cols}
    assert units["t"] == "h" and units["CA2"] == "kmol/m^3" and units["T3"] == "K" and units["Q1"] == "kJ/h"
    assert "tank 2" in cols[names.index("CA2")]["meaning"]
    m = scipy.io.loadmat(cstr_run / "trajectory.mat", squeeze_me=True, struct_as_record=False)["metrics"]
    got = [(c.name, c.unit, c.meaning) for c in m.columns]
    assert got == [(c["name"], c["unit"], c["meaning"]) for c in cols]


def test_every_figure_format_is_written(cstr_run):
    figs = sorted(os.listdir(cstr_run / "figures"))
    stems = {os.path.splitext(f)[0] for f in figs}
    assert stems == {"fig6_1_states", "fig6_2_inputs", "cstr_phase", "sigma"}  # sigma: every case's sliding functions
    for s in stems:
        assert open(cstr_run / "figures" / f"{s}.png", "rb").read(8) == b"\x89PNG\r\n\x1a\n"
        assert open(cstr_run / "figures" / f"{s}.pdf", "rb").read(5) == b"%PDF-"
        assert b"<svg" in open(cstr_run / "figures" / f"{s}.svg", "rb").read(2000)
    # the plotter's temporary files are gone
    assert not [f for f in os.listdir(cstr_run) if f.startswith(".plot")]


def test_mat_only_still_draws_figures_and_writes_no_csv(tmp_path):
    out = tmp_path / "matonly"
    run("double-integrator-bl", "--format", "mat", "--out", str(out))
    assert not (out / "trajectory.csv").exists()
    m = scipy.io.loadmat(out / "trajectory.mat")
    assert m["t"].shape[1] == 1 and m["t"][0, 0] == 0.0
    assert any(f.endswith(".png") for f in os.listdir(out / "figures"))


def test_replot_a_run_folder_in_another_format(cstr_run, tmp_path):
    p = subprocess.run(["/usr/bin/python3", os.path.join(SRC, "tools", "plot_case.py"), str(cstr_run),
                        "--formats=svg"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    bad = subprocess.run(["/usr/bin/python3", os.path.join(SRC, "tools", "plot_case.py"), str(cstr_run),
                          "--formats=jpg"], capture_output=True, text=True)
    assert bad.returncode == 2 and "jpg is not one of png, pdf, svg" in bad.stderr


@pytest.mark.parametrize("args,message", [(["--format", "xlsx"], "--format"), (["--figures", "gif"], "--figures")])
def test_unknown_formats_are_bad_input(tmp_path, args, message):
    out = tmp_path / "bad"
    p = run("cstr", *args, "--out", str(out), check=False)
    assert p.returncode == 2
    assert message in p.stderr
    assert not out.exists()


def test_figures_a_control_engineer_reads(tmp_path):
    """The generic plotter: TeX legend labels for bare column names, every
    case a figure of its sliding functions with the reaching phase on its own
    axis, and the time a declared condition is broken marked."""
    import sys
    sys.path.insert(0, os.path.join(SRC, "tools"))
    import plot_case
    from matplotlib.figure import Figure
    assert plot_case.tex_label("sigma1") == "$\\sigma_{1}$" and plot_case.tex_label("x21") == "$x_{21}$"
    assert plot_case.tex_label("Phi") == "$\\Phi$" and plot_case.tex_label("gap 1") == "gap 1"
    # the platoon breaks (6.61): the figure marks where
    run("ahs-platoon6", "--set", "sim.T=2", "--out", str(tmp_path / "p"))
    meta = json.load(open(tmp_path / "p" / "metrics.json"))
    (v,) = [x for x in meta["violations"] if x["condition"] == "safe spacing (6.61)"]
    assert 0 < v["t"] < 2
    ax = Figure().subplots()
    plot_case.mark_events(ax, meta, "t")
    (line,) = [ln for ln in ax.lines if "(6.61)" in ln.get_label()]
    assert line.get_xdata()[0] == v["t"]
    # a case whose figures draw no sigma gets sigma.png: the run and the reaching phase
    run("wmr-ch5-lemniscate-nominal", "--set", "sim.T=3", "--out", str(tmp_path / "w"))
    assert (tmp_path / "w" / "figures" / "sigma.png").exists()
    d, m = plot_case.load(str(tmp_path / "w"))
    assert 0 < m["reaching_time"] < 0.25 * d["t"][-1]
