"""Backlash (gear lash, free play) with contact stiffness and damping: an elasto-backlash.

A dead zone of total width ``b``: no torque while the relative angle ``q`` lies in
``[-b/2, b/2]``; outside it the flanks are in contact through a spring ``k`` and a
damper ``d``. Two corrections of the plain spring-damper keep the contact physical
(the characteristic of Modelica's ``ElastoBacklash``):

* the contact never pulls: where ``k (q - b/2) + d f`` would be negative in positive
  contact the torque is zero (and mirrored in negative contact);
* the torque is continuous at first contact: the damping part is limited by the
  spring part, ``|tau_d| <= |tau_c|``, so that it is zero when the flanks meet.

In bond-graph form this is a C element with the law ``e = k dz(q)`` (the dead zone
``dz``) and an R element on the same common-flow junction whose law depends on the
flow *and on the spring's displacement*; the R part is the total torque minus the
spring part, and ``e_R f >= 0`` in every regime (see :func:`backlash_damping_torque`).
The chapter names lash as what amplifies shunt (section 6.1) and lists free play
among the non-linearities it leaves out (section 6.2.2).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from drivetrain.components.base import Built, side_tag
from drivetrain.errors import ParameterError
from drivetrain.parameters._fields import Bound, ComponentParameters, spec
from drivetrain.signals import ANGLE, TORQUE

if TYPE_CHECKING:
    import sympy as sp

__all__ = [
    "LASH_LOCATIONS",
    "DEFAULT_CONTACT_STIFFNESS",
    "DEFAULT_CONTACT_DAMPING",
    "Contact",
    "BacklashParameters",
    "Backlash",
    "backlash_spring_torque",
    "backlash_torque",
    "backlash_damping_torque",
    "backlash_energy",
    "backlash_laws",
    "contact_state",
    "resolve_backlash",
]

#: Where lash can be placed in the chapter's models.
LASH_LOCATIONS = ("gearbox", "final_drive", "driveshaft")

#: Contact stiffness of a gear mesh where the chapter has rigid gears [N m/rad]: of the
#: order of a mesh stiffness (~1e8 N/m) times a pitch radius squared (~0.03 m). Not in
#: the chapter; give ``contact_stiffness`` for a particular gearbox.
DEFAULT_CONTACT_STIFFNESS = 1.0e5
#: Contact damping of a gear mesh [N m s/rad] (a damping ratio of about 0.1 on an
#: inertia of 0.04 kg m^2 at the default stiffness). Not in the chapter.
DEFAULT_CONTACT_DAMPING = 20.0


class Contact(enum.IntEnum):
    """Which flank of the lash is in contact."""

    NEGATIVE = -1  # coast (overrun) flank, q < -b/2
    GAP = 0  # free play, |q| <= b/2
    POSITIVE = 1  # drive flank, q > b/2

    @property
    def label(self) -> str:
        """Regime name used in reports: ``negative_contact``, ``gap``, ``positive_contact``."""
        return {-1: "negative_contact", 0: "gap", 1: "positive_contact"}[int(self)]


@dataclass(frozen=True, kw_only=True)
class BacklashParameters(ComponentParameters):
    """Lash at one place in the driveline.

    The contact stiffness and damping may be left out: in the driveshaft they are the
    shaft's own (``driveshaft.stiffness`` and ``driveshaft.damping``), in the gearbox
    and the final drive, where the chapter has rigid gears, the defaults
    :data:`DEFAULT_CONTACT_STIFFNESS` and :data:`DEFAULT_CONTACT_DAMPING`.
    """

    section = "lash"

    width: float = spec(
        unit="rad",
        symbol="b",
        bound=Bound.NON_NEGATIVE,
        meaning="total free play b, measured on the shaft of the lash's location",
    )
    contact_stiffness: float | None = spec(
        unit="N m/rad",
        symbol="k",
        optional=True,
        meaning="stiffness of the flanks in contact; absent = location default",
    )
    contact_damping: float | None = spec(
        unit="N m s/rad",
        symbol="d",
        bound=Bound.NON_NEGATIVE,
        optional=True,
        meaning="damping of the flanks in contact; absent = location default",
    )


def _dead_zone(q, half):
    return np.where(q > half, q - half, np.where(q < -half, q + half, 0.0))


def backlash_spring_torque(q, width: float, stiffness: float):
    """Spring part ``tau_c = k dz(q)`` [N m] of the lash at relative angle ``q`` [rad]."""
    return stiffness * _dead_zone(np.asarray(q, dtype=float), 0.5 * width)


def backlash_torque(q, rate, width: float, stiffness: float, damping: float):
    """Transmitted torque [N m] at relative angle ``q`` [rad] and rate ``rate`` [rad/s].

    ``tau = tau_c + min(tau_c, d f)`` in positive contact and zero where that would
    pull; mirrored in negative contact; zero in the gap.
    """
    q = np.asarray(q, dtype=float)
    f = np.asarray(rate, dtype=float)
    tc = backlash_spring_torque(q, width, stiffness)
    td = damping * f
    half = 0.5 * width
    pos = np.where(tc + td <= 0.0, 0.0, tc + np.minimum(tc, td))
    neg = np.where(tc + td >= 0.0, 0.0, tc + np.maximum(tc, td))
    return np.where(q > half, pos, np.where(q < -half, neg, 0.0))


def backlash_damping_torque(q, rate, width: float, stiffness: float, damping: float):
    """Damping part ``tau - tau_c`` [N m]: what the R element carries.

    Its power ``(tau - tau_c) f`` is never negative: in positive contact it is either
    ``d f^2``, or ``tau_c f`` with ``d f > tau_c > 0``, or ``-tau_c f`` with
    ``d f <= -tau_c < 0`` (released flanks); the negative flank mirrors this.
    """
    return backlash_torque(q, rate, width, stiffness, damping) - backlash_spring_torque(
        q, width, stiffness
    )


def backlash_energy(q, width: float, stiffness: float):
    """Energy stored in the contact spring [J]: ``k dz(q)^2 / 2``."""
    dz = _dead_zone(np.asarray(q, dtype=float), 0.5 * width)
    return 0.5 * stiffness * dz**2


def contact_state(q, width: float):
    """:class:`Contact` code (-1, 0, +1) of each relative angle ``q`` [rad]."""
    q = np.asarray(q, dtype=float)
    half = 0.5 * width
    return np.where(q > half, 1, np.where(q < -half, -1, 0)).astype(int)


def backlash_laws(q: sp.Symbol, b: sp.Expr, k: sp.Expr, d: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """The C law ``e(q)`` and the R law ``e(f, q)`` of the elasto-backlash (sympy).

    Parameters
    ----------
    q : sympy.Symbol
        The spring's state (its displacement), e.g. ``q_driveshaft_lash.spring``.
    b, k, d : sympy.Expr
        Width [rad], contact stiffness [N m/rad] and damping [N m s/rad].

    Returns
    -------
    (spring_law, damper_law)
        ``spring_law`` in terms of the bond-graph's ``q``; ``damper_law`` in terms of
        ``f`` and the spring's state ``q``.
    """
    import sympy as sp

    from drivetrain.bondgraph import symbol

    qs, fs = symbol("q"), symbol("f")
    half = b / 2
    spring = k * sp.Piecewise((qs - half, qs > half), (qs + half, qs < -half), (0, True))
    pos = k * (q - half)
    neg = k * (q + half)
    damper = sp.Piecewise(
        (sp.Piecewise((-pos, pos + d * fs <= 0), (sp.Min(pos, d * fs), True)), q > half),
        (sp.Piecewise((-neg, neg + d * fs >= 0), (sp.Max(neg, d * fs), True)), q < -half),
        (0, True),
    )
    return spring, damper


@dataclass(frozen=True)
class Backlash:
    """Elasto-backlash component on a common-torque joint.

    Ports ``in`` and ``out`` are both the 0-junction that carries the transmitted
    torque; the relative speed (input minus output) drives a 1-junction with the
    contact spring and damper. The relative angle is positive when the input side
    leads (drive flank).

    Parameters
    ----------
    width : float
        Total free play b [rad].
    stiffness : float
        Contact stiffness k [N m/rad], > 0.
    damping : float
        Contact damping d [N m s/rad], >= 0.
    name : str
        Name of the part in the assembly; the element names, and so the spring's
        state ``q_<name>.spring`` that the damper's law uses, start with it.
    symbols : tuple of str
        Symbols for (width, stiffness, damping).
    dotted : tuple of str
        Where each value comes from, for the parameter report.
    signal_prefix : str
        Signals ``<prefix>_twist`` [rad] and ``<prefix>_torque`` [N m].
    scale : float
        Share of the values (0.5 for one side of an axle); the width is not scaled.
    """

    width: float
    stiffness: float
    damping: float
    name: str = "lash"
    symbols: tuple[str, str, str] = ("b_L", "k_L", "d_L")
    dotted: tuple[str, str, str] = ("lash.width", "lash.contact_stiffness", "lash.contact_damping")
    signal_prefix: str = "lash"
    scale: float = 1.0

    def __post_init__(self):
        for field, value, ok in (
            ("width", self.width, self.width >= 0),
            ("stiffness", self.stiffness, self.stiffness > 0),
            ("damping", self.damping, self.damping >= 0),
        ):
            if not np.isfinite(value) or not ok:
                allowed = "> 0" if field == "stiffness" else ">= 0"
                raise ParameterError(
                    f"backlash {self.name!r}: {field} = {value!r} is not allowed; "
                    f"expected a finite number {allowed}"
                )

    def for_side(self, side: str) -> Backlash:
        """This lash on one side of a split axle (after a split final drive).

        The side follows the signal prefix in the name and in the signals
        (``driveshaft_lash`` becomes ``driveshaft_left_lash`` with the signals
        ``driveshaft_left_twist``, ...), the symbols get the side's tag (``b_SL``,
        ``k_SL``) and the contact values are halved; the width is not.
        """
        tag = side_tag(side)
        prefix = f"{self.signal_prefix}_{side}"
        if self.name.startswith(self.signal_prefix):
            name = prefix + self.name[len(self.signal_prefix):]
        else:
            name = f"{self.name}_{side}"
        return replace(
            self,
            name=name,
            symbols=tuple(s + tag for s in self.symbols),
            signal_prefix=prefix,
            scale=0.5 * self.scale,
        )

    @property
    def spring_state(self) -> str:
        """Name of the contact spring's state in the assembled model."""
        return f"q_{self.name}.spring"

    def build(self) -> Built:
        from drivetrain.bondgraph import Fragment, symbol

        frag = Fragment(self.name)
        b = Built(frag)
        sb, sk, sd = self.symbols
        db, dk, dd = self.dotted
        width = symbol(b.bind(sb, self.width, db))
        k = symbol(b.bind(sk, self.stiffness, dk, self.scale))
        d = symbol(b.bind(sd, self.damping, dd, self.scale))
        spring, damper = backlash_laws(symbol(self.spring_state), width, k, d)
        frag.add("torque", "0")
        frag.add("twist", "1")
        frag.add("spring", "C", law=spring)
        frag.add("damper", "R", law=damper)
        frag.bond("torque", "twist")
        frag.bond("twist", "spring")
        frag.bond("twist", "damper")
        frag.expose("in", "torque")
        frag.expose("out", "torque")
        b.signal(f"{self.signal_prefix}_twist", "spring", "q", ANGLE,
                 "twist across the lash and its contact spring (the free play included)")
        b.signal(f"{self.signal_prefix}_torque", "torque", "e", TORQUE,
                 "torque carried across the lash (zero in the gap)")
        return b


def resolve_backlash(
    location: str,
    params: BacklashParameters,
    *,
    shaft_stiffness: float | None,
    shaft_damping: float,
) -> Backlash:
    """The component for lash at ``location`` with the location's defaults filled in.

    Parameters
    ----------
    location : str
        One of :data:`LASH_LOCATIONS`.
    params : BacklashParameters
        Width and, optionally, contact stiffness and damping.
    shaft_stiffness, shaft_damping : float
        The driveshaft's stiffness [N m/rad] and damping [N m s/rad] (per axle), the
        contact values of driveshaft lash when ``params`` gives none. The lash of one
        side of a split axle is :meth:`Backlash.for_side` of the axle's.
    """
    if location not in LASH_LOCATIONS:
        raise ParameterError(
            f"lash location {location!r} is not allowed; expected one of "
            f"{', '.join(LASH_LOCATIONS)}"
        )
    if not isinstance(params, BacklashParameters):
        raise ParameterError(
            f"lash at {location!r}: expected BacklashParameters, got {type(params).__name__}"
        )
    if location == "driveshaft":
        k = params.contact_stiffness if params.contact_stiffness is not None else shaft_stiffness
        if k is None:  # pragma: no cover - driveshaft.stiffness is a required parameter
            raise ParameterError("driveshaft lash needs lash.contact_stiffness")
        d = params.contact_damping if params.contact_damping is not None else shaft_damping
        shared = params.contact_stiffness is None
        return Backlash(
            width=params.width,
            stiffness=k,
            damping=d,
            name="driveshaft_lash",
            symbols=(
                "b_S",
                "k_S" if shared else "k_lS",
                "R_Sv" if params.contact_damping is None else "d_lS",
            ),
            dotted=(
                "lash.driveshaft.width",
                "driveshaft.stiffness" if shared else "lash.driveshaft.contact_stiffness",
                "driveshaft.damping"
                if params.contact_damping is None
                else "lash.driveshaft.contact_damping",
            ),
            signal_prefix="driveshaft",
        )
    tag = {"gearbox": "g", "final_drive": "f"}[location]
    return Backlash(
        width=params.width,
        stiffness=(
            DEFAULT_CONTACT_STIFFNESS
            if params.contact_stiffness is None
            else params.contact_stiffness
        ),
        damping=(
            DEFAULT_CONTACT_DAMPING if params.contact_damping is None else params.contact_damping
        ),
        name=f"{location}_lash",
        symbols=(f"b_l{tag}", f"k_l{tag}", f"d_l{tag}"),
        dotted=(
            f"lash.{location}.width",
            f"lash.{location}.contact_stiffness",
            f"lash.{location}.contact_damping",
        ),
        signal_prefix=f"{location}_lash",
    )
