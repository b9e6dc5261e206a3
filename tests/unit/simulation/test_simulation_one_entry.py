"""simulate() is the one entry point: a non-linear model runs with its regimes."""

import numpy as np
import pytest

from drivetrain.errors import ParameterError
from drivetrain.models import build_model
from drivetrain.nonlinear import build_nonlinear_model, simulate_nonlinear
from drivetrain.simulation import Launch, TipIn, simulate


@pytest.fixture(scope="module")
def lash_model():
    return build_nonlinear_model("clutch-driveshaft", "textbook", 1, lash={"driveshaft": 0.02})


def test_a_nonlinear_model_gives_the_result_of_simulate_nonlinear(lash_model):
    one = simulate(lash_model, TipIn(), t_end=2.0)
    other = simulate_nonlinear(lash_model, TipIn(), t_end=2.0)
    assert type(one) is type(other)
    np.testing.assert_array_equal(one.outputs["vehicle_acceleration"],
                                  other.outputs["vehicle_acceleration"])
    assert [e.to_dict() for e in one.events] == [e.to_dict() for e in other.events]


def test_options_that_a_model_kind_has_not_are_refused(lash_model):
    with pytest.raises(ParameterError, match="backend = 'compiled'"):
        simulate(lash_model, TipIn(), t_end=1.5, backend="compiled")
    from drivetrain.control import AntiJerkController

    with pytest.raises(ParameterError, match="controller"):
        simulate(build_model("clutch"), TipIn(), t_end=1.5,
                 controller=AntiJerkController(gain=1.0, time_constant=0.05))
    with pytest.raises(ParameterError, match="clutch_friction"):
        simulate(build_model("clutch"), Launch(), t_end=1.5)


def test_a_constant_demand_is_the_steady_mode_of_the_torque_law(lash_model):
    """``engine_torque`` is a number [N m] held by the generated law's steady mode:
    a demand equal to the steady torque leaves the steady motion where it is."""
    te0 = lash_model.steady_state(5.0).engine_torque
    r = simulate_nonlinear(lash_model, TipIn(t_step=0.2), t_end=0.5, engine_torque=te0)
    np.testing.assert_allclose(r.outputs["engine_torque"], te0, rtol=1e-12)
    np.testing.assert_allclose(r.outputs["vehicle_speed"], 5.0, rtol=1e-7)
    with pytest.raises(ParameterError, match="engine_torque"):
        simulate_nonlinear(lash_model, TipIn(t_step=0.2), t_end=0.5,
                           engine_torque=lambda t, w: 0.0)
