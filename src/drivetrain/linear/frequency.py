"""Frequency response ``H(jw) = C (jw I - A)^-1 B + D`` of a state-space model.

The response at all frequencies is computed in one batched operation. When the
eigenvector matrix ``V`` of ``A`` is well conditioned the modal form

    H(jw) = (C V) diag(1 / (jw - lambda_i)) (V^-1 B) + D

costs a few multiplications per frequency; otherwise (defective or nearly defective
``A``, where ``V^-1`` amplifies round-off by ``cond(V)``) the stacked linear systems
``(jw I - A) X = B`` are solved with one call to ``numpy.linalg.solve``.

References
----------
The driveline chapter, Section 6.5.4 (Bode diagrams of Example 6.5.5, Figure 6.40).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from enum import StrEnum
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from drivetrain.errors import ParameterError, SimulationError
from drivetrain.io import write_text
from drivetrain.linear._checks import as_frequency_grid, resolve_indices
from drivetrain.linear.statespace import StateSpace

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = [
    "MODAL_CONDITION_LIMIT",
    "FrequencyResult",
    "ResponseMethod",
    "default_frequency_grid",
    "frequency_response",
]

#: Largest ``cond(V)`` for which the modal (eigenvector) formula is trusted; the
#: relative error of that path grows like ``cond(V) * machine epsilon``.
MODAL_CONDITION_LIMIT = 1e8


class ResponseMethod(StrEnum):
    """How :func:`frequency_response` evaluates ``H(jw)``."""

    AUTO = "auto"  #: modal when cond(V) < MODAL_CONDITION_LIMIT, else solve
    MODAL = "modal"  #: eigen-decomposition of A
    SOLVE = "solve"  #: stacked numpy.linalg.solve of (jw I - A) X = B


def default_frequency_grid(ss: StateSpace, points: int = 1000) -> np.ndarray:
    """Logarithmic grid [rad/s] covering the system's modes with a decade either side.

    Parameters
    ----------
    ss : StateSpace
    points : int, default 1000

    Returns
    -------
    ndarray, shape (points,)
        From one decade below the lowest non-zero natural frequency to one decade
        above the highest, widened to whole decades in Hz; 0.01 Hz to 100 Hz when
        ``A`` has no non-zero eigenvalue.
    """
    if points < 2:
        raise ParameterError(f"points must be >= 2, got {points!r}")
    wn = np.abs(np.linalg.eigvals(ss.A))
    wn = wn[wn > 0.0]
    if wn.size == 0:
        low, high = -2.0, 2.0
    else:
        hz = wn / (2.0 * np.pi)
        low = np.floor(np.log10(hz.min() / 10.0))
        high = np.ceil(np.log10(hz.max() * 10.0))
    return 2.0 * np.pi * np.logspace(low, high, points)


def _response_modal(
    eigenvalues: np.ndarray,
    V: np.ndarray,
    B: np.ndarray,
    C: np.ndarray,
    D: np.ndarray,
    s: np.ndarray,
) -> np.ndarray:
    """Modal-form response from the eigen-decomposition ``A = V diag(lambda) V^-1``."""
    CV = C @ V
    VinvB = np.linalg.solve(V, B)
    with np.errstate(divide="ignore", invalid="ignore"):
        resolvent = 1.0 / (s[:, None] - eigenvalues[None, :])
    bad = ~np.all(np.isfinite(resolvent), axis=1)
    if np.any(bad):
        _raise_singular(s[bad][0])
    # (k, r, n) * (k, 1, n) @ (n, m): one small matmul per frequency, all batched.
    H = (CV[None, :, :] * resolvent[:, None, :]) @ VinvB
    if not np.any(D):
        return H
    return H + D


def _response_solve(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, s: np.ndarray
) -> np.ndarray:
    """Response from the stacked solve of ``(s_k I - A) X_k = B``."""
    n = A.shape[0]
    M = s[:, None, None] * np.eye(n) - A[None, :, :]
    try:
        X = np.linalg.solve(M, np.broadcast_to(B, (s.size, *B.shape)))
    except np.linalg.LinAlgError:
        distance = np.min(np.abs(s[:, None] - np.linalg.eigvals(A)[None, :]), axis=1)
        _raise_singular(s[np.argmin(distance)])
    return C @ X + D


def _raise_singular(s: complex) -> None:
    raise SimulationError(
        f"jwI - A is singular at w = {s.imag:.6g} rad/s (an eigenvalue of A lies on the "
        "imaginary axis there); leave that frequency out of the grid"
    )


@dataclass(frozen=True, eq=False)
class FrequencyResult:
    """Complex frequency response of every output to every input.

    Attributes
    ----------
    omega : ndarray, shape (k,)
        Angular frequencies [rad/s], increasing.
    response : ndarray of complex, shape (k, r, m)
        ``H(j omega)``; ``response[:, i, j]`` is output ``i`` per unit input ``j``.
    input_names, output_names : tuple of str
    input_units, output_units : tuple of str or None
    method : ResponseMethod
        Path actually used (``MODAL`` or ``SOLVE``).
    condition : float
        ``cond(V)`` of the eigenvector matrix (``nan`` when not computed).
    """

    omega: np.ndarray
    response: np.ndarray
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    method: ResponseMethod
    condition: float = float("nan")
    input_units: tuple[str, ...] | None = field(default=None)
    output_units: tuple[str, ...] | None = field(default=None)

    @property
    def frequency_hz(self) -> np.ndarray:
        """Frequencies [Hz]."""
        return self.omega / (2.0 * np.pi)

    @cached_property
    def magnitude(self) -> np.ndarray:
        """``|H|`` in output units per input unit, shape (k, r, m)."""
        return np.abs(self.response)

    @cached_property
    def magnitude_db(self) -> np.ndarray:
        """``20 log10 |H|`` [dB], shape (k, r, m); ``-inf`` where ``H = 0``."""
        with np.errstate(divide="ignore"):
            return 20.0 * np.log10(self.magnitude)

    @cached_property
    def phase_deg(self) -> np.ndarray:
        """Phase of ``H`` [deg], unwrapped along frequency, shape (k, r, m)."""
        return np.degrees(np.unwrap(np.angle(self.response), axis=0))

    def pair(self, output: str | int, input: str | int) -> np.ndarray:  # noqa: A002
        """Complex response of one output to one input, shape (k,)."""
        i = resolve_indices(output, self.output_names, "output")[0]
        j = resolve_indices(input, self.input_names, "input")[0]
        return self.response[:, i, j]

    def reference_unit(self, output: str | int, input: str | int) -> str | None:  # noqa: A002
        """The unit 0 dB stands for in a pair's magnitude: ``"(m/s)/(N m)"``.

        ``magnitude_db`` is ``20 log10(|H| / 1 reference unit)``, the output's unit per
        the input's; None when the state space has no units.
        """
        if self.output_units is None or self.input_units is None:
            return None
        i = resolve_indices(output, self.output_names, "output")[0]
        j = resolve_indices(input, self.input_names, "input")[0]

        def wrap(unit: str) -> str:
            return f"({unit})" if any(c in unit for c in " /*") else unit

        return f"{wrap(self.output_units[i])}/{wrap(self.input_units[j])}"

    def _db_label(self, i: int, j: int) -> str:
        unit = self.reference_unit(i, j)
        return "magnitude_db" if unit is None else f"magnitude_db re 1 {unit}"

    def _labels(self) -> list[tuple[int, int, str]]:
        return [
            (i, j, f"{y}/{u}")
            for i, y in enumerate(self.output_names)
            for j, u in enumerate(self.input_names)
        ]

    def to_dataframe(self, *, long: bool = False) -> pd.DataFrame:
        """Tabulate magnitude and phase.

        Parameters
        ----------
        long : bool, default False
            False: one row per frequency, columns ``frequency_hz``, ``omega_rad_s`` and
            ``"<output>/<input> magnitude_db"``, ``"<output>/<input> phase_deg"`` per
            pair; with units the magnitude's column names its 0 dB reference
            (``"vehicle_speed/engine_torque magnitude_db re 1 (m/s)/(N m)"``,
            :meth:`reference_unit`). True: one row per (frequency, output, input) with
            columns ``frequency_hz, omega_rad_s, output, input, magnitude_db, phase_deg,
            real, imag`` and, with units, ``reference_unit``.
        """
        import pandas as pd

        if long:
            k, r, m = self.response.shape
            table = {
                "frequency_hz": np.repeat(self.frequency_hz, r * m),
                "omega_rad_s": np.repeat(self.omega, r * m),
                "output": np.tile(np.repeat(np.array(self.output_names, dtype=object), m), k),
                "input": np.tile(np.array(self.input_names, dtype=object), k * r),
                "magnitude_db": self.magnitude_db.reshape(-1),
                "phase_deg": self.phase_deg.reshape(-1),
                "real": self.response.real.reshape(-1),
                "imag": self.response.imag.reshape(-1),
            }
            if self.output_units is not None and self.input_units is not None:
                units = [self.reference_unit(i, j) for i in range(r) for j in range(m)]
                table["reference_unit"] = np.tile(np.array(units, dtype=object), k)
            return pd.DataFrame(table)
        columns: dict[str, np.ndarray] = {
            "frequency_hz": self.frequency_hz,
            "omega_rad_s": self.omega,
        }
        for i, j, label in self._labels():
            columns[f"{label} {self._db_label(i, j)}"] = self.magnitude_db[:, i, j]
            columns[f"{label} phase_deg"] = self.phase_deg[:, i, j]
        return pd.DataFrame(columns)

    def to_csv(self, path: str | os.PathLike[str], *, long: bool = False) -> Path:
        """Write :meth:`to_dataframe` to ``path`` atomically (temporary file + rename).

        Returns
        -------
        pathlib.Path
            The file written.
        """
        text = self.to_dataframe(long=long).to_csv(index=False, float_format="%.10g")
        return write_text(path, text)

    def plot(
        self,
        outputs: Any = None,
        inputs: Any = None,
    ) -> Figure:
        """Bode diagram: magnitude [dB] and phase [deg] against frequency [Hz] (log axis).

        Parameters
        ----------
        outputs, inputs : name, index or sequence, optional
            Pairs to draw; all when omitted.
        """
        from matplotlib.figure import Figure

        rows = (
            range(len(self.output_names))
            if outputs is None
            else resolve_indices(outputs, self.output_names, "output")
        )
        cols = (
            range(len(self.input_names))
            if inputs is None
            else resolve_indices(inputs, self.input_names, "input")
        )
        fig = Figure(figsize=(7.0, 6.0), layout="constrained")
        ax_mag, ax_phase = fig.subplots(2, 1, sharex=True)
        f = self.frequency_hz
        positive = f > 0.0
        for i in rows:
            for j in cols:
                label = f"{self.output_names[i]}/{self.input_names[j]}"
                unit = self.reference_unit(i, j)
                mag_label = label if unit is None else f"{label} [dB re 1 {unit}]"
                ax_mag.semilogx(f[positive], self.magnitude_db[positive, i, j], label=mag_label)
                ax_phase.semilogx(f[positive], self.phase_deg[positive, i, j], label=label)
        ax_mag.set_ylabel(
            "Magnitude [dB]" if self.output_units is None
            else "Magnitude [dB re 1 output unit per input unit]"
        )
        ax_phase.set_ylabel("Phase [deg]")
        ax_phase.set_xlabel("Frequency [Hz]")
        for ax in (ax_mag, ax_phase):
            ax.grid(True, which="both", alpha=0.3)
        ax_mag.legend(loc="best", fontsize="small")
        ax_mag.set_title("Bode diagram")
        return fig


def frequency_response(
    ss: StateSpace,
    omega: ArrayLike | None = None,
    *,
    hz: ArrayLike | None = None,
    method: ResponseMethod | str = ResponseMethod.AUTO,
) -> FrequencyResult:
    """Frequency response of all output/input pairs on a frequency grid.

    Parameters
    ----------
    ss : StateSpace
    omega : array_like, optional
        Angular frequencies [rad/s], non-negative and strictly increasing.
    hz : array_like, optional
        Frequencies [Hz] instead of ``omega`` (give at most one of the two). With
        neither, :func:`default_frequency_grid` is used.
    method : ResponseMethod or {"auto", "modal", "solve"}, default "auto"
        ``auto`` uses the modal formula when ``cond(V) < MODAL_CONDITION_LIMIT`` and
        the stacked solve otherwise; ``modal`` and ``solve`` force one path (``modal``
        still falls back when ``V`` is exactly singular).

    Returns
    -------
    FrequencyResult

    Raises
    ------
    SimulationError
        If ``jw I - A`` is singular at a requested frequency (an undamped mode or an
        integrator at ``w = 0``).

    Notes
    -----
    ``H(jw) = C (jw I - A)^{-1} B + D``, the Laplace transform of Eqs. (6.50)-(6.51)
    at ``s = jw``.
    """
    if not isinstance(ss, StateSpace):
        raise ParameterError(f"ss must be a StateSpace, got {type(ss).__name__}")
    try:
        chosen = ResponseMethod(method)
    except ValueError as error:
        allowed = [m.value for m in ResponseMethod]
        raise ParameterError(f"method must be one of {allowed}, got {method!r}") from error
    w = as_frequency_grid(omega, hz, lambda: default_frequency_grid(ss))
    s = 1j * w
    condition = float("nan")
    used = ResponseMethod.SOLVE
    if chosen is not ResponseMethod.SOLVE:
        eigenvalues, V = np.linalg.eig(ss.A)
        condition = float(np.linalg.cond(V))
        if np.isfinite(condition) and (
            chosen is ResponseMethod.MODAL or condition < MODAL_CONDITION_LIMIT
        ):
            used = ResponseMethod.MODAL
    if used is ResponseMethod.MODAL:
        response = _response_modal(eigenvalues, V, ss.B, ss.C, ss.D, s)
    else:
        response = _response_solve(ss.A, ss.B, ss.C, ss.D, s)
    # Read-only, so the cached magnitude and phase cannot go stale.
    w.setflags(write=False)
    response.setflags(write=False)
    return FrequencyResult(
        omega=w,
        response=response,
        input_names=ss.input_names,
        output_names=ss.output_names,
        method=used,
        condition=condition,
        input_units=ss.input_units,
        output_units=ss.output_units,
    )
