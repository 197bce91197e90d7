"""A plant given as Python functions (smc.Plant) under the toolkit's GRF SMC
(smc.GrfSmc, the library's (5.27)) and engine (smc.simulate): the cart-pole
written in Python reproduces the built-in C++ case `cart-pole` (the same
model, bounds, realisations and law), a pendulum reaches its surface within
||sigma0||/eta (5.32) and keeps the reaching condition, and bad input is
refused with messages that name the Python arguments. Run by CTest
(python_plant) with PYTHONPATH=build/<preset>/python."""
import math

import numpy as np
import pytest

import smc


def cart_pole_in_python(case):
    """cases/cart_pole.cpp, line for line: x = (p, theta, w, v), G = (0, 0, 0, 1)."""
    P = {p["key"]: p["value"] for p in smc.params(case)}
    l, g = P["plant.l"], P["plant.g"]
    m0, m1, d1 = P["uncertainty.mu0"], P["uncertainty.mu1"], P["uncertainty.delta1"]

    def f(t, x):
        th_dot = (x[2] - math.cos(x[1]) * x[3]) / l
        return np.array([x[3], th_dot, g * math.sin(x[1]) - math.sin(x[1]) * th_dot * x[3], 0.0])

    def gfun(t, x):
        return np.array([[0.0], [0.0], [0.0], [1.0]])

    mu = lambda t, x: m0 + m1 * abs(x[3])
    delta = lambda t, x: d1 * abs(math.sin(x[1]))

    def dxdt(t, x, u):  # the realisations Phi = 0.9 mu sin 3t, Psi_w = 0.9 delta cos 2t / l
        Phi = 0.9 * mu(t, x) * math.sin(3.0 * t)
        Psi_w = 0.9 * delta(t, x) * math.cos(2.0 * t) / l
        dx = f(t, x) + gfun(t, x)[:, 0] * (u[0] + Phi)
        dx[2] += l * Psi_w
        return dx

    plant = smc.Plant(f, gfun, states=["p", "theta", "w", "v"], inputs=["u"], dxdt=dxdt, name="cart_pole_py")
    A11 = np.array([[0, 0, 0], [0, 0, 1 / l], [0, g, 0]])
    A12 = np.array([[1], [-1 / l], [0]])
    K = smc.place(A11, A12, [P["design.pole1"], P["design.pole2"], P["design.pole3"]])
    C = np.hstack([np.ravel(K), [1.0]])  # sigma = v + K (p, theta, w) (5.9)
    law = smc.GrfSmc(C, eta=P["controller.eta"], mu=mu, delta=delta, switching=P["controller.switching"],
                     eps=P["controller.eps"])
    th0, v0 = P["initial.theta"], P["initial.v"]
    x0 = [P["initial.p"], th0, l * P["initial.theta_dot"] + math.cos(th0) * v0, v0]
    return plant, law, x0, P


def test_the_cart_pole_in_python_reproduces_the_cpp_case():
    ref = smc.run("cart-pole")
    plant, law, x0, P = cart_pole_in_python("cart-pole")
    r = smc.simulate(plant, law, x0, T=P["sim.T"])
    assert r.ok, r.message
    assert r.columns == ["t", "p", "theta", "w", "v", "u", "sigma"]
    np.testing.assert_array_equal(r.t, ref.t)
    # the same equations in another order of operations: equal to rounding,
    # amplified by the adaptive steps (rtol 1e-9) and the boundary layer's slope 1/eps
    for c in ["p", "theta", "w", "v", "u", "sigma"]:
        np.testing.assert_allclose(r[c], ref[c], rtol=0, atol=1e-6 * max(1.0, np.max(np.abs(ref[c]))), err_msg=c)
    assert r.metrics["reaching_time"] == pytest.approx(ref.metrics["reaching_time"], abs=2e-3)
    assert r.metrics["reaching_bound"] == pytest.approx(ref.metrics["reaching_bound"], rel=1e-12)
    assert r.metrics["rhs_evaluations"] == pytest.approx(ref.metrics["rhs_evaluations"], rel=0.01)


def pendulum(b=0.38, D=0.5):
    g, l, m, b0, db = 9.81, 0.5, 0.2, 0.3, 0.1
    f = lambda t, x: [x[1], -(g / l) * math.sin(x[0]) - b0 * x[1]]
    gfun = lambda t, x: [[0.0], [1.0 / (m * l * l)]]
    dxdt = lambda t, x, u: [x[1], -(g / l) * math.sin(x[0]) - b * x[1] + u[0] / (m * l * l) + 0.9 * D * math.sin(3 * t)]
    mu = lambda t, x: m * l * l * (db * abs(x[1]) + D)  # ||Phi|| <= mu (5.3)
    return smc.Plant(f, gfun, states=["theta", "omega"], inputs=["u"], dxdt=dxdt, name="pendulum"), mu


def test_a_python_pendulum_reaches_within_the_bound_and_keeps_the_reaching_condition(tmp_path):
    plant, mu = pendulum()
    eta, eps = 1.0, 0.02
    law = smc.GrfSmc([2.0, 1.0], eta=eta, mu=mu, eps=eps)  # sigma = omega + 2 theta
    r = smc.simulate(plant, law, [1.0, 0.0], T=5.0)
    assert r.ok and r.status == "completed"
    assert r.metrics["sigma0_norm"] == pytest.approx(2.0)
    assert 0 < r.metrics["reaching_time"] <= r.metrics["reaching_bound"]  # (5.32)
    # sigma sigma' <= -eta |sigma| while |sigma| > eps (the ideal law's rate; the layer softens it inside)
    s, t = r["sigma"], r.t
    ds = np.gradient(s, t)
    out = np.abs(s) > 2 * eps
    assert np.all(s[out] * ds[out] <= -0.95 * eta * np.abs(s[out]))
    assert np.max(np.abs(s[t > r.metrics["reaching_time"] + 0.01])) <= eps * 1.01
    # the run folder with figures, as smc.run's Result writes it
    r.save(str(tmp_path / "run"))
    assert (tmp_path / "run" / "figures" / "pendulum_states.png").exists()
    assert (tmp_path / "run" / "trajectory.csv").read_text().splitlines()[0] == "t,theta,omega,u,sigma"


def test_sampled_mode_holds_the_input():
    plant, mu = pendulum()
    r = smc.simulate(plant, smc.GrfSmc([2.0, 1.0], mu=mu, eps=0.02), [1.0, 0.0], T=1.0, mode="sampled", Ts=0.01)
    assert r.ok
    u, t = r["u"], r.t
    for k in range(10, 90):  # constant on each [k Ts, (k+1) Ts)
        seg = u[(t >= k * 0.01 + 1e-9) & (t < (k + 1) * 0.01 - 1e-9)]
        assert np.ptp(seg) == 0.0


def test_two_inputs():
    # two decoupled double integrators, sigma_i = v_i + x_i
    f = lambda t, x: [x[2], x[3], 0.0, 0.0]
    gfun = lambda t, x: [[0, 0], [0, 0], [1, 0], [0, 1]]
    plant = smc.Plant(f, gfun, states=4, inputs=2)
    law = smc.GrfSmc([[1, 0, 1, 0], [0, 1, 0, 1]], eta=[1.0, 2.0], eps=1e-2)
    r = smc.simulate(plant, law, [1.0, -1.0, 0.0, 0.0], T=3.0)
    assert r.ok and r.columns == ["t", "x1", "x2", "x3", "x4", "u1", "u2", "sigma1", "sigma2"]
    assert r.metrics["reaching_time"] <= r.metrics["reaching_bound"]


def test_bad_input_names_the_python_argument():
    plant, mu = pendulum()
    law = smc.GrfSmc([2.0, 1.0], mu=mu)
    with pytest.raises(smc.InputError, match=r"x0 has 3 entries; the plant has 2 states \(theta, omega\)"):
        smc.simulate(plant, law, [1.0, 0.0, 0.0])
    with pytest.raises(smc.InputError, match=r"sigma is 1x3; the plant has 1 inputs and 2 states"):
        smc.simulate(plant, smc.GrfSmc([1.0, 2.0, 3.0]), [1.0, 0.0])
    with pytest.raises(smc.InputError, match=r"rosenbrock4"):
        smc.simulate(plant, law, [1.0, 0.0], solver="rosenbrock4")
    with pytest.raises(smc.InputError, match=r"eta\[0\] = -1 must be > 0 \(the reaching condition \(5.32\)\)"):
        smc.GrfSmc([2.0, 1.0], eta=-1.0)
    with pytest.raises(smc.InputError, match=r"switching = 'sgn' is not one of sign, unit-vector"):
        smc.GrfSmc([2.0, 1.0], switching="sgn")
    bad = smc.Plant(lambda t, x: [x[1]], lambda t, x: [[0.0], [1.0]], states=["a", "b"], inputs=1)
    with pytest.raises(smc.InputError, match=r"Plant f\(t, x\) returned shape \(1,\), expected \(2,\)"):
        smc.simulate(bad, law, [1.0, 0.0])
    with pytest.raises(smc.InputError, match=r"f must be a function"):
        smc.Plant(3.0, lambda t, x: x, states=2, inputs=1)
    with pytest.raises(smc.InputError, match=r"name = '../x': letters, digits"):
        smc.Plant(lambda t, x: x, lambda t, x: x, states=2, inputs=1, name="../x")
    with pytest.raises(smc.InputError, match=r"the name 'sigma' is used twice"):
        smc.Plant(lambda t, x: x, lambda t, x: x, states=["theta", "sigma"], inputs=1)
    with pytest.raises(smc.InputError, match=r"mu must be a number >= 0 or a function"):
        smc.GrfSmc([2.0, 1.0], mu="big")


def test_a_python_error_in_the_plant_is_raised():
    def f(t, x):
        if t > 0.5:
            raise RuntimeError("my model broke at t > 0.5")
        return [x[1], 0.0]
    plant = smc.Plant(f, lambda t, x: [[0.0], [1.0]], states=2, inputs=1)
    with pytest.raises(RuntimeError, match="my model broke"):
        smc.simulate(plant, smc.GrfSmc([1.0, 1.0]), [1.0, 0.0], T=1.0)


def coupled_pendulums(k=0.6):
    """Two pendulums coupled through a bounded torque k sin(theta_j - theta_i)
    that neither law sees: subsystem i's nominal model is its own pendulum,
    f_i = (omega_i, -a sin theta_i), g_i = (0, 1), and its law bounds the
    coupling by mu_i = k (matched, (5.2)), a function of nothing it cannot read."""
    a = 2.0
    seen = {1: set(), 2: set()}

    def sub(i):
        def f(t, x):
            seen[i].add(len(x))  # what the law of subsystem i is handed
            return np.array([x[1], -a * math.sin(x[0])])

        return smc.Plant(f, lambda t, x: np.array([[0.0], [1.0]]), states=[f"th{i}", f"w{i}"], inputs=[f"u{i}"],
                         name=f"p{i}")

    def dxdt(t, x, u):  # the stacked plant with the coupling
        th1, w1, th2, w2 = x
        return np.array([w1, -a * math.sin(th1) + u[0] + k * math.sin(th2 - th1),
                         w2, -a * math.sin(th2) + u[1] + k * math.sin(th1 - th2)])

    plant = smc.Interconnected([sub(1), sub(2)], dxdt=dxdt, name="pendulums")
    return plant, seen, k


def test_a_decentralised_law_on_an_interconnected_python_plant_reaches_every_surface_within_its_bound():
    plant, seen, k = coupled_pendulums()
    eta, eps = [1.0, 1.5], 0.02
    law = smc.Decentralised([smc.GrfSmc([2.0, 1.0], eta=eta[0], mu=k, eps=eps),
                             smc.GrfSmc([1.0, 1.0], eta=eta[1], mu=k, eps=eps)])
    x0 = [1.0, 0.0, -0.5, -0.5]
    r = smc.simulate(plant, law, x0, T=5.0)
    assert r.ok, r.message
    assert r.columns == ["t", "th1", "w1", "th2", "w2", "u1", "u2", "sigma_p1", "sigma_p2"]
    assert seen == {1: {2}, 2: {2}}  # each law saw its own state only
    # (5.32) per subsystem: ||sigma_i(0)|| / eta_i; the run reaches within the largest
    s1_0, s2_0 = 2.0 * x0[0] + x0[1], x0[2] + x0[3]
    assert r.metrics["reaching_bound"] == pytest.approx(max(abs(s1_0) / eta[0], abs(s2_0) / eta[1]))
    assert 0 < r.metrics["reaching_time"] <= r.metrics["reaching_bound"]
    # the reaching condition of each subsystem despite the coupling it does not see,
    # and each reaches within its own ||sigma_i(0)|| / eta_i
    t = r.t
    for name, e, s0 in (("sigma_p1", eta[0], s1_0), ("sigma_p2", eta[1], s2_0)):
        s = r[name]
        reached = t[np.argmax(np.abs(s) <= eps)]
        assert 0 < reached <= abs(s0) / e, name
        ds = np.gradient(s, t)
        out = np.abs(s) > 2 * eps
        assert np.all(s[out] * ds[out] <= -0.95 * e * np.abs(s[out])), name
        assert np.max(np.abs(s[t > r.metrics["reaching_time"] + 0.01])) <= eps * 1.01, name
    # without its bound the coupling is not dominated: subsystem 1 with eta small and mu = 0 drifts
    weak = smc.Decentralised([smc.GrfSmc([2.0, 1.0], eta=0.05, mu=0.0, eps=eps),
                              smc.GrfSmc([1.0, 1.0], eta=eta[1], mu=k, eps=eps)])
    w = smc.simulate(plant, weak, x0, T=5.0)
    assert np.max(np.abs(w["sigma_p1"][w.t > 4.0])) > eps


def test_a_decentralised_law_refuses_what_does_not_fit():
    plant, _, k = coupled_pendulums()
    one = smc.GrfSmc([2.0, 1.0], mu=k)
    with pytest.raises(smc.InputError, match=r"1 laws for 2 subsystems"):
        smc.simulate(plant, smc.Decentralised([one]), [1, 0, 0, 0])
    with pytest.raises(smc.InputError, match=r"subsystem 2 \(p2\)'s sigma is 1x3; p2 has 1 inputs and 2 states"):
        smc.simulate(plant, smc.Decentralised([one, smc.GrfSmc([1.0, 1.0, 1.0])]), [1, 0, 0, 0])
    with pytest.raises(smc.InputError, match=r"x0 has 3 entries; the subsystems have 4 states"):
        smc.simulate(plant, smc.Decentralised([one, one]), [1, 0, 0])
    p = smc.Plant(lambda t, x: [x[1], 0.0], lambda t, x: [[0.0], [1.0]], states=["a", "b"], inputs=["u"])
    q = smc.Plant(lambda t, x: [x[1], 0.0], lambda t, x: [[0.0], [1.0]], states=["c", "d"], inputs=["v"])
    with pytest.raises(smc.InputError, match=r"subsystems 1 and 2 are both named 'plant'"):
        smc.Interconnected([p, q])  # sigma_plant twice
    with pytest.raises(smc.InputError, match=r"the name 'a' is used twice"):
        smc.Interconnected([p, smc.Plant(lambda t, x: x, lambda t, x: [[0.0], [1.0]], states=["a", "e"], inputs=["w"],
                                         name="other")])
    with pytest.raises(smc.InputError, match=r"the name 'sigma_other' is used twice"):
        smc.Interconnected([p, smc.Plant(lambda t, x: x, lambda t, x: [[0.0], [1.0]], states=["sigma_other", "e"],
                                         inputs=["w"], name="other")])
    with pytest.raises(smc.InputError, match=r"Interconnected: name = '../up'"):
        smc.Interconnected([p], name="../up")


def test_a_failing_subsystem_names_itself_in_the_stop():
    plant, _, k = coupled_pendulums()
    # subsystem 2's law on a model whose input gain vanishes: Gamma_G (5.12) is singular there
    sub2 = smc.Plant(lambda t, x: np.array([x[1], 0.0]), lambda t, x: np.array([[0.0], [0.0]]), states=["th2", "w2"],
                     inputs=["u2"], name="p2")
    sub1 = smc.Plant(lambda t, x: np.array([x[1], 0.0]), lambda t, x: np.array([[0.0], [1.0]]), states=["th1", "w1"],
                     inputs=["u1"], name="p1")
    bad = smc.Interconnected([sub1, sub2])
    r = smc.simulate(bad, smc.Decentralised([smc.GrfSmc([1.0, 1.0]), smc.GrfSmc([1.0, 1.0])]), [1, 0, 1, 0], T=1.0)
    assert not r.ok
    assert "subsystem 2 (p2): Gamma_G of (5.12) is singular" in r.message, r.message
