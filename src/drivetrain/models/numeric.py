"""Batch numerics of a linear driveline model from plain data, without sympy.

A sweep needs, for many parameter rows at once, the state matrices A and B, the row
d(vehicle speed)/dx and the steady states.  :class:`drivetrain.models.batch.BatchModel`
derives them symbolically once and reduces them to plain data: the parameter
columns and their values, which dotted parameter writes which column (with which
scale), and the generated module (for numpy arrays) whose constants are the
matrices' entries.  :class:`BatchNumerics` evaluates that data, so a later sweep
process can run from the stored data alone (:mod:`drivetrain.sweep.plan`) without
importing sympy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from drivetrain.compiled.plain import PlainSystem
from drivetrain.errors import ParameterError
from drivetrain.parameters import parameter_info

__all__ = ["BatchNumerics"]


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
    system : PlainSystem or callable
        The generated module for arrays whose constants are the entries of A,
        B, d(vehicle speed)/dx and the constant forcing c, row by row, as functions
        of the columns (:attr:`drivetrain.models.batch.BatchModel.system`), or a
        function without arguments that returns it (called on first use, so that
        checking parameter names needs no matrices).
    """

    def __init__(
        self,
        model_name: str,
        columns: Sequence[str],
        base,
        sources: Mapping[str, Sequence[tuple[int, float]]],
        system,
    ):
        self.model_name = model_name
        self.columns = tuple(columns)
        self.base = np.asarray(base, dtype=float)
        self.sources = {k: tuple((int(c), float(s)) for c, s in v) for k, v in sources.items()}
        self._system = system

    @property
    def system(self):
        """The matrices' generated module (built on first use)."""
        if not isinstance(self._system, PlainSystem):  # the function that builds it
            self._system = self._system()
        return self._system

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
        """A (nv, n, n), B (nv, n, 1), d(vehicle speed)/dx (nv, 1, n) and c (nv, n, 1)
        for parameter rows ``P``: one call of the module for all rows."""
        system = self.system
        nv, n = len(P), system.n_states
        values = system.constants([P[:, k] for k in range(P.shape[1])])
        if len(values) != n * n + 3 * n:
            raise ValueError("not the matrices' module: a constant for each entry is missing")
        M = np.empty((len(values), nv))
        for k, v in enumerate(values):
            M[k] = v  # a column, or a number the same for all rows
        rows = M.T
        shapes = ((n, n), (n, 1), (1, n), (n, 1))
        out, at = [], 0
        for r, c in shapes:
            out.append(rows[:, at:at + r * c].reshape(nv, r, c))
            at += r * c
        return out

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
