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
    with pytest.raises(ParameterError, match="backend = 'compiled'"):
        simulate(build_model("clutch"), Launch(), t_end=1.5, backend="compiled")


def test_simulate_gives_a_launch_the_slipping_clutch_it_needs():
    """The library, not its caller, decides that a launch needs clutch friction: a
    linear model's launch is that of the same design with the default clutch faces."""
    from drivetrain.nonlinear import ClutchFrictionParameters

    one = simulate(build_model("clutch"), Launch(), v0=0.0, t_end=2.0)
    other = simulate(build_nonlinear_model("clutch", clutch_friction=ClutchFrictionParameters()),
                     Launch(), v0=0.0, t_end=2.0)
    np.testing.assert_array_equal(one.outputs["vehicle_acceleration"],
                                  other.outputs["vehicle_acceleration"])
    assert np.isfinite(one.lock_up_time)
    # a lash model gets the faces too, and keeps its lash
    lash = build_nonlinear_model("clutch", lash={"driveshaft": 0.02})
    both = build_nonlinear_model("clutch", lash={"driveshaft": 0.02},
                                 clutch_friction=ClutchFrictionParameters())
    np.testing.assert_array_equal(
        simulate(lash, Launch(), v0=0.0, t_end=2.0).outputs["driveshaft_twist"],
        simulate(both, Launch(), v0=0.0, t_end=2.0).outputs["driveshaft_twist"])


def test_a_controller_on_a_linear_model_runs_with_regime_switching():
    from drivetrain.control import AntiJerkController

    control = AntiJerkController(gain=1.0, time_constant=0.05)
    one = simulate(build_model("clutch"), TipIn(), t_end=1.5, controller=control)
    other = simulate(build_nonlinear_model("clutch"), TipIn(), t_end=1.5, controller=control)
    np.testing.assert_array_equal(one.outputs["vehicle_acceleration"],
                                  other.outputs["vehicle_acceleration"])
    plain = simulate(build_model("clutch"), TipIn(), t_end=1.5)
    assert np.max(np.abs(one.outputs["vehicle_acceleration"]
                         - plain.outputs["vehicle_acceleration"])) > 1e-3


def test_a_custom_driveline_launch_is_refused_with_the_reason():
    from drivetrain.models.custom import build_custom_model

    chain = build_custom_model(
        [("engine", {}), ("clutch", {}), ("gearbox", {"gear": 1}), ("final_drive", {}),
         ("shaft", {"role": "drive"}), ("wheel", {}), ("vehicle", {})],
        vehicle="textbook", name="my-chain")
    with pytest.raises(ParameterError, match="'my-chain'.*clutch that can slip.*named models"):
        simulate(chain, Launch(), v0=0.0, t_end=2.0)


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
