"""Numeric linear state-space model ``dx/dt = A x + B u``, ``y = C x + D u``.

References
----------
The driveline chapter, Section 6.5.4, Eqs. (6.50) and (6.51).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from drivetrain.errors import ParameterError
from drivetrain.linear._checks import as_name_tuple, resolve_indices

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = ["StateSpace"]


def _as_matrix(name: str, value: ArrayLike, shape: tuple[int | None, int | None]) -> np.ndarray:
    """Return ``value`` as a read-only float matrix, checking its shape against ``shape``."""
    try:
        matrix = np.array(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ParameterError(
            f"{name} must be a real numeric matrix, got {type(value).__name__} ({error})"
        ) from error
    if matrix.ndim != 2:
        raise ParameterError(f"{name} must be a 2-D matrix, got an array of shape {matrix.shape}")
    expected = tuple("any" if n is None else n for n in shape)
    for actual, wanted in zip(matrix.shape, shape, strict=True):
        if wanted is not None and actual != wanted:
            raise ParameterError(
                f"{name} has shape {matrix.shape}; expected {expected} "
                "(A: n x n, B: n x m, C: r x n, D: r x m)"
            )
    if not np.all(np.isfinite(matrix)):
        raise ParameterError(f"{name} must contain only finite values (no NaN or inf)")
    matrix.setflags(write=False)
    return matrix


def _as_units(units: Sequence[str] | None, count: int, parameter: str) -> tuple[str, ...] | None:
    if units is None:
        return None
    if isinstance(units, str):
        raise ParameterError(f"{parameter} must be a sequence of {count} strings, not a string")
    result = tuple(units)
    if len(result) != count or not all(isinstance(u, str) for u in result):
        raise ParameterError(f"{parameter} must be {count} strings, got {result!r}")
    return result


@dataclass(frozen=True, eq=False, repr=False)
class StateSpace:
    """Continuous-time linear time-invariant system with named signals.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix [1/s for rate states].
    B : array_like, shape (n, m)
        Input matrix.
    C : array_like, shape (r, n)
        Output matrix.
    D : array_like, shape (r, m), optional
        Feed-through matrix; zeros when omitted.
    state_names, input_names, output_names : sequence of str, optional
        Signal names; default ``x0, x1, ...``, ``u0, ...``, ``y0, ...``.
    state_units, input_units, output_units : sequence of str, optional
        SI unit of each signal, e.g. ``"rad/s"``.
    state_components : mapping of str to str, optional
        Name of the driveline component each state belongs to (used by mode-shape
        reports); keys must be state names, states may be left out.
    operating_point : mapping, optional
        Values of states and inputs about which the model was linearised [SI].

    Notes
    -----
    Eqs. (6.50)-(6.51): ``dX/dt = A X + B U`` and ``Y = C X + D U``. The matrices are
    stored as read-only float arrays, so a ``StateSpace`` can be shared safely.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray | None = None
    state_names: tuple[str, ...] | None = None
    input_names: tuple[str, ...] | None = None
    output_names: tuple[str, ...] | None = None
    state_units: tuple[str, ...] | None = None
    input_units: tuple[str, ...] | None = None
    output_units: tuple[str, ...] | None = None
    state_components: Mapping[str, str] | None = field(default=None)
    operating_point: Mapping[str, Any] | None = field(default=None)

    def __post_init__(self) -> None:
        a = _as_matrix("A", self.A, (None, None))
        n = a.shape[0]
        if a.shape[1] != n or n == 0:
            raise ParameterError(f"A must be a non-empty square matrix, got shape {a.shape}")
        b = _as_matrix("B", self.B, (n, None))
        c = _as_matrix("C", self.C, (None, n))
        m, r = b.shape[1], c.shape[0]
        d = _as_matrix("D", np.zeros((r, m)) if self.D is None else self.D, (r, m))
        states = as_name_tuple(self.state_names, n, "x", "state_names")
        components = None
        if self.state_components is not None:
            components = dict(self.state_components)
            unknown = sorted(set(components) - set(states))
            if unknown:
                raise ParameterError(
                    f"state_components names unknown states {unknown!r}; states are {states!r}"
                )
            bad = {k: v for k, v in components.items() if not isinstance(v, str)}
            if bad:
                raise ParameterError(f"state_components values must be strings, got {bad!r}")
            components = MappingProxyType(components)
        operating = None
        if self.operating_point is not None:
            operating = MappingProxyType(dict(self.operating_point))
        values = {
            "A": a,
            "B": b,
            "C": c,
            "D": d,
            "state_names": states,
            "input_names": as_name_tuple(self.input_names, m, "u", "input_names"),
            "output_names": as_name_tuple(self.output_names, r, "y", "output_names"),
            "state_units": _as_units(self.state_units, n, "state_units"),
            "input_units": _as_units(self.input_units, m, "input_units"),
            "output_units": _as_units(self.output_units, r, "output_units"),
            "state_components": components,
            "operating_point": operating,
        }
        for key, value in values.items():
            object.__setattr__(self, key, value)

    # ------------------------------------------------------------------ sizes
    @property
    def n_states(self) -> int:
        """Number of states ``n``."""
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        """Number of inputs ``m``."""
        return self.B.shape[1]

    @property
    def n_outputs(self) -> int:
        """Number of outputs ``r``."""
        return self.C.shape[0]

    # -------------------------------------------------------------- selection
    def select(
        self,
        inputs: str | int | Sequence[str | int] | None = None,
        outputs: str | int | Sequence[str | int] | None = None,
    ) -> StateSpace:
        """Return the subsystem from some inputs to some outputs.

        Parameters
        ----------
        inputs, outputs : name, index or sequence of them, optional
            Signals to keep, in the order given; all when omitted.

        Returns
        -------
        StateSpace
            Same states (and ``A``), the chosen columns of ``B``/``D`` and rows of ``C``/``D``.
        """
        cols = (
            list(range(self.n_inputs))
            if inputs is None
            else resolve_indices(inputs, self.input_names, "input")
        )
        rows = (
            list(range(self.n_outputs))
            if outputs is None
            else resolve_indices(outputs, self.output_names, "output")
        )
        return StateSpace(
            A=self.A,
            B=self.B[:, cols],
            C=self.C[rows, :],
            D=self.D[np.ix_(rows, cols)],
            state_names=self.state_names,
            input_names=tuple(self.input_names[i] for i in cols),
            output_names=tuple(self.output_names[i] for i in rows),
            state_units=self.state_units,
            input_units=None
            if self.input_units is None
            else tuple(self.input_units[i] for i in cols),
            output_units=None
            if self.output_units is None
            else tuple(self.output_units[i] for i in rows),
            state_components=self.state_components,
            operating_point=self.operating_point,
        )

    def in_energy_coordinates(self, weights: ArrayLike) -> StateSpace:
        """The same system in states z = sqrt(w) x, whose stored energy is sum(z**2).

        Parameters
        ----------
        weights : array_like, shape (n,)
            Energy weight w_i > 0 of each state, stored energy sum(w_i x_i**2)
            [J per squared state unit].

        Returns
        -------
        StateSpace
            A' = S A S^-1, B' = S B, C' = C S^-1 with S = diag(sqrt(w)); the states
            keep their names, their unit is sqrt(J) (no SI unit given). The fair basis
            for comparing mode shapes, whose states have mixed units otherwise.
        """
        w = np.asarray(weights, dtype=float)
        if w.shape != (self.n_states,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise ParameterError(
                f"weights must be {self.n_states} finite numbers > 0; got {weights!r}")
        scale = np.sqrt(w)
        return replace(
            self,
            A=(scale[:, None] * self.A) / scale[None, :],
            B=scale[:, None] * self.B,
            C=self.C / scale[None, :],
            state_units=None,
        )

    # ------------------------------------------------------- python-control
    def to_control(self) -> Any:
        """Return an equivalent ``control.StateSpace`` (python-control) with the signal names.

        Raises
        ------
        ImportError
            If python-control is not installed (``pip install "drivetrain[control]"``).
        """
        control = _import_control("StateSpace.to_control()")
        return control.ss(
            np.array(self.A),
            np.array(self.B),
            np.array(self.C),
            np.array(self.D),
            states=list(self.state_names),
            inputs=list(self.input_names),
            outputs=list(self.output_names),
        )

    @classmethod
    def from_control(
        cls,
        sys: Any,
        *,
        state_names: Sequence[str] | None = None,
        input_names: Sequence[str] | None = None,
        output_names: Sequence[str] | None = None,
        **metadata: Any,
    ) -> StateSpace:
        """Build a ``StateSpace`` from a continuous-time python-control system.

        Parameters
        ----------
        sys : control.StateSpace or control.TransferFunction
            Continuous-time system (``dt == 0``); a transfer function is realised first.
        state_names, input_names, output_names : sequence of str, optional
            Override the system's own signal labels.
        **metadata
            Passed on to the constructor (``state_units``, ``state_components``, ...).
        """
        control = _import_control("StateSpace.from_control()")
        if not isinstance(sys, control.StateSpace):
            if not isinstance(sys, control.LTI):
                raise ParameterError(
                    f"sys must be a python-control StateSpace or TransferFunction, "
                    f"got {type(sys).__name__}"
                )
            sys = control.ss(sys)
        if sys.dt not in (0, None):
            raise ParameterError(
                f"sys must be continuous-time (dt = 0), got dt = {sys.dt!r}; "
                "convert it with control.d2c first"
            )
        labels = {
            "state_names": state_names or getattr(sys, "state_labels", None),
            "input_names": input_names or getattr(sys, "input_labels", None),
            "output_names": output_names or getattr(sys, "output_labels", None),
        }
        return cls(A=sys.A, B=sys.B, C=sys.C, D=sys.D, **labels, **metadata)

    # ----------------------------------------------------------- reporting
    def to_dataframe(self) -> pd.DataFrame:
        """Return the system matrix ``[[A, B], [C, D]]`` as one labelled table.

        Rows are indexed by ``("state", name)`` then ``("output", name)``; columns by
        ``("state", name)`` then ``("input", name)``, so ``df.loc["state", "state"]`` is
        ``A``, ``df.loc["state", "input"]`` is ``B``, and so on.
        """
        import pandas as pd

        block = np.block([[self.A, self.B], [self.C, self.D]])
        index = pd.MultiIndex.from_tuples(
            [("state", s) for s in self.state_names] + [("output", y) for y in self.output_names],
            names=["block", "row"],
        )
        columns = pd.MultiIndex.from_tuples(
            [("state", s) for s in self.state_names] + [("input", u) for u in self.input_names],
            names=["block", "column"],
        )
        return pd.DataFrame(block, index=index, columns=columns)

    matrices_dataframe = to_dataframe

    def __repr__(self) -> str:
        return (
            f"StateSpace(n_states={self.n_states}, n_inputs={self.n_inputs}, "
            f"n_outputs={self.n_outputs}, states={self.state_names!r}, "
            f"inputs={self.input_names!r}, outputs={self.output_names!r})"
        )

    def __str__(self) -> str:
        return f"{self!r}\n{self.to_dataframe().to_string()}"


def _import_control(what: str) -> Any:
    try:
        import control
    except ImportError as error:  # pragma: no cover - control is a dev dependency
        raise ImportError(
            f"{what} needs the python-control package; install it with "
            '`pip install "drivetrain[control]"` (or `pip install control`)'
        ) from error
    return control
