"""simulate(): torque law, steady start, result metadata, integrator robustness."""

import functools
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.models import build_model
from drivetrain.parameters import load_vehicle
from drivetrain.simulation import (
    SCIPY_METHODS,
    Segment,
    TipIn,
    TipOut,
    TorqueMode,
    simulate,
)

P = load_vehicle("textbook")
WOT_FIT = np.polyfit(P.engine_map.wot_speed, P.engine_map.wot_torque, 2)  # Fig. 6.24


def mt_torque(omega, throttle):
    """MT formula of Fig. 6.25, T_WOT(N) / (1 + exp(-11.12 - 0.0888 thr))^((1.003 N)^1.824),
    N in rpm, with the power written as exp(-(1.003 N)^1.824 log1p(exp(...))): the literal
    1 + 2e-9 at full throttle keeps only ~8 digits of its logarithm."""
    rpm = np.asarray(omega) * 30.0 / math.pi
    return np.polyval(WOT_FIT, rpm) * np.exp(
        -((1.003 * rpm) ** 1.824) * np.log1p(np.exp(-11.12 - 0.0888 * np.asarray(throttle)))
    )


@functools.cache
def model(name):
    return build_model(name)


def torque_law(seg, t, omega, steady_torque=16.5):
    """The engine torque of the clutch model's generated system in segment `seg` at time
    `t` [s] and engine speeds `omega` [rad/s] (steady states at those speeds)."""
    num = model("clutch").numeric
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    X = np.column_stack([num.steady_state(w * 0.3 / 12.0).state_vector for w in omega])
    p = num.segment_parameters(seg, steady_torque)
    Y = num.system.outputs(np.full(omega.size, t), X, p, num.system.derived(p))
    assert_allclose(Y[:, num.output_names.index("engine_speed")], omega, rtol=1e-12)
    return Y[:, num.output_names.index("engine_torque")]


def test_engine_torque_law():
    """STEADY gives T_e0, BRAKING -0.1 omega (Problem 6.9), MAP the MT formula (Fig. 6.25)."""
    omega = np.array([150.0, 300.0, 450.0])
    assert_allclose(torque_law(Segment(0, 1, TorqueMode.STEADY), 0.5, omega), [16.5] * 3)
    assert_allclose(torque_law(Segment(1, 2, TorqueMode.BRAKING), 1.5, omega), -0.1 * omega)
    seg = Segment(1.0, 2.0, TorqueMode.MAP, 20.0, 40.0)
    # the generated law raises b = 1 + exp(-11.12 - 0.0888 thr) (1 + 4e-7 at 40 %) to
    # the power (1.003 N)^1.824 (4e6 at 4300 rpm): the rounding of b alone moves the
    # torque by up to 5e-10 of itself (the reference takes log1p of the small part)
    assert_allclose(torque_law(seg, 1.5, omega), mt_torque(omega, 40.0), rtol=1e-9)
    # throttle beyond 100 % in a segment's line is clipped to 100 %
    assert_allclose(torque_law(seg, 3.0, omega), mt_torque(omega, 100.0), rtol=1e-9)


def test_steady_phase_holds_the_chapter_steady_state():
    """Before the event the clutch model rests at Example 6.5.1a's state:
    omega_e0 = n v0 / r_W, theta_C0 = r_W R_CC v0 / (n k_C), v = v0."""
    result = simulate(model("clutch"), TipIn(t_step=1.0), v0=5.0, t_end=2.0)
    n, r_W = 12.0, 0.3
    R_CC = 20.0 + (0.1 + 0.1 + 16.0 * (0.5 + 0.02)) / r_W**2  # Eq. (6.11), Table 6.1
    before = result.time < 1.0
    assert_allclose(result["engine_speed"][before], n * 5.0 / r_W, rtol=1e-10)
    assert_allclose(result["clutch_twist"][before], r_W * R_CC * 5.0 / (n * 500.0), rtol=1e-9)
    assert_allclose(result["vehicle_speed"][before], 5.0, rtol=1e-10)
    assert_allclose(result["vehicle_acceleration"][before], 0.0, atol=1e-9)


def test_result_metadata_and_units():
    result = simulate(model("driveshaft"), TipOut(t_step=0.5), v0=10.0, t_end=1.5)
    assert result.model == "driveshaft"
    assert result.event_time == 0.5
    assert isinstance(result.maneuver, TipOut)
    assert result.state_names == model("driveshaft").state_names
    assert result.info["method"] == "LSODA" and result.info["steps"] > 0
    assert result.info["v0"] == 10.0
    assert_allclose(result.info["steady_state"].vehicle_speed, 10.0)
    expected_units = {
        "engine_speed": "rad/s",
        "vehicle_speed": "m/s",
        "vehicle_acceleration": "m/s^2",
        "engine_torque": "N m",
        "driveshaft_twist": "rad",
    }
    for name, unit in expected_units.items():
        assert result.units[name] == unit, name
    assert "clutch_twist" not in result.outputs


def test_default_manoeuvre_is_full_throttle_tip_in_at_one_second():
    result = simulate(model("rigid"), t_end=2.0)
    assert isinstance(result.maneuver, TipIn)
    after = result.time >= 1.0
    w = result["engine_speed"][after]
    # the generated law evaluates the map's power of the speed as exp(e log b): a
    # difference of |e log b| roundings (about 1e-10 relative here)
    assert_allclose(result["engine_torque"][after], mt_torque(w, 100.0), rtol=1e-9)


def test_engine_torque_output_follows_the_segments():
    result = simulate(model("clutch"), TipOut(t_step=1.0), v0=10.0, t_end=2.0)
    t, w = result.time, result["engine_speed"]
    te0 = result.info["steady_state"].engine_torque
    assert_allclose(result["engine_torque"][t < 1.0], te0, rtol=1e-12)
    assert_allclose(result["engine_torque"][t >= 1.0], -0.1 * w[t >= 1.0], rtol=1e-12)


@pytest.mark.parametrize("method", SCIPY_METHODS)
def test_every_scipy_method_gives_the_same_answer(method):
    """All solve_ivp methods agree at rtol 1e-9 on the clutch tip-in (1e-6 of the peak)."""
    kw = dict(v0=5.0, t_end=2.0, rtol=1e-9, atol=1e-11)
    result = simulate(model("clutch"), TipIn(), solver=method, **kw)
    tight = simulate(model("clutch"), TipIn(), solver="DOP853", **(kw | {"rtol": 1e-12}))
    for name in ("engine_speed", "clutch_twist", "vehicle_speed", "vehicle_acceleration"):
        peak = np.max(np.abs(tight[name]))
        assert_allclose(result[name], tight[name], rtol=0, atol=1e-6 * peak, err_msg=name)


def test_explicit_method_on_a_stiff_model_does_not_stop_with_a_parameter_error():
    """Guards against a bug: with k = 1e7 N m/rad an explicit method's trial stage could
    overshoot to a negative engine speed, where the engine map raises ParameterError;
    that ended the run with "engine speed -1.3e10 rad/s is not allowed" although the user
    had given no such value. The trial stage must just be rejected by the step control.
    """
    stiff = build_model(
        "clutch-driveshaft", overrides={"clutch.stiffness": 1e7, "driveshaft.stiffness": 1e7}
    )
    kw = dict(v0=5.0, t_end=0.15)
    explicit = simulate(stiff, TipIn(t_step=0.05), solver="DOP853", rtol=1e-6, atol=1e-8, **kw)
    implicit = simulate(stiff, TipIn(t_step=0.05), solver="Radau", rtol=1e-9, atol=1e-11, **kw)
    assert_allclose(explicit["vehicle_speed"], implicit["vehicle_speed"], rtol=1e-5)
    assert np.min(explicit["engine_speed"]) > 0
