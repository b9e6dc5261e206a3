"""The sweeps' response figures computed by hand from a run's outputs, for the tests."""

from __future__ import annotations

import numpy as np

__all__ = ["first_cycle"]


def first_cycle(t, a, t_from):
    """First local maximum of `a` at t >= t_from minus the first local minimum after it
    (the first point has no neighbour before it, so it is neither)."""
    i = max(int(np.nonzero(t >= t_from)[0][0]), 1)
    while not (a[i - 1] < a[i] >= a[i + 1]):
        i += 1
    j = i + 1
    while not (a[j - 1] > a[j] <= a[j + 1]):
        j += 1
    return a[i] - a[j]
