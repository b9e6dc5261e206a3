"""Method ``"auto"``: RODAS4 or Dormand-Prince 5(4), chosen at the start of every segment.

The test: the spectral radius rho of the exact Jacobian at the segment's start times
the step that accuracy alone would take there. Beyond :data:`STIFFNESS_LIMIT` (the
edge of DOPRI5's stability region on the negative real axis) an explicit step would
be limited by stability rather than accuracy, and the segment runs with RODAS4.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from drivetrain.compiled import dopri5, rosenbrock
from drivetrain.compiled.binding import jac, n_states, rhs
from drivetrain.compiled.layout import STIFFNESS_LIMIT
from drivetrain.compiled.linalg import spectral_radius
from drivetrain.compiled.steps import initial_step

__all__ = ["method_segment", "stiffness"]


@njit(error_model="numpy", _nrt=False)
def stiffness(system, t, x, p, q, hmax, rtol, atol, W, J, B, C, stats):
    """The rule at (t, x): (stiff, rho, expected step).

    Counts the evaluations of f and of the Jacobian in stats.
    """
    rhs(system, t, x, p, q, W[0])
    _, hacc = initial_step(system, t, x, p, q, W[0], hmax, rtol, atol, 5.0, W[1], W[2], stats)
    jac(system, t, x, p, q, J)
    stats[0] += 1.0
    stats[1] += 1.0
    rho = spectral_radius(system, J, B, C)
    h = min(hmax, hacc)
    return rho * h > STIFFNESS_LIMIT, rho, h


@njit(error_model="numpy", inline="always")
def method_segment(system, a, b, x, p, q, tout, k, last, rtol, atol, max_steps, W, XT, TH,
                   YM, X, Y, S, SW, AC, flags, t_from, dtmin, stats, EV, ER):
    """One segment by RODAS4 where the test at its start says stiff, else by DOPRI5
    (the arguments every method's segment function takes,
    :mod:`drivetrain.compiled.integrators`); the matrices of the test and of RODAS4
    are the segment's own."""
    nx = n_states(system)
    J = np.empty((nx, nx))
    M = np.empty((nx, nx))
    B = np.empty((nx, nx))
    piv = np.empty(nx, np.int64)
    hmax = b - a
    stiff, _, _ = stiffness(system, a, x, p, q, hmax, rtol, atol, W, J, M, B, stats)
    if stiff:
        stats[4] += 1.0
        return rosenbrock.segment(system, a, b, x, p, q, tout, k, last, rtol, atol, hmax,
                                  max_steps, W, J, M, piv, XT, TH, YM, X, Y, S, SW, AC, flags,
                                  t_from, dtmin, stats, EV, ER)
    return dopri5.segment(system, a, b, x, p, q, tout, k, last, rtol, atol, hmax, max_steps,
                          W, XT, TH, YM, X, Y, S, SW, AC, flags, t_from, dtmin, stats, EV, ER)
