"""Dry-clutch engagement of two free inertias: the textbook closed form.

An engine side I_1 turning at omega_0 and a load side I_2 at rest, joined by faces
that slide with a constant friction torque T_f and no other torque acting:

    omega_1 = omega_0 - T_f t / I_1,    omega_2 = T_f t / I_2,
    lock-up at t* = omega_0 I_1 I_2 / (T_f (I_1 + I_2)) at omega* = I_1 omega_0 / (I_1 + I_2),
    energy absorbed by the faces = I_1 I_2 omega_0^2 / (2 (I_1 + I_2)),

the kinetic energy of the relative motion, whatever the friction torque (the classic
clutch-engagement loss; e.g. Mashadi and Crolla, Vehicle Powertrain Systems, ch. 4).
"""

import pytest
from numpy.testing import assert_allclose

from drivetrain.components.clutch_friction import ClutchFrictionParameters
from drivetrain.models import build_model
from drivetrain.parameters import load_vehicle
from drivetrain.simulation import Launch, simulate

# no losses anywhere: the two sides are free inertias
LOSSLESS = {
    "engine.damping": 0.0,
    "gearbox.damping": 0.0,
    "final_drive.input_damping": 0.0,
    "final_drive.output_damping": 0.0,
    "driveshaft.output_damping": 0.0,
    "vehicle.damping": 0.0,
}
FRICTION = ClutchFrictionParameters(clamp_force=2000.0, disc_inertia=0.01)
OMEGA0 = 150.0  # rad/s


@pytest.fixture(scope="module")
def engagement():
    model = build_model("rigid", overrides=LOSSLESS, clutch_friction=FRICTION)
    launch = Launch(t_step=0.9, clutch_start=0.0, clutch_duration=0.0, idle_speed=OMEGA0)
    r = simulate(
        model, launch, t_end=1.0, dt=1e-4, engine_torque=0.0
    )
    return r


def inertias():
    p = load_vehicle("textbook")
    n_g, n_f, rw = p.gear_ratio(1), p.final_drive.ratio, p.wheel.radius
    i1 = p.engine.inertia
    # everything behind the faces, referred to the clutch disc (rigid model, Eq 6.6)
    fd = p.final_drive
    i2 = FRICTION.disc_inertia + p.clutch.inertia
    i2 += (p.gearbox.inertia + fd.input_inertia) / n_g**2
    wheel_side = p.driveshaft.output_inertia + p.wheel.inertia + p.vehicle.mass * rw**2
    i2 += (fd.crownwheel_inertia + fd.output_inertia + wheel_side) / (n_g * n_f) ** 2
    return i1, i2


def test_lock_up_time_and_speed(engagement):
    i1, i2 = inertias()
    tf = FRICTION.kinetic_torque(FRICTION.clamp_force)
    t_lock = OMEGA0 * i1 * i2 / (tf * (i1 + i2))
    (event,) = engagement.events
    assert (event.before, event.after) == ("slipping", "locked")
    assert_allclose(event.time, t_lock, rtol=1e-7)
    after = engagement.time > t_lock
    assert_allclose(engagement["engine_speed"][after], i1 * OMEGA0 / (i1 + i2), rtol=1e-7)
    slipping = engagement.time < t_lock
    t = engagement.time[slipping]
    assert_allclose(engagement["engine_speed"][slipping], OMEGA0 - tf * t / i1, rtol=1e-8)
    assert_allclose(engagement["clutch_disc_speed"][slipping], tf * t / i2, rtol=1e-7,
                    atol=1e-9)


def test_the_faces_absorb_the_relative_kinetic_energy(engagement):
    i1, i2 = inertias()
    expected = i1 * i2 * OMEGA0**2 / (2 * (i1 + i2))
    assert_allclose(engagement.energy.dissipated["clutch_friction"][-1], expected, rtol=1e-7)
    assert engagement.energy.relative_error < 1e-6
