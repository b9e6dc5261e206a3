"""Without numba's JIT the integrators run as Python, so coverage and debuggers see them."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
from numpy.testing import assert_allclose

CHILD = textwrap.dedent(
    """
    import json
    import numpy as np
    import sympy as sp
    from drivetrain.compiled import compile_system
    import drivetrain.compiled.dopri5 as dopri5
    x, v, k = sp.symbols("x v k")
    system = compile_system([x, v], [k], [v, -k * x], {"x": x, "v": v}, monitors=["x"])
    t = np.linspace(0.0, 3.0, 61)
    out = {"python": type(dopri5.segment).__name__ == "function"}
    for method in ("dopri5", "rosenbrock", "auto"):
        _, X, _ = system.simulate([1.0, 0.0], [[4.0], [4.0]], [0.0, 1.0, 3.0], t,
                                  rtol=1e-9, atol=1e-12, method=method)
        out[method] = X[:, 0].tolist()
    res = system.simulate_batch([1.0, 0.0], [[4.0], [9.0]], [0.0, 3.0], t, rtol=1e-9,
                                atol=1e-12)
    out["min"] = res.summary["x.min"].tolist()
    out["t_min"] = res.summary["x.t_min"].tolist()
    print(json.dumps(out))
    """
)


def test_integrators_run_as_python_without_the_jit(tmp_path):
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", DRIVETRAIN_CACHE_DIR=str(tmp_path))
    proc = subprocess.run([sys.executable, "-c", CHILD], env=env, check=True,
                          capture_output=True, text=True, timeout=120)
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["python"]
    t = np.linspace(0.0, 3.0, 61)
    # x'' = -4 x from x(0) = 1 at rest: x = cos(2 t), across a segment boundary at 1 s.
    for method in ("dopri5", "rosenbrock", "auto"):
        assert_allclose(out[method], np.cos(2.0 * t), atol=1e-6)
    # The first minimum on the grid: x = -1 at t = pi/2 (k = 4) and pi/3 (k = 9).
    assert_allclose(out["min"], [-1.0, -1.0], atol=1e-3)
    assert_allclose(out["t_min"], [1.55, 1.05], atol=1e-12)
