"""Where a run took the engine outside its torque map, and the check of the start.

The torque map is valid between the lowest and the highest speed of its WOT table.
A run never evaluates it beyond that in silence: above the top speed the rev
limiter cuts the fuel (:meth:`drivetrain.engine.EngineTorqueMap.governed_torque`),
below the lowest speed the fitted curve is continued, and every interval of either
kind is reported as a :class:`MapExcursion` of the result. A steady start outside
the map is refused: no engine runs steadily there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drivetrain.errors import ParameterError
from drivetrain.simulation.maneuvers import Segment, TorqueMode

__all__ = [
    "MapExcursion",
    "check_start_in_map",
    "excursion_line",
    "map_excursions",
]

_RPM = 30.0 / np.pi
# Speeds converted from rpm to rad/s and back may miss a table end by an ulp.
_EDGE = 1e-9


@dataclass(frozen=True)
class MapExcursion:
    """An interval in which the engine map set the torque outside its speed range.

    Attributes
    ----------
    kind : {"above", "below"}
        Above the top speed (the rev limiter's fuel cut acts) or below the lowest
        speed (the fitted curve is continued).
    t_start, t_end : float
        First and last grid time of the interval [s].
    extreme_speed : float
        Highest (above) or lowest (below) engine speed on the grid in it [rad/s].
    limit : float
        The table speed that was crossed [rad/s].
    """

    kind: str
    t_start: float
    t_end: float
    extreme_speed: float
    limit: float

    def describe(self) -> str:
        """One phrase: ``above 5300 rpm from 2.31 to 5 s (up to 5362 rpm, fuel cut)``."""
        what = "up to" if self.kind == "above" else "down to"
        effect = "rev limiter's fuel cut" if self.kind == "above" else "fit continued below it"
        return (
            f"{self.kind} {self.limit * _RPM:.0f} rpm from {self.t_start:.4g} to "
            f"{self.t_end:.4g} s ({what} {self.extreme_speed * _RPM:.0f} rpm, {effect})"
        )

    def to_dict(self) -> dict:
        """Plain data for JSON (speeds in rpm, times in s)."""
        return {
            "kind": self.kind,
            "t_start_s": self.t_start,
            "t_end_s": self.t_end,
            "extreme_speed_rpm": self.extreme_speed * _RPM,
            "limit_rpm": self.limit * _RPM,
        }


def _map_mask(time: np.ndarray, segments: list[Segment]) -> np.ndarray:
    """True at the grid times at which a segment sets the torque from the map."""
    mask = np.zeros(time.shape, dtype=bool)
    for k, seg in enumerate(segments):
        last = k == len(segments) - 1
        upper = time <= seg.t_end + 1e-12 if last else time < seg.t_end - 1e-12
        if seg.mode == TorqueMode.MAP:
            mask |= (time >= seg.t_start - 1e-12) & upper
    return mask


def map_excursions(
    time, engine_speed, segments: list[Segment], speed_range: tuple[float, float]
) -> tuple[MapExcursion, ...]:
    """The intervals of a run in which the map set the torque outside its range.

    Parameters
    ----------
    time : array_like
        Grid times [s].
    engine_speed : array_like
        Engine speed on the grid [rad/s].
    segments : list of Segment
        The manoeuvre's segments (only MAP segments use the map).
    speed_range : (float, float)
        The map's lowest and highest speed [rad/s].

    Returns
    -------
    tuple of MapExcursion
        In time order; found on the grid, so one shorter than a grid step can be missed.
    """
    time = np.asarray(time, dtype=float)
    omega = np.asarray(engine_speed, dtype=float)
    low, high = speed_range
    on_map = _map_mask(time, segments)
    out = []
    for kind, outside, limit in (
        ("above", on_map & (omega > high * (1 + _EDGE)), high),
        ("below", on_map & (omega < low * (1 - _EDGE)), low),
    ):
        edges = np.diff(np.concatenate([[0], outside.astype(np.int8), [0]]))
        for a, b in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0], strict=True):
            part = omega[a:b]
            extreme = part.max() if kind == "above" else part.min()
            out.append(MapExcursion(kind, float(time[a]), float(time[b - 1]), float(extreme),
                                    float(limit)))
    return tuple(sorted(out, key=lambda e: e.t_start))


def excursion_line(excursions, speed_range: tuple[float, float]) -> str:
    """One line naming every excursion of a run (empty if there is none)."""
    if not excursions:
        return ""
    low, high = speed_range
    parts = "; ".join(e.describe() for e in excursions)
    return f"the engine left its map ({low * _RPM:.0f}-{high * _RPM:.0f} rpm): {parts}"


def check_start_in_map(
    engine_speed: float, speed_range: tuple[float, float], *, v0: float, gear: int,
    speed_per_v: float,
) -> None:
    """Refuse a steady start at an engine speed outside the map.

    Parameters
    ----------
    engine_speed : float
        Engine speed of the initial state [rad/s].
    speed_range : (float, float)
        The map's speeds [rad/s].
    v0 : float
        Initial vehicle speed [m/s].
    gear : int
        Selected gear.
    speed_per_v : float
        Engine speed per vehicle speed in that gear [rad/s per m/s] (for the advice).

    Raises
    ------
    ParameterError
        Naming the engine speed, the map's range and the speeds that fit it.
    """
    low, high = speed_range
    if low * (1 - _EDGE) <= engine_speed <= high * (1 + _EDGE):
        return
    fits = ""
    if speed_per_v > 0:
        fits = (
            f"; in gear {gear} the map covers v0 = {low / speed_per_v:.3g}-"
            f"{high / speed_per_v:.3g} m/s"
        )
    raise ParameterError(
        f"v0 = {v0:g} m/s in gear {gear} puts the engine at {engine_speed * _RPM:.0f} rpm, "
        f"outside its map's {low * _RPM:.0f}-{high * _RPM:.0f} rpm{fits}: choose a speed "
        "there or another gear (--gear), or start from standstill with the launch "
        "manoeuvre (--maneuver launch)"
    )
