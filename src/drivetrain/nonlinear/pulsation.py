"""Engine torque pulsation: mean torque plus firing-order harmonics (sections 6.1, 6.5.5).

A four-stroke engine with ``n`` cylinders fires ``n/2`` times per crank revolution, so
its gas torque repeats with the crank angle at the firing order ``n/2`` and its
multiples. The chapter names these torque fluctuations as the persistent excitation
of the driveline (section 6.1) and as something that "can initiate or magnify the
oscillations" (section 6.5.5). The pulsation is modelled as

    T(theta) = T_e * (1 + sum_j a_j cos(j (n/2) theta + phi_j))

with the mean torque ``T_e`` from the engine map and the crank angle ``theta`` an extra
state integrating the engine speed (:meth:`BondGraph.add_integrator`, as for the
crank mechanisms of Problems 6.1-6.3).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from drivetrain.errors import ModelError
from drivetrain.parameters._fields import Bound, ComponentParameters, Kind, parameter_error, spec

if TYPE_CHECKING:
    import sympy as sp

    from drivetrain.models.assembly import Assembly

__all__ = [
    "CRANK_ANGLE_STATE",
    "EnginePulsation",
    "firing_orders",
    "pulsation_torque",
    "add_pulsation",
]

#: State name of the crank angle [rad].
CRANK_ANGLE_STATE = "theta_crank"


def firing_orders(cylinders: int, harmonics: int = 3) -> tuple[float, ...]:
    """Engine orders of a four-stroke engine's firing: ``j n/2`` for j = 1..harmonics."""
    if isinstance(cylinders, bool) or not isinstance(cylinders, int) or cylinders < 1:
        raise parameter_error("pulsation.cylinders", cylinders, "an integer >= 1")
    if isinstance(harmonics, bool) or not isinstance(harmonics, int) or harmonics < 1:
        raise parameter_error("harmonics", harmonics, "an integer >= 1")
    return tuple(j * cylinders / 2.0 for j in range(1, harmonics + 1))


@dataclass(frozen=True, kw_only=True)
class EnginePulsation(ComponentParameters):
    """Firing-order harmonics of the engine torque, relative to the mean torque.

    ``relative_amplitudes[j-1]`` is ``a_j`` of the order ``j * cylinders / 2``; the
    phases ``phi_j`` default to zero (the first firing at ``theta = 0``).
    """

    section = "pulsation"

    cylinders: int = spec(
        unit="-",
        kind=Kind.INTEGER,
        default=4,
        meaning="number of cylinders of the four-stroke engine",
    )
    relative_amplitudes: tuple[float, ...] = spec(
        unit="-",
        symbol="a_j",
        kind=Kind.NUMBER_LIST,
        bound=Bound.NON_NEGATIVE,
        default=(0.5,),
        meaning="amplitude of each firing harmonic as a fraction of the mean torque",
    )
    phases: tuple[float, ...] | None = spec(
        unit="rad",
        symbol="phi_j",
        kind=Kind.NUMBER_LIST,
        bound=Bound.FINITE,
        optional=True,
        meaning="phase of each harmonic; absent = zeros",
    )

    def _check_consistency(self) -> None:
        if self.cylinders < 1:
            raise parameter_error("pulsation.cylinders", self.cylinders, "an integer >= 1")
        if self.phases is not None and len(self.phases) != len(self.relative_amplitudes):
            raise parameter_error(
                "pulsation.phases",
                list(self.phases),
                f"one phase per amplitude ({len(self.relative_amplitudes)} values)",
                "rad",
            )

    @property
    def orders(self) -> tuple[float, ...]:
        """Engine order of each harmonic [-]."""
        return firing_orders(self.cylinders, len(self.relative_amplitudes))

    @property
    def phase_values(self) -> tuple[float, ...]:
        """``phases``, zeros when absent [rad]."""
        return self.phases or (0.0,) * len(self.relative_amplitudes)

    def factor_expr(self, theta: sp.Expr) -> sp.Expr:
        """``sum_j a_j cos(order_j theta + phi_j)`` as a sympy expression."""
        import sympy as sp

        return sum(
            (
                sp.Float(a) * sp.cos(sp.Float(o) * theta + sp.Float(p))
                for a, o, p in zip(self.relative_amplitudes, self.orders, self.phase_values,
                                   strict=True)
                if a != 0
            ),
            sp.Integer(0),
        )


def pulsation_torque(theta, mean_torque, pulsation: EnginePulsation):
    """The pulsating part ``T_e sum_j a_j cos(order_j theta + phi_j)`` [N m] (numpy)."""
    theta = np.asarray(theta, dtype=float)
    total = np.zeros(np.broadcast(theta, np.asarray(mean_torque)).shape)
    for a, o, p in zip(pulsation.relative_amplitudes, pulsation.orders, pulsation.phase_values,
                       strict=True):
        total = total + a * np.cos(o * theta + p)
    return np.asarray(mean_torque) * total


def add_pulsation(asm: Assembly, pulsation: EnginePulsation) -> str:
    """Add the crank angle state and the pulsating torque source to an assembled model.

    The source sits on the junction the engine torque drives, with the value
    ``T_e * sum_j a_j cos(...)``; its power counts as engine input work.

    Returns
    -------
    str
        The name of the new source element.
    """
    from drivetrain.bondgraph import symbol

    g = asm.graph
    if "engine.torque" not in g.elements:
        raise ModelError("engine pulsation needs the engine's torque source 'engine.torque'")
    (bond,) = g.bonds_of("engine.torque")
    junction = bond.other("engine.torque")
    theta = symbol(CRANK_ANGLE_STATE)
    name = "engine.pulsation"
    g.add(name, "Se", symbol("T_e") * pulsation.factor_expr(theta))
    g.bond(name, junction)
    g.add_integrator(CRANK_ANGLE_STATE, junction)
    return name
