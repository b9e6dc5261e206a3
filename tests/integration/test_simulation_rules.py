"""Physical rules and input handling of the time simulation (section 6.5).

* A very stiff clutch and driveshaft make the clutch-driveshaft model behave as the rigid
  driveline of Eq. (6.9) once the (fast, damped) shaft modes have died out.
* Energy: over a tip-out of the (then linear) clutch-driveshaft model, the engine's work
  plus the initial kinetic and spring energy equals the final stored energy plus what
  every damper dissipated, all computed from the model's outputs.
* The output grid is uniform; pulse, ramp and CSV-table manoeuvres apply the throttle
  they describe; bad inputs raise ParameterError.
"""

import functools
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import simpson, solve_ivp

from drivetrain.errors import FileFormatError, ParameterError
from drivetrain.models import build_model
from drivetrain.parameters import load_vehicle
from drivetrain.physics import evaluate_with_vehicle, steady_state_rigid
from drivetrain.simulation import (
    ThrottlePulse,
    ThrottleRamp,
    ThrottleTable,
    TipIn,
    TipOut,
    simulate,
)

P = load_vehicle("textbook")
WOT_FIT = np.polyfit(P.engine_map.wot_speed, P.engine_map.wot_torque, 2)


def mt_torque(omega, throttle):
    """MT formula of Fig. 6.25, T_WOT(N) / (1 + exp(-11.12 - 0.0888 thr))^((1.003 N)^1.824),
    N in rpm, with the power written as exp(-(1.003 N)^1.824 log1p(exp(...))): the literal
    1 + 2e-9 at full throttle keeps only ~8 digits of its logarithm."""
    rpm = np.asarray(omega) * 30.0 / math.pi
    return np.polyval(WOT_FIT, rpm) * np.exp(
        -((1.003 * rpm) ** 1.824) * np.log1p(np.exp(-11.12 - 0.0888 * np.asarray(throttle)))
    )


@functools.cache
def model(name, gear=1):
    return build_model(name, "textbook", gear)


def rigid_tip_in(times, v0=5.0):
    """Eq. (6.9), I_eq dv/dt = (n / r_W) T_e - R_eq v, with Eqs (6.6)-(6.7), solved here."""
    n = P.overall_ratio(1)
    r_W = P.wheel.radius
    inertias = (
        P.final_drive.crownwheel_inertia
        + P.final_drive.output_inertia
        + P.driveshaft.output_inertia
        + P.wheel.inertia
        + P.final_drive.ratio**2 * (P.gearbox.inertia + P.final_drive.input_inertia)
        + n**2 * (P.engine.inertia + P.clutch.inertia)
    )
    I_eq = P.vehicle.mass + inertias / r_W**2  # Eq. (6.6)
    dampings = (
        P.final_drive.output_damping
        + P.driveshaft.output_damping
        + P.final_drive.ratio**2 * (P.gearbox.damping + P.final_drive.input_damping)
        + n**2 * P.engine.damping
    )
    R_eq = P.vehicle.damping + dampings / r_W**2  # Eq. (6.7)

    def rhs(t, x):
        return [(n / r_W * mt_torque(n * x[0] / r_W, 100.0) - R_eq * x[0]) / I_eq]

    sol = solve_ivp(
        rhs, (1.0, times[-1]), [v0], method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True
    )
    v = sol.sol(times)[0]
    return v, np.array([rhs(0.0, [vi])[0] for vi in v])


def test_very_stiff_compliances_approach_the_rigid_driveline():
    """Clutch and driveshaft stiffness 1e7 N m/rad: once the shaft modes have died out
    (from 2 s after the tip-in), vehicle speed and acceleration are those of Eq. (6.9).

    With k = 1e7 the damping ratios fall below 1 % (zeta = R / (2 sqrt(k I))): the
    driveshaft mode at 537 rad/s decays with a time constant of 0.34 s, the clutch mode at
    15600 rad/s with 7.5 ms, so "after the transient" means t >= 3 s (six time constants).
    There the speed is within 2e-6 (3e-7 seen) and the acceleration within 2e-3 of its peak
    (5e-4 seen: the last of the 537 rad/s ringing). The quasi-static error of a compliance
    falls as 1/k: the nominal set (k_C = 500, k_S = 10000) misses the rigid speed by
    ~600 times more at the same times.

    The stiff model is integrated with Radau: the lightly damped fast modes sit near the
    imaginary axis, where LSODA's BDF is not stable at large steps (it needs >1e5 steps).
    """
    times = np.arange(1000, 5001) * 1e-3
    v_ref, a_ref = rigid_tip_in(times)
    kw = dict(v0=5.0, t_end=5.0, solver="Radau", rtol=1e-6, atol=1e-8)
    stiff = build_model(
        "clutch-driveshaft", overrides={"clutch.stiffness": 1e7, "driveshaft.stiffness": 1e7}
    )
    result = simulate(stiff, TipIn(), **kw)
    nominal = simulate(model("clutch-driveshaft"), TipIn(), **kw)
    after = times >= 3.0 - 1e-12
    sel = result.time >= 3.0 - 1e-12
    peak = np.max(np.abs(a_ref))
    assert_allclose(result["vehicle_speed"][sel], v_ref[after], rtol=2e-6)
    assert_allclose(result["vehicle_acceleration"][sel], a_ref[after], rtol=0, atol=2e-3 * peak)
    err_stiff = np.max(np.abs(result["vehicle_speed"][sel] - v_ref[after]))
    err_nominal = np.max(np.abs(nominal["vehicle_speed"][sel] - v_ref[after]))
    assert err_nominal > 100 * err_stiff


def test_energy_balance_of_a_tip_out():
    """Problem 6.9 with the clutch-driveshaft model: E(0) + W_engine = E(T) + D.

    E is the kinetic energy of every inertia at its own speed plus the spring energies
    k theta^2 / 2; D integrates every damper's R w^2 at its own speed (twist rates for the
    clutch and driveshaft dampers); W integrates T_e omega_e (negative once braking).
    With Simpson's rule on the 1 ms grid, split at the torque jump, the quadrature error is
    ~1e-12 of the terms, and LSODA at rtol 1e-8 keeps the balance to ~2e-10 of E(0);
    tolerance 1e-6 of E(0).
    """
    result = simulate(model("clutch-driveshaft"), TipOut(), v0=10.0, t_end=5.0)
    t = result.time
    w_e, w_c = result["engine_speed"], result["clutch_speed"]
    w_g, w_d = result["gearbox_output_speed"], result["carrier_speed"]
    w_s, w_w = result["driveshaft_output_speed"], result["wheel_speed"]
    v = result["vehicle_speed"]
    th_c, th_s = result["clutch_twist"], result["driveshaft_twist"]
    # the rigid tyre and the shaft's output end turn together with the wheel
    assert_allclose(w_s, w_w, rtol=1e-12)
    assert_allclose(w_w * P.wheel.radius, v, rtol=1e-12)
    fd, gb = P.final_drive, P.gearbox
    energy = 0.5 * (
        P.engine.inertia * w_e**2
        + P.clutch.inertia * w_c**2
        + (gb.inertia + fd.input_inertia) * w_g**2
        + (fd.crownwheel_inertia + fd.output_inertia) * w_d**2
        + (P.driveshaft.output_inertia + P.wheel.inertia) * w_w**2
        + P.vehicle.mass * v**2
        + P.clutch.stiffness * th_c**2
        + P.driveshaft.stiffness * th_s**2
    )
    power_loss = (
        P.engine.damping * w_e**2
        + P.clutch.damping * (w_e - w_c) ** 2
        + (gb.damping + fd.input_damping) * w_g**2
        + fd.output_damping * w_d**2
        + P.driveshaft.damping * (w_d - w_s) ** 2
        + P.driveshaft.output_damping * w_s**2
        + P.vehicle.damping * v**2
    )
    # the torque jumps at the event (the sample at 1 s has the braking torque): integrate
    # each side separately, the left one with the steady torque up to its end
    k = int(round(1.0 / (t[1] - t[0])))
    torque = result["engine_torque"]
    work = simpson(np.r_[torque[:k], torque[k - 1]] * w_e[: k + 1], x=t[: k + 1])
    work += simpson(torque[k:] * w_e[k:], x=t[k:])
    dissipated = simpson(power_loss, x=t)
    assert work < 0  # the engine brakes for 4 of the 5 s
    assert_allclose(energy[0] + work, energy[-1] + dissipated, rtol=0, atol=1e-6 * energy[0])
    # and at every instant after the event, dE/dt = T_e omega_e - losses (to 1e-4 of peak)
    dE = np.gradient(energy, t, edge_order=2)
    balance = result["engine_torque"] * w_e - power_loss
    sel = (t > 1.01) & (t < 4.99)
    peak = np.max(np.abs(balance[sel]))
    assert_allclose(dE[sel], balance[sel], rtol=0, atol=1e-4 * peak)


@pytest.mark.parametrize(("t_end", "dt"), [(5.0, 1e-3), (3.0, 2e-3), (2.5, 1e-3)])
def test_output_grid_is_uniform(t_end, dt):
    """Samples at k dt from 0 to t_end inclusive, round(t_end / dt) + 1 of them."""
    result = simulate(model("clutch"), TipIn(), v0=5.0, t_end=t_end, dt=dt)
    count = int(round(t_end / dt)) + 1
    assert result.time.shape == (count,)
    assert_allclose(result.time, np.linspace(0.0, t_end, count), rtol=0, atol=1e-12)
    assert_allclose(np.diff(result.time), dt, rtol=1e-9)
    for name, values in result.outputs.items():
        assert values.shape == (count,), name
    assert result.states.shape == (3, count)


def test_default_grid_is_one_millisecond():
    result = simulate(model("rigid"))
    assert_allclose(np.diff(result.time), 1e-3, rtol=1e-9)
    assert_allclose(result.time[[0, -1]], [0.0, 5.0], atol=1e-12)


def _steady_torque(v0):
    """Eq. (6.9) at rest: every model's T_e0 is r_W R_eq v0 / n (Review question 6.7)."""
    return evaluate_with_vehicle(steady_state_rigid, P, 1, vehicle_speed=v0).engine_torque


def test_pulse_applies_full_throttle_then_engine_braking():
    """Problem 6.11: T_e0 before 1 s, the MT formula at 100 % in [1, 4) s, -0.1 omega_e
    after; the states are continuous across both breakpoints."""
    result = simulate(model("clutch"), ThrottlePulse(100.0, 1.0, 3.0), v0=5.0, t_end=6.0)
    t, w = result.time, result["engine_speed"]
    expected = np.where(
        t < 1.0 - 1e-9,
        _steady_torque(5.0),
        np.where(t < 4.0 - 1e-9, mt_torque(w, 100.0), -0.1 * w),
    )
    assert_allclose(result["engine_torque"], expected, rtol=1e-9, atol=1e-9)
    _assert_continuous(result, [1.0, 4.0])
    # braking: the vehicle slows down after the pulse and speeds up during it
    v = result["vehicle_speed"]
    assert v[3999] > v[1000] and v[-1] < v[4000]


def test_ramp_raises_the_throttle_linearly():
    """ThrottleRamp 20 -> 80 % over 0.5 s from 1 s: throttle 20 + 120 (t - 1) % in the ramp."""
    ramp = ThrottleRamp(throttle=80.0, t_step=1.0, duration=0.5, throttle_from=20.0)
    result = simulate(model("driveshaft"), ramp, v0=5.0, t_end=3.0)
    t, w = result.time, result["engine_speed"]
    throttle = np.clip(20.0 + 120.0 * (t - 1.0), 20.0, 80.0)
    expected = np.where(t < 1.0 - 1e-9, _steady_torque(5.0), mt_torque(w, throttle))
    assert_allclose(result["engine_torque"], expected, rtol=1e-9, atol=1e-9)
    _assert_continuous(result, [1.0, 1.5])


def test_csv_throttle_table(tmp_path):
    """A throttle table read from CSV is interpolated linearly and held after its last row."""
    path = tmp_path / "throttle.csv"
    path.write_text("time_s,throttle_pct\n1.0,0\n1.5,100\n2.5,100\n3.0,30\n", encoding="utf-8")
    table = ThrottleTable.from_csv(path)
    result = simulate(model("clutch-driveshaft"), table, v0=5.0, t_end=4.0)
    t, w = result.time, result["engine_speed"]
    throttle = np.interp(t, [1.0, 1.5, 2.5, 3.0], [0.0, 100.0, 100.0, 30.0])
    expected = np.where(t < 1.0 - 1e-9, _steady_torque(5.0), mt_torque(w, throttle))
    assert_allclose(result["engine_torque"], expected, rtol=1e-9, atol=1e-9)
    _assert_continuous(result, [1.0, 1.5, 2.5, 3.0])


@pytest.mark.parametrize(
    "text",
    [
        "time,throttle\n1,50\n",  # wrong header
        "time_s,throttle_pct\n1,abc\n",  # not a number
        "time_s,throttle_pct\n2,50\n1,60\n",  # times decreasing
        "time_s,throttle_pct\n1,150\n",  # throttle above 100 %
    ],
)
def test_bad_throttle_table_files(tmp_path, text):
    path = tmp_path / "bad.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(FileFormatError, match="bad.csv"):
        ThrottleTable.from_csv(path)


def _assert_continuous(result, breakpoints):
    """No state jumps at a breakpoint: the step there is no larger than 3 x its neighbours'
    (the states are integrals of a bounded right-hand side)."""
    for tb in breakpoints:
        k = int(round(tb / (result.time[1] - result.time[0])))
        for i, name in enumerate(result.state_names):
            x = result.states[i]
            steps = np.abs(np.diff(x[k - 3 : k + 4]))
            scale = max(np.max(np.abs(x)), 1e-30)
            assert steps[2] <= 3 * max(steps[1], steps[3]) + 1e-12 * scale, (tb, name)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda m: simulate(m, TipIn(t_step=2.0), t_end=1.5), "t_end"),
        (lambda m: simulate(m, TipIn(t_step=2.0), t_end=2.0), "t_end"),
        (lambda m: simulate(m, TipIn(throttle=-10.0)), "throttle"),
        (lambda m: simulate(m, TipIn(throttle=120.0)), "throttle"),
        (lambda m: simulate(m, ThrottlePulse(duration=0.0)), "duration"),
        (lambda m: simulate(m, ThrottleRamp(throttle_from=-1.0)), "throttle_from"),
        (lambda m: simulate(m, TipOut(t_step=-1.0)), "t_step"),
        (lambda m: simulate(m, dt=0.0), "dt"),
        (lambda m: simulate(m, dt=-1e-3), "dt"),
        (lambda m: simulate(m, dt=float("nan")), "dt"),
        (lambda m: simulate(m, dt=10.0), "dt"),
        (lambda m: simulate(m, t_end=0.0), "t_end"),
        (lambda m: simulate(m, rtol=0.0), "rtol"),
        (lambda m: simulate(m, atol=-1.0), "atol"),
        (lambda m: simulate(m, solver="Euler"), "solver"),
        (lambda m: simulate(m, solver="lsoda"), "solver"),
        (lambda m: simulate(m, initial_state=[1.0, 2.0]), "initial_state"),
        (lambda m: simulate(m, initial_state=np.zeros((3, 1))), "initial_state"),
        (lambda m: ThrottleTable((1.0, 2.0), (10.0,)), "same"),
        (lambda m: ThrottleTable((), ()), "non-zero"),
    ],
)
def test_bad_inputs_raise_parameter_error(make, match):
    with pytest.raises(ParameterError, match=match):
        make(model("clutch"))


def test_initial_state_is_used():
    """An explicit initial state replaces the steady state; the steady torque of v0 still
    holds before the event, so a state off the steady one starts moving at once."""
    m = model("clutch")
    steady = m.steady_state(5.0)
    x0 = steady.state_vector.copy()
    x0[1] += 0.01  # extra clutch twist [rad]
    result = simulate(m, TipIn(), v0=5.0, t_end=2.0, initial_state=x0)
    assert_allclose(result.states[:, 0], x0, rtol=1e-12)
    assert_allclose(result.outputs["clutch_twist"][0], x0[1], rtol=1e-12)
    # the extra spring torque k_C * 0.01 accelerates the vehicle at t = 0 (Eq. 6.37)
    n, r_W = P.overall_ratio(1), P.wheel.radius
    m_cc = x0[2] / 5.0
    assert_allclose(
        result["vehicle_acceleration"][0], n / r_W * P.clutch.stiffness * 0.01 / m_cc, rtol=1e-9
    )
