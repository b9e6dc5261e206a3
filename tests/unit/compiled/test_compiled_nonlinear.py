"""Nonlinear systems against scipy.integrate.solve_ivp at rtol 1e-10; stiffness rule."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from drivetrain.compiled import STIFFNESS_LIMIT, compile_system
from drivetrain.errors import SimulationError

y1, y2 = sp.symbols("y1 y2")
eps = sp.Symbol("eps")


@pytest.fixture(scope="module")
def van_der_pol():
    # Scaled form (Hairer & Wanner, Vol. II, IV.1): stiff for small eps.
    return compile_system([y1, y2], [eps], [y2, ((1 - y1**2) * y2 - y1) / eps], {"y1": y1})


def vdp_reference(e, t_out):
    sol = solve_ivp(
        lambda t, y: [y[1], ((1 - y[0] ** 2) * y[1] - y[0]) / e],
        (t_out[0], t_out[-1]), [2.0, 0.0], method="LSODA", t_eval=t_out,
        jac=lambda t, y: [[0.0, 1.0], [(-2 * y[0] * y[1] - 1) / e, (1 - y[0] ** 2) / e]],
        rtol=1e-10, atol=1e-12,
    )
    assert sol.success
    return sol.y.T


@pytest.mark.parametrize("method", ["dopri5", "rosenbrock"])
def test_van_der_pol_nonstiff_matches_solve_ivp(van_der_pol, method):
    t_out = np.linspace(0.0, 8.0, 161)
    _, X, _ = van_der_pol.simulate([2.0, 0.0], [1.0], [0.0, 8.0], t_out, rtol=1e-9,
                                   atol=1e-11, method=method)
    ref = vdp_reference(1.0, t_out)
    assert_allclose(X, ref, atol=2e-6 * np.max(np.abs(ref)))


def test_stiff_van_der_pol_rosenbrock_matches_solve_ivp(van_der_pol):
    """eps = 1e-3 over one relaxation oscillation including its fast jump."""
    t_out = np.linspace(0.0, 1.0, 101)
    _, X, _ = van_der_pol.simulate([2.0, 0.0], [1e-3], [0.0, 1.0], t_out, rtol=1e-9,
                                   atol=1e-11, method="rosenbrock")
    ref = vdp_reference(1e-3, t_out)
    assert_allclose(X[:, 0], ref[:, 0], atol=1e-5)
    assert_allclose(X[:, 1], ref[:, 1], atol=1e-5 * np.max(np.abs(ref[:, 1])))


def test_stiff_van_der_pol_defeats_the_explicit_method(van_der_pol):
    with pytest.raises(SimulationError, match="too many steps"):
        van_der_pol.simulate([2.0, 0.0], [1e-6], [0.0, 1.0], [0.0, 1.0], max_steps=5000)


def test_auto_selects_rosenbrock_for_stiff_segments(van_der_pol):
    p_stiff, p_soft = [1e-4], [1.0]
    est = van_der_pol.stiffness(0.0, np.array([2.0, 0.0]), p_stiff, 1.0)
    J = np.empty((2, 2))
    van_der_pol.jac(0.0, np.array([2.0, 0.0]), np.array(p_stiff), J)
    rho = np.max(np.abs(np.linalg.eigvals(J)))
    # Upper bound of the spectral radius, and a close one.
    assert rho <= est.spectral_radius <= 1.3 * rho
    assert est.stiff and est.spectral_radius * est.expected_step > STIFFNESS_LIMIT
    assert not van_der_pol.stiffness(0.0, np.array([2.0, 0.0]), p_soft, 1.0).stiff
    # Same answer as the Rosenbrock method on the stiff segment, mixed segments allowed.
    t_out = np.linspace(0.0, 1.0, 51)
    _, X_auto, _ = van_der_pol.simulate([2.0, 0.0], [p_soft, p_stiff], [0.0, 0.5, 1.0],
                                        t_out, rtol=1e-8, atol=1e-10, method="auto")
    _, X_ref, _ = van_der_pol.simulate([2.0, 0.0], [p_soft, p_stiff], [0.0, 0.5, 1.0],
                                       t_out, rtol=1e-8, atol=1e-10, method="rosenbrock")
    assert_allclose(X_auto, X_ref, atol=1e-5)
