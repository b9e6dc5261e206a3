"""Slider-crank engines: one cylinder (Problem 6.1) and crank trains of N cylinders (6.2, 6.3).

The piston moves s(theta) from top dead centre when the crank turns by theta:

    s = r (1 - cos theta) + l - sqrt(l^2 - r^2 sin^2 theta)

(crank radius r, connecting-rod length l). Its velocity is ds/dt = (ds/dtheta) w,
with the exact kinematic ratio

    ds/dtheta = r sin theta (1 + r cos theta / sqrt(l^2 - r^2 sin^2 theta)).

In the bond graph the ratio is the modulus of an MTF from the piston's 1-junction
(gas force in, piston speed) to the crank's 1-junction (torque, crank speed): with
the engine's convention f_in = n f_out the piston speed is n w, and the torque on
the crank is n F. The modulus depends on the crank angle, an extra state that
integrates the crank speed (:meth:`BondGraph.add_integrator`). The reciprocating
mass then sits in derivative causality: it moves with the crank, and the derived
equation is Lagrange's for the angle-dependent inertia J + m (ds/dtheta)^2.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from drivetrain.bondgraph import Fragment, symbol
from drivetrain.components.base import Built
from drivetrain.errors import ParameterError
from drivetrain.parameters._fields import (
    Bound,
    ComponentParameters,
    Kind,
    parameter_error,
    spec,
)
from drivetrain.signals import ANGLE, ANGULAR_SPEED, FORCE, SPEED

__all__ = [
    "CrankTrain",
    "CrankTrainParameters",
    "SingleCylinderEngine",
    "SliderCrankParameters",
    "crank_angles_from_firing_order",
    "piston_displacement",
    "slider_crank_ratio",
]


def _symbolic(*values) -> bool:
    return any(isinstance(v, sp.Basic) for v in values)


def piston_displacement(theta, crank_radius, rod_length):
    """Piston travel from top dead centre s(theta) [m].

    Parameters
    ----------
    theta : float, array or sympy.Expr
        Crank angle from top dead centre [rad].
    crank_radius, rod_length : float or sympy.Expr
        r and l [m], l > r.

    Notes
    -----
    s = r (1 - cos theta) + l - sqrt(l^2 - r^2 sin^2 theta), from the triangle of
    crank, rod and cylinder axis (crank pin at r (sin, cos), rod of length l).
    """
    r, l = crank_radius, rod_length
    if _symbolic(theta, r, l):
        return r * (1 - sp.cos(theta)) + l - sp.sqrt(l**2 - r**2 * sp.sin(theta) ** 2)
    th = np.asarray(theta, dtype=float)
    return r * (1 - np.cos(th)) + l - np.sqrt(l**2 - r**2 * np.sin(th) ** 2)


def slider_crank_ratio(theta, crank_radius, rod_length):
    """Kinematic ratio ds/dtheta of the slider crank [m/rad].

    Same arguments as :func:`piston_displacement`.

    Notes
    -----
    ds/dtheta = r sin theta + r^2 sin theta cos theta / sqrt(l^2 - r^2 sin^2 theta):
    the derivative of the displacement, zero at both dead centres.
    """
    r, l = crank_radius, rod_length
    if _symbolic(theta, r, l):
        s, c = sp.sin(theta), sp.cos(theta)
        return r * s + r**2 * s * c / sp.sqrt(l**2 - r**2 * s**2)
    th = np.asarray(theta, dtype=float)
    s, c = np.sin(th), np.cos(th)
    return r * s + r**2 * s * c / np.sqrt(l**2 - r**2 * s**2)


def crank_angles_from_firing_order(firing_order: Sequence[int]) -> tuple[float, ...]:
    """Throw angles of an evenly firing four-stroke engine from its firing order.

    Parameters
    ----------
    firing_order : sequence of int
        Cylinder numbers (1-based) in the order they fire, e.g. ``(1, 3, 4, 2)``.

    Returns
    -------
    tuple of float
        phi_i [rad] in [0, 2 pi) for cylinder i = 1..N: piston i is at top dead
        centre when theta + phi_i is a multiple of 2 pi (theta is the angle of
        cylinder 1).

    Notes
    -----
    A four-stroke cycle lasts two turns, so even firing spaces the N firings by
    4 pi / N. The k-th cylinder in the order (k = 0, 1, ...) reaches firing top
    dead centre at theta = 4 pi k / N, hence phi = -4 pi k / N (mod 2 pi). For
    1-3-4-2 that is (0, pi, pi, 0), the usual inline-four crank.
    """
    order = list(firing_order)
    n = len(order)
    if n == 0 or sorted(order) != list(range(1, n + 1)):
        raise ParameterError(
            f"firing_order = {order!r} is not allowed: expected each cylinder number "
            f"1 to {max(n, 1)} exactly once"
        )
    angles = [0.0] * n
    for k, cylinder in enumerate(order):
        angles[cylinder - 1] = (-4.0 * math.pi * k / n) % (2.0 * math.pi)
    return tuple(angles)


@dataclass(frozen=True, kw_only=True)
class SliderCrankParameters(ComponentParameters):
    """Single-cylinder engine (Problem 6.1, Fig P6.1)."""

    section = "slider_crank"

    crank_radius: float = spec(unit="m", symbol="r", meaning="crank throw radius (half the stroke)")
    rod_length: float = spec(
        unit="m",
        symbol="l",
        meaning="connecting-rod length, centre to centre, more than the radius",
    )
    reciprocating_mass: float = spec(
        unit="kg",
        symbol="m",
        meaning="piston, pin and the reciprocating share of the connecting rod",
    )
    crank_inertia: float = spec(
        unit="kg m^2",
        symbol="J",
        meaning="crankshaft with flywheel and the rotating share of the connecting rod",
    )
    crank_damping: float = spec(
        unit="N m s/rad",
        symbol="R_c",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="viscous friction of the main bearings; 0 = none",
    )
    piston_friction: float = spec(
        unit="N s/m",
        symbol="R_p",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="viscous friction of the piston in its bore; 0 = none",
    )

    def _check_consistency(self) -> None:
        _check_rod(self.section, self.crank_radius, self.rod_length)


def _check_rod(section: str, radius: float, length: float) -> None:
    # at l <= r the rod cannot follow the crank pin: the square root turns imaginary
    if length <= radius:
        raise parameter_error(
            f"{section}.rod_length",
            length,
            f"a length > {section}.crank_radius = {radius}",
            "m",
        )


@dataclass(frozen=True, kw_only=True)
class CrankTrainParameters(ComponentParameters):
    """Multi-cylinder crank train (Problems 6.2 and 6.3, Figs P6.2, P6.3).

    The cylinders are equal; the throws differ in angle only.
    """

    section = "crank_train"

    crank_angles: tuple[float, ...] = spec(
        unit="rad",
        symbol="phi",
        kind=Kind.NUMBER_LIST,
        bound=Bound.FINITE,
        meaning="angle phi_i of each throw: piston i is at top dead centre when "
        "theta + phi_i = 0 (one entry per cylinder, cylinder 1 first)",
    )
    crank_radius: float = spec(unit="m", symbol="r", meaning="crank throw radius")
    rod_length: float = spec(
        unit="m", symbol="l", meaning="connecting-rod length, more than the radius"
    )
    reciprocating_mass: float = spec(
        unit="kg", symbol="m", meaning="reciprocating mass of one cylinder"
    )
    throw_inertia: float = spec(
        unit="kg m^2", symbol="J_t", meaning="inertia of one throw with its crank webs"
    )
    flywheel_inertia: float = spec(
        unit="kg m^2", symbol="J_f", meaning="flywheel at the output end of the crankshaft"
    )
    crank_damping: float = spec(
        unit="N m s/rad",
        symbol="R_c",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="viscous bearing friction of each throw; 0 = none",
    )
    piston_friction: float = spec(
        unit="N s/m",
        symbol="R_p",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="viscous friction of each piston; 0 = none",
    )
    crank_stiffness: float | None = spec(
        unit="N m/rad",
        symbol="k_c",
        optional=True,
        meaning="torsional stiffness of the crankshaft between neighbouring throws and "
        "from the last throw to the flywheel; absent = rigid crankshaft",
    )
    crank_twist_damping: float = spec(
        unit="N m s/rad",
        symbol="R_k",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="material damping in parallel with each crankshaft spring",
    )

    def _check_consistency(self) -> None:
        _check_rod(self.section, self.crank_radius, self.rod_length)

    @property
    def cylinders(self) -> int:
        """Number of cylinders N."""
        return len(self.crank_angles)


def _add_cylinder(
    frag: Fragment,
    b: Built,
    tag: str,
    crank: str,
    angle: sp.Expr,
    geometry: tuple[str, str, str, str],
    piston_friction: float,
) -> None:
    """Gas force, piston mass and friction, and the slider-crank MTF onto ``crank``."""
    r, l, m, rp = geometry
    frag.add(f"gas{tag}", "Se", signal=f"F_g{tag}")
    frag.add(f"piston{tag}", "1")
    frag.add(f"piston_mass{tag}", "I", m)
    frag.add(f"slider_crank{tag}", "MTF", slider_crank_ratio(angle, symbol(r), symbol(l)))
    frag.bond(f"gas{tag}", f"piston{tag}")
    frag.bond(f"piston{tag}", f"piston_mass{tag}")
    if piston_friction > 0:
        frag.add(f"piston_friction{tag}", "R", rp)
        frag.bond(f"piston{tag}", f"piston_friction{tag}")
    frag.bond(f"piston{tag}", f"slider_crank{tag}")
    frag.bond(f"slider_crank{tag}", crank)
    which = f"piston {tag}" if tag else "the piston"
    b.signal(f"piston_speed{tag}", f"piston{tag}", "f", SPEED, f"speed of {which}")
    b.signal(f"gas_force{tag}", f"gas{tag}", "e", FORCE, f"gas force on {which}")


@dataclass(frozen=True)
class SingleCylinderEngine:
    """Single-cylinder slider-crank engine (Problem 6.1).

    Elements: the gas force ``F_g`` (an input signal [N]) as an Se on the piston's
    1-junction, the reciprocating mass ``m`` (I) and the piston friction ``R_p`` (R)
    there, the slider-crank MTF with modulus ds/dtheta(theta), and on the crank's
    1-junction the crank inertia ``J`` (I) and bearing friction ``R_c`` (R). The
    crank angle ``theta`` [rad] is an integrator state on the crank junction.
    Port ``out`` is the crank junction.

    Parameters
    ----------
    params : SliderCrankParameters
        Geometry r, l [m], masses and frictions (symbols ``r_cr``, ``l_cr``,
        ``m_rec``, ``J_cr``, ``R_cr``, ``R_pis``).
    angle_state : str
        Name of the crank-angle state.

    Notes
    -----
    States (Problem 6.1c): the crank momentum p = J w and the crank angle theta;
    the piston mass is in derivative causality. The equation of motion is
    (J + m s'^2) dw/dt + m s' s'' w^2 = s' (F_g - R_p s' w) - R_c w with s' = ds/dtheta.
    """

    params: SliderCrankParameters
    angle_state: str = "theta"

    def build(self) -> Built:
        p = self.params
        frag = Fragment("single_cylinder")
        b = Built(frag)
        geometry = (
            b.bind("r_cr", p.crank_radius, "slider_crank.crank_radius"),
            b.bind("l_cr", p.rod_length, "slider_crank.rod_length"),
            b.bind("m_rec", p.reciprocating_mass, "slider_crank.reciprocating_mass"),
            b.bind(
                "R_pis",
                p.piston_friction if p.piston_friction > 0 else None,
                "slider_crank.piston_friction",
            ),
        )
        frag.add("crank", "1")
        frag.add(
            "crank_inertia", "I", b.bind("J_cr", p.crank_inertia, "slider_crank.crank_inertia")
        )
        frag.bond("crank", "crank_inertia")
        if p.crank_damping > 0:
            frag.add(
                "crank_friction", "R", b.bind("R_cr", p.crank_damping, "slider_crank.crank_damping")
            )
            frag.bond("crank", "crank_friction")
        _add_cylinder(frag, b, "", "crank", symbol(self.angle_state), geometry, p.piston_friction)
        frag.graph.add_integrator(self.angle_state, "crank")
        frag.expose("out", "crank")
        b.signal("crank_speed", "crank", "f", ANGULAR_SPEED, "speed of the crankshaft")
        b.priority.append("crank_inertia")
        return b


@dataclass(frozen=True)
class CrankTrain:
    """N-cylinder crank train (Problems 6.2 and 6.3).

    Cylinder i (1-based tag ``i``) has the gas force input ``F_g<i>`` [N], its
    piston 1-junction with mass and friction, and its slider-crank MTF with modulus
    ds/dtheta(theta_i + phi_i) onto the junction of throw i (inertia ``J_t``,
    friction ``R_c``). With a rigid crankshaft every throw and the flywheel share
    one 1-junction (their inertias merge), with one angle state; with
    ``crank_stiffness`` a spring (and damper) on a common-flow joint joins each
    throw to the next and the last throw to the flywheel, and each throw has its
    own angle ``<angle_state>_<i>``. Port ``out`` is the flywheel's junction.

    Parameters
    ----------
    params : CrankTrainParameters
        Crank angles phi_i [rad] (symbols ``phi_<i>``), geometry and inertias
        (``r_cr``, ``l_cr``, ``m_rec``, ``J_thr``, ``J_fw``, ``R_cr``, ``R_pis``,
        ``k_cr``, ``R_kcr``).
    angle_state : str
        Name (prefix) of the crank-angle state(s).

    Notes
    -----
    Rigid crankshaft: the angle-dependent inertia is
    J(theta) = N J_t + J_f + m sum_i s'(theta + phi_i)^2. The engine eliminates the
    N piston masses with one linear solve; its symbolic result grows quickly with N
    (fine for two cylinders, large for four), while the elastic crank keeps each
    piston on its own throw and stays compact.
    """

    params: CrankTrainParameters
    angle_state: str = "theta"

    @property
    def rigid(self) -> bool:
        """True without a crankshaft stiffness."""
        return self.params.crank_stiffness is None

    def build(self) -> Built:
        p = self.params
        d = "crank_train"
        frag = Fragment("crank_train")
        b = Built(frag)
        geometry = (
            b.bind("r_cr", p.crank_radius, f"{d}.crank_radius"),
            b.bind("l_cr", p.rod_length, f"{d}.rod_length"),
            b.bind("m_rec", p.reciprocating_mass, f"{d}.reciprocating_mass"),
            b.bind(
                "R_pis",
                p.piston_friction if p.piston_friction > 0 else None,
                f"{d}.piston_friction",
            ),
        )
        frag.add("flywheel", "1")
        frag.add(
            "flywheel_inertia", "I", b.bind("J_fw", p.flywheel_inertia, f"{d}.flywheel_inertia")
        )
        frag.bond("flywheel", "flywheel_inertia")
        b.priority.append("flywheel_inertia")
        n = p.cylinders
        for i in range(1, n + 1):
            throw = "flywheel" if self.rigid else f"throw{i}"
            angle_name = self.angle_state if self.rigid else f"{self.angle_state}_{i}"
            if not self.rigid:
                frag.add(throw, "1")
                frag.graph.add_integrator(angle_name, throw)
                b.signal(f"throw_speed{i}", throw, "f", ANGULAR_SPEED, f"speed of crank throw {i}")
            frag.add(
                f"throw_inertia{i}", "I", b.bind("J_thr", p.throw_inertia, f"{d}.throw_inertia")
            )
            frag.bond(throw, f"throw_inertia{i}")
            if p.crank_damping > 0:
                frag.add(
                    f"throw_friction{i}", "R", b.bind("R_cr", p.crank_damping, f"{d}.crank_damping")
                )
                frag.bond(throw, f"throw_friction{i}")
            phase = b.bind(f"phi_{i}", p.crank_angles[i - 1], f"{d}.crank_angles[{i}]")
            _add_cylinder(
                frag,
                b,
                str(i),
                throw,
                symbol(angle_name) + symbol(phase),
                geometry,
                p.piston_friction,
            )
        if self.rigid:
            frag.graph.add_integrator(self.angle_state, "flywheel")
        else:
            ends = [f"throw{i}" for i in range(1, n + 1)] + ["flywheel"]
            for i, (left, right) in enumerate(zip(ends, ends[1:], strict=False), start=1):
                self._add_spring(frag, b, i, left, right)
        frag.expose("out", "flywheel")
        b.signal("crank_speed", "flywheel", "f", ANGULAR_SPEED,
                 "speed of the flywheel end of the crank")
        return b

    def _add_spring(self, frag: Fragment, b: Built, i: int, left: str, right: str) -> None:
        p = self.params
        frag.add(f"crank_torque{i}", "0")
        frag.add(f"crank_twist{i}", "1")
        frag.add(
            f"crank_spring{i}",
            "C",
            b.bind("k_cr", p.crank_stiffness, "crank_train.crank_stiffness"),
        )
        frag.bond(left, f"crank_torque{i}")
        frag.bond(f"crank_torque{i}", f"crank_twist{i}")
        frag.bond(f"crank_twist{i}", f"crank_spring{i}")
        if p.crank_twist_damping > 0:
            frag.add(
                f"crank_damper{i}",
                "R",
                b.bind("R_kcr", p.crank_twist_damping, "crank_train.crank_twist_damping"),
            )
            frag.bond(f"crank_twist{i}", f"crank_damper{i}")
        frag.bond(f"crank_torque{i}", right)
        b.signal(f"crank_twist{i}", f"crank_spring{i}", "q", ANGLE,
                 f"twist of crankshaft section {i}")
