"""Small dense linear algebra of the Rosenbrock method and the stiffness test.

The matrices are nx x nx with nx the system's number of states (a literal in the
compiled code); nothing allocates.
"""

from __future__ import annotations

import math

from numba import njit

from drivetrain.compiled.binding import n_states

__all__ = ["lu_factor", "lu_solve", "spectral_radius"]


@njit(error_model="numpy", _nrt=False)
def lu_factor(system, M, piv):
    """Gaussian elimination with partial pivoting in place (P M = L U).

    Returns False when a pivot is zero or not finite.
    """
    nx = n_states(system)
    for c in range(nx):
        imax = c
        vmax = abs(M[c, c])
        for i in range(c + 1, nx):
            if abs(M[i, c]) > vmax:
                vmax = abs(M[i, c])
                imax = i
        piv[c] = imax
        if not (vmax > 0.0) or vmax == math.inf:
            return False
        if imax != c:
            for j in range(nx):
                tmp = M[c, j]
                M[c, j] = M[imax, j]
                M[imax, j] = tmp
        inv = 1.0 / M[c, c]
        for i in range(c + 1, nx):
            f = M[i, c] * inv
            M[i, c] = f
            if f != 0.0:
                for j in range(c + 1, nx):
                    M[i, j] -= f * M[c, j]
    return True


@njit(error_model="numpy", _nrt=False)
def lu_solve(system, M, piv, v):
    """Solve M y = v in place (v becomes y) with the factors of :func:`lu_factor`."""
    nx = n_states(system)
    for c in range(nx):
        ip = piv[c]
        if ip != c:
            tmp = v[c]
            v[c] = v[ip]
            v[ip] = tmp
    for i in range(nx):
        s = v[i]
        for j in range(i):
            s -= M[i, j] * v[j]
        v[i] = s
    for i in range(nx - 1, -1, -1):
        s = v[i]
        for j in range(i + 1, nx):
            s -= M[i, j] * v[j]
        v[i] = s / M[i, i]


@njit(error_model="numpy", _nrt=False)
def spectral_radius(system, J, B, C):
    """Upper bound of the spectral radius of J, ||J^64||_F^(1/64) (Gelfand's formula).

    Six squarings with rescaling, no eigenvalue routine; B and C are scratch.
    """
    nx = n_states(system)
    n0 = 0.0
    for i in range(nx):
        for j in range(nx):
            n0 += J[i, j] * J[i, j]
    n0 = math.sqrt(n0)
    if not (n0 > 0.0) or n0 == math.inf:
        return n0
    for i in range(nx):
        for j in range(nx):
            B[i, j] = J[i, j] / n0
    logc = 0.0
    for _ in range(6):
        s = 0.0
        for i in range(nx):
            for j in range(nx):
                acc = 0.0
                for m in range(nx):
                    acc += B[i, m] * B[m, j]
                C[i, j] = acc
                s += acc * acc
        s = math.sqrt(s)
        if not (s > 0.0):
            return 0.0
        logc = 2.0 * logc + math.log(s)
        for i in range(nx):
            for j in range(nx):
                B[i, j] = C[i, j] / s
    return n0 * math.exp(logc / 64.0)
