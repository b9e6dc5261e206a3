"""Engine torque formulas of the chapter: the MT formula and engine braking.

Both accept floats, numpy arrays (broadcast) or sympy expressions.

References
----------
B. Mashadi and D. Crolla, *Vehicle Powertrain Systems*, Wiley, 2012: MT formula
of Example 5.5.2 as programmed in the listing of Fig. 6.25; engine braking of
Problem 6.9.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from drivetrain.physics._backend import is_symbolic

__all__ = [
    "REV_LIMITER_BAND_RPM",
    "engine_braking_torque",
    "mt_formula_torque",
    "rad_s_to_rpm",
    "rev_limited_torque",
]

#: Width of the rev limiter's fuel cut [rpm]: the torque passes from the map's value
#: at its top speed to engine braking over this band above it (a C1 blend, so that
#: the integrators' error control sees no jump).
REV_LIMITER_BAND_RPM = 100.0

Value = Any  # float, numpy array or sympy expression


def rad_s_to_rpm(omega: Value) -> Value:
    """Convert an angular speed from rad/s to rpm (N = omega 30 / pi)."""
    if is_symbolic(omega):
        import sympy

        return omega * 30 / sympy.pi
    return np.multiply(omega, 30.0 / np.pi)


def mt_formula_torque(
    wot_torque: Value,
    engine_speed_rpm: Value,
    throttle: Value,
    *,
    a: Value,
    b: Value,
    c: Value,
    d: Value,
) -> Value:
    """Part-throttle engine torque by the MT formula (Fig. 6.25).

    Parameters
    ----------
    wot_torque
        Wide-open-throttle torque T_WOT at the engine speed [N m].
    engine_speed_rpm
        Engine speed N [rpm], >= 0 (the formula is written in rpm).
    throttle
        Throttle opening [%], 0 to 100.
    a, b, c, d
        MT formula constants A [-], B [1/%], C [1/rpm], D [-]
        (engine_map.mt_a ... mt_d).

    Returns
    -------
    Engine torque [N m].

    Notes
    -----
    T = T_WOT / (1 + exp(A - B throttle))^((C N)^D). For numbers it is evaluated
    as T_WOT exp(-(C N)^D log(1 + exp(A - B throttle))), which is the same value
    without overflow of the power when the throttle is nearly closed at high
    speed; for sympy arguments the formula is returned as written.
    """
    if is_symbolic(wot_torque, engine_speed_rpm, throttle, a, b, c, d):
        import sympy

        return wot_torque / (1 + sympy.exp(a - b * throttle)) ** ((c * engine_speed_rpm) ** d)
    exponent = (c * np.asarray(engine_speed_rpm, dtype=float)) ** d
    result = wot_torque * np.exp(-exponent * np.logaddexp(0.0, a - b * np.asarray(throttle)))
    return float(result) if np.ndim(result) == 0 else result


def engine_braking_torque(engine_speed: Value, braking_coefficient: Value) -> Value:
    """Engine braking torque with the accelerator released, T_be = -c_b omega_e (Problem 6.9).

    Parameters
    ----------
    engine_speed
        omega_e [rad/s].
    braking_coefficient
        c_b [N m s/rad] (engine.braking_coefficient; 0.1 in Problem 6.9).

    Returns
    -------
    T_be [N m], negative for forward rotation.
    """
    return -braking_coefficient * engine_speed


def _clip(value: Value, low: Value, high: Value) -> Value:
    if is_symbolic(value, low, high):
        import sympy

        return sympy.Min(sympy.Max(value, low), high)
    return np.clip(value, low, high)


def rev_limited_torque(
    map_torque: Any,
    engine_speed: Value,
    braking_coefficient: Value,
    top_speed: Value,
    band: Value,
) -> Value:
    """Engine torque with the rev limiter's fuel cut above the map's top speed.

    Parameters
    ----------
    map_torque : callable
        ``map_torque(speed)``: the torque map at the current throttle [N m] as a
        function of engine speed [rad/s] (numbers or sympy, as ``engine_speed``).
    engine_speed
        omega_e [rad/s], >= 0.
    braking_coefficient
        c_b [N m s/rad]: the drag of the engine without fuel (Problem 6.9).
    top_speed
        omega_max [rad/s]: the top of the map, where the fuel cut begins.
    band
        Delta omega [rad/s] (> 0): the fuel cut is complete at omega_max + Delta omega.

    Returns
    -------
    Engine torque [N m].

    Notes
    -----
    T = (1 - h) T_map(min(omega, omega_max + Delta omega)) + h (-c_b omega), with
    h = s^2 (3 - 2 s) and s = clip((omega - omega_max) / Delta omega, 0, 1).
    Inside the map h = 0 and T is the map's value to the last bit; across the band
    the map's weight falls to zero with zero slope at both ends, so the law and its
    slope are continuous (the map is read at most Delta omega beyond its table, with a
    vanishing weight); above omega_max + Delta omega the engine only drags, as after
    a tip-out.
    """
    s = _clip((engine_speed - top_speed) / band, 0, 1)
    h = s * s * (3 - 2 * s)
    speed = _clip(engine_speed, 0, top_speed + band)
    return (1 - h) * map_torque(speed) + h * engine_braking_torque(
        engine_speed, braking_coefficient
    )
