"""Typed signals: what each output is, its SI unit and how files, plots and text show it.

A model computes every output in SI units (rad/s, rad, m/s, m/s^2, N m); files,
plots and text show them in one display convention (:data:`QUANTITIES`): angular
speeds in rpm, angles (twists) in degrees, everything else in its SI unit. Each
output's :class:`Signal` carries both, so a CSV column (``clutch_twist_deg``), a
table heading (``peak_clutch_twist [deg]``), a JSON key and a plot label all say
the same thing. Components declare the signals of their bond-graph fragments
(:meth:`drivetrain.components.base.Built.signal`); models add the ones they
derive (the vehicle acceleration, the mean of two axle shafts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from drivetrain.errors import ModelError

__all__ = [
    "ACCELERATION",
    "ANGLE",
    "ANGULAR_MOMENTUM",
    "ANGULAR_SPEED",
    "DIMENSIONLESS",
    "DISPLACEMENT",
    "FORCE",
    "FREQUENCY",
    "MOMENTUM",
    "QUANTITIES",
    "SPEED",
    "TIME",
    "TORQUE",
    "VARIABLES",
    "Quantity",
    "Signal",
]


@dataclass(frozen=True)
class Quantity:
    """A physical quantity: its SI unit and its display convention.

    Attributes
    ----------
    name : str
        What it is (``"angular speed"``).
    unit : str
        SI unit of the computed values (``"rad/s"``).
    display_unit : str
        Unit in files, plots and text (``"rpm"``).
    factor : float
        Display value = ``factor`` x SI value (30/pi for rpm).
    token : str
        The display unit as a column-name suffix (``"rpm"`` in ``engine_speed_rpm``);
        empty for a dimensionless quantity, whose column is the bare name.
    """

    name: str
    unit: str
    display_unit: str
    factor: float
    token: str

    def __post_init__(self) -> None:
        if not (math.isfinite(self.factor) and self.factor > 0):
            raise ModelError(
                f"quantity {self.name!r}: factor must be a finite number > 0, got {self.factor!r}"
            )
        if not self.unit or not self.display_unit:
            raise ModelError(f"quantity {self.name!r}: the unit and the display unit are required")


ANGULAR_SPEED = Quantity("angular speed", "rad/s", "rpm", 30.0 / math.pi, "rpm")
ANGLE = Quantity("angle", "rad", "deg", 180.0 / math.pi, "deg")
TORQUE = Quantity("torque", "N m", "N m", 1.0, "nm")
SPEED = Quantity("speed", "m/s", "m/s", 1.0, "m_s")
ACCELERATION = Quantity("acceleration", "m/s^2", "m/s^2", 1.0, "m_s2")
FORCE = Quantity("force", "N", "N", 1.0, "n")
DISPLACEMENT = Quantity("displacement", "m", "m", 1.0, "m")
ANGULAR_MOMENTUM = Quantity("angular momentum", "N m s", "N m s", 1.0, "nms")
MOMENTUM = Quantity("momentum", "N s", "N s", 1.0, "ns")
TIME = Quantity("time", "s", "s", 1.0, "s")
FREQUENCY = Quantity("frequency", "Hz", "Hz", 1.0, "hz")
DIMENSIONLESS = Quantity("ratio", "-", "-", 1.0, "")

#: Every quantity a signal or a figure of one can have.
QUANTITIES = (
    ANGULAR_SPEED, ANGLE, TORQUE, SPEED, ACCELERATION, FORCE, DISPLACEMENT, ANGULAR_MOMENTUM,
    MOMENTUM, TIME, FREQUENCY, DIMENSIONLESS,
)

#: Bond-graph variable of a signal: effort, flow, momentum, displacement, or derived
#: from other signals (and for a figure of a signal, such as its peak).
VARIABLES = ("e", "f", "p", "q", "derived")


@dataclass(frozen=True)
class Signal:
    """One named output: where it comes from, what it is and how it is shown.

    Attributes
    ----------
    name : str
        Output name in the API, SI values (``"clutch_twist"``).
    quantity : Quantity
        Physical quantity, hence the SI unit and the display convention.
    meaning : str
        One line saying what it is.
    element : str or None
        Bond-graph element it is read from or derived from (``"clutch.spring"``);
        None for a signal derived from several.
    variable : str
        ``"e"``, ``"f"``, ``"p"`` or ``"q"`` of that element, or ``"derived"``.
    """

    name: str
    quantity: Quantity
    meaning: str
    element: str | None = None
    variable: str = "derived"

    def __post_init__(self) -> None:
        if not self.name:
            raise ModelError("a signal needs a name")
        if self.variable not in VARIABLES:
            raise ModelError(
                f"signal {self.name!r}: variable {self.variable!r} is not one of "
                f"{', '.join(VARIABLES)}"
            )
        if self.element is None and self.variable != "derived":
            raise ModelError(
                f"signal {self.name!r}: variable {self.variable!r} needs the element it is of"
            )
        if not self.meaning.strip() or "\n" in self.meaning:
            raise ModelError(f"signal {self.name!r}: the meaning must be one non-empty line")

    # -- plain data -------------------------------------------------------------------
    def data(self) -> dict:
        """The signal as JSON data (:meth:`from_data` reads it back)."""
        return {"name": self.name, "quantity": self.quantity.name, "meaning": self.meaning,
                "element": self.element, "variable": self.variable}

    @classmethod
    def from_data(cls, data: dict) -> Signal:
        """The signal of :meth:`data` (KeyError for an unknown quantity)."""
        quantity = {q.name: q for q in QUANTITIES}[str(data["quantity"])]
        element = data["element"]
        return cls(str(data["name"]), quantity, str(data["meaning"]),
                   None if element is None else str(element), str(data["variable"]))

    # -- units ------------------------------------------------------------------------
    @property
    def unit(self) -> str:
        """SI unit of the values (``"rad"``)."""
        return self.quantity.unit

    @property
    def display_unit(self) -> str:
        """Unit in files, plots and text (``"deg"``)."""
        return self.quantity.display_unit

    @property
    def factor(self) -> float:
        """Display value = ``factor`` x SI value."""
        return self.quantity.factor

    def to_display(self, values):
        """SI values (a number or an array) in the display unit."""
        return values * self.quantity.factor

    # -- names ------------------------------------------------------------------------
    @property
    def column(self) -> str:
        """Column and JSON key of the display values: name and unit (``clutch_twist_deg``)."""
        return f"{self.name}_{self.quantity.token}" if self.quantity.token else self.name

    @property
    def heading(self) -> str:
        """Table heading with the display unit (``"clutch_twist [deg]"``)."""
        return f"{self.name} [{self.display_unit}]"

    @property
    def label(self) -> str:
        """Plot axis label (``"Clutch twist [deg]"``)."""
        text = self.name.replace("_", " ").replace(".", " ")
        unit = self.display_unit.replace("^2", "²")
        return f"{text[:1].upper()}{text[1:]} [{unit}]"

    # -- variants ---------------------------------------------------------------------
    def renamed(self, name: str) -> Signal:
        """The same signal under another output name."""
        return replace(self, name=name)

    def derived(self, name: str, meaning: str, quantity: Quantity | None = None) -> Signal:
        """A signal computed from this one (its peak, a sum): same quantity unless given."""
        return Signal(name, quantity or self.quantity, meaning, self.element)

    def to_dict(self) -> dict[str, object]:
        """Plain description for JSON: units, display convention and origin."""
        return {
            "unit": self.unit,
            "display_unit": self.display_unit,
            "factor": self.factor,
            "column": self.column,
            "meaning": self.meaning,
            "element": self.element,
            "variable": self.variable,
        }
