"""Numba versions of the functions that printed expressions call.

A generated kernel module imports them as ``_sign`` and ``_heaviside``; their
definitions are those of :mod:`drivetrain.compiled.functions`.
"""

from __future__ import annotations

from numba import njit

from drivetrain.compiled import functions

__all__ = ["heaviside", "sign"]

sign = njit(error_model="numpy", _nrt=False)(functions.sign)
heaviside = njit(error_model="numpy", _nrt=False)(functions.heaviside)
