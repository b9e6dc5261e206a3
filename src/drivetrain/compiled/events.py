"""Regime events inside the compiled step loop: a quantity crossing a boundary.

A model with regimes changes its law where a quantity crosses a boundary: lash
closes or opens where its twist (a state) passes half the width, a damper spring
enters another stage at a breakpoint, a slipping clutch sticks where its slip speed
reaches zero and a locked one breaks away where the torque of its faces reaches the
static capacity (quantities of the generated module's group ``events``,
``_group_events(t, x, p, q, out)``).

The event table ``EV`` (nev, 5) holds, for each event, its kind (0: the state
``x[index]``, 1: the quantity ``out[index]``), the index, the boundary b, the
watched direction d and whether it stops the run (1.0) or only restarts the
segment (0.0). The event fires where d (v - b) goes from zero or negative to
positive. (So a value left exactly on a boundary by a restart fires as soon as it
moves across, and not when it moves back.)

After every accepted step a method asks :func:`crossings` whether an event fired
between the step's ends; if one did, it computes the step's polynomial and
:func:`earliest` locates the first crossing on it by bisection. The segment then
ends there (status :data:`EVENT`, its time and event in ``ER``), and the driver
(:func:`drivetrain.compiled.integrators.run`) records it. An event that restarts
(lash) is watched in the other direction and the segment goes on from there; one
that stops (the clutch: the structure changes) ends the run with status
:data:`STOPPED`, and the caller goes on in the other structure. A batch kernel
passes None for the table, and numba compiles it without any of this. (None, not a
choice of functions: a compiled function that is passed a function cannot be
cached.)

``ER`` is the event record and the workspace of the event code: ER[0] the time,
ER[1] the row of the event that ended the segment, then a state (nx) and the
quantities (at least one slot).
"""

from __future__ import annotations

from numba import njit

from drivetrain.compiled.dense import step_point
from drivetrain.compiled.layout import STOPPED, TOO_MANY_EVENTS

__all__ = ["EVENT", "crossings", "earliest", "record_event"]

#: Status of a segment that ended at an event (not a failure).
EVENT = 5

# bisection on [0, 1]: 2**-52 of a step is below the resolution of the time
_BISECTIONS = 52


@njit(error_model="numpy", _nrt=False)
def _value(system, EV, e, t, x, p, q, ER):
    """The quantity that event e watches, at time t and state x."""
    if EV[e, 0] == 0.0:
        return x[int(EV[e, 1])]
    g = ER[2 + x.shape[0]:]
    system._group_events(t, x, p, q, g)
    return g[int(EV[e, 1])]


@njit(error_model="numpy", _nrt=False)
def crossings(system, EV, ER, t, x, tn, xn, p, q):
    """True if an event fired between the states x at t and xn at tn, a step's ends."""
    for e in range(EV.shape[0]):
        b = EV[e, 2]
        d = EV[e, 3]
        if (d * (_value(system, EV, e, t, x, p, q, ER) - b) <= 0.0
                and d * (_value(system, EV, e, tn, xn, p, q, ER) - b) > 0.0):
            return True
    return False


@njit(error_model="numpy", _nrt=False)
def earliest(system, EV, ER, t, h, x, c1, c2, c3, c4, p, q):
    """th in (0, 1] of the first event of the step, or 2.0 for none.

    The step's polynomial is x + th (c1 + th (c2 + th (c3 + th c4))); ER[0] gets the
    event's time t + th h [s] and ER[1] its row of EV.
    """
    xi = ER[2:2 + x.shape[0]]
    best = 2.0
    for e in range(EV.shape[0]):
        b = EV[e, 2]
        d = EV[e, 3]
        step_point(1.0, x, c1, c2, c3, c4, xi)
        if not (d * (_value(system, EV, e, t, x, p, q, ER) - b) <= 0.0
                and d * (_value(system, EV, e, t + h, xi, p, q, ER) - b) > 0.0):
            continue
        lo = 0.0
        hi = 1.0
        for _ in range(_BISECTIONS):
            mid = 0.5 * (lo + hi)
            step_point(mid, x, c1, c2, c3, c4, xi)
            if d * (_value(system, EV, e, t + mid * h, xi, p, q, ER) - b) > 0.0:
                hi = mid
            else:
                lo = mid
        if hi < best:
            best = hi
            ER[1] = e
    if best <= 1.0:
        ER[0] = t + best * h
    return best


@njit(error_model="numpy", _nrt=False)
def record_event(EV, ER, R, x, x0, stats):
    """Record the event that ended a segment, and any other state event the state
    there has passed too (two lash elements of a symmetric axle close together), in R
    (stats[7] counts them), and watch each in the other direction from now on.

    Returns 0, :data:`~drivetrain.compiled.layout.STOPPED` when the event that ended
    the segment stops the run (its state x is then copied into x0, for the caller),
    or :data:`~drivetrain.compiled.layout.TOO_MANY_EVENTS` when R is full.
    """
    if EV is None:
        return 0
    fired = int(ER[1])
    for e in range(EV.shape[0]):
        if e != fired and (EV[e, 0] != 0.0 or EV[e, 4] != 0.0
                           or EV[e, 3] * (x[int(EV[e, 1])] - EV[e, 2]) <= 0.0):
            continue
        n = int(stats[7])
        if n >= R.shape[0]:
            return TOO_MANY_EVENTS
        R[n, 0] = ER[0]
        R[n, 1] = e
        R[n, 2] = EV[e, 3]
        stats[7] = n + 1
        EV[e, 3] = -EV[e, 3]
    if EV[fired, 4] == 0.0:
        return 0
    for i in range(x.shape[0]):
        x0[i] = x[i]
    return STOPPED
