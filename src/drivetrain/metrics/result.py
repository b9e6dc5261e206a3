"""Result object of :func:`drivetrain.metrics.driveability_metrics`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = ["DriveabilityMetrics"]

# a field's unit as its column suffix -> the unit as written beside a value
_UNIT_TEXT = {"s": "s", "m_s2": "m/s^2", "m_s3": "m/s^3", "hz": "Hz", "m_s1_75": "m/s^1.75",
              "": "-"}


def _unit(unit: str, text: str | None = None) -> dict[str, str]:
    """Field metadata: the unit as a column suffix, and written out where that differs."""
    return {"unit": unit, "text": _UNIT_TEXT[unit] if text is None else text}




@dataclass(frozen=True)
class DriveabilityMetrics:
    """Driveability figures of one tip-in or tip-out response.

    Times are measured from the event, except ``t_event`` itself. Figures that do
    not exist for the record (no overshoot, too few extrema, not settled) are NaN.
    Definitions and formulas are in docs/metrics.md.

    Attributes
    ----------
    t_event : float
        Event time [s].
    initial_acceleration : float
        Pre-event acceleration a0 [m/s^2].
    reference_acceleration : float
        The trend at the first peak (the acceleration of a driveline without
        compliance at that moment), or the settled acceleration a_inf of a record
        measured without a trend [m/s^2].
    reference_change : float
        Reference acceleration - a0 [m/s^2]: the demanded change; negative for a
        tip-out.
    response_delay : float
        Time until the change first reaches delay_threshold of the reference change [s].
    time_to_first_peak : float
        Time of the first overshoot in the direction of the change [s].
    first_peak_acceleration : float
        Acceleration at the first peak [m/s^2].
    overshoot_ratio : float
        (first-peak acceleration - a0) / reference change [-]; 1 + fractional overshoot.
    time_to_first_trough : float
        Time of the extremum that follows the first peak [s].
    first_trough_acceleration : float
        Acceleration at that trough [m/s^2].
    first_cycle_peak_to_peak : float
        |first peak - following trough| [m/s^2].
    max_jerk : float
        Largest |d a_f/dt| of the low-passed acceleration after the event [m/s^3].
    time_to_max_jerk : float
        Time of that largest jerk [s].
    shuffle_frequency : float
        Oscillation frequency from the spacing of the extrema [Hz].
    log_decrement : float
        Logarithmic decrement per cycle of the extremum amplitudes [-].
    damping_ratio : float
        delta / sqrt(4 pi^2 + delta^2) [-].
    extremum_count : int
        Number of extrema used for frequency and damping [-].
    oscillation_cycles : int
        Number of peaks (in the direction of the change) outside the settling band [-].
    settling_time : float
        Last exit from the settling band [s]; NaN if not settled.
    settled : bool
        Whether the response stays in the band over the final settled_fraction of it.
    vdv : float
        Vibration dose value of the Wd-weighted change [m/s^1.75].
    vdv_unweighted : float
        Vibration dose value of the unweighted change [m/s^1.75].
    settle_band, delay_threshold : float
        Fractions of the reference change used [-].
    jerk_cutoff_hz : float
        Cut-off of the jerk low-pass filter [Hz].
    """

    t_event: float = field(metadata=_unit("s"))
    initial_acceleration: float = field(metadata=_unit("m_s2"))
    reference_acceleration: float = field(metadata=_unit("m_s2"))
    reference_change: float = field(metadata=_unit("m_s2"))
    response_delay: float = field(metadata=_unit("s"))
    time_to_first_peak: float = field(metadata=_unit("s"))
    first_peak_acceleration: float = field(metadata=_unit("m_s2"))
    overshoot_ratio: float = field(metadata=_unit(""))
    time_to_first_trough: float = field(metadata=_unit("s"))
    first_trough_acceleration: float = field(metadata=_unit("m_s2"))
    first_cycle_peak_to_peak: float = field(metadata=_unit("m_s2"))
    max_jerk: float = field(metadata=_unit("m_s3"))
    time_to_max_jerk: float = field(metadata=_unit("s"))
    shuffle_frequency: float = field(metadata=_unit("hz"))
    log_decrement: float = field(metadata=_unit(""))
    damping_ratio: float = field(metadata=_unit(""))
    extremum_count: int = field(metadata=_unit(""))
    oscillation_cycles: int = field(metadata=_unit(""))
    settling_time: float = field(metadata=_unit("s"))
    settled: bool = field(metadata=_unit(""))
    vdv: float = field(metadata=_unit("m_s1_75"))
    vdv_unweighted: float = field(metadata=_unit("m_s1_75"))
    settle_band: float = field(metadata=_unit(""))
    delay_threshold: float = field(metadata=_unit(""))
    jerk_cutoff_hz: float = field(metadata=_unit("", "Hz"))  # the name carries the unit

    @staticmethod
    def column_names() -> dict[str, str]:
        """Field name -> data-frame column name with its unit (``response_delay_s``)."""
        out = {}
        for f in fields(DriveabilityMetrics):
            unit = f.metadata["unit"]
            out[f.name] = f"{f.name}_{unit}" if unit else f.name
        return out

    @staticmethod
    def units() -> dict[str, str]:
        """Field name -> its unit (``"m/s^2"``; ``"-"`` for a ratio, a count or a flag)."""
        return {f.name: f.metadata["text"] for f in fields(DriveabilityMetrics)}

    def to_dict(self) -> dict[str, float | int | bool]:
        """Field name -> value, as plain Python numbers."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def to_dataframe(self):
        """One-row :class:`pandas.DataFrame`, columns named with their units."""
        import pandas as pd

        names = self.column_names()
        return pd.DataFrame([{names[k]: v for k, v in self.to_dict().items()}])

    def plot(self, time, acceleration, ax=None):
        """Plot the record with the figures marked on it.

        Parameters
        ----------
        time : array_like
            Time [s] of the record the metrics were computed from.
        acceleration : array_like
            Acceleration [m/s^2].
        ax : matplotlib.axes.Axes, optional
            Axes to draw in; a new figure is made if omitted.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        if ax is None:
            fig, ax = plt.subplots()
        else:
            fig = ax.figure
        t = np.asarray(time, dtype=float)
        ax.plot(t, np.asarray(acceleration, dtype=float), color="k", lw=1.2,
                label="acceleration")
        te = self.t_event
        a0, a_inf, delta = (self.initial_acceleration, self.reference_acceleration,
                            self.reference_change)
        ax.axvline(te, color="0.5", ls=":", lw=1, label="event")
        ax.axhline(a0, color="0.6", ls="--", lw=0.8)
        ax.axhline(a_inf, color="0.3", ls="--", lw=0.8, label="reference at first peak")
        band = self.settle_band * abs(delta)
        ax.axhspan(a_inf - band, a_inf + band, color="tab:green", alpha=0.15,
                   label=f"±{self.settle_band:.0%} band")
        if math.isfinite(self.response_delay):
            ax.plot(te + self.response_delay, a0 + self.delay_threshold * delta, "o",
                    color="tab:blue", label=f"delay {self.response_delay:.3f} s")
        if math.isfinite(self.time_to_first_peak):
            ax.plot(te + self.time_to_first_peak, self.first_peak_acceleration, "v",
                    color="tab:red", label=f"first peak, ratio {self.overshoot_ratio:.2f}")
        if math.isfinite(self.time_to_first_trough):
            ax.plot(te + self.time_to_first_trough, self.first_trough_acceleration, "^",
                    color="tab:orange",
                    label=f"peak-to-peak {self.first_cycle_peak_to_peak:.2f} m/s²")
        if math.isfinite(self.settling_time):
            ax.axvline(te + self.settling_time, color="tab:green", lw=1,
                       label=f"settled after {self.settling_time:.2f} s")
        ax.axvline(te + self.time_to_max_jerk, color="tab:purple", ls="-.", lw=0.8,
                   label=f"max jerk {self.max_jerk:.1f} m/s³")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("acceleration [m/s²]")
        ax.legend(loc="best", fontsize="small")
        return fig
