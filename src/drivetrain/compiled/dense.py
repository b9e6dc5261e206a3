"""States at output points from a step's continuous extension.

Both methods give each step a polynomial in the power basis,
x(t + th*h) = x + th*(c1 + th*(c2 + th*(c3 + th*c4))) for th in [0, 1]:
Dormand-Prince 5(4) its continuous extension of order 4, RODAS4 the cubic Hermite
interpolant of the states and derivatives at both ends of the step (c4 = 0).  Every
output path evaluates it here, so states, outputs and summary figures agree.
"""

from __future__ import annotations

from numba import njit

from drivetrain.compiled.binding import n_states

__all__ = ["CHUNK", "interp_points", "step_point"]

#: Largest block of output points interpolated and evaluated together.
CHUNK = 64


# Inlined (small, and called at every accepted step): the callers' constant counts
# and columns (one point, three columns) then shape the machine code.
@njit(error_model="numpy", inline="always")
def interp_points(system, tout, k, m, r0, t, hinv, x, c1, c2, c3, c4, XT, TH):
    """States at the grid points k, ..., k + m - 1 of a step into columns r0, ... of XT.

    Parameters
    ----------
    system : SystemHandle
    tout : array, shape (nt,)
        Output grid [s].
    k, m : int
        First grid point and number of points.
    r0 : int
        First column of XT written.
    t, hinv : float
        Start of the step [s] and 1 / step size [1/s].
    x, c1, c2, c3, c4 : array, shape (nx,)
        Coefficients of the step's polynomial.
    XT : array, shape (nx, CHUNK)
        States of the points, one column per point (written).
    TH : array, shape (CHUNK,)
        Scratch: th of the points.
    """
    # Loops over the points (not over states) let the compiler vectorise them.
    for r in range(m):
        TH[r] = (tout[k + r] - t) * hinv
    for i in range(n_states(system)):
        d0 = x[i]
        d1 = c1[i]
        d2 = c2[i]
        d3 = c3[i]
        d4 = c4[i]
        for r in range(m):
            th = TH[r]
            XT[i, r0 + r] = d0 + th * (d1 + th * (d2 + th * (d3 + th * d4)))


@njit(error_model="numpy", inline="always")
def step_point(th, x, c1, c2, c3, c4, out):
    """The step's polynomial at th in [0, 1] into out (which may be x itself: each
    entry is read before it is written)."""
    for i in range(x.shape[0]):
        out[i] = x[i] + th * (c1[i] + th * (c2[i] + th * (c3[i] + th * c4[i])))
