"""Both integrators against closed-form solutions of linear systems, with breakpoints."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from scipy.linalg import expm

from drivetrain.compiled import compile_system
from drivetrain.errors import ParameterError, SimulationError

METHODS = ["dopri5", "rosenbrock"]


# -- damped oscillator  x'' + c x' + k x = force ---------------------------------------
# The same equations as in test_compiled_batch.py: one compiled module serves both.
@pytest.fixture(scope="module")
def oscillator():
    q, v = sp.symbols("q v")
    k, c, force = sp.symbols("k c force")
    return compile_system(
        [q, v], [k, c, force], [v, force - k * q - c * v],
        {"position": q, "spring_force": k * q, "velocity": v},
        monitors=["position", "spring_force"],
    )


def params(w, zeta, force=0.0):
    return [w**2, 2 * zeta * w, force]


def oscillator_exact(t, w, zeta, q0, v0):
    wd = w * math.sqrt(1 - zeta**2)
    s = zeta * w
    # q = e^{-s t} (A cos wd t + B sin wd t) with q(0) = q0, q'(0) = v0.
    A, B = q0, (v0 + s * q0) / wd
    e = np.exp(-s * t)
    q = e * (A * np.cos(wd * t) + B * np.sin(wd * t))
    v = e * ((B * wd - s * A) * np.cos(wd * t) - (A * wd + s * B) * np.sin(wd * t))
    return q, v


@pytest.mark.parametrize("method", METHODS)
def test_damped_oscillator_matches_closed_form(oscillator, method):
    w, zeta = 2 * math.pi * 1.5, 0.05
    t_out = np.linspace(0.0, 4.0, 401)
    _, X, Y = oscillator.simulate([1.0, 0.5], params(w, zeta), [0.0, 4.0], t_out,
                                  rtol=1e-10, atol=1e-12, method=method)
    q, v = oscillator_exact(t_out, w, zeta, 1.0, 0.5)
    assert_allclose(X[:, 0], q, atol=2e-7)
    assert_allclose(X[:, 1], v, atol=2e-7 * w)
    assert_allclose(Y[:, 1], w**2 * X[:, 0], rtol=1e-14, atol=1e-12)
    assert_allclose(Y[:, 2], X[:, 1], rtol=0, atol=0)


@pytest.mark.parametrize("method", METHODS)
def test_accuracy_follows_tolerance(oscillator, method):
    """The error of the grid output shrinks with rtol (dense output included)."""
    w, zeta = 5.0, 0.1
    t_out = np.linspace(0.0, 5.0, 1001)
    q, _ = oscillator_exact(t_out, w, zeta, 1.0, 0.0)
    errors = []
    for rtol in (1e-5, 1e-8):
        _, X, _ = oscillator.simulate([1.0, 0.0], params(w, zeta), [0.0, 5.0], t_out,
                                      rtol=rtol, atol=rtol * 1e-3, method=method)
        errors.append(np.max(np.abs(X[:, 0] - q)))
    assert errors[0] < 1e-3
    assert errors[1] < errors[0] / 100


# -- forced linear 5-state system  x' = A x + b (F0 + F1 sin(w t)) ---------------------
N = 5
A_SYMS = sp.symbols(f"a0:{N * N}")
B_SYMS = sp.symbols(f"b0:{N}")
F0, F1, W = sp.symbols("F0 F1 w")
T = sp.Symbol("t")


@pytest.fixture(scope="module")
def linear5():
    xs = sp.symbols(f"x0:{N}")
    u = F0 + F1 * sp.sin(W * T)
    rhs = [sum(A_SYMS[N * i + j] * xs[j] for j in range(N)) + B_SYMS[i] * u for i in range(N)]
    outputs = {"x_sum": sum(xs), "force": u}
    return compile_system(list(xs), list(A_SYMS) + list(B_SYMS) + [F0, F1, W], rhs, outputs,
                          time=T)


def linear5_params(seed: int, f0: float, f1: float, w: float):
    rng = np.random.default_rng(seed)
    # Two lightly damped modes and a real one: a two-mass-like chain plus a lag.
    A = np.array([
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [-40.0, -0.8, 20.0, 0.3, 0.0],
        [0.0, 0.0, 0.0, 1.0, 0.0],
        [10.0, 0.2, -25.0, -0.6, 1.0],
        [0.0, 0.0, 0.0, 0.0, -3.0],
    ]) * rng.uniform(0.8, 1.2, (N, N))
    b = np.array([0.0, 1.0, 0.0, 0.5, 2.0]) * rng.uniform(0.8, 1.2, N)
    return A, b, np.concatenate([A.ravel(), b, [f0, f1, w]])


def linear5_exact(A, b, f0, f1, w, x0, t0, t):
    """Closed form via the matrix exponential of the system augmented with the inputs.

    z = (x, 1, sin(w t), cos(w t)):  z' = M z, x(t) = [expm(M (t - t0)) z(t0)]_x.
    """
    M = np.zeros((N + 3, N + 3))
    M[:N, :N] = A
    M[:N, N] = b * f0
    M[:N, N + 1] = b * f1
    M[N + 1, N + 2] = w
    M[N + 2, N + 1] = -w
    z0 = np.concatenate([x0, [1.0, math.sin(w * t0), math.cos(w * t0)]])
    return np.array([(expm(M * (ti - t0)) @ z0)[:N] for ti in np.atleast_1d(t)])


@pytest.mark.parametrize("method", METHODS)
def test_forced_linear_system_matches_matrix_exponential(linear5, method):
    A, b, p = linear5_params(1, 2.0, 1.5, 7.0)
    x0 = np.array([0.1, 0.0, -0.2, 0.3, 0.0])
    t_out = np.linspace(0.0, 3.0, 61)
    _, X, Y = linear5.simulate(x0, p, [0.0, 3.0], t_out, rtol=1e-10, atol=1e-12, method=method)
    exact = linear5_exact(A, b, 2.0, 1.5, 7.0, x0, 0.0, t_out)
    assert_allclose(X, exact, atol=1e-7 * np.max(np.abs(exact)))
    assert_allclose(Y[:, 0], exact.sum(axis=1), atol=1e-7 * np.max(np.abs(exact)))
    assert_allclose(Y[:, 1], 2.0 + 1.5 * np.sin(7.0 * t_out), rtol=1e-13)


@pytest.mark.parametrize("method", METHODS)
def test_parameter_step_at_breakpoint_is_exact(linear5, method):
    """A step of force and stiffness at t = 1.2 s: closed form per segment, x continuous."""
    A1, b1, p1 = linear5_params(2, 0.5, 0.0, 3.0)
    A2, b2, p2 = linear5_params(3, 4.0, 1.0, 3.0)
    x0 = np.array([0.0, 0.2, 0.1, 0.0, -0.1])
    # Output grid that contains the breakpoint itself.
    t_out = np.linspace(0.0, 2.5, 51)
    t_break, t_end = t_out[24], t_out[-1]
    _, X, Y = linear5.simulate(x0, [p1, p2], [0.0, t_break, t_end], t_out,
                               rtol=1e-10, atol=1e-12, method=method)
    first = t_out < t_break
    exact = np.empty_like(X)
    exact[first] = linear5_exact(A1, b1, 0.5, 0.0, 3.0, x0, 0.0, t_out[first])
    x_break = linear5_exact(A1, b1, 0.5, 0.0, 3.0, x0, 0.0, t_break)[0]
    exact[~first] = linear5_exact(A2, b2, 4.0, 1.0, 3.0, x_break, t_break, t_out[~first])
    assert_allclose(X, exact, atol=1e-7 * np.max(np.abs(exact)))
    # The output at the breakpoint uses the parameters of the segment starting there.
    k = int(np.flatnonzero(t_out == t_break)[0])
    assert_allclose(Y[k, 1], 4.0 + math.sin(3.0 * t_break), rtol=1e-13)
    assert_allclose(Y[k - 1, 1], 0.5, rtol=1e-13)


def test_grid_inside_segments_and_repeated_times(linear5):
    A, b, p = linear5_params(4, 1.0, 0.0, 1.0)
    x0 = np.zeros(N)
    t_out = np.array([0.3, 0.3, 0.7, 1.0])
    _, X, _ = linear5.simulate(x0, [p, p], [0.0, 0.5, 1.0], t_out, rtol=1e-10, atol=1e-12)
    exact = linear5_exact(A, b, 1.0, 0.0, 1.0, x0, 0.0, t_out)
    assert_allclose(X, exact, atol=1e-9)


def test_invalid_arguments_name_the_problem(oscillator):
    p = params(1.0, 0.1)
    with pytest.raises(ParameterError, match="method"):
        oscillator.simulate([1, 0], p, [0, 1], [0, 1], method="euler")
    with pytest.raises(ParameterError, match="p_segments"):
        oscillator.simulate([1, 0], [p, p], [0, 1], [0, 1])
    with pytest.raises(ParameterError, match="t_out"):
        oscillator.simulate([1, 0], p, [0, 1], [0, 2])
    with pytest.raises(ParameterError, match="t_breaks"):
        oscillator.simulate([1, 0], [p, p], [0, 1, 1], [0, 1])
    with pytest.raises(ParameterError, match="x0"):
        oscillator.simulate([1, 0, 0], p, [0, 1], [0, 1])
    with pytest.raises(ParameterError, match="rtol"):
        oscillator.simulate([1, 0], p, [0, 1], [0, 1], rtol=0)


def test_too_many_steps_raises_simulation_error(oscillator):
    with pytest.raises(SimulationError, match="too many steps"):
        oscillator.simulate([1, 0], params(50.0, 0.01), [0, 10], [0, 10], max_steps=20)


def test_diverging_solution_is_reported(oscillator):
    # A negative stiffness: x grows like exp(1000 t) and overflows long before t = 2 s.
    with pytest.raises(SimulationError, match="segment 0"):
        oscillator.simulate([1.0, 0.0], [-1e6, 0.0, 0.0], [0.0, 2.0], [0.0, 2.0])
