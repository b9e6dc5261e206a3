"""Engine: quasi-steady torque source with flywheel inertia and bearing friction.

Section 6.3.1, Fig 6.4; with crankshaft elasticity, Fig 6.5.
"""

from __future__ import annotations

from dataclasses import dataclass

from drivetrain.bondgraph import Fragment
from drivetrain.components.base import Built
from drivetrain.parameters import EngineParameters
from drivetrain.signals import ANGLE, ANGULAR_SPEED, TORQUE

__all__ = ["Engine"]


@dataclass(frozen=True)
class Engine:
    """Engine component.

    The torque ``T_e`` [N m] is an input signal (the simulation supplies it from
    the torque map of the manoeuvre). Port ``out`` is the flywheel's 1-junction.

    Parameters
    ----------
    params : EngineParameters
        ``inertia`` I_e [kg m^2] (flywheel, crank and clutch housing), ``damping``
        R_e [N m s/rad]; with ``crank_stiffness`` [N m/rad] the crank side
        (``crank_inertia`` [kg m^2]) is joined to the flywheel by a spring (Fig 6.5).
    crank_compliance : bool
        Include the crankshaft spring when a stiffness is given.
    """

    params: EngineParameters
    crank_compliance: bool = True

    def build(self) -> Built:
        p = self.params
        frag = Fragment("engine")
        b = Built(frag)
        frag.add("torque", "Se", signal="T_e")
        frag.add("flywheel", "1")
        frag.add("inertia", "I", b.bind("I_e", p.inertia, "engine.inertia"))
        frag.add("friction", "R", b.bind("R_e", p.damping, "engine.damping"))
        if p.crank_stiffness is None or not self.crank_compliance:
            frag.bond("torque", "flywheel")
        else:
            frag.add("crank", "1")
            frag.add("crank_inertia", "I", b.bind("I_k", p.crank_inertia, "engine.crank_inertia"))
            frag.add("crank_torque", "0")
            frag.add("crank_twist", "1")
            frag.add(
                "crank_spring", "C", b.bind("k_k", p.crank_stiffness, "engine.crank_stiffness")
            )
            frag.bond("torque", "crank")
            frag.bond("crank", "crank_inertia")
            frag.bond("crank", "crank_torque")
            frag.bond("crank_torque", "crank_twist")
            frag.bond("crank_twist", "crank_spring")
            frag.bond("crank_torque", "flywheel")
            b.signal("crank_twist", "crank_spring", "q", ANGLE, "twist of the crankshaft spring")
            b.signal("crank_speed", "crank", "f", ANGULAR_SPEED,
                     "speed of the crank side of the crankshaft spring")
        frag.bond("flywheel", "inertia")
        frag.bond("flywheel", "friction")
        frag.expose("out", "flywheel")
        b.signal("engine_speed", "flywheel", "f", ANGULAR_SPEED, "speed of the engine flywheel")
        b.signal("engine_torque", "torque", "e", TORQUE, "engine torque T_e (from the torque map)")
        b.priority.append("inertia")
        return b
