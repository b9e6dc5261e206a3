"""Anti-jerk control of the engine torque (section 6.5.5, item 3) on the chapter's tip-in.

Feedback of the speed difference across the compliance damps the shuffle: smaller
first-cycle peak-to-peak, shorter settling, at a small cost in response delay.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.control import AntiJerkController
from drivetrain.models import build_model
from drivetrain.simulation import TipIn, simulate

T_END = 2.5


@pytest.fixture(scope="module")
def model():
    return build_model("clutch-driveshaft")


@pytest.fixture(scope="module")
def baseline(model):
    return simulate(model, TipIn(), t_end=T_END)


@pytest.mark.parametrize(
    "controller",
    [AntiJerkController(gain=2.0), AntiJerkController(gain=1.5, time_constant=0.02)],
    ids=["feedback", "feedback and shaping"],
)
def test_controller_cuts_peak_to_peak_and_settling_at_a_bounded_delay(model, baseline, controller):
    ctrl = simulate(model, TipIn(), t_end=T_END, controller=controller)
    m0, m1 = baseline.metrics, ctrl.metrics
    assert m1.first_cycle_peak_to_peak < 0.7 * m0.first_cycle_peak_to_peak
    assert m1.settling_time < 0.7 * m0.settling_time
    assert m1.max_jerk < m0.max_jerk
    assert m1.response_delay - m0.response_delay < 0.1
    assert ctrl.energy.relative_error < 1e-6


def test_shaped_rise_alone_trades_jerk_for_delay(model, baseline):
    ctrl = simulate(model, TipIn(), t_end=T_END,
                              controller=AntiJerkController(time_constant=0.05))
    m0, m1 = baseline.metrics, ctrl.metrics
    assert m1.max_jerk < 0.85 * m0.max_jerk
    assert m1.first_cycle_peak_to_peak < m0.first_cycle_peak_to_peak
    assert 0.0 < m1.response_delay - m0.response_delay < 0.1


def test_steady_motion_is_left_alone(model, baseline):
    """Guards against a bound that the integrator's drift breaks on some machines
    (an absolute 1e-9 N m failed by 4.5e-9 N m before the tip-in)."""
    ctrl = simulate(model, TipIn(), t_end=T_END,
                              controller=AntiJerkController(gain=5.0, time_constant=0.05))
    before = ctrl.time < 1.0
    te0 = model.steady_state(5.0).engine_torque
    assert_allclose(ctrl["engine_torque"][before], te0, rtol=1e-8)
    assert_allclose(ctrl["vehicle_acceleration"][before],
                    baseline["vehicle_acceleration"][before], atol=1e-9)
    # once the transient is over the engine delivers the demand again, but for the
    # slow unwinding of the springs as the accelerating engine loses torque
    late = ctrl.time > T_END - 0.2
    assert_allclose(ctrl["engine_torque"][late], ctrl["engine_torque_demand"][late], rtol=1e-2)
    # The commanded torque never exceeds the demand but by the integrator's drift.
    # After the tip-in the demand is the full-throttle torque, which is also the
    # saturation limit, so the bound holds exactly; before it the steady demand is
    # below that limit and -K (omega_e - n omega_w) follows the drift of the speed
    # difference, which the relative tolerance rtol = 1e-9 of the states allows at
    # about K * rtol * omega_e. The bound is therefore relative to the torque scale.
    demand = ctrl["engine_torque_demand"]
    scale = np.max(np.abs(demand))
    assert np.all(ctrl["engine_torque"][~before] <= demand[~before])
    assert np.all(ctrl["engine_torque"] <= demand + 1e-8 * scale)
