"""What every driveline component provides: a bond-graph fragment and its parameter values."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from drivetrain.signals import Quantity, Signal

if TYPE_CHECKING:
    from drivetrain.bondgraph import Fragment

__all__ = ["Built", "Binding", "SIDES", "side_tag"]

#: The two sides of a split axle, in the order their parts are assembled.
SIDES = ("left", "right")


@dataclass(frozen=True)
class Binding:
    """A parameter symbol of a fragment, bound to a number.

    Attributes
    ----------
    symbol : str
        Symbol used in the bond graph, e.g. ``"k_C"``.
    value : float
        Its value in SI units.
    dotted : str
        The vehicle parameter it comes from (``"clutch.stiffness"``), or a
        description for derived values such as a per-side share.
    scale : float
        ``value = scale * parameter``; e.g. 0.5 for one side of an axle.
    source : str or None
        Where ``parameter`` is read in a vehicle parameter set when `dotted` is a
        description rather than its name: the attribute path of a derived
        quantity (``"vehicle.rolling_force"``, a property of the section).
    unit : str or None
        SI unit of a derived value (no parameter declares it); None where it is the
        unit of the parameter `dotted` names (:mod:`drivetrain.models.values`).
    """

    symbol: str
    value: float
    dotted: str
    scale: float = 1.0
    source: str | None = None
    unit: str | None = None

    @property
    def path(self) -> str:
        """The attribute path of the parameter in a vehicle parameter set:
        `source`, else `dotted` (``"gearbox.ratios[2]"`` is the second ratio)."""
        return self.dotted if self.source is None else self.source


@dataclass
class Built:
    """A component's fragment with named ports, its parameters and its signals.

    ``ports`` maps ``"in"``/``"out"`` (and e.g. ``"left"``/``"right"``) to the
    fragment's element names; ``signals`` maps signal names such as
    ``"engine_speed"`` to their :class:`~drivetrain.signals.Signal` (element
    names inside the fragment; see :meth:`signal`); ``priority`` lists inertias
    that should carry a state when a rigid connection merges others into them.
    """

    fragment: Fragment
    bindings: list[Binding] = field(default_factory=list)
    signals: dict[str, Signal] = field(default_factory=dict)
    priority: list[str] = field(default_factory=list)

    def bind(self, symbol: str, value: float | None, dotted: str, scale: float = 1.0,
             source: str | None = None, unit: str | None = None) -> str:
        """Record a parameter value and return its symbol name (see :class:`Binding`)."""
        if value is not None:
            self.bindings.append(Binding(symbol, float(value) * scale, dotted, scale, source,
                                         unit))
        return symbol

    def signal(
        self, name: str, element: str, variable: str, quantity: Quantity, meaning: str
    ) -> None:
        """Declare an output: ``variable`` (``"e"``, ``"f"``, ``"q"``) of a fragment element.

        ``quantity`` fixes the SI unit and the display convention (a rotational
        flow is an :data:`~drivetrain.signals.ANGULAR_SPEED`, a translational one a
        :data:`~drivetrain.signals.SPEED`); ``meaning`` is one line.
        """
        self.signals[name] = Signal(name, quantity, meaning, element, variable)


def side_tag(side: str) -> str:
    """The chapter's one-letter tag of a side (``"L"``, ``"R"``) for symbols such as ``k_SL``.

    Raises
    ------
    ValueError
        For a side that is not one of :data:`SIDES`.
    """
    if side not in SIDES:
        raise ValueError(f"side {side!r} is not one of {', '.join(SIDES)}")
    return side[0].upper()
