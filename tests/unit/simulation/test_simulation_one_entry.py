"""simulate() is the one entry point: a non-linear model runs with its regimes."""

import numpy as np
import pytest

from drivetrain.errors import ParameterError
from drivetrain.models import build_model
from drivetrain.nonlinear import regime_model
from drivetrain.simulation import Auto, Dopri5, Launch, Scipy, TipIn, TipOut, simulate, solver_of


@pytest.fixture(scope="module")
def lash_model():
    return build_model("clutch-driveshaft", "textbook", 1, lash={"driveshaft": 0.02})


def test_a_model_with_regimes_runs_its_regime_switching(lash_model):
    """The lash model's result carries its events, and the solver it ran with."""
    r = simulate(lash_model, TipOut(), t_end=2.0)
    assert r.events, "the tip-out opens the lash: there are regime changes"
    assert r.info["method"] == "LSODA" and r.info["solver"] == Scipy()
    radau = simulate(lash_model, TipOut(), t_end=2.0, solver=Scipy("Radau"))
    assert radau.info["method"] == "Radau"
    np.testing.assert_allclose(radau.outputs["vehicle_acceleration"],
                               r.outputs["vehicle_acceleration"], atol=2e-3)


@pytest.mark.parametrize("solver", [Scipy("RK45"), "DOP853"])
def test_solvers_a_model_with_regimes_cannot_use_are_refused(lash_model, solver):
    with pytest.raises(ParameterError, match="model with regimes.*LSODA, Radau, BDF"):
        simulate(lash_model, TipIn(), t_end=1.5, solver=solver)


@pytest.mark.parametrize("bad", ["lsoda", "Euler", 3, None, Scipy])
def test_a_bad_solver_is_refused_with_the_names_allowed(bad):
    with pytest.raises(ParameterError, match=r"solver = .*allowed: a Solver.*LSODA.*dopri5"):
        simulate(build_model("clutch"), TipIn(), t_end=1.5, solver=bad)


def test_solver_options_are_checked_where_the_solver_is_made():
    with pytest.raises(ParameterError, match="Scipy method = 'Euler'; allowed: auto, LSODA"):
        Scipy("Euler")
    with pytest.raises(ParameterError, match="max_step = 0"):
        Scipy("LSODA", max_step=0)


def test_a_name_is_the_solver_it_names():
    assert solver_of("auto") == Scipy("auto")
    assert solver_of("Radau") == Scipy("Radau")
    assert solver_of("dopri5") == Dopri5()
    assert solver_of("auto", compiled_only=True) == Auto()
    with pytest.raises(ParameterError, match="compiled solver is needed"):
        solver_of(Scipy(), compiled_only=True)


def test_max_step_bounds_the_steps_of_the_restart_loop():
    model = build_model("clutch")
    free = simulate(model, TipIn(), t_end=2.0, solver="LSODA")
    bounded = simulate(model, TipIn(), t_end=2.0, solver=Scipy("LSODA", max_step=1e-3))
    # 2 s in steps of at most 1 ms
    assert bounded.info["steps"] >= 2000 > free.info["steps"]
    np.testing.assert_allclose(bounded.outputs["vehicle_acceleration"],
                               free.outputs["vehicle_acceleration"], atol=1e-4)


def test_simulate_gives_a_launch_the_slipping_clutch_it_needs():
    """The library, not its caller, decides that a launch needs clutch friction: a
    linear model's launch is that of the same design with the default clutch faces."""
    from drivetrain.nonlinear import ClutchFrictionParameters

    one = simulate(build_model("clutch"), Launch(), v0=0.0, t_end=2.0)
    other = simulate(build_model("clutch", clutch_friction=ClutchFrictionParameters()),
                     Launch(), v0=0.0, t_end=2.0)
    np.testing.assert_array_equal(one.outputs["vehicle_acceleration"],
                                  other.outputs["vehicle_acceleration"])
    assert np.isfinite(one.lock_up_time)
    # a lash model gets the faces too, and keeps its lash
    lash = build_model("clutch", lash={"driveshaft": 0.02})
    both = build_model("clutch", lash={"driveshaft": 0.02},
                       clutch_friction=ClutchFrictionParameters())
    np.testing.assert_array_equal(
        simulate(lash, Launch(), v0=0.0, t_end=2.0).outputs["driveshaft_twist"],
        simulate(both, Launch(), v0=0.0, t_end=2.0).outputs["driveshaft_twist"])


def test_a_controller_on_a_linear_model_runs_with_regime_switching():
    from drivetrain.control import AntiJerkController

    control = AntiJerkController(gain=1.0, time_constant=0.05)
    one = simulate(build_model("clutch"), TipIn(), t_end=1.5, controller=control)
    other = simulate(regime_model(build_model("clutch")), TipIn(), t_end=1.5,
                     controller=control)
    np.testing.assert_array_equal(one.outputs["vehicle_acceleration"],
                                  other.outputs["vehicle_acceleration"])
    plain = simulate(build_model("clutch"), TipIn(), t_end=1.5)
    assert np.max(np.abs(one.outputs["vehicle_acceleration"]
                         - plain.outputs["vehicle_acceleration"])) > 1e-3


def test_a_custom_driveline_launch_is_refused_with_the_reason(custom_chain):
    with pytest.raises(ParameterError, match="'my-chain'.*clutch that can slip.*named models"):
        simulate(custom_chain, Launch(), v0=0.0, t_end=2.0)


def test_a_constant_demand_is_the_steady_mode_of_the_torque_law(lash_model):
    """``engine_torque`` is a number [N m] held by the generated law's steady mode:
    a demand equal to the steady torque leaves the steady motion where it is."""
    te0 = lash_model.steady_state(5.0).engine_torque
    r = simulate(lash_model, TipIn(t_step=0.2), t_end=0.5, engine_torque=te0)
    np.testing.assert_allclose(r.outputs["engine_torque"], te0, rtol=1e-12)
    np.testing.assert_allclose(r.outputs["vehicle_speed"], 5.0, rtol=1e-7)
    with pytest.raises(ParameterError, match="engine_torque"):
        simulate(lash_model, TipIn(t_step=0.2), t_end=0.5, engine_torque=lambda t, w: 0.0)


@pytest.mark.parametrize("solver", ["auto", "dopri5"])
def test_a_constant_demand_holds_a_linear_model_too(solver):
    """The same option on a model without regimes, with scipy or a compiled kernel: the
    steady torque holds the steady motion, a larger one accelerates the car."""
    model = build_model("clutch")
    te0 = model.steady_state(5.0).engine_torque
    r = simulate(model, TipIn(t_step=0.2), t_end=0.5, engine_torque=te0, solver=solver)
    np.testing.assert_allclose(r.outputs["engine_torque"], te0, rtol=1e-9)
    np.testing.assert_allclose(r.outputs["vehicle_speed"], 5.0, rtol=1e-7)
    assert r.map_excursions == [] and r.driveline is None
    more = simulate(model, TipIn(t_step=0.2), t_end=0.5, engine_torque=te0 + 10.0,
                    solver=solver)
    assert more.outputs["vehicle_speed"][-1] > 5.0 + 1e-3


def test_build_model_with_elements_is_a_model_with_regimes(custom_chain):
    """One builder: elements make a model with regimes, none the linear model; a named
    linear model becomes one without elements, a custom chain cannot."""
    from drivetrain.models import DrivelineModel
    from drivetrain.nonlinear import ClutchFrictionParameters, Regimes

    linear = build_model("clutch", lash={})
    assert type(linear) is DrivelineModel and linear.regimes is None and linear.elements == ()
    lash = build_model("clutch", lash={"driveshaft": 0.02})
    assert type(lash) is DrivelineModel and isinstance(lash.regimes, Regimes)
    assert lash.regimes.lash["driveshaft"].width == 0.02
    assert [el.label for el in lash.elements] == ["driveshaft_lash"]
    bare = regime_model(build_model("clutch"))
    assert isinstance(bare.regimes, Regimes) and bare.elements == ()
    assert regime_model(lash) is lash
    slipping = regime_model(lash, clutch_slip=True)
    assert slipping.regimes.clutch_friction == ClutchFrictionParameters()
    assert slipping.regimes.lash == lash.regimes.lash
    with pytest.raises(ParameterError, match="'my-chain'.*named models"):
        regime_model(custom_chain)
