"""Drivers of the integrators: one variant, batches of variants, the stiffness test.

A generated kernel module binds these to its system (``SYSTEM``) under the names
that :class:`drivetrain.compiled.system.CompiledSystem` calls: ``batch_<method>``
(:func:`batch`, which runs :func:`run` for each variant; a single run is a batch of
one), ``segment_is_stiff`` and ``rhs``, ``outputs``, ``jac``.

A manoeuvre is a sequence of segments with their own parameter vectors; each
segment starts with a fresh step-size estimate.  Conventions:

- ``flags`` and ``stats``: :mod:`drivetrain.compiled.layout`;
- return value: a status code (``STATUS_MESSAGES`` in
  :mod:`drivetrain.compiled.results`).

A method is a module of this package named in
:data:`~drivetrain.compiled.layout.METHODS` (:mod:`.dopri5`, :mod:`.rosenbrock`,
:mod:`.auto`) whose ``method_segment`` integrates one segment; every one takes the
same arguments, and a kernel passes it to the drivers.  The drivers and the segment
functions are inlined into the generated
kernel that binds them (``inline="always"``), so numba compiles a kernel with the
one method it is given, and without a layer of calls per driver: every compiled
function of its own is one more module that numba links its callees into and
optimises again, the better part of the compile time of a kernel.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from drivetrain.compiled.auto import stiffness
from drivetrain.compiled.binding import (
    derive,
    jac,
    monitors_affine,
    n_derived,
    n_events,
    n_monitors,
    n_states,
    outputs_block,
    rhs,
)
from drivetrain.compiled.dense import CHUNK
from drivetrain.compiled.events import EVENT, record_event
from drivetrain.compiled.layout import (
    FLAG_OUTPUTS,
    FLAG_STATES,
    FLAG_SUMMARY,
    NSTATS,
    NSUMMARY,
)
from drivetrain.compiled.output import emit_start
from drivetrain.compiled.summary import min_spacing

__all__ = [
    "batch",
    "events",
    "evaluate_jac",
    "evaluate_outputs",
    "evaluate_rhs",
    "run",
    "segment_is_stiff",
]


@njit(error_model="numpy", inline="always")
def run(system, segment, x0, P, tb, tout, rtol, atol, max_steps, X, Y, S, flags, t_from,
        stats, EV, R):
    """Integrate one variant over all segments.

    Parameters
    ----------
    system : SystemHandle
    segment : function
        The method's segment function (``method_segment`` of its module).
    x0 : array, shape (nx,)
        Initial state at tb[0]; the state where an event stopped the run, on return
        with status STOPPED.
    P : array, shape (nseg, np)
        Parameters of each segment.
    tb : array, shape (nseg + 1,)
        Segment boundaries [s].
    tout : array, shape (nt,)
        Output grid [s] within [tb[0], tb[-1]]; a time equal to a boundary belongs
        to the segment that starts there (the last time to the last segment).
    rtol, atol : float
        Tolerances.
    max_steps : int
        Step limit of the run (accepted and rejected).
    X, Y, S : array
        States (nt, nx), outputs (nt, nout) and summary (nmon, NSUMMARY), written
        as `flags` selects.
    flags : int
        What is written (:mod:`drivetrain.compiled.layout`).
    t_from : float
        Start of the first-cycle search [s].
    stats : array, shape (NSTATS,)
        Counters of the run (written).
    EV : array, shape (nev, 5), or None
        Event table (:mod:`drivetrain.compiled.events`), updated as events fire; None
        without events (a batch: numba then compiles no event code).
    R : array, shape (max_events, 3), or None
        Record of the events: time [s], row of EV and the direction it crossed in;
        stats[7] counts them.

    Returns
    -------
    int
        Status: 0, the failure code, or STOPPED (an event that changes the
        structure); stats[5] and stats[6] hold the time and segment where the run
        ended early (6: more than max_events events).
    """
    nx = n_states(system)
    nmon = max(n_monitors(system), 1)
    nseg = P.shape[0]
    W = np.empty((17, nx))
    SW = np.zeros((nmon, 5))
    AC = np.empty((nmon, 6))
    dtmin = min_spacing(tout) if monitors_affine(system) and flags == FLAG_SUMMARY else 0.0
    XT = np.empty((nx, CHUNK))
    TH = np.empty(CHUNK)
    YM = np.empty((nmon, CHUNK))
    q = np.empty(max(n_derived(system), 1))
    x = np.empty(nx)
    for i in range(nx):
        x[i] = x0[i]
    for i in range(NSTATS):
        stats[i] = 0.0
    # written before it is read (the event record and workspace: events module)
    ER = np.empty(2 + nx + max(n_events(system), 1))
    k = np.int64(0)  # not a literal: emit_start is compiled once, for int64
    for s in range(nseg):
        a = tb[s]
        b = tb[s + 1]
        p = P[s]
        derive(system, p, q)
        k = emit_start(system, tout, k, a, x, p, q, XT, YM, X, Y, S, SW, flags, t_from)
        while True:
            # at most 30 arguments: a longer call is one with *args, which numba
            # cannot inline
            status, k = segment(system, a, b, x, p, q, tout, k, s == nseg - 1, rtol, atol,
                                max_steps, W, XT, TH, YM, X, Y, S, SW, AC, flags, t_from,
                                dtmin, stats, EV, ER)
            if status != EVENT:
                break
            status = record_event(EV, ER, R, x, x0, stats)
            if status != 0:
                stats[5] = ER[0]
                stats[6] = s
                return status
            a = ER[0]  # on from the event
        if status != 0:
            stats[6] = s
            return status
    return 0


# The generated kernel that binds it is compiled with nogil=True, so that
# CompiledSystem.simulate_batch runs chunks of variants in threads.  (numba's
# parallel=True would add two layers: its prange body becomes a function of its
# own, and the driver around it takes the longest of all to optimise.)
@njit(error_model="numpy", inline="always")
def batch(system, segment, X0, P, tb, tout, rtol, atol, max_steps, X, Y, S, flags, t_from,
          status, stats):
    """:func:`run` for every variant v of X0 (nv, nx) and P (nv, nseg, np), in turn.

    X, Y and S have a leading axis of nv where `flags` selects them, else of 1 (a
    placeholder); status (nv,) and stats (nv, NSTATS) receive each run's.
    """
    for v in range(X0.shape[0]):
        # Index 0 of an array that is not filled (a placeholder of length 1).
        ix = v * (flags & FLAG_STATES)
        iy = v * ((flags & FLAG_OUTPUTS) >> 1)
        i_s = v * ((flags & FLAG_SUMMARY) >> 2)
        status[v] = run(system, segment, X0[v], P[v], tb, tout, rtol, atol, max_steps, X[ix],
                        Y[iy], S[i_s], flags, t_from, stats[v], None, None)


@njit(error_model="numpy", inline="always")
def events(system, segment, x0, P, tb, tout, rtol, atol, max_steps, X, Y, flags, stats, EV,
           R):
    """:func:`run` of one variant with regime events (the event table EV, the record
    R), its states and outputs on the grid."""
    S = np.empty((1, NSUMMARY))
    return run(system, segment, x0, P, tb, tout, rtol, atol, max_steps, X, Y, S, flags,
               tb[0], stats, EV, R)


@njit(error_model="numpy")
def segment_is_stiff(system, t, x, p, hmax, rtol, atol):
    """Stiffness test of method "auto" for a segment starting at (t, x): (stiff, rho, h)."""
    nx = n_states(system)
    W = np.empty((3, nx))
    J = np.empty((nx, nx))
    B = np.empty((nx, nx))
    C = np.empty((nx, nx))
    stats = np.zeros(NSTATS)
    q = np.empty(max(n_derived(system), 1))
    derive(system, p, q)
    return stiffness(system, t, x, p, q, hmax, rtol, atol, W, J, B, C, stats)


@njit(error_model="numpy")
def evaluate_rhs(system, t, x, p, dx):
    """Right-hand side dx/dt = f(t, x, p), written into dx."""
    q = np.empty(max(n_derived(system), 1))
    derive(system, p, q)
    rhs(system, t, x, p, q, dx)


@njit(error_model="numpy")
def evaluate_outputs(system, t, x, p, y):
    """Outputs y = g(t, x, p), written into y."""
    q = np.empty(max(n_derived(system), 1))
    derive(system, p, q)
    # int64, not literals: the batch kernels' compilation of the outputs serves
    outputs_block(system, np.full(1, t), np.int64(0), x.reshape((n_states(system), 1)),
                  np.int64(1), p, q, y.reshape((1, y.shape[0])))


@njit(error_model="numpy")
def evaluate_jac(system, t, x, p, J):
    """Exact Jacobian J[i, j] = d f_i / d x_j, written into J."""
    q = np.empty(max(n_derived(system), 1))
    derive(system, p, q)
    jac(system, t, x, p, q, J)
