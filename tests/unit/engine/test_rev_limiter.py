"""The governed engine torque: the map inside its range, the rev limiter's fuel cut above it."""

import math

import numpy as np
import pytest
import sympy
from numpy.testing import assert_allclose

from drivetrain.engine import EngineTorqueMap
from drivetrain.engine.formulas import REV_LIMITER_BAND_RPM
from drivetrain.errors import ParameterError
from drivetrain.parameters import load_vehicle

PARAMS = load_vehicle("textbook")
ENGINE = EngineTorqueMap.from_vehicle(PARAMS)
C_B = PARAMS.engine.braking_coefficient
RPM = math.pi / 30.0
TOP = 5300.0 * RPM  # last row of the textbook's WOT table
BAND = REV_LIMITER_BAND_RPM * RPM


@pytest.mark.parametrize("throttle", [0.0, 10.0, 40.0, 100.0])
def test_inside_the_map_the_governed_torque_is_the_map_to_the_last_bit(throttle):
    omega = np.linspace(1000.0 * RPM, TOP, 57)
    assert np.array_equal(ENGINE.governed_torque(omega, throttle, C_B),
                          ENGINE.torque(omega, throttle))


@pytest.mark.parametrize("throttle", [10.0, 100.0])
def test_above_the_band_the_fuel_is_cut_and_the_engine_drags(throttle):
    """Guards against the silent extrapolation: 19,099 rpm at WOT gave -842 N m."""
    omega = np.array([TOP + BAND, TOP + 2 * BAND, 19099.0 * RPM])
    assert_allclose(ENGINE.governed_torque(omega, throttle, C_B), -C_B * omega, rtol=1e-14)
    assert_allclose(ENGINE.governed_torque(19099.0 * RPM, 100.0, C_B), -200.0, rtol=1e-3)


def test_the_fuel_cut_blends_smoothly_across_the_band():
    """Continuous with a continuous slope at both ends of the band (a C1 law)."""
    h = 1e-6
    for edge in (TOP, TOP + BAND):
        below = ENGINE.governed_torque(edge - h, 100.0, C_B)
        above = ENGINE.governed_torque(edge + h, 100.0, C_B)
        assert abs(above - below) < 1e-3
        slope_below = (below - ENGINE.governed_torque(edge - 1e3 * h, 100.0, C_B)) / (1e3 * h - h)
        slope_above = (ENGINE.governed_torque(edge + 1e3 * h, 100.0, C_B) - above) / (1e3 * h - h)
        assert slope_below == pytest.approx(slope_above, abs=0.05)
    # halfway the smooth step s^2 (3 - 2 s) weighs map and drag equally
    mid = TOP + BAND / 2
    expected = 0.5 * ENGINE.torque(mid, 100.0, extrapolate=True) + 0.5 * (-C_B * mid)
    assert ENGINE.governed_torque(mid, 100.0, C_B) == pytest.approx(expected, rel=1e-12)


def test_below_the_map_the_fit_is_continued():
    omega = np.array([800.0, 500.0]) * RPM
    assert_allclose(ENGINE.governed_torque(omega, 40.0, C_B),
                    ENGINE.torque(omega, 40.0, extrapolate=True), rtol=1e-14)


def test_governed_sympy_expression_equals_the_numbers():
    """One law: the expression compiled for the kernels is the numeric law."""
    w, thr = sympy.symbols("w thr", real=True)
    f = sympy.lambdify([w, thr], ENGINE.governed_sympy_expr(w, thr, C_B), "math")
    for omega in np.linspace(10.0, 1.5 * TOP, 61):
        for throttle in (0.0, 30.0, 100.0):
            assert f(float(omega), throttle) == pytest.approx(
                ENGINE.governed_torque(omega, throttle, C_B), rel=1e-9, abs=1e-9)


def test_governed_torque_rejects_negative_speeds_and_bad_throttle():
    with pytest.raises(ParameterError, match="not allowed"):
        ENGINE.governed_torque(-1.0, 50.0, C_B)
    with pytest.raises(ParameterError, match="0-100 %"):
        ENGINE.governed_torque(300.0, 120.0, C_B)


def test_excess_speed_is_signed_distance_outside_the_range():
    low, high = ENGINE.speed_range
    assert_allclose(ENGINE.excess_speed([low - 3.0, low, 300.0, high, high + 2.0]),
                    [-3.0, 0.0, 0.0, 0.0, 2.0], atol=1e-12)
