"""Physical limits between the chapter's models (Sections 6.4.3-6.4.6).

* A very stiff driveshaft turns the clutch-and-driveshaft model (Fig 6.23) into the
  clutch-compliance model (Fig 6.21); a very stiff clutch turns it into the driveshaft
  model (Fig 6.22); both, and each single-compliance model on its own, tend to the rigid
  model (Fig 6.20), whose one eigenvalue is -R_eq / I_eq (Eqs 6.6, 6.7, 6.9). The
  stiffened spring's mode runs off to infinity and is dropped; the other modes converge,
  with an error that shrinks monotonically as the stiffness grows. The steady states agree
  at every stiffness (the steady spring torques do not depend on the stiffness), while
  the stiffened spring's steady twist shrinks as 1/k.
* The full model (Fig 6.17), driving straight ahead with equal left and right sides,
  reproduces the straight-ahead model (Fig 6.18): its modes contain the straight-ahead
  modes (it adds the left-right mode of the differential), and the steady state and the
  engine-torque-to-vehicle-speed frequency response are the same.

Reference values are independent: the rigid eigenvalue is typed from Eqs (6.6) and (6.7)
with the numbers of the parameter set; the other references are a different model.
"""

import functools

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import linear_sum_assignment

from drivetrain.linear import frequency_response
from drivetrain.models import build_model
from drivetrain.parameters import load_vehicle

STIFFNESSES = [1e4, 1e5, 1e6, 1e7, 1e8, 1e9]  # [N m/rad]
VEHICLE = "textbook"
SHARED_OUTPUTS = ("engine_speed", "vehicle_speed", "engine_torque")


def _eigenvalues(model) -> np.ndarray:
    return np.linalg.eigvals(model.state_space().A)


def _slow_mode_error(stiff, reference: np.ndarray) -> float:
    """Largest relative distance between the reference eigenvalues and the slowest
    eigenvalues of the stiffened model (as many as the reference has), paired one to one."""
    eig = stiff[np.argsort(np.abs(stiff))][: len(reference)]
    cost = np.abs(eig[:, None] - reference[None, :])
    rows, cols = linear_sum_assignment(cost)
    return float(np.max(cost[rows, cols] / np.abs(reference[cols])))


def _rigid_eigenvalue(vehicle: str = VEHICLE, gear: int = 1) -> float:
    """-R_eq / I_eq of Eqs (6.6), (6.7), typed from the chapter."""
    p = load_vehicle(vehicle)
    n_f = p.final_drive.ratio
    n = p.gearbox.ratios[gear - 1] * n_f
    r = p.wheel.radius
    f, e, c, g = p.final_drive, p.engine, p.clutch, p.gearbox
    i_eq = p.vehicle.mass + (
        f.crownwheel_inertia + f.output_inertia + p.driveshaft.output_inertia + p.wheel.inertia
        + n_f**2 * (g.inertia + f.input_inertia) + n**2 * (e.inertia + c.inertia)
    ) / r**2  # Eq. (6.6)
    r_eq = p.vehicle.damping + (
        f.output_damping + p.driveshaft.output_damping
        + n_f**2 * (g.damping + f.input_damping) + n**2 * e.damping
    ) / r**2  # Eq. (6.7)
    return -r_eq / i_eq


LIMITS = [
    # (stiffened model, overridden stiffness names, limit model, twist outputs that vanish)
    ("clutch-driveshaft", ("driveshaft.stiffness",), "clutch", ("driveshaft_twist",)),
    ("clutch-driveshaft", ("clutch.stiffness",), "driveshaft", ("clutch_twist",)),
    ("clutch-driveshaft", ("clutch.stiffness", "driveshaft.stiffness"), "rigid",
     ("clutch_twist", "driveshaft_twist")),
    ("clutch", ("clutch.stiffness",), "rigid", ("clutch_twist",)),
    ("driveshaft", ("driveshaft.stiffness",), "rigid", ("driveshaft_twist",)),
]


@functools.cache
def _stiffened(name, springs, k):
    return build_model(name, VEHICLE, overrides={s: k for s in springs})


@pytest.mark.parametrize(("name", "springs", "limit", "twists"), LIMITS)
def test_modes_converge_to_the_stiffer_model(name, springs, limit, twists):
    """Sections 6.4.3-6.4.6: the slow modes of the stiffened model approach those of the
    model without that compliance, monotonically; the dropped modes grow without bound."""
    reference = _eigenvalues(build_model(limit, VEHICLE))
    errors, fastest = [], []
    for k in STIFFNESSES:
        eig = _eigenvalues(_stiffened(name, springs, k))
        errors.append(_slow_mode_error(eig, reference))
        dropped = eig[np.argsort(np.abs(eig))][len(reference):]
        fastest.append(np.min(np.abs(dropped)))
    assert all(b < a for a, b in zip(errors, errors[1:], strict=False)), errors
    assert errors[-1] < 1e-4, errors
    assert all(b > a for a, b in zip(fastest, fastest[1:], strict=False)), fastest
    # the dropped modes are far faster than the kept ones at the stiffest setting
    assert fastest[-1] > 100 * np.max(np.abs(reference))


def test_rigid_model_eigenvalue_is_minus_r_eq_over_i_eq():
    """Eq (6.9): the rigid model's single eigenvalue is -R_eq/I_eq (Eqs 6.6, 6.7)."""
    for gear in (1, 2):
        eig = np.linalg.eigvals(build_model("rigid", VEHICLE, gear=gear).state_space().A)
        assert_allclose(eig, [_rigid_eigenvalue(gear=gear)], rtol=1e-12)


@pytest.mark.parametrize(
    ("name", "springs", "limit", "twists"), [case for case in LIMITS if case[2] == "rigid"]
)
def test_slowest_mode_converges_to_the_rigid_eigenvalue(name, springs, limit, twists):
    """The only mode that stays finite when every spring stiffens tends to -R_eq / I_eq,
    typed from Eqs (6.6), (6.7)."""
    target = _rigid_eigenvalue()
    errors = []
    for k in STIFFNESSES:
        eig = _eigenvalues(_stiffened(name, springs, k))
        slowest = eig[np.argmin(np.abs(eig))]
        errors.append(abs(slowest - target) / abs(target))
    assert all(b < a for a, b in zip(errors, errors[1:], strict=False)), errors
    assert errors[-1] < 1e-6, errors


@pytest.mark.parametrize(("name", "springs", "limit", "twists"), LIMITS)
@pytest.mark.parametrize("v0", [5.0, 15.0])
def test_steady_state_converges_to_the_stiffer_model(name, springs, limit, twists, v0):
    """Examples 6.5.1a-6.5.3a: speeds, torque and the remaining twists equal the limit
    model's at every stiffness; the stiffened spring's twist shrinks as 1/k."""
    ref = build_model(limit, VEHICLE).steady_state(v0).outputs
    previous, k_prev = None, None
    for k in STIFFNESSES:
        out = _stiffened(name, springs, k).steady_state(v0).outputs
        for key in SHARED_OUTPUTS + tuple(t for t in ("clutch_twist", "driveshaft_twist")
                                          if t in ref):
            assert_allclose(out[key], ref[key], rtol=1e-9, err_msg=f"{key} at k={k}")
        twist = np.array([abs(out[t]) for t in twists])
        assert np.all(twist > 0)
        if previous is not None:
            assert np.all(twist < previous)
            # spring torque k * twist does not depend on k
            assert_allclose(twist * k, previous * k_prev, rtol=1e-8)
        previous, k_prev = twist, k


# --- the full model in straight-ahead motion (Fig 6.17 -> Fig 6.18) --------------------


@pytest.fixture(scope="module")
def full_and_straight():
    return build_model("full", VEHICLE), build_model("straight-ahead", VEHICLE)


def test_full_model_contains_the_straight_ahead_modes(full_and_straight):
    """Section 6.4.2: with equal sides, every straight-ahead mode is a mode of the full model;
    the full model adds the left-right (antisymmetric) modes of the differential."""
    full, straight = full_and_straight
    eig_full = _eigenvalues(full)
    eig_straight = _eigenvalues(straight)
    assert len(eig_full) == len(eig_straight) + 2
    for lam in eig_straight:
        assert np.min(np.abs(eig_full - lam)) <= 1e-8 * abs(lam), lam
    # the extra modes are stable and not straight-ahead modes
    extra = [lam for lam in eig_full if np.min(np.abs(eig_straight - lam)) > 1e-6 * abs(lam)]
    assert len(extra) == 2
    assert all(lam.real < 0 for lam in extra)


@pytest.mark.parametrize("v0", [5.0, 10.0, 15.0])
def test_full_model_steady_state_equals_straight_ahead(full_and_straight, v0):
    """The same steady speeds, torque and twists; each side's shaft twists as the combined
    shaft (half the stiffness carrying half the torque)."""
    full, straight = full_and_straight
    a = full.steady_state(v0)
    b = straight.steady_state(v0)
    assert_allclose(a.engine_torque, b.engine_torque, rtol=1e-10)
    for key in ("engine_speed", "vehicle_speed", "clutch_twist", "driveshaft_twist",
                "carrier_speed", "wheel_speed", "clutch_torque"):
        assert_allclose(a.outputs[key], b.outputs[key], rtol=1e-10, err_msg=key)
    for side in ("left", "right"):
        assert_allclose(a.outputs[f"driveshaft_{side}_twist"], b.outputs["driveshaft_twist"],
                        rtol=1e-10)
        assert_allclose(a.outputs[f"{side}_output_speed"], b.outputs["carrier_speed"],
                        rtol=1e-10)
    assert_allclose(a.outputs["driveshaft_torque"], b.outputs["driveshaft_torque"], rtol=1e-10)


def test_full_model_engine_torque_to_vehicle_speed_response(full_and_straight):
    """Section 6.5.4: the transfer function T_e -> v of the full model equals that of the
    straight-ahead model (the left-right mode is not excited by the engine)."""
    full, straight = full_and_straight
    omega = np.array([0.0, 0.05, 0.5, 2.0, 10.0, 16.0, 40.0, 100.0, 400.0])
    outputs = ("vehicle_speed", "vehicle_acceleration")
    h_full = frequency_response(full.state_space(outputs), omega).response
    h_straight = frequency_response(straight.state_space(outputs), omega).response
    assert h_full.shape == h_straight.shape == (len(omega), 2, 1)
    # acceleration vanishes at zero frequency: compare it with an absolute floor
    floor = 1e-12 * np.max(np.abs(h_straight))
    assert_allclose(h_full, h_straight, rtol=1e-8, atol=floor)
    # acceleration is the derivative of speed: a(jw) = jw v(jw)
    assert_allclose(h_full[:, 1, 0], 1j * omega * h_full[:, 0, 0], rtol=1e-8, atol=floor)
    # at zero frequency v / T_e = n / (r_W R_eq) (Eq 6.9 at rest)
    assert_allclose(h_full[0, 0, 0], _static_gain(), rtol=1e-10)


def _static_gain() -> float:
    p = load_vehicle(VEHICLE)
    n = p.gearbox.ratios[0] * p.final_drive.ratio
    r = p.wheel.radius
    f, g = p.final_drive, p.gearbox
    r_eq = p.vehicle.damping + (
        f.output_damping + p.driveshaft.output_damping
        + f.ratio**2 * (g.damping + f.input_damping) + n**2 * p.engine.damping
    ) / r**2  # Eq. (6.7)
    return n / (r * r_eq)


# --- time response of a very stiff clutch ------------------------------------------------


def test_very_stiff_clutch_tip_in_approaches_the_driveshaft_model():
    """Guards against the default method hanging on k_C = 1e9 N m/rad (LSODA: over 300 s
    without output): the stiffness index picks Radau, and the tip-in response approaches
    that of the model without clutch compliance (Fig 6.22): speeds within 1e-5 and
    acceleration and driveshaft twist within 1e-4 of their peaks (5e-6 seen), the clutch
    twist k_C times smaller than the nominal model's steady one (the same torque)."""
    from drivetrain.simulation import TipIn, simulate

    kw = dict(v0=5.0, t_end=1.5, rtol=1e-6, atol=1e-8)
    stiff = simulate(_stiffened("clutch-driveshaft", ("clutch.stiffness",), 1e9), TipIn(), **kw)
    limit = simulate(build_model("driveshaft", VEHICLE), TipIn(), **kw)
    assert stiff.info["method"] == "Radau"
    assert_allclose(stiff["engine_speed"], limit["engine_speed"], rtol=1e-5)
    assert_allclose(stiff["vehicle_speed"], limit["vehicle_speed"], rtol=1e-5)
    for name in ("vehicle_acceleration", "driveshaft_twist"):
        peak = np.max(np.abs(limit[name]))
        assert_allclose(stiff[name], limit[name], rtol=0, atol=1e-4 * peak, err_msg=name)
    nominal = build_model("clutch-driveshaft", VEHICLE).steady_state(5.0).outputs["clutch_twist"]
    k_nominal = load_vehicle(VEHICLE).clutch.stiffness
    assert_allclose(stiff["clutch_twist"][0], nominal * k_nominal / 1e9, rtol=1e-6)
