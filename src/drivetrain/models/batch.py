"""Many parameter variants of one model at once: parameter matrices, steady states, A matrices.

Symbolic equations are derived once; each variant is a row of a parameter matrix,
and the numeric A, B (and the steady state) of all rows are evaluated as numpy
arrays, so a sweep never rebuilds or re-derives the model.  The numeric half, which
needs no sympy, is :class:`drivetrain.models.numeric.BatchNumerics`
(:attr:`BatchModel.numerics`); a stored sweep plan holds the same data.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy as sp

from drivetrain.bondgraph.equations import _sparse_jacobian
from drivetrain.errors import ParameterError
from drivetrain.models.model import ENGINE_TORQUE, DrivelineModel
from drivetrain.models.numeric import BatchNumerics, MatrixEntries

__all__ = ["BatchModel"]


def _entries(matrix: sp.Matrix) -> list[tuple[int, int]]:
    """(i, j) of every non-zero entry."""
    return [(i, j) for i in range(matrix.rows) for j in range(matrix.cols) if matrix[i, j] != 0]


def _derive_entries(matrices: list[sp.Matrix], params: list[sp.Symbol]) -> MatrixEntries:
    """The non-zero entries of `matrices` as one lambdified function of `params`.

    One ``lambdify`` of the list of all entries costs about as much as one of a
    single entry (most of its time is fixed), and prints each entry as its own
    expression, so the values are those of one function per entry.  Its source is
    kept so that a later process can run it without linearising and printing again;
    it names every function by its module (``numpy.sqrt``), so that it runs with only
    those modules bound (:class:`~drivetrain.models.numeric.MatrixEntries`).
    """
    from sympy.printing.numpy import NumPyPrinter

    entries = [_entries(m) for m in matrices]
    flat = [m[i, j] for m, ent in zip(matrices, entries, strict=True) for i, j in ent]
    source = None
    if flat:
        printer = NumPyPrinter({"fully_qualified_modules": True, "inline": True})
        source = inspect.getsource(sp.lambdify(params, flat, "numpy", printer=printer))
    return MatrixEntries(entries, [m.shape for m in matrices], source)


def _key(model: DrivelineModel, params: list[sp.Symbol]) -> str:
    """Cache key of the matrix entries of `model`.

    The matrices are functions of the right-hand side, the speed output, the
    states, input and parameter order (and of the code that linearises them, which
    every key covers).
    """
    from drivetrain.cache import entry_key

    return entry_key(
        "matrices",
        sp.srepr(list(model.equations.rhs)),
        sp.srepr(model.outputs["vehicle_speed"]),
        sp.srepr(list(model.states)),
        sp.srepr(ENGINE_TORQUE),
        sp.srepr(params),
    )


@dataclass
class BatchModel:
    """Vectorised numerics of a :class:`DrivelineModel` over parameter variants."""

    model: DrivelineModel

    @cached_property
    def parameters(self) -> list[sp.Symbol]:
        """Parameter symbols, in the order of the parameter matrix's columns."""
        return sorted(self.model.parameter_values, key=lambda s: s.name)

    @cached_property
    def _sources(self) -> dict[str, list[tuple[int, float]]]:
        """dotted name -> [(column, scale)] of the symbols bound to it."""
        index = {s.name: k for k, s in enumerate(self.parameters)}
        out: dict[str, list[tuple[int, float]]] = {}
        for sym, b in self.model.assembly.bindings.items():
            if sym in index:
                out.setdefault(b.dotted, []).append((index[sym], b.scale))
        return out

    @cached_property
    def numerics(self) -> BatchNumerics:
        """The model reduced to plain data: columns, values, bindings, matrix function."""
        base = np.array([self.model.parameter_values[s] for s in self.parameters])
        return BatchNumerics(
            self.model.name,
            [s.name for s in self.parameters],
            base,
            self._sources,
            lambda: self._matrices,
        )

    def parameter_matrix(self, varied: dict[str, np.ndarray]) -> np.ndarray:
        """Rows of parameter values, one per variant.

        See :meth:`drivetrain.models.numeric.BatchNumerics.parameter_matrix` (the
        same, from plain data) for the arguments and the errors.
        """
        return self.numerics.parameter_matrix(varied)

    @cached_property
    def _matrices(self) -> MatrixEntries:
        from drivetrain.cache import discard_entry, load_entry, store_entry

        key = _key(self.model, self.parameters)
        data = load_entry("matrices", key)
        if data is not None:
            try:
                return MatrixEntries.from_data(data)
            except (ValueError, SyntaxError, NameError) as exc:
                discard_entry("matrices", key, str(exc))
        value = self._derive_matrices()
        store_entry("matrices", key, value.data())
        return value

    def _derive_matrices(self) -> MatrixEntries:
        A, B, _, _ = self.model.equations.linearise(inputs=[ENGINE_TORQUE], outputs=[])
        states = set(self.model.states)
        if (A.free_symbols | B.free_symbols) & (states | {ENGINE_TORQUE}):
            raise ParameterError(
                f"model {self.model.name!r} is non-linear; batch evaluation needs a linear model"
            )
        v = self.model.outputs["vehicle_speed"]
        cv = _sparse_jacobian([v], self.model.states)
        # the constant forcing (a grade, a rolling resistance): dx/dt = A x + B T_e + c
        at_rest = {s: 0 for s in self.model.states} | {ENGINE_TORQUE: 0}
        c = sp.Matrix(list(self.model.equations.rhs)).subs(at_rest)
        if c.free_symbols - set(self.parameters):
            raise ParameterError(
                f"model {self.model.name!r} has inputs besides the engine torque; batch "
                "evaluation needs the engine torque as its one input"
            )
        return _derive_entries([A, B, cv, c], self.parameters)

    def state_matrices(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A (nv x n x n) and B (nv x n x 1) for parameter rows ``P``."""
        return self.numerics.state_matrices(P)

    def steady_states(self, P: np.ndarray, vehicle_speed: float | np.ndarray):
        """States (nv x n) and engine torque (nv) of steady motion at the speed [m/s]."""
        return self.numerics.steady_states(P, vehicle_speed)
