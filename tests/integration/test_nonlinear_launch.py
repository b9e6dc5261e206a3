"""Clutch engagement: a launch from standstill and slip in the engaged phase (section 6.3.2).

Slip phase, lock-up event and the shuffle it leaves behind; the energy the faces
absorb is the integral of slip speed times friction torque.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.components.clutch_friction import ClutchFrictionParameters, ClutchPhase
from drivetrain.linear import modes
from drivetrain.models import build_model
from drivetrain.simulation import Launch, TipIn, simulate

FRICTION = ClutchFrictionParameters()
LAUNCH = Launch()
T_END = 3.0


@pytest.fixture(scope="module")
def model():
    return build_model("clutch-driveshaft", clutch_friction=FRICTION)


@pytest.fixture(scope="module")
def launch(model):
    return simulate(model, LAUNCH, t_end=T_END, dt=2e-4)


def test_slip_then_one_lock_up(launch):
    r = launch
    assert [(e.element, e.before, e.after) for e in r.events] == [
        ("clutch", "slipping", "locked")
    ]
    t_lock = r.events[0].time
    assert LAUNCH.clutch_start < t_lock < LAUNCH.clutch_start + LAUNCH.clutch_duration
    before, after = r.time < t_lock, r.time > t_lock
    assert np.all(r.regimes["clutch"][before] == 0)
    assert np.all(r.regimes["clutch"][after] == 1)
    slip = r["engine_speed"] - r["clutch_disc_speed"]
    assert np.all(slip[before] > 0)
    assert_allclose(slip[after], 0.0, atol=1e-9)
    # at the start: engine at idle, vehicle at rest
    assert_allclose(r["engine_speed"][0], LAUNCH.idle_speed)
    assert_allclose(r["vehicle_speed"][0], 0.0, atol=1e-12)


def test_friction_torque_follows_the_pedal(launch):
    r = launch
    t_lock = r.events[0].time
    slipping = r.time < t_lock
    t = r.time[slipping]
    s = np.clip((t - LAUNCH.clutch_start) / LAUNCH.clutch_duration, 0, 1)
    expected = 0.30 * 3000.0 * (3 * s**2 - 2 * s**3) * 0.10 * 2  # mu_k F_n(t) r_m N
    assert_allclose(r["clutch_friction_torque"][slipping], expected, rtol=1e-12, atol=1e-12)


def test_shuffle_after_lock_up_at_the_locked_drivelines_frequency(model, launch):
    r = launch
    t_lock = r.events[0].time
    after = r.time > t_lock + 0.05
    a = r["vehicle_acceleration"][after]
    t = r.time[after]
    trend = np.polyval(np.polyfit(t, a, 2), t)
    osc = a - trend
    crossings = t[1:][np.diff(np.sign(osc)) != 0]
    assert crossings.size >= 4
    f_sim = 1.0 / (2 * np.mean(np.diff(crossings[:4])))
    i = int(np.searchsorted(r.time, t_lock + 0.05))
    xl = model.regimes.map_state(r.states[:, i], ClutchPhase.SLIPPING, ClutchPhase.LOCKED)
    ev = modes(model.regimes.linearise(xl, phase=ClutchPhase.LOCKED).state_space).eigenvalues
    f_lin = np.min(np.abs(ev.imag[ev.imag > 0])) / (2 * np.pi)
    assert_allclose(f_sim, f_lin, rtol=0.1)
    assert np.ptp(osc) > 0.5  # m/s^2: a felt shuffle


def test_clutch_energy_is_the_integral_of_slip_speed_times_friction_torque(launch):
    r = launch
    power = r["clutch_slip_speed"] * r["clutch_friction_torque"]
    assert np.all(power >= 0)
    trapezoid = np.trapezoid(power, r.time)
    assert_allclose(r.energy.dissipated["clutch_friction"][-1], trapezoid, rtol=1e-6)
    assert r.energy.relative_error < 1e-6
    assert abs(r.info["switch_loss"]) < 1e-9 * r.energy.scale


def test_slip_in_the_engaged_phase_starts_when_the_torque_reaches_the_capacity():
    weak = ClutchFrictionParameters(clamp_force=1500.0)
    capacity = weak.static_capacity(1500.0)
    r = simulate(
        build_model("clutch-driveshaft", clutch_friction=weak), TipIn(), t_end=2.0
    )
    kinds = [(e.before, e.after) for e in r.events]
    assert kinds[:2] == [("locked", "slipping"), ("slipping", "locked")]
    # the same driveline with faces that never slip: its interface torque reaches the
    # weak clutch's capacity exactly when the weak clutch breaks away
    strong = ClutchFrictionParameters(clamp_force=1e6)
    ref = simulate(
        build_model("clutch-driveshaft", clutch_friction=strong), TipIn(), t_end=1.5,
        dt=1e-5,
    )
    assert ref.events == []
    torque = ref["clutch_interface_torque"]
    k = int(np.argmax(torque >= capacity))
    t_cross = np.interp(capacity, torque[k - 1 : k + 1], ref.time[k - 1 : k + 1])
    assert_allclose(r.events[0].time, t_cross, atol=1e-6)
    assert r.energy.relative_error < 1e-6


def test_a_smooth_friction_law_approaches_exact_stick_slip(model, launch):
    smooth = build_model(
        "clutch-driveshaft", clutch_friction=ClutchFrictionParameters(smoothing_speed=0.05)
    )
    r = simulate(smooth, LAUNCH, t_end=T_END)
    i = r.time.size - 1
    exact = launch["vehicle_speed"][int(round(T_END / 2e-4))]
    assert_allclose(r["vehicle_speed"][i], exact, rtol=5e-3)
    assert r.energy.relative_error < 1e-6
    assert_allclose(
        r.energy.dissipated["clutch_friction"][-1],
        launch.energy.dissipated["clutch_friction"][-1],
        rtol=1e-2,
    )
