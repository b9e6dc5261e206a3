"""Assembling components into one bond graph, without writing bonds by hand."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from drivetrain.bondgraph import BondGraph
from drivetrain.components.base import Binding, Built
from drivetrain.errors import ModelError
from drivetrain.signals import Signal

__all__ = ["Assembly", "assemble"]


@dataclass
class Assembly:
    """A bond graph built from components.

    Attributes
    ----------
    graph : BondGraph
        Element names are ``<component>.<element>``.
    bindings : dict[str, Binding]
        Parameter symbol -> its value and source.
    signals : dict[str, Signal]
        Signal name -> the components' :class:`~drivetrain.signals.Signal`, its
        element named in the graph (``"clutch.spring"``); a name two components
        declare is ``<component>.<name>`` the second time.
    components : list[str]
        Component names in order (for the word bond graph).
    links : list[tuple[str, str]]
        Power links between components (for the word bond graph).
    """

    graph: BondGraph
    bindings: dict[str, Binding] = field(default_factory=dict)
    signals: dict[str, Signal] = field(default_factory=dict)
    components: list[str] = field(default_factory=list)
    links: list[tuple[str, str]] = field(default_factory=list)


def assemble(
    parts: list[tuple[str, Built]],
    links: list[tuple[str, str, str, str]],
    *,
    name: str = "driveline",
) -> Assembly:
    """Place components and join their ports with bonds.

    Parameters
    ----------
    parts : list of (name, Built)
        Each component's name (element prefix) and built fragment.
    links : list of (from_part, from_port, to_part, to_port)
        Power flows from the first port to the second.

    Raises
    ------
    ModelError
        For a name used twice, a symbol bound to two values, a link to no such port,
        or a compliance (C element) whose component declares no displacement signal.
    """
    graph = BondGraph(name)
    asm = Assembly(graph)
    ports: dict[str, dict[str, str]] = {}
    for part_name, built in parts:
        if part_name in ports:
            raise ModelError(f"component name {part_name!r} is used twice")
        ports[part_name] = graph.add_fragment(built.fragment, part_name)
        asm.components.append(part_name)
        for bnd in built.bindings:
            old = asm.bindings.get(bnd.symbol)
            if old is not None and old.value != bnd.value:
                raise ModelError(
                    f"parameter symbol {bnd.symbol!r} is bound twice with different values "
                    f"({old.value} from {old.dotted}, {bnd.value} from {bnd.dotted})"
                )
            asm.bindings[bnd.symbol] = bnd
        _check_compliances(part_name, built)
        for name, sig in built.signals.items():
            key = name if name not in asm.signals else f"{part_name}.{name}"
            asm.signals[key] = replace(sig, name=key, element=f"{part_name}.{sig.element}")
        graph.state_priority.extend(f"{part_name}.{el}" for el in built.priority)
    for a, pa, b, pb in links:
        try:
            ta, tb = ports[a][pa], ports[b][pb]
        except KeyError as exc:
            raise ModelError(f"link {a}.{pa} -> {b}.{pb}: no such component or port") from exc
        graph.bond(ta, tb)
        asm.links.append((a, b))
    return asm


def _check_compliances(part_name: str, built: Built) -> None:
    """Every compliance must be an output: each C needs a declared displacement signal."""
    declared = {s.element for s in built.signals.values() if s.variable == "q"}
    for el_name, el in built.fragment.graph.elements.items():
        if el.kind == "C" and el_name not in declared:
            raise ModelError(
                f"component {part_name!r}: compliance {el_name!r} has no signal; declare its "
                f"displacement with Built.signal(name, {el_name!r}, 'q', ANGLE or "
                "DISPLACEMENT, meaning), so that its twist is an output"
            )

