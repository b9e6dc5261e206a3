"""Memory guard: refuse a run whose arrays would not fit, before allocating them.

A time response on a fine grid or over a long time (``dt = 1e-9`` s, ``t_end = 1e6``
s) asks for arrays of tens of gigabytes; allocating them either fails after a long
wait with a traceback or pushes the machine into swapping.  The simulation and
sweep layers estimate what a run will hold (samples x signals x 8 bytes) and call
:func:`check_memory` first.

The limit is the smaller of half the physical memory
(``os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")``) and the memory the
kernel reports as available (``MemAvailable`` in ``/proc/meminfo``, where that file
exists).  The environment variable ``DRIVETRAIN_MEMORY_LIMIT`` replaces it: a size
such as ``8GB``, ``512MiB`` or ``2e9`` (bytes), or ``none`` for no limit.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import NamedTuple

from drivetrain.errors import MemoryLimitError, ParameterError

__all__ = [
    "MEMORY_LIMIT_VARIABLE",
    "MemoryLimit",
    "check_memory",
    "format_bytes",
    "grid_samples",
    "memory_limit",
    "output_times",
    "parse_size",
]

#: Environment variable that sets the limit (a size, or ``none``).
MEMORY_LIMIT_VARIABLE = "DRIVETRAIN_MEMORY_LIMIT"

_UNITS = {
    "": 1,
    "b": 1,
    "kb": 10**3,
    "mb": 10**6,
    "gb": 10**9,
    "tb": 10**12,
    "kib": 2**10,
    "mib": 2**20,
    "gib": 2**30,
    "tib": 2**40,
}
_SIZE = re.compile(r"^\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([a-zA-Z]*)\s*$")
_NO_LIMIT = ("none", "off", "unlimited")


class MemoryLimit(NamedTuple):
    """The limit :func:`check_memory` applies."""

    bytes: float
    """Largest estimate allowed [bytes]; ``inf`` for none."""
    source: str
    """Where the limit comes from, for messages."""


def parse_size(text: str) -> float:
    """Bytes of a size such as ``"8GB"``, ``"512 MiB"``, ``"2e9"``; ``inf`` for ``"none"``.

    Raises
    ------
    ParameterError
        For text that is not a size (the message names the variable).
    """
    if text.strip().lower() in _NO_LIMIT:
        return math.inf
    match = _SIZE.match(text)
    unit = match.group(2).lower() if match else None
    if match is None or unit not in _UNITS:
        raise ParameterError(
            f"{MEMORY_LIMIT_VARIABLE} = {text!r} is not a size; give bytes with an optional "
            "unit (e.g. 8GB, 512MiB, 2e9) or 'none'"
        )
    value = float(match.group(1)) * _UNITS[unit]
    if not value > 0:
        raise ParameterError(f"{MEMORY_LIMIT_VARIABLE} = {text!r} must be a size > 0")
    return value


def format_bytes(n: float) -> str:
    """A size for messages, in decimal units (``"12.0 GB"``)."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{n:.0f} bytes"


def _physical_memory() -> float | None:
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):  # not POSIX
        return None


def _available_memory() -> float | None:
    try:
        text = Path("/proc/meminfo").read_text()
    except OSError:
        return None
    match = re.search(r"^MemAvailable:\s+(\d+)\s*kB", text, re.MULTILINE)
    return float(match.group(1)) * 1024 if match else None


def memory_limit() -> MemoryLimit:
    """The memory a single run may ask for: the environment's setting, else the machine's.

    Returns
    -------
    MemoryLimit
        ``DRIVETRAIN_MEMORY_LIMIT`` if set; else the smaller of half the physical
        memory and the available memory; ``inf`` where neither is known.
    """
    setting = os.environ.get(MEMORY_LIMIT_VARIABLE, "").strip()
    if setting:
        return MemoryLimit(parse_size(setting), f"{MEMORY_LIMIT_VARIABLE}={setting}")
    physical = _physical_memory()
    available = _available_memory()
    candidates = []
    if physical is not None:
        candidates.append((physical / 2, f"half of the {format_bytes(physical)} of memory"))
    if available is not None:
        candidates.append((available, "the memory available now"))
    if not candidates:
        return MemoryLimit(math.inf, "no limit known")
    return MemoryLimit(*min(candidates))


def grid_samples(t_end: float, dt: float) -> int:
    """Points of the output grid ``0, dt, ..., t_end`` (as the simulations build it)."""
    return int(round(t_end / dt)) + 1


def output_times(t_end: float, dt: float, t_last: float | None = None,
                 first: int = 0):
    """Points ``first, ..., n`` of the output grid of every simulation: ``k * dt`` [s],
    the last capped at `t_last` (default `t_end`), so that rounding never puts it
    after the run's end.

    Built in place (no integer temporary); the values are those of
    ``np.arange(n + 1) * dt`` to the last bit.

    Returns
    -------
    numpy.ndarray
    """
    import numpy as np

    t = np.arange(first, grid_samples(t_end, dt), dtype=np.float64)
    t *= dt
    t[-1] = min(t[-1], t_end if t_last is None else t_last)
    return t


def check_memory(nbytes: float, what: str) -> None:
    """Raise :class:`MemoryLimitError` if an estimate is above :func:`memory_limit`.

    Parameters
    ----------
    nbytes : float
        Estimated size of the arrays the run will hold [bytes].
    what : str
        What needs them and how the estimate is made, e.g. ``"the time response
        (5,000,001 samples x 12 signals x 8 bytes)"``; the message starts with it.

    Raises
    ------
    MemoryLimitError
        Naming the estimate, the limit and how to change either.
    """
    limit = memory_limit()
    if nbytes > limit.bytes:
        raise MemoryLimitError(
            f"{what} needs about {format_bytes(nbytes)}, more than the memory limit of "
            f"{format_bytes(limit.bytes)} ({limit.source}); use a larger dt or a shorter "
            f"t_end, or set {MEMORY_LIMIT_VARIABLE} (e.g. 64GB, or none)"
        )
