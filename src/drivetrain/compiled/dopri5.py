"""Dormand-Prince 5(4) with dense output of order 4 over one segment.

The explicit Runge-Kutta pair of Dormand and Prince (coefficients in
:mod:`drivetrain.compiled.tableaus`) with FSAL, the PI step-size control of
Hairer's DOPRI5 [1]_ and Shampine's continuous extension [2]_ for the output
points.

Work array ``W`` (13, nx) of one variant: rows 0-6 the stages k1..k7, row 7 the
trial state of a stage, row 8 the new solution, rows 9-12 the coefficients of the
step's polynomial (:mod:`drivetrain.compiled.dense`).

References
----------
.. [1] E. Hairer, S. P. Norsett and G. Wanner, *Solving Ordinary Differential
   Equations I*, 2nd ed., Springer (1993), Sec. II.4 (step-size control,
   starting step) and II.6 (dense output).
.. [2] L. F. Shampine, "Some practical Runge-Kutta formulas", Math. Comp. 46 (1986)
   135-150.
"""

from __future__ import annotations

import math

from numba import njit

from drivetrain.compiled.binding import n_states, rhs
from drivetrain.compiled.dense import step_point
from drivetrain.compiled.events import EVENT, crossings, earliest
from drivetrain.compiled.output import emit_step
from drivetrain.compiled.steps import UROUND, initial_step
from drivetrain.compiled.tableaus import DOPRI5

__all__ = [
    "dense_coefficients",
    "error_norm",
    "method_segment",
    "rejected_step",
    "segment",
    "stages",
    "step_factor",
]

C2, C3, C4, C5 = DOPRI5["C2"], DOPRI5["C3"], DOPRI5["C4"], DOPRI5["C5"]
A21 = DOPRI5["A21"]
A31, A32 = DOPRI5["A31"], DOPRI5["A32"]
A41, A42, A43 = DOPRI5["A41"], DOPRI5["A42"], DOPRI5["A43"]
A51, A52, A53, A54 = DOPRI5["A51"], DOPRI5["A52"], DOPRI5["A53"], DOPRI5["A54"]
A61, A62, A63 = DOPRI5["A61"], DOPRI5["A62"], DOPRI5["A63"]
A64, A65 = DOPRI5["A64"], DOPRI5["A65"]
A71, A73, A74 = DOPRI5["A71"], DOPRI5["A73"], DOPRI5["A74"]
A75, A76 = DOPRI5["A75"], DOPRI5["A76"]
E1, E3, E4 = DOPRI5["E1"], DOPRI5["E3"], DOPRI5["E4"]
E5, E6, E7 = DOPRI5["E5"], DOPRI5["E6"], DOPRI5["E7"]
D1, D3, D4 = DOPRI5["D1"], DOPRI5["D3"], DOPRI5["D4"]
D5, D6, D7 = DOPRI5["D5"], DOPRI5["D6"], DOPRI5["D7"]

# PI step-size control of DOPRI5 [1]: beta = 0.04; new/old step ratio in [0.2, 10].
BETA = 0.04
EXPO1 = 0.2 - 0.04 * 0.75
SAFE = 0.9
FACC1 = 5.0
FACC2 = 0.1
LOG_1EM4 = math.log(1e-4)
#: Initial value of log(facold) * BETA at the start of a segment.
LOG_FACOLD_BETA0 = BETA * LOG_1EM4
#: Trial steps in a row with a non-finite error before the run gives up.
MAX_NONFINITE = 40


# The parts of a step are inlined where they are used (inline="always"): as calls,
# their array arguments would cost a good part of the arithmetic they do.


@njit(error_model="numpy", inline="always")
def stages(system, t, h, tn, x, W, p, q):
    """Stages k2..k7 of the step of size h from (t, x) into W[1:7], the solution into W[8].

    tn is the end of the step (b exactly on the last step of a segment); k7 is f
    at the new solution, the first stage of the next step (FSAL).
    """
    nx = n_states(system)
    k1 = W[0]
    k2 = W[1]
    k3 = W[2]
    k4 = W[3]
    k5 = W[4]
    k6 = W[5]
    k7 = W[6]
    xs = W[7]
    xn = W[8]
    for i in range(nx):
        xs[i] = x[i] + h * A21 * k1[i]
    rhs(system, t + C2 * h, xs, p, q, k2)
    for i in range(nx):
        xs[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i])
    rhs(system, t + C3 * h, xs, p, q, k3)
    for i in range(nx):
        xs[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
    rhs(system, t + C4 * h, xs, p, q, k4)
    for i in range(nx):
        xs[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
    rhs(system, t + C5 * h, xs, p, q, k5)
    for i in range(nx):
        xs[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i]
                            + A65 * k5[i])
    rhs(system, tn, xs, p, q, k6)
    for i in range(nx):
        xn[i] = x[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i]
                            + A76 * k6[i])
    rhs(system, tn, xn, p, q, k7)


@njit(error_model="numpy", inline="always")
def error_norm(system, h, x, W, rtol, atol):
    """RMS norm of the local error estimate of the step, weighted by the tolerances."""
    nx = n_states(system)
    k1 = W[0]
    k3 = W[2]
    k4 = W[3]
    k5 = W[4]
    k6 = W[5]
    k7 = W[6]
    xn = W[8]
    err = 0.0
    for i in range(nx):
        sk = atol + rtol * max(abs(x[i]), abs(xn[i]))
        e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i]
                 + E7 * k7[i]) / sk
        err += e * e
    return math.sqrt(err / nx)


@njit(error_model="numpy", inline="always")
def step_factor(lerr, log_facold_beta):
    """Ratio old/new step of the PI controller, from log(err) and BETA log(facold).

    err**EXPO1 / facold**BETA through one logarithm and one exponential (cheaper
    than two powers).
    """
    fac = math.exp(EXPO1 * lerr - log_facold_beta)
    return max(FACC2, min(FACC1, fac / SAFE))


@njit(error_model="numpy", inline="always")
def rejected_step(h, lerr):
    """Next trial step after a rejected step of size h with log(err) = lerr."""
    return h / min(FACC1, math.exp(EXPO1 * lerr) / SAFE)


@njit(error_model="numpy", inline="always")
def dense_coefficients(system, h, x, W):
    """Coefficients W[9:13] of the step's polynomial (continuous extension of order 4)."""
    nx = n_states(system)
    k1 = W[0]
    k3 = W[2]
    k4 = W[3]
    k5 = W[4]
    k6 = W[5]
    k7 = W[6]
    xn = W[8]
    e1 = W[9]
    e2 = W[10]
    e3 = W[11]
    e4 = W[12]
    for i in range(nx):
        ydiff = xn[i] - x[i]
        bspl = h * k1[i] - ydiff
        c4 = ydiff - h * k7[i] - bspl
        c5 = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i]
                  + D7 * k7[i])
        e1[i] = h * k1[i]
        e2[i] = c4 + c5 - bspl
        e3[i] = -(c4 + 2.0 * c5)
        e4[i] = c5


# Without reference counting: the parts of a step take views of W.
@njit(error_model="numpy", _nrt=False)
def segment(system, a, b, x, p, q, tout, k, last, rtol, atol, hmax, max_steps,
            W, XT, TH, YM, X, Y, S, SW, AC, flags, t_from, dtmin, stats, EV, ER):
    """Integrate one variant over the segment [a, b] and write its grid points.

    Parameters
    ----------
    system : SystemHandle
    a, b : float
        Segment [s].
    x : array, shape (nx,)
        State at a; the state at b on return.
    p, q : array
        Parameters of the segment and their derived values (``derive``).
    tout : array, shape (nt,)
        Output grid [s].
    k : int
        First grid point not written yet.
    last : bool
        True for the last segment (its end is a grid point of its own).
    rtol, atol, hmax, max_steps
        Tolerances, largest step [s] and step limit of the whole run.
    W : array, shape (>= 13, nx)
        Work array (rows as in the module docstring).
    XT, TH, YM, X, Y, S, SW, AC, flags, t_from, dtmin
        Output arrays and settings of :func:`drivetrain.compiled.output.emit_step`.
    stats : array, shape (NSTATS,)
        Counters of the run (updated).
    EV, ER
        The regime events (:mod:`drivetrain.compiled.events`): the event table, or
        None for a run without events, and the time and row of the one that ends the
        segment.

    Returns
    -------
    status : int
        0, :data:`~drivetrain.compiled.events.EVENT` (x holds the state at the
        event, ER its time and row), or the failure code (1 too many steps, 2 step
        underflow, 3 not finite).
    k : int
        First grid point not written yet.
    """
    # Output times of this segment are < b (b itself belongs to the next one).
    b_below = math.nextafter(b, -math.inf)
    nx = n_states(system)
    k1 = W[0]
    k7 = W[6]
    xn = W[8]
    t = a
    rhs(system, t, x, p, q, k1)
    stats[0] += 1.0
    h, hacc = initial_step(system, t, x, p, q, k1, hmax, rtol, atol, 5.0, W[7], W[1], stats)
    log_facold_beta = LOG_FACOLD_BETA0
    reject = False
    nonfinite = 0
    for i in range(nx):
        if not (abs(k1[i]) < math.inf):
            stats[5] = t
            return 3, k
    while True:
        if stats[2] + stats[3] >= max_steps:
            stats[5] = t
            return 1, k
        if 0.1 * h <= abs(t) * UROUND or not (h > 0.0):
            stats[5] = t
            return 2, k
        final = t + 1.01 * h >= b
        if final:
            h = b - t
        tn = b if final else t + h
        stages(system, t, h, tn, x, W, p, q)
        stats[0] += 6.0
        err = error_norm(system, h, x, W, rtol, atol)
        if not (err < math.inf):
            # A trial state where f is not finite: shrink the step, but give up
            # when that keeps happening (the solution itself is not finite).
            err = math.inf
            nonfinite += 1
            if nonfinite > MAX_NONFINITE:
                stats[5] = t
                return 3, k
        else:
            nonfinite = 0
        lerr = math.log(err)
        hnew = h / step_factor(lerr, log_facold_beta)
        if err <= 1.0:
            log_facold_beta = BETA * max(lerr, LOG_1EM4)
            stats[2] += 1.0
            tlim = tn if last else min(tn, b_below)
            th = 2.0
            # None in a batch kernel: numba drops the branch, events and all
            if EV is not None:
                if crossings(system, EV, ER, t, x, tn, xn, p, q):
                    dense_coefficients(system, h, x, W)
                    th = earliest(system, EV, ER, t, h, x, W[9], W[10], W[11], W[12], p, q)
                    if th <= 1.0:
                        tlim = min(tlim, ER[0])
            if k < tout.shape[0] and tout[k] <= tlim:
                dense_coefficients(system, h, x, W)
                k = emit_step(system, tout, k, tlim, t, 1.0 / h, x, W[9], W[10], W[11],
                              W[12], p, q, AC, XT, TH, YM, X, Y, S, SW, flags, t_from, dtmin)
            if th <= 1.0:
                # the state at the event, from the step's polynomial
                step_point(th, x, W[9], W[10], W[11], W[12], x)
                return EVENT, k
            for i in range(nx):
                k1[i] = k7[i]
                x[i] = xn[i]
            t = tn
            if final:
                return 0, k
            if hnew > hmax:
                hnew = hmax
            if reject:
                hnew = min(hnew, h)
            reject = False
        else:
            hnew = rejected_step(h, lerr)
            reject = True
            stats[3] += 1.0
        h = hnew


@njit(error_model="numpy", inline="always")
def method_segment(system, a, b, x, p, q, tout, k, last, rtol, atol, max_steps, W, XT, TH,
                   YM, X, Y, S, SW, AC, flags, t_from, dtmin, stats, EV, ER):
    """:func:`segment` with the arguments every method's segment function takes
    (:mod:`drivetrain.compiled.integrators`), the largest step the segment's
    length."""
    return segment(system, a, b, x, p, q, tout, k, last, rtol, atol, b - a, max_steps,
                   W, XT, TH, YM, X, Y, S, SW, AC, flags, t_from, dtmin, stats, EV, ER)
