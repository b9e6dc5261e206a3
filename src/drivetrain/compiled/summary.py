"""Summary figures of the monitored outputs, updated while the grid is streamed.

A summary-only batch never stores the outputs on the grid: each block of grid
points updates running figures (``SUMMARY_FIELDS`` of
:mod:`drivetrain.compiled.layout`) of every monitored output.
Arrays shared with the integrators:

- ``S`` (nmon, NSUMMARY): the figures of each monitored output;
- ``SW`` (nmon, 5): the search window of each output: the last two values, the
  time of the last one, the phase of the first-cycle search (0: looking for the
  first peak, 1: for the first trough after it, 2: done) and, in column 4, whether
  :func:`summarize_step` leaves that output to the per-point path.

For monitors that are affine in the states, :func:`summarize_step` takes the
figures of a whole step from the step's polynomial, most often without evaluating
the outputs at every grid point; its figures equal those of the per-point path
exactly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drivetrain.compiled.binding import monitor_coeffs, monitors_block, n_monitors, n_states
from drivetrain.compiled.dense import CHUNK, interp_points
from drivetrain.compiled.layout import NSUMMARY

__all__ = [
    "grid_figures",
    "min_spacing",
    "summarize",
    "summarize_one",
    "summarize_step",
]


@njit(error_model="numpy", _nrt=False)
def summarize_one(tt, YM, j, i0, n, S, SW, t_from):
    """Running figures of monitored output j over the points i0, ..., n - 1 of a block.

    The values are YM[j, i] at the times tt[i].  A local maximum at grid point i
    (t_i >= t_from) is y[i-1] < y[i] >= y[i+1], decided when point i+1 arrives.
    """
    vmax = S[j, 0]
    tmax = S[j, 1]
    vmin = S[j, 2]
    tmin = S[j, 3]
    amax = S[j, 5]
    y1 = SW[j, 0]
    y2 = SW[j, 1]
    t1 = SW[j, 2]
    phase = SW[j, 3]
    for i in range(i0, n):
        v = YM[j, i]
        t = tt[i]
        if v > vmax:
            vmax = v
            tmax = t
        if v < vmin:
            vmin = v
            tmin = t
        if abs(v) > amax:
            amax = abs(v)
        if phase < 2.0 and t1 >= t_from:
            if phase == 0.0:
                if y1 > y2 and y1 >= v:
                    S[j, 6] = y1
                    S[j, 7] = t1
                    phase = 1.0
            elif y1 < y2 and y1 <= v:
                S[j, 8] = y1
                S[j, 9] = t1
                S[j, 10] = S[j, 6] - y1
                phase = 2.0
        y2 = y1
        y1 = v
        t1 = t
    S[j, 0] = vmax
    S[j, 1] = tmax
    S[j, 2] = vmin
    S[j, 3] = tmin
    S[j, 4] = y1
    S[j, 5] = amax
    SW[j, 0] = y1
    SW[j, 1] = y2
    SW[j, 2] = t1
    SW[j, 3] = phase


@njit(error_model="numpy", _nrt=False)
def summarize(system, tout, k0, YM, n, S, SW, t_from):
    """Running figures of every monitored output over the grid points k0, ..., k0 + n - 1.

    The first grid point (k0 == 0) initialises them.
    """
    tt = tout[k0:k0 + n]  # a view: no index wrap-around arithmetic in the loop
    for j in range(n_monitors(system)):
        i0 = np.int64(0)  # not a literal: one compilation of summarize_one
        if k0 == 0:
            v = YM[j, 0]
            S[j, 0] = v
            S[j, 1] = tout[0]
            S[j, 2] = v
            S[j, 3] = tout[0]
            S[j, 5] = abs(v)
            for m in range(6, NSUMMARY):
                S[j, m] = math.nan
            SW[j, 0] = v
            SW[j, 1] = math.nan
            SW[j, 2] = tout[0]
            SW[j, 3] = 0.0
            i0 = np.int64(1)
        summarize_one(tt, YM, j, i0, n, S, SW, t_from)


@njit(error_model="numpy", _nrt=False)
def grid_figures(tout, YM, S, SW, t_from):
    """The figures of outputs sampled on a whole grid: S[j] of row YM[j] at times `tout`
    (SW: the search windows, (rows, 5), overwritten).

    What a kernel's streamed summary gives (:func:`summarize` from its first point on),
    for outputs a run recorded on the grid (a run of a model with regimes).
    """
    for j in range(YM.shape[0]):
        # the first point starts the figures as in summarize (k0 == 0): kept apart from
        # it so that the batch kernels compile no more functions
        v = YM[j, 0]
        S[j, 0] = v
        S[j, 1] = tout[0]
        S[j, 2] = v
        S[j, 3] = tout[0]
        S[j, 5] = abs(v)
        for m in range(6, NSUMMARY):
            S[j, m] = math.nan
        SW[j, 0] = v
        SW[j, 1] = math.nan
        SW[j, 2] = tout[0]
        SW[j, 3] = 0.0
        summarize_one(tout, YM, j, np.int64(1), tout.shape[0], S, SW, t_from)


@njit(error_model="numpy", _nrt=False)
def min_spacing(tout):
    """Smallest spacing of the output grid [s] (the step-polynomial figures need it)."""
    dtmin = math.inf
    for i in range(1, tout.shape[0]):
        dtmin = min(dtmin, tout[i] - tout[i - 1])
    return dtmin


@njit(error_model="numpy", _nrt=False)
def summarize_step(system, tout, k, tlim, t, hinv, x, c1, c2, c3, c4, p, q, A, XT, TH, YM,
                   S, SW, t_from, dtmin):
    """Figures of affine monitors over the grid points k, ... (k > 0) of a step before tlim.

    Returns the first grid point after them.

    Notes
    -----
    On the step each monitor is a quartic in th = (t' - t) / h (coefficients
    A[j, :5]); bounds of it and of its derivative on [0, 1] decide whether the step
    can hold a new extreme or the next turning point of the cycle search.  If it
    cannot, or if the monitor is strictly monotone over the step's grid points, the
    exact values at the first and last two points (evaluated as the per-point path
    does) update the figures; otherwise that monitor goes through every point.  The
    bounds carry a margin of 1e-12 times A[j, 5] (the magnitude of the terms) for
    rounding, so the figures equal those of the per-point path exactly; dtmin is
    the smallest spacing of the grid.
    """
    nt = tout.shape[0]
    kend = k
    while kend < nt and tout[kend] <= tlim:
        kend += 1
    n = kend - k
    if n == 0:
        return k
    mag = 0.0
    for i in range(n_states(system)):
        mag = max(mag, abs(x[i]) + abs(c1[i]) + abs(c2[i]) + abs(c3[i]) + abs(c4[i]))
    monitor_coeffs(system, x, c1, c2, c3, c4, mag, p, q, A)
    # Columns 0, 1, 2: the first, the second last and the last point of the step (a
    # one-point step's point three times), from one call of interp_points: each
    # inlined call is compiled again (about 0.5 s of the first sweep a call)
    for col in range(3):
        kp = k if (n < 2 or col == 0) else kend - 3 + col
        interp_points(system, tout, kp, 1, col, t, hinv, x, c1, c2, c3, c4, XT, TH)
    # int64, not literals, for functions that are compiled on their own: numba
    # would compile them once more for every distinct constant argument.
    zero = np.int64(0)
    monitors_block(system, tout, k, XT, np.int64(3), p, q, YM)
    t_first = tout[k]
    t_last = tout[kend - 1]
    spacing = dtmin * hinv
    busy = False
    for j in range(n_monitors(system)):
        a0 = A[j, 0]
        a1 = A[j, 1]
        a2 = A[j, 2]
        a3 = A[j, 3]
        a4 = A[j, 4]
        marg = 1e-12 * A[j, 5]
        vf = YM[j, 0]
        v2 = YM[j, 1]
        vl = YM[j, 2]
        vmax = S[j, 0]
        vmin = S[j, 2]
        amax = S[j, 5]
        y1 = SW[j, 0]
        phase = SW[j, 3]
        dlo = a1 + min(2.0 * a2, 0.0) + min(3.0 * a3, 0.0) + min(4.0 * a4, 0.0)
        dhi = a1 + max(2.0 * a2, 0.0) + max(3.0 * a3, 0.0) + max(4.0 * a4, 0.0)
        # Strictly monotone on the grid: each spacing moves y by more than the rounding.
        rising = n == 1 or dlo * spacing > 2.0 * marg
        falling = n > 1 and dhi * spacing < -2.0 * marg
        if rising or falling:
            extremes = True
        else:
            ub = a0 + max(a1, 0.0) + max(a2, 0.0) + max(a3, 0.0) + max(a4, 0.0)
            lb = a0 + min(a1, 0.0) + min(a2, 0.0) + min(a3, 0.0) + min(a4, 0.0)
            extremes = (ub + marg <= vmax and lb - marg >= vmin
                        and max(abs(ub), abs(lb)) + marg <= amax)
        search = (
            phase == 2.0
            or t_last < t_from
            or (phase == 0.0 and rising and vf > y1)
            or (phase == 1.0 and falling and vf < y1)
        )
        if not (extremes and search and vf == vf and vl == vl):
            SW[j, 4] = 1.0
            busy = True
            continue
        SW[j, 4] = 0.0
        if rising or falling:
            if rising:
                bmax, tbmax, bmin, tbmin = vl, t_last, vf, t_first
            else:
                bmax, tbmax, bmin, tbmin = vf, t_first, vl, t_last
            if bmax > vmax:
                S[j, 0] = bmax
                S[j, 1] = tbmax
            if bmin < vmin:
                S[j, 2] = bmin
                S[j, 3] = tbmin
            av = max(abs(vf), abs(vl))
            if av > amax:
                S[j, 5] = av
        SW[j, 1] = v2 if n >= 2 else y1
        SW[j, 0] = vl
        SW[j, 2] = t_last
        S[j, 4] = vl
    if busy:
        kk = k
        while kk < kend:
            m = min(CHUNK, kend - kk)
            interp_points(system, tout, kk, m, 0, t, hinv, x, c1, c2, c3, c4, XT, TH)
            monitors_block(system, tout, kk, XT, m, p, q, YM)
            tt = tout[kk:kk + m]
            for j in range(n_monitors(system)):
                if SW[j, 4] != 0.0:
                    summarize_one(tt, YM, j, zero, m, S, SW, t_from)
            kk += m
    return kend
