"""Engine torque pulsation (nonlinear.pulsation): firing orders, torque, the crank angle state."""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.bondgraph import symbol
from drivetrain.errors import ParameterError
from drivetrain.models import build_model
from drivetrain.nonlinear import EnginePulsation, firing_orders
from drivetrain.nonlinear.pulsation import CRANK_ANGLE_STATE, pulsation_torque


@pytest.mark.parametrize(
    ("cylinders", "harmonics", "orders"),
    [(4, 3, (2.0, 4.0, 6.0)), (6, 2, (3.0, 6.0)), (3, 2, (1.5, 3.0)), (1, 1, (0.5,))],
)
def test_four_stroke_firing_orders(cylinders, harmonics, orders):
    # a four-stroke engine fires every cylinder once in two revolutions
    assert firing_orders(cylinders, harmonics) == orders


def test_invalid_cylinder_counts():
    with pytest.raises(ParameterError, match="pulsation.cylinders"):
        firing_orders(0)
    with pytest.raises(ParameterError, match="pulsation.cylinders"):
        EnginePulsation(cylinders=0)
    with pytest.raises(ParameterError, match="pulsation.phases"):
        EnginePulsation(relative_amplitudes=(0.5, 0.1), phases=(0.0,))


def test_pulsating_torque_is_the_sum_of_the_harmonics():
    p = EnginePulsation(cylinders=6, relative_amplitudes=(0.4, 0.1), phases=(0.3, -1.0))
    theta = np.linspace(0, 4 * np.pi, 50)
    mean = 80.0
    expected = mean * (0.4 * np.cos(3 * theta + 0.3) + 0.1 * np.cos(6 * theta - 1.0))
    assert_allclose(pulsation_torque(theta, mean, p), expected, rtol=1e-12, atol=1e-12)
    th = symbol("th")
    fn = sp.lambdify([th], p.factor_expr(th), "numpy")
    assert_allclose(mean * fn(theta), expected, rtol=1e-12, atol=1e-12)


def test_crank_angle_integrates_the_engine_speed_and_the_source_drives_the_flywheel():
    p = EnginePulsation(relative_amplitudes=(0.5,))
    model = build_model("clutch-driveshaft", pulsation=p)
    m = model.regimes.phase_model()
    assert m.state_names[-1] == CRANK_ANGLE_STATE
    rhs = m.equations.rhs_dict()
    assert sp.simplify(rhs[symbol(CRANK_ANGLE_STATE)] - m.outputs["engine_speed"]) == 0
    # d p_e/dt gains T_e * 0.5 cos(2 theta): its derivative in T_e is 1 + 0.5 cos(2 theta)
    gain = sp.diff(rhs[symbol("p_engine.inertia")], symbol("T_e"))
    at = float(gain.subs(symbol(CRANK_ANGLE_STATE), 0.4))
    assert_allclose(at, 1 + 0.5 * np.cos(0.8))
    # the pulsation's power is engine input work
    c = model.regimes.compiled(model.regimes.phases[0])
    assert c.input_groups == ["engine_torque", "engine_pulsation"]
