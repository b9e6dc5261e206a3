"""Dual-mass flywheel: primary and secondary inertias joined by an arc spring with damping.

Not in the chapter; built like its clutch (section 6.3.2, Fig 6.7): the spring and
damper sit on a common-flow joint (their twist rate), between the common-torque
junctions of the two masses. The spring may have two linear stages, the usual
arc-spring characteristic: stiffness k_1 up to the stage angle, k_2 beyond it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drivetrain.components.base import Built
from drivetrain.parameters._fields import Bound, ComponentParameters, parameter_error, spec
from drivetrain.signals import ANGLE, ANGULAR_SPEED, TORQUE

__all__ = ["DualMassFlywheel", "DualMassFlywheelParameters", "two_stage_spring_torque"]


def two_stage_spring_torque(twist, stiffness, second_stage_stiffness, stage_angle):
    """Torque of a two-stage piecewise-linear spring [N m].

    Parameters
    ----------
    twist : float or array
        q [rad].
    stiffness, second_stage_stiffness : float
        k_1 and k_2 [N m/rad].
    stage_angle : float
        q_1 [rad] where the second stage starts (symmetric in both directions).

    Notes
    -----
    T = k_1 q for |q| <= q_1 and T = sign(q) k_1 q_1 + k_2 (q - sign(q) q_1) beyond:
    continuous, with the slope changing from k_1 to k_2 at +-q_1.
    """
    q = np.asarray(twist, dtype=float)
    inner = np.clip(q, -stage_angle, stage_angle)
    return stiffness * inner + second_stage_stiffness * (q - inner)


@dataclass(frozen=True, kw_only=True)
class DualMassFlywheelParameters(ComponentParameters):
    """Dual-mass flywheel between engine and clutch."""

    section = "dual_mass_flywheel"

    primary_inertia: float = spec(unit="kg m^2", meaning="primary mass, bolted to the crankshaft")
    secondary_inertia: float = spec(
        unit="kg m^2", meaning="secondary mass, carrying the clutch friction face"
    )
    stiffness: float = spec(
        unit="N m/rad", meaning="torsional stiffness of the arc springs (first stage)"
    )
    damping: float = spec(
        unit="N m s/rad",
        bound=Bound.NON_NEGATIVE,
        meaning="viscous damping between the two masses",
    )
    second_stage_stiffness: float | None = spec(
        unit="N m/rad",
        optional=True,
        meaning="stiffness beyond dual_mass_flywheel.stage_angle; absent = one linear stage",
    )
    stage_angle: float | None = spec(
        unit="rad",
        optional=True,
        meaning="twist at which the second stage starts; given together with "
        "dual_mass_flywheel.second_stage_stiffness",
    )

    def _check_consistency(self) -> None:
        if (self.second_stage_stiffness is None) != (self.stage_angle is None):
            given, missing = (
                ("second_stage_stiffness", "stage_angle")
                if self.stage_angle is None
                else ("stage_angle", "second_stage_stiffness")
            )
            raise parameter_error(
                f"{self.section}.{missing}",
                None,
                f"a value because {self.section}.{given} is given (give both or neither)",
            )

    @property
    def two_stage(self) -> bool:
        """True when the spring has a second stage."""
        return self.stage_angle is not None


@dataclass(frozen=True)
class DualMassFlywheel:
    """Dual-mass flywheel component.

    Ports ``in`` (the primary mass's 1-junction) and ``out`` (the secondary's).

    Parameters
    ----------
    params : DualMassFlywheelParameters
        Inertias I_1, I_2 [kg m^2] (symbols ``I_dm1``, ``I_dm2``), stiffness k_1
        [N m/rad] (``k_dm1``), damping [N m s/rad] (``R_dm``); for a two-stage
        spring k_2 (``k_dm2``) and the stage angle q_1 [rad] (``q_dm``).

    Notes
    -----
    A two-stage spring is a non-linear C law (a ``Piecewise`` of the twist q), see
    :func:`two_stage_spring_torque`; a linearisation at zero twist sees k_1.
    """

    params: DualMassFlywheelParameters

    def build(self) -> Built:
        from drivetrain.bondgraph import Fragment

        p = self.params
        d = "dual_mass_flywheel"
        frag = Fragment("dual_mass_flywheel")
        b = Built(frag)
        frag.add("primary", "1")
        frag.add("primary_inertia", "I", b.bind("I_dm1", p.primary_inertia, f"{d}.primary_inertia"))
        frag.add("torque", "0")
        frag.add("twist", "1")
        k1 = b.bind("k_dm1", p.stiffness, f"{d}.stiffness")
        if p.two_stage:
            k2 = b.bind("k_dm2", p.second_stage_stiffness, f"{d}.second_stage_stiffness")
            q1 = b.bind("q_dm", p.stage_angle, f"{d}.stage_angle")
            law = (
                f"Piecewise(({k1}*q, Abs(q) <= {q1}), "
                f"({k1}*{q1} + {k2}*(q - {q1}), q > 0), "
                f"(-{k1}*{q1} + {k2}*(q + {q1}), True))"
            )
            frag.add("spring", "C", law=law)
        else:
            frag.add("spring", "C", k1)
        frag.add("damper", "R", b.bind("R_dm", p.damping, f"{d}.damping"))
        frag.add("secondary", "1")
        frag.add(
            "secondary_inertia", "I", b.bind("I_dm2", p.secondary_inertia, f"{d}.secondary_inertia")
        )
        for t, h in [
            ("primary", "primary_inertia"),
            ("primary", "torque"),
            ("torque", "twist"),
            ("twist", "spring"),
            ("twist", "damper"),
            ("torque", "secondary"),
            ("secondary", "secondary_inertia"),
        ]:
            frag.bond(t, h)
        frag.expose("in", "primary")
        frag.expose("out", "secondary")
        b.signal("dual_mass_twist", "spring", "q", ANGLE,
                 "twist of the dual-mass flywheel's arc spring")
        b.signal("dual_mass_torque", "torque", "e", TORQUE,
                 "torque through the dual-mass flywheel's spring")
        b.signal("dual_mass_secondary_speed", "secondary", "f", ANGULAR_SPEED,
                 "speed of the secondary flywheel mass")
        b.priority.append("primary_inertia")
        return b
