"""The bond graph: elements, bonds with a power direction, reusable fragments."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from drivetrain.bondgraph.elements import ONE_PORTS, TWO_PORTS, Element
from drivetrain.bondgraph.expressions import name_problem, parse_expression, symbol
from drivetrain.errors import BondGraphError

__all__ = ["Bond", "BondGraph", "Fragment"]


@dataclass(frozen=True)
class Bond:
    """A power bond from ``tail`` to ``head`` (the half arrow points at ``head``).

    ``index`` is its position in the graph's bond list.
    """

    tail: str
    head: str
    index: int

    def other(self, name: str) -> str:
        """The element at the other end from ``name``."""
        return self.head if name == self.tail else self.tail


class BondGraph:
    """A bond graph that derives its own state equations.

    Elements are added with :meth:`add`, bonds with :meth:`bond` (power from the
    first element to the second). :meth:`equations` assigns causality and returns
    the explicit state equations.

    Examples
    --------
    >>> bg = BondGraph()
    >>> bg.add("T", "Se"); bg.add("w", "1"); bg.add("I1", "I", "J")
    >>> bg.bond("T", "w"); bg.bond("w", "I1")
    >>> bg.equations().rhs_dict()
    {p_I1: T}
    """

    def __init__(self, name: str = "model"):
        self.name = name
        self.elements: dict[str, Element] = {}
        self.bonds: list[Bond] = []
        # state name -> element whose bond flow it integrates (a 1-junction's common
        # flow or a one-port's flow), e.g. a crank angle that modulates an MTF.
        self.integrators: dict[str, str] = {}
        self.signals: set[str] = set()
        # storage elements to try first for integral causality, so that a model
        # can choose which inertia carries the state when others are merged into it
        self.state_priority: list[str] = []
        # declared outputs, name -> (element or bond index, "effort" or "flow"),
        # registered by every derivation (a TOML file's [outputs])
        self.outputs: dict[str, tuple[str | int, str]] = {}
        # numbers for parameter symbols (a TOML file's [parameters]), for numeric
        # matrices; the equations themselves stay symbolic
        self.parameter_values: dict[str, float] = {}

    # -- construction -----------------------------------------------------------
    def add(
        self,
        name: str,
        kind: str,
        value: str | float | sp.Expr | None = None,
        *,
        law: str | sp.Expr | None = None,
        signal: str | None = None,
    ) -> str:
        """Add an element and return its name.

        Parameters
        ----------
        name : str
            Unique element name.
        kind : str
            ``Se, Sf, I, C, R, TF, GY, MTF, MGY, DTF, 0, 1``.
        value : number, str or sympy.Expr, optional
            Parameter (inertia, stiffness, resistance, ratio, modulus or constant
            source value).
        law : str or sympy.Expr, optional
            Non-linear constitutive law (I: f(p); C: e(q); R: e(f) or f(e)).
        signal : str, optional
            For MTF/MGY: the name of the input signal that is the modulus; for
            Se/Sf: the name of the input signal (default: the element's name).
        """
        if not isinstance(name, str) or not name:
            raise BondGraphError(f"element name must be a non-empty string, got {name!r}")
        if name in self.elements:
            raise BondGraphError(f"element {name!r} is defined twice")
        where = f"element {name!r}"
        expr = None if value is None else parse_expression(value, where=where)
        if signal is not None:
            if kind not in ("MTF", "MGY", "Se", "Sf"):
                raise BondGraphError(f"{where}: only Se, Sf, MTF and MGY take a signal")
            if expr is not None:
                raise BondGraphError(f"{where}: give either a signal or a modulus, not both")
            problem = name_problem(signal) if isinstance(signal, str) else "not a string"
            if problem:
                raise BondGraphError(f"{where}: signal must be a name, got {signal!r}: {problem}")
            expr = symbol(signal)
            self.signals.add(signal)
        law_expr = None if law is None else parse_expression(law, where=where)
        self.elements[name] = Element(name, kind, expr, law_expr)
        return name

    def bond(self, tail: str, head: str) -> Bond:
        """Add a bond with power flowing from ``tail`` to ``head``."""
        for end in (tail, head):
            if end not in self.elements:
                raise BondGraphError(f"bond [{tail!r}, {head!r}] names unknown element {end!r}")
        if tail == head:
            raise BondGraphError(f"bond [{tail!r}, {head!r}] connects an element to itself")
        b = Bond(tail, head, len(self.bonds))
        self.bonds.append(b)
        return b

    def add_integrator(self, state: str, element: str) -> None:
        """Add an extra state that integrates the flow at ``element``.

        For a 1-junction this is the integral of its common flow (a crank angle
        from the crank speed, Problems 6.1-6.3), so that a modulus may depend on it.
        """
        problem = name_problem(state) if isinstance(state, str) else "not a string"
        if problem:
            raise BondGraphError(f"integrator {state!r}: the state must be a name: {problem}")
        if element not in self.elements:
            raise BondGraphError(f"integrator {state!r} names unknown element {element!r}")
        if state in self.integrators:
            raise BondGraphError(f"integrator {state!r} is defined twice")
        self.integrators[state] = element

    def add_fragment(self, fragment: Fragment, prefix: str) -> dict[str, str]:
        """Copy a fragment into this graph with element names ``prefix.name``.

        Returns the fragment's ports mapped to the new element names.
        """
        rename = {n: f"{prefix}.{n}" for n in fragment.graph.elements}
        for n, el in fragment.graph.elements.items():
            if rename[n] in self.elements:
                raise BondGraphError(f"element {rename[n]!r} is defined twice")
            self.elements[rename[n]] = Element(rename[n], el.kind, el.value, el.law)
        for b in fragment.graph.bonds:
            self.bond(rename[b.tail], rename[b.head])
        for state, el in fragment.graph.integrators.items():
            self.add_integrator(state, rename[el])
        self.signals |= fragment.graph.signals
        return {port: rename[el] for port, el in fragment.ports.items()}

    # -- queries ----------------------------------------------------------------
    def bonds_of(self, name: str) -> list[Bond]:
        """Bonds attached to element ``name``, in insertion order."""
        return [b for b in self._adjacency()[name]]

    def _adjacency(self) -> dict[str, list[Bond]]:
        adj: dict[str, list[Bond]] = {n: [] for n in self.elements}
        for b in self.bonds:
            adj[b.tail].append(b)
            adj[b.head].append(b)
        return adj

    def validate(self) -> dict[str, list[Bond]]:
        """Check the structure; return the adjacency. Raises BondGraphError."""
        adj = self._adjacency()
        for name, el in self.elements.items():
            bonds = adj[name]
            if not bonds:
                raise BondGraphError(f"element {name!r} has no bond")
            if el.kind in ONE_PORTS and len(bonds) > 1:
                raise BondGraphError(
                    f"element {name!r} ({el.kind}) is a one-port but has {len(bonds)} bonds "
                    "(port used twice)"
                )
            if el.kind in TWO_PORTS or el.kind == "DTF":
                ins = [b for b in bonds if b.head == name]
                outs = [b for b in bonds if b.tail == name]
                n_out = 2 if el.kind == "DTF" else 1
                if len(ins) != 1 or len(outs) != n_out:
                    raise BondGraphError(
                        f"element {name!r} ({el.kind}) needs one bond in and {n_out} out, "
                        f"has {len(ins)} in and {len(outs)} out (port used twice or missing)"
                    )
        return adj

    def equations(self, *, outputs: dict[str, tuple[str, str]] | None = None):
        """Assign causality and derive the explicit state equations.

        Parameters
        ----------
        outputs : dict, optional
            Output name -> (element or bond index, ``"effort"`` or ``"flow"``), in
            addition to the graph's declared :attr:`outputs`.

        Returns
        -------
        drivetrain.bondgraph.equations.StateEquations
        """
        from drivetrain.bondgraph.equations import derive

        return derive(self, outputs=dict(self.outputs) | dict(outputs or {}))


class Fragment:
    """A reusable piece of bond graph with named external ports.

    Components build fragments; :meth:`BondGraph.add_fragment` places a copy into a
    model and returns where its ports went.
    """

    def __init__(self, name: str):
        self.name = name
        self.graph = BondGraph(name)
        self.ports: dict[str, str] = {}

    def add(self, *args, **kwargs) -> str:
        """Add an element (see :meth:`BondGraph.add`)."""
        return self.graph.add(*args, **kwargs)

    def bond(self, tail: str, head: str) -> Bond:
        """Add a bond inside the fragment."""
        return self.graph.bond(tail, head)

    def expose(self, port: str, element: str) -> None:
        """Make ``element`` reachable from outside as ``port``."""
        if element not in self.graph.elements:
            raise BondGraphError(f"fragment {self.name!r}: port {port!r} names unknown {element!r}")
        self.ports[port] = element
