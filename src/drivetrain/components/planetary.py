"""Planetary (epicyclic) gear set with one member held: sun, ring and carrier.

Problem 6.6 of the chapter. The kinematics are Willis' equation

    w_s N_s + w_r N_r = (N_s + N_r) w_c,

so the carrier speed is a weighted sum of the sun and ring speeds. In a bond graph
a weighted sum of flows is a 0-junction fed by two transformers: the sun's TF of
ratio (N_s + N_r)/N_s and the ring's TF of ratio (N_s + N_r)/N_r deliver the flows
N_s w_s/(N_s + N_r) and N_r w_r/(N_s + N_r), which the 0-junction adds into the
carrier speed. Its common effort is the carrier torque T_c, and the transformers
give the lossless torque balance T_s/N_s = T_r/N_r = T_c/(N_s + N_r). The held
member's 1-junction gets a zero-flow source, whose effort is the reaction torque.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import sympy as sp

from drivetrain.bondgraph import BondGraph, Fragment, symbol
from drivetrain.components.base import Built
from drivetrain.errors import ParameterError
from drivetrain.parameters._fields import (
    Bound,
    ComponentParameters,
    Kind,
    parameter_error,
    spec,
)
from drivetrain.signals import ANGULAR_SPEED, TORQUE

__all__ = [
    "Member",
    "PlanetaryGearSet",
    "PlanetaryParameters",
    "planetary_ratio",
]


class Member(enum.StrEnum):
    """A member of a planetary gear set."""

    SUN = "sun"
    RING = "ring"
    CARRIER = "carrier"


# the input member of each case of Problem 6.6: (a) carrier held, T_R input and T_S
# output; (b) sun held, T_R input and T_C output; (c) ring held, T_S input and T_C output
_DEFAULT_INPUT = {Member.CARRIER: Member.RING, Member.SUN: Member.RING, Member.RING: Member.SUN}
_SYMBOLS = {"sun_teeth": "N_sun", "ring_teeth": "N_ring"}


@dataclass(frozen=True, kw_only=True)
class PlanetaryParameters(ComponentParameters):
    """Simple planetary gear set (Problem 6.6, Fig P6.6)."""

    section = "planetary"

    sun_teeth: int = spec(
        unit="-", symbol="N_s", kind=Kind.INTEGER, meaning="number of teeth of the sun gear"
    )
    ring_teeth: int = spec(
        unit="-",
        symbol="N_r",
        kind=Kind.INTEGER,
        meaning="number of teeth of the ring (annulus) gear, more than the sun's",
    )
    sun_inertia: float = spec(
        unit="kg m^2",
        symbol="I_sun",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="inertia of the sun gear and its shaft; 0 = none",
    )
    ring_inertia: float = spec(
        unit="kg m^2",
        symbol="I_ring",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="inertia of the ring gear and its shaft; 0 = none",
    )
    carrier_inertia: float = spec(
        unit="kg m^2",
        symbol="I_carrier",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="inertia of the carrier with the planets' orbital motion; 0 = none",
    )

    def _check_consistency(self) -> None:
        if self.ring_teeth <= self.sun_teeth:
            raise parameter_error(
                "planetary.ring_teeth",
                self.ring_teeth,
                f"more teeth than the sun gear (planetary.sun_teeth = {self.sun_teeth})",
            )


def _member(value: Member | str, name: str) -> Member:
    try:
        return Member(value)
    except ValueError:
        allowed = ", ".join(repr(m.value) for m in Member)
        raise ParameterError(
            f"{name} = {value!r} is not allowed: expected one of {allowed}"
        ) from None


def _willis_coefficients(sun_teeth, ring_teeth) -> dict[Member, object]:
    # Willis: N_s w_s + N_r w_r - (N_s + N_r) w_c = 0
    return {
        Member.SUN: sun_teeth,
        Member.RING: ring_teeth,
        Member.CARRIER: -(sun_teeth + ring_teeth),
    }


def planetary_ratio(
    sun_teeth, ring_teeth, fixed: Member | str, input_member: Member | str | None = None
):
    """Speed ratio w_in / w_out of a planetary set with one member held.

    Parameters
    ----------
    sun_teeth, ring_teeth : int, float or sympy.Expr
        N_s and N_r [-].
    fixed : {"sun", "ring", "carrier"}
        The held member.
    input_member : {"sun", "ring", "carrier"}, optional
        The driving member; default as in Problem 6.6 (ring when the carrier or the
        sun is held, sun when the ring is held). The output is the remaining member.

    Returns
    -------
    float or sympy.Expr
        n = w_in / w_out [-] (the TF convention of the bond-graph engine).

    Notes
    -----
    With the held member at rest, Willis' equation c_s w_s + c_r w_r + c_c w_c = 0
    (c_s = N_s, c_r = N_r, c_c = -(N_s + N_r)) leaves c_in w_in + c_out w_out = 0,
    so n = -c_out / c_in: -N_s/N_r (carrier held, ring to sun), (N_s + N_r)/N_r (sun
    held, ring to carrier) and (N_s + N_r)/N_s (ring held, sun to carrier).
    """
    held = _member(fixed, "fixed")
    driver = _DEFAULT_INPUT[held] if input_member is None else _member(input_member, "input")
    if driver is held:
        raise ParameterError(f"input = {driver.value!r} is the held member; choose another one")
    driven = next(m for m in Member if m not in (held, driver))
    c = _willis_coefficients(sun_teeth, ring_teeth)
    return -c[driven] / c[driver]


@dataclass(frozen=True)
class PlanetaryGearSet:
    """Planetary gear set with one member held (Problem 6.6).

    Ports ``in`` and ``out`` are the 1-junctions of the driving and the driven
    member; ``sun``, ``ring`` and ``carrier`` name all three junctions. The held
    member's junction carries a zero-flow source; its inertia, if given, stores no
    energy and is left out.

    Parameters
    ----------
    params : PlanetaryParameters
        Tooth numbers N_s, N_r [-] (symbols ``N_sun``, ``N_ring``) and the member
        inertias [kg m^2] (``I_sun``, ``I_ring``, ``I_carrier``).
    fixed : {"carrier", "sun", "ring"}
        The held member.
    input : {"sun", "ring", "carrier"}, optional
        The driving member (port ``in``); default as in Problem 6.6.

    Notes
    -----
    The TF of the sun has ratio (N_s + N_r)/N_s and that of the ring
    (N_s + N_r)/N_r; both feed a 0-junction whose flow balance is Willis' equation
    and whose effort is the carrier torque. Each transformer is lossless, so the
    set conserves power: T_s w_s + T_r w_r + T_c w_c = 0 for the torques applied to it.
    """

    params: PlanetaryParameters
    fixed: Member | str = Member.CARRIER
    input: Member | str | None = None

    @property
    def held(self) -> Member:
        """The held member."""
        return _member(self.fixed, "fixed")

    @property
    def input_member(self) -> Member:
        """The driving member (port ``in``)."""
        held = self.held
        driver = _DEFAULT_INPUT[held] if self.input is None else _member(self.input, "input")
        if driver is held:
            raise ParameterError(
                f"input = {driver.value!r} is the held member (fixed = {held.value!r}); "
                "choose another one"
            )
        return driver

    @property
    def output_member(self) -> Member:
        """The driven member (port ``out``)."""
        return next(m for m in Member if m not in (self.held, self.input_member))

    @property
    def effective_ratio(self) -> float:
        """n = w_in / w_out [-] from Willis' equation (see :func:`planetary_ratio`)."""
        p = self.params
        return float(planetary_ratio(p.sun_teeth, p.ring_teeth, self.held, self.input_member))

    def build(self) -> Built:
        p = self.params
        held, driver, driven = self.held, self.input_member, self.output_member
        frag = Fragment("planetary")
        b = Built(frag)
        n_s = b.bind(_SYMBOLS["sun_teeth"], p.sun_teeth, "planetary.sun_teeth")
        n_r = b.bind(_SYMBOLS["ring_teeth"], p.ring_teeth, "planetary.ring_teeth")
        for m in Member:
            frag.add(m.value, "1")
        # Willis' equation as a flow balance (module docstring)
        frag.add("sun_mesh", "TF", f"({n_s} + {n_r})/{n_s}")
        frag.add("ring_mesh", "TF", f"({n_s} + {n_r})/{n_r}")
        frag.add("carrier_torque", "0")
        frag.bond("sun", "sun_mesh")
        frag.bond("sun_mesh", "carrier_torque")
        frag.bond("ring", "ring_mesh")
        frag.bond("ring_mesh", "carrier_torque")
        frag.bond("carrier_torque", "carrier")
        frag.add("held", "Sf", 0)
        frag.bond("held", held.value)
        inertias = {
            Member.SUN: ("I_sun", p.sun_inertia),
            Member.RING: ("I_ring", p.ring_inertia),
            Member.CARRIER: ("I_carrier", p.carrier_inertia),
        }
        for m in (driver, driven):
            sym, value = inertias[m]
            if value > 0:
                frag.add(
                    f"{m.value}_inertia", "I", b.bind(sym, value, f"planetary.{m.value}_inertia")
                )
                frag.bond(m.value, f"{m.value}_inertia")
                b.priority.append(f"{m.value}_inertia")
        frag.expose("in", driver.value)
        frag.expose("out", driven.value)
        for m in Member:
            frag.expose(m.value, m.value)
        for m in (driver, driven):
            b.signal(f"planetary_{m.value}_speed", m.value, "f", ANGULAR_SPEED,
                     f"speed of the planetary set's {m.value}")
        b.signal("planetary_reaction_torque", "held", "e", TORQUE,
                 "reaction torque on the held member of the planetary set")
        return b

    def derive_effective_ratio(self) -> sp.Expr:
        """The ratio w_in / w_out derived from the bond graph, in N_sun and N_ring.

        The input member is driven by a flow source and the output left free; the
        engine's flow at the output junction divided into the input speed is the
        ratio, so this checks the graph's kinematics independently of
        :func:`planetary_ratio`.
        """
        graph = BondGraph("planetary_ratio")
        ports = graph.add_fragment(self.build().fragment, "planetary")
        graph.add("speed", "Sf", signal="w_in")
        graph.bond("speed", ports["in"])
        eq = graph.equations()
        return sp.simplify(symbol("w_in") / eq.flow(ports["out"]))
