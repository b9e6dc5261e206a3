"""The non-linear models reduce to the chapter's linear results where they should.

* Example 6.5.3 (clutch and driveshaft compliances, 100 % tip-in): lash of zero width
  in the driveshaft, with the shaft's own stiffness and damping, is the shaft of
  Fig 6.10 as long as the contact law's corrections stay idle: the shaft never
  unloads and its damping torque never exceeds its spring torque. From 10 m/s both
  hold (checked on the linear response); a clutch whose capacity is never reached is
  the engaged clutch of section 6.3.2 (its friction plate merged into the engine
  inertia).
* Eqs. (6.50)-(6.51): the engine-speed ripple that a firing harmonic of the torque
  causes has the amplitude of the state-space frequency response at that frequency.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.components.clutch_friction import ClutchFrictionParameters
from drivetrain.models import build_model
from drivetrain.nonlinear import EnginePulsation
from drivetrain.simulation import TipIn, simulate

T_END = 3.0
V0 = 10.0
SIGNALS = ("engine_speed", "vehicle_speed", "clutch_twist", "driveshaft_twist")


@pytest.fixture(scope="module")
def example_6_5_3():
    return simulate(build_model("clutch-driveshaft"), TipIn(), v0=V0, t_end=T_END, rtol=1e-10,
                    atol=1e-12)


def compare(result, reference):
    for name in SIGNALS:
        scale = np.max(np.abs(reference[name]))
        assert_allclose(result[name], reference[name], rtol=0, atol=1e-6 * scale, err_msg=name)
    a = reference["vehicle_acceleration"]
    assert_allclose(result["vehicle_acceleration"], a, rtol=0, atol=1e-6 * np.max(np.abs(a)))


def test_zero_width_lash_is_the_chapters_driveshaft(example_6_5_3):
    q = example_6_5_3["driveshaft_twist"]
    rate = np.gradient(q, example_6_5_3.time)
    assert np.all(q > 0) and np.max(200.0 * rate / (10000.0 * q)) < 0.9  # R_Sv f < k_S q
    model = build_model("clutch-driveshaft", lash={"driveshaft": 0.0})
    r = simulate(model, TipIn(), v0=V0, t_end=T_END, rtol=1e-10, atol=1e-12)
    assert np.all(r.regimes["driveshaft_lash"] == 1)  # the shaft stays loaded
    compare(r, example_6_5_3)


def test_a_clutch_that_never_slips_is_the_engaged_clutch():
    # from 5 m/s, as in Example 6.5.3 itself
    disc = 0.01
    model = build_model(
        "clutch-driveshaft", clutch_friction=ClutchFrictionParameters(clamp_force=1e6,
                                                                      disc_inertia=disc)
    )
    r = simulate(model, TipIn(), t_end=T_END, rtol=1e-10, atol=1e-12)
    assert r.events == []
    assert np.all(r.regimes["clutch"] == 1)
    reference = simulate(
        build_model("clutch-driveshaft", overrides={"engine.inertia": 0.30 + disc}),
        TipIn(),
        t_end=T_END,
        rtol=1e-10,
        atol=1e-12,
    )
    compare(r, reference)


def test_firing_harmonics_ripple_as_the_state_space_frequency_response():
    pulsation = EnginePulsation(cylinders=4, relative_amplitudes=(0.5, 0.2))
    model = build_model("clutch-driveshaft", pulsation=pulsation)
    te0 = model.steady_state(5.0).engine_torque
    r = simulate(
        model,
        TipIn(t_step=1.0),
        t_end=1.2,
        dt=2e-4,
        rtol=1e-7,
        atol=1e-8,
        engine_torque=te0,  # steady mean torque
    )
    assert r.energy.relative_error < 1e-6
    theta, w, t = r["theta_crank"], r["engine_speed"], r.time
    window = (t > 0.4) & (t < 1.2)  # after the start-up transient of the fast modes
    ss = build_model("clutch-driveshaft").state_space(outputs=("engine_speed",))
    A, B, C, D = (np.asarray(M) for M in (ss.A, ss.B, ss.C, ss.D))
    omega0 = w[0]
    # least-squares fit of each harmonic, with the shuffle mode and a trend beside them
    shuffle = 2 * np.pi * 2.5 * t[window]
    columns = [np.ones(window.sum()), t[window], np.cos(shuffle), np.sin(shuffle)]
    for order in pulsation.orders:
        columns += [np.cos(order * theta[window]), np.sin(order * theta[window])]
    coef, *_ = np.linalg.lstsq(np.column_stack(columns), w[window], rcond=None)
    for j, (a, order) in enumerate(zip(pulsation.relative_amplitudes, pulsation.orders,
                                       strict=True)):
        amplitude = np.hypot(coef[4 + 2 * j], coef[5 + 2 * j])
        s = 1j * order * omega0
        gain = abs((C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D)[0, 0])
        assert_allclose(amplitude, gain * a * te0, rtol=1e-3)
