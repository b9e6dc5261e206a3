"""Metrics measured about a slowly varying trend (the rigid-body response).

The synthetic record is a drifting trend plus the second-order step deviation:
a(t) = r(t) + A_S (s(tau) - 1) for tau = t - t_event >= 0, with s the unit step
response of damping ZETA and natural frequency FN and r(t) a trend that jumps by
A_S at the event and then drifts (a vehicle that keeps accelerating on a map). The
oscillation about r is the second-order one whatever the drift, so its frequency
and damping are known in closed form and must not depend on the record length.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.errors import ParameterError
from drivetrain.metrics import batch_driveability_metrics, driveability_metrics

ZETA, FN, A_S, T_EVENT, DT = 0.15, 2.5, 1.9, 1.0, 1e-3
WD = 2.0 * math.pi * FN * math.sqrt(1.0 - ZETA**2)
M = math.exp(-math.pi * ZETA / math.sqrt(1.0 - ZETA**2))


def unit_step(tau):
    s = ZETA * 2.0 * math.pi * FN
    shape = np.cos(WD * tau) + ZETA / math.sqrt(1.0 - ZETA**2) * np.sin(WD * tau)
    return np.where(tau >= 0.0, 1.0 - np.exp(-s * np.maximum(tau, 0.0)) * shape, 0.0)


def trend(t):
    """A jump of A_S at the event, then a slow rise and a long decline [m/s^2]."""
    tau = np.maximum(t - T_EVENT, 0.0)
    drift = 0.05 * tau - 0.02 * tau**2
    return np.where(t >= T_EVENT, A_S * (1.0 + drift), 0.0)


def record(t_end):
    t = np.arange(0.0, t_end + DT / 2, DT)
    r = trend(t)
    return t, r + A_S * (unit_step(t - T_EVENT) - np.where(t >= T_EVENT, 1.0, 0.0)), r


@pytest.mark.parametrize("t_end", [2.5, 5.0, 10.0])
def test_figures_about_the_trend_do_not_depend_on_the_record_length(t_end):
    t, a, r = record(t_end)
    m = driveability_metrics(t, a, T_EVENT, trend=r)
    t_peak = math.pi / WD
    assert_allclose(m.shuffle_frequency, WD / (2.0 * math.pi), rtol=1e-4)
    assert_allclose(m.damping_ratio, ZETA, rtol=2e-3)
    assert_allclose(m.time_to_first_peak, t_peak, rtol=1e-4)
    # the demanded change is the trend at the first peak
    r_peak = float(trend(np.array([T_EVENT + t_peak]))[0])
    assert_allclose(m.reference_acceleration, r_peak, rtol=1e-4)
    assert_allclose(m.first_peak_acceleration, r_peak + A_S * M, rtol=1e-4)
    assert_allclose(m.overshoot_ratio, 1.0 + A_S * M / r_peak, rtol=1e-4)


def test_the_record_tail_is_no_reference_for_a_drifting_trend():
    """Guards against the settled value taken from the last samples: with the drift
    the damping ratio then changes with the record length (0.17 / 0.10 / none for
    the chapter's tip-in at 2.5 / 5 / 10 s)."""
    t, a, _ = record(10.0)
    tail = driveability_metrics(t, a, T_EVENT)
    assert not abs(tail.damping_ratio - ZETA) < 0.2 * ZETA


def test_settling_time_is_measured_about_the_trend():
    t, a, r = record(5.0)
    short = driveability_metrics(t[: int(3.0 / DT)], a[: int(3.0 / DT)], T_EVENT,
                                 trend=r[: int(3.0 / DT)])
    long = driveability_metrics(t, a, T_EVENT, trend=r)
    assert long.settled and short.settled
    assert_allclose(short.settling_time, long.settling_time, rtol=1e-9)
    # the band is 5 % of the reference change about the trend: the last extremum
    # outside it, A_S M^k > 0.05 |reference change|, ends the settling
    k_last = max(k for k in range(1, 40) if A_S * M**k > 0.05 * long.reference_change)
    assert k_last * math.pi / WD < long.settling_time < (k_last + 1) * math.pi / WD


def test_a_later_excitation_does_not_enter_frequency_and_damping():
    """The extremum sequence ends where the decay does: a second, larger kick later
    in the record is not part of the shuffle after the event."""
    t, a, r = record(8.0)
    kick = 0.8 * A_S * np.exp(-1.2 * np.maximum(t - 5.0, 0.0)) * np.sin(
        2.0 * math.pi * 1.0 * np.maximum(t - 5.0, 0.0))
    m = driveability_metrics(t, a + np.where(t >= 5.0, kick, 0.0), T_EVENT, trend=r)
    assert_allclose(m.shuffle_frequency, WD / (2.0 * math.pi), rtol=1e-4)
    assert_allclose(m.damping_ratio, ZETA, rtol=2e-3)
    # nor is its settling: the response settled before the kick, as without it
    plain = driveability_metrics(t, a, T_EVENT, trend=r)
    assert m.settled and plain.settled
    assert_allclose(m.settling_time, plain.settling_time, rtol=1e-12)
    assert m.settling_time + T_EVENT < 5.0


def test_batch_with_a_trend_equals_the_scalar_function():
    t, a, r = record(4.0)
    rows = np.vstack([a, 0.5 * a, -a])
    trends = np.vstack([r, 0.5 * r, -r])
    batch = batch_driveability_metrics(t, rows, T_EVENT, trend=trends)
    for i in range(rows.shape[0]):
        one = driveability_metrics(t, rows[i], T_EVENT, trend=trends[i]).to_dict()
        for name, values in batch.items():
            assert_allclose(values[i], one[name], rtol=1e-12, equal_nan=True, err_msg=name)
    shared = batch_driveability_metrics(t, rows[:1], T_EVENT, trend=r)
    assert_allclose(shared["damping_ratio"], batch["damping_ratio"][:1], rtol=1e-12)


def test_trend_must_match_the_record():
    t, a, r = record(3.0)
    with pytest.raises(ParameterError, match="trend"):
        driveability_metrics(t, a, T_EVENT, trend=r[:-1])
    with pytest.raises(ParameterError, match="trend"):
        batch_driveability_metrics(t, np.vstack([a, a]), T_EVENT, trend=np.vstack([r, r, r]))
    with pytest.raises(ParameterError, match="settled_value and trend"):
        driveability_metrics(t, a, T_EVENT, trend=r, settled_value=A_S)
