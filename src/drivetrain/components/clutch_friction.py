"""Dry-friction interface of the clutch for the transient (engagement) phase.

Section 6.3.2: the clutch works in an engaged and a transient phase; in the transient
phase the dry friction of the faces matters, and in the engaged phase only "in
extreme cases with large torques above the capacity of clutch so that slip occurs".
The friction faces sit between the engine's flywheel and the clutch disc, which
carries the circumferential springs (Fig 6.6).

The interface has two structures, one per phase, so that stick and slip are exact
rather than a steep regularisation:

* ``SLIPPING``: the flywheel and the disc turn at their own speeds; the friction
  torque ``T_cl`` is an effort source on the common-torque junction between them, so
  it acts on both sides with opposite signs and absorbs ``T_cl (omega_e - omega_d)``;
* ``LOCKED``: the flywheel and the disc are joined rigidly; the bond-graph engine puts
  the disc inertia in derivative causality and merges it into the engine's.

The friction torque is ``mu F_n r_m N`` (kinetic coefficient while slipping, static
one for the capacity that holds the locked faces), with clamp force ``F_n``, mean
radius ``r_m`` and ``N`` friction faces.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from drivetrain.components.base import Built
from drivetrain.errors import ParameterError
from drivetrain.parameters._fields import Bound, ComponentParameters, Kind, parameter_error, spec
from drivetrain.signals import ANGULAR_SPEED, TORQUE

__all__ = [
    "FRICTION_TORQUE_SIGNAL",
    "ClutchPhase",
    "ClutchFrictionParameters",
    "ClutchFriction",
    "torque_capacity",
    "mean_radius_uniform_wear",
    "mean_radius_uniform_pressure",
]

#: Input signal of the friction torque source in the slipping structure [N m].
FRICTION_TORQUE_SIGNAL = "T_cl"


class ClutchPhase(enum.Enum):
    """The structure of the friction interface."""

    LOCKED = "locked"
    SLIPPING = "slipping"


def torque_capacity(friction_coefficient, clamp_force, mean_radius: float, faces: int):
    """Friction torque ``mu F_n r_m N`` [N m] of a dry plate clutch.

    Parameters
    ----------
    friction_coefficient : float or array
        Static (capacity) or kinetic (slip torque) coefficient [-].
    clamp_force : float or array
        Normal force on the faces [N].
    mean_radius : float
        Effective friction radius [m].
    faces : int
        Number of friction faces (2 for a single-plate clutch).
    """
    return np.asarray(friction_coefficient) * np.asarray(clamp_force) * mean_radius * faces


def mean_radius_uniform_wear(outer_radius: float, inner_radius: float) -> float:
    """Effective radius of an annular face under uniform wear: ``(r_o + r_i)/2`` [m]."""
    _check_radii(outer_radius, inner_radius)
    return 0.5 * (outer_radius + inner_radius)


def mean_radius_uniform_pressure(outer_radius: float, inner_radius: float) -> float:
    """Effective radius under uniform pressure: ``2/3 (r_o^3 - r_i^3)/(r_o^2 - r_i^2)`` [m]."""
    _check_radii(outer_radius, inner_radius)
    ro, ri = outer_radius, inner_radius
    return 2.0 / 3.0 * (ro**3 - ri**3) / (ro**2 - ri**2)


def _check_radii(outer: float, inner: float) -> None:
    if not (np.isfinite(outer) and np.isfinite(inner) and 0 <= inner < outer):
        raise ParameterError(
            f"clutch radii outer = {outer!r} m, inner = {inner!r} m are not allowed: "
            "expected 0 <= inner < outer"
        )


@dataclass(frozen=True, kw_only=True)
class ClutchFrictionParameters(ComponentParameters):
    """Dry friction of a single-plate clutch (not in the chapter: typical values).

    The defaults describe a small car's clutch whose kinetic capacity at full clamp
    force, 0.30 x 3000 N x 0.1 m x 2 = 180 N m, is 1.6 times the textbook engine's
    peak torque.
    """

    section = "clutch_friction"

    static_friction: float = spec(
        unit="-", symbol="mu_s", default=0.35, meaning="static friction coefficient of the faces"
    )
    kinetic_friction: float = spec(
        unit="-",
        symbol="mu_k",
        default=0.30,
        meaning="kinetic (sliding) friction coefficient, not above the static one",
    )
    mean_radius: float = spec(
        unit="m", symbol="r_m", default=0.10, meaning="effective friction radius of the faces"
    )
    faces: int = spec(
        unit="-",
        symbol="N",
        kind=Kind.INTEGER,
        default=2,
        meaning="number of friction faces (2 for one plate)",
    )
    clamp_force: float = spec(
        unit="N",
        symbol="F_n",
        default=3000.0,
        meaning="clamp force of the fully engaged clutch (pedal released)",
    )
    disc_inertia: float = spec(
        unit="kg m^2",
        symbol="I_f",
        default=0.01,
        meaning="inertia of the friction plate between the faces and the damper springs",
    )
    smoothing_speed: float | None = spec(
        unit="rad/s",
        symbol="omega_eps",
        optional=True,
        bound=Bound.POSITIVE,
        meaning="slip speed of a smooth friction law mu_k F_n r_m N tanh(slip/omega_eps) "
        "instead of exact stick and slip; absent = exact (event-based)",
    )

    def _check_consistency(self) -> None:
        if self.kinetic_friction > self.static_friction:
            raise parameter_error(
                "clutch_friction.kinetic_friction",
                self.kinetic_friction,
                f"a coefficient not above clutch_friction.static_friction "
                f"({self.static_friction})",
            )
        if self.faces < 1:
            raise parameter_error("clutch_friction.faces", self.faces, "an integer >= 1")

    def kinetic_torque(self, clamp_force):
        """Sliding friction torque [N m] at a clamp force [N]."""
        return torque_capacity(self.kinetic_friction, clamp_force, self.mean_radius, self.faces)

    def static_capacity(self, clamp_force):
        """Largest torque the locked faces hold [N m] at a clamp force [N]."""
        return torque_capacity(self.static_friction, clamp_force, self.mean_radius, self.faces)


@dataclass(frozen=True)
class ClutchFriction:
    """The friction interface between the flywheel and the clutch disc.

    Port ``in`` is the common-torque junction ``interface`` (its effort is the torque
    through the faces in both phases), port ``out`` the disc's 1-junction with the
    friction plate's inertia.

    Parameters
    ----------
    params : ClutchFrictionParameters
        ``disc_inertia`` I_f [kg m^2] is used here; the friction law belongs to the
        simulation, which supplies the signal ``T_cl`` while slipping.
    phase : ClutchPhase
        Which structure to build.
    """

    params: ClutchFrictionParameters
    phase: ClutchPhase = ClutchPhase.LOCKED

    def build(self) -> Built:
        from drivetrain.bondgraph import Fragment

        frag = Fragment("clutch_friction")
        b = Built(frag)
        frag.add("interface", "0")
        frag.add("disc", "1")
        frag.add(
            "disc_inertia",
            "I",
            b.bind("I_f", self.params.disc_inertia, "clutch_friction.disc_inertia"),
        )
        frag.bond("interface", "disc")
        frag.bond("disc", "disc_inertia")
        if self.phase is ClutchPhase.SLIPPING:
            # power points into the source: what it absorbs, T_cl * slip, is the loss
            frag.add("friction", "Se", signal=FRICTION_TORQUE_SIGNAL)
            frag.bond("interface", "friction")
        frag.expose("in", "interface")
        frag.expose("out", "disc")
        b.signal("clutch_disc_speed", "disc", "f", ANGULAR_SPEED, "speed of the clutch disc")
        b.signal("clutch_interface_torque", "interface", "e", TORQUE,
                 "torque at the friction interface, engine side")
        return b
