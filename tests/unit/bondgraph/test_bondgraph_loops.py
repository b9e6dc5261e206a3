"""Algebraic loops: found as cycles of bond variables, solved by ordered elimination.

The resistor ladder (series R on 1-junctions, shunt R on 0-junctions, a spring at the
end, driven by an effort source) is one loop through all its sections. Its state
equation is checked against the ladder's mesh equations solved with numpy.
"""

import numpy as np
import pytest
import sympy as sp

from drivetrain.bondgraph import BondGraph, symbol
from drivetrain.bondgraph.loops import cyclic_components
from drivetrain.bondgraph.nested import shared_size
from drivetrain.errors import BondGraphError


def ladder(n):
    bg = BondGraph(f"ladder{n}")
    bg.add("V", "Se")
    left = "V"
    for i in range(1, n + 1):
        bg.add(f"s{i}", "1")
        bg.add(f"Rs{i}", "R", f"Rs{i}")
        bg.add(f"n{i}", "0")
        bg.add(f"Rp{i}", "R", f"Rp{i}")
        for tail, head in [(left, f"s{i}"), (f"s{i}", f"Rs{i}"), (f"s{i}", f"n{i}"),
                           (f"n{i}", f"Rp{i}")]:
            bg.bond(tail, head)
        left = f"n{i}"
    bg.add("C", "C", "k")
    bg.bond(left, "C")
    return bg


def spring_current(V, vc, rs, rp):
    """Current into the spring, from the mesh currents i_1..i_N of the ladder.

    Mesh 1 runs through V, Rs_1 and Rp_1; mesh j through Rp_{j-1}, Rs_j and Rp_j; the
    last mesh through Rp_{N-1}, Rs_N and the spring (at effort vc), which Rp_N shunts.
    """
    n = len(rs)
    M = np.zeros((n, n))
    b = np.zeros(n)
    for j in range(n):
        M[j, j] = rs[j] + (rp[j] if j < n - 1 else 0.0) + (rp[j - 1] if j > 0 else 0.0)
        if j > 0:
            M[j, j - 1] = -rp[j - 1]
        if j < n - 1:
            M[j, j + 1] = -rp[j]
    b[0] += V
    b[-1] -= vc
    i = np.linalg.solve(M, b)
    return i[-1] - vc / rp[-1]


def random_point(eq, rng):
    values = {p.name: rng.uniform(0.5, 2.0) for p in eq.parameters}
    q, V = rng.uniform(-1.0, 1.0, 2)
    return values, q, V


@pytest.mark.parametrize("n", [1, 5, 30])
def test_ladder_state_equation_matches_the_mesh_equations(n):
    eq = ladder(n).equations()
    assert eq.state_names() == ["q_C"]
    assert eq.causality.arbitrary == [f"Rs{i}" for i in range(1, n)]  # the loop
    rng = np.random.default_rng(n)
    for _ in range(5):
        values, q, V = random_point(eq, rng)
        got = eq.lambdify(values)([q], [V])[0]
        rs = np.array([values[f"Rs{i}"] for i in range(1, n + 1)])
        rp = np.array([values[f"Rp{i}"] for i in range(1, n + 1)])
        want = spring_current(V, values["k"] * q, rs, rp)
        np.testing.assert_allclose(got, want, rtol=1e-10)


def test_ladder_linearisation_matches_the_mesh_equations():
    """The network is linear: A = d(dq/dt)/dq is the current for q = 1, V = 0, B for V = 1."""
    n = 5
    eq = ladder(n).equations(outputs={"v_C": ("C", "effort")})
    A, B, C, D = eq.linearise()
    rng = np.random.default_rng(7)
    values, _, _ = random_point(eq, rng)
    sub = {symbol(name): v for name, v in values.items()}
    rs = np.array([values[f"Rs{i}"] for i in range(1, n + 1)])
    rp = np.array([values[f"Rp{i}"] for i in range(1, n + 1)])
    np.testing.assert_allclose(float(A[0, 0].xreplace(sub)),
                               spring_current(0.0, values["k"], rs, rp), rtol=1e-10)
    np.testing.assert_allclose(float(B[0, 0].xreplace(sub)),
                               spring_current(1.0, 0.0, rs, rp), rtol=1e-10)
    assert C[0, 0] == symbol("k") and D[0, 0] == 0


def test_ladder_expression_size_grows_linearly():
    """Guards against solving the loop by expanding it: the state equation of 6 sections
    took 2.4 s, 7 took 17 s, and its size grew by a factor 3 per section."""
    small = shared_size(ladder(10).equations().rhs)
    large = shared_size(ladder(20).equations().rhs)
    assert small < large <= 2.2 * small


def test_ladder_equations_print_and_parse_back():
    eq = ladder(12).equations()
    text = eq.to_text()
    assert text.startswith("dq_C/dt = ")
    names = [s.name for s in eq.parameters + eq.states + eq.inputs]
    back = sp.sympify(text.split(" = ", 1)[1], locals={n: symbol(n) for n in names})
    rng = np.random.default_rng(3)
    values, q, V = random_point(eq, rng)
    point = {symbol(k): v for k, v in values.items()} | {symbol("q_C"): q, symbol("V"): V}
    np.testing.assert_allclose(float(back.xreplace(point)), float(eq.rhs[0].xreplace(point)),
                               rtol=1e-12)
    assert eq.to_latex().startswith("\\begin{align*}")


def three_resistor_loop(**laws):
    """A spring discharging through R1 in series with R2 || R3 (R1's causality is free)."""
    bg = BondGraph()
    for name, kind in [("C", "C"), ("A", "0"), ("B", "1"), ("R1", "R"), ("D", "0"),
                       ("R2", "R"), ("E", "1"), ("R3", "R")]:
        value = {"C": "k", "R1": "R1", "R2": "R2", "R3": "R3"}.get(name)
        if name in laws:
            bg.add(name, kind, law=laws[name])
        else:
            bg.add(name, kind, value)
    for tail, head in [("A", "C"), ("A", "B"), ("B", "R1"), ("B", "D"), ("D", "R2"),
                       ("D", "E"), ("E", "R3")]:
        bg.bond(tail, head)
    return bg


def test_state_dependent_resistance_inside_a_loop():
    """A law linear in the flow with a coefficient that depends on a state stays linear."""
    eq = three_resistor_loop(R2="c*(1 + q_C**2)*f").equations()
    k, R1, R3, c, q = (symbol(n) for n in ("k", "R1", "R3", "c", "q_C"))
    r2 = c * (1 + q**2)
    want = -k * q / (R1 + r2 * R3 / (r2 + R3))
    point = {k: 1.3, R1: 0.7, R3: 1.9, c: 0.6, q: 0.8}
    np.testing.assert_allclose(float(eq.rhs[0].xreplace(point)), float(want.xreplace(point)),
                               rtol=1e-12)
    A, _, _, _ = eq.linearise({"q_C": 0.8})
    np.testing.assert_allclose(float(A[0, 0].xreplace(point)),
                               float(sp.diff(want, q).xreplace(point)), rtol=1e-10)


def test_loop_with_a_polynomial_law_is_reported_at_once():
    """Guards against sympy writing out all roots of a cubic loop equation (minutes) only
    for the derivation to reject them as not unique."""
    with pytest.raises(BondGraphError, match=r"loop through R1: .*polynomial of degree 3"):
        three_resistor_loop(R1="r*f**3").equations()


def test_loop_through_junctions_only_is_singular():
    """A 0-junction joined to a 1-junction by two bonds: nothing decides how the flow
    splits between them, so the loop equations are singular."""
    bg = BondGraph()
    for name, kind, value in [("j0", "0", None), ("j1", "1", None), ("E1", "Se", None),
                              ("R", "R", "c"), ("E2", "Se", None)]:
        bg.add(name, kind, value)
    for tail, head in [("j0", "j1"), ("E1", "j1"), ("R", "j1"), ("j1", "E2"), ("j1", "j0")]:
        bg.bond(tail, head)
    with pytest.raises(BondGraphError,
                       match="cannot solve the algebraic loop through j0->j1: .* singular"):
        bg.equations()


def test_cyclic_components_in_dependency_order():
    deps = {"a": ["b"], "b": ["c"], "c": ["a", "d"], "d": ["d"], "e": ["a"], "f": ["e"]}
    assert cyclic_components(list("fedcba"), deps) == [["d"], ["c", "b", "a"]]
