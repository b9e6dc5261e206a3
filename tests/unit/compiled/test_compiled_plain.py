"""The plain-Python flavour of a generated module: the system's functions without numba."""

import math
import subprocess
import sys

import numpy as np
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.compiled.plain import plain_system


def _oscillator():
    x, v, k, c, t = sp.symbols("x v k c t")
    force = sp.Piecewise((1.0, t < 1), (0.0, True))
    return plain_system(
        [x, v], [k, c], [v, -k * x - c * v + force],
        {"position": x, "power": v * force, "sign": sp.sign(v) * sp.exp(x)}, time=t
    )


def test_rhs_jacobian_and_outputs_are_the_formulas():
    s = _oscillator()
    p = [4.0, 0.1]
    q = s.derived(p)
    assert s.rhs(0.5, [1.0, 2.0], p, q) == [2.0, -4.0 - 0.2 + 1.0]
    assert s.rhs(1.5, [1.0, 2.0], p, q) == [2.0, -4.0 - 0.2]
    assert_allclose(s.jac(0.0, [1.0, 2.0], p, q), [[0.0, 1.0], [-4.0, -0.1]])
    Y = s.outputs(np.array([0.0, 2.0]), np.array([[1.0, -1.0], [2.0, -3.0]]), p, q)
    assert_allclose(Y, [[1.0, 2.0, math.e], [-1.0, 0.0, -math.exp(-1.0)]])


def test_the_module_imports_neither_numba_nor_sympy():
    s = _oscillator()
    assert "numba" not in s.source and "njit" not in s.source
    probe = (
        "import sys, importlib.util\n"
        f"spec = importlib.util.spec_from_file_location('m', {str(s.module_path)!r})\n"
        "m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m)\n"
        "print('numba' in sys.modules, 'sympy' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False"]


def test_inputs_and_groups_are_arguments_and_functions_of_their_own():
    """An input is read from ``u`` at every call (never folded into the derived
    parameters), and a group is a function at one point."""
    from drivetrain.cache import load_kernel_module
    from drivetrain.compiled.system import _cached_source, symbolic_system

    x, v, k, c, f, t = sp.symbols("x v k c f t")
    symbolic, names = symbolic_system(
        [x, v], [k, c], [v, -k * x - c * v + k * f], {"force": k * f, "position": x},
        time=t, inputs=[f], groups={"energy": [k * x**2 / 2 + v**2 / 2, f * v]},
    )
    m = load_kernel_module(_cached_source(symbolic, compiled=False))
    p = [4.0, 0.1]
    q = [0.0] * m.NQ
    m.derive(p, q)
    for force in (0.0, 3.0):
        dx = [0.0, 0.0]
        m._rhs(0.0, [1.0, 2.0], [force], p, q, dx)
        assert_allclose(dx, [2.0, -4.0 - 0.2 + 4.0 * force])
    J = np.zeros((2, 2))
    m._jac(0.0, [1.0, 2.0], [3.0], p, q, J)
    assert_allclose(J, [[0.0, 1.0], [-4.0, -0.1]])
    out = [0.0, 0.0]
    m._group_energy(0.0, [1.0, 2.0], [3.0], p, q, out)
    assert_allclose(out, [4.0 / 2 + 2.0, 6.0])
    Y = [[0.0, 0.0], [0.0, 0.0]]
    m._outputs_block([0.0, 1.0], 0, [[1.0, -1.0], [2.0, 0.0]], [[3.0, 5.0]], 2, p, q, Y)
    assert_allclose(Y, [[12.0, 1.0], [20.0, -1.0]])
    assert names[2] == ("force", "position")


def test_a_module_without_the_jacobian_has_the_same_other_functions():
    """Guards the option that spares a Jacobian no caller evaluates: the module leaves
    out ``_jac`` (and, being plain, ``_tgrad``) and its other functions are the
    formulas still; a kernel module cannot go without it."""
    import pytest

    from drivetrain.cache import load_kernel_module
    from drivetrain.compiled.codegen import generate_source
    from drivetrain.compiled.system import _cached_source, symbolic_system

    x, v, k, c, f, t = sp.symbols("x v k c f t")
    symbolic, _ = symbolic_system(
        [x, v], [k, c], [v, -k * x - c * sp.sin(v) + k * f * sp.exp(-t)], {"position": x},
        time=t, inputs=[f],
    )
    with_jac = load_kernel_module(_cached_source(symbolic, compiled=False))
    without = load_kernel_module(_cached_source(symbolic, compiled=False, jacobian=False))
    assert hasattr(with_jac, "_jac") and not hasattr(without, "_jac")
    assert not hasattr(with_jac, "_tgrad") and not hasattr(without, "_tgrad")
    p = [4.0, 0.1]
    for m in (with_jac, without):
        q = [0.0] * m.NQ
        m.derive(p, q)
        dx = [0.0, 0.0]
        m._rhs(0.5, [1.0, 2.0], [3.0], p, q, dx)
        assert_allclose(dx, [2.0, -4.0 - 0.1 * math.sin(2.0) + 12.0 * math.exp(-0.5)],
                        rtol=1e-14)
        Y = [[0.0]]
        m._outputs_block([0.0], 0, [[1.5], [2.0]], [[3.0]], 1, p, q, Y)
        assert Y == [[1.5]]
    kernel, _ = symbolic_system([x, v], [k, c], [v, -k * x - c * v], {"position": x})
    with pytest.raises(ValueError, match="Jacobian"):
        generate_source(kernel, compiled=True, jacobian=False)
