"""Gearboxes with their shafts: three-shaft lumping (Eqs 6.1, 6.2) and constant mesh (Problem 6.4).

Section 6.3.3, Figs 6.8 and 6.9; Problem 6.4, Fig P6.4.

In a constant-mesh gearbox every gear pair is always in mesh: the input shaft
drives the layshaft through the constant-mesh pair, and each layshaft gear turns
its partner, which spins freely on the output shaft until the selector (a dog
clutch) locks it to the shaft. In the bond graph each pair is a TF from the
layshaft's 1-junction to the 1-junction of its free gear; the selector is a bond
from the engaged gear's junction to the output shaft's, so a gear change moves
one bond and nothing else (Problem 6.4c). All shafts are rigid, so every inertia
but one is in derivative causality and the engine merges them into one, the
energy-equivalent sum of each inertia times (its speed / the reference speed)^2.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from drivetrain.bondgraph import Fragment
from drivetrain.components.base import Built
from drivetrain.errors import ParameterError
from drivetrain.parameters._fields import (
    Bound,
    ComponentParameters,
    Kind,
    parameter_error,
    spec,
)
from drivetrain.signals import ANGULAR_SPEED

__all__ = [
    "ConstantMeshGearbox",
    "ConstantMeshGearboxParameters",
    "Lumping",
    "ThreeShaftGearbox",
    "ThreeShaftGearboxParameters",
]


class Lumping(enum.StrEnum):
    """Where a three-shaft gearbox's inertia is placed (Fig 6.9)."""

    NONE = "none"
    """Each shaft keeps its inertia (Fig 6.8a); the engine merges them."""
    INPUT = "input"
    """One inertia I_B at the input shaft (Eq 6.1, Fig 6.9a)."""
    OUTPUT = "output"
    """One inertia I_C at the output shaft (Eq 6.2, Fig 6.9b)."""


def _bearings(frag: Fragment, b: Built, params, section: str) -> None:
    """Bearing friction at the input and output shafts, where given."""
    for end in ("input", "output"):
        value = getattr(params, f"{end}_damping")
        if value > 0:
            sym = "R_gin" if end == "input" else "R_gout"
            frag.add(f"{end}_friction", "R", b.bind(sym, value, f"{section}.{end}_damping"))
            frag.bond(end, f"{end}_friction")


_DAMPING_META = {
    "input_damping": "viscous friction of the input-shaft bearings; 0 = none",
    "output_damping": "viscous friction of the output-shaft bearings; 0 = none",
}


@dataclass(frozen=True, kw_only=True)
class ThreeShaftGearboxParameters(ComponentParameters):
    """Gearbox of input shaft, layshaft and output shaft (Section 6.3.3, Fig 6.8a)."""

    section = "three_shaft_gearbox"

    input_shaft_inertia: float = spec(
        unit="kg m^2", symbol="I_1", meaning="input shaft with its gears"
    )
    layshaft_inertia: float = spec(unit="kg m^2", symbol="I_2", meaning="layshaft with its gears")
    output_shaft_inertia: float = spec(
        unit="kg m^2", symbol="I_3", meaning="output shaft with its gears"
    )
    first_stage_ratio: float = spec(
        unit="-", symbol="n_1", meaning="input shaft speed / layshaft speed"
    )
    second_stage_ratio: float = spec(
        unit="-", symbol="n_2", meaning="layshaft speed / output shaft speed"
    )
    input_damping: float = spec(
        unit="N m s/rad",
        symbol="",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning=_DAMPING_META["input_damping"],
    )
    output_damping: float = spec(
        unit="N m s/rad",
        symbol="",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning=_DAMPING_META["output_damping"],
    )

    @property
    def ratio(self) -> float:
        """Overall ratio n = n_1 n_2 (input speed / output speed)."""
        return self.first_stage_ratio * self.second_stage_ratio


@dataclass(frozen=True)
class ThreeShaftGearbox:
    """Three-shaft gearbox, with its inertias where they are or lumped (Figs 6.8, 6.9).

    Ports ``in`` (input shaft 1-junction) and ``out`` (output shaft 1-junction).

    Parameters
    ----------
    params : ThreeShaftGearboxParameters
        I_1, I_2, I_3 [kg m^2] (symbols ``I_g1``, ``I_g2``, ``I_g3``), stage ratios
        n_1, n_2 [-] (``n_1``, ``n_2``) and bearing frictions (``R_gin``, ``R_gout``).
    lumping : {"none", "input", "output"}
        ``"none"``: three inertias joined by the TFs n_1 and n_2 (the engine merges
        them into the input shaft's); ``"input"``: I_B of Eq (6.1) at the input, then
        one TF n = n_1 n_2 (Fig 6.9a); ``"output"``: the TF, then I_C = n^2 I_B of
        Eq (6.2) at the output (Fig 6.9b). The lumped inertia is written in the
        symbols of the three shafts, so the equations show Eq (6.1) or (6.2).
    """

    params: ThreeShaftGearboxParameters
    lumping: Lumping | str = Lumping.NONE

    def build(self) -> Built:
        try:
            lumping = Lumping(self.lumping)
        except ValueError:
            allowed = ", ".join(repr(x.value) for x in Lumping)
            raise ParameterError(
                f"lumping = {self.lumping!r} is not allowed: expected one of {allowed}"
            ) from None
        p = self.params
        d = "three_shaft_gearbox"
        frag = Fragment("three_shaft_gearbox")
        b = Built(frag)
        i1 = b.bind("I_g1", p.input_shaft_inertia, f"{d}.input_shaft_inertia")
        i2 = b.bind("I_g2", p.layshaft_inertia, f"{d}.layshaft_inertia")
        i3 = b.bind("I_g3", p.output_shaft_inertia, f"{d}.output_shaft_inertia")
        n1 = b.bind("n_1", p.first_stage_ratio, f"{d}.first_stage_ratio")
        n2 = b.bind("n_2", p.second_stage_ratio, f"{d}.second_stage_ratio")
        frag.add("input", "1")
        frag.add("output", "1")
        if lumping is Lumping.NONE:
            frag.add("layshaft", "1")
            frag.add("input_inertia", "I", i1)
            frag.add("layshaft_inertia", "I", i2)
            frag.add("output_inertia", "I", i3)
            frag.add("first_stage", "TF", n1)
            frag.add("second_stage", "TF", n2)
            for t, h in [
                ("input", "input_inertia"),
                ("input", "first_stage"),
                ("first_stage", "layshaft"),
                ("layshaft", "layshaft_inertia"),
                ("layshaft", "second_stage"),
                ("second_stage", "output"),
                ("output", "output_inertia"),
            ]:
                frag.bond(t, h)
            b.priority.append("input_inertia")
            b.signal("layshaft_speed", "layshaft", "f", ANGULAR_SPEED, "speed of the layshaft")
        else:
            n = f"{n1}*{n2}"
            # Eq. (6.1): I_B = (n^2 I_1 + n_2^2 I_2 + I_3) / n^2; Eq. (6.2): I_C = n^2 I_B
            lumped_input = f"({n})**2*{i1} + {n2}**2*{i2} + {i3}"
            frag.add("ratio", "TF", n)
            frag.bond("input", "ratio")
            frag.bond("ratio", "output")
            if lumping is Lumping.INPUT:
                frag.add("inertia", "I", f"({lumped_input})/({n})**2")
                frag.bond("input", "inertia")
            else:
                frag.add("inertia", "I", f"({lumped_input})*{n1}**2*{n2}**2/({n})**2")
                frag.bond("output", "inertia")
            b.priority.append("inertia")
        _bearings(frag, b, p, d)
        frag.expose("in", "input")
        frag.expose("out", "output")
        b.signal("gearbox_output_speed", "output", "f", ANGULAR_SPEED,
                 "speed of the gearbox output shaft")
        return b


@dataclass(frozen=True, kw_only=True)
class ConstantMeshGearboxParameters(ComponentParameters):
    """Constant-mesh gearbox with a layshaft (Problem 6.4, Fig P6.4)."""

    section = "constant_mesh_gearbox"

    input_inertia: float = spec(
        unit="kg m^2", symbol="I_in", meaning="input shaft with its constant-mesh gear"
    )
    layshaft_inertia: float = spec(
        unit="kg m^2", symbol="I_lay", meaning="layshaft with all the gears fixed on it"
    )
    output_inertia: float = spec(
        unit="kg m^2", symbol="I_out", meaning="output shaft with the selector hubs and sleeves"
    )
    constant_mesh_ratio: float = spec(
        unit="-", symbol="n_0", meaning="input shaft speed / layshaft speed"
    )
    pair_ratios: tuple[float, ...] = spec(
        unit="-",
        symbol="n_i",
        kind=Kind.NUMBER_LIST,
        meaning="layshaft speed / speed of the free gear of each pair, gear 1 first",
    )
    gear_inertias: tuple[float, ...] = spec(
        unit="kg m^2",
        symbol="I_i",
        kind=Kind.NUMBER_LIST,
        meaning="inertia of the free (output-shaft) gear of each pair, gear 1 first",
    )
    input_damping: float = spec(
        unit="N m s/rad",
        symbol="",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning=_DAMPING_META["input_damping"],
    )
    output_damping: float = spec(
        unit="N m s/rad",
        symbol="",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning=_DAMPING_META["output_damping"],
    )

    def _check_consistency(self) -> None:
        n = len(self.pair_ratios)
        if len(self.gear_inertias) != n:
            raise parameter_error(
                f"{self.section}.gear_inertias",
                list(self.gear_inertias),
                f"one inertia per entry of {self.section}.pair_ratios ({n} values)",
                "kg m^2",
            )

    @property
    def gears(self) -> int:
        """Number of forward gears."""
        return len(self.pair_ratios)

    def overall_ratio(self, gear: int) -> float:
        """Input speed / output speed in a gear (1-based): n_0 n_gear."""
        return self.constant_mesh_ratio * self.pair_ratios[_check_gear(gear, self.gears) - 1]


def _check_gear(gear: int, count: int) -> int:
    if isinstance(gear, bool) or not isinstance(gear, int) or not 1 <= gear <= count:
        raise ParameterError(f"gear = {gear!r} does not exist; allowed: 1 to {count}")
    return gear


@dataclass(frozen=True)
class ConstantMeshGearbox:
    """Constant-mesh gearbox with every pair in mesh and one engaged (Problem 6.4).

    Ports ``in`` (input shaft 1-junction) and ``out`` (output shaft 1-junction).

    Parameters
    ----------
    params : ConstantMeshGearboxParameters
        Shaft and gear inertias [kg m^2] (symbols ``I_gin``, ``I_lay``, ``I_gout``,
        ``I_gear<i>``), ratios [-] (``n_0``, ``n_pair<i>``) and bearing frictions
        (``R_gin``, ``R_gout``).
    gear : int
        The engaged gear (1-based): the selector bond joins the junction of its
        free gear to the output shaft.

    Notes
    -----
    With gear j engaged, free gear i turns at w_in / (n_0 n_i) and the output shaft
    at w_in / (n_0 n_j); the merged inertia at the input shaft is
    I_in + I_lay / n_0^2 + sum_i I_i / (n_0 n_i)^2 + I_out / (n_0 n_j)^2.
    """

    params: ConstantMeshGearboxParameters
    gear: int = 1

    def build(self) -> Built:
        p = self.params
        gear = _check_gear(self.gear, p.gears)
        d = "constant_mesh_gearbox"
        frag = Fragment("constant_mesh_gearbox")
        b = Built(frag)
        frag.add("input", "1")
        frag.add("input_inertia", "I", b.bind("I_gin", p.input_inertia, f"{d}.input_inertia"))
        frag.add(
            "constant_mesh", "TF", b.bind("n_0", p.constant_mesh_ratio, f"{d}.constant_mesh_ratio")
        )
        frag.add("layshaft", "1")
        frag.add(
            "layshaft_inertia", "I", b.bind("I_lay", p.layshaft_inertia, f"{d}.layshaft_inertia")
        )
        frag.add("output", "1")
        frag.add("output_inertia", "I", b.bind("I_gout", p.output_inertia, f"{d}.output_inertia"))
        for t, h in [
            ("input", "input_inertia"),
            ("input", "constant_mesh"),
            ("constant_mesh", "layshaft"),
            ("layshaft", "layshaft_inertia"),
            ("output", "output_inertia"),
        ]:
            frag.bond(t, h)
        for i in range(1, p.gears + 1):
            ratio = b.bind(f"n_pair{i}", p.pair_ratios[i - 1], f"{d}.pair_ratios[{i}]")
            inertia = b.bind(f"I_gear{i}", p.gear_inertias[i - 1], f"{d}.gear_inertias[{i}]")
            frag.add(f"pair{i}", "TF", ratio)
            frag.add(f"gear{i}", "1")
            frag.add(f"gear_inertia{i}", "I", inertia)
            frag.bond("layshaft", f"pair{i}")
            frag.bond(f"pair{i}", f"gear{i}")
            frag.bond(f"gear{i}", f"gear_inertia{i}")
        # the selector: the engaged gear turns with the output shaft
        frag.bond(f"gear{gear}", "output")
        _bearings(frag, b, p, d)
        frag.expose("in", "input")
        frag.expose("out", "output")
        b.priority.append("input_inertia")
        b.signal("layshaft_speed", "layshaft", "f", ANGULAR_SPEED, "speed of the layshaft")
        b.signal("gearbox_output_speed", "output", "f", ANGULAR_SPEED,
                 "speed of the gearbox output shaft")
        return b
