"""StateSpace.in_energy_coordinates: states scaled so that the stored energy is sum(z**2)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.errors import ParameterError
from drivetrain.linear import StateSpace


def _oscillator(inertia=2.0, stiffness=50.0, damping=1.5):
    # states: momentum p = I w [N m s] and twist q [rad]; input torque T, output speed w
    A = [[-damping / inertia, -stiffness], [1.0 / inertia, 0.0]]
    return StateSpace(A, [[1.0], [0.0]], [[1.0 / inertia, 0.0]],
                      state_names=("p", "q"), state_units=("N m s", "rad"))


def test_energy_is_the_sum_of_squares_and_the_dynamics_are_unchanged():
    inertia, stiffness = 2.0, 50.0
    ss = _oscillator(inertia, stiffness)
    # E = p^2 / (2 I) + k q^2 / 2
    w = np.array([1.0 / (2.0 * inertia), stiffness / 2.0])
    z_ss = ss.in_energy_coordinates(w)
    x = np.array([3.0, 0.02])
    z = np.sqrt(w) * x
    assert np.sum(z**2) == pytest.approx(x[0] ** 2 / (2 * inertia) + stiffness * x[1] ** 2 / 2)
    assert_allclose(np.sort_complex(np.linalg.eigvals(z_ss.A)),
                    np.sort_complex(np.linalg.eigvals(ss.A)), rtol=1e-12)
    # the same derivative and output in either set of coordinates
    u = np.array([4.0])
    assert_allclose(z_ss.A @ z + z_ss.B @ u, np.sqrt(w) * (ss.A @ x + ss.B @ u), rtol=1e-12)
    assert_allclose(z_ss.C @ z, ss.C @ x, rtol=1e-12)
    # an undamped oscillator's state matrix is skew in energy coordinates: no energy
    # flows but through the damper
    undamped = _oscillator(inertia, stiffness, damping=0.0).in_energy_coordinates(w)
    assert_allclose(undamped.A, -undamped.A.T, atol=1e-12)
    assert z_ss.state_names == ss.state_names and z_ss.state_units is None


@pytest.mark.parametrize("weights", [[1.0], [1.0, 0.0], [1.0, np.nan], [-1.0, 2.0]])
def test_weights_must_be_one_positive_number_per_state(weights):
    with pytest.raises(ParameterError, match="weights must be 2 finite numbers > 0"):
        _oscillator().in_energy_coordinates(weights)
