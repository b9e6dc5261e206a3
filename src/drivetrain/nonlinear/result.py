"""Result of a non-linear simulation: a TimeResult with regime events and an energy balance."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drivetrain.nonlinear.energy import EnergyBalance
from drivetrain.simulation.result import TimeResult

__all__ = ["RegimeEvent", "NonlinearResult"]


@dataclass(frozen=True)
class RegimeEvent:
    """An element changing regime during a simulation.

    Attributes
    ----------
    time : float
        Time of the change [s] (a root of the event function).
    element : str
        ``clutch`` or an element label such as ``driveshaft_lash``.
    before, after : str
        Regimes, e.g. ``slipping`` -> ``locked`` or ``gap`` -> ``positive_contact``.
    """

    time: float
    element: str
    before: str
    after: str

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {
            "time_s": self.time,
            "element": self.element,
            "before": self.before,
            "after": self.after,
        }


@dataclass
class NonlinearResult(TimeResult):
    """Time response of a model with non-linear elements.

    Besides the :class:`~drivetrain.simulation.TimeResult` fields (and its
    driveability ``metrics``):

    Attributes
    ----------
    events : list of RegimeEvent
        Every regime change, in time order.
    energy : EnergyBalance
        Input work, dissipation and stored energy over the time grid.
    regimes : dict[str, ndarray]
        Per element, the regime code at each sample: the clutch 1 locked / 0
        slipping, lash -1/0/+1 (coast flank, gap, drive flank), a damper spring its
        stage index.
    """

    events: list[RegimeEvent] = field(default_factory=list)
    energy: EnergyBalance | None = None
    regimes: dict[str, np.ndarray] = field(default_factory=dict)

    def events_of(self, element: str, after: str | None = None) -> list[RegimeEvent]:
        """The events of one element, optionally only those into regime ``after``."""
        return [
            e for e in self.events if e.element == element and (after is None or e.after == after)
        ]

    def first_event_time(self, element: str, after: str) -> float:
        """Time of the first change of ``element`` into ``after`` [s]; NaN if none."""
        ev = self.events_of(element, after)
        return ev[0].time if ev else float("nan")

    @property
    def lock_up_time(self) -> float:
        """Time at which the slipping clutch first locks [s]; NaN if it never does."""
        return self.first_event_time("clutch", "locked")

    @property
    def clutch_slip_energy(self) -> float:
        """Energy the slipping clutch faces absorbed over the run [J]; NaN without friction."""
        if self.energy is None or "clutch_friction" not in self.energy.dissipated:
            return float("nan")
        return float(self.energy.dissipated["clutch_friction"][-1])

    def at(self, name: str, t: float) -> float:
        """An output or state at time ``t`` [s], linearly interpolated on the grid [SI]."""
        return float(np.interp(t, self.time, self[name]))
