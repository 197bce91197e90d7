"""The Python module smc (pybind11), as a python-control user calls it:
runs agree with the smc command's files, overrides, errors with the
command's messages, verify's records, and the design tools on numpy arrays
checked against what they promise (python-control's test values where it
has them). Run by CTest (python_module) with PYTHONPATH=build/<preset>/python."""
import json
import os
import subprocess

import numpy as np
import pytest

import smc

SMC = os.environ["SMC_BINARY"]


def test_cases_lists_every_builtin_case():
    names = [c["name"] for c in smc.cases()]
    listed = [l.split()[0] for l in subprocess.run([SMC, "list"], capture_output=True, text=True).stdout.splitlines()]
    assert names == listed
    assert all(c["thesis"] and c["title"] and c["system"] for c in smc.cases())


def test_run_matches_the_command_line(tmp_path):
    r = smc.run("wmr-ch5-lemniscate-uncertain", {"sim.T": 3})
    subprocess.run([SMC, "run", "wmr-ch5-lemniscate-uncertain", "--set", "sim.T=3", "--no-figures", "--out",
                    str(tmp_path / "cli")], check=True, capture_output=True)
    meta = json.load(open(tmp_path / "cli" / "metrics.json"))
    assert r.ok and r.status == "completed"
    assert r.metrics["reaching_time"] == meta["reaching_time"]
    assert r.metrics["final_state_norm"] == meta["final_state_norm"]
    with open(tmp_path / "cli" / "trajectory.csv") as f:
        names = f.readline().strip().split(",")
    csv = np.loadtxt(tmp_path / "cli" / "trajectory.csv", delimiter=",", skiprows=1)
    assert r.columns == names
    for i, n in enumerate(names):
        np.testing.assert_allclose(r[n], csv[:, i], rtol=1e-14, atol=1e-300, err_msg=n)
    assert r.t[0] == 0.0 and r.t[-1] == pytest.approx(3.0)
    assert isinstance(r["sigma1"], np.ndarray) and r["sigma1"].dtype == np.float64


def test_save_writes_the_folder_smc_run_writes_with_figures_drawn_in_process(tmp_path):
    r = smc.run("cstr", {"sim.T": 0.3})
    assert r.save(str(tmp_path / "py"), formats=["csv", "mat"], figures=["png", "svg"]) == str(tmp_path / "py")
    subprocess.run([SMC, "run", "cstr", "--set", "sim.T=0.3", "--format", "csv,mat", "--figures", "png,svg", "--out",
                    str(tmp_path / "cli")], check=True, capture_output=True)
    py, cli = tmp_path / "py", tmp_path / "cli"
    assert sorted(os.listdir(py)) == sorted(os.listdir(cli))
    assert sorted(os.listdir(py / "figures")) == sorted(os.listdir(cli / "figures"))
    assert open(py / "trajectory.csv").read() == open(cli / "trajectory.csv").read()
    a, b = json.load(open(py / "metrics.json")), json.load(open(cli / "metrics.json"))
    for m in (a, b):
        m.pop("wall_seconds")
    assert a == b
    assert open(py / "figures" / "fig6_2_inputs.png", "rb").read(8) == b"\x89PNG\r\n\x1a\n"
    # saved again: smc's own folder, its run files replaced, the user's kept
    (py / "notes.txt").write_text("mine")
    r.save(str(py), figures=[])
    assert (py / "notes.txt").read_text() == "mine"


def test_save_refuses_a_folder_of_the_users_files_and_bad_formats(tmp_path):
    r = smc.run("double-integrator-bl", {"sim.T": 0.1})
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "data.csv").write_text("keep")
    with pytest.raises(smc.InputError):
        r.save(str(mine))
    assert os.listdir(mine) == ["data.csv"] and (mine / "data.csv").read_text() == "keep"
    with pytest.raises(smc.InputError, match="figures = jpg is not one of png, pdf, svg"):
        r.save(str(tmp_path / "x"), figures=["jpg"])
    with pytest.raises(smc.InputError, match="formats = xls"):
        r.save(str(tmp_path / "x"), formats=["xls"])
    assert not (tmp_path / "x").exists()
    r.save(str(mine), force=True, figures=[])  # force: written beside the user's file
    assert (mine / "data.csv").read_text() == "keep" and (mine / "trajectory.csv").exists()


def test_keyword_overrides_and_yaml_text():
    a = smc.run("cstr", sim__T=0.5)
    assert a.t[-1] == pytest.approx(0.5)
    # a scenario given as YAML text: the built-in file's text, renamed
    text = open(os.path.join(os.environ["SMC_SOURCE_DIR"], "cases", "double-integrator-bl.yaml")).read()
    b = smc.run(text, {"sim.T": 0.2})
    c = smc.run("double-integrator-bl", {"sim.T": 0.2})
    assert b.ok and b.t[-1] == pytest.approx(0.2)
    np.testing.assert_array_equal(b["x1"], c["x1"])


def test_errors_carry_the_command_line_message(tmp_path):
    with pytest.raises(smc.InputError) as e:
        smc.run("cstr", {"sim.T": -1})
    cli = subprocess.run([SMC, "run", "cstr", "--set", "sim.T=-1", "--out", str(tmp_path / "x")],
                         capture_output=True, text=True)
    assert cli.returncode == 2
    # the command's message, with the override named as the Python argument it came from
    assert str(e.value).replace("overrides['sim.T'] = -1", "--set sim.T=-1") in cli.stderr
    assert issubclass(smc.InputError, ValueError) and issubclass(smc.DesignError, ValueError)
    with pytest.raises(KeyError):
        smc.run("cstr", sim__T=0.01)["no_such_column"]


def test_a_failed_run_returns_its_trajectory():
    r = smc.run("wmr-ch4-circle-hw", {"hardware.setpoint_limit": "clip"})
    assert not r.ok and r.message and "(4.8)" in r.message
    assert len(r.t) > 1


def test_verify_returns_condition_records():
    v = smc.verify("cstr")
    assert v and {"id", "equation", "verdict", "margin"} <= set(v[0])
    assert {c["verdict"] for c in v} <= {"holds", "fails", "unknown"}


# ---- design tools on numpy arrays ----

def test_place_python_control_testPlace():
    A = np.array([[1.380, -0.2077, 6.715, -5.676], [-0.5814, -4.290, 0, 0.6750],
                  [1.067, 4.273, -6.654, 5.893], [0.0480, 4.273, 1.343, -2.104]])
    B = np.array([[0, 5.679], [1.136, 1.136], [0, 0], [-3.146, 0]])
    P = np.array([-0.5 + 1j, -0.5 - 1j, -5.0566, -8.6659])
    K = smc.place(A, B, P)
    np.testing.assert_array_almost_equal(np.sort_complex(np.linalg.eigvals(A - B @ K)), np.sort_complex(P), 10)
    with pytest.raises(smc.DesignError, match="more than rank B = 2"):
        smc.place(A, B, [-0.5, -0.5, -0.5, -8.6659])
    with pytest.raises(smc.DesignError, match="B must have n = 4 rows"):
        smc.place(A, B[1:, :], P)


def test_acker_place_varga_lyap_lqr_care_ctrb_regular_form():
    A = np.array([[1.0, -2.0], [3.0, -4.0]])
    b = np.array([[5.0], [7.0]])
    K = smc.place_varga(A, b, [-2, -2])
    np.testing.assert_allclose(np.linalg.eigvals(A - b @ K), [-2, -2], atol=1e-6)
    k = smc.acker(A, b[:, 0], [-3, -4])
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A - b @ k.reshape(1, 2)).real), [-4, -3], atol=1e-10)
    Q = np.array([[3.0, 1.0], [1.0, 1.0]])
    Ast = np.array([[-1.0, 1.0], [-1.0, 0.0]])
    P = smc.lyap(Ast, Q)
    np.testing.assert_allclose(Ast.T @ P + P @ Ast, -Q, atol=1e-13)
    P2, sep, ferr = smc.lyap_solve(Ast, Q)
    np.testing.assert_array_equal(P, P2)
    assert sep > 0 and 0 <= ferr < 1e-10
    Kl, S, E = smc.lqr(np.zeros((1, 1)), np.ones((1, 1)), np.array([[10.0]]), np.array([[2.0]]))
    assert S[0, 0] == pytest.approx(np.sqrt(20)) and Kl[0, 0] == pytest.approx(np.sqrt(20) / 2)
    assert E[0].real == pytest.approx(-np.sqrt(20) / 2)
    Ac = np.array([[-2.0, -1.0], [-1.0, -1.0]])
    Bc = np.array([[1.0, 0.0], [0.0, 4.0]])
    X, L, G = smc.care(Ac, Bc, np.array([[0.0, 0.0], [0.0, 1.0]]))
    np.testing.assert_allclose(Ac.T @ X + X @ Ac - X @ Bc @ Bc.T @ X + np.diag([0.0, 1.0]), 0, atol=1e-12)
    np.testing.assert_allclose(G, Bc.T @ X, atol=1e-12)
    np.testing.assert_array_equal(smc.ctrb(A, b), np.hstack([b, A @ b]))
    B3 = np.array([[1.0], [2.0], [2.0]])
    T = smc.regular_form(B3)
    np.testing.assert_allclose((T @ B3)[:2, 0], 0, atol=1e-14)
    with pytest.raises(smc.DesignError, match="Q must be symmetric"):
        smc.lyap(Ast, np.array([[1.0, 2.0], [0.0, 1.0]]))


def test_version_params_and_python_words():
    assert smc.__version__ == subprocess.run([SMC, "--version"], capture_output=True, text=True).stdout.split()[1]
    keys = {p["key"]: p for p in smc.params("cart-pole", {"controller.eta": 3})}
    assert keys["controller.eta"]["value"] == 3.0 and keys["controller.eta"]["unit"] == "m/s^2"
    assert "boundary-layer" in keys["controller.switching"]["choices"]
    # a bad override is named as the Python argument, not as --set
    with pytest.raises(smc.InputError, match=r"overrides\['sim.T'\] = -1: sim.T = -1 must be > 0") as e:
        smc.run("cart-pole", {"sim.T": -1})
    assert "--set" not in str(e.value)
    with pytest.raises(smc.InputError, match=r"did you mean 'controller.eps'"):
        smc.run("cart-pole", controller__epsilon=0.1)
    with pytest.raises(smc.InputError, match=r"unknown case 'cstrr' \(did you mean 'cstr'\?\)"):
        smc.run("cstrr")


def test_design_shapes_as_python_control():
    A = np.array([[1.0, -2.0], [3.0, -4.0]])
    b = np.array([[5.0], [7.0]])
    # acker and place both return K of shape (m, n), as python-control does
    Ka = smc.acker(A, b, [-3, -4])
    Kp = smc.place(A, b, [-3, -4])
    assert isinstance(Ka, np.ndarray) and Ka.shape == (1, 2) and Kp.shape == (1, 2)
    np.testing.assert_allclose(Ka, Kp, rtol=1e-10)
    np.testing.assert_allclose(smc.acker(A, b[:, 0], [-3, -4]), Ka)  # b as a 1-D array too
    # lqr with a scalar R (and Q): that multiple of the identity
    K1, S1, _ = smc.lqr(np.zeros((1, 1)), np.ones((1, 1)), 10.0, 2.0)
    K2, S2, _ = smc.lqr(np.zeros((1, 1)), np.ones((1, 1)), np.array([[10.0]]), np.array([[2.0]]))
    np.testing.assert_array_equal(K1, K2)
    assert isinstance(K1, np.ndarray) and K1.shape == (1, 1)
    # place names the user's poles, not the internally scaled ones
    A3 = 100.0 * np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -2.0, -3.0]])
    B3 = np.array([[0.0], [0.0], [1.0]])
    with pytest.raises(smc.DesignError, match=r"-1\+2i has no conjugate"):
        smc.place(A3, B3, [-1 + 2j, -3, -4])


def test_sweep_writes_the_files_of_the_command_line(tmp_path):
    s = smc.sweep("wmr-ch5-lemniscate-uncertain", 4, seed=9, out=str(tmp_path / "py"),
                  overrides={"controller.eta": [4, 5], "controller.k1": (0.9, 1.1)}, threads=2)
    subprocess.run([SMC, "sweep", "wmr-ch5-lemniscate-uncertain", "--samples", "4", "--seed", "9", "--set",
                    "controller.eta=4,5", "--set", "controller.k1=0.9:1.1", "--no-figures", "--out",
                    str(tmp_path / "cli")], check=True, capture_output=True)
    for f in ("sweep.csv", "traces.csv"):
        assert open(tmp_path / "py" / f).read() == open(tmp_path / "cli" / f).read()
    assert s["samples"] == 8 and s["robustness"]["completed"] == {"count": 8, "of": 8}
    assert s["dir"] == str(tmp_path / "py")
    cli = json.load(open(tmp_path / "cli" / "summary.json"))
    assert s["quantiles"] == cli["quantiles"]
    # an existing sweep is continued only when asked, and then runs nothing
    with pytest.raises(Exception, match="resume"):
        smc.sweep("wmr-ch5-lemniscate-uncertain", 4, seed=9, out=str(tmp_path / "py"),
                  overrides={"controller.eta": [4, 5], "controller.k1": (0.9, 1.1)})
    again = smc.sweep("wmr-ch5-lemniscate-uncertain", 4, seed=9, out=str(tmp_path / "py"), resume=True,
                      overrides={"controller.eta": [4, 5], "controller.k1": (0.9, 1.1)})
    assert again["quantiles"] == s["quantiles"]
    with pytest.raises(smc.InputError, match="lo <= hi"):
        smc.sweep("cart-pole", 2, controller__eta=(3, 1), out=str(tmp_path / "bad"))
    assert not (tmp_path / "bad").exists()
