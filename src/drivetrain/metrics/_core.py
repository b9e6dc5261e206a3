"""Vectorised computation of the driveability metrics on a uniform grid.

Every record is one row of a matrix; the scalar and the batch front ends both
call :func:`compute_metrics`, so the two give the same numbers by construction.
Formulas and definitions are in docs/metrics.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real

import numpy as np
from scipy import signal

from drivetrain.errors import ParameterError
from drivetrain.metrics.weighting import WD_WEIGHTING, weighting_digital_sos

__all__ = ["MetricSettings", "METRIC_NAMES", "compute_metrics"]

#: Keys of the dictionary returned by :func:`compute_metrics`.
METRIC_NAMES = (
    "t_event",
    "initial_acceleration",
    "reference_acceleration",
    "reference_change",
    "response_delay",
    "time_to_first_peak",
    "first_peak_acceleration",
    "overshoot_ratio",
    "time_to_first_trough",
    "first_trough_acceleration",
    "first_cycle_peak_to_peak",
    "max_jerk",
    "time_to_max_jerk",
    "shuffle_frequency",
    "log_decrement",
    "damping_ratio",
    "extremum_count",
    "oscillation_cycles",
    "settling_time",
    "settled",
    "vdv",
    "vdv_unweighted",
)

# A settled change below this fraction of the largest |acceleration| is treated
# as no change at all: the normalised signal would be round-off.
_NO_CHANGE_RTOL = 1e-12


def _fraction(name: str, value: float) -> float:
    if not (isinstance(value, Real) and math.isfinite(value) and 0.0 < value < 1.0):
        raise ParameterError(f"{name} must be a fraction in (0, 1), got {value!r}")
    return float(value)


@dataclass(frozen=True)
class MetricSettings:
    """Options of the metric computation (see :func:`driveability_metrics`)."""

    settle_band: float = 0.05  # [-] fraction of the settled change
    jerk_cutoff_hz: float = 10.0  # [Hz]
    delay_threshold: float = 0.1  # [-] fraction of the settled change
    settled_fraction: float = 0.1  # [-] fraction of the post-event record
    oscillation_threshold: float = 0.01  # [-] fraction of the settled change

    def __post_init__(self) -> None:
        _fraction("settle_band", self.settle_band)
        _fraction("delay_threshold", self.delay_threshold)
        _fraction("settled_fraction", self.settled_fraction)
        _fraction("oscillation_threshold", self.oscillation_threshold)
        fc = self.jerk_cutoff_hz
        if not (isinstance(fc, Real) and math.isfinite(fc) and fc > 0.0):
            raise ParameterError(f"jerk_cutoff_hz must be a finite number > 0, got {fc!r}")


def _row_values(value, rows: int, name: str) -> np.ndarray | None:
    if value is None:
        return None
    v = np.asarray(value, dtype=float)
    if v.ndim == 0:
        v = np.full(rows, float(v))
    if v.shape != (rows,) or not np.all(np.isfinite(v)):
        raise ParameterError(
            f"{name} must be None, a finite number or one finite value per record "
            f"({rows}), got {value!r}"
        )
    return v


def _extrema(e: np.ndarray, post: np.ndarray, threshold: float):
    """Half-cycle extrema of ``e`` about zero, with hysteresis ``threshold``.

    A lobe starts when ``e`` first exceeds +threshold (or -threshold) and lasts
    until it crosses the opposite threshold; its extremum is the largest |e| in
    it. Returns row, column and sign of every lobe, in row then time order.
    """
    nv, m = e.shape
    sign = np.zeros((nv, m), dtype=np.int8)
    sign[post & (e > threshold)] = 1
    sign[post & (e < -threshold)] = -1
    # Forward-fill the last threshold crossing: that is the lobe each sample is in.
    last = np.where(sign != 0, np.arange(m), 0)
    np.maximum.accumulate(last, axis=1, out=last)
    state = np.take_along_axis(sign, last, axis=1).ravel()
    previous = np.concatenate(([0], state[:-1]))
    previous[::m] = 0
    start = (state != 0) & (state != previous)
    members = np.flatnonzero(state != 0)
    if members.size == 0:
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty, np.zeros(0, dtype=np.int8)
    value = state[members] * e.ravel()[members]
    bounds = np.flatnonzero(start[members])
    peak = np.maximum.reduceat(value, bounds)
    counts = np.diff(np.append(bounds, members.size))
    hit = np.flatnonzero(value == np.repeat(peak, counts))
    group = np.searchsorted(bounds, hit, side="right") - 1
    _, first = np.unique(group, return_index=True)
    flat = members[hit[first]]
    return flat // m, flat % m, state[flat]


def _refine(e: np.ndarray, post: np.ndarray, rows, cols, signs, t: np.ndarray, dt: float):
    """Parabola through the extremum and its neighbours: time [s] and value of e."""
    m = e.shape[1]
    inner = (cols >= 1) & (cols <= m - 2)
    left = np.where(inner, cols - 1, cols)
    right = np.where(inner, cols + 1, cols)
    inner &= post[rows, left]
    y0 = signs * e[rows, cols]
    ym = signs * e[rows, left]
    yp = signs * e[rows, right]
    curvature = ym - 2.0 * y0 + yp
    ok = inner & (curvature < 0.0)
    offset = np.zeros_like(y0)
    offset[ok] = np.clip(0.5 * (ym[ok] - yp[ok]) / curvature[ok], -0.5, 0.5)
    value = y0 - 0.25 * (ym - yp) * offset
    return t[cols] + offset * dt, signs * value


def _row_slope(rows: np.ndarray, x: np.ndarray, y: np.ndarray, nv: int) -> np.ndarray:
    """Least-squares slope of y against x for each row (NaN below two points)."""
    n = np.bincount(rows, minlength=nv).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        x_mean = np.bincount(rows, x, minlength=nv) / n
        y_mean = np.bincount(rows, y, minlength=nv) / n
        dx = x - x_mean[rows]
        sxx = np.bincount(rows, dx * dx, minlength=nv)
        sxy = np.bincount(rows, dx * (y - y_mean[rows]), minlength=nv)
        slope = sxy / sxx
    slope[n < 2] = np.nan
    return slope


def _oscillation(e, post, threshold, t, dt):
    """The decaying sequence of half-cycle extrema of ``e``, from the first peak on.

    Returns row, sample column, time [s], value of e and index k (0 for the first
    peak) of every extremum kept, in row then time order. The sequence starts at the
    first extremum in the direction of the change (the rise before it is not an
    oscillation), drops an extremum on the last sample (cut off by the record end)
    and ends before the first extremum larger than the one before it: that one
    belongs to a later excitation, not to the decay of this one; ``t_later`` (per
    row) is the time half-way between that extremum and the one before it, where the
    later excitation starts; inf where there is none.
    """
    m = e.shape[1]
    r, c, s = _extrema(e, post, threshold)
    keep = c < m - 1
    r, c, s = r[keep], c[keep], s[keep]
    t_ext, e_ext = _refine(e, post, r, c, s, t, dt)
    nv = e.shape[0]
    rows = np.arange(nv)

    def from_row_start(r, flags):
        # per-row running count of ``flags`` (the rows r are sorted)
        cum = np.concatenate(([0], np.cumsum(flags)))
        return cum[1:] - cum[np.searchsorted(r, rows)[r]]

    started = from_row_start(r, s > 0) > 0
    r, c, t_ext, e_ext = r[started], c[started], t_ext[started], e_ext[started]
    grows = np.zeros(r.size, dtype=bool)
    grows[1:] = (r[1:] == r[:-1]) & (np.abs(e_ext[1:]) > np.abs(e_ext[:-1]))
    decaying = from_row_start(r, grows) == 0
    # where a later excitation starts: between the first extremum that grows and the
    # one before it, where the deviation passes zero (inf: none grows)
    t_later = np.full(nv, np.inf)
    first_growth = np.nonzero(grows & (from_row_start(r, grows) == 1))[0]
    t_later[r[first_growth]] = 0.5 * (t_ext[first_growth] + t_ext[first_growth - 1])
    r, c, t_ext, e_ext = r[decaying], c[decaying], t_ext[decaying], e_ext[decaying]
    k = np.arange(r.size) - np.searchsorted(r, rows)[r]
    return r, c, t_ext, e_ext, k, t_later


def compute_metrics(
    t: np.ndarray,
    dt: float,
    acceleration: np.ndarray,
    t_event: np.ndarray,
    settings: MetricSettings,
    initial_value=None,
    settled_value=None,
    trend: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Metrics of every row of ``acceleration`` (nv x m) sampled on the uniform grid ``t``.

    Parameters
    ----------
    t : numpy.ndarray
        Uniform time grid [s], length m.
    dt : float
        Grid spacing [s].
    acceleration : numpy.ndarray
        Accelerations [m/s^2], shape (nv, m).
    t_event : numpy.ndarray
        Event time of every row [s], shape (nv,).
    settings : MetricSettings
        Options.
    initial_value, settled_value : None, float or numpy.ndarray
        Pre-event and settled accelerations [m/s^2]; estimated where None.
    trend : numpy.ndarray, optional
        Slowly varying acceleration the oscillation is measured about [m/s^2],
        shape (nv, m); without it, the constant settled value.

    Returns
    -------
    dict of str to numpy.ndarray
        One array of shape (nv,) per name in :data:`METRIC_NAMES`.
    """
    a = acceleration
    nv, m = a.shape
    fs = 1.0 / dt
    if settings.jerk_cutoff_hz >= 0.5 * fs:
        raise ParameterError(
            f"jerk_cutoff_hz = {settings.jerk_cutoff_hz!r} Hz must be below the Nyquist "
            f"frequency {float(0.5 * fs)!r} Hz of the sampling; lower it or sample faster"
        )
    rows = np.arange(nv)
    te = t_event[:, None]
    post = t[None, :] >= te
    first_post = np.argmax(post, axis=1)

    # Pre-event value: mean before the event, or the first sample if the event opens
    # the record.
    given = _row_values(initial_value, nv, "initial_value")
    if given is None:
        pre = ~post
        n_pre = pre.sum(axis=1)
        pre_mean = np.where(pre, a, 0.0).sum(axis=1) / np.maximum(n_pre, 1)
        a0 = np.where(n_pre > 0, pre_mean, a[:, 0])
    else:
        a0 = given

    tail_start = t[-1] - settings.settled_fraction * (t[-1] - t_event)
    given = _row_values(settled_value, nv, "settled_value")
    if trend is None:
        # Settled value: mean over the last settled_fraction of the post-event record.
        if given is None:
            tail = t[None, :] >= tail_start[:, None]
            a_ref = np.where(tail, a, 0.0).sum(axis=1) / tail.sum(axis=1)
        else:
            a_ref = given
        ref = np.broadcast_to(a_ref[:, None], a.shape)
        delta = a_ref - a0
    else:
        if given is not None:
            raise ParameterError(
                "settled_value and trend exclude each other: with a trend the oscillation "
                "is measured about the trend; give one of them"
            )
        ref = trend
        # Provisional scale for the extremum detection: the largest demanded change.
        demanded = np.where(post, ref - a0[:, None], 0.0)
        delta = demanded[rows, np.argmax(np.abs(demanded), axis=1)]

    scale = np.max(np.abs(a), axis=1)

    def normalised(delta):
        valid = np.abs(delta) > _NO_CHANGE_RTOL * np.maximum(scale, np.abs(a0 + delta))
        with np.errstate(invalid="ignore", divide="ignore"):
            inverse = 1.0 / np.where(valid, delta, np.nan)
        return valid, (a - a0[:, None]) * inverse[:, None], (a - ref) * inverse[:, None]

    valid, x, e = normalised(delta)
    r, c, t_ext, e_ext, k, t_later = _oscillation(
        e, post, settings.oscillation_threshold, t, dt
    )
    if trend is not None:
        # The demanded change: the trend at the first peak, what a driveline without
        # compliance would give at that moment.
        peak = k == 0
        at_peak = ref[r[peak], c[peak]] - a0[r[peak]]
        delta = delta.copy()
        delta[r[peak]] = at_peak
        valid, x, e = normalised(delta)
        r, c, t_ext, e_ext, k, t_later = _oscillation(
            e, post, settings.oscillation_threshold, t, dt
        )
        a_ref = a0 + delta
    nan = np.full(nv, np.nan)

    # Response delay: first post-event crossing of x = delay_threshold.
    thr = settings.delay_threshold
    crossed = post & (x >= thr)
    has_cross = crossed.any(axis=1) & valid
    i = np.argmax(crossed, axis=1)
    ip = np.maximum(i - 1, 0)
    x_i, x_p = x[rows, i], x[rows, ip]
    interp = (i > 0) & (x_p < thr)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(interp, (thr - x_p) / (x_i - x_p), 0.0)
    t_cross = np.where(interp, t[ip] + frac * (t[i] - t[ip]), t[i])
    response_delay = np.where(has_cross, np.maximum(t_cross, t_event) - t_event, np.nan)

    extremum_count = np.bincount(r, minlength=nv)
    # acceleration at each extremum: the reference there plus the deviation
    a_ext = ref[r, c] + delta[r] * e_ext

    def pick(order: int, values: np.ndarray) -> np.ndarray:
        out = nan.copy()
        sel = k == order
        out[r[sel]] = values[sel]
        return out

    e_peak, t_peak, a_peak = pick(0, e_ext), pick(0, t_ext), pick(0, a_ext)
    t_trough, a_trough = pick(1, t_ext), pick(1, a_ext)

    half_period = _row_slope(r, k.astype(float), t_ext, nv)
    shuffle_frequency = 0.5 / half_period
    # Amplitudes fall by exp(-delta/2) per half cycle, delta the logarithmic decrement.
    decay = _row_slope(r, k.astype(float), np.log(np.abs(e_ext)), nv)
    log_decrement = -2.0 * decay
    damping_ratio = log_decrement / np.sqrt(4.0 * math.pi**2 + log_decrement**2)
    oscillation_cycles = np.bincount(
        r, (k % 2 == 0) & (e_ext > settings.settle_band), minlength=nv
    ).astype(np.intp)

    # Settling: last exit from the band |e| <= settle_band before a later excitation
    # (a rev limiter, a lash crossing) starts, which is not this response's settling.
    band = settings.settle_band
    if trend is None:  # about a constant settled value a growing extremum is no sign
        t_later = np.full(nv, np.inf)
    before_later = t[None, :] < t_later[:, None]
    outside = post & (np.abs(e) > band) & before_later
    any_out = outside.any(axis=1)
    j = m - 1 - np.argmax(outside[:, ::-1], axis=1)
    j1 = np.minimum(j + 1, m - 1)
    e_j, e_j1 = e[rows, j], e[rows, j1]
    level = np.sign(e_j) * band
    with np.errstate(invalid="ignore", divide="ignore"):
        t_exit = t[j] + (e_j - level) / (e_j - e_j1) * (t[j1] - t[j])
    t_exit = np.where(any_out, t_exit, t_event)
    settled = valid & (~any_out | ((j < m - 1) & (t_exit <= tail_start)))
    settling_time = np.where(settled, t_exit - t_event, np.nan)

    # Jerk of the zero-phase low-passed acceleration.
    sos = signal.butter(2, settings.jerk_cutoff_hz, btype="low", output="sos", fs=fs)
    padlen = min(m - 1, int(math.ceil(3.0 * fs / settings.jerk_cutoff_hz)))
    smooth = signal.sosfiltfilt(sos, a, axis=-1, padtype="odd", padlen=padlen)
    jerk = np.abs(np.gradient(smooth, dt, axis=-1))
    jerk[~post] = -np.inf
    ij = np.argmax(jerk, axis=1)
    max_jerk = jerk[rows, ij]
    time_to_max_jerk = t[ij] - t_event

    # Vibration dose values of the change from the pre-event value, from t_event on.
    change = a - a0[:, None]
    weighted = signal.sosfilt(weighting_digital_sos(fs, WD_WEIGHTING), change, axis=-1)
    w = np.where(post, dt, 0.0)
    w[rows, first_post] = 0.5 * dt
    w[:, -1] = 0.5 * dt
    vdv = np.sum(weighted**4 * w, axis=1) ** 0.25
    vdv_unweighted = np.sum(change**4 * w, axis=1) ** 0.25

    def masked(values: np.ndarray) -> np.ndarray:
        return np.where(valid, values, np.nan)

    return {
        "t_event": t_event.copy(),
        "initial_acceleration": a0,
        "reference_acceleration": a_ref,
        "reference_change": delta,
        "response_delay": response_delay,
        "time_to_first_peak": t_peak - t_event,
        "first_peak_acceleration": a_peak,
        "overshoot_ratio": 1.0 + e_peak,
        "time_to_first_trough": t_trough - t_event,
        "first_trough_acceleration": a_trough,
        "first_cycle_peak_to_peak": np.abs(a_peak - a_trough),
        "max_jerk": max_jerk,
        "time_to_max_jerk": time_to_max_jerk,
        "shuffle_frequency": masked(shuffle_frequency),
        "log_decrement": masked(log_decrement),
        "damping_ratio": masked(damping_ratio),
        "extremum_count": extremum_count,
        "oscillation_cycles": oscillation_cycles,
        "settling_time": settling_time,
        "settled": settled,
        "vdv": vdv,
        "vdv_unweighted": vdv_unweighted,
    }
