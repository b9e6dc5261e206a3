"""Driveability metrics of tip-in / tip-out acceleration responses."""

from __future__ import annotations

import numpy as np

from drivetrain.errors import ParameterError
from drivetrain.metrics._core import METRIC_NAMES, MetricSettings, compute_metrics
from drivetrain.metrics._sampling import (
    check_events,
    check_signals,
    check_time,
    resample,
    uniform_grid,
)
from drivetrain.metrics.result import DriveabilityMetrics

__all__ = ["driveability_metrics", "batch_driveability_metrics"]


def _prepare(time, acceleration, ndim: int, name: str, sample_interval, trend=None):
    t = check_time(time)
    a = check_signals(acceleration, t, name, ndim)
    a = a.reshape(-1, t.size)
    if trend is not None:
        trend = check_signals(trend, t, "trend", np.ndim(trend))
        if trend.ndim not in (1, ndim) or (trend.ndim == 2 and trend.shape != a.shape):
            raise ParameterError(
                f"trend has shape {trend.shape}; it must have the shape of {name} "
                f"{a.shape if ndim == 2 else (t.size,)}" + (
                    f" or ({t.size},) for all records" if ndim == 2 else "")
            )
        trend = np.broadcast_to(trend, a.shape)
    grid, dt, same = uniform_grid(t, sample_interval)
    if not same:
        a = resample(t, a, grid)
        if trend is not None:
            trend = resample(t, trend, grid)
    return t, grid, dt, a, trend


def driveability_metrics(
    time,
    acceleration,
    t_event: float,
    *,
    settle_band: float = 0.05,
    jerk_cutoff_hz: float = 10.0,
    delay_threshold: float = 0.1,
    settled_value: float | None = None,
    initial_value: float | None = None,
    settled_fraction: float = 0.1,
    oscillation_threshold: float = 0.01,
    sample_interval: float | None = None,
    trend=None,
) -> DriveabilityMetrics:
    """Driveability figures of one tip-in or tip-out acceleration record.

    Parameters
    ----------
    time : array_like
        Strictly increasing sample times [s], at least 10; uniform or not.
    acceleration : array_like
        Longitudinal vehicle acceleration at those times [m/s^2].
    t_event : float
        Time of the throttle event [s]; it must lie inside the record and leave at
        least four samples after it.
    settle_band : float, optional
        Half-width of the settling band as a fraction of |reference change| [-].
    jerk_cutoff_hz : float, optional
        Cut-off of the zero-phase order-2 Butterworth low-pass applied before
        differentiating for jerk [Hz]; below the Nyquist frequency.
    delay_threshold : float, optional
        Fraction of the reference change that ends the response delay [-].
    settled_value : float, optional
        Without a ``trend``: the settled acceleration a_inf [m/s^2]; by default the
        mean over the last ``settled_fraction`` of the post-event record. Not
        allowed with a ``trend``.
    initial_value : float, optional
        Pre-event acceleration a0 [m/s^2]; by default the mean of the samples
        before t_event (the first sample if the event opens the record).
    settled_fraction : float, optional
        Share of the post-event record that is averaged for a_inf and over which
        the response must stay in the band to count as settled [-].
    oscillation_threshold : float, optional
        Hysteresis of the extremum detection as a fraction of |reference change|:
        a half cycle counts once the signal passes the reference by more than this [-].
    sample_interval : float, optional
        Spacing of the uniform grid a non-uniform record is interpolated onto [s];
        by default the mean sample spacing. Uniform records are used as they are.
    trend : array_like, optional
        The slowly varying acceleration the oscillation is measured about, at the
        same times [m/s^2]: the response of a driveline without compliance (the
        rigid-body model) to the same manoeuvre. Without it the reference is the
        constant a_inf, which suits only records that settle at a constant level.

    Returns
    -------
    DriveabilityMetrics
        The figures; see docs/metrics.md for their definitions.

    Raises
    ------
    drivetrain.errors.ParameterError
        For mismatched lengths, non-increasing or non-finite time, an event outside
        the record, too few samples or an option out of range.

    Notes
    -----
    The record is normalised by the reference change Delta: the trend at the first
    peak minus a0 (a_inf - a0 without a trend), so x(t) = (a(t) - a0) / Delta rises
    from 0 to about 1 for a tip-in and for a tip-out alike and "peak" always means an
    overshoot in the direction of the change. The oscillation is
    e(t) = (a(t) - trend(t)) / Delta.
    """
    settings = MetricSettings(
        settle_band=settle_band,
        jerk_cutoff_hz=jerk_cutoff_hz,
        delay_threshold=delay_threshold,
        settled_fraction=settled_fraction,
        oscillation_threshold=oscillation_threshold,
    )
    for name, value in (("settled_value", settled_value), ("initial_value", initial_value)):
        if value is not None and np.ndim(value) != 0:
            raise ParameterError(f"{name} must be None or a number, got {value!r}")
    t, grid, dt, a, trend = _prepare(time, acceleration, 1, "acceleration", sample_interval,
                                     trend)
    te = check_events(t_event, t, 1)
    values = compute_metrics(grid, dt, a, te, settings, initial_value, settled_value, trend)
    row = {}
    for name in METRIC_NAMES:
        v = values[name][0]
        if values[name].dtype == bool:
            row[name] = bool(v)
        elif np.issubdtype(values[name].dtype, np.integer):
            row[name] = int(v)
        else:
            row[name] = float(v)
    return DriveabilityMetrics(
        **row,
        settle_band=settings.settle_band,
        delay_threshold=settings.delay_threshold,
        jerk_cutoff_hz=settings.jerk_cutoff_hz,
    )


def batch_driveability_metrics(
    time,
    acceleration_matrix,
    t_event,
    *,
    settle_band: float = 0.05,
    jerk_cutoff_hz: float = 10.0,
    delay_threshold: float = 0.1,
    settled_value=None,
    initial_value=None,
    settled_fraction: float = 0.1,
    oscillation_threshold: float = 0.01,
    sample_interval: float | None = None,
    trend=None,
) -> dict[str, np.ndarray]:
    """Driveability figures of many records sharing one time vector, vectorised.

    Parameters
    ----------
    time : array_like
        Strictly increasing sample times [s], length nt.
    acceleration_matrix : array_like
        Accelerations [m/s^2], shape (nv, nt): one record per row.
    t_event : float or array_like
        Event time [s], one for all rows or one per row (nv,).
    settled_value, initial_value : float or array_like, optional
        As for :func:`driveability_metrics`, one for all rows or one per row.
    trend : array_like, optional
        As for :func:`driveability_metrics`: shape (nt,) for all rows or (nv, nt).
    settle_band, jerk_cutoff_hz, delay_threshold, settled_fraction, \
oscillation_threshold, sample_interval
        As for :func:`driveability_metrics`.

    Returns
    -------
    dict of str to numpy.ndarray
        One array of shape (nv,) per field of :class:`DriveabilityMetrics`
        except the settings; row i holds the numbers that
        ``driveability_metrics(time, acceleration_matrix[i], ...)`` returns.
    """
    settings = MetricSettings(
        settle_band=settle_band,
        jerk_cutoff_hz=jerk_cutoff_hz,
        delay_threshold=delay_threshold,
        settled_fraction=settled_fraction,
        oscillation_threshold=oscillation_threshold,
    )
    t, grid, dt, a, trend = _prepare(time, acceleration_matrix, 2, "acceleration_matrix",
                                     sample_interval, trend)
    te = check_events(t_event, t, a.shape[0])
    return compute_metrics(grid, dt, a, te, settings, initial_value, settled_value, trend)

