"""Campbell diagram: natural frequencies over engine speed against engine-order lines.

An engine running at ``N`` rpm excites the driveline at the frequencies
``f = order * N / 60`` [Hz] (order 2 is the firing frequency of a four-cylinder
four-stroke engine). A resonance is expected where a natural frequency crosses one of
these lines.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import linear_sum_assignment

from drivetrain.errors import ParameterError
from drivetrain.linear._checks import as_increasing_vector
from drivetrain.linear.modal import modes
from drivetrain.linear.statespace import StateSpace

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["DEFAULT_ORDERS", "CampbellResult", "Crossing", "campbell"]

#: Engine orders drawn by default: half orders up to the firing order of 8 cylinders.
DEFAULT_ORDERS: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0, 3.0, 4.0)


@dataclass(frozen=True)
class Crossing:
    """A natural frequency meeting an engine-order line.

    Attributes
    ----------
    mode : int
        Column of the mode in :class:`CampbellResult` (0-based).
    order : float
        Engine order [-].
    speed_rpm : float
        Engine speed of the crossing [rpm], linearly interpolated between grid speeds.
    frequency_hz : float
        Frequency at the crossing, ``order * speed_rpm / 60`` [Hz].
    """

    mode: int
    order: float
    speed_rpm: float
    frequency_hz: float


@dataclass(frozen=True, eq=False)
class CampbellResult:
    """Oscillatory modes tracked over engine speed, with their order-line crossings.

    Attributes
    ----------
    speeds_rpm : ndarray, shape (n_speeds,)
        Engine speeds [rpm].
    orders : tuple of float
        Engine orders [-].
    eigenvalues : ndarray of complex, shape (n_speeds, n_modes)
        Eigenvalue with ``Im > 0`` of each tracked mode; ``nan`` where the mode does not
        exist (overdamped at that speed).
    crossings : tuple of Crossing
        Sorted by mode, order and speed.
    """

    speeds_rpm: np.ndarray
    orders: tuple[float, ...]
    eigenvalues: np.ndarray
    crossings: tuple[Crossing, ...]

    @property
    def natural_frequency_hz(self) -> np.ndarray:
        """``|lambda| / (2 pi)`` [Hz], shape (n_speeds, n_modes)."""
        return np.abs(self.eigenvalues) / (2.0 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """``-Re(lambda)/|lambda|`` [-], shape (n_speeds, n_modes)."""
        return -self.eigenvalues.real / np.abs(self.eigenvalues)

    @property
    def n_modes(self) -> int:
        """Number of tracked modes."""
        return int(self.eigenvalues.shape[1])

    def order_frequency_hz(self, order: float) -> np.ndarray:
        """Excitation frequency ``order * speed / 60`` [Hz] on the speed grid."""
        return float(order) * self.speeds_rpm / 60.0

    def no_crossing_reason(self) -> str | None:
        """Why no mode meets an order line, in one sentence; None if one does.

        The order lines fill the band from the lowest order at the lowest speed to
        the highest order at the highest speed; a mode entirely below or above that
        band cannot meet them.
        """
        if self.crossings:
            return None
        f = self.natural_frequency_hz
        if not np.any(np.isfinite(f)):
            return "no oscillatory mode at any speed of the range"
        low_order, high_order = min(self.orders), max(self.orders)
        band_low = low_order * self.speeds_rpm[0] / 60.0
        band_high = high_order * self.speeds_rpm[-1] / 60.0
        f_low, f_high = float(np.nanmin(f)), float(np.nanmax(f))
        modes_text = f"every mode lies between {f_low:.3g} and {f_high:.3g} Hz"
        if f_high < band_low:
            speed = 60.0 * f_high / low_order
            return (
                f"no crossing: {modes_text}, below the lowest order line (order "
                f"{low_order:g} at {self.speeds_rpm[0]:.0f} rpm is {band_low:.3g} Hz); "
                f"order {low_order:g} reaches {f_high:.3g} Hz only at {speed:.0f} rpm"
            )
        if f_low > band_high:
            return (
                f"no crossing: {modes_text}, above the highest order line (order "
                f"{high_order:g} at {self.speeds_rpm[-1]:.0f} rpm is {band_high:.3g} Hz)"
            )
        return f"no crossing: {modes_text}, between the order lines over the whole range"

    def to_dataframe(self) -> pd.DataFrame:
        """Long table: ``speed_rpm, mode, natural_frequency_hz, damping_ratio`` (present modes)."""
        import pandas as pd

        ns, nm = self.eigenvalues.shape
        frame = pd.DataFrame(
            {
                "speed_rpm": np.repeat(self.speeds_rpm, nm),
                "mode": np.tile(np.arange(nm), ns),
                "natural_frequency_hz": self.natural_frequency_hz.reshape(-1),
                "damping_ratio": self.damping_ratio.reshape(-1),
            }
        )
        return frame.dropna(subset=["natural_frequency_hz"]).reset_index(drop=True)

    def crossings_dataframe(self) -> pd.DataFrame:
        """One row per crossing: ``mode, order, speed_rpm, frequency_hz``."""
        import pandas as pd

        return pd.DataFrame(
            [vars(c) for c in self.crossings],
            columns=["mode", "order", "speed_rpm", "frequency_hz"],
        )

    def plot(self, ax: Any = None) -> Figure:
        """Campbell diagram: modes (solid), order lines (dashed), crossings (circles).

        Modes and order lines are both in view: the frequency axis spans the lowest
        mode to the highest order line, on a log scale where they lie more than a
        decade apart. Without a crossing the plot says why
        (:meth:`no_crossing_reason`).
        """
        from matplotlib.figure import Figure

        if ax is None:
            fig = Figure(figsize=(7.0, 5.0), layout="constrained")
            ax = fig.add_subplot()
        else:
            fig = ax.figure
        f = self.natural_frequency_hz
        for k in range(self.n_modes):
            ax.plot(self.speeds_rpm, f[:, k], linewidth=2, label=f"mode {k + 1}")
        lines = [self.order_frequency_hz(o) for o in self.orders]
        shown = [v for v in (f, *lines) if np.any(np.isfinite(v) & (v > 0))]
        for order in self.orders:
            ax.plot(
                self.speeds_rpm,
                self.order_frequency_hz(order),
                "--",
                color="0.5",
                linewidth=0.8,
            )
            ax.annotate(
                f"{order:g}",
                (self.speeds_rpm[-1], self.order_frequency_hz(order)[-1]),
                fontsize="small",
                color="0.4",
            )
        if self.crossings:
            ax.plot(
                [c.speed_rpm for c in self.crossings],
                [c.frequency_hz for c in self.crossings],
                "o",
                mfc="none",
                color="k",
                label="crossings",
            )
        if shown:
            values = np.concatenate([np.ravel(v) for v in shown])
            values = values[np.isfinite(values) & (values > 0)]
            low, high = float(values.min()), float(values.max())
            if high > 10.0 * low:
                ax.set_yscale("log")
                ax.set_ylim(low / 1.5, high * 1.5)
            else:
                ax.set_ylim(0.0, high * 1.2)
        reason = self.no_crossing_reason()
        if reason is not None:
            ax.text(0.98, 0.3, reason.replace(", below", ",\nbelow").replace("; ", ";\n"),
                    transform=ax.transAxes, ha="right", va="center", fontsize="small",
                    bbox={"boxstyle": "round", "fc": "white", "ec": "0.6"})
        ax.set_xlabel("Engine speed [rpm]")
        ax.set_ylabel("Frequency [Hz]")
        ax.set_title("Campbell diagram")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize="small")
        return fig


def _track(per_speed: list[np.ndarray]) -> np.ndarray:
    """Link eigenvalues of consecutive speeds into mode tracks (nearest in the s-plane).

    Each speed's eigenvalues are assigned to the tracks alive at the previous speed by
    minimising the total distance ``|lambda_new - lambda_old|`` (Hungarian method);
    an eigenvalue left over starts a new track and a track left over ends.
    """
    tracks: list[list[complex]] = []
    alive: list[int] = []
    for step, values in enumerate(per_speed):
        assigned: dict[int, int] = {}
        if alive and values.size:
            previous = np.array([tracks[t][-1] for t in alive])
            cost = np.abs(previous[:, None] - values[None, :])
            rows, cols = linear_sum_assignment(cost)
            assigned = {int(c): alive[int(r)] for r, c in zip(rows, cols, strict=True)}
        next_alive = []
        for j, value in enumerate(values):
            if j in assigned:
                t = assigned[j]
            else:
                tracks.append([complex(np.nan, np.nan)] * step)
                t = len(tracks) - 1
            tracks[t].append(complex(value))
            next_alive.append(t)
        for track in tracks:
            if len(track) == step:
                track.append(complex(np.nan, np.nan))
        alive = next_alive
    if not tracks:
        return np.empty((len(per_speed), 0), dtype=complex)
    table = np.array(tracks, dtype=complex).T
    order = np.argsort(np.nanmedian(np.abs(table), axis=0), kind="stable")
    return table[:, order]


def _crossings(
    speeds: np.ndarray, frequency_hz: np.ndarray, orders: Sequence[float]
) -> list[Crossing]:
    found = []
    for k in range(frequency_hz.shape[1]):
        f = frequency_hz[:, k]
        for order in orders:
            gap = f - order * speeds / 60.0
            for i in range(speeds.size):
                if gap[i] == 0.0:
                    found.append(Crossing(k, order, float(speeds[i]), float(f[i])))
                elif i + 1 < speeds.size and gap[i] * gap[i + 1] < 0.0:
                    # Linear interpolation of the gap; exact when f is linear in speed.
                    t = gap[i] / (gap[i] - gap[i + 1])
                    speed = speeds[i] + t * (speeds[i + 1] - speeds[i])
                    found.append(Crossing(k, order, float(speed), float(order * speed / 60.0)))
    return sorted(found, key=lambda c: (c.mode, c.order, c.speed_rpm))


def campbell(
    ss_of_speed: Callable[[float], StateSpace],
    speeds_rpm: ArrayLike,
    orders: Sequence[float] = DEFAULT_ORDERS,
) -> CampbellResult:
    """Natural frequencies of the oscillatory modes over engine speed, and order crossings.

    Parameters
    ----------
    ss_of_speed : callable
        ``ss_of_speed(speed_rpm) -> StateSpace`` (or a state matrix ``A``), the model
        linearised at that engine speed [rpm].
    speeds_rpm : array_like
        Engine speeds [rpm], non-negative and strictly increasing.
    orders : sequence of float, default DEFAULT_ORDERS
        Engine orders; positive.

    Returns
    -------
    CampbellResult
        Modes tracked over speed (see ``_track``), each oscillatory eigenvalue pair
        represented by its member with ``Im(lambda) > 0``; natural frequency
        ``|lambda| / (2 pi)`` as in :func:`drivetrain.linear.modes`.

    Notes
    -----
    Crossing speeds are found by linear interpolation of ``f_mode - order N / 60``
    between neighbouring grid speeds, so a mode whose frequency is constant (or
    linear in speed) gives the exact crossing ``N = 60 f / order``.
    """
    if not callable(ss_of_speed):
        raise ParameterError("ss_of_speed must be a callable speed_rpm -> StateSpace")
    speeds = as_increasing_vector(speeds_rpm, "speeds_rpm", "rpm")
    order_values = tuple(float(o) for o in orders)
    if not order_values or not all(np.isfinite(o) and o > 0.0 for o in order_values):
        raise ParameterError(f"orders must be positive finite numbers, got {orders!r}")
    per_speed = []
    for speed in speeds:
        system = ss_of_speed(float(speed))
        result = modes(system)
        keep = result.eigenvalues.imag > 0.0
        per_speed.append(result.eigenvalues[keep])
    table = _track(per_speed)
    crossings = _crossings(speeds, np.abs(table) / (2.0 * np.pi), order_values)
    return CampbellResult(
        speeds_rpm=speeds,
        orders=order_values,
        eigenvalues=table,
        crossings=tuple(crossings),
    )
