"""Descriptors of the non-linear elements of a model: their regimes, boundaries and energy.

A regime is a region of the element's state where its law is smooth (lash in the gap
or on a flank, a damper spring on one stage). The simulation restarts the integrator
where a boundary is crossed, the steady state and the linearisation replace each law
by the one of its current regime, and the energy balance needs each element's stored
energy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from drivetrain.components.backlash import Backlash, Contact, contact_state
from drivetrain.components.damper_spring import (
    DamperSpringParameters,
    damper_spring_energy_law,
    damper_spring_law,
    damper_spring_stage,
    damper_spring_stiffness,
    damper_spring_torque,
)

if TYPE_CHECKING:
    import sympy as sp

    from drivetrain.bondgraph import Element

__all__ = ["NonlinearElement", "LashElement", "SpringStagesElement"]


class NonlinearElement:
    """Interface of a non-linear element (see :class:`LashElement`)."""

    label: str
    spring: str  # C element name in the assembled graph

    @property
    def state(self) -> str:
        """Name of the spring's state, ``q_<element>``."""
        return f"q_{self.spring}"

    @property
    def regimes(self) -> tuple[str, ...]:  # pragma: no cover - abstract
        raise NotImplementedError

    def regime_of(self, q: float) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    def boundaries(self) -> tuple[float, ...]:  # pragma: no cover - abstract
        raise NotImplementedError

    def consistent_regime(self, q: float, assumed: str) -> str:
        """The regime a steady solution computed with ``assumed``'s law points to."""
        return self.regime_of(q)

    def regime_elements(self, regime: str) -> dict[str, Element]:  # pragma: no cover
        raise NotImplementedError

    def energy(self, q: sp.Symbol) -> sp.Expr:  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class LashElement(NonlinearElement):
    """An elasto-backlash placed by :func:`drivetrain.components.backlash.resolve_backlash`.

    Attributes
    ----------
    label : str
        The part name, e.g. ``driveshaft_lash`` (also the regime report's key).
    location : str
        ``gearbox``, ``final_drive`` or ``driveshaft``.
    component : Backlash
        Its width [rad], contact stiffness [N m/rad] and damping [N m s/rad].
    """

    label: str
    location: str
    component: Backlash

    @property
    def spring(self) -> str:  # type: ignore[override]
        return f"{self.label}.spring"

    @property
    def damper(self) -> str:
        """R element name."""
        return f"{self.label}.damper"

    @property
    def width(self) -> float:
        """Total free play b [rad]."""
        return self.component.width

    @property
    def regimes(self) -> tuple[str, ...]:
        return tuple(c.label for c in Contact)

    def contact(self, q) -> np.ndarray:
        """Contact code -1/0/+1 at relative angles ``q`` [rad]."""
        return contact_state(q, self.width)

    def regime_of(self, q: float) -> str:
        return Contact(int(contact_state(q, self.width))).label

    def boundaries(self) -> tuple[float, ...]:
        half = 0.5 * self.width
        return (-half, half)

    def consistent_regime(self, q: float, assumed: str) -> str:
        """The flank that carries the steady torque computed with ``assumed``'s law.

        With a flank's linear law the transmitted torque is ``k (q -+ b/2)``; its sign
        says which flank is loaded (a negative torque on the drive flank means the
        coast flank carries it).
        """
        half = 0.5 * self.width
        if assumed == Contact.NEGATIVE.label:
            return Contact.NEGATIVE.label if q + half <= 0 else Contact.POSITIVE.label
        return Contact.POSITIVE.label if q - half >= 0 else Contact.NEGATIVE.label

    def _symbols(self):
        from drivetrain.bondgraph import symbol

        sb, sk, sd = self.component.symbols
        return symbol(sb), symbol(sk), symbol(sd)

    def regime_elements(self, regime: str) -> dict[str, Element]:
        """Linear laws of a regime: the flank's offset spring and plain damper, or nothing."""
        import sympy as sp

        from drivetrain.bondgraph import Element, symbol

        b, k, d = self._symbols()
        q = symbol("q")
        if regime == Contact.POSITIVE.label:
            spring, damper = k * (q - b / 2), d
        elif regime == Contact.NEGATIVE.label:
            spring, damper = k * (q + b / 2), d
        elif regime == Contact.GAP.label:
            spring, damper = sp.Integer(0) * q, sp.Integer(0)
        else:
            raise ValueError(f"unknown regime {regime!r} of {self.label}")
        return {
            self.spring: Element(self.spring, "C", law=spring),
            self.damper: Element(self.damper, "R", value=damper),
        }

    def energy(self, q: sp.Symbol) -> sp.Expr:
        """``k dz(q)^2 / 2`` with the model's symbols."""
        import sympy as sp

        b, k, _ = self._symbols()
        dz = sp.Piecewise((q - b / 2, q > b / 2), (q + b / 2, q < -b / 2), (0, True))
        return k * dz**2 / 2


@dataclass(frozen=True)
class SpringStagesElement(NonlinearElement):
    """A multi-stage damper spring replacing a linear spring's law.

    Attributes
    ----------
    label : str
        Report key, e.g. ``clutch_spring``.
    spring : str
        The C element in the graph, e.g. ``clutch.spring``.
    params : DamperSpringParameters
        The characteristic.
    """

    label: str
    spring: str
    params: DamperSpringParameters

    @property
    def regimes(self) -> tuple[str, ...]:
        return self.params.stage_labels()

    def regime_of(self, q: float) -> str:
        return self.regimes[int(damper_spring_stage(q, self.params))]

    def boundaries(self) -> tuple[float, ...]:
        return self.params.stage_boundaries

    def law(self) -> sp.Expr:
        """The full piecewise-linear law ``e(q)``."""
        return damper_spring_law(self.params)

    def regime_elements(self, regime: str) -> dict[str, Element]:
        """The stage's affine law ``e = e(q0) + k_i (q - q0)``."""
        import sympy as sp

        from drivetrain.bondgraph import Element, symbol

        index = self.regimes.index(regime)
        bounds = (-np.inf, *self.boundaries(), np.inf)
        lo, hi = bounds[index], bounds[index + 1]
        # a point inside the stage fixes its offset and slope
        inner = 0.5 * (lo + hi) if np.isfinite(lo) and np.isfinite(hi) else (
            hi - 1.0 if np.isfinite(hi) else lo + 1.0
        )
        slope = float(damper_spring_stiffness(inner, self.params))
        offset = float(damper_spring_torque(inner, self.params)) - slope * inner
        q = symbol("q")
        return {self.spring: Element(self.spring, "C", law=sp.Float(offset) + sp.Float(slope) * q)}

    def energy(self, q: sp.Symbol) -> sp.Expr:
        return damper_spring_energy_law(self.params, q)
