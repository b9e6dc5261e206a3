"""Dormand-Prince 5(4) advancing a few variants together, summary figures only.

A step attempt of one variant is a chain of six right-hand-side evaluations, each
waiting for the one before; on its own it leaves most of a processor core's
execution units idle.  Here every pass makes one step attempt of each of
``LANES`` variants (lanes), stage by stage: stage s of every lane, then stage
s + 1, so the independent chains of the lanes overlap.  Each lane does exactly
the arithmetic of :func:`drivetrain.compiled.dopri5.segment` (the same parts of a
step, the same steps, the same figures); a lane that fails or finishes drops out
and the others go on.  ``benchmarks/bench_kernels.py`` times this against one
variant at a time.

Per-lane state: the state vector ``XX[j]``, the work array ``W[j]`` (rows as in
:mod:`drivetrain.compiled.dopri5`), the derived parameters ``Q[j]``, the search
window ``SW[j]``, and the scalars of the step control in arrays of length LANES.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drivetrain.compiled.binding import derive, n_derived, n_monitors, n_states, rhs
from drivetrain.compiled.dense import CHUNK
from drivetrain.compiled.dopri5 import (
    BETA,
    LOG_1EM4,
    LOG_FACOLD_BETA0,
    MAX_NONFINITE,
    dense_coefficients,
    error_norm,
    rejected_step,
    stage_2,
    stage_3,
    stage_4,
    stage_5,
    stage_6,
    stage_7,
    step_factor,
)
from drivetrain.compiled.layout import FLAG_SUMMARY, LANES, NSTATS
from drivetrain.compiled.output import emit_start, emit_step
from drivetrain.compiled.steps import UROUND, initial_step

__all__ = ["integrate_lanes"]


@njit(error_model="numpy")
def integrate_lanes(system, first, n, X0, P, tb, tout, rtol, atol, max_steps, S, t_from,
                    status, stats, dtmin):
    """Summary figures of the variants first, ..., first + n - 1 (n <= LANES).

    Parameters
    ----------
    system : SystemHandle
    first, n : int
        First variant and number of variants.
    X0 : array, shape (nv, nx)
        Initial states.
    P : array, shape (nv, nseg, np)
        Parameters of every variant and segment.
    tb, tout : array
        Segment boundaries and output grid [s].
    rtol, atol, max_steps
        Tolerances and step limit of each variant.
    S : array, shape (nv, nmon, NSUMMARY)
        Summary figures (written for the lanes' variants).
    t_from : float
        Start of the first-cycle search [s].
    status : array of int, shape (nv,)
        Status of each variant (written).
    stats : array, shape (nv, NSTATS)
        Counters of each variant (written).
    dtmin : float
        Smallest spacing of the grid [s].
    """
    nx = n_states(system)
    nmon = max(n_monitors(system), 1)
    W = np.empty((LANES, 13, nx))
    XX = np.empty((LANES, nx))
    Q = np.empty((LANES, max(n_derived(system), 1)))
    SW = np.zeros((LANES, nmon, 5))
    XT = np.empty((nx, CHUNK))
    TH = np.empty(CHUNK)
    YM = np.empty((nmon, CHUNK))
    AC = np.empty((nmon, 6))
    # Step control of each lane.
    seg = np.zeros(LANES, np.int64)
    k = np.zeros(LANES, np.int64)
    nonfinite = np.zeros(LANES, np.int64)
    t = np.zeros(LANES)
    h = np.zeros(LANES)
    tn = np.zeros(LANES)
    hmax = np.zeros(LANES)
    b_below = np.zeros(LANES)
    log_facold_beta = np.zeros(LANES)
    final = np.zeros(LANES, np.bool_)
    reject = np.zeros(LANES, np.bool_)
    start = np.ones(LANES, np.bool_)
    active = np.zeros(LANES, np.bool_)
    _advance(system, first, n, X0, P, tb, tout, rtol, atol, max_steps, S, t_from, status,
             stats, dtmin, (W, XX, Q, SW, XT, TH, YM, AC),
             (seg, k, nonfinite, t, h, tn, hmax, b_below, log_facold_beta, final, reject,
              start, active))


@njit(error_model="numpy", _nrt=False)
def _advance(system, first, n, X0, P, tb, tout, rtol, atol, max_steps, S, t_from, status,
             stats, dtmin, work, lane):
    # The passes of integrate_lanes over its work arrays and lane state, compiled
    # without reference counting: every stage takes views of the lanes' arrays.
    W, XX, Q, SW, XT, TH, YM, AC = work
    (seg, k, nonfinite, t, h, tn, hmax, b_below, log_facold_beta, final, reject, start,
     active) = lane
    nx = n_states(system)
    nseg = P.shape[1]
    nt = tout.shape[0]
    # Lanes j >= n stay inactive; the loops over all LANES have a constant length.
    for j in range(n):
        v = first + j
        active[j] = True
        status[v] = 0
        for i in range(nx):
            XX[j, i] = X0[v, i]
        for i in range(NSTATS):
            stats[v, i] = 0.0
    while True:
        for j in range(LANES):
            if active[j] and start[j]:
                # Start of segment seg[j]: its grid points at the start, the first stage
                # and the starting step.
                start[j] = False
                v = first + j
                a = tb[seg[j]]
                p = P[v, seg[j]]
                derive(system, p, Q[j])
                k[j] = emit_start(system, tout, k[j], a, XX[j], p, Q[j], XT, YM, XX, XX,
                                  S[v], SW[j], FLAG_SUMMARY, t_from)
                b = tb[seg[j] + 1]
                hmax[j] = b - a
                # Output times of the segment are < b (b itself belongs to the next one).
                b_below[j] = math.nextafter(b, -math.inf)
                t[j] = a
                rhs(system, a, XX[j], p, Q[j], W[j, 0])
                stats[v, 0] += 1.0
                h[j], _ = initial_step(system, a, XX[j], p, Q[j], W[j, 0], hmax[j], rtol, atol,
                                       5.0, W[j, 7], W[j, 1], stats[v])
                log_facold_beta[j] = LOG_FACOLD_BETA0
                reject[j] = False
                nonfinite[j] = 0
                for i in range(nx):
                    if not (abs(W[j, 0, i]) < math.inf):
                        _fail(j, v, 3, t, seg, active, status, stats)
                        break
        for j in range(LANES):
            if active[j]:
                # Checks at the top of a step attempt.
                v = first + j
                b = tb[seg[j] + 1]
                if stats[v, 2] + stats[v, 3] >= max_steps:
                    _fail(j, v, 1, t, seg, active, status, stats)
                elif 0.1 * h[j] <= abs(t[j]) * UROUND or not (h[j] > 0.0):
                    _fail(j, v, 2, t, seg, active, status, stats)
                else:
                    final[j] = t[j] + 1.01 * h[j] >= b
                    if final[j]:
                        h[j] = b - t[j]
                    tn[j] = b if final[j] else t[j] + h[j]
        if not np.any(active):
            return
        # The stages, lane by lane within each stage.
        for j in range(LANES):
            if active[j]:
                stage_2(system, t[j], h[j], XX[j], W[j], P[first + j, seg[j]], Q[j])
        for j in range(LANES):
            if active[j]:
                stage_3(system, t[j], h[j], XX[j], W[j], P[first + j, seg[j]], Q[j])
        for j in range(LANES):
            if active[j]:
                stage_4(system, t[j], h[j], XX[j], W[j], P[first + j, seg[j]], Q[j])
        for j in range(LANES):
            if active[j]:
                stage_5(system, t[j], h[j], XX[j], W[j], P[first + j, seg[j]], Q[j])
        for j in range(LANES):
            if active[j]:
                stage_6(system, tn[j], h[j], XX[j], W[j], P[first + j, seg[j]], Q[j])
        for j in range(LANES):
            if active[j]:
                stage_7(system, tn[j], h[j], XX[j], W[j], P[first + j, seg[j]], Q[j])
        for j in range(LANES):
            if active[j]:
                # Error estimate, step-size control, figures of an accepted step.
                v = first + j
                p = P[v, seg[j]]
                hh = h[j]
                stats[v, 0] += 6.0
                err = error_norm(system, hh, XX[j], W[j], rtol, atol)
                if not (err < math.inf):
                    err = math.inf
                    nonfinite[j] += 1
                    if nonfinite[j] > MAX_NONFINITE:
                        _fail(j, v, 3, t, seg, active, status, stats)
                        continue
                else:
                    nonfinite[j] = 0
                lerr = math.log(err)
                hnew = hh / step_factor(lerr, log_facold_beta[j])
                if err <= 1.0:
                    log_facold_beta[j] = BETA * max(lerr, LOG_1EM4)
                    stats[v, 2] += 1.0
                    last = seg[j] == nseg - 1
                    tlim = tn[j] if last else min(tn[j], b_below[j])
                    if k[j] < nt and tout[k[j]] <= tlim:
                        dense_coefficients(system, hh, XX[j], W[j])
                        k[j] = emit_step(system, tout, k[j], tlim, t[j], 1.0 / hh, XX[j],
                                         W[j, 9], W[j, 10], W[j, 11], W[j, 12], p, Q[j], AC,
                                         XT, TH, YM, XX, XX, S[v], SW[j], FLAG_SUMMARY,
                                         t_from, dtmin)
                    for i in range(nx):
                        W[j, 0, i] = W[j, 6, i]
                        XX[j, i] = W[j, 8, i]
                    t[j] = tn[j]
                    if final[j]:
                        seg[j] += 1
                        if seg[j] == nseg:
                            active[j] = False
                        else:
                            start[j] = True
                    else:
                        if hnew > hmax[j]:
                            hnew = hmax[j]
                        if reject[j]:
                            hnew = min(hnew, hh)
                        reject[j] = False
                        h[j] = hnew
                else:
                    h[j] = rejected_step(hh, lerr)
                    reject[j] = True
                    stats[v, 3] += 1.0


@njit(error_model="numpy", _nrt=False)
def _fail(j, v, code, t, seg, active, status, stats):
    # Lane j (variant v) stops with status `code` at its current time and segment.
    stats[v, 5] = t[j]
    stats[v, 6] = seg[j]
    status[v] = code
    active[j] = False
