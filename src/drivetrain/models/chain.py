"""Drivelines as chains of components: the one way a driveline is assembled.

The chapter's six models (:mod:`drivetrain.models.library`) and custom drivelines
(:mod:`drivetrain.models.custom`, the TOML format of ``docs/drivelines.md``) are both
an ordered list of components, built here through the component registry
(:mod:`drivetrain.components.registry`) and joined by :func:`build_chain`:

* each component's ``out`` port is bonded to the next one's ``in`` port;
* a component with the ports ``left`` and ``right`` instead of ``out`` (a
  ``final_drive`` with ``split = true``, the differential's DTF of Fig 6.17) splits
  the chain: every component after it but the last is built once per side
  (``for_side("left")``, ``for_side("right")``: a ``_left`` / ``_right`` name, the
  chapter's side symbols ``k_SL``, ``I_WR``, ... and half the per-axle values), each
  side a chain of its own, and the last component (the vehicle body) joins the two
  sides at its ``in`` port;
* the vehicle body carries the state of everything rigidly tied to it (the
  chapter's I_eq, I_CC, I_DC, I_CDC of Eqs 6.6-6.24), then the components' own
  state priorities in chain order (:func:`vehicle_first`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from drivetrain.bondgraph import Element, symbol
from drivetrain.components.base import SIDES, Built
from drivetrain.components.body import VehicleBody
from drivetrain.components.registry import component_type
from drivetrain.errors import DrivetrainError, ModelError, ParameterError
from drivetrain.models.assembly import Assembly, assemble
from drivetrain.parameters import VehicleParameters

__all__ = ["Chain", "ComponentSpec", "SPLIT_PORTS", "build_chain", "vehicle_first"]

#: The ports of a component that splits a chain into a left and a right side.
SPLIT_PORTS = SIDES


@dataclass(frozen=True)
class ComponentSpec:
    """One component of a driveline chain, by its registered type.

    Attributes
    ----------
    type : str
        A registered type name (:func:`drivetrain.components.registry.component_type_names`).
    parameters : mapping
        Parameter fields and options of that type, by key.
    name : str, optional
        Instance name: element prefix and, for shafts, the signal prefix
        (default: the type name, or ``driveshaft`` / ``propshaft`` for a shaft;
        ``_2``, ``_3`` ... are appended to repeated names; after a split, ``_left``
        and ``_right``).
    """

    type: str
    parameters: Mapping[str, Any] = field(default_factory=dict)
    name: str | None = None

    def __post_init__(self) -> None:
        component_type(self.type)  # raises for an unknown type
        if self.name is not None and (
            not isinstance(self.name, str) or not self.name.isidentifier()
        ):
            raise ParameterError(
                f"name = {self.name!r} is not allowed: expected an identifier "
                "(letters, digits and underscores)"
            )
        object.__setattr__(self, "parameters", MappingProxyType(dict(self.parameters)))

    def default_name(self) -> str:
        """The instance name before de-duplication."""
        if self.name is not None:
            return self.name
        if self.type == "shaft":
            role = self.parameters.get("role", "drive")
            return "propshaft" if role == "propeller" else "driveshaft"
        return self.type


@dataclass(frozen=True)
class Chain:
    """A driveline chain, built and assembled.

    Attributes
    ----------
    assembly : Assembly
        The bond graph; ``assembly.components`` names the parts in order.
    objects : tuple
        The component of each part (``Engine``, ``Shaft``, ...), in the same order;
        after a split, each side's own (``Shaft.for_side``).
    specs : tuple
        What each part was built from, in the same order: its
        :class:`ComponentSpec`, or the component object given (both sides of a
        split part name the same one).
    """

    assembly: Assembly
    objects: tuple
    specs: tuple


@dataclass
class _Item:
    index: int  # 1-based position in the chain
    what: str  # the type, for messages
    instance: str
    source: Any  # the ComponentSpec or the object given
    component: Any


def _as_item(item: Any) -> tuple[Any, str | None]:
    """(ComponentSpec or component object, explicit instance name or None)."""
    if isinstance(item, ComponentSpec):
        return item, None
    if isinstance(item, tuple | list) and len(item) in (2, 3) and isinstance(item[0], str):
        if len(item) == 2 and hasattr(item[1], "build"):
            return item[1], item[0]  # (instance name, component object)
        if not isinstance(item[1], Mapping):
            raise ParameterError(
                f"parameters of a {item[0]!r} = {item[1]!r}: expected a dict of parameter values"
            )
        return ComponentSpec(item[0], item[1], item[2] if len(item) == 3 else None), None
    if hasattr(item, "build"):
        return item, None  # a component object, used as it is
    raise ParameterError(
        f"{item!r} is not a component: expected a ComponentSpec, a (type, parameters) "
        "tuple, a component object with build() or a (name, component object) tuple"
    )


def _own_name(component: Any) -> str | None:
    """The name a component object gives its own elements and signals, if any."""
    name = getattr(component, "name", None)
    return name if isinstance(name, str) else None


def _located(exc: DrivetrainError, index: int, what: str | None) -> ParameterError:
    where = f"component #{index}" + (f" ({what})" if what else "")
    err = ParameterError(f"{where}: {exc}")
    err.parameter = getattr(exc, "parameter", None)  # type: ignore[attr-defined]
    err.component = index  # type: ignore[attr-defined]
    return err


def _items(components: Iterable[Any], vehicle: VehicleParameters | None) -> list[_Item]:
    """Make every component; errors name the component's position and type."""
    items: list[_Item] = []
    used: set[str] = set()
    for index, raw in enumerate(components, start=1):
        try:
            source, given = _as_item(raw)
        except ParameterError as exc:
            raise _located(exc, index, None) from None
        if isinstance(source, ComponentSpec):
            base, what = source.default_name(), source.type
        else:
            what = type(source).__name__
            base = given or _own_name(source) or what.lower()
        instance, k = base, 2
        if isinstance(source, ComponentSpec) or given is None and _own_name(source) is None:
            # an object's own name is in its laws (a lash's state): never renamed
            while instance in used:
                instance, k = f"{base}_{k}", k + 1
        used.add(instance)
        try:
            component = (
                component_type(source.type).make(
                    source.parameters, vehicle=vehicle, instance=instance
                )
                if isinstance(source, ComponentSpec)
                else source
            )
        except ParameterError as exc:
            raise _located(exc, index, what) from None
        items.append(_Item(index, what, instance, source, component))
    if not items:
        raise ModelError("a driveline needs at least one component")
    return items


def _rename_symbols(built: Built, mapping: dict[str, str]) -> None:
    """Give a built fragment's parameter symbols new names (in values, laws, bindings)."""
    sub = {symbol(a): symbol(b) for a, b in mapping.items()}
    graph = built.fragment.graph
    for name, el in graph.elements.items():
        value = None if el.value is None else el.value.xreplace(sub)
        law = None if el.law is None else el.law.xreplace(sub)
        graph.elements[name] = Element(name, el.kind, value, law)
    built.bindings = [
        dataclasses.replace(b, symbol=mapping.get(b.symbol, b.symbol)) for b in built.bindings
    ]


def _side(item: _Item, side: str, split: _Item) -> tuple[str, Any]:
    """The instance name and component of one side of a part after a split."""
    for_side = getattr(item.component, "for_side", None)
    if for_side is None:
        raise ModelError(
            f"component #{item.index} ({item.instance}) cannot follow the split at "
            f"component #{split.index} ({split.instance}): it has no left and right form "
            "(shafts, wheels and lash have one); only the last component joins the sides"
        )
    component = for_side(side)
    return _own_name(component) or f"{item.instance}_{side}", component


def _port(instance: str, built: Built, port: str, index: int) -> str:
    if port not in built.fragment.ports:
        where = "first" if port == "in" else "last"
        raise ModelError(
            f"component #{index} ({instance}) has no {port!r} port: it can only come {where}"
        )
    return port


def vehicle_first(asm: Assembly, bodies: Iterable[str]) -> None:
    """Order an assembly's state priority: the vehicle bodies' elements first.

    The vehicle mass carries the state of everything rigidly tied to it (I_eq,
    I_CC, I_DC, I_CDC of Eqs 6.6-6.24); after it the components' own priorities
    keep their chain order (the engine, then the final drive, ...).

    Parameters
    ----------
    asm : Assembly
        Its ``graph.state_priority`` is reordered in place.
    bodies : iterable of str
        The instance names of the vehicle bodies.
    """
    bodies = set(bodies)
    prio = asm.graph.state_priority
    first = [p for p in prio if p.split(".", 1)[0] in bodies]
    asm.graph.state_priority = first + [p for p in prio if p not in first]


def build_chain(
    components: Iterable[Any],
    vehicle: VehicleParameters | None = None,
    *,
    name: str = "driveline",
) -> Chain:
    """Build components through the registry and join them into one driveline.

    Parameters
    ----------
    components : iterable
        In driveline order, each a :class:`ComponentSpec`, a ``(type, parameters)``
        or ``(type, parameters, name)`` tuple, a component object with ``build()``
        (placed under its own ``name`` where it has one, as a lash must be) or a
        ``(name, component object)`` tuple. The first may lack an ``in`` port (an
        engine), the last an ``out`` port (a vehicle body); after a split (see the
        module docstring) every component but the last needs ``for_side``.
    vehicle : VehicleParameters, optional
        Values a component leaves out, where its type has a section in the set.
    name : str
        The driveline's name (the bond graph's).

    Returns
    -------
    Chain

    Raises
    ------
    ParameterError
        For an unknown type, key or a value that is not allowed; the message starts
        with ``component #<position> (<type>)`` and names the key.
    ModelError
        When a component cannot take its place in the chain.
    """
    items = _items(components, vehicle)
    parts: list[tuple[str, Built]] = []
    objects: list[Any] = []
    specs: list[Any] = []
    links: list[tuple[str, str, str, str]] = []
    binder: dict[str, int] = {}  # symbol -> the chain position that bound it first

    def place(item: _Item, instance: str, component: Any) -> Built:
        try:
            built = component.build()
        except ParameterError as exc:
            raise _located(exc, item.index, item.what) from None
        # a symbol of an earlier component is renamed here; the two sides of one
        # part share the symbols they both bind (the wheel radius r_W)
        clash = {b.symbol for b in built.bindings if binder.get(b.symbol, item.index) != item.index}
        if clash:
            _rename_symbols(built, {s: f"{s}_{instance}" for s in clash})
        for b in built.bindings:
            binder.setdefault(b.symbol, item.index)
        parts.append((instance, built))
        objects.append(component)
        specs.append(item.source)
        return built

    tail: tuple[str, str] | None = None  # the port the next part joins
    split: _Item | None = None
    for pos, item in enumerate(items):
        last = pos == len(items) - 1
        if split is not None and not last:
            continue  # built per side, below
        built = place(item, item.instance, item.component)
        if pos > 0:
            _port(item.instance, built, "in", item.index)
        if tail is not None:
            links.append((*tail, item.instance, "in"))
        ports = built.fragment.ports
        if last:
            break
        if split is None and all(p in ports for p in SPLIT_PORTS) and "out" not in ports:
            split, tail = item, None
            join = items[-1].instance
            for side in SIDES:
                # each side is a chain of its own, from the split's port to the join
                end = (item.instance, side)
                for part in items[pos + 1 : -1]:
                    instance, component = _side(part, side, split)
                    side_built = place(part, instance, component)
                    links.append((*end, instance, _port(instance, side_built, "in", part.index)))
                    end = (instance, _port(instance, side_built, "out", part.index))
                links.append((*end, join, "in"))
        else:
            tail = (item.instance, _port(item.instance, built, "out", item.index))
    asm = assemble(parts, links, name=name)
    vehicle_first(
        asm, (p for (p, _), o in zip(parts, objects, strict=True) if isinstance(o, VehicleBody))
    )
    return Chain(asm, tuple(objects), tuple(specs))
