"""The starting step of a segment, shared by both methods."""

from __future__ import annotations

import math

from numba import njit

from drivetrain.compiled.binding import n_states, rhs

__all__ = ["UROUND", "initial_step"]

#: Unit roundoff of float64: a step below 10 of them relative to t cannot advance t.
UROUND = 2.220446049250313e-16


@njit(error_model="numpy", _nrt=False)
def initial_step(system, t, x, p, q, f0, hmax, rtol, atol, order, x1, f1, stats):
    """Starting step of Hairer's codes (Vol. I, Sec. II.4) at (t, x) with f0 = f(t, x).

    Returns the step and the step accuracy alone would allow (inf where the
    solution does not move), which the stiffness test of method "auto" uses.  x1
    and f1 are scratch; the evaluation of f there is counted in stats[0].
    """
    nx = n_states(system)
    dnf = 0.0
    dny = 0.0
    for i in range(nx):
        sk = atol + rtol * abs(x[i])
        dnf += (f0[i] / sk) ** 2
        dny += (x[i] / sk) ** 2
    if dnf <= 1e-10 or dny <= 1e-10:
        h = 1e-6
    else:
        h = math.sqrt(dny / dnf) * 0.01
    h = min(h, hmax)
    for i in range(nx):
        x1[i] = x[i] + h * f0[i]
    rhs(system, t + h, x1, p, q, f1)
    stats[0] += 1.0
    der2 = 0.0
    for i in range(nx):
        sk = atol + rtol * abs(x[i])
        der2 += ((f1[i] - f0[i]) / sk) ** 2
    der2 = math.sqrt(der2) / h
    der12 = max(abs(der2), math.sqrt(dnf))
    if der12 <= 1e-15:
        h1 = max(1e-6, h * 1e-3)
        hacc = math.inf
    else:
        h1 = (0.01 / der12) ** (1.0 / order)
        hacc = h1
    if not (hacc == hacc):
        hacc = 0.0
        h1 = 1e-6
    return min(100.0 * h, h1, hmax), hacc
