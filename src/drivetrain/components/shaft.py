"""Propeller shaft or driveshaft: compliance with internal damping, inertia and friction at its end.

Section 6.3.4, Fig 6.10.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from drivetrain.bondgraph import Fragment
from drivetrain.components.base import Built, side_tag
from drivetrain.signals import ANGLE, ANGULAR_SPEED, TORQUE

__all__ = ["Shaft"]


@dataclass(frozen=True)
class Shaft:
    """Elastic shaft on a common-flow joint, with inertia and friction at its output.

    Ports ``in`` (the common-torque 0-junction, or the output junction when rigid)
    and ``out`` (the output 1-junction).

    Parameters
    ----------
    stiffness : float or None
        Torsional stiffness k [N m/rad]; ``None`` for a rigid shaft.
    damping : float
        Internal (material) damping R_v [N m s/rad], in parallel with the spring.
    output_inertia : float
        Inertia I [kg m^2] lumped at the output end (0 for none).
    output_damping : float
        Bearing friction R [N m s/rad] at the output end.
    name : str
        Fragment name; also the prefix of the signals (``<name>_twist``, ...).
    symbols : tuple of str
        Symbols for (stiffness, damping, inertia, friction); defaults are the
        chapter's driveshaft symbols k_S, R_Sv, I_s, R_s.
    dotted : str
        Section of the vehicle parameters the values come from.
    scale : float
        Share of the per-axle parameters (0.5 for one side).
    """

    stiffness: float | None
    damping: float
    output_inertia: float
    output_damping: float
    name: str = "driveshaft"
    symbols: tuple[str, str, str, str] = ("k_S", "R_Sv", "I_s", "R_s")
    dotted: str = "driveshaft"
    scale: float = 1.0

    def for_side(self, side: str) -> Shaft:
        """This shaft on one side of a split axle (after a split final drive).

        Its name gets the side (``driveshaft_left``), its symbols the side's tag
        (``k_SL``, ``R_SvL``, ``I_sL``, ``R_sL``) and its values half of the axle's.
        """
        tag = side_tag(side)
        return replace(
            self,
            name=f"{self.name}_{side}",
            symbols=tuple(s + tag for s in self.symbols),
            scale=0.5 * self.scale,
        )

    def build(self) -> Built:
        frag = Fragment(self.name)
        b = Built(frag)
        k, c, inertia, friction = self.symbols
        d, sc = self.dotted, self.scale
        frag.add("output", "1")
        if self.output_inertia > 0:
            frag.add(
                "inertia", "I", b.bind(inertia, self.output_inertia, f"{d}.output_inertia", sc)
            )
            frag.bond("output", "inertia")
        if self.output_damping > 0:
            frag.add(
                "friction", "R", b.bind(friction, self.output_damping, f"{d}.output_damping", sc)
            )
            frag.bond("output", "friction")
        if self.stiffness is None:
            frag.expose("in", "output")
        else:
            frag.add("torque", "0")
            frag.add("twist", "1")
            frag.add("spring", "C", b.bind(k, self.stiffness, f"{d}.stiffness", sc))
            frag.bond("torque", "twist")
            frag.bond("twist", "spring")
            if self.damping > 0:
                frag.add("damper", "R", b.bind(c, self.damping, f"{d}.damping", sc))
                frag.bond("twist", "damper")
            frag.bond("torque", "output")
            frag.expose("in", "torque")
            b.signal(f"{self.name}_twist", "spring", "q", ANGLE, f"twist of the {self.name} spring")
            b.signal(f"{self.name}_torque", "torque", "e", TORQUE,
                     f"torque through the {self.name} (spring and damper)")
        frag.expose("out", "output")
        b.signal(f"{self.name}_output_speed", "output", "f", ANGULAR_SPEED,
                 f"speed of the {self.name} output end")
        return b
