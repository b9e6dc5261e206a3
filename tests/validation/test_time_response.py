"""Time responses of section 6.5 against an independent solution of the chapter's equations.

The reference here is written from the chapter, not from the package: the equations of
motion Eqs (6.35)-(6.38) (clutch compliance), (6.39)-(6.42) (driveshaft compliance) and
(6.43)-(6.49) with R_Cd infinite (both compliances), the rigid driveline Eq. (6.9), the
lumped inertias and dampings Eqs (6.6), (6.7), (6.10), (6.11), (6.16)-(6.19) and
(6.24)-(6.27), Table 6.1 with R_p = 0.02 (listing of Fig. 6.24, the "textbook" set), the
WOT table of Fig. 6.24 fitted with ``numpy.polyfit(..., 2)`` and the MT formula of
Fig. 6.25. Before t = 1 s the engine holds the steady torque T_e0; after it the torque is
the MT formula at full throttle (Examples 6.5.1b-6.5.3b, Problem 6.8) or engine braking
T_be = -0.1 omega_e (Problems 6.9, 6.10). The reference is integrated with scipy's DOP853
at rtol 1e-12, restarted at t = 1 s, and the vehicle acceleration is the exact state
derivative dv/dt, not the listing's approximation (which drops the damper torque).
"""

import functools
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from drivetrain.models import build_model
from drivetrain.simulation import TipIn, TipOut, simulate

# --- Table 6.1, R_p from the listing of Fig. 6.24 -------------------------------------
m, I_e, I_c, I_g, I_p, I_cw, I_d, I_s, I_W = 1200.0, 0.3, 0.04, 0.05, 0.01, 0.1, 0.1, 0.5, 2.0
k_C, k_S = 500.0, 10000.0
R_e, R_Cv, R_g, R_p, R_d, R_s, R_Sv, R_v = 0.01, 10.0, 0.5, 0.02, 0.1, 0.1, 200.0, 20.0
n_f, r_W = 4.0, 0.3
GEAR_RATIOS = {1: 3.0, 2: 2.0}  # gear 1 of Table 6.1, gear 2 of Problem 6.8
C_B = 0.1  # engine braking T_be = -0.1 omega_e, Problem 6.9
T_STEP = 1.0
DT = 1e-3

# WOT table of the listing of Fig. 6.24 (rpm, N m), fitted as the listing does
WOT_RPM = np.array([1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5300], float)
WOT_NM = np.array([80, 98, 100, 105, 110, 112, 109, 111, 104, 96.6])
WOT_FIT = np.polyfit(WOT_RPM, WOT_NM, 2)


def mt_torque(omega, throttle):
    """MT formula of Fig. 6.25 with N = omega 30 / pi [rpm] and thr [%]:
    T = polyval(p, N) / (1 + exp(-11.12 - 0.0888 thr))^((1.003 N)^1.824).

    The power is taken as exp(-(1.003 N)^1.824 log1p(exp(...))), the same number without
    the rounding of 1 + 2e-9 that the literal form suffers at full throttle.
    """
    rpm = omega * 30.0 / np.pi
    return np.polyval(WOT_FIT, rpm) * np.exp(
        -((1.003 * rpm) ** 1.824) * np.log1p(np.exp(-11.12 - 0.0888 * throttle))
    )


class Chapter:
    """One of the chapter's models typed from its equations, in the chapter's variables.

    ``rhs(x, T_e)`` is the state derivative, ``steady(v0)`` the closed-form steady state
    (x0, T_e0) of Examples 6.5.1a-6.5.3a, ``signals(x, T_e)`` the outputs compared with the
    package (SI units), each a dict keyed by the package's output names.
    """

    def __init__(self, name: str, gear: int = 1):
        self.name = name
        n_g = GEAR_RATIOS[gear]
        n = n_g * n_f
        self.n = n
        if name == "rigid":
            I_eq = m + (I_cw + I_d + I_s + I_W + n_f**2 * (I_g + I_p) + n**2 * (I_e + I_c)) / r_W**2
            R_eq = R_v + (R_d + R_s + n_f**2 * (R_g + R_p) + n**2 * R_e) / r_W**2  # Eq. (6.7)

            def rhs(x, T_e):
                return np.array([(n / r_W * T_e - R_eq * x[0]) / I_eq])  # Eq. (6.9)

            def steady(v0):
                return np.array([v0]), r_W * R_eq * v0 / n

            def signals(x, T_e):
                return {"engine_speed": n * x[0] / r_W, "vehicle_speed": x[0]}

            self.v_index = 0
        elif name == "clutch":
            m_CC = m + (I_cw + I_d + I_s + I_W + n_f**2 * (I_g + I_p) + n**2 * I_c) / r_W**2
            R_CC = R_v + (R_d + R_s + n_f**2 * (R_g + R_p)) / r_W**2  # Eq. (6.11)

            def rhs(x, T_e):
                omega_e, theta_C, v = x
                theta_C_dot = omega_e - n / r_W * v  # Eq. (6.36)
                T_1 = k_C * theta_C + R_Cv * theta_C_dot  # Eq. (6.38)
                return np.array(
                    [
                        (T_e - R_e * omega_e - T_1) / I_e,  # Eq. (6.35)
                        theta_C_dot,
                        (n / r_W * T_1 - R_CC * v) / m_CC,  # Eq. (6.37)
                    ]
                )

            def steady(v0):  # Example 6.5.1a
                omega_e0 = n * v0 / r_W
                theta_C0 = r_W * R_CC * v0 / (n * k_C)
                return np.array([omega_e0, theta_C0, v0]), R_e * omega_e0 + k_C * theta_C0

            def signals(x, T_e):
                return {"engine_speed": x[0], "clutch_twist": x[1], "vehicle_speed": x[2]}

            self.v_index = 2
            self.m_CC, self.R_CC = m_CC, R_CC
        elif name == "driveshaft":
            I_Eq = I_e + I_c + (I_cw + I_d) / n**2 + (I_g + I_p) / n_g**2  # Eq. (6.16)
            R_Eq = R_e + R_d / n**2 + (R_g + R_p) / n_g**2  # Eq. (6.17)
            m_DC = m + (I_s + I_W) / r_W**2  # Eq. (6.18)
            R_DC = R_v + R_s / r_W**2  # Eq. (6.19)

            def rhs(x, T_e):
                omega_e, theta_S, v = x
                theta_S_dot = omega_e / n - v / r_W  # Eq. (6.40)
                T_1 = (k_S * theta_S + R_Sv * theta_S_dot) / n  # Eq. (6.42)
                return np.array(
                    [
                        (T_e - R_Eq * omega_e - T_1) / I_Eq,  # Eq. (6.39)
                        theta_S_dot,
                        (n / r_W * T_1 - R_DC * v) / m_DC,  # Eq. (6.41)
                    ]
                )

            def steady(v0):  # Example 6.5.2a
                omega_e0 = n * v0 / r_W
                theta_S0 = r_W * R_DC * v0 / k_S
                return np.array([omega_e0, theta_S0, v0]), R_Eq * omega_e0 + k_S * theta_S0 / n

            def signals(x, T_e):
                return {"engine_speed": x[0], "driveshaft_twist": x[1], "vehicle_speed": x[2]}

            self.v_index = 2
        elif name == "clutch-driveshaft":
            I_CDC = m + (I_s + I_W) / r_W**2  # Eq. (6.24)
            R_CDC = R_v + R_s / r_W**2  # Eq. (6.25)
            I_deq = I_d + I_cw + n_f**2 * (I_g + I_p) + n**2 * I_c  # Eq. (6.26)
            R_deq = R_d + n_f**2 * (R_g + R_p)  # Eq. (6.27)

            def rhs(x, T_e):
                omega_e, theta_C, omega_d, theta_S, v = x
                theta_C_dot = omega_e - n * omega_d  # Eq. (6.44), R_Cd infinite
                theta_S_dot = omega_d - v / r_W  # Eq. (6.46)
                T_1 = k_C * theta_C + R_Cv * theta_C_dot  # Eq. (6.48)
                T_2 = k_S * theta_S + R_Sv * theta_S_dot  # Eq. (6.49)
                return np.array(
                    [
                        (T_e - R_e * omega_e - T_1) / I_e,  # Eq. (6.43)
                        theta_C_dot,
                        (n * T_1 - R_deq * omega_d - T_2) / I_deq,  # Eq. (6.45)
                        theta_S_dot,
                        (T_2 / r_W - R_CDC * v) / I_CDC,  # Eq. (6.47)
                    ]
                )

            def steady(v0):  # Example 6.5.3a, theta_C0 as Eq. (6.45) requires it
                omega_d0 = v0 / r_W
                theta_S0 = r_W * R_CDC * v0 / k_S
                theta_C0 = (r_W * k_S * theta_S0 + R_deq * v0) / (n * r_W * k_C)
                omega_e0 = n * omega_d0
                x0 = np.array([omega_e0, theta_C0, omega_d0, theta_S0, v0])
                return x0, R_e * omega_e0 + k_C * theta_C0

            def signals(x, T_e):
                return {
                    "engine_speed": x[0],
                    "clutch_twist": x[1],
                    "driveshaft_twist": x[3],
                    "vehicle_speed": x[4],
                }

            self.v_index = 4
        else:  # pragma: no cover - test set-up error
            raise ValueError(name)
        self.rhs, self.steady, self._signals = rhs, steady, signals

    def signals(self, X, T_e):
        """Outputs of states X (n_states x n_times) with engine torque T_e (n_times)."""
        out = {k: np.asarray(v) for k, v in self._signals(X, T_e).items()}
        out["vehicle_acceleration"] = self.rhs(X, T_e)[self.v_index]
        return out


def reference(
    chapter,
    law,
    v0,
    times,
    *,
    t_end=5.0,
    split=True,
    method="DOP853",
    rtol=1e-12,
    atol=1e-14,
    max_step=0.01,
):
    """States and outputs at ``times``: steady torque before T_STEP, ``law(x)`` after it.

    With ``split`` the integration restarts at T_STEP from the state reached there;
    without it one solve_ivp call steps across the torque jump.
    """
    x0, T_e0 = chapter.steady(v0)

    def torque(t, x):
        return T_e0 if t < T_STEP else law(x)

    # max_step: in the steady phase the derivative is zero and the integrator would cross
    # [0, 1] s in two steps whose dense output (used on the 1 ms grid) is unchecked
    # between the step ends; 10 ms steps keep the interpolant as good as the end points.
    kw = dict(method=method, rtol=rtol, atol=atol, dense_output=True, max_step=max_step)
    if split:
        before = solve_ivp(lambda t, x: chapter.rhs(x, T_e0), (0.0, T_STEP), x0, **kw)
        after = solve_ivp(
            lambda t, x: chapter.rhs(x, law(x)), (T_STEP, t_end), before.y[:, -1], **kw
        )
        assert before.success and after.success
        X = np.where(
            times < T_STEP,
            before.sol(np.minimum(times, T_STEP)),
            after.sol(np.maximum(times, T_STEP)),
        )
    else:
        with warnings.catch_warnings():
            # trial steps across the jump may visit states where the map is not real
            warnings.simplefilter("ignore", RuntimeWarning)
            sol = solve_ivp(lambda t, x: chapter.rhs(x, torque(t, x)), (0.0, t_end), x0, **kw)
        assert sol.success
        X = sol.sol(times)
    T_e = np.where(times < T_STEP, T_e0, law(X))
    return chapter.signals(X, T_e)


def full_throttle(x):
    return mt_torque(x[0], 100.0)


def braking(x):
    return -C_B * x[0]


CHECK_TIMES = np.array([0.5, 1.0, 1.005, 1.02, 1.05, 1.1, 1.2, 1.35, 1.5, 2.0, 3.0, 4.0, 5.0])
GRID = np.arange(5001) * DT
CASES = {
    # id: (law, maneuver, v0, gear)
    "ex6.5-tip-in": (full_throttle, TipIn(throttle=100.0, t_step=T_STEP), 5.0, 1),
    "p6.8-tip-in-15ms-gear2": (full_throttle, TipIn(throttle=100.0, t_step=T_STEP), 15.0, 2),
    "p6.9-tip-out-10ms": (braking, TipOut(t_step=T_STEP), 10.0, 1),
    "p6.10-tip-out-15ms-gear2": (braking, TipOut(t_step=T_STEP), 15.0, 2),
}
MODELS = ("clutch", "driveshaft", "clutch-driveshaft")


@functools.cache
def model(name, gear=1):
    """The package's model, built once (its numeric functions are compiled on first use)."""
    return build_model(name, "textbook", gear)


@functools.cache
def grid_reference(name, case):
    """The reference on the 1 ms grid, once per model and case (read-only arrays)."""
    law, _, v0, gear = CASES[case]
    ref = reference(Chapter(name, gear), law, v0, GRID)
    for value in ref.values():
        value.flags.writeable = False
    return ref


def compare(result, ref, idx, rtol):
    """Each signal at grid indices ``idx`` within ``rtol`` of its peak magnitude over the run.

    Twists and accelerations oscillate through zero, so a pointwise relative error is
    meaningless there; the peak sets the scale of what the integrator resolves.
    """
    for name, expected in ref.items():
        scale = np.max(np.abs(expected))
        assert_allclose(
            result[name][idx],
            expected[idx],
            rtol=rtol,
            atol=rtol * scale,
            err_msg=f"{result.model}: {name}",
        )


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("name", MODELS)
def test_default_settings_match_the_independent_solution(name, case):
    """Examples 6.5.1b-6.5.3b and Problems 6.8-6.10 at the default LSODA settings.

    Tolerance 5e-6 of each signal's peak: LSODA at rtol 1e-8, atol 1e-10 accumulates
    global errors of up to ~5e-7 of the peak (largest in the twists and the acceleration
    of the five-state model) over the 300-600 steps of a 5 s run, and the reference is
    good to ~1e-11 (see the matrix-exponential test), so 5e-6 leaves a margin of ten
    while a wrong term (such as the listing's acceleration without the damper torque,
    off by ~10 % of the peak) fails by four orders of magnitude.
    """
    _, maneuver, v0, gear = CASES[case]
    result = simulate(model(name, gear), maneuver, v0=v0, t_end=5.0)
    ref = grid_reference(name, case)
    idx = np.rint(CHECK_TIMES / DT).astype(int)
    assert_allclose(result.time[idx], CHECK_TIMES, rtol=0, atol=1e-12)
    compare(result, ref, idx, 5e-6)
    # and over every sample, so nothing between the check times escapes
    compare(result, ref, np.arange(len(GRID)), 5e-6)


@pytest.mark.parametrize("case", ["ex6.5-tip-in", "p6.9-tip-out-10ms"])
@pytest.mark.parametrize("name", MODELS)
def test_tight_tolerance_matches_to_near_round_off(name, case):
    """At DOP853 rtol 1e-12 the package and the chapter agree to 5e-8 of the peak.

    This separates the equations from the integrator: at these tolerances the package's
    error is below ~7e-9 of the peak (the clutch twist and the acceleration of the
    five-state model are the worst) and the reference's ~1e-11, so a disagreement above
    5e-8 would be a difference in the equations, the parameters, the engine map or the
    initial state, not integration error.
    """
    _, maneuver, v0, gear = CASES[case]
    result = simulate(
        model(name, gear),
        maneuver,
        v0=v0,
        t_end=5.0,
        solver="DOP853",
        rtol=1e-12,
        atol=1e-14,
    )
    ref = grid_reference(name, case)
    compare(result, ref, np.arange(len(GRID)), 5e-8)


@pytest.mark.parametrize("case", list(CASES))
def test_rigid_model_matches_eq_6_9(case):
    """The one-state rigid driveline, Eq. (6.9), through the same manoeuvres (tolerance as
    for the compliant models; LSODA's error here is ~1e-8 of the peak)."""
    law_x, maneuver, v0, gear = CASES[case]
    chapter = Chapter("rigid", gear)

    def law(x):  # the rigid model's engine turns at n v / r_W
        return law_x(np.array([chapter.n * x[0] / r_W]))

    result = simulate(model("rigid", gear), maneuver, v0=v0, t_end=5.0)
    ref = reference(chapter, law, v0, GRID)
    compare(result, ref, np.arange(len(GRID)), 5e-6)


@pytest.mark.parametrize("name", MODELS)
def test_reference_tip_out_equals_matrix_exponential(name):
    """The reference integration itself, against the exact solution of the linear tip-out.

    After the pedal is released (Problem 6.9) the equations are linear, x' = A x, so
    x(t) = expm(A (t - 1)) x0 exactly (x0 is steady before the event). A is read column
    by column from the hand-typed right-hand side (it is linear, so unit vectors give the
    columns exactly). Agreement to 1e-10 of the peak shows that the reference is far more
    accurate than the tolerances used against the package (it is good to ~1e-11).
    """
    chapter = Chapter(name, 1)
    n_x = len(chapter.steady(10.0)[0])

    def rhs_braking(x):
        return chapter.rhs(x, braking(x))

    A = np.column_stack([rhs_braking(e) for e in np.eye(n_x)])
    x0, _ = chapter.steady(10.0)
    times = np.array([1.0, 1.1, 1.5, 2.0, 3.0, 5.0])
    exact = np.column_stack([expm(A * (t - T_STEP)) @ x0 for t in times])
    ref = reference(chapter, braking, 10.0, times)
    T_e = -C_B * exact[0]
    for key, value in chapter.signals(exact, T_e).items():
        assert_allclose(ref[key], value, rtol=1e-10, atol=1e-10 * np.max(np.abs(value)))


def test_acceleration_is_the_exact_derivative_not_the_listing_approximation():
    """Example 6.5.1: the listing of Fig. 6.24 computes a = (k_C theta_C n / r_W - R_CC v) / m_CC,
    dropping the damper torque R_Cv d(theta_C)/dt of Eq. (6.38).

    The package must give the exact dv/dt of Eq. (6.37); the listing's value differs from it
    by several percent of the peak during the shuffle, which the tolerance of the other
    tests would catch.
    """
    chapter = Chapter("clutch", 1)
    result = simulate(model("clutch"), TipIn(), v0=5.0, t_end=2.0)
    time = result.time
    ref = reference(chapter, full_throttle, 5.0, time, t_end=2.0)
    exact = ref["vehicle_acceleration"]
    listing = k_C * ref["clutch_twist"] * chapter.n / r_W - chapter.R_CC * ref["vehicle_speed"]
    listing = listing / chapter.m_CC
    peak = np.max(np.abs(exact))
    assert_allclose(result["vehicle_acceleration"], exact, rtol=0, atol=5e-6 * peak)
    assert np.max(np.abs(listing - exact)) > 0.05 * peak


@pytest.mark.parametrize("name", MODELS)
def test_restarting_at_the_step_matters(name):
    """Integrating across the tip-in step in one go, with the same method and tolerances
    (RK45, rtol 1e-8, atol 1e-10), is at least ten times less accurate than the package's
    integration restarted at the step, measured against the reference on the 1 ms grid.

    Stepping over the torque jump breaks the smoothness that the error estimate and the
    dense output assume; the error made at the jump then persists. With RK45 the ratio is
    50-230 for these models. (For LSODA, and for DOP853 in the five-state model, the
    integrator's own global error at these tolerances is as large as the error made at the
    jump, so the ratio there is of order one to ten; that is not asserted.)
    """
    method, rtol, atol = "RK45", 1e-8, 1e-10
    law, maneuver, v0, gear = CASES["ex6.5-tip-in"]
    chapter = Chapter(name, gear)
    ref = grid_reference(name, "ex6.5-tip-in")
    unsplit = reference(
        chapter, law, v0, GRID, split=False, method=method, rtol=rtol, atol=atol, max_step=np.inf
    )
    result = simulate(model(name), maneuver, v0=v0, t_end=5.0, solver=method, rtol=rtol, atol=atol)
    for key in ("engine_speed", "vehicle_speed"):
        err_package = np.max(np.abs(result[key] - ref[key]))
        err_unsplit = np.max(np.abs(unsplit[key] - ref[key]))
        assert err_unsplit >= 10 * err_package, (key, err_unsplit, err_package)
