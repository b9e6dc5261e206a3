"""Sequential causality assignment (SCAP).

Order: sources, then storage elements in preferred integral causality, then R
elements, then any bond still free; after each choice the consequences are
propagated through junctions, transformers, gyrators and the DTF. The result is
deterministic: elements are visited in the order they were added.

A bond's causality is stored as the name of the element that *receives* the
effort (the end that carries the causal stroke).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from drivetrain.bondgraph.graph import Bond, BondGraph
from drivetrain.errors import CausalityError

__all__ = ["Causality", "assign_causality"]


@dataclass
class Causality:
    """Result of causality assignment.

    Attributes
    ----------
    effort_into : dict[int, str]
        Bond index -> name of the element that receives the effort.
    integral, derivative : list[str]
        Storage elements in integral / derivative causality.
    conductance : list[str]
        R elements that receive effort (f = e / R); the others are in resistance
        causality.
    arbitrary : list[str]
        Elements (R, or bonds between junctions) whose causality had to be chosen
        freely: these may close algebraic loops.
    """

    effort_into: dict[int, str]
    integral: list[str] = field(default_factory=list)
    derivative: list[str] = field(default_factory=list)
    conductance: list[str] = field(default_factory=list)
    arbitrary: list[str] = field(default_factory=list)

    def receives_effort(self, bond: Bond, name: str) -> bool:
        """True if element ``name`` receives the effort on ``bond``."""
        return self.effort_into[bond.index] == name


def _subject(names: list[str], singular: str, plural: str) -> str:
    """``'A' imposes``, ``'A' and 'B' both impose``, ``'A', 'B' and 'C' all impose``.

    Each element is named once, however many bonds bring its variable.
    """
    unique = [repr(n) for n in dict.fromkeys(names)]
    if len(unique) == 1:
        return f"{unique[0]} {singular}"
    if len(unique) == 2:
        return f"{unique[0]} and {unique[1]} both {plural}"
    return f"{', '.join(unique[:-1])} and {unique[-1]} all {plural}"


def _is_strong(receiver: str | None, name: str, kind: str) -> bool | None:
    """Whether a bond is the one that imposes the junction's common variable.

    For a 0-junction and a DTF that is the bond bringing effort in; for a
    1-junction, the bond bringing flow in. ``None`` while the bond is free.
    """
    if receiver is None:
        return None
    return (receiver == name) if kind != "1" else (receiver != name)


def assign_causality(graph: BondGraph) -> Causality:
    """Assign causality to every bond of ``graph``.

    Raises
    ------
    CausalityError
        When two elements impose the same variable (e.g. two effort sources on
        one 0-junction); the message names them.
    """
    adj = graph.validate()
    elements = graph.elements
    into: dict[int, str] = {}
    origin: dict[int, str] = {}
    queue: deque[str] = deque()

    def setc(b: Bond, receiver: str, why: str) -> None:
        old = into.get(b.index)
        if old is None:
            into[b.index] = receiver
            origin[b.index] = why
            queue.append(b.tail)
            queue.append(b.head)
        elif old != receiver:
            # a one-port at the bond's end imposes its flow when it receives the effort
            var = "causality"
            if why in (b.tail, b.head):
                var = "flow" if why == receiver else "effort"
            raise CausalityError(
                f"causality conflict on bond [{b.tail!r}, {b.head!r}]: "
                f"{_subject([origin[b.index], why], 'imposes', 'impose')} its {var}"
                + (" from both ends" if origin[b.index] == why else "")
            )

    def propagate() -> None:
        while queue:
            name = queue.popleft()
            el = elements[name]
            bonds = adj[name]
            kind = el.kind
            if kind in ("0", "DTF", "1"):
                # "strong" bond: for 0 and DTF the one that brings effort in, for 1 the
                # one that brings flow in (junction gives effort out on it).
                states = [_is_strong(into.get(b.index), name, kind) for b in bonds]
                n_strong = sum(1 for s in states if s)
                if n_strong > 1:
                    who = [origin[b.index] for b, s in zip(bonds, states, strict=True) if s]
                    var = "flow" if kind == "1" else "effort"
                    through = f" through {len(who)} bonds" if len(set(who)) == 1 else ""
                    raise CausalityError(
                        f"causality conflict at {name!r} ({kind}): "
                        f"{_subject(who, 'imposes', 'impose')} its {var}{through}"
                    )
                free = [b for b, s in zip(bonds, states, strict=True) if s is None]
                if n_strong == 1:
                    for b in free:
                        # weak bond: 0/DTF give effort out, 1 takes effort in
                        setc(b, b.other(name) if kind != "1" else name, origin_of(bonds, name))
                elif len(free) == 1:
                    b = free[0]
                    setc(b, name if kind != "1" else b.other(name), origin_of(bonds, name))
                elif not free and n_strong == 0:
                    var = "flow" if kind == "1" else "effort"
                    who = [origin[b.index] for b in bonds]
                    raise CausalityError(
                        f"causality conflict at {name!r} ({kind}): no element imposes its {var}; "
                        f"{_subject(who, 'demands', 'demand')} it"
                    )
            elif kind in ("TF", "MTF", "GY", "MGY"):
                b_in = next(b for b in bonds if b.head == name)
                b_out = next(b for b in bonds if b.tail == name)
                same = kind in ("GY", "MGY")  # GY: effort in at both ports or neither
                r_in, r_out = into.get(b_in.index), into.get(b_out.index)
                if r_in is not None:
                    recv = (r_in == name) == same
                    setc(b_out, name if recv else b_out.other(name), origin[b_in.index])
                elif r_out is not None:
                    recv = (r_out == name) == same
                    setc(b_in, name if recv else b_in.other(name), origin[b_out.index])

    def origin_of(bonds: list[Bond], name: str) -> str:
        for b in bonds:
            if b.index in origin:
                return origin[b.index]
        return name

    result = Causality(effort_into=into)
    # 1. sources
    for name, el in elements.items():
        if el.kind == "Se":
            b = adj[name][0]
            setc(b, b.other(name), name)
            propagate()
        elif el.kind == "Sf":
            setc(adj[name][0], name, name)
            propagate()
    # 2. storage, preferred integral causality (the graph's priority list first)
    unknown = [n for n in graph.state_priority if n not in elements]
    if unknown:
        raise CausalityError(f"state priority names unknown element(s): {', '.join(unknown)}")
    order = list(dict.fromkeys([*graph.state_priority, *elements]))
    for name in order:
        el = elements[name]
        if el.kind not in ("I", "C"):
            continue
        b = adj[name][0]
        if b.index not in into:
            setc(b, name if el.kind == "I" else b.other(name), name)
            propagate()
    # 3. resistors, then 4. any free bond (zero-order causal paths)
    for name, el in elements.items():
        if el.kind == "R" and adj[name][0].index not in into:
            setc(adj[name][0], adj[name][0].other(name), name)
            result.arbitrary.append(name)
            propagate()
    for b in graph.bonds:
        if b.index not in into:
            setc(b, b.head, f"{b.tail}->{b.head}")
            result.arbitrary.append(f"{b.tail}->{b.head}")
            propagate()

    for name, el in elements.items():
        if el.kind in ("I", "C"):
            b = adj[name][0]
            integral = (into[b.index] == name) == (el.kind == "I")
            (result.integral if integral else result.derivative).append(name)
        elif el.kind == "R" and into[adj[name][0].index] == name:
            result.conductance.append(name)
    return result
