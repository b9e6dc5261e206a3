"""Gearbox: the selected ratio as a modulated transformer, with output inertia and friction.

Section 6.3.3, Figs 6.8 and 6.9(b) (inertia lumped at the output shaft).
"""

from __future__ import annotations

from dataclasses import dataclass

from drivetrain.bondgraph import Fragment
from drivetrain.components.base import Built
from drivetrain.parameters import GearboxParameters
from drivetrain.signals import ANGULAR_SPEED

__all__ = ["Gearbox"]


@dataclass(frozen=True)
class Gearbox:
    """Gearbox component.

    Ports ``in`` (the MTF) and ``out`` (the output shaft's 1-junction).

    Parameters
    ----------
    params : GearboxParameters
        ``ratios`` n_g [-] of each gear, ``inertia`` I_g [kg m^2] and ``damping``
        R_g [N m s/rad] lumped at the output (Eq 6.2 lumps a three-shaft box there).
    gear : int
        Selected gear (1-based). The MTF's modulus is the symbol ``n_g`` bound to
        the ratio of that gear, so changing gear changes a parameter only.
    """

    params: GearboxParameters
    gear: int = 1

    def build(self) -> Built:
        p = self.params
        ratios = p.ratios
        if (
            isinstance(self.gear, bool)
            or not isinstance(self.gear, int)
            or not (1 <= self.gear <= len(ratios))
        ):
            from drivetrain.errors import ParameterError

            raise ParameterError(
                f"gear = {self.gear!r} does not exist; allowed: 1 to {len(ratios)} "
                f"(gearbox.ratios = {list(ratios)})"
            )
        frag = Fragment("gearbox")
        b = Built(frag)
        frag.add(
            "ratio", "MTF", b.bind("n_g", ratios[self.gear - 1], f"gearbox.ratios[{self.gear}]")
        )
        frag.add("output", "1")
        frag.add("inertia", "I", b.bind("I_g", p.inertia, "gearbox.inertia"))
        frag.add("friction", "R", b.bind("R_g", p.damping, "gearbox.damping"))
        frag.bond("ratio", "output")
        frag.bond("output", "inertia")
        frag.bond("output", "friction")
        frag.expose("in", "ratio")
        frag.expose("out", "output")
        b.signal("gearbox_output_speed", "output", "f", ANGULAR_SPEED,
                 "speed of the gearbox output shaft")
        return b
