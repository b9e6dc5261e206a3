"""Derivation of explicit state equations from a causal bond graph.

Every bond has an effort and a flow; after causality assignment each is computed
by exactly one element. The derivation walks those computations as sympy
expressions (memoised, so the cost grows linearly with the graph):

* an algebraic loop (variables that depend on each other through R elements or
  junctions) is found beforehand as a strongly connected component of the
  bond variables' local relations; its variables are solved together by ordered
  elimination (:mod:`drivetrain.bondgraph.loops`), without expanding anything;
* a storage element in derivative causality gets an unknown (its effort for an
  I, its flow for a C). Its co-variable is known from the network, so the
  unknown equals ``I d f/dt`` (or ``(1/k) d e/dt``): a linear system in the
  state derivatives. Where a dependent element moves rigidly with exactly one
  independent element of its kind (a rigid gear pair), it is *merged*: the state
  of the independent element becomes the momentum (or displacement) of the
  combined element, whose parameter is reported, e.g. ``J1 + J2/n**2``
  (section 6.4.3). Otherwise the linear system is solved (coupled elimination).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import sympy as sp

from drivetrain.bondgraph.causality import Causality, assign_causality
from drivetrain.bondgraph.elements import symbol
from drivetrain.bondgraph.graph import Bond, BondGraph
from drivetrain.bondgraph.loops import LoopError, cyclic_components, solve_loop
from drivetrain.bondgraph.nested import Algebra, deep_recursion
from drivetrain.errors import BondGraphError

__all__ = ["StateEquations", "StateInfo", "derive"]

_TIME = symbol("t")


@dataclass(frozen=True)
class StateInfo:
    """What a state variable is.

    ``kind`` is ``"p"`` (momentum of an I), ``"q"`` (displacement of a C) or
    ``"integral"`` (integrated flow of an element, e.g. a crank angle).
    """

    symbol: sp.Symbol
    element: str
    kind: str
    merged: tuple[str, ...] = ()


def _sign(b: Bond, name: str) -> int:
    """+1 when the bond's power points into ``name``."""
    return 1 if b.head == name else -1


def _solve_law(law: sp.Expr, given: sp.Symbol, wanted: sp.Symbol, value: sp.Expr, who: str):
    """Invert ``given = law(wanted)`` for ``wanted`` (non-linear R in the other causality)."""
    return _inverse_law(law, given, wanted, who).xreplace({given: value})


@functools.lru_cache(maxsize=256)
def _inverse_law(law: sp.Expr, given: sp.Symbol, wanted: sp.Symbol, who: str) -> sp.Expr:
    # memoised: the search for algebraic loops visits each relation once more
    try:
        sols = sp.solve(sp.Eq(given, law), wanted, dict=True)
    except NotImplementedError:  # e.g. f + sin(f), sign(f)
        sols = []
    if len(sols) != 1:
        raise BondGraphError(
            f"element {who!r}: cannot invert its law {law} for {wanted} "
            "(needed by its causality); give the law in the other form"
        )
    return sols[0][wanted]


class _Deriver:
    def __init__(self, graph: BondGraph, caus: Causality):
        self.g = graph
        self.c = caus
        self.adj = graph._adjacency()
        self.into = caus.effort_into
        self.memo: dict[tuple[str, int], sp.Expr] = {}
        self.busy: set[tuple[str, int]] = set()
        # while the relations are recorded, a bond variable stands for a placeholder
        # (or for 0, when only the variables it reads are wanted)
        self.recording: list[tuple[str, int]] | None = None
        self.stand_in_zero = False
        self.placeholder: dict[tuple[str, int], sp.Symbol] = {}
        self.local: dict[tuple[str, int], tuple[sp.Expr, list[tuple[str, int]]]] = {}
        self.loop_of: dict[tuple[str, int], int] = {}
        self.loops: list[list[tuple[str, int]]] = []
        self.dep_unknown: dict[str, sp.Symbol] = {}
        self.state_sym: dict[str, sp.Symbol] = {}
        for name in caus.integral:
            kind = graph.elements[name].kind
            self.state_sym[name] = symbol(("p_" if kind == "I" else "q_") + name)
        for name in caus.derivative:
            self.dep_unknown[name] = symbol(f"_z_{name}")

    # -- helpers ------------------------------------------------------------------
    def _port(self, name: str, which: str) -> Bond:
        bonds = self.adj[name]
        if which == "in":
            return next(b for b in bonds if b.head == name)
        outs = [b for b in bonds if b.tail == name]
        return outs[0] if which in ("out", "left") else outs[1]

    def _strong(self, name: str) -> Bond:
        kind = self.g.elements[name].kind
        for b in self.adj[name]:
            recv = self.into[b.index] == name
            if (recv and kind != "1") or (not recv and kind == "1"):
                return b
        raise BondGraphError(f"internal: junction {name!r} has no strong bond")  # pragma: no cover

    def _get(self, var: str, b: Bond) -> sp.Expr:
        key = (var, b.index)
        if self.recording is not None:
            self.recording.append(key)
            return sp.Integer(0) if self.stand_in_zero else self._placeholder(key)
        hit = self.memo.get(key)
        if hit is not None:
            return hit
        loop = self.loop_of.get(key)
        if loop is not None:
            self._solve_loop(loop)
            return self.memo[key]
        if key in self.busy:  # pragma: no cover - every cycle is a loop found beforehand
            raise BondGraphError(f"internal: bond variable {key} depends on itself")
        self.busy.add(key)
        expr = self._relation(key)
        self.busy.discard(key)
        self.memo[key] = expr
        return expr

    def _relation(self, key: tuple[str, int]) -> sp.Expr:
        b = self.g.bonds[key[1]]
        return self._effort(b) if key[0] == "e" else self._flow(b)

    def _placeholder(self, key: tuple[str, int]) -> sp.Symbol:
        sym = self.placeholder.get(key)
        if sym is None:
            sym = sp.Dummy(f"{key[0]}{key[1]}", real=True)
            self.placeholder[key] = sym
        return sym

    def _local(self, key: tuple[str, int], zero: bool = False):
        """The relation of one bond variable in placeholders of the variables it reads,
        and those variables (with ``zero``, only the variables: each reads as 0)."""
        self.recording, self.stand_in_zero = [], zero
        try:
            expr = self._relation(key)
            return expr, list(dict.fromkeys(self.recording))
        finally:
            self.recording, self.stand_in_zero = None, False

    def find_loops(self) -> None:
        """Group the bond variables that depend on each other (the algebraic loops)."""
        keys = [(v, b.index) for b in self.g.bonds for v in ("e", "f")]
        deps = {k: self._local(k, zero=True)[1] for k in keys}
        self.loops = cyclic_components(keys, deps)
        for i, comp in enumerate(self.loops):
            for k in comp:
                self.loop_of[k] = i
                self.local[k] = self._local(k)

    def _solve_loop(self, loop: int) -> None:
        comp = self.loops[loop]
        inside = set(comp)
        known = {}
        for k in comp:
            for dep in self.local[k][1]:
                if dep not in inside:
                    known[self._placeholder(dep)] = self._get(dep[0], self.g.bonds[dep[1]])
        unknowns = [self._placeholder(k) for k in comp]
        try:
            values = solve_loop(unknowns, [self.local[k][0] for k in comp], known)
        except LoopError as exc:
            ends = {self.g.bonds[i].tail for _, i in comp} | {self.g.bonds[i].head for _, i in comp}
            links = {f"{self.g.bonds[i].tail}->{self.g.bonds[i].head}" for _, i in comp}
            through = [a for a in self.c.arbitrary if a in ends or a in links]
            where = ", ".join(through) or ", ".join(sorted(ends))
            msg = f"cannot solve the algebraic loop through {where}: {exc}"
            raise BondGraphError(msg) from None
        for k, x in zip(comp, unknowns, strict=True):
            self.memo[k] = values[x]

    def effort(self, b: Bond) -> sp.Expr:
        return self._get("e", b)

    def flow(self, b: Bond) -> sp.Expr:
        return self._get("f", b)

    # -- constitutive and junction relations --------------------------------------
    def _effort(self, b: Bond) -> sp.Expr:
        recv = self.into[b.index]
        name = b.other(recv)  # the element that computes the effort
        el = self.g.elements[name]
        k = el.kind
        s = _sign(b, name)
        if k == "Se":
            return symbol(name) if el.value is None else el.value
        if k == "C":
            if name in self.dep_unknown:
                raise BondGraphError(f"internal: C {name!r} computes effort")  # pragma: no cover
            q = self.state_sym[name]
            return el.value * q if el.law is None else el.law.xreplace({symbol("q"): q})
        if k == "I":
            return self.dep_unknown[name]
        if k == "R":
            f_el = s * self.flow(b)
            if el.law is None:
                return el.value * f_el
            fs, es = symbol("f"), symbol("e")
            if fs in el.law.free_symbols:
                return el.law.xreplace({fs: f_el})
            return _solve_law(el.law, fs, es, f_el, name)
        if k == "0":
            return self.effort(self._strong(name))
        if k == "1":
            total = sp.Integer(0)
            for o in self.adj[name]:
                if o.index != b.index:
                    total += _sign(o, name) * self.effort(o)
            return -_sign(b, name) * total
        if k in ("TF", "MTF"):
            if b.tail == name:  # output effort from input effort
                return el.value * self.effort(self._port(name, "in"))
            return self.effort(self._port(name, "out")) / el.value
        if k in ("GY", "MGY"):
            other = self._port(name, "out" if b.head == name else "in")
            return el.value * self.flow(other)
        if k == "DTF":
            strong = self._strong(name)
            if strong.head == name:  # effort arrives at the input
                return self.effort(strong) / 2
            if b.head == name:  # the input effort from an output's effort
                return 2 * self.effort(strong)
            return self.effort(strong)
        raise BondGraphError(f"element {name!r} ({k}) cannot compute an effort")  # pragma: no cover

    def _flow(self, b: Bond) -> sp.Expr:
        name = self.into[b.index]  # the element that receives effort computes flow
        el = self.g.elements[name]
        k = el.kind
        s = _sign(b, name)
        if k == "Sf":
            value = symbol(name) if el.value is None else el.value
            return -s * value
        if k == "I":
            p = self.state_sym[name]
            f_el = p / el.value if el.law is None else el.law.xreplace({symbol("p"): p})
            return s * f_el
        if k == "C":
            return s * self.dep_unknown[name]
        if k == "R":
            e_el = self.effort(b)
            fs, es = symbol("f"), symbol("e")
            if el.law is None:
                f_el = e_el / el.value
            elif es in el.law.free_symbols:
                f_el = el.law.xreplace({es: e_el})
            else:
                f_el = _solve_law(el.law, es, fs, e_el, name)
            return s * f_el
        if k == "0":
            total = sp.Integer(0)
            for o in self.adj[name]:
                if o.index != b.index:
                    total += _sign(o, name) * self.flow(o)
            return -_sign(b, name) * total
        if k == "1":
            return self.flow(self._strong(name))
        if k in ("TF", "MTF"):
            if b.head == name:  # input flow from output flow
                return el.value * self.flow(self._port(name, "out"))
            return self.flow(self._port(name, "in")) / el.value
        if k in ("GY", "MGY"):
            other = self._port(name, "out" if b.head == name else "in")
            return self.effort(other) / el.value
        if k == "DTF":
            b_in = self._port(name, "in")
            left, right = self._port(name, "left"), self._port(name, "right")
            if b.index == b_in.index:
                return (self.flow(left) + self.flow(right)) / 2
            other = right if b.index == left.index else left
            return 2 * self.flow(b_in) - self.flow(other)
        raise BondGraphError(f"element {name!r} ({k}) cannot compute a flow")  # pragma: no cover

    def element_covariable(self, name: str) -> sp.Expr:
        """Flow of an I or effort of a C in the element's own sign convention."""
        b = self.adj[name][0]
        if self.g.elements[name].kind == "I":
            return _sign(b, name) * self.flow(b)
        return self.effort(b)


def _flow_at(d: _Deriver, name: str) -> sp.Expr:
    el = d.g.elements[name]
    bonds = d.adj[name]
    if el.kind == "1":
        return d.flow(bonds[0])
    if el.kind in ("I", "C", "R", "Se", "Sf"):
        return _sign(bonds[0], name) * d.flow(bonds[0])
    raise BondGraphError(f"integrator on {name!r}: the element must be a 1-junction or a one-port")


def derive(graph: BondGraph, *, outputs: dict[str, tuple] | None = None) -> StateEquations:
    """Assign causality to ``graph`` and derive its explicit state equations."""
    with deep_recursion():
        return _derive(graph, outputs)


def _derive(graph: BondGraph, outputs: dict[str, tuple] | None) -> StateEquations:
    caus = assign_causality(graph)
    d = _Deriver(graph, caus)
    d.find_loops()
    states: list[sp.Symbol] = []
    infos: list[StateInfo] = []
    rhs: list[sp.Expr] = []
    for name in caus.integral:
        el = graph.elements[name]
        b = d.adj[name][0]
        sym = d.state_sym[name]
        states.append(sym)
        if el.kind == "I":
            infos.append(StateInfo(sym, name, "p"))
            rhs.append(d.effort(b))
        else:
            infos.append(StateInfo(sym, name, "q"))
            rhs.append(_sign(b, name) * d.flow(b))
    for state, name in graph.integrators.items():
        sym = symbol(state)
        states.append(sym)
        infos.append(StateInfo(sym, name, "integral"))
        rhs.append(_flow_at(d, name))
    for b in graph.bonds:  # every bond variable, for outputs
        d.effort(b)
        d.flow(b)
    dep_cov = {name: d.element_covariable(name) for name in caus.derivative}

    # storage elements in derivative causality (algebraic loops are solved already)
    state_index = {s: i for i, s in enumerate(states)}
    scale: dict[sp.Symbol, sp.Expr] = {}
    z_sub: dict[sp.Symbol, sp.Expr] = {}
    eliminated: dict[str, str] = {}
    effective: dict[str, sp.Expr] = {}
    if caus.derivative:
        deps = list(caus.derivative)
        zs = [d.dep_unknown[n] for n in deps]
        zset = set(zs)
        inputs_now = {symbol(n) for n, el in graph.elements.items() if el.is_input}
        inputs_now |= {symbol(s) for s in graph.signals}
        weights = {}
        for n in deps:
            el = graph.elements[n]
            if el.law is not None:
                raise BondGraphError(
                    f"non-linear element {n!r} is in derivative causality; it cannot be "
                    "eliminated: add a compliance or an inertia next to it"
                )
            weights[n] = el.value if el.kind == "I" else 1 / el.value
            cov = dep_cov[n]
            if cov.free_symbols & zset:
                raise BondGraphError(
                    f"element {n!r} in derivative causality depends on another dependent "
                    "storage element (higher-index system); add a compliance or inertia"
                )
        G = {}
        for i, e in enumerate(rhs):
            for zi, z in enumerate(zs):
                if z in e.free_symbols:
                    g = sp.diff(e, z)
                    if g.free_symbols & zset:
                        raise BondGraphError(  # pragma: no cover - junction structures are linear
                            "state equations are not linear in the dependent storage variables"
                        )
                    G[(i, zi)] = g
        # elements whose unknown does not enter the state equations (e.g. a C across an
        # effort source) need no solve; their variable follows from the final rhs
        decoupled = [n for zi, n in enumerate(deps) if not any(j == zi for (_, j) in G)]
        for n in deps:
            if n not in decoupled and dep_cov[n].free_symbols & inputs_now:
                raise BondGraphError(
                    f"element {n!r} in derivative causality is driven directly by an input "
                    "source and feeds back into the states; its equation would need the "
                    "input's derivative"
                )
        # merge candidates
        merged_into: dict[str, int] = {}
        for zi, n in enumerate(deps):
            if n in decoupled:
                continue
            cov = dep_cov[n]
            deps_states = [s for s in cov.free_symbols if s in state_index]
            rows = [i for (i, j) in G if j == zi]
            if len(deps_states) != 1:
                continue
            j = state_index[deps_states[0]]
            target = infos[j]
            tel = graph.elements[target.element]
            kind = graph.elements[n].kind
            if target.kind != ("p" if kind == "I" else "q") or tel.law is not None:
                continue
            c = sp.diff(cov, states[j])
            if c.free_symbols & set(states) or rows != [j] or G[(j, zi)].free_symbols & set(states):
                continue
            if sp.expand(cov - c * states[j]) != 0:
                continue
            merged_into[n] = j
        lam: dict[int, sp.Expr] = {}
        for n, j in merged_into.items():
            zi = deps.index(n)
            c = sp.diff(dep_cov[n], states[j])
            lam[j] = lam.get(j, sp.Integer(1)) - G[(j, zi)] * weights[n] * c
        for j, lj in lam.items():
            tname = infos[j].element
            tel = graph.elements[tname]
            if tel.kind == "I":
                eff = sp.expand(tel.value * lj)
                lam[j] = eff / tel.value
            else:
                eff = sp.factor(sp.cancel(tel.value / lj))
                lam[j] = tel.value / eff
            effective[tname] = eff
            # the state now belongs to the merged element: x_old = x_new / lambda, written
            # so that p/I_old becomes p/I_eff (and k q_old becomes k_eff q) without simplify
            scale[states[j]] = states[j] / lam[j]
            members = tuple(n for n, jj in merged_into.items() if jj == j)
            infos[j] = StateInfo(states[j], tname, infos[j].kind, members)
            for n in members:
                eliminated[n] = tname

        def rescale(e: sp.Expr) -> sp.Expr:
            return e.xreplace(scale) if scale else e

        f0 = [rescale(e.xreplace({z: sp.Integer(0) for z in zs})) for e in rhs]
        general = [n for n in deps if n not in merged_into and n not in decoupled]
        if general:
            gi = [deps.index(n) for n in general]
            m, nstate = len(general), len(states)
            Gg = sp.zeros(nstate, m)
            for (i, zi), g in G.items():
                if zi in gi:
                    Gg[i, gi.index(zi)] = rescale(g)
            covs = sp.Matrix([rescale(dep_cov[n]) for n in general])
            # z = W Jx dx/dt and dx/dt = f0 + G z. Jx is non-zero only in the columns of
            # the few states S the dependent elements move with, so with U = W Jx[:, S]
            # and V = G[S, :]: z = (I - U V)^-1 U f0[S] = U (I - V U)^-1 f0[S], which
            # needs an |S| x |S| solve instead of an m x m one (|S| = 1 for any number
            # of pistons on one crank).
            involved = sorted(
                set().union(*(c.free_symbols for c in covs)) & set(states), key=states.index
            )
            cols = [states.index(x) for x in involved]
            if cols:
                W = sp.diag(*[weights[n] for n in general])
                U = W * covs.jacobian(involved)
                V = Gg.extract(cols, list(range(m)))
                f0s = sp.Matrix([f0[c] for c in cols])
                small = sp.eye(len(cols)) - V * U
                zg = list(U * small.LUsolve(f0s))
            else:
                # co-variables free of states (a law such as f = -J on the other
                # inertia) are constant: the dependent elements do not accelerate
                zg = [sp.Integer(0)] * m
            for n, z in zip(general, zg, strict=True):
                z_sub[d.dep_unknown[n]] = z
                coupled = covs[general.index(n)].free_symbols & set(states)
                eliminated[n] = (
                    "coupled: " + ", ".join(sorted(str(s) for s in coupled))
                    if coupled
                    else "constant (no state)"
                )
            new_rhs = []
            for i in range(nstate):
                e = f0[i]
                for k in range(m):
                    if Gg[i, k] != 0:
                        e = e + Gg[i, k] * zg[k]
                new_rhs.append(e)
            f0 = new_rhs
        for n, j in merged_into.items():
            c = sp.diff(dep_cov[n], states[j])
            # z = W c dx_j/dt (old coordinates) = W c (dx'_j/dt) / lambda_j
            z_sub[d.dep_unknown[n]] = weights[n] * c * f0[j] / lam[j]
        rhs = f0
        xdot = dict(zip(states, rhs, strict=True))
        for n in decoupled:
            cov = rescale(dep_cov[n])
            rate = sum(
                (sp.diff(cov, x) * xdot[x] for x in cov.free_symbols if x in xdot), sp.Integer(0)
            )
            for u in sorted(cov.free_symbols & inputs_now, key=str):
                # the input's time derivative, as its own symbol
                rate += sp.diff(cov, u) * symbol(f"d{u.name}_dt")
            z_sub[d.dep_unknown[n]] = weights[n] * rate
            eliminated[n] = "decoupled (no state)"

    def finish(e: sp.Expr) -> sp.Expr:
        if scale:
            e = e.xreplace(scale)
        if z_sub:
            e = e.xreplace(z_sub)
        return e

    n_b = len(graph.bonds)
    efforts = [finish(d.memo[("e", i)]) for i in range(n_b)]
    flows = [finish(d.memo[("f", i)]) for i in range(n_b)]
    eq = StateEquations(
        graph=graph,
        causality=caus,
        states=states,
        state_info=infos,
        rhs=rhs,
        efforts=efforts,
        flows=flows,
        eliminated=eliminated,
        effective_parameters=effective,
    )
    for name, spec in (outputs or {}).items():
        eq.add_output(name, *spec)
    return eq


@dataclass
class StateEquations:
    """Explicit first-order state equations ``dx/dt = f(x, u, parameters)``.

    Attributes
    ----------
    states : list of sympy.Symbol
        ``p_<element>`` for each I and ``q_<element>`` for each C in integral
        causality, then integrator states.
    rhs : list of sympy.Expr
        The right-hand sides, in the order of ``states``.
    efforts, flows : list of sympy.Expr
        Every bond's effort and flow as functions of states and inputs.
    eliminated : dict
        Each storage element in derivative causality -> the element it was merged
        into (or ``"coupled: ..."`` when it was eliminated by a linear solve).
    effective_parameters : dict
        Merged element -> its combined inertia or stiffness.
    outputs : dict
        Named outputs ``y = g(x, u)``.
    """

    graph: BondGraph
    causality: Causality
    states: list[sp.Symbol]
    state_info: list[StateInfo]
    rhs: list[sp.Expr]
    efforts: list[sp.Expr]
    flows: list[sp.Expr]
    eliminated: dict[str, str] = field(default_factory=dict)
    effective_parameters: dict[str, sp.Expr] = field(default_factory=dict)
    outputs: dict[str, sp.Expr] = field(default_factory=dict)

    # -- symbols ------------------------------------------------------------------
    @property
    def inputs(self) -> list[sp.Symbol]:
        """Input signals (sources without a value, MTF/MGY signals), in graph order."""
        names = [n for n, el in self.graph.elements.items() if el.is_input]
        names += sorted(self.graph.signals)
        return [symbol(n) for n in names]

    @functools.cached_property
    def parameters(self) -> list[sp.Symbol]:
        """Every other free symbol of the equations and outputs, sorted by name.

        Kept once found: one structure's equations serve every model of it."""
        known = set(self.states) | set(self.inputs) | {_TIME}
        free: set[sp.Symbol] = set()
        with deep_recursion():
            for e in list(self.rhs) + list(self.outputs.values()):
                free |= e.free_symbols
        for el in self.graph.elements.values():
            for e in (el.value,):
                if e is not None:
                    free |= e.free_symbols
        return sorted((s for s in free - known if s.name not in ("p", "q", "e", "f")), key=str)

    def rhs_dict(self) -> dict[sp.Symbol, sp.Expr]:
        """State symbol -> right-hand side."""
        return dict(zip(self.states, self.rhs, strict=True))

    def state_names(self) -> list[str]:
        """Names of the states, in order."""
        return [s.name for s in self.states]

    # -- port variables and outputs -------------------------------------------------
    def _bond_for(self, where) -> tuple[Bond, int]:
        if isinstance(where, int):
            if not 0 <= where < len(self.graph.bonds):
                raise BondGraphError(f"no bond with index {where}")
            return self.graph.bonds[where], 1
        if where not in self.graph.elements:
            raise BondGraphError(f"unknown element {where!r}")
        bonds = self.graph.bonds_of(where)
        return bonds[0], _sign(bonds[0], where)

    def effort(self, where) -> sp.Expr:
        """Effort at an element (a one-port or a 0-junction) or of a bond index."""
        b, _ = self._bond_for(where)
        if isinstance(where, str):
            kind = self.graph.elements[where].kind
            if kind == "1" or kind in ("TF", "GY", "MTF", "MGY", "DTF"):
                raise BondGraphError(
                    f"element {where!r} ({kind}) has no single effort; ask for a bond index"
                )
        return self.efforts[b.index]

    def flow(self, where) -> sp.Expr:
        """Flow into an element (one-port sign convention), at a 1-junction, or of a bond."""
        b, s = self._bond_for(where)
        if isinstance(where, str):
            kind = self.graph.elements[where].kind
            if kind == "1":
                return self.flows[b.index]
            if kind == "0" or kind in ("TF", "GY", "MTF", "MGY", "DTF"):
                raise BondGraphError(
                    f"element {where!r} ({kind}) has no single flow; ask for a bond index"
                )
        return s * self.flows[b.index]

    def add_output(self, name: str, where, variable: str = "effort") -> sp.Expr:
        """Register a named output: the ``"effort"`` or ``"flow"`` at ``where``.

        With ``variable="expr"``, ``where`` is the output's expression itself.
        """
        if variable == "effort":
            expr = self.effort(where)
        elif variable == "flow":
            expr = self.flow(where)
        elif variable == "expr":
            expr = where
        else:
            raise BondGraphError(f"output {name!r}: variable must be 'effort' or 'flow'")
        self.outputs[name] = expr
        return expr

    def state_derivative(self, state: str | sp.Symbol) -> sp.Expr:
        """Right-hand side of one state."""
        sym = symbol(state) if isinstance(state, str) else state
        return self.rhs[self.states.index(sym)]

    # -- linearisation ------------------------------------------------------------
    def linearise(
        self,
        operating_point: dict | None = None,
        *,
        inputs: list | None = None,
        outputs: list[str] | None = None,
    ) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix, sp.Matrix]:
        """Exact Jacobians A, B, C, D of the equations at an operating point.

        Parameters
        ----------
        operating_point : dict, optional
            State / input symbol (or name) -> value; omitted symbols stay symbolic
            (a linear model needs none).
        inputs : list, optional
            Input symbols or names for the columns of B and D (default: all inputs).
        outputs : list of str, optional
            Output names for the rows of C and D (default: all registered outputs).
        """
        u = [symbol(i) if isinstance(i, str) else i for i in (inputs or self.inputs)]
        names = list(self.outputs) if outputs is None else list(outputs)
        for n in names:
            if n not in self.outputs:
                raise BondGraphError(f"unknown output {n!r}; known: {', '.join(self.outputs)}")
        ys = [self.outputs[n] for n in names]
        A = _sparse_jacobian(self.rhs, self.states)
        B = _sparse_jacobian(self.rhs, u)
        C = _sparse_jacobian(ys, self.states)
        D = _sparse_jacobian(ys, u)
        if operating_point:
            sub = {(symbol(k) if isinstance(k, str) else k): v for k, v in operating_point.items()}
            with deep_recursion():
                A, B, C, D = (M.xreplace(sub) for M in (A, B, C, D))
        return A, B, C, D

    # -- energy -----------------------------------------------------------------------
    def stored_energy(self) -> sp.Expr:
        """Energy in every I and C (merged ones included) as a function of the states.

        A linear inertia stores ``I f**2 / 2`` and a linear spring ``e**2 / (2 k)``. An
        element with a non-linear law stores the integral of its law from zero: a C
        with ``e = law(q)`` stores ``E = integral of law dq`` from 0 to its displacement,
        an I with ``f = law(p)`` stores ``E = integral of law dp`` from 0 to its momentum
        (such an element always has its own state, ``q_<name>`` or ``p_<name>``).

        Raises
        ------
        BondGraphError
            For a law that sympy cannot integrate in closed form; the message names
            the element and its law.
        """
        total = sp.Integer(0)
        for name, el in self.graph.elements.items():
            if el.kind not in ("I", "C"):
                continue
            b = self.graph.bonds_of(name)[0]
            if el.law is not None:
                own = symbol("p" if el.kind == "I" else "q")
                state = symbol(("p_" if el.kind == "I" else "q_") + name)
                total += _law_energy(el.law, own, name).xreplace({own: state})
            elif el.kind == "I":
                f = self.flows[b.index]
                total += el.value * f**2 / 2
            else:
                e = self.efforts[b.index]
                total += e**2 / (2 * el.value)
        return total

    def power_balance(self) -> sp.Expr:
        """dE/dt - (source power - dissipated power); zero for a correct derivation."""
        energy = self.stored_energy()
        de = sum(
            (sp.diff(energy, s) * f for s, f in zip(self.states, self.rhs, strict=True)),
            sp.Integer(0),
        )
        # an element in derivative causality driven by a source stores energy that follows
        # the input, not a state; its rate uses the same d<u>_dt symbols as its equation
        for u in sorted(energy.free_symbols & set(self.inputs), key=str):
            de += sp.diff(energy, u) * symbol(f"d{u.name}_dt")
        # power delivered by sources minus power dissipated = -(power into them all)
        net = sp.Integer(0)
        for name, el in self.graph.elements.items():
            if el.kind in ("Se", "Sf", "R"):
                b = self.graph.bonds_of(name)[0]
                net -= _sign(b, name) * self.efforts[b.index] * self.flows[b.index]
        return de - net

    # -- presentation (see drivetrain.bondgraph.render) --------------------------------
    def to_text(self) -> str:
        """Plain-text equations, one per line."""
        from drivetrain.bondgraph.render import equations_text

        with deep_recursion():
            return equations_text(self)

    def to_latex(self) -> str:
        """LaTeX equations (an ``align`` environment)."""
        from drivetrain.bondgraph.render import equations_latex

        with deep_recursion():
            return equations_latex(self)

    def to_json_dict(self) -> dict:
        """JSON-ready dict: states, inputs, parameters, equations, eliminated."""
        with deep_recursion():
            return self._json_dict()

    def _json_dict(self) -> dict:
        return {
            "states": self.state_names(),
            "inputs": [s.name for s in self.inputs],
            "parameters": [s.name for s in self.parameters],
            "equations": {s.name: sp.sstr(e) for s, e in zip(self.states, self.rhs, strict=True)},
            "outputs": {k: sp.sstr(v) for k, v in self.outputs.items()},
            "eliminated": dict(self.eliminated),
            "effective_parameters": {k: sp.sstr(v) for k, v in self.effective_parameters.items()},
        }

    def lambdify(self, parameter_values: dict | None = None):
        """Numeric right-hand side ``f(x, u) -> dx/dt`` with parameters substituted.

        Parameters
        ----------
        parameter_values : dict, optional
            Parameter symbol or name -> number. Every parameter must be given.
        """
        import numpy as np

        values = _numeric_subs(self.parameters, parameter_values)
        with deep_recursion():
            exprs = [e.xreplace(values) for e in self.rhs]
            fn = sp.lambdify([self.states, self.inputs], exprs, modules="numpy")

        def f(x, u=()):
            return np.asarray(fn(list(x), list(u)), dtype=float)

        return f


@functools.lru_cache(maxsize=256)
def _law_energy(law: sp.Expr, own: sp.Symbol, name: str) -> sp.Expr:
    """Integral of ``law`` over its own variable ``own`` from 0 to ``own``."""
    s = sp.Dummy(own.name, real=True)
    energy = sp.integrate(law.xreplace({own: s}), (s, 0, own))
    if energy.has(sp.Integral):
        raise BondGraphError(
            f"element {name!r}: cannot integrate its law {law} over {own} in closed form, "
            "so its stored energy (and the power balance) is not available"
        )
    return energy


def _numeric_subs(params: list[sp.Symbol], values: dict | None) -> dict:
    values = {(k.name if isinstance(k, sp.Symbol) else k): v for k, v in (values or {}).items()}
    missing = [p.name for p in params if p.name not in values]
    if missing:
        raise BondGraphError(f"missing values for parameters: {', '.join(missing)}")
    return {p: sp.Float(values[p.name]) for p in params}


def _sparse_jacobian(exprs: list[sp.Expr], syms: list[sp.Symbol]) -> sp.Matrix:
    """Jacobian built from each expression's own free symbols (linear cost).

    The derivatives are taken on shared nodes (:mod:`drivetrain.bondgraph.nested`):
    each part of an expression is differentiated once, however often it recurs and
    however deep it is nested (the solution of an algebraic loop).
    """
    index = {s: j for j, s in enumerate(syms)}
    M = sp.zeros(len(exprs), len(syms))
    alg = Algebra()
    for i, e in enumerate(exprs):
        node = alg.from_sympy(sp.sympify(e))
        for s in alg.symbols(node):
            j = index.get(s)
            if j is not None:
                M[i, j] = alg.to_sympy(alg.derivative(node, s))
    return M
