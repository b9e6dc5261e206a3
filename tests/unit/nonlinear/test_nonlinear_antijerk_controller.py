"""Anti-jerk controller (control.antijerk): its symbolic torque law, shaping filter and limits."""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.bondgraph import symbol
from drivetrain.control import AntiJerkController
from drivetrain.control.antijerk import CONTROL_PARAMETERS, anti_jerk_law
from drivetrain.errors import ParameterError


def law(c):
    """``f(demand, state, speed_difference, lower, upper) -> (torque, d state/dt)``: the
    symbolic law as a function of numbers."""
    T_d, w_e, w_w, lo, hi = sp.symbols("T_d w_e w_w lo hi")
    torque, states, rates = anti_jerk_law(c.structure, T_d, w_e, w_w, lo, hi)
    values = dict(zip(CONTROL_PARAMETERS, c.parameter_values(4.0), strict=True))
    sub = {symbol(k): v for k, v in values.items()}
    fn = sp.lambdify([T_d, states, w_e, w_w, lo, hi],
                     [torque.xreplace(sub), [r.xreplace(sub) for r in rates]])

    def evaluate(demand, state, speed_difference, lower=-1e9, upper=1e9):
        # omega_e - n omega_w = speed_difference with omega_w = 1 rad/s and n = 4
        torque, rates = fn(demand, list(state), speed_difference + 4.0, 1.0, lower, upper)
        return float(torque), [float(r) for r in rates]

    return evaluate


def test_feedback_subtracts_gain_times_speed_difference():
    c = AntiJerkController(gain=3.0)
    assert c.n_states == 0
    assert_allclose(law(c)(100.0, [], 2.5)[0], 100.0 - 3.0 * 2.5)
    # no difference across the compliance (steady motion): the demand passes
    assert_allclose(law(c)(42.0, [], 0.0)[0], 42.0)


def test_shaping_is_a_first_order_lag():
    c = AntiJerkController(time_constant=0.05)
    assert c.n_states == 1
    x = c.initial_state(10.0)
    assert_allclose(x, [10.0])
    assert_allclose(law(c)(60.0, x, 0.0)[1], [(60.0 - 10.0) / 0.05])
    assert_allclose(law(c)(60.0, x, 0.0)[0], 10.0)  # the filtered demand, not the demand
    # integrated, the filter follows 1 - exp(-t/tau) to a step
    t = np.linspace(0, 0.3, 3001)
    y, f = 10.0, law(c)
    for dt in np.diff(t):
        y = y + dt * f(60.0, [y], 0.0)[1][0]
    assert_allclose(y, 10.0 + 50.0 * (1 - np.exp(-0.3 / 0.05)), rtol=2e-3)


def test_limits_apply_only_when_saturating():
    c = AntiJerkController(gain=10.0)
    assert_allclose(law(c)(100.0, [], -5.0, lower=-20.0, upper=110.0)[0], 110.0)
    assert_allclose(law(c)(0.0, [], 5.0, lower=-20.0, upper=110.0)[0], -20.0)
    free = AntiJerkController(gain=10.0, saturate=False)
    assert_allclose(law(free)(100.0, [], -5.0, lower=-20.0, upper=110.0)[0], 150.0)


@pytest.mark.parametrize("kwargs", [{"gain": -1.0}, {"time_constant": -0.1}, {"gain": True}])
def test_invalid_settings(kwargs):
    with pytest.raises(ParameterError, match="anti-jerk"):
        AntiJerkController(**kwargs)
