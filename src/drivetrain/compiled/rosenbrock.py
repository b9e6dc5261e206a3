"""RODAS4 with the exact Jacobian over one segment, for stiff systems.

The stiffly accurate Rosenbrock method of order 4 with an embedded method of order
3 (coefficients in :mod:`drivetrain.compiled.tableaus`, transformed form), the
step-size control of Hairer and Wanner's RODAS with Gustafsson's predictive
controller, and cubic Hermite interpolation of the states and derivatives at both
ends of each step for the output points.

Work array ``W`` (17, nx): rows 0-16 hold f(t, x), the stages k1..k6, the trial
state, f at the trial state, the new solution, df/dt, f at the new solution,
scratch, the Hermite coefficients (rows 13, 14, 15) and a row of zeros.

References
----------
.. [1] E. Hairer and G. Wanner, *Solving Ordinary Differential Equations II*, 2nd
   ed., Springer (1996), Sec. IV.7.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drivetrain.compiled.binding import has_time, jac, n_states, rhs, tgrad
from drivetrain.compiled.dense import step_point
from drivetrain.compiled.events import EVENT, crossings, earliest
from drivetrain.compiled.linalg import lu_factor, lu_solve
from drivetrain.compiled.output import emit_step
from drivetrain.compiled.steps import UROUND, initial_step
from drivetrain.compiled.tableaus import RODAS4

__all__ = ["hermite", "method_segment", "segment"]

GAMMA = RODAS4["GAMMA"]
C2, C3, C4 = RODAS4["C2"], RODAS4["C3"], RODAS4["C4"]
GI1, GI2, GI3, GI4 = RODAS4["GI1"], RODAS4["GI2"], RODAS4["GI3"], RODAS4["GI4"]
A21 = RODAS4["A21"]
A31, A32 = RODAS4["A31"], RODAS4["A32"]
A41, A42, A43 = RODAS4["A41"], RODAS4["A42"], RODAS4["A43"]
A51, A52, A53, A54 = RODAS4["A51"], RODAS4["A52"], RODAS4["A53"], RODAS4["A54"]
C21 = RODAS4["C21"]
C31, C32 = RODAS4["C31"], RODAS4["C32"]
C41, C42, C43 = RODAS4["C41"], RODAS4["C42"], RODAS4["C43"]
C51, C52, C53, C54 = RODAS4["C51"], RODAS4["C52"], RODAS4["C53"], RODAS4["C54"]
C61, C62, C63 = RODAS4["C61"], RODAS4["C62"], RODAS4["C63"]
C64, C65 = RODAS4["C64"], RODAS4["C65"]

# Step-size control of RODAS [1]: ratio limited to [0.2, 6], with Gustafsson's
# predictive controller after the first accepted step.
SAFE = 0.9
FAC1 = 5.0
FAC2 = 1.0 / 6.0
#: Singular iteration matrices in a row (each halves the step) before giving up.
MAX_SINGULAR = 5
#: Trial steps in a row with a non-finite error before the run gives up.
MAX_NONFINITE = 40


@njit(error_model="numpy", inline="always")
def hermite(system, h, x, xn, f0, f1, hf, e2, e3):
    """The step's cubic Hermite interpolant in the power basis: c1 = hf = h f0, c2 = e2,
    c3 = e3 (c4 = 0)."""
    for i in range(n_states(system)):
        d = xn[i] - x[i]
        g0 = h * f0[i]
        g1 = h * f1[i]
        e2[i] = 3.0 * d - 2.0 * g0 - g1
        e3[i] = g0 + g1 - 2.0 * d
        hf[i] = g0


# Without reference counting: the parts of a step take views of W.
@njit(error_model="numpy", _nrt=False)
def segment(system, a, b, x, p, q, tout, k, last, rtol, atol, hmax, max_steps,
            W, J, M, piv, XT, TH, YM, X, Y, S, SW, AC, flags, t_from, dtmin, stats, EV, ER):
    """Integrate one variant over the segment [a, b] and write its grid points.

    The arguments are those of :func:`drivetrain.compiled.dopri5.segment`, with the
    work array W (17, nx), the Jacobian J, the iteration matrix M (both nx x nx)
    and the pivots piv (nx,).  Returns ``(status, k)``; status 4 is a singular
    iteration matrix.
    """
    nx = n_states(system)
    nt = tout.shape[0]
    # Output times of this segment are < b (b itself belongs to the next one).
    b_below = math.nextafter(b, -math.inf)
    f0 = W[0]
    k1 = W[1]
    k2 = W[2]
    k3 = W[3]
    k4 = W[4]
    k5 = W[5]
    k6 = W[6]
    u = W[7]
    dy = W[8]
    xn = W[9]
    ft = W[10]
    f1 = W[11]
    xs = W[12]
    e2 = W[13]
    e3 = W[14]
    hf = W[15]
    zero = W[16]
    for i in range(nx):
        zero[i] = 0.0
    t = a
    rhs(system, t, x, p, q, f0)
    stats[0] += 1.0
    h, hacc = initial_step(system, t, x, p, q, f0, hmax, rtol, atol, 4.0, xs, f1, stats)
    if not has_time(system):
        for i in range(nx):
            ft[i] = 0.0
    need_jac = True
    reject = False
    naccept = 0
    nsingular = 0
    h_prev = h
    err_prev = 1.0
    nonfinite = 0
    for i in range(nx):
        if not (abs(f0[i]) < math.inf):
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
        if need_jac:
            jac(system, t, x, p, q, J)
            if has_time(system):
                tgrad(system, t, x, p, q, ft)
            stats[1] += 1.0
            need_jac = False
        fac = 1.0 / (h * GAMMA)
        for i in range(nx):
            for j in range(nx):
                M[i, j] = -J[i, j]
            M[i, i] += fac
        if not lu_factor(system, M, piv):
            nsingular += 1
            if nsingular > MAX_SINGULAR:
                stats[5] = t
                return 4, k
            h *= 0.5
            reject = True
            continue
        hc21 = C21 / h
        hc31 = C31 / h
        hc32 = C32 / h
        hc41 = C41 / h
        hc42 = C42 / h
        hc43 = C43 / h
        hc51 = C51 / h
        hc52 = C52 / h
        hc53 = C53 / h
        hc54 = C54 / h
        hc61 = C61 / h
        hc62 = C62 / h
        hc63 = C63 / h
        hc64 = C64 / h
        hc65 = C65 / h
        for i in range(nx):
            k1[i] = f0[i] + h * GI1 * ft[i]
        lu_solve(system, M, piv, k1)
        for i in range(nx):
            u[i] = x[i] + A21 * k1[i]
        rhs(system, t + C2 * h, u, p, q, dy)
        for i in range(nx):
            k2[i] = dy[i] + h * GI2 * ft[i] + hc21 * k1[i]
        lu_solve(system, M, piv, k2)
        for i in range(nx):
            u[i] = x[i] + A31 * k1[i] + A32 * k2[i]
        rhs(system, t + C3 * h, u, p, q, dy)
        for i in range(nx):
            k3[i] = dy[i] + h * GI3 * ft[i] + hc31 * k1[i] + hc32 * k2[i]
        lu_solve(system, M, piv, k3)
        for i in range(nx):
            u[i] = x[i] + A41 * k1[i] + A42 * k2[i] + A43 * k3[i]
        rhs(system, t + C4 * h, u, p, q, dy)
        for i in range(nx):
            k4[i] = (dy[i] + h * GI4 * ft[i] + hc41 * k1[i] + hc42 * k2[i]
                     + hc43 * k3[i])
        lu_solve(system, M, piv, k4)
        tn = b if final else t + h
        for i in range(nx):
            u[i] = (x[i] + A51 * k1[i] + A52 * k2[i] + A53 * k3[i]
                    + A54 * k4[i])
        rhs(system, tn, u, p, q, dy)
        for i in range(nx):
            k5[i] = dy[i] + hc51 * k1[i] + hc52 * k2[i] + hc53 * k3[i] + hc54 * k4[i]
        lu_solve(system, M, piv, k5)
        for i in range(nx):
            u[i] += k5[i]
        rhs(system, tn, u, p, q, dy)
        for i in range(nx):
            k6[i] = (dy[i] + hc61 * k1[i] + hc62 * k2[i] + hc63 * k3[i] + hc64 * k4[i]
                     + hc65 * k5[i])
        lu_solve(system, M, piv, k6)
        stats[0] += 5.0
        err = 0.0
        for i in range(nx):
            xn[i] = u[i] + k6[i]
            sk = atol + rtol * max(abs(x[i]), abs(xn[i]))
            e = k6[i] / sk
            err += e * e
        err = math.sqrt(err / nx)
        if not (err < math.inf):
            err = math.inf
            nonfinite += 1
            if nonfinite > MAX_NONFINITE:
                stats[5] = t
                return 3, k
        else:
            nonfinite = 0
        fac = max(FAC2, min(FAC1, err ** 0.25 / SAFE))
        hnew = h / fac
        if err <= 1.0:
            stats[2] += 1.0
            naccept += 1
            if naccept > 1:
                facgus = (h_prev / h) * (err * err / err_prev) ** 0.25 / SAFE
                facgus = max(FAC2, min(FAC1, facgus))
                fac = max(fac, facgus)
                hnew = h / fac
            h_prev = h
            err_prev = max(1e-2, err)
            rhs(system, tn, xn, p, q, f1)
            stats[0] += 1.0
            tlim = tn if last else min(tn, b_below)
            th = 2.0
            # None in a batch kernel: numba drops the branch, events and all
            if EV is not None:
                if crossings(system, EV, ER, t, x, tn, xn, p, q):
                    hermite(system, h, x, xn, f0, f1, hf, e2, e3)
                    th = earliest(system, EV, ER, t, h, x, hf, e2, e3, zero, p, q)
                    if th <= 1.0:
                        tlim = min(tlim, ER[0])
            if k < nt and tout[k] <= tlim:
                hermite(system, h, x, xn, f0, f1, hf, e2, e3)
                k = emit_step(system, tout, k, tlim, t, 1.0 / h, x, hf, e2, e3, zero, p, q,
                              AC, XT, TH, YM, X, Y, S, SW, flags, t_from, dtmin)
            if th <= 1.0:
                # the state at the event, from the step's polynomial
                step_point(th, x, hf, e2, e3, zero, x)
                return EVENT, k
            for i in range(nx):
                x[i] = xn[i]
                f0[i] = f1[i]
            t = tn
            if final:
                return 0, k
            if hnew > hmax:
                hnew = hmax
            if reject:
                hnew = min(hnew, h)
            reject = False
            need_jac = True
        else:
            if naccept == 0:
                hnew = 0.1 * h
            reject = True
            stats[3] += 1.0
        h = hnew


@njit(error_model="numpy", inline="always")
def method_segment(system, a, b, x, p, q, tout, k, last, rtol, atol, max_steps, W, XT, TH,
                   YM, X, Y, S, SW, AC, flags, t_from, dtmin, stats, EV, ER):
    """:func:`segment` with the arguments every method's segment function takes
    (:mod:`drivetrain.compiled.integrators`), the largest step the segment's length;
    counted in stats[4]. The Jacobian, the iteration matrix and its pivots are the
    segment's own."""
    nx = n_states(system)
    J = np.empty((nx, nx))
    M = np.empty((nx, nx))
    piv = np.empty(nx, np.int64)
    stats[4] += 1.0
    return segment(system, a, b, x, p, q, tout, k, last, rtol, atol, b - a, max_steps, W, J,
                   M, piv, XT, TH, YM, X, Y, S, SW, AC, flags, t_from, dtmin, stats, EV, ER)
