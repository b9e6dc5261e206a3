"""Throttle manoeuvres as typed objects, split into segments at input breakpoints.

Before the event the engine holds the steady torque T_e0 of the initial steady
state (Examples 6.5.1-6.5.3). After it the torque is either the engine map at a
throttle (the MT formula of Fig 6.25) or, with the pedal released, engine braking
T_be = -c_b omega_e (Problem 6.9).

One rule for a closed throttle: a throttle of 0 % is the released pedal, whichever
manoeuvre asks for it (a tip-out, the end of a pulse, a table row or a tip-in at
0 %). The fuel is cut (overrun) and the engine drags, -c_b omega_e; the MT formula
describes the fired engine only and would give nearly zero torque there. A segment
whose throttle is 0 % throughout is therefore an engine-braking segment; a ramp that
merely starts or ends at 0 % stays on the map.
"""

from __future__ import annotations

import csv
import enum
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drivetrain.errors import FileFormatError, ParameterError

__all__ = [
    "TorqueMode",
    "Segment",
    "Maneuver",
    "TipIn",
    "TipOut",
    "ThrottlePulse",
    "ThrottleRamp",
    "ThrottleTable",
    "Launch",
    "MANEUVER_NAMES",
]


class TorqueMode(enum.IntEnum):
    """How the engine torque is computed in a segment."""

    STEADY = 0  # the initial steady torque T_e0
    MAP = 1  # engine map at throttle(t) = throttle_start + throttle_rate * (t - t_start)
    BRAKING = 2  # pedal released: -c_b * omega_e


@dataclass(frozen=True)
class Segment:
    """A time interval [t_start, t_end) with a smooth engine-torque law.

    ``throttle_start`` [%] and ``throttle_rate`` [%/s] describe the throttle in MAP
    segments.
    """

    t_start: float
    t_end: float
    mode: TorqueMode
    throttle_start: float = 0.0
    throttle_rate: float = 0.0

    def throttle(self, t):
        """Throttle [%] at time t [s] inside the segment."""
        return self.throttle_start + self.throttle_rate * (t - self.t_start)


def _check_time(name: str, value: float, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r} must be a finite number of seconds")
    if value < 0 or (positive and value == 0):
        allowed = "> 0" if positive else ">= 0"
        raise ParameterError(f"{name} = {value!r} s is not allowed; it must be {allowed}")
    return float(value)


def _check_throttle(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0 <= value <= 100:
        raise ParameterError(f"{name} = {value!r} is not allowed; throttle is 0 to 100 %")
    return float(value)


class Maneuver:
    """Base class: a manoeuvre knows its event time and its segments."""

    name = "maneuver"
    t_step: float = 1.0
    # True for manoeuvres that need the non-linear clutch (a standing start)
    needs_clutch_slip = False

    def segments(self, t_end: float) -> list[Segment]:  # pragma: no cover - abstract
        raise NotImplementedError

    def _split(self, t_end: float, pieces: list[tuple[float, TorqueMode, float, float]]):
        """Segments from (start, mode, throttle, rate) pieces, clipped to [0, t_end]."""
        if t_end <= self.t_step:
            raise ParameterError(
                f"t_end = {t_end} s must be after the manoeuvre's event at t_step = {self.t_step} s"
            )
        out = []
        starts = [p[0] for p in pieces] + [t_end]
        for (t0, mode, thr, rate), t1 in zip(pieces, starts[1:], strict=True):
            t1 = min(t1, t_end)
            if mode == TorqueMode.MAP and thr == 0 and rate == 0:
                mode = TorqueMode.BRAKING  # a closed throttle is the released pedal
            if t1 > t0:
                out.append(Segment(t0, t1, mode, thr, rate))
        return out

    @property
    def event_time(self) -> float:
        """Time of the throttle event [s] (for driveability metrics)."""
        return self.t_step


@dataclass(frozen=True)
class TipIn(Maneuver):
    """Throttle suddenly pressed to ``throttle`` [%] at ``t_step`` [s] (Examples 6.5.1-6.5.3)."""

    throttle: float = 100.0
    t_step: float = 1.0
    name = "tip-in"

    def __post_init__(self):
        _check_throttle("throttle", self.throttle)
        _check_time("t_step", self.t_step)

    def segments(self, t_end):
        return self._split(
            t_end,
            [(0.0, TorqueMode.STEADY, 0, 0), (self.t_step, TorqueMode.MAP, self.throttle, 0.0)],
        )


@dataclass(frozen=True)
class TipOut(Maneuver):
    """Pedal released at ``t_step`` [s]: engine braking -c_b omega_e (Problem 6.9)."""

    t_step: float = 1.0
    name = "tip-out"

    def __post_init__(self):
        _check_time("t_step", self.t_step)

    def segments(self, t_end):
        return self._split(
            t_end, [(0.0, TorqueMode.STEADY, 0, 0), (self.t_step, TorqueMode.BRAKING, 0, 0)]
        )


@dataclass(frozen=True)
class ThrottlePulse(Maneuver):
    """Throttle at ``throttle`` [%] for ``duration`` [s] from ``t_step``, then released.

    Problem 6.11: a 3 s pulse, with the braking torque of Problem 6.9 afterwards.
    """

    throttle: float = 100.0
    t_step: float = 1.0
    duration: float = 3.0
    name = "pulse"

    def __post_init__(self):
        _check_throttle("throttle", self.throttle)
        _check_time("t_step", self.t_step)
        _check_time("duration", self.duration, positive=True)

    def segments(self, t_end):
        return self._split(
            t_end,
            [
                (0.0, TorqueMode.STEADY, 0, 0),
                (self.t_step, TorqueMode.MAP, self.throttle, 0.0),
                (self.t_step + self.duration, TorqueMode.BRAKING, 0, 0),
            ],
        )


@dataclass(frozen=True)
class ThrottleRamp(Maneuver):
    """Throttle rising linearly from ``throttle_from`` to ``throttle`` [%] over ``duration`` [s]."""

    throttle: float = 100.0
    t_step: float = 1.0
    duration: float = 0.5
    throttle_from: float = 0.0
    name = "ramp"

    def __post_init__(self):
        _check_throttle("throttle", self.throttle)
        _check_throttle("throttle_from", self.throttle_from)
        _check_time("t_step", self.t_step)
        _check_time("duration", self.duration, positive=True)

    def segments(self, t_end):
        rate = (self.throttle - self.throttle_from) / self.duration
        return self._split(
            t_end,
            [
                (0.0, TorqueMode.STEADY, 0, 0),
                (self.t_step, TorqueMode.MAP, self.throttle_from, rate),
                (self.t_step + self.duration, TorqueMode.MAP, self.throttle, 0.0),
            ],
        )


@dataclass(frozen=True)
class ThrottleTable(Maneuver):
    """Throttle [%] interpolated linearly in a time table; steady torque before the first time.

    Each table interval becomes its own segment, so the integrator restarts at every
    breakpoint. Read one from CSV with :meth:`from_csv`.
    """

    times: tuple[float, ...]
    throttles: tuple[float, ...]
    name = "table"

    def __post_init__(self):
        t = np.asarray(self.times, dtype=float)
        if t.ndim != 1 or len(t) < 1 or len(t) != len(self.throttles):
            raise ParameterError(
                "throttle table: times and throttles need the same, non-zero length"
            )
        if np.any(np.diff(t) <= 0) or t[0] < 0 or not np.all(np.isfinite(t)):
            raise ParameterError("throttle table: times must be finite, >= 0 and increasing")
        for i, thr in enumerate(self.throttles):
            _check_throttle(f"throttle table row {i + 1}", float(thr))

    @property
    def t_step(self) -> float:  # type: ignore[override]
        return float(self.times[0])

    @classmethod
    def from_csv(cls, path: str | Path) -> ThrottleTable:
        """Read a CSV with columns ``time_s`` and ``throttle_pct`` (a header row is required)."""
        path = Path(path)
        try:
            with path.open(newline="", encoding="utf-8") as fh:
                rows = list(csv.DictReader(fh))
        except OSError as exc:
            raise FileFormatError(f"{path}: cannot read throttle table ({exc.strerror})") from exc
        if not rows or not {"time_s", "throttle_pct"} <= set(rows[0]):
            raise FileFormatError(f"{path}: needs a header with columns time_s, throttle_pct")
        try:
            times = tuple(float(r["time_s"]) for r in rows)
            thr = tuple(float(r["throttle_pct"]) for r in rows)
        except (TypeError, ValueError) as exc:
            raise FileFormatError(
                f"{path}: a time_s or throttle_pct value is not a number"
            ) from exc
        try:
            return cls(times, thr)
        except ParameterError as exc:
            raise FileFormatError(f"{path}: {exc}") from exc

    def segments(self, t_end):
        t, thr = list(map(float, self.times)), list(map(float, self.throttles))
        pieces = [(0.0, TorqueMode.STEADY, 0, 0)]
        for i in range(len(t)):
            if i + 1 < len(t):
                rate = (thr[i + 1] - thr[i]) / (t[i + 1] - t[i])
                pieces.append((t[i], TorqueMode.MAP, thr[i], rate))
            else:
                pieces.append((t[i], TorqueMode.MAP, thr[i], 0.0))
        return self._split(t_end, pieces)


@dataclass(frozen=True)
class Launch(Maneuver):
    """Standing start: engine at idle, throttle opened, clutch pedal released.

    The vehicle is at rest with the clutch open and the engine at ``idle_speed``
    [rad/s], held there by the steady torque until ``t_step`` [s]; then the throttle
    rises linearly from 0 to ``throttle`` [%] over ``throttle_duration`` [s]. The
    clutch's clamp force rises from zero to full over ``clutch_duration`` [s] from
    ``clutch_start`` [s], as the smooth pedal release ``3 s^2 - 2 s^3`` (a step when
    the duration is zero). :func:`drivetrain.simulation.simulate` runs it on a model
    whose clutch can slip, giving a model without one the faces of
    :class:`~drivetrain.components.clutch_friction.ClutchFrictionParameters`.
    """

    needs_clutch_slip = True

    throttle: float = 40.0
    t_step: float = 0.2
    throttle_duration: float = 0.3
    clutch_start: float = 0.3
    clutch_duration: float = 1.5
    idle_speed: float = 800.0 * math.pi / 30.0
    name = "launch"

    def __post_init__(self):
        _check_throttle("throttle", self.throttle)
        _check_time("t_step", self.t_step)
        _check_time("throttle_duration", self.throttle_duration, positive=True)
        _check_time("clutch_start", self.clutch_start)
        _check_time("clutch_duration", self.clutch_duration)
        if not math.isfinite(self.idle_speed) or self.idle_speed <= 0:
            raise ParameterError(f"idle_speed = {self.idle_speed!r} rad/s must be > 0")

    def segments(self, t_end):
        rate = self.throttle / self.throttle_duration
        return self._split(
            t_end,
            [
                (0.0, TorqueMode.STEADY, 0, 0),
                (self.t_step, TorqueMode.MAP, 0.0, rate),
                (self.t_step + self.throttle_duration, TorqueMode.MAP, self.throttle, 0.0),
            ],
        )

    @property
    def clutch_breakpoints(self) -> tuple[float, ...]:
        """Start and end of the pedal release [s]."""
        return (self.clutch_start, self.clutch_start + self.clutch_duration)

    def engagement_polynomial(self, t0: float, t1: float) -> tuple[float, float, float, float]:
        """The engagement on [t0, t1] [s] as a cubic in tau = t - t0 [s]: (e0, e1, e2,
        e3), e = e0 + e1 tau + e2 tau^2 + e3 tau^3 [-, 1/s, 1/s^2, 1/s^3].

        [t0, t1] must not straddle a clutch breakpoint (the segments of a launch are
        cut there): before the release e = 0, after it 1, within it the pedal's
        3 s^2 - 2 s^3 with s = s0 + k tau, s0 = (t0 - clutch_start) k, k = 1 / duration.
        """
        end = self.clutch_start + self.clutch_duration
        if t1 <= self.clutch_start or self.clutch_duration == 0 and t0 < self.clutch_start:
            return (0.0, 0.0, 0.0, 0.0)
        if t0 >= end:
            return (1.0, 0.0, 0.0, 0.0)
        k = 1.0 / self.clutch_duration
        s0 = (t0 - self.clutch_start) * k
        return (3.0 * s0**2 - 2.0 * s0**3, 6.0 * s0 * k * (1.0 - s0),
                3.0 * k**2 * (1.0 - 2.0 * s0), -2.0 * k**3)

    def engagement(self, t):
        """Clamp force as a fraction of the full force at time t [s] (0 to 1)."""
        t = np.asarray(t, dtype=float)
        if self.clutch_duration == 0:
            return np.where(t >= self.clutch_start, 1.0, 0.0)
        s = np.clip((t - self.clutch_start) / self.clutch_duration, 0.0, 1.0)
        return s * s * (3.0 - 2.0 * s)


MANEUVER_NAMES = ("tip-in", "tip-out", "pulse", "ramp", "table", "launch")
