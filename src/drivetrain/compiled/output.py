"""What an integrator writes at the output grid: states, outputs, summary figures.

``flags`` (:mod:`drivetrain.compiled.layout`) selects what is written: the states
into X (nt, nx), the outputs into Y (nt, nout), the summary figures of the
monitored outputs into S (see :mod:`drivetrain.compiled.summary`).  Grid points
are taken in blocks of up to ``CHUNK``: the states of a block are first put into
the columns of XT (nx, CHUNK), then evaluated together.  Both methods write
through :func:`emit_step`, with the coefficients of their step's polynomial
(:mod:`drivetrain.compiled.dense`).
"""

from __future__ import annotations

from numba import njit

from drivetrain.compiled.binding import monitors_affine, monitors_block, n_states, outputs_block
from drivetrain.compiled.dense import CHUNK, interp_points
from drivetrain.compiled.layout import FLAG_OUTPUTS, FLAG_STATES, FLAG_SUMMARY
from drivetrain.compiled.summary import summarize, summarize_step

__all__ = ["emit_start", "emit_step"]

# The functions called at every accepted step are inlined (inline="always"): as
# calls, their many array arguments would cost a good part of the work of a block.


@njit(error_model="numpy", inline="always")
def _block_length(tout, k, tlim):
    # Grid points k, k + 1, ... at or before tlim, at most CHUNK of them.
    nt = tout.shape[0]
    m = 0
    while m < CHUNK and k + m < nt and tout[k + m] <= tlim:
        m += 1
    return m


@njit(error_model="numpy", inline="always")
def _emit_block(system, tout, k, m, XT, p, q, X, Y, YM, S, SW, flags, t_from):
    # The block of m grid points from k, states in the columns of XT.
    # Loops over the points of a block (not over states) let the compiler vectorise.
    if flags & FLAG_STATES:
        for r in range(m):
            for i in range(n_states(system)):
                X[k + r, i] = XT[i, r]
    if flags & FLAG_OUTPUTS:
        outputs_block(system, tout, k, XT, m, p, q, Y)
    if flags & FLAG_SUMMARY:
        monitors_block(system, tout, k, XT, m, p, q, YM)
        summarize(system, tout, k, YM, m, S, SW, t_from)


@njit(error_model="numpy", _nrt=False)
def emit_start(system, tout, k, a, x, p, q, XT, YM, X, Y, S, SW, flags, t_from):
    """Write the grid points k, ... at or before the segment start a (state x there).

    Returns the first grid point after them.
    """
    nt = tout.shape[0]
    while k < nt and tout[k] <= a:
        m = _block_length(tout, k, a)
        for i in range(n_states(system)):
            for r in range(m):
                XT[i, r] = x[i]
        _emit_block(system, tout, k, m, XT, p, q, X, Y, YM, S, SW, flags, t_from)
        k += m
    return k


@njit(error_model="numpy", inline="always")
def emit_step(system, tout, k, tlim, t, hinv, x, c1, c2, c3, c4, p, q, A, XT, TH, YM,
              X, Y, S, SW, flags, t_from, dtmin):
    """Write the grid points k, ... at or before tlim of an accepted step.

    The step starts at t with 1 / step size hinv and has the polynomial
    x + th*(c1 + th*(c2 + th*(c3 + th*c4))).  Returns the first grid point after
    the step's.  Summary-only runs of affine monitors take the figures from the
    polynomial (:func:`drivetrain.compiled.summary.summarize_step`); A is its
    scratch and dtmin the grid's smallest spacing.
    """
    if monitors_affine(system) and flags == FLAG_SUMMARY and k > 0:
        return summarize_step(system, tout, k, tlim, t, hinv, x, c1, c2, c3, c4, p, q, A,
                              XT, TH, YM, S, SW, t_from, dtmin)
    nt = tout.shape[0]
    while k < nt and tout[k] <= tlim:
        m = _block_length(tout, k, tlim)
        interp_points(system, tout, k, m, 0, t, hinv, x, c1, c2, c3, c4, XT, TH)
        _emit_block(system, tout, k, m, XT, p, q, X, Y, YM, S, SW, flags, t_from)
        k += m
    return k
