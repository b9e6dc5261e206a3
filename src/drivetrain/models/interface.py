"""What every driveline model offers, whatever it is built of.

A named model (:class:`~drivetrain.models.DrivelineModel`, linear or with regimes:
lash, a slipping clutch, held as its :class:`~drivetrain.nonlinear.Regimes` with one
structure per clutch phase), a custom chain (:class:`~drivetrain.models.CustomModel`)
and a named linear model's numeric system without sympy
(:class:`~drivetrain.models.system.NumericModel`) are all a :class:`Model`:
:func:`drivetrain.simulation.simulate` runs each, and the analyses of a state space
(modes, frequency responses) take each one's :meth:`Model.state_space`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

__all__ = ["Model"]


@runtime_checkable
class Model(Protocol):
    """A driveline model.

    Attributes
    ----------
    name : str
        Model name (``clutch-driveshaft``, a custom chain's own).
    vehicle : VehicleParameters or None
        The parameter set the values come from (None for a custom chain without one).
    gear : int or None
        Selected gear.
    state_names : list of str
        States in order.
    state_units : dict of str to str
        SI unit of each state.
    signals : dict of str to Signal
        What each output is (unit, meaning).
    regimes : Regimes or None
        The non-linear elements and clutch phases whose regime changes the solver's
        loop handles as events; None for a linear model.
    """

    name: str
    vehicle: object
    gear: object
    regimes: object

    @property
    def state_names(self) -> list[str]: ...

    @property
    def state_units(self) -> dict[str, str]: ...

    @property
    def signals(self) -> dict: ...

    def steady_state(self, vehicle_speed: float):
        """Steady motion at `vehicle_speed` [m/s] (a :class:`SteadyState`)."""

    def state_space(self, outputs=("vehicle_speed", "vehicle_acceleration"), *,
                    vehicle_speed: float | None = None):
        """The state-space model (:class:`drivetrain.linear.StateSpace`) at steady motion
        at `vehicle_speed` [m/s] (default 5 m/s)."""
