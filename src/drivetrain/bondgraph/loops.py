"""Algebraic loops: cycles among the bond variables, solved by ordered elimination.

After causality assignment each bond variable is computed by one element from a
few other bond variables (its *local relation*). Where these relations form a
cycle, through R elements and junctions whose causality was chosen freely, the
variables of each strongly connected component are the unknowns of a system
``x_i = r_i(x, k)`` in the known variables ``k`` that feed the loop. Relations
that are linear in the unknowns form a sparse system, solved as a signal-flow
graph:

* each row is kept as coefficients, ``x_i = sum_j a_ij x_j + sum_k g_ik k``;
* the unknown with the fewest products ``(users) x (dependencies)`` is eliminated
  next (Markowitz's rule: the least fill), fewer users first among equals; every
  row that uses it receives its row, scaled, and a row that refers to itself is
  divided through by ``1 - a_ii``;
* back substitution in the reverse order gives every unknown as a combination
  of the known variables.

No expression is expanded, cancelled or simplified: the coefficients stay nested
(a resistor ladder gives continued fractions), each value is a sum of known
variables with coefficients that share their common parts, and the size of the
result grows with the size of the network, not exponentially. The arithmetic is
done on the nodes of :mod:`drivetrain.bondgraph.nested`, and only the results
become sympy expressions.

Relations that are not linear in the unknowns (a non-linear R inside the loop)
keep their own unknowns: the linear rows are solved in terms of them, and the
remaining non-linear equations, usually one or two, go to :func:`sympy.solve`.
"""

from __future__ import annotations

import heapq
import random
from collections.abc import Hashable, Iterable, Mapping, Sequence

import sympy as sp

from drivetrain.bondgraph.nested import ADD, ATOM, NUM, Algebra, Node

__all__ = ["LoopError", "cyclic_components", "solve_loop"]


class LoopError(Exception):
    """The loop equations have no unique solution (the caller names the loop)."""


def cyclic_components(
    nodes: Sequence[Hashable], deps: Mapping[Hashable, Iterable[Hashable]]
) -> list[list[Hashable]]:
    """Strongly connected components of ``deps`` that contain a cycle.

    Tarjan's algorithm, without recursion so that long networks do not reach
    Python's recursion limit. A component comes after every component it depends
    on; its nodes are listed in the order of ``nodes``.
    """
    position = {v: i for i, v in enumerate(nodes)}
    index: dict[Hashable, int] = {}
    low: dict[Hashable, int] = {}
    on_stack: set[Hashable] = set()
    stack: list[Hashable] = []
    found: list[list[Hashable]] = []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        work = [(root, iter(deps.get(root, ())))]
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(deps.get(w, ()))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    u = work[-1][0]
                    low[u] = min(low[u], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1 or v in set(deps.get(v, ())):
                        found.append(sorted(comp, key=position.__getitem__))
    return found


class _Probe:
    """Numeric value of nodes at one random point, memoised.

    Tells a pivot ``1 - a_ii`` that vanishes for every value of the symbols but is
    not written as 0 from a genuine one.
    """

    def __init__(self, seed: int):
        self._rng = random.Random(seed)
        self._point: dict[sp.Symbol, float] = {}
        self._memo: dict[int, complex] = {}

    def __call__(self, n: Node) -> complex | None:
        try:
            return self._value(n)
        except (TypeError, ValueError, ZeroDivisionError, OverflowError, RecursionError):
            return None

    def _value(self, n: Node) -> complex:
        hit = self._memo.get(n.uid)
        if hit is not None:
            return hit
        if n.kind == NUM:
            v = complex(n.value)
        elif n.kind == ATOM and n.value.is_Symbol:
            v = self._point.setdefault(n.value, self._rng.uniform(0.5, 2.0))
        elif n.kind == ATOM:
            point = {s: self._point.setdefault(s, self._rng.uniform(0.5, 2.0))
                     for s in n.value.free_symbols}
            v = complex(n.value.xreplace({s: sp.Float(x) for s, x in point.items()}).evalf())
        elif n.kind == ADD:
            v = complex(n.value) + sum(complex(c) * self._value(t) for t, c in n.items)
        else:
            v = complex(n.value)
            for b, e in n.items:
                v *= self._value(b) ** e
        self._memo[n.uid] = v
        return v


class _Linear:
    """Elimination of the linear rows of one loop."""

    def __init__(self, alg: Algebra, unknowns, rows, order):
        self.alg = alg
        self.rows = rows  # x -> (coefficients {y: node}, constant node)
        self.order = order
        self.users = {x: set() for x in unknowns}
        for x, (coef, _) in rows.items():
            for y in coef:
                if y in self.users:
                    self.users[y].add(x)
        self.probes = (_Probe(1), _Probe(2))

    def _through(self, p: Node, a: Node | None) -> Node:
        """``p / (1 - a)``: a term passed through a pivot whose self-loop is ``a``.

        When every factor of ``p`` is a factor of ``a = p m`` (a subnetwork's
        admittance closing the loop of a series resistor), the term is written
        ``1 / (1/p - m)``: ``p`` then appears once, and a ladder of such steps stays
        a continued fraction instead of doubling its size at each rung.
        """
        alg = self.alg
        if a is None or p is alg.zero:
            return p
        own = alg.factors(p)
        # a product of plain symbols may appear twice: the form without 1/p keeps
        # p = 0 (a resistance of zero) finite
        if any(b.kind != ATOM for b in alg.bases(p)):
            loop = alg.factors(a)
            if all(loop.get(u) == e for u, e in own.items()):
                inv = alg.inverse(p)
                return alg.inverse(alg.add(inv, alg.mul(alg.minus_one, a, inv)))
        return alg.mul(p, alg.inverse(alg.add(alg.one, alg.mul(alg.minus_one, a))))

    def _vanishes(self, a: Node) -> bool:
        """True if the pivot ``1 - a`` is zero: exactly, or at every probe point."""
        if a is self.alg.one:
            return True
        if a.kind == NUM:
            return False
        for probe in self.probes:
            v = probe(a)
            if v is None or abs(1 - v) > 1e-9 * max(1.0, abs(v)):
                return False
        return True

    def _cost(self, x) -> tuple[int, int, int]:
        users = self.users[x]
        n_users = len(users) - (x in users)
        coef = self.rows[x][0]
        n_deps = sum(1 for y in coef if y in self.users and y != x)
        return (n_users * n_deps, n_users, self.order[x])

    def _pick(self, heap: list) -> object:
        """The next pivot: least cost, and not a vanishing one."""
        rows = self.rows
        skipped = []
        pivot = None
        while heap:
            cost, x = heapq.heappop(heap)
            if x not in rows or cost != self._cost(x):
                continue  # stale: the row changed and was queued again
            a = rows[x][0].get(x)
            if a is not None and self._vanishes(a):
                skipped.append((cost, x))  # another order may still solve the system
                continue
            pivot = x
            break
        for entry in skipped:
            heapq.heappush(heap, entry)
        if pivot is None:
            raise LoopError("the loop equations are singular")
        return pivot

    def solve(self) -> list[tuple]:
        """Eliminate every row; return them in elimination order for back substitution."""
        alg, rows, users = self.alg, self.rows, self.users
        heap = [(self._cost(x), x) for x in rows]
        heapq.heapify(heap)
        done = []
        while rows:
            pivot = self._pick(heap)
            coef, const = rows.pop(pivot)
            a = coef.pop(pivot, None)
            users[pivot].discard(pivot)
            touched = set()
            for y in coef:
                if y in users:
                    users[y].discard(pivot)
                    touched.add(y)
            for k in sorted(users.pop(pivot), key=self.order.__getitem__):
                touched.add(k)
                ck, bk = rows[k]
                w = ck.pop(pivot)
                for y, c in coef.items():
                    t = self._through(alg.mul(w, c), a)
                    total = alg.add(ck[y], t) if y in ck else t
                    if total is alg.zero:
                        ck.pop(y, None)
                        if y in users:
                            users[y].discard(k)
                    else:
                        ck[y] = total
                        if y in users:
                            users[y].add(k)
                if const is not alg.zero:
                    bk = alg.add(bk, self._through(alg.mul(w, const), a))
                rows[k] = (ck, bk)
            for x in touched:
                if x in rows:
                    heapq.heappush(heap, (self._cost(x), x))
            done.append((pivot, coef, const, a))
        return done

    def back_substitute(self, done) -> dict:
        """Each unknown as ({outside variable: coefficient node}, constant node)."""
        alg = self.alg
        values: dict = {}
        for x, coef, const, a in reversed(done):
            combo: dict = {}
            base = self._through(const, a)
            for y, c in coef.items():
                g = self._through(c, a)
                if y in values:
                    inner, b0 = values[y]
                    base = alg.add(base, alg.mul(g, b0)) if b0 is not alg.zero else base
                    for k, h in inner.items():
                        t = alg.mul(g, h)
                        combo[k] = alg.add(combo[k], t) if k in combo else t
                else:
                    combo[y] = alg.add(combo[y], g) if y in combo else g
            values[x] = ({k: h for k, h in combo.items() if h is not alg.zero}, base)
        return values


def solve_loop(
    unknowns: Sequence[sp.Symbol],
    relations: Sequence[sp.Expr],
    known: Mapping[sp.Symbol, sp.Expr],
) -> dict[sp.Symbol, sp.Expr]:
    """Solve ``x_i = relations[i]`` for the unknowns ``x_i``.

    Parameters
    ----------
    unknowns : sequence of sympy.Symbol
        Placeholders of the loop's variables.
    relations : sequence of sympy.Expr
        Local relation of each unknown, in placeholders of unknowns and of known
        variables.
    known : mapping
        Placeholder of each known variable that a relation uses -> its expression.

    Returns
    -------
    dict
        Each unknown -> its expression in the known variables.

    Raises
    ------
    LoopError
        When the equations have no unique solution (a loop without resistance whose
        flow split is undefined, or a non-linear law with several roots).
    """
    inner = set(unknowns)
    order = {x: i for i, x in enumerate(unknowns)}
    alg = Algebra()
    rows: dict = {}
    nonlinear: dict[sp.Symbol, sp.Expr] = {}
    outside = set(known)
    for x, r in zip(unknowns, relations, strict=True):
        free = r.free_symbols
        coef = {y: sp.diff(r, y) for y in sorted(free & inner, key=order.__getitem__)}
        if any(a.free_symbols & inner for a in coef.values()):
            nonlinear[x] = r
            continue
        # a known variable that enters linearly becomes a column of its own, so that
        # each value is a sum of known variables with coefficients of parameters
        for y in sorted(free & outside, key=str):
            a = sp.diff(r, y)
            if not a.free_symbols & outside:
                coef[y] = a
        const = r.xreplace({y: sp.Integer(0) for y in coef}).xreplace(known)
        rows[x] = ({y: alg.from_sympy(a) for y, a in coef.items() if a != 0},
                   alg.from_sympy(const))
    # the unknowns of non-linear rows are solved last: for the linear rows they are
    # known variables
    linear = [x for x in unknowns if x in rows]
    lin = _Linear(alg, linear, rows, order)
    try:
        values = lin.back_substitute(lin.solve())
    except ZeroDivisionError as exc:
        raise LoopError("the loop equations are singular") from exc

    def expression(x, subs) -> sp.Expr:
        combo, const = values[x]
        terms = [alg.mul(h, alg.from_sympy(subs[y])) for y, h in combo.items()]
        return alg.to_sympy(alg.add(const, *terms))

    result: dict[sp.Symbol, sp.Expr] = {}
    subs = dict(known)
    if nonlinear:
        for x in nonlinear:
            subs[x] = x
        reduced = {x: r.xreplace({y: expression(y, subs) for y in linear if y in r.free_symbols})
                   for x, r in nonlinear.items()}
        names = sorted(nonlinear, key=order.__getitem__)
        eqs = [x - reduced[x].xreplace(known) for x in names]
        # sympy.solve can run for minutes and gigabytes on an equation such as
        # x + sin(a + b x) (a law like sin(f) inside the loop): only rational
        # equations go to it
        if not all(eq.is_rational_function(*names) for eq in eqs):
            raise LoopError("a non-linear law inside it is not a rational function of the "
                            "loop variables; add a storage element to break the loop")
        if len(names) == 1 and eqs[0].is_polynomial(names[0]):
            degree = sp.degree(eqs[0], names[0])
            if degree > 1:
                # several roots; sympy would spend minutes writing them all out first
                raise LoopError(f"the loop equation is a polynomial of degree {degree}: "
                                "it has several roots")
        try:
            sols = sp.solve(eqs, names, dict=True)
        except NotImplementedError as exc:
            raise LoopError("sympy cannot solve the non-linear loop equations") from exc
        if len(sols) != 1 or set(sols[0]) != set(names):
            raise LoopError("the non-linear loop equations have no unique solution")
        for x in names:
            subs[x] = sols[0][x]
            result[x] = sols[0][x]
    for x in linear:
        result[x] = expression(x, subs)
    return result
