"""Clutch: circumferential springs with viscous damping, friction-surface damping, output inertia.

Section 6.3.2, Figs 6.6 and 6.7.
"""

from __future__ import annotations

from dataclasses import dataclass

from drivetrain.bondgraph import Fragment
from drivetrain.components.base import Built
from drivetrain.parameters import ClutchParameters
from drivetrain.signals import ANGLE, ANGULAR_SPEED, TORQUE

__all__ = ["Clutch"]


@dataclass(frozen=True)
class Clutch:
    """Clutch component.

    Ports ``in`` (a 0-junction carrying the clutch torque T_1, or the output
    1-junction when rigid) and ``out`` (the clutch output 1-junction with I_c).

    Parameters
    ----------
    params : ClutchParameters
        ``stiffness`` k_C [N m/rad] and ``damping`` R_Cv [N m s/rad] on a common-flow
        junction (the spring's twist rate); ``slip_damping`` R_Cd [N m s/rad] on
        the common-torque junction, absent (infinite) when fully engaged;
        ``inertia`` I_c [kg m^2] of the output side.
    rigid : bool
        Leave out the compliance (the rigid-clutch models of section 6.4).
    """

    params: ClutchParameters
    rigid: bool = False

    def build(self) -> Built:
        p = self.params
        frag = Fragment("clutch")
        b = Built(frag)
        frag.add("output", "1")
        frag.add("inertia", "I", b.bind("I_c", p.inertia, "clutch.inertia"))
        frag.bond("output", "inertia")
        if self.rigid:
            frag.expose("in", "output")
        else:
            frag.add("torque", "0")
            frag.add("twist", "1")
            frag.add("spring", "C", b.bind("k_C", p.stiffness, "clutch.stiffness"))
            frag.add("damper", "R", b.bind("R_Cv", p.damping, "clutch.damping"))
            frag.bond("torque", "twist")
            frag.bond("twist", "spring")
            frag.bond("twist", "damper")
            if p.slip_damping is not None:
                frag.add("slip", "R", b.bind("R_Cd", p.slip_damping, "clutch.slip_damping"))
                frag.bond("torque", "slip")
            frag.bond("torque", "output")
            frag.expose("in", "torque")
            b.signal("clutch_twist", "spring", "q", ANGLE, "twist of the clutch torsion spring")
            b.signal("clutch_torque", "torque", "e", TORQUE,
                     "torque through the clutch (spring and damper)")
        frag.expose("out", "output")
        b.signal("clutch_speed", "output", "f", ANGULAR_SPEED,
                 "speed of the clutch output (disc hub)")
        return b
