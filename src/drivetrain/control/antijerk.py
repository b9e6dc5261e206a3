"""Anti-jerk control of the engine torque (section 6.5.5, item 3).

Section 6.5.5 lists "regulating the input power to the system by controlling the
engine torque" among the ways of reducing driveline vibration: the engine management
"calculates a spark advance or fuel injection timing ... to counteract the torque
changes". This controller does it in two ways that can be combined:

* **active damping**: the torque demand is reduced in proportion to the speed
  difference across the driveline compliance, ``omega_e - n omega_w`` (engine speed
  minus wheel speed times the overall ratio ``n = n_g n_f``). That difference is the
  rate of the total twist referred to the engine, so the feedback acts as a damper in
  parallel with the compliances; it is zero in steady motion and leaves the steady
  torque unchanged;
* **torque shaping**: the driver's demand passes a first-order filter with time
  constant ``tau``, so the torque rises over about ``tau`` instead of in a step.

    T_e = clip(T_f - K (omega_e - n omega_w), T_min, T_max),   dT_f/dt = (T_d - T_f) / tau

The limits are what the engine can deliver at its speed: the wide-open-throttle
torque above and engine braking below (Problem 6.9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drivetrain.errors import ParameterError

__all__ = ["AntiJerkController", "CONTROL_PARAMETERS", "FILTER_STATE", "anti_jerk_law"]


@dataclass(frozen=True)
class AntiJerkController:
    """Speed-difference feedback and demand shaping of the engine torque.

    Parameters
    ----------
    gain : float
        Feedback gain K [N m s/rad] on ``omega_e - n omega_w``; 0 for none.
    time_constant : float
        Time constant tau [s] of the first-order filter on the driver's torque demand;
        0 for none (the demand passes unchanged).
    saturate : bool
        Keep the commanded torque between engine braking and the wide-open-throttle
        torque at the current engine speed.
    """

    gain: float = 0.0
    time_constant: float = 0.0
    saturate: bool = True

    def __post_init__(self):
        for name in ("gain", "time_constant"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ParameterError(f"anti-jerk {name} = {value!r} must be a number")
            if not math.isfinite(value) or value < 0:
                raise ParameterError(f"anti-jerk {name} = {value!r} is not allowed; expected >= 0")

    @property
    def n_states(self) -> int:
        """Number of controller states (the filtered demand when shaping)."""
        return 1 if self.time_constant > 0 else 0

    def initial_state(self, demand: float) -> np.ndarray:
        """Controller states in steady operation at a torque demand [N m]."""
        return np.full(self.n_states, float(demand))

    @property
    def structure(self) -> tuple[int, bool]:
        """What the law's expressions depend on: (number of states, saturate).

        The gain, time constant and ratio are runtime parameters
        (:data:`CONTROL_PARAMETERS`, :meth:`parameter_values`).
        """
        return (self.n_states, bool(self.saturate))

    def parameter_values(self, overall_ratio: float) -> list[float]:
        """Values of :data:`CONTROL_PARAMETERS` for a driveline of ``overall_ratio``."""
        rate = 1.0 / self.time_constant if self.n_states else 0.0
        return [float(self.gain), rate, float(overall_ratio)]


#: Runtime parameters of the law: the gain K [N m s/rad], 1/tau [1/s] and the
#: overall ratio n = n_g n_f [-].
CONTROL_PARAMETERS = ("ctrl_gain", "ctrl_rate", "ctrl_ratio")

#: The controller's state: the filtered demand T_f [N m].
FILTER_STATE = "ctrl_filtered_demand"


def anti_jerk_law(structure, demand, engine_speed, wheel_speed, lower, upper):
    """The controller as sympy expressions (the one law the simulation generates).

    Parameters
    ----------
    structure : tuple
        :attr:`AntiJerkController.structure`.
    demand : sympy.Expr
        The driver's torque demand T_d [N m].
    engine_speed, wheel_speed : sympy.Expr
        omega_e and omega_w [rad/s].
    lower, upper : sympy.Expr
        Engine braking and the wide-open-throttle torque at omega_e [N m] (used when
        the structure saturates).

    Returns
    -------
    torque : sympy.Expr
        T_e = clip(T_f - K (omega_e - n omega_w), T_min, T_max) [N m].
    states : list of sympy.Symbol
        ``[T_f]`` when shaping, else empty.
    derivatives : list of sympy.Expr
        dT_f/dt = (T_d - T_f) / tau.
    """
    import sympy as sp

    from drivetrain.bondgraph import symbol

    n_states, saturate = structure
    gain, rate, ratio = (symbol(n) for n in CONTROL_PARAMETERS)
    states = [symbol(FILTER_STATE)] if n_states else []
    shaped = states[0] if n_states else demand
    torque = shaped - gain * (engine_speed - ratio * wheel_speed)
    if saturate:
        torque = sp.Max(sp.Min(torque, upper), lower)
    return torque, states, [(demand - s) * rate for s in states]
