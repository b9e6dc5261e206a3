"""Hash-consed nodes for nested expressions (drivetrain.bondgraph.nested)."""

import numpy as np
import pytest
import sympy as sp

from drivetrain.bondgraph import symbol
from drivetrain.bondgraph.nested import ADD, ATOM, NUM, Algebra, shared_size

x, y, z, k = (symbol(n) for n in "xyzk")

EXPRESSIONS = [
    x + y,
    -x * y / z,
    3 * x**2 - 2 * y + sp.Rational(1, 3),
    (x + y) ** -2 * z,
    0.02 * x / (1 + y / z),
    sp.sin(x) * y + sp.exp(-z * x),
    k * x + 2 * k * x**3,
    sp.Piecewise((k * (x - 1), x > 1), (0, True)),
    sp.sqrt(x**2 + y**2) / (x - y),
    z * x * sp.Abs(x),
]


@pytest.mark.parametrize("expr", EXPRESSIONS, ids=str)
def test_round_trip_gives_sympys_own_expression(expr):
    alg = Algebra()
    assert alg.to_sympy(alg.from_sympy(expr)) == expr


@pytest.mark.parametrize("expr", EXPRESSIONS, ids=str)
def test_derivative_agrees_with_sympy(expr):
    alg = Algebra()
    node = alg.from_sympy(expr)
    rng = np.random.default_rng(0)
    for s in (x, y, z):
        got = alg.to_sympy(alg.derivative(node, s))
        want = sp.diff(expr, s)
        for _ in range(3):
            point = {v: sp.Float(rng.uniform(0.5, 2.0)) for v in (x, y, z, k)}
            np.testing.assert_allclose(complex(got.xreplace(point)),
                                       complex(want.xreplace(point)), rtol=1e-12)


def test_equal_parts_are_one_node_and_cancel():
    alg = Algebra()
    a = alg.add(alg.from_sympy(x), alg.from_sympy(y))
    assert alg.from_sympy(y + x) is a
    assert alg.add(a, alg.mul(alg.minus_one, a)) is alg.zero
    assert alg.mul(a, alg.inverse(a)) is alg.one
    # a number times a single sum is distributed, as sympy does
    assert alg.to_sympy(alg.mul(alg.number(sp.Integer(2)), a)) == 2 * x + 2 * y


def value(node, point, memo):
    """Numeric value of a node, walking its shared parts once (children before parents)."""
    todo = [node]
    while todo:
        n = todo[-1]
        if n.uid in memo:
            todo.pop()
            continue
        missing = [c for c, _ in n.items if c.uid not in memo]
        if missing:
            todo.extend(missing)
            continue
        todo.pop()
        if n.kind == NUM:
            memo[n.uid] = float(n.value)
        elif n.kind == ATOM:
            memo[n.uid] = point[n.value]
        elif n.kind == ADD:
            memo[n.uid] = float(n.value) + sum(float(c) * memo[t.uid] for t, c in n.items)
        else:
            memo[n.uid] = float(n.value) * np.prod([memo[b.uid] ** e for b, e in n.items])
    return memo[node.uid]


def test_continued_fraction_deeper_than_the_recursion_limit_allows():
    """Building, differentiating and converting never recurse through the nesting."""
    alg = Algebra()
    depth = 500  # a sum inside a power at each level: 1000 levels of nesting
    coeffs = [symbol(f"a{i}") for i in range(depth)]
    node = alg.from_sympy(x)
    for a in coeffs:
        node = alg.inverse(alg.add(alg.atom(a), node))  # t <- 1 / (a_i + t)
    d = alg.derivative(node, x)
    # t_i = 1/(a_i + t_{i-1}) and dt_i/dx = -t_i**2 dt_{i-1}/dx, in floats
    values = np.random.default_rng(1).uniform(0.5, 2.0, depth)
    t, dt = 0.7, 1.0
    for a in values:
        t = 1.0 / (a + t)
        dt = -dt * t**2
    point = dict(zip(coeffs, values, strict=True)) | {x: 0.7}
    memo = {}
    np.testing.assert_allclose(value(node, point, memo), t, rtol=1e-10)
    np.testing.assert_allclose(value(d, point, memo), dt, rtol=1e-9)
    assert alg.from_sympy(alg.to_sympy(node)) is node


def test_shared_size_counts_each_distinct_part_once():
    s = x + y
    # x, y, x + y, 2, (x + y)**2, z, z*(x + y)**2
    assert shared_size([s, s**2 * z]) == 7
    assert shared_size([]) == 0
