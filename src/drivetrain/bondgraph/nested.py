"""Arithmetic and derivatives of deeply nested expressions, without sympy's evaluation.

The solution of an algebraic loop is a nested expression (a resistor ladder gives
a continued fraction as deep as the ladder is long) whose parts are shared. sympy
handles such expressions correctly but slowly: every new sum or product it builds
asks questions (is this factor zero, finite, a number?) that walk down through the
nesting again, and on long ladders those walks exceed Python's recursion limit.

:class:`Algebra` keeps expressions as hash-consed nodes instead: a number, an atom
(any other sympy expression, taken as it is), a sum ``c0 + sum c_i t_i`` or a
product ``c prod b_i**e_i`` with integer exponents. Equal nodes are one object, so
sums and products merge their equal parts as sympy's ``Add`` and ``Mul`` do, and
every operation costs the same however deep its operands are. Nodes convert from
and to sympy once each; the sympy expressions are assembled in sympy's canonical
argument order, as ``Add`` and ``Mul`` would leave them, without their checks.
Nothing is expanded, cancelled or simplified.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterable, Iterator

import sympy as sp
from sympy.core.add import _addsort
from sympy.core.mul import _mulsort

__all__ = ["Algebra", "Node", "deep_recursion", "shared_size"]

NUM, ATOM, ADD, MUL = range(4)

_ZERO = sp.Integer(0)
_ONE = sp.Integer(1)


@contextlib.contextmanager
def deep_recursion(limit: int = 20000) -> Iterator[None]:
    """Room for sympy's recursive walks (printing, substitution, sorting) through a
    deeply nested expression: a ladder of N sections nests about 4 N levels deep."""
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, limit))
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


def shared_size(exprs: Iterable[sp.Basic]) -> int:
    """Number of distinct sub-expressions of ``exprs`` (nodes of their shared tree).

    This is the size of the expressions written with every repeated part computed
    once (as :func:`sympy.cse` or a compiler would), counted in time linear in that
    size however often the parts repeat.
    """
    seen: set[sp.Basic] = set()
    todo = [e for e in exprs if isinstance(e, sp.Basic)]
    while todo:
        e = todo.pop()
        if e in seen:
            continue
        seen.add(e)
        todo.extend(a for a in e.args if a not in seen)
    return len(seen)


class Node:
    """One expression of an :class:`Algebra` (build them with its methods)."""

    __slots__ = ("kind", "value", "items", "uid")

    def __init__(self, kind: int, value, items: tuple, uid: int):
        self.kind = kind
        self.value = value  # the number, the atom, or the coefficient of a sum/product
        self.items = items  # ((node, coefficient or exponent), ...), sorted by uid
        self.uid = uid


def _children(n: Node):
    return [c for c, _ in n.items]


class Algebra:
    """Builds, combines, differentiates and converts nodes (memoised throughout)."""

    def __init__(self):
        self._table: dict[tuple, Node] = {}
        self._from: dict[sp.Basic, Node] = {}
        self._to: dict[int, sp.Expr] = {}
        self._symbols: dict[int, frozenset] = {}
        self._diff: dict[tuple[int, sp.Symbol], Node] = {}
        self.zero = self.number(_ZERO)
        self.one = self.number(_ONE)
        self.minus_one = self.number(sp.Integer(-1))

    def _make(self, kind: int, value, items: tuple) -> Node:
        key = (kind, value, tuple((n.uid, c) for n, c in items))
        node = self._table.get(key)
        if node is None:
            node = Node(kind, value, items, len(self._table))
            self._table[key] = node
        return node

    # -- building -----------------------------------------------------------------
    def number(self, value: sp.Number) -> Node:
        """A numeric constant."""
        return self._make(NUM, value, ())

    def atom(self, expr: sp.Expr) -> Node:
        """A sympy expression taken as it is (a symbol, a function, ...)."""
        return self._make(ATOM, expr, ())

    def add(self, *nodes: Node) -> Node:
        """The sum of ``nodes``; nested sums are flattened and equal terms merged."""
        const = _ZERO
        terms: dict[int, list] = {}
        for n in nodes:
            if n.kind == NUM:
                const += n.value
                continue
            if n.kind == ADD:
                const += n.value
                items = n.items
            elif n.kind == MUL and n.value != 1:
                items = ((self._product(_ONE, n.items), n.value),)
            else:
                items = ((n, _ONE),)
            for t, c in items:
                slot = terms.get(t.uid)
                if slot is None:
                    terms[t.uid] = [t, c]
                else:
                    slot[1] += c
        items = tuple(sorted(((t, c) for t, c in terms.values() if c != 0),
                             key=lambda tc: tc[0].uid))
        if not items:
            return self.number(const)
        if const == 0 and len(items) == 1:
            t, c = items[0]
            return t if c == 1 else self.mul(self.number(c), t)
        return self._make(ADD, const, items)

    def _product(self, coeff, items: tuple) -> Node:
        if not items:
            return self.number(coeff)
        if coeff == 1 and len(items) == 1 and items[0][1] == 1:
            return items[0][0]
        return self._make(MUL, coeff, items)

    def mul(self, *nodes: Node) -> Node:
        """The product of ``nodes``; equal bases merge their exponents.

        A number times a single sum is distributed over the sum, as sympy does.
        """
        coeff = _ONE
        powers: dict[int, list] = {}
        for n in nodes:
            if n.kind == NUM:
                coeff *= n.value
                continue
            if n.kind == MUL:
                coeff *= n.value
                items = n.items
            else:
                items = ((n, 1),)
            for b, e in items:
                slot = powers.get(b.uid)
                if slot is None:
                    powers[b.uid] = [b, e]
                else:
                    slot[1] += e
        if coeff == 0:
            return self.zero
        items = tuple(sorted(((b, e) for b, e in powers.values() if e != 0),
                             key=lambda be: be[0].uid))
        if coeff != 1 and len(items) == 1 and items[0][1] == 1 and items[0][0].kind == ADD:
            s = items[0][0]
            return self._make(ADD, coeff * s.value, tuple((t, coeff * c) for t, c in s.items))
        return self._product(coeff, items)

    def power(self, n: Node, k: int) -> Node:
        """``n**k`` for an integer ``k``; raises ZeroDivisionError for ``0**k``, k < 0."""
        if k == 0:
            return self.one
        if n.kind == NUM:
            if n.value == 0 and k < 0:
                raise ZeroDivisionError("division by an exact zero")
            return self.number(n.value**k)
        if n.kind == MUL:
            return self._product(n.value**k, tuple((b, e * k) for b, e in n.items))
        return self._product(_ONE, ((n, k),))

    def inverse(self, n: Node) -> Node:
        """``1 / n``."""
        return self.power(n, -1)

    def bases(self, n: Node) -> list[Node]:
        """The non-numeric factors of ``n`` (itself unless it is a product)."""
        if n.kind == MUL:
            return [b for b, _ in n.items]
        if n.kind == NUM:
            return []
        return [n]

    def factors(self, n: Node) -> dict[int, int]:
        """The non-numeric factors of ``n``: base uid -> exponent."""
        if n.kind == MUL:
            return {b.uid: e for b, e in n.items}
        if n.kind == NUM:
            return {}
        return {n.uid: 1}

    # -- conversion ---------------------------------------------------------------
    def from_sympy(self, expr: sp.Expr) -> Node:
        """The node of a sympy expression (sums, products and integer powers are taken
        apart, anything else is an atom)."""
        todo = [expr]
        while todo:
            e = todo[-1]
            if e in self._from:
                todo.pop()
                continue
            if e.is_Add or e.is_Mul or (e.is_Pow and e.exp.is_Integer):
                parts = e.args if not e.is_Pow else (e.base,)
                missing = [a for a in parts if a not in self._from]
                if missing:
                    todo.extend(missing)
                    continue
            todo.pop()
            if e.is_Number:
                node = self.number(e)
            elif e.is_Add:
                node = self.add(*(self._from[a] for a in e.args))
            elif e.is_Mul:
                node = self.mul(*(self._from[a] for a in e.args))
            elif e.is_Pow and e.exp.is_Integer:
                node = self.power(self._from[e.base], int(e.exp))
            else:
                node = self.atom(e)
            self._from[e] = node
        return self._from[expr]

    def to_sympy(self, n: Node) -> sp.Expr:
        """The sympy expression of a node."""
        for m in self._post_order(n, self._to):
            self._to[m.uid] = self._build(m)
        return self._to[n.uid]

    def _post_order(self, n: Node, done: dict) -> list[Node]:
        """Nodes below ``n`` (itself included) not in ``done``, children first."""
        order: list[Node] = []
        seen: set[int] = set()
        todo = [(n, False)]
        while todo:
            m, expanded = todo.pop()
            if m.uid in done or (m.uid in seen and not expanded):
                continue
            if expanded:
                order.append(m)
                continue
            seen.add(m.uid)
            todo.append((m, True))
            todo.extend((c, False) for c in _children(m) if c.uid not in done)
        return order

    def _build(self, m: Node) -> sp.Expr:
        if m.kind in (NUM, ATOM):
            return m.value
        if m.kind == ADD:
            args = [self._term(c, t) for t, c in m.items]
            _addsort(args)
            if m.value != 0:
                args.insert(0, m.value)
            return sp.Add._from_args(args)
        parts = [self._power(b, e) for b, e in m.items]
        if any(p.is_Number or p.is_Mul or not p.is_commutative for p in parts):
            # a power of an atom that sympy evaluated further: let sympy combine it
            return sp.Mul(m.value, *parts)
        _mulsort(parts)
        if m.value != 1:
            parts.insert(0, m.value)
        return parts[0] if len(parts) == 1 else sp.Mul._from_args(parts)

    def _term(self, c: sp.Number, t: Node) -> sp.Expr:
        e = self._to[t.uid]
        if c == 1:
            return e
        if e.is_Mul:  # its coefficient is 1: sympy puts c first among its factors
            return sp.Mul._from_args((c, *e.args))
        return sp.Mul._from_args((c, e))

    def _power(self, b: Node, e: int) -> sp.Expr:
        base = self._to[b.uid]
        if e == 1:
            return base
        if base.is_Add:
            # what sympy builds for an integer power of a symbolic sum
            return sp.Pow(base, e, evaluate=False)
        return base**e

    # -- analysis -------------------------------------------------------------------
    def symbols(self, n: Node) -> frozenset:
        """Free symbols of ``n``."""
        for m in self._post_order(n, self._symbols):
            if m.kind == ATOM:
                syms = frozenset(m.value.free_symbols)
            elif m.kind == NUM:
                syms = frozenset()
            else:
                syms = frozenset().union(*(self._symbols[c.uid] for c in _children(m)))
            self._symbols[m.uid] = syms
        return self._symbols[n.uid]

    def derivative(self, n: Node, s: sp.Symbol) -> Node:
        """``d n / d s``: sum, product and power rules on the shared nodes, each node
        differentiated once; an atom is differentiated by sympy."""
        self.symbols(n)
        order = []
        seen: set[int] = set()
        todo = [(n, False)]
        while todo:
            m, expanded = todo.pop()
            key = (m.uid, s)
            if key in self._diff or (m.uid in seen and not expanded):
                continue
            if s not in self._symbols[m.uid]:
                self._diff[key] = self.zero
                continue
            if expanded:
                order.append(m)
                continue
            seen.add(m.uid)
            todo.append((m, True))
            todo.extend((c, False) for c in _children(m))
        for m in order:
            self._diff[(m.uid, s)] = self._derive(m, s)
        return self._diff[(n.uid, s)]

    def _derive(self, m: Node, s: sp.Symbol) -> Node:
        d = self._diff
        if m.kind == ATOM:
            if m.value == s:
                return self.one
            return self.from_sympy(sp.diff(m.value, s))
        if m.kind == ADD:
            return self.add(*(self.mul(self.number(c), d[(t.uid, s)]) for t, c in m.items
                              if d[(t.uid, s)] is not self.zero))
        terms = []
        for i, (b, e) in enumerate(m.items):
            db = d[(b.uid, s)]
            if db is self.zero:
                continue
            rest = [self.power(bj, ej) for j, (bj, ej) in enumerate(m.items) if j != i]
            terms.append(self.mul(self.number(m.value * e), self.power(b, e - 1), db, *rest))
        return self.add(*terms)
