"""Regime events inside the compiled step loop: a state crossing a boundary.

A model with regimes changes its law where a state crosses a boundary: lash closes
or opens where its twist passes half the width, a damper spring enters another
stage at a breakpoint. The event table ``EV`` (nev, 3) holds, for each event, the
state index j, the boundary b and the watched direction d: the event fires where
d (x_j - b) goes from zero or negative to positive. (So a state left exactly on a
boundary by a restart fires as soon as it moves across, and not when it moves back.)

After every accepted step a method asks :func:`crossings` whether an event fired
between the step's ends; if one did, it computes the step's polynomial and
:func:`earliest` locates the first crossing on it by bisection. The segment then
ends there (status :data:`EVENT`, its time and event in ``ER``), and the driver
(:func:`drivetrain.compiled.integrators.run`) records it and restarts the segment
at that point, watching the event in the other direction. A batch kernel passes
None for the table, and numba compiles it without any of this. (None, not a choice
of functions: a compiled function that is passed a function cannot be cached.)
"""

from __future__ import annotations

from numba import njit

from drivetrain.compiled.layout import TOO_MANY_EVENTS

__all__ = ["EVENT", "crossings", "earliest", "record_event"]

#: Status of a segment that ended at an event (not a failure).
EVENT = 5

# bisection on [0, 1]: 2**-52 of a step is below the resolution of the time
_BISECTIONS = 52


@njit(error_model="numpy", _nrt=False)
def crossings(system, EV, x, xn):
    """True if an event fired between the states x and xn at a step's ends."""
    for e in range(EV.shape[0]):
        j = int(EV[e, 0])
        d = EV[e, 2]
        if d * (x[j] - EV[e, 1]) <= 0.0 and d * (xn[j] - EV[e, 1]) > 0.0:
            return True
    return False


@njit(error_model="numpy", _nrt=False)
def earliest(system, EV, ER, t, h, x, c1, c2, c3, c4):
    """th in (0, 1] of the first event of the step, or 2.0 for none.

    The step's polynomial is x + th (c1 + th (c2 + th (c3 + th c4))); ER[0] gets the
    event's time t + th h [s] and ER[1] its row of EV.
    """
    best = 2.0
    for e in range(EV.shape[0]):
        j = int(EV[e, 0])
        b = EV[e, 1]
        d = EV[e, 2]
        if not (d * (x[j] - b) <= 0.0 and d * (x[j] + c1[j] + c2[j] + c3[j] + c4[j] - b) > 0.0):
            continue
        lo = 0.0
        hi = 1.0
        for _ in range(_BISECTIONS):
            mid = 0.5 * (lo + hi)
            v = x[j] + mid * (c1[j] + mid * (c2[j] + mid * (c3[j] + mid * c4[j])))
            if d * (v - b) > 0.0:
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
def record_event(EV, ER, R, x, stats):
    """Record the event that ended a segment, and any other the state there has passed
    too (two lash elements of a symmetric axle close together), in R (stats[7] counts
    them), and watch each in the other direction from now on.

    Returns 0, or :data:`~drivetrain.compiled.layout.TOO_MANY_EVENTS` when R is full.
    """
    if EV is None:
        return 0
    for e in range(EV.shape[0]):
        j = int(EV[e, 0])
        if e != int(ER[1]) and EV[e, 2] * (x[j] - EV[e, 1]) <= 0.0:
            continue
        n = int(stats[7])
        if n >= R.shape[0]:
            return TOO_MANY_EVENTS
        R[n, 0] = ER[0]
        R[n, 1] = e
        R[n, 2] = EV[e, 2]
        stats[7] = n + 1
        EV[e, 2] = -EV[e, 2]
    return 0
