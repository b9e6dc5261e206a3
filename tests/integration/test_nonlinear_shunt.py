"""Shunt: a tip-in through driveline lash.

Section 6.1: "The existence of a large gear backlash in the driveline will amplify this
type of oscillation starting with an initial jerk." The vehicle runs downhill in
overrun, so the lash rests on its coast flank; the tip-in unloads the shaft, the
engine side crosses the free play and hits the drive flank.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.models import build_model
from drivetrain.nonlinear import regime_model
from drivetrain.parameters import load_vehicle
from drivetrain.simulation import TipIn, simulate

GRADE = -0.03  # rad
WIDTH = 0.05  # rad of free play at the driveshaft
T_END = 2.5


@pytest.fixture(scope="module")
def runs():
    out = {}
    for key, lash in (("lash", {"driveshaft": WIDTH}), ("none", None)):
        # both with regimes: the balance of the run without lash is the reference
        model = regime_model(build_model(
            "clutch-driveshaft", overrides={"vehicle.grade": GRADE}, lash=lash
        ))
        out[key] = simulate(model, TipIn(), t_end=T_END)
    return out


def test_the_tip_in_crosses_the_lash(runs):
    r = runs["lash"]
    seq = [(e.before, e.after) for e in r.events]
    assert seq[:2] == [("negative_contact", "gap"), ("gap", "positive_contact")]
    t_open, t_close = r.events[0].time, r.events[1].time
    assert 1.0 < t_open < t_close < 1.2
    assert r.regimes["driveshaft_lash"][0] == -1
    assert r.regimes["driveshaft_lash"][-1] == 1


def test_lash_raises_the_first_peak_and_the_jerk(runs):
    with_lash, without = runs["lash"].metrics, runs["none"].metrics
    assert with_lash.first_peak_acceleration > 1.15 * without.first_peak_acceleration
    assert with_lash.max_jerk > 1.5 * without.max_jerk
    assert with_lash.first_cycle_peak_to_peak > 1.3 * without.first_cycle_peak_to_peak
    # lash delays the response by the time it takes to cross the free play
    assert with_lash.response_delay > without.response_delay + 0.03


def test_the_jerk_comes_when_the_lash_closes(runs):
    r = runs["lash"]
    t_close = r.first_event_time("driveshaft_lash", "positive_contact")
    jerk = np.gradient(r["vehicle_acceleration"], r.time)
    after = r.time > 1.0
    t_max = r.time[after][np.argmax(np.abs(jerk[after]))]
    assert t_close <= t_max <= t_close + 0.02
    # the filtered metric (10 Hz low-pass) peaks within its smoothing time of it
    assert abs(1.0 + r.metrics.time_to_max_jerk - t_close) < 0.05


def test_no_torque_crosses_the_gap_and_the_wheel_side_coasts(runs):
    r = runs["lash"]
    t_open, t_close = r.events[0].time, r.events[1].time
    inside = (r.time > t_open + 1e-3) & (r.time < t_close - 1e-3)
    assert inside.sum() > 10
    assert_allclose(r["driveshaft_torque"][inside], 0.0, atol=1e-9)
    # the wheel side is a free body: a = (m g sin(-grade) - R_v v - R_s v / r^2) / m_eq
    p = load_vehicle("textbook")
    rw = p.wheel.radius
    m_eq = p.vehicle.mass + (p.wheel.inertia + p.driveshaft.output_inertia) / rw**2
    v = r["vehicle_speed"][inside]
    force = p.vehicle.mass * p.vehicle.gravity * np.sin(-GRADE)
    a = (force - p.vehicle.damping * v - p.driveshaft.output_damping * v / rw**2) / m_eq
    assert_allclose(r["vehicle_acceleration"][inside], a, rtol=1e-9)


def test_energy_balance_of_the_shunt(runs):
    for r in runs.values():
        assert r.energy.relative_error < 1e-6
    # the lash's damper takes part of the energy, a term the balance must not miss
    lash_loss = runs["lash"].energy.dissipated["driveshaft_lash"][-1]
    assert lash_loss > 1e-4 * runs["lash"].energy.scale
