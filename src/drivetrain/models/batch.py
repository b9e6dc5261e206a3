"""Many parameter variants of one model at once: parameter matrices, steady states, A matrices.

Symbolic equations are derived once; each variant is a row of a parameter matrix,
and the numeric A, B (and the steady state) of all rows are evaluated as numpy
arrays, so a sweep never rebuilds or re-derives the model.  The matrices are the
parameter-only constants of one module of the code generator that writes every
numeric system (:func:`drivetrain.compiled.plain.plain_system` for arrays: one call
evaluates all rows).  The numeric half, which needs no sympy, is
:class:`drivetrain.models.numeric.BatchNumerics` (:attr:`BatchModel.numerics`); a
stored sweep plan holds the same data.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy as sp

from drivetrain.bondgraph.equations import _sparse_jacobian
from drivetrain.errors import ParameterError
from drivetrain.models.model import ENGINE_TORQUE, DrivelineModel
from drivetrain.models.numeric import BatchNumerics

__all__ = ["BatchModel"]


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
        """The model reduced to plain data: columns, values, bindings, the matrices' module."""
        base = np.array([self.model.parameter_values[s] for s in self.parameters])
        return BatchNumerics(
            self.model.name,
            [s.name for s in self.parameters],
            base,
            self._sources,
            lambda: self.system,
        )

    def parameter_matrix(self, varied: dict[str, np.ndarray]) -> np.ndarray:
        """Rows of parameter values, one per variant.

        See :meth:`drivetrain.models.numeric.BatchNumerics.parameter_matrix` (the
        same, from plain data) for the arguments and the errors.
        """
        return self.numerics.parameter_matrix(varied)

    @cached_property
    def system(self):
        """The generated module of the matrices
        (:class:`~drivetrain.compiled.plain.PlainSystem` for arrays).

        Its constants are the entries of A, B, d(vehicle speed)/dx and the constant
        forcing c, row by row (read back in that order by
        :class:`BatchNumerics`), as functions of
        the parameter columns; its right-hand side and output are the model's, with
        the engine torque as input.  Generated once per structure (the code
        generator's cache of sources).
        """
        from drivetrain.compiled.plain import plain_system

        model = self.model
        rhs = sp.Matrix(list(model.equations.rhs))
        A, B, _, _ = model.equations.linearise(inputs=[ENGINE_TORQUE], outputs=[])
        states = set(model.states)
        if (A.free_symbols | B.free_symbols) & (states | {ENGINE_TORQUE}):
            raise ParameterError(
                f"model {model.name!r} is non-linear; batch evaluation needs a linear model"
            )
        v = model.outputs["vehicle_speed"]
        cv = _sparse_jacobian([v], model.states)
        # the constant forcing (a grade, a rolling resistance): dx/dt = A x + B T_e + c
        c = rhs.xreplace({s: sp.S.Zero for s in model.states} | {ENGINE_TORQUE: sp.S.Zero})
        if c.free_symbols - set(self.parameters):
            raise ParameterError(
                f"model {model.name!r} has inputs besides the engine torque; batch "
                "evaluation needs the engine torque as its one input"
            )
        entries = [*A, *B, *cv, *c]
        return plain_system(model.states, self.parameters, list(rhs), {"vehicle_speed": v},
                            constants=entries, inputs=[ENGINE_TORQUE], arrays=True)

    def state_matrices(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A (nv x n x n) and B (nv x n x 1) for parameter rows ``P``."""
        return self.numerics.state_matrices(P)

    def steady_states(self, P: np.ndarray, vehicle_speed: float | np.ndarray):
        """States (nv x n) and engine torque (nv) of steady motion at the speed [m/s]."""
        return self.numerics.steady_states(P, vehicle_speed)
