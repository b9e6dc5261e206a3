"""Driveability metrics on synthetic signals with known answers.

The reference signal is the unit-step response of a second-order system,
a(t) = a_s (1 - exp(-zeta wn tau) (cos(wd tau) + zeta / sqrt(1 - zeta^2) sin(wd tau))),
tau = t - t_event >= 0, whose extrema lie at tau = k pi / wd with deviations
from a_s of a_s M^k, M = exp(-pi zeta / sqrt(1 - zeta^2)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from drivetrain.metrics import driveability_metrics

ZETA, FN, A_S, T_EVENT = 0.1, 3.0, 2.0, 0.5
DT = 1e-3
# Crossing times come from linear interpolation between samples; its error is of
# order dt^2 |x''| / (8 |x'|), well below 1 % of the sample spacing here.
CROSSING_ATOL = 1e-5


def step_response(tau, zeta=ZETA, fn=FN, a_s=A_S):
    """Second-order step response at tau >= 0, zero before [m/s^2]."""
    tau = np.asarray(tau, dtype=float)
    wn = 2.0 * math.pi * fn
    wd = wn * math.sqrt(abs(1.0 - zeta**2))
    s = zeta * wn
    if zeta < 1.0:
        shape = np.cos(wd * tau) + zeta / math.sqrt(1.0 - zeta**2) * np.sin(wd * tau)
    else:
        shape = np.cosh(wd * tau) + zeta / math.sqrt(zeta**2 - 1.0) * np.sinh(wd * tau)
    out = a_s * (1.0 - np.exp(-s * tau) * shape)
    return np.where(tau >= 0.0, out, 0.0)


def record(duration=8.0, dt=DT, **kwargs):
    t = np.arange(0.0, duration, dt)
    return t, step_response(t - T_EVENT, **kwargs)


def overshoot(zeta):
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta**2))


def damped_frequency(zeta=ZETA, fn=FN):
    return 2.0 * math.pi * fn * math.sqrt(1.0 - zeta**2)


def last_band_exit(zeta, fn, band, horizon):
    """Last tau at which |x - 1| = band, by a fine scan plus root refinement."""
    def error(tau):
        return abs(step_response(tau, zeta, fn, 1.0) - 1.0) - band

    tau = np.linspace(1e-9, horizon, 2_000_001)
    outside = np.flatnonzero(error(tau) > 0.0)
    i = outside[-1]
    assert i < tau.size - 1, "the scan horizon is too short"
    return brentq(error, tau[i], tau[i + 1], xtol=1e-13)


def test_first_peak_overshoot_and_trough_match_closed_form():
    t, a = record()
    m = driveability_metrics(t, a, T_EVENT)
    wd, big_m = damped_frequency(), overshoot(ZETA)
    assert_allclose(m.time_to_first_peak, math.pi / wd, rtol=1e-5)
    assert_allclose(m.first_peak_acceleration, A_S * (1.0 + big_m), rtol=1e-6)
    assert_allclose(m.overshoot_ratio, 1.0 + big_m, rtol=1e-6)
    assert_allclose(m.time_to_first_trough, 2.0 * math.pi / wd, rtol=1e-5)
    assert_allclose(m.first_trough_acceleration, A_S * (1.0 - big_m**2), rtol=1e-6)
    assert_allclose(m.first_cycle_peak_to_peak, A_S * (big_m + big_m**2), rtol=1e-6)


def test_frequency_and_damping_ratio_match_closed_form():
    t, a = record()
    m = driveability_metrics(t, a, T_EVENT)
    assert_allclose(m.shuffle_frequency, damped_frequency() / (2.0 * math.pi), rtol=1e-6)
    assert_allclose(m.damping_ratio, ZETA, rtol=1e-5)
    assert_allclose(m.log_decrement, 2.0 * math.pi * ZETA / math.sqrt(1.0 - ZETA**2), rtol=1e-5)


def test_extremum_count_counts_half_cycles_above_the_detection_threshold():
    t, a = record()
    m = driveability_metrics(t, a, T_EVENT, oscillation_threshold=0.01)
    big_m = overshoot(ZETA)
    # Extrema k = 1, 2, ... have |x - 1| = M^k; those above 1 % are detected.
    assert m.extremum_count == math.floor(math.log(0.01) / math.log(big_m))


def test_settling_time_and_cycles_match_brute_force():
    t, a = record()
    band = 0.05
    m = driveability_metrics(t, a, T_EVENT, settle_band=band)
    expected = last_band_exit(ZETA, FN, band, horizon=4.0)
    assert m.settled
    assert_allclose(m.settling_time, expected, atol=CROSSING_ATOL)
    big_m = overshoot(ZETA)
    peaks_outside = sum(1 for k in range(1, 200, 2) if big_m**k > band)
    assert m.oscillation_cycles == peaks_outside


def test_response_delay_of_step_and_of_pure_delay():
    t, a = record()
    wd = damped_frequency()

    def rise(tau):
        return step_response(tau, a_s=1.0) - 0.1

    tau_10 = brentq(rise, 1e-9, math.pi / wd)
    m = driveability_metrics(t, a, T_EVENT, delay_threshold=0.1)
    assert_allclose(m.response_delay, tau_10, atol=CROSSING_ATOL)

    lag = 0.137
    delayed = step_response(t - T_EVENT - lag)
    md = driveability_metrics(t, delayed, T_EVENT, delay_threshold=0.1)
    assert_allclose(md.response_delay, lag + tau_10, atol=CROSSING_ATOL)
    assert_allclose(md.time_to_first_peak, lag + math.pi / wd, rtol=1e-5)
    assert_allclose(md.shuffle_frequency, wd / (2.0 * math.pi), rtol=1e-6)


def test_tip_out_reports_overshoot_in_the_direction_of_the_change():
    t, a = record()
    before = 1.5
    tip_out = before - a
    m = driveability_metrics(t, tip_out, T_EVENT)
    wd, big_m = damped_frequency(), overshoot(ZETA)
    assert_allclose(m.initial_acceleration, before, rtol=1e-12)
    assert_allclose(m.reference_change, -A_S, rtol=1e-6)
    assert_allclose(m.time_to_first_peak, math.pi / wd, rtol=1e-5)
    assert_allclose(m.first_peak_acceleration, before - A_S * (1.0 + big_m), rtol=1e-6)
    assert_allclose(m.overshoot_ratio, 1.0 + big_m, rtol=1e-6)
    assert_allclose(m.first_cycle_peak_to_peak, A_S * (big_m + big_m**2), rtol=1e-6)
    assert_allclose(m.damping_ratio, ZETA, rtol=1e-5)
    tip_in = driveability_metrics(t, a, T_EVENT)
    # Mirroring the record changes the sign of the jerk only.
    assert_allclose(m.max_jerk, tip_in.max_jerk, rtol=1e-12)
    assert_allclose(m.settling_time, tip_in.settling_time, rtol=1e-9)


def test_pre_event_offset_is_removed():
    t, a = record()
    offset = 0.7
    m = driveability_metrics(t, a + offset, T_EVENT)
    assert_allclose(m.initial_acceleration, offset, rtol=1e-12)
    assert_allclose(m.first_peak_acceleration, offset + A_S * (1.0 + overshoot(ZETA)),
                    rtol=1e-6)
    assert_allclose(m.overshoot_ratio, 1.0 + overshoot(ZETA), rtol=1e-6)


def test_given_settled_value_is_used():
    t, a = record(duration=3.0)
    m = driveability_metrics(t, a, T_EVENT, settled_value=A_S, initial_value=0.0)
    assert m.reference_acceleration == A_S
    assert m.initial_acceleration == 0.0
    assert_allclose(m.damping_ratio, ZETA, rtol=1e-5)


def test_overdamped_response_has_no_peak_but_settles():
    zeta = 1.5
    t, a = record(zeta=zeta)
    m = driveability_metrics(t, a, T_EVENT)
    assert math.isnan(m.time_to_first_peak)
    assert math.isnan(m.first_cycle_peak_to_peak)
    assert math.isnan(m.damping_ratio)
    assert m.extremum_count == 0
    assert m.oscillation_cycles == 0
    assert m.settled
    expected = last_band_exit(zeta, FN, 0.05, horizon=3.0)
    assert_allclose(m.settling_time, expected, atol=CROSSING_ATOL)


def test_record_ending_before_settling_is_flagged():
    t, a = record(duration=2.0, zeta=0.02)
    m = driveability_metrics(t, a, T_EVENT)
    assert not m.settled
    assert math.isnan(m.settling_time)


def test_response_settling_inside_the_averaging_window_is_not_settled():
    # The record ends 0.03 s after the last exit from the 5 % band, so the band
    # does not hold over the last 10 % (about 0.16 s) of the response.
    exit_tau = last_band_exit(ZETA, FN, 0.05, horizon=4.0)
    t = np.arange(0.0, T_EVENT + exit_tau + 0.03, DT)
    a = step_response(t - T_EVENT)
    m = driveability_metrics(t, a, T_EVENT, settled_value=A_S)
    assert not m.settled
    m_long = driveability_metrics(t, a, T_EVENT, settled_value=A_S, settled_fraction=0.01)
    assert m_long.settled
    assert_allclose(m_long.settling_time, exit_tau, atol=CROSSING_ATOL)


def test_max_jerk_of_a_ramp_is_its_slope():
    slope = 3.7
    t = np.arange(0.0, 2.0, DT)
    a = 0.3 + slope * t
    m = driveability_metrics(t, a, 0.5)
    assert_allclose(m.max_jerk, slope, rtol=1e-5)


@pytest.mark.parametrize("frequency", [2.0, 10.0])
def test_max_jerk_of_a_sinusoid_follows_the_filter_gain(frequency):
    # filtfilt applies |H|^2 = 1 / (1 + (f/fc)^4) of the order-2 Butterworth.
    amplitude, cutoff, dt = 1.3, 10.0, 2e-4
    t = np.arange(0.0, 3.0 + dt / 2, dt)
    a = amplitude * np.sin(2.0 * math.pi * frequency * t)
    m = driveability_metrics(t, a, 0.0, jerk_cutoff_hz=cutoff)
    expected = amplitude * 2.0 * math.pi * frequency / (1.0 + (frequency / cutoff) ** 4)
    assert_allclose(m.max_jerk, expected, rtol=1e-4)


def test_non_uniform_sampling_is_resampled():
    rng = np.random.default_rng(7)
    n = 8000
    t = np.arange(n) * DT + rng.uniform(-0.3, 0.3, n) * DT
    t[0] = 0.0
    a = step_response(t - T_EVENT)
    m = driveability_metrics(t, a, T_EVENT)
    wd, big_m = damped_frequency(), overshoot(ZETA)
    assert_allclose(m.time_to_first_peak, math.pi / wd, rtol=1e-3)
    assert_allclose(m.overshoot_ratio, 1.0 + big_m, rtol=1e-3)
    assert_allclose(m.shuffle_frequency, wd / (2.0 * math.pi), rtol=1e-3)
    assert_allclose(m.damping_ratio, ZETA, rtol=1e-2)
    assert_allclose(m.settling_time, last_band_exit(ZETA, FN, 0.05, 4.0), atol=1e-3)


def test_event_between_samples():
    t = np.arange(0.0, 8.0, DT)
    te = 0.5004
    a = step_response(t - te)
    m = driveability_metrics(t, a, te)
    assert_allclose(m.time_to_first_peak, math.pi / damped_frequency(), rtol=1e-5)
    assert_allclose(m.overshoot_ratio, 1.0 + overshoot(ZETA), rtol=1e-6)


@settings(max_examples=15, deadline=None)
@given(
    zeta=st.floats(0.05, 0.4),
    fn=st.floats(2.0, 8.0),
    a_s=st.one_of(st.floats(-3.0, -0.2), st.floats(0.2, 3.0)),
)
def test_frequency_and_damping_are_recovered_over_a_range(zeta, fn, a_s):
    t = np.arange(0.0, 15.0, DT)
    a = step_response(t - T_EVENT, zeta=zeta, fn=fn, a_s=a_s)
    m = driveability_metrics(t, a, T_EVENT)
    wd = damped_frequency(zeta, fn)
    assert_allclose(m.shuffle_frequency, wd / (2.0 * math.pi), rtol=1e-4)
    assert_allclose(m.damping_ratio, zeta, rtol=2e-3)
    assert_allclose(m.overshoot_ratio, 1.0 + overshoot(zeta), rtol=1e-5)
    assert_allclose(m.time_to_first_peak, math.pi / wd, rtol=1e-4)


def test_step_on_the_grid_settles_at_once_and_has_the_filter_jerk():
    # Zero-phase filtering applies |H|^2 = 1 / (1 + (f/fc)^4); the filtered step's
    # largest slope is its impulse response at 0, H * integral |H|^2 df
    # = H * pi fc / sqrt(2).
    dt, cutoff, height = 2e-4, 10.0, 1.1
    t = np.arange(0.0, 4.0, dt)
    a = np.where(t >= 1.0 - dt / 2, 0.2 + height, 0.2)
    m = driveability_metrics(t, a, 1.0, jerk_cutoff_hz=cutoff)
    assert m.settled
    assert m.settling_time == 0.0
    assert m.response_delay == 0.0
    assert math.isnan(m.time_to_first_peak)
    assert_allclose(m.max_jerk, height * math.pi * cutoff / math.sqrt(2.0), rtol=2e-4)
