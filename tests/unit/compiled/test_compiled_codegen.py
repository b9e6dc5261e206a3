"""Generated code: printing of every supported function, hoisting, Jacobian, input checks."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.compiled import compile_system
from drivetrain.compiled.codegen import hoist_parameters
from drivetrain.errors import ModelError

x, y = sp.symbols("x y")
a, b, mode = sp.symbols("a b mode")
t = sp.Symbol("t")


# Each output next to the same function written with Python's math module.
CASES = {
    "piecewise_param": (
        sp.Piecewise((a * x, mode < 0.5), (b * x**2, True)),
        lambda x, y, a, b, m, t: a * x if m < 0.5 else b * x**2,
    ),
    "piecewise_state": (
        sp.Piecewise((-1.0, x < -1), (x**3, x <= 1), (1.0, True)),
        lambda x, y, a, b, m, t: -1.0 if x < -1 else (x**3 if x <= 1 else 1.0),
    ),
    "piecewise_and": (
        sp.Piecewise((y, sp.And(x > 0, mode > 0.5)), (2 * y, sp.Or(x < -2, y > 1)), (0, True)),
        lambda x, y, a, b, m, t: y if (x > 0 and m > 0.5) else (
            2 * y if (x < -2 or y > 1) else 0.0),
    ),
    "abs": (sp.Abs(x - a) * b, lambda x, y, a, b, m, t: abs(x - a) * b),
    "min": (sp.Min(x, y, a), lambda x, y, a, b, m, t: min(x, y, a)),
    "max": (sp.Max(x * y, b), lambda x, y, a, b, m, t: max(x * y, b)),
    "sign": (sp.sign(x - y), lambda x, y, a, b, m, t: float(np.sign(x - y))),
    "heaviside": (sp.Heaviside(x - 0.5), lambda x, y, a, b, m, t: float(x > 0.5)),
    "exp_log_sqrt": (
        sp.exp(-x) * sp.log(1 + y**2) + sp.sqrt(a**2 + x**2),
        lambda x, y, a, b, m, t: math.exp(-x) * math.log(1 + y**2) + math.sqrt(a**2 + x**2),
    ),
    "trig": (
        sp.tanh(x) + sp.sin(t * y) * sp.cos(a) + sp.atan(x / b),
        lambda x, y, a, b, m, t: math.tanh(x) + math.sin(t * y) * math.cos(a)
        + math.atan(x / b),
    ),
    "powers": (
        x**5 / y**3 + sp.Abs(y) ** 1.7 + 1 / sp.sqrt(a),
        lambda x, y, a, b, m, t: x**5 / y**3 + abs(y) ** 1.7 + 1 / math.sqrt(a),
    ),
    "param_base_power": (
        (1 + sp.exp(-b)) ** (x**2 * a),
        lambda x, y, a, b, m, t: (1 + math.exp(-b)) ** (x**2 * a),
    ),
    "rational_constants": (
        sp.Rational(2, 3) * x + sp.pi * y - sp.E,
        lambda x, y, a, b, m, t: 2 / 3 * x + math.pi * y - math.e,
    ),
}

POINTS = [
    # x, y, a, b, mode, t
    (0.3, 1.7, 0.9, 2.5, 0.0, 0.25),
    (-1.6, -0.4, 1.3, 0.7, 1.0, 1.5),
    (1.4, 0.8, 0.2, 3.0, 1.0, 2.0),
    (-2.5, 1.2, 2.0, 1.1, 0.0, 0.0),
    (0.55, -0.5, 0.6, 0.4, 1.0, 3.0),
]


@pytest.fixture(scope="module")
def printed():
    return compile_system(
        [x, y], [a, b, mode], [y, -x], {name: e for name, (e, _) in CASES.items()},
        time=t,
    )


@pytest.mark.parametrize("point", POINTS)
def test_outputs_match_python_math(printed, point):
    xv, yv, av, bv, mv, tv = point
    out = np.empty(len(CASES))
    printed.outputs(tv, np.array([xv, yv]), np.array([av, bv, mv]), out)
    expected = [f(xv, yv, av, bv, mv, tv) for _, f in CASES.values()]
    assert_allclose(out, expected, rtol=1e-12, atol=1e-14)


def test_heaviside_at_zero_is_half(printed):
    out = np.empty(len(CASES))
    printed.outputs(0.0, np.array([0.5, 0.0]), np.array([1.0, 1.0, 0.0]), out)
    assert_allclose(out[list(CASES).index("heaviside")], 0.5)
    assert_allclose(out[list(CASES).index("sign")], 1.0)


def test_parameter_hoisting_moves_only_parameter_terms():
    ((rhs,),), derived = hoist_parameters([[a * b * x + sp.exp(a) + y / (a + b)]], [a, b])
    exprs = {e for _, e in derived}
    assert a * b in exprs and 1 / (a + b) in exprs
    # The hoisted form evaluates like the original one.
    subs = {x: 0.7, y: -1.3, a: 0.4, b: 2.2}
    subs_q = {s: e.subs(subs) for s, e in derived}
    assert_allclose(float(rhs.subs(subs_q).subs(subs)),
                    float((a * b * x + sp.exp(a) + y / (a + b)).subs(subs)), rtol=1e-14)


# A nonlinear system whose Jacobian has every supported kind of entry.
def _nonlinear():
    z = sp.Symbol("z")
    k, c = sp.symbols("k c")
    rhs = [
        y * z - k * sp.sin(x),
        -c * y * sp.Abs(y) + sp.Max(x, z) + sp.Piecewise((x**2, x > 0), (-x, True)),
        sp.exp(-z**2) * sp.tanh(k * x) + sp.atan(y) / (1 + c),
    ]
    return [x, y, z], [k, c], rhs


def test_jacobian_matches_central_differences():
    states, params, rhs = _nonlinear()
    system = compile_system(states, params, rhs, {})
    rng = np.random.default_rng(4)
    for _ in range(5):
        xv = rng.uniform(-1.5, 1.5, 3)
        p = rng.uniform(0.5, 2.0, 2)
        J = np.empty((3, 3))
        system.jac(0.0, xv, p, J)
        num = np.empty((3, 3))
        f1, f2 = np.empty(3), np.empty(3)
        for j in range(3):
            dx = np.zeros(3)
            dx[j] = 1e-6
            system.rhs(0.0, xv + dx, p, f1)
            system.rhs(0.0, xv - dx, p, f2)
            num[:, j] = (f1 - f2) / 2e-6
        assert_allclose(J, num, rtol=1e-6, atol=1e-7)


def test_rhs_matches_sympy_evaluation():
    states, params, rhs = _nonlinear()
    system = compile_system(states, params, rhs, {})
    xv, p = np.array([0.4, -0.9, 1.2]), np.array([1.7, 0.3])
    dx = np.empty(3)
    system.rhs(0.0, xv, p, dx)
    subs = dict(zip(states + params, list(xv) + list(p), strict=True))
    assert_allclose(dx, [float(e.subs(subs)) for e in rhs], rtol=1e-13)


def test_unsupported_function_is_rejected():
    with pytest.raises(ModelError, match="floor"):
        compile_system([x], [a], [sp.floor(x) * a], {})
    with pytest.raises(ModelError, match="f"):
        compile_system([x], [a], [sp.Function("f")(x)], {})


def test_stray_symbol_is_named():
    with pytest.raises(ModelError, match="omega"):
        compile_system([x], [a], [a * x + sp.Symbol("omega")], {})
    with pytest.raises(ModelError, match="time"):
        compile_system([x], [a], [a * x * t], {})


def test_inconsistent_lengths_and_names_are_rejected():
    with pytest.raises(ModelError, match="2 expressions for 1 states"):
        compile_system([x], [a], [a, x], {})
    with pytest.raises(ModelError, match="both states and params"):
        compile_system([x], [x], [x], {})
    with pytest.raises(ModelError, match="not outputs"):
        compile_system([x], [a], [-a * x], {"q": x}, monitors=["speed"])


def test_memoised_exponential_of_time_and_parameters():
    # dx/dt = exp(-a t) exp(-b): with x(0) = 0, x = exp(-b) (1 - exp(-a t)) / a in the
    # first segment; in the second (a2, b2, from t1) it goes on from x(t1) with
    # exp(-b2) (exp(-a2 t1) - exp(-a2 t)) / a2.  A constant argument (a = 0 in a
    # segment) must give the same as a moving one, and a new segment must not reuse
    # the exponential of the previous one.
    system = compile_system([x], [a, b], [sp.exp(-a * t - b)], {"x": x}, time=t,)
    assert "math.exp(m_0_arg)" in system.source
    t1, t_end = 1.0, 3.0
    t_out = np.linspace(0.0, t_end, 31)
    for (a1, b1), (a2, b2) in (((0.7, 0.2), (1.5, -0.3)), ((0.0, 0.4), (0.0, 1.1))):
        _, _, Y = system.simulate([0.0], [[a1, b1], [a2, b2]], [0.0, t1, t_end], t_out,
                                  rtol=1e-10, atol=1e-12)

        def integral(alpha, beta, ta, tb):
            if alpha == 0.0:
                return math.exp(-beta) * (tb - ta)
            return math.exp(-beta) * (math.exp(-alpha * ta) - math.exp(-alpha * tb)) / alpha

        want = [
            integral(a1, b1, 0.0, s) if s < t1
            else integral(a1, b1, 0.0, t1) + integral(a2, b2, t1, s)
            for s in t_out
        ]
        assert_allclose(Y[:, 0], want, rtol=1e-8, atol=1e-10)


def test_power_with_time_dependent_base_uses_memoised_logarithm():
    # b(t)**x with b = 1 + 0.8 exp(-c t) > 0 becomes exp(x log b) with log b memoised
    # (the engine map's throttle term raised to a power of the engine speed); the
    # solution must be that of the plain power, here from an independent DOP853 run.
    from scipy.integrate import solve_ivp

    tr = sp.Symbol("t", real=True)  # a real time: then b is known to be positive
    base = 1 + sp.Float(0.8) * sp.exp(-b * tr)
    system = compile_system([x], [a, b], [-a * base**x], {"x": x}, time=tr,)
    rhs_source = system.source.split("def _rhs")[1].split("def _jac")[0]
    assert "math.log(m_1_arg)" in rhs_source and "**" not in rhs_source
    t_out = np.linspace(0.0, 2.0, 21)
    for av, bv, x0 in ((0.8, 1.3, 0.5), (2.5, 0.0, -0.2)):
        _, _, Y = system.simulate([x0], [[av, bv]], [0.0, 2.0], t_out, rtol=1e-10,
                                  atol=1e-12)
        ref = solve_ivp(
            lambda s, z, av=av, bv=bv: [-av * (1 + 0.8 * math.exp(-bv * s)) ** z[0]],
            (0.0, 2.0), [x0], method="DOP853", t_eval=t_out, rtol=1e-12, atol=1e-14)
        assert_allclose(Y[:, 0], ref.y[0], rtol=1e-8, atol=1e-10)
