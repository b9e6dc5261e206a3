"""Functions that printed expressions call, as plain Python.

Generated modules call them as ``_sign`` and ``_heaviside``: a plain-Python module
(:func:`drivetrain.compiled.codegen.generate_source` with ``compiled=False``)
imports them from here, a kernel module their numba versions
(:mod:`drivetrain.compiled.special`), compiled from these definitions.
"""

from __future__ import annotations

__all__ = ["heaviside", "sign"]


def sign(a):
    """sign(a) in {-1, 0, 1}; NaN for NaN (``0.0 * a``)."""
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return -1.0
    return 0.0 * a


def heaviside(a, h0):
    """Heaviside step with the value h0 at a == 0 (sympy's ``Heaviside(a, h0)``); NaN for NaN."""
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return 0.0
    if a != a:
        return a
    return h0
