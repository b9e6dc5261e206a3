"""Functions that printed expressions call (:mod:`drivetrain.compiled.printer`).

A generated kernel module imports them as ``_sign`` and ``_heaviside``.
"""

from __future__ import annotations

from numba import njit

__all__ = ["heaviside", "sign"]


@njit(error_model="numpy", _nrt=False)
def sign(a):
    """sign(a) in {-1, 0, 1}; NaN for NaN (``0.0 * a``)."""
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return -1.0
    return 0.0 * a


@njit(error_model="numpy", _nrt=False)
def heaviside(a, h0):
    """Heaviside step with the value h0 at a == 0 (sympy's ``Heaviside(a, h0)``); NaN for NaN."""
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return 0.0
    if a != a:
        return a
    return h0
