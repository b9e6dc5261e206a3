"""Energy bookkeeping of a simulated model: stored energy, input work, dissipation.

For every bond graph ``dE/dt = P_in - P_diss``: the rate of the energy in the I and C
elements equals the power delivered by the sources minus the power absorbed by the R
elements and by the clutch's friction source. The simulation integrates the powers as
extra (quadrature) states next to the model's own, so that at any time

    W_in(t) = [E(t) - E(0)] + W_diss(t)

holds to the integrator's tolerance. A term left out of the bookkeeping (a damper
whose law depends on a spring's state, a friction source counted as an input) shows
up as an error of order one, not of the order of the tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from drivetrain.errors import ModelError

if TYPE_CHECKING:
    import sympy as sp

    from drivetrain.bondgraph import StateEquations

__all__ = ["PowerTerm", "EnergyExpressions", "energy_expressions", "EnergyBalance"]


@dataclass(frozen=True)
class PowerTerm:
    """One power flow of the bookkeeping.

    ``kind`` is ``"input"`` (delivered by a source into the driveline) or
    ``"dissipated"`` (absorbed by an R element or by dry friction); ``group`` is the
    component it belongs to, e.g. ``driveshaft_lash`` or ``clutch_friction``.
    """

    group: str
    kind: str
    expr: sp.Expr


@dataclass(frozen=True)
class EnergyExpressions:
    """Stored energy and grouped powers of one model structure (symbolic)."""

    stored: sp.Expr
    terms: tuple[PowerTerm, ...]

    def groups(self, kind: str) -> list[str]:
        """Group names of one kind, in order of first appearance."""
        out: list[str] = []
        for t in self.terms:
            if t.kind == kind and t.group not in out:
                out.append(t.group)
        return out

    def grouped(self, kind: str) -> dict[str, sp.Expr]:
        """Group -> summed power of one kind."""
        import sympy as sp

        out: dict[str, sp.Expr] = {}
        for t in self.terms:
            if t.kind == kind:
                out[t.group] = out.get(t.group, sp.Integer(0)) + t.expr
        return out


def _sign(bond, name: str) -> int:
    return 1 if bond.head == name else -1


def energy_expressions(
    eq: StateEquations, nonlinear_energy: dict[str, sp.Expr]
) -> EnergyExpressions:
    """Stored energy and power terms of derived equations.

    Parameters
    ----------
    eq : StateEquations
        The derived equations of one model structure.
    nonlinear_energy : dict
        C element name -> its stored energy as an expression of its state, for every
        C with a non-linear law (a linear element's energy is ``e^2/(2k)`` or
        ``I f^2/2``).

    Raises
    ------
    ModelError
        For a non-linear element whose energy is not given.
    """
    import sympy as sp

    from drivetrain.bondgraph import symbol
    from drivetrain.components.clutch_friction import FRICTION_TORQUE_SIGNAL

    stored = sp.Integer(0)
    terms: list[PowerTerm] = []
    friction = symbol(FRICTION_TORQUE_SIGNAL)
    for name, el in eq.graph.elements.items():
        if el.kind not in ("I", "C", "R", "Se", "Sf"):
            continue
        b = eq.graph.bonds_of(name)[0]
        e, f = eq.efforts[b.index], eq.flows[b.index]
        group = name.split(".")[0]
        if el.kind == "I":
            if el.law is not None:
                raise ModelError(f"energy of the non-linear inertia {name!r} is not supported")
            stored += el.value * f**2 / 2
        elif el.kind == "C":
            if el.law is None:
                stored += e**2 / (2 * el.value)
            elif name in nonlinear_energy:
                stored += nonlinear_energy[name]
            else:
                raise ModelError(f"no stored-energy expression for the non-linear spring {name!r}")
        elif el.kind == "R":
            terms.append(PowerTerm(group, "dissipated", _sign(b, name) * e * f))
        elif el.value is not None and el.value == friction:
            # the friction source absorbs T_cl * slip: a loss, not an input
            terms.append(PowerTerm(group, "dissipated", _sign(b, name) * e * f))
        else:
            # sources by name: engine_torque, engine_pulsation, vehicle_grade
            terms.append(PowerTerm(name.replace(".", "_"), "input", -_sign(b, name) * e * f))
    return EnergyExpressions(stored, tuple(terms))


@dataclass(frozen=True)
class EnergyBalance:
    """Energy bookkeeping of a simulation over its time grid.

    Attributes
    ----------
    time : ndarray
        Time grid [s].
    input_work : dict[str, ndarray]
        Work delivered by each source group since t = 0 [J] (engine, pulsation,
        grade, ...).
    dissipated : dict[str, ndarray]
        Energy absorbed by each dissipating group since t = 0 [J].
    stored : ndarray
        Energy in the springs and inertias [J].
    switch_losses : ndarray
        Cumulative energy lost where the structure changed (clutch lock-up with a
        residual slip speed of the event's tolerance) [J].
    """

    time: np.ndarray
    input_work: dict[str, np.ndarray]
    dissipated: dict[str, np.ndarray]
    stored: np.ndarray
    switch_losses: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def total_input(self) -> np.ndarray:
        """Total input work [J]."""
        return sum(self.input_work.values(), np.zeros_like(self.time))

    @property
    def total_dissipated(self) -> np.ndarray:
        """Total dissipated energy [J]."""
        return sum(self.dissipated.values(), np.zeros_like(self.time))

    @property
    def residual(self) -> np.ndarray:
        """``W_in - (E - E0) - W_diss - switch losses`` [J]; zero for exact bookkeeping."""
        losses = self.switch_losses if self.switch_losses.size else 0.0
        return self.total_input - (self.stored - self.stored[0]) - self.total_dissipated - losses

    @property
    def scale(self) -> float:
        """Energy scale of the relative error: the largest work or energy change [J]."""
        cands = [np.max(np.abs(v)) for v in self.input_work.values()]
        cands += [np.max(np.abs(v)) for v in self.dissipated.values()]
        cands.append(np.max(np.abs(self.stored - self.stored[0])))
        return float(max(cands + [np.finfo(float).tiny]))

    @property
    def relative_error(self) -> float:
        """Largest |residual| over the record divided by :attr:`scale` [-]."""
        return float(np.max(np.abs(self.residual)) / self.scale)

    def to_dict(self) -> dict[str, float]:
        """Final values [J] and the relative error, for JSON output."""
        out = {f"input_work_{k}_j": float(v[-1]) for k, v in self.input_work.items()}
        out.update({f"dissipated_{k}_j": float(v[-1]) for k, v in self.dissipated.items()})
        out["stored_change_j"] = float(self.stored[-1] - self.stored[0])
        if self.switch_losses.size:
            out["switch_losses_j"] = float(self.switch_losses[-1])
        out["relative_error"] = self.relative_error
        return out

    def to_dataframe(self):
        """One column per term [J], indexed by ``time_s``."""
        import pandas as pd

        data = {"time_s": self.time}
        data.update({f"input_{k}_j": v for k, v in self.input_work.items()})
        data.update({f"dissipated_{k}_j": v for k, v in self.dissipated.items()})
        data["stored_j"] = self.stored
        data["residual_j"] = self.residual
        return pd.DataFrame(data)

    def plot(self, *, fig=None):
        """Input work, dissipation and stored energy against time; returns the Figure."""
        import matplotlib.pyplot as plt

        if fig is None:
            fig, ax = plt.subplots(figsize=(7, 3.5))
        else:
            ax = fig.subplots()
        ax.plot(self.time, self.total_input, label="input work")
        ax.plot(self.time, self.total_dissipated, label="dissipated")
        ax.plot(self.time, self.stored - self.stored[0], label="stored - stored(0)")
        ax.set_xlabel("Time [s]")
        ax.set_ylabel("Energy [J]")
        ax.grid(True, alpha=0.4)
        ax.legend(fontsize="small")
        ax.set_title(f"Energy balance (relative error {self.relative_error:.1e})", fontsize=10)
        fig.tight_layout()
        return fig
