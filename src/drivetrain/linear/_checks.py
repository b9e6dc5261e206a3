"""Validation helpers shared by the linear-analysis modules."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from drivetrain.errors import ParameterError

__all__ = [
    "as_frequency_grid",
    "as_increasing_vector",
    "as_name_tuple",
    "resolve_indices",
]


def as_name_tuple(
    names: Sequence[str] | None, count: int, prefix: str, parameter: str
) -> tuple[str, ...]:
    """Return ``names`` as a tuple of ``count`` distinct strings (default ``prefix0..``)."""
    if names is None:
        return tuple(f"{prefix}{i}" for i in range(count))
    if isinstance(names, str):
        raise ParameterError(
            f"{parameter} must be a sequence of {count} strings, got the single string "
            f"{names!r}; wrap it in a tuple"
        )
    result = tuple(names)
    if len(result) != count:
        raise ParameterError(
            f"{parameter} must have {count} entries (one per column/row), got {len(result)}: "
            f"{result!r}"
        )
    for name in result:
        if not isinstance(name, str) or not name:
            raise ParameterError(f"{parameter} entries must be non-empty strings, got {name!r}")
    if len(set(result)) != len(result):
        duplicates = sorted({n for n in result if result.count(n) > 1})
        raise ParameterError(f"{parameter} must be unique; repeated: {duplicates!r}")
    return result


def resolve_indices(
    selection: str | int | Sequence[str | int], names: tuple[str, ...], kind: str
) -> list[int]:
    """Turn names or integer positions into a list of positions in ``names``."""
    items = [selection] if isinstance(selection, str | int | np.integer) else list(selection)
    indices: list[int] = []
    for item in items:
        if isinstance(item, str):
            if item not in names:
                raise ParameterError(f"unknown {kind} {item!r}; available: {list(names)!r}")
            indices.append(names.index(item))
        elif isinstance(item, int | np.integer) and not isinstance(item, bool):
            if not -len(names) <= int(item) < len(names):
                raise ParameterError(
                    f"{kind} index {int(item)} is out of range for {len(names)} {kind}s"
                )
            indices.append(int(item) % len(names))
        else:
            raise ParameterError(f"{kind} must be given by name or integer index, got {item!r}")
    return indices


def as_increasing_vector(values: object, parameter: str, unit: str) -> np.ndarray:
    """Return a finite, non-negative, strictly increasing float vector."""
    array = np.array(values, dtype=float)  # a copy: results may freeze it
    if array.ndim == 0:
        array = array.reshape(1)
    if array.ndim != 1 or array.size == 0:
        raise ParameterError(
            f"{parameter} must be a non-empty 1-D array [{unit}], got shape {array.shape}"
        )
    if not np.all(np.isfinite(array)) or np.any(array < 0.0):
        raise ParameterError(f"{parameter} must be finite and >= 0 [{unit}]")
    if array.size > 1 and np.any(np.diff(array) <= 0.0):
        raise ParameterError(f"{parameter} must be strictly increasing [{unit}]")
    return array


def as_frequency_grid(
    omega: object | None, hz: object | None, default: Callable[[], np.ndarray]
) -> np.ndarray:
    """Resolve the ``omega`` [rad/s] / ``hz`` [Hz] pair of arguments into rad/s."""
    if omega is not None and hz is not None:
        raise ParameterError("give the frequencies either as omega [rad/s] or as hz [Hz], not both")
    if hz is not None:
        return 2.0 * np.pi * as_increasing_vector(hz, "hz", "Hz")
    if omega is not None:
        return as_increasing_vector(omega, "omega", "rad/s")
    return default()
