"""Batch numerics of a linear driveline model from plain data, without sympy.

A sweep needs, for many parameter rows at once, the state matrices A and B, the row
d(vehicle speed)/dx and the steady states.  :class:`drivetrain.models.batch.BatchModel`
derives them symbolically once and reduces them to plain data: the parameter
columns and their values, which dotted parameter writes which column (with which
scale), and the source of one generated numpy function of every non-zero matrix
entry.  :class:`BatchNumerics` evaluates that data, so a later sweep process can run
from the stored data alone (:mod:`drivetrain.sweep.plan`) without importing sympy.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from drivetrain.errors import ParameterError
from drivetrain.parameters import parameter_info

__all__ = ["BatchNumerics", "MatrixEntries"]


#: The modules the printed entries name their functions by (``numpy.sqrt``,
#: ``functools.reduce`` of a Min or Max).
_NAMESPACE = {"numpy": np, "functools": functools}


def _compile(source: str):
    """The function of a source printed by :func:`drivetrain.models.batch._derive_entries`."""
    namespace = dict(_NAMESPACE)
    exec(compile(source, "<drivetrain-batch>", "exec"), namespace)  # noqa: S102
    return namespace["_lambdifygenerated"]


class MatrixEntries:
    """Non-zero entries of several matrices, evaluated by one generated function.

    Parameters
    ----------
    entries : list of list of (int, int)
        (row, column) of the non-zero entries of each matrix, in the order of the
        function's results.
    shapes : list of (int, int)
        Shape of each matrix.
    source : str or None
        Source of a ``lambdify(params, [entries...], "numpy")`` function of the
        parameter columns, its functions named by their modules (``numpy.sqrt``);
        None when every matrix is zero.
    """

    def __init__(self, entries, shapes, source: str | None):
        self.entries = entries
        self.shapes = shapes
        self.source = source
        self._f = None
        if source is not None:
            self._f = _compile(source)

    def data(self) -> dict:
        """Plain data (lists, ints, a string) that :meth:`from_data` turns back into the object."""
        return {
            "entries": [[[int(i), int(j)] for i, j in ent] for ent in self.entries],
            "shapes": [[int(r), int(c)] for r, c in self.shapes],
            "source": self.source,
        }

    @classmethod
    def from_data(cls, data) -> MatrixEntries:
        """The object of :meth:`data`.

        Raises
        ------
        ValueError
            If `data` is not what :meth:`data` returns (a damaged cache entry).
        """
        try:
            entries = [[(int(i), int(j)) for i, j in ent] for ent in data["entries"]]
            shapes = [(int(r), int(c)) for r, c in data["shapes"]]
            source = data["source"]
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"not matrix entries: {exc}") from exc
        ok = len(entries) == len(shapes) and all(
            0 <= i < r and 0 <= j < c
            for ent, (r, c) in zip(entries, shapes, strict=False)
            for i, j in ent
        )
        if not ok or not (source is None or isinstance(source, str)):
            raise ValueError("not matrix entries: inconsistent entries, shapes or source")
        return cls(entries, shapes, source)

    def fill(self, columns, nv: int) -> list[np.ndarray]:
        """The matrices (nv, rows, cols) for parameter columns."""
        values = iter(self._f(*columns) if self._f is not None else ())
        out = []
        for entries, shape in zip(self.entries, self.shapes, strict=True):
            M = np.zeros((nv, *shape))
            for i, j in entries:
                M[:, i, j] = next(values)
            out.append(M)
        return out


class BatchNumerics:
    """Parameter matrices, state matrices and steady states of many variants of one model.

    Parameters
    ----------
    model_name : str
        Name of the model (for messages).
    columns : sequence of str
        Names of the parameter columns (the model's parameter symbols).
    base : array_like
        Value [SI] of each column for the model's own parameter set.
    sources : mapping of str to sequence of (int, float)
        Dotted parameter name -> the (column, scale) it writes: column = scale * value.
    matrices : MatrixEntries or callable
        A, B, d(vehicle speed)/dx and the constant forcing c as functions of the
        columns, or a function without arguments that returns them (called on first
        use, so that checking parameter names needs no matrices).
    """

    def __init__(
        self,
        model_name: str,
        columns: Sequence[str],
        base,
        sources: Mapping[str, Sequence[tuple[int, float]]],
        matrices: MatrixEntries | Callable[[], MatrixEntries],
    ):
        self.model_name = model_name
        self.columns = tuple(columns)
        self.base = np.asarray(base, dtype=float)
        self.sources = {k: tuple((int(c), float(s)) for c, s in v) for k, v in sources.items()}
        self._matrices = matrices

    @property
    def matrices(self) -> MatrixEntries:
        """The matrix entries (built on first use)."""
        if not isinstance(self._matrices, MatrixEntries):
            self._matrices = self._matrices()
        return self._matrices

    def parameter_matrix(self, varied: dict[str, np.ndarray]) -> np.ndarray:
        """Rows of parameter values, one per variant.

        Parameters
        ----------
        varied : dict
            Dotted parameter name -> array of values (all the same length).

        Raises
        ------
        ParameterError
            For an unknown name, a parameter this model does not use linearly
            (e.g. the gear ratios list or derived road loads), or a value that
            physics forbids.
        """
        lengths = {len(np.atleast_1d(v)) for v in varied.values()}
        if len(lengths) > 1:
            raise ParameterError(f"varied parameters have different lengths: {sorted(lengths)}")
        nv = lengths.pop() if lengths else 1
        P = np.tile(self.base, (nv, 1))
        for dotted, values in varied.items():
            info = parameter_info(dotted)
            values = np.asarray(values, dtype=float).reshape(-1)
            if not np.all(np.isfinite(values)):
                raise ParameterError(f"{dotted}: every value must be finite")
            bound = info.bound.name
            if bound == "POSITIVE" and np.any(values <= 0):
                raise ParameterError(
                    f"{dotted} = {values[values <= 0][0]} is not allowed: {info.requirement()}"
                )
            if bound == "NON_NEGATIVE" and np.any(values < 0):
                raise ParameterError(
                    f"{dotted} = {values[values < 0][0]} is not allowed: {info.requirement()}"
                )
            targets = self.sources.get(dotted)
            if not targets:
                raise ParameterError(
                    f"{dotted} cannot be varied in model {self.model_name!r}: it is not a "
                    "parameter of its equations (or it changes the model's structure); "
                    f"variable here: {', '.join(sorted(self.sources))}"
                )
            for col, scale in targets:
                P[:, col] = scale * values
        return P

    def _fill(self, P: np.ndarray) -> list[np.ndarray]:
        """A, B, d(vehicle speed)/dx and c for parameter rows ``P``."""
        return self.matrices.fill([P[:, k] for k in range(P.shape[1])], len(P))

    def state_matrices(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A (nv x n x n) and B (nv x n x 1) for parameter rows ``P``."""
        A, B, _, _ = self._fill(P)
        return A, B

    def steady_states(self, P: np.ndarray, vehicle_speed: float | np.ndarray):
        """States (nv x n) and engine torque (nv) of steady motion at the speed [m/s].

        Notes
        -----
        Steady motion: A x + B T_e + c = 0 (c: the constant forcing, a grade or a
        rolling resistance) with the vehicle speed c_v x = v fixed, one linear system
        of n + 1 unknowns (x, T_e) per variant.
        """
        A, B, cv, c = self._fill(P)
        nv, n = len(P), A.shape[1]
        M = np.zeros((nv, n + 1, n + 1))
        M[:, :n, :n] = A
        M[:, :n, n:] = B
        M[:, n:, :n] = cv
        rhs = np.zeros((nv, n + 1))
        rhs[:, :n] = -c[:, :, 0]
        rhs[:, n] = vehicle_speed
        z = np.linalg.solve(M, rhs[..., None])[..., 0]
        return z[:, :n], z[:, n]
