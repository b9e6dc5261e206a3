"""A system's generated functions as plain Python, for scipy's integrators.

The same generator that writes a numba kernel module writes, with
``compiled=False``, a module of the system's own functions only: the derived
parameters of a segment, the right-hand side, its exact Jacobian, the outputs
at a block of grid points and the system's parameter-only constants
(:mod:`drivetrain.compiled.codegen`).  It imports
neither numba nor sympy, so a process that loads it from the cache starts in a
few milliseconds and never compiles anything; a state vector of a few entries
costs a few microseconds per right-hand side in plain Python, less than numpy's
overhead per call would.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from drivetrain.cache import load_kernel_module

__all__ = ["PlainSystem", "plain_system"]


class PlainSystem:
    """The generated functions of one ODE system as plain Python.

    Create with :func:`plain_system` (from equations) or :meth:`from_source`.

    Attributes
    ----------
    state_names, param_names, output_names : tuple of str
        Names in vector order.
    source : str
        Generated module source.
    """

    def __init__(self, module, state_names, param_names, output_names, source: str):
        self._m = module
        self.state_names = tuple(state_names)
        self.param_names = tuple(param_names)
        self.output_names = tuple(output_names)
        self.source = source
        self.module_path = Path(module.__file__)
        if (module.NX, module.NP, module.NOUT) != (
            len(self.state_names), len(self.param_names), len(self.output_names)
        ):
            raise ValueError("the generated module does not match the names given with it")

    @classmethod
    def from_source(cls, source: str, state_names, param_names, output_names) -> PlainSystem:
        """The system of a module source stored before (imported through the cache)."""
        return cls(load_kernel_module(source), state_names, param_names, output_names, source)

    @property
    def n_states(self) -> int:
        """Number of states."""
        return len(self.state_names)

    @property
    def n_constants(self) -> int:
        """Number of the system's parameter-only expressions (:meth:`constants`)."""
        return self._m.NCONST

    def derived(self, p: Sequence[float]) -> list[float]:
        """The derived parameters q of a parameter vector (once per segment)."""
        q = [0.0] * self._m.NQ
        self._m.derive(p, q)
        return q

    def rhs(self, t: float, x: Sequence[float], p, q) -> list[float]:
        """dx/dt at time `t` [s] and state `x`, for parameters `p` and their `q`.

        Raises ``ValueError`` (a logarithm or fractional power of a negative number)
        or ``ZeroDivisionError`` where the expressions are not defined.
        """
        dx = [0.0] * self._m.NX
        self._m._rhs(t, x, p, q, dx)
        return dx

    def jac(self, t: float, x: Sequence[float], p, q) -> np.ndarray:
        """The exact Jacobian df/dx (n x n)."""
        J = np.zeros((self._m.NX, self._m.NX))
        self._m._jac(t, x, p, q, J)
        return J

    def constants(self, p: Sequence[float]) -> list[float]:
        """The system's parameter-only expressions at parameters `p` (see :func:`plain_system`;
        in a module for arrays, a column or a number each for parameter columns `p`)."""
        c = [0.0] * self._m.NCONST
        self._m._constants(p, c)
        return c

    def outputs(self, times: np.ndarray, X: np.ndarray, p, q) -> np.ndarray:
        """Every output at the `times` [s] (m) and states `X` (n x m): an m x n_out array."""
        times = np.asarray(times, dtype=float).reshape(-1)
        X = np.asarray(X, dtype=float).reshape(self._m.NX, len(times))
        Y = [[0.0] * self._m.NOUT for _ in range(len(times))]
        self._m._outputs_block(times.tolist(), 0, X.tolist(), len(times), p, q, Y)
        return np.array(Y, dtype=float).reshape(len(times), self._m.NOUT)


def plain_system(
    states: Sequence, params: Sequence, rhs: Sequence, outputs: Mapping, time=None,
    constants: Sequence = (), *, inputs: Sequence = (), arrays: bool = False,
) -> PlainSystem:
    """Generate (or read from the cache) the plain-Python functions of an ODE system.

    The arguments are those of :func:`drivetrain.compiled.compile_system` (sympy
    symbols and expressions), without monitors; `constants` are expressions of the
    parameters only, evaluated by :meth:`PlainSystem.constants`; `inputs` are
    symbols the caller sets at every call (``u``, after the states in every
    signature).  With `arrays`, the functions take numpy arrays: a parameter may be
    a column of many variants' values, and :meth:`PlainSystem.constants` then gives
    a column (or a number) per constant (a sweep's matrices,
    :class:`drivetrain.models.batch.BatchModel`).  Such a module has no Jacobian.
    """
    from drivetrain.compiled.system import _cached_source, symbolic_system

    symbolic, names = symbolic_system(states, params, rhs, outputs, time,
                                      constants=constants, inputs=inputs)
    source = _cached_source(symbolic, compiled=False, jacobian=not arrays, arrays=arrays)
    return PlainSystem.from_source(source, *names[:3])
