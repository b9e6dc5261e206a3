"""Engine torque map: WOT curve, MT part-throttle formula and engine braking."""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from drivetrain.engine.formulas import (
    REV_LIMITER_BAND_RPM,
    engine_braking_torque,
    mt_formula_torque,
    rad_s_to_rpm,
    rev_limited_torque,
)
from drivetrain.engine.wot import WotCurve
from drivetrain.errors import ParameterError
from drivetrain.parameters.components import EngineMapParameters

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from drivetrain.parameters.vehicle import VehicleParameters

__all__ = ["EngineTorqueMap"]

THROTTLE_RANGE = (0.0, 100.0)
# Speeds converted from rpm to rad/s and back may miss a table end by an ulp.
_EDGE_TOLERANCE = 1e-9


class EngineTorqueMap:
    """Quasi-steady engine torque as a function of speed and throttle (Section 6.3.1).

    Parameters
    ----------
    parameters : EngineMapParameters
        WOT table, fit and MT formula constants (``engine_map.*``).

    Notes
    -----
    T(omega, throttle) = T_WOT(N) / (1 + exp(A - B throttle))^((C N)^D) with
    N = omega 30 / pi in rpm and throttle in percent (Fig. 6.25). The map is
    valid for engine speeds inside the WOT table, here
    ``speed_range`` (rad/s), and throttle openings from 0 to 100 %; outside
    them the methods raise :class:`~drivetrain.errors.ParameterError` unless
    called with ``extrapolate=True``. Negative speeds are never accepted: the
    formula's power (C N)^D is not real there.

    What a simulation applies is :meth:`governed_torque` (numbers) or
    :meth:`governed_sympy_expr` (code generation), one law: the map inside its
    speed range; above the top speed the rev limiter's fuel cut, which blends the
    torque into engine braking -c_b omega over ``limiter_band`` (no fuel: the same
    drag as a tip-out); below the lowest speed the fitted curve continued, as the
    engine runs there between idle and the first table speed. A run reports every
    interval spent outside the range (:attr:`drivetrain.simulation.TimeResult.map_excursions`).

    Examples
    --------
    >>> from drivetrain.parameters import load_vehicle
    >>> engine = EngineTorqueMap.from_vehicle(load_vehicle("textbook"))
    >>> torque = engine.torque(300.0, 100.0)  # about the WOT torque at 2865 rpm
    """

    def __init__(self, parameters: EngineMapParameters) -> None:
        if not isinstance(parameters, EngineMapParameters):
            raise ParameterError(
                f"EngineTorqueMap needs EngineMapParameters, got {type(parameters).__name__}"
            )
        self.parameters = parameters
        self.wot_curve = WotCurve(
            parameters.wot_speed, parameters.wot_torque, parameters.fit, parameters.degree
        )

    @classmethod
    def from_vehicle(cls, params: VehicleParameters) -> EngineTorqueMap:
        """The map of the ``engine_map`` section of a vehicle parameter set.

        The same (frozen) section gives the same map object: fitting the WOT curve
        again costs a compiled run more than its integration.
        """
        return _map_of(params.engine_map)

    @property
    def speed_range_rpm(self) -> tuple[float, float]:
        """Valid engine speeds [rpm]: the WOT table range."""
        return self.wot_curve.speed_range_rpm

    @property
    def speed_range(self) -> tuple[float, float]:
        """Valid engine speeds [rad/s]: the WOT table range."""
        low, high = self.speed_range_rpm
        return low * np.pi / 30.0, high * np.pi / 30.0

    @property
    def limiter_band(self) -> float:
        """Speed band of the rev limiter's fuel cut above the top speed [rad/s]."""
        return REV_LIMITER_BAND_RPM * np.pi / 30.0

    def excess_speed(self, omega_rad_s: Any) -> Any:
        """Engine speed beyond the map's range [rad/s]: > 0 above it, < 0 below, else 0."""
        low, high = self.speed_range
        omega = np.asarray(omega_rad_s, dtype=float)
        return np.maximum(omega - high, 0.0) + np.minimum(omega - low, 0.0)

    @property
    def throttle_range(self) -> tuple[float, float]:
        """Valid throttle openings [%]."""
        return THROTTLE_RANGE

    def _speed_rpm(self, omega_rad_s: Any, extrapolate: bool) -> np.ndarray:
        omega = np.asarray(omega_rad_s, dtype=float)
        rpm = rad_s_to_rpm(omega)
        low, high = self.speed_range_rpm
        if np.isnan(omega).any() or (omega < 0.0).any():
            bad = omega[np.isnan(omega) | (omega < 0.0)].flat[0]
            raise ParameterError(
                f"engine speed {bad!r} rad/s is not allowed: expected a number >= 0 rad/s"
            )
        if not extrapolate:
            slack = _EDGE_TOLERANCE * high
            outside = (rpm < low - slack) | (rpm > high + slack)
            if outside.any():
                bad = float(omega[outside].flat[0])
                raise ParameterError(
                    f"engine speed {bad:.6g} rad/s ({bad * 30 / np.pi:.6g} rpm) is outside the "
                    f"WOT table range {low:g}-{high:g} rpm ({low * np.pi / 30:.6g}-"
                    f"{high * np.pi / 30:.6g} rad/s); pass extrapolate=True to evaluate the "
                    "fit outside it"
                )
        return rpm

    @staticmethod
    def _throttle(throttle_pct: Any, extrapolate: bool) -> np.ndarray:
        throttle = np.asarray(throttle_pct, dtype=float)
        low, high = THROTTLE_RANGE
        if np.isnan(throttle).any():
            raise ParameterError("throttle nan is not allowed: expected a number in percent")
        if not extrapolate:
            outside = (throttle < low) | (throttle > high)
            if outside.any():
                bad = float(throttle[outside].flat[0])
                raise ParameterError(
                    f"throttle {bad:g} % is outside {low:g}-{high:g} %; pass extrapolate=True "
                    "to evaluate the MT formula outside it"
                )
        return throttle

    def wot_torque(self, omega_rad_s: Any, *, extrapolate: bool = False) -> Any:
        """Wide-open-throttle torque [N m] at engine speed(s) ``omega_rad_s`` [rad/s].

        Raises
        ------
        ParameterError
            For a speed outside ``speed_range`` (unless ``extrapolate``) or negative.
        """
        return self.wot_curve(self._speed_rpm(omega_rad_s, extrapolate))

    def torque(self, omega_rad_s: Any, throttle_pct: Any, *, extrapolate: bool = False) -> Any:
        """Engine torque [N m] at speed ``omega_rad_s`` [rad/s] and throttle ``throttle_pct`` [%].

        Parameters
        ----------
        omega_rad_s : float or array_like
            Engine speed [rad/s].
        throttle_pct : float or array_like
            Throttle opening [%]; broadcast against ``omega_rad_s``.
        extrapolate : bool
            Evaluate outside the valid ranges instead of raising.

        Returns
        -------
        float or numpy.ndarray
            A float when both inputs are scalars, else the broadcast array.

        Raises
        ------
        ParameterError
            For a speed or throttle outside the valid ranges (unless
            ``extrapolate``), a negative speed, or NaN.
        """
        rpm = self._speed_rpm(omega_rad_s, extrapolate)
        throttle = self._throttle(throttle_pct, extrapolate)
        p = self.parameters
        return mt_formula_torque(
            self.wot_curve(rpm), rpm, throttle, a=p.mt_a, b=p.mt_b, c=p.mt_c, d=p.mt_d
        )

    def governed_torque(
        self, omega_rad_s: Any, throttle_pct: Any, braking_coefficient: float
    ) -> Any:
        """Engine torque [N m] at any speed >= 0: map, rev limiter above it, fit below it.

        Parameters
        ----------
        omega_rad_s : float or array_like
            Engine speed [rad/s], >= 0.
        throttle_pct : float or array_like
            Throttle opening [%], 0 to 100.
        braking_coefficient : float
            c_b [N m s/rad]: the drag once the limiter has cut the fuel.

        Notes
        -----
        :func:`~drivetrain.engine.formulas.rev_limited_torque` of the map at the
        throttle; the same law as :meth:`governed_sympy_expr`.
        """
        throttle = self._throttle(throttle_pct, False)
        omega = np.asarray(omega_rad_s, dtype=float)
        self._speed_rpm(omega, True)  # NaN and negative speeds are errors
        high = self.speed_range[1]
        result = rev_limited_torque(
            lambda speed: self.torque(speed, throttle, extrapolate=True),
            omega, braking_coefficient, high, self.limiter_band,
        )
        return float(result) if np.ndim(result) == 0 else result

    def governed_sympy_expr(
        self, omega_symbol: Any, throttle_symbol: Any, braking_coefficient: Any
    ) -> Any:
        """:meth:`governed_torque` as a sympy expression (for code generation).

        Negative speeds are clamped to zero (the formula's power is not real there).
        """
        import sympy

        return rev_limited_torque(
            lambda speed: self.sympy_expr(speed, throttle_symbol),
            omega_symbol,
            braking_coefficient,
            sympy.Float(self.speed_range[1]),
            sympy.Float(self.limiter_band),
        )

    @staticmethod
    def braking_torque(omega_rad_s: Any, c_b: Any) -> Any:
        """Engine braking torque [N m] with the pedal released: -c_b omega (Problem 6.9).

        Parameters
        ----------
        omega_rad_s : float or array_like
            Engine speed [rad/s].
        c_b : float
            Braking coefficient [N m s/rad] (``engine.braking_coefficient``).
        """
        return engine_braking_torque(omega_rad_s, c_b)

    def sympy_expr(self, omega_symbol: Any, throttle_symbol: Any) -> Any:
        """The map as a sympy expression of engine speed [rad/s] and throttle [%].

        Same formula as :meth:`torque` (without the range checks), with the fitted
        WOT coefficients as numbers; for the interpolation fit the WOT curve is a
        ``Piecewise`` of its cubic pieces. Meant for code generation.
        """
        import sympy

        rpm = omega_symbol * 30 / sympy.pi
        p = self.parameters
        return mt_formula_torque(
            self.wot_curve.sympy_expr(rpm),
            rpm,
            throttle_symbol,
            a=sympy.Float(p.mt_a),
            b=sympy.Float(p.mt_b),
            c=sympy.Float(p.mt_c),
            d=sympy.Float(p.mt_d),
        )

    def plot(
        self,
        throttles: Sequence[float] = (10, 20, 30, 40, 50, 60, 70, 80, 90, 100),
        *,
        points: int = 200,
        ax: Any = None,
    ) -> Figure:
        """Plot torque against engine speed for a family of throttle openings.

        Parameters
        ----------
        throttles : sequence of float
            Throttle openings [%], one curve each.
        points : int
            Speeds per curve across the valid range.
        ax : matplotlib Axes, optional
            Axes to draw in; a new figure is made when omitted.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        if ax is None:
            fig, ax = plt.subplots()
        else:
            fig = ax.figure
        omega = np.linspace(*self.speed_range, points)
        rpm = rad_s_to_rpm(omega)
        ax.plot(rpm, self.wot_curve(rpm), "k--", label="WOT curve")
        for throttle in throttles:
            ax.plot(rpm, self.torque(omega, throttle), label=f"{throttle:g} %")
        ax.plot(self.wot_curve.speed_rpm, self.wot_curve.torque_table, "ko", label="WOT table")
        ax.set_xlabel("engine_speed [rpm]")
        ax.set_ylabel("engine_torque [N m]")
        ax.set_title(f"Engine torque map ({self.parameters.fit.value} WOT fit)")
        ax.grid(True)
        ax.legend(title="throttle", fontsize="small")
        return fig

    def __repr__(self) -> str:
        return f"EngineTorqueMap({self.wot_curve!r})"


@functools.lru_cache(maxsize=32)
def _map_of(parameters: EngineMapParameters) -> EngineTorqueMap:
    return EngineTorqueMap(parameters)
