"""How much slower a plant written in Python (smc.Plant) runs than the same
plant in C++: the cart-pole of tests/python/test_python_plant.py (the
equations of cases/cart_pole.cpp, in Python) against the built-in case
cart-pole, in the same process, under the same law, engine and settings.
Reports the ratio of the engine's wall time (metrics 'wall_seconds', the best
of N runs each), continuous (dopri5) and sampled (100 Hz).

  PYTHONPATH=build/default/python /usr/bin/python3 bench/python_plant.py [N]
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))
import smc  # noqa: E402
from test_python_plant import cart_pole_in_python  # noqa: E402

n = int(sys.argv[1]) if len(sys.argv) > 1 else 5
plant, law, x0, P = cart_pole_in_python("cart-pole")
for mode in ["continuous", "sampled"]:
    py = min(smc.simulate(plant, law, x0, T=P["sim.T"], mode=mode).metrics["wall_seconds"] for _ in range(n))
    cpp = min(smc.run("cart-pole", {"sim.mode": mode}).metrics["wall_seconds"] for _ in range(n))
    print(f"cart-pole {mode:10s}: Python plant {py * 1e3:8.2f} ms, C++ case {cpp * 1e3:7.2f} ms, ratio {py / cpp:5.1f}")
