"""Bond-graph elements.

Conventions (pinned by tests, see ``docs/bondgraph.md``):

* ``I``: the value is the inertia, ``f = p / I``; a non-linear law gives ``f`` as an
  expression of ``p``.
* ``C``: the value is the stiffness, ``e = k q`` (the chapter writes ``k_2 q_2``); a
  non-linear law gives ``e`` as an expression of ``q``.
* ``R``: the value is the resistance, ``e = R f``; a non-linear law gives ``e`` as an
  expression of ``f`` (or ``f`` as an expression of ``e``).
* ``TF`` ratio ``n``: ``f_in = n f_out`` and ``e_out = n e_in`` (the chapter's gear
  ratio: engine speed = n x wheel speed).
* ``GY`` modulus ``r``: ``e_in = r f_out`` and ``e_out = r f_in``.
* ``MTF``/``MGY``: as TF/GY with a modulus that is an expression of input signals,
  parameters and states.
* ``DTF`` (section 6.3.5): ``e_L = e_R = e_in / 2`` and ``f_L + f_R = 2 f_in``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp

from drivetrain.bondgraph.expressions import symbol
from drivetrain.errors import BondGraphError

__all__ = [
    "ELEMENT_TYPES",
    "ONE_PORTS",
    "SOURCES",
    "STORAGE",
    "TWO_PORTS",
    "JUNCTIONS",
    "Element",
    "symbol",  # defined in drivetrain.bondgraph.expressions
]

SOURCES = ("Se", "Sf")
STORAGE = ("I", "C")
ONE_PORTS = ("Se", "Sf", "I", "C", "R")
TWO_PORTS = ("TF", "GY", "MTF", "MGY")
JUNCTIONS = ("0", "1")
ELEMENT_TYPES = ONE_PORTS + TWO_PORTS + ("DTF",) + JUNCTIONS

def _number(name: str, value: sp.Expr) -> float | None:
    """A numeric value as a float (``None`` for a symbolic one); it must be finite and real.

    The sign checks compare floats: sympy cannot always decide the sign of an exact
    constant (``sin(pi/7)**2 + cos(pi/7)**2 - 1``) and would raise a bare TypeError.
    """
    if not value.is_number:
        return None
    try:
        number = complex(value.evalf(30)) if value.is_real is True else complex("nan")
    except (TypeError, ValueError, OverflowError):
        number = complex("nan")
    if number.imag != 0 or not math.isfinite(number.real):
        # nan, infinities and complex numbers would fail (or mislead) the sign checks
        raise BondGraphError(
            f"element {name!r}: value must be a finite real number, got {value}"
        )
    return number.real


@dataclass(frozen=True)
class Element:
    """One bond-graph element.

    Parameters
    ----------
    name : str
        Unique name in its graph.
    kind : str
        One of ``Se, Sf, I, C, R, TF, GY, MTF, MGY, DTF, 0, 1``.
    value : sympy.Expr or None
        Inertia [kg m^2 or kg], stiffness [N m/rad or N/m], resistance, ratio or
        modulus; for a source, a constant effort or flow. ``None`` for a source means
        an input signal named after the element.
    law : sympy.Expr or None
        Non-linear constitutive law of the port variable (``p`` for I, ``q`` for C,
        ``f`` or ``e`` for R), instead of ``value``.
    """

    name: str
    kind: str
    value: sp.Expr | None = None
    law: sp.Expr | None = None

    def __post_init__(self):
        if self.kind not in ELEMENT_TYPES:
            raise BondGraphError(
                f"element {self.name!r}: unknown type {self.kind!r}; "
                f"allowed: {', '.join(ELEMENT_TYPES)}"
            )
        if self.value is not None and self.law is not None:
            raise BondGraphError(f"element {self.name!r}: give either a value or a law, not both")
        if self.kind in ("I", "C", "R") and self.value is None and self.law is None:
            raise BondGraphError(f"element {self.name!r} ({self.kind}) needs a value or a law")
        if self.kind in TWO_PORTS and self.value is None:
            raise BondGraphError(f"element {self.name!r} ({self.kind}) needs a ratio or modulus")
        if self.law is not None and self.kind not in ("I", "C", "R"):
            raise BondGraphError(
                f"element {self.name!r}: a non-linear law is only allowed on I, C and R"
            )
        number = None if self.value is None else _number(self.name, self.value)
        if number is not None and self.kind in ("I", "C") and not number > 0:
            what = "inertia" if self.kind == "I" else "stiffness"
            raise BondGraphError(
                f"element {self.name!r}: {what} must be positive, got {self.value}"
            )
        if number is not None and self.kind == "R" and number < 0:
            raise BondGraphError(
                f"element {self.name!r}: resistance must be non-negative, got {self.value}"
            )
        if number is not None and self.kind in TWO_PORTS and number == 0:
            raise BondGraphError(f"element {self.name!r}: ratio must be non-zero")

    @property
    def is_input(self) -> bool:
        """True for a source whose value is an input signal named after it."""
        return self.kind in SOURCES and self.value is None

    @property
    def is_linear(self) -> bool:
        """True unless a non-linear constitutive law was given."""
        return self.law is None
