"""Plain-text, LaTeX and DOT presentations, read back and compared with hand derivations."""

import re

import pytest
import sympy as sp

from drivetrain.bondgraph import (
    BondGraph,
    assign_causality,
    equations_latex,
    equations_text,
    graph_dot,
    latex_name,
    parse_expression,
)


def S(names):
    return sp.symbols(names, real=True)


def assert_same(a, b):
    assert sp.simplify(sp.sympify(a) - sp.sympify(b)) == 0, f"{a} != {b}"


def torsional():
    bg = BondGraph("torsion")
    bg.add("T", "Se")
    bg.add("w", "1")
    bg.add("I1", "I", "J")
    bg.add("C1", "C", "K")
    bg.add("R1", "R", "B")
    for tail, head in [("T", "w"), ("w", "I1"), ("w", "C1"), ("w", "R1")]:
        bg.bond(tail, head)
    return bg


def gear_pair():
    """Section 6.4.3: rigid pair, merged into one inertia J1 + J2/n^2."""
    bg = BondGraph("gears")
    for spec in [("T", "Se"), ("w1", "1"), ("I1", "I", "J1"), ("tf", "TF", "n"),
                 ("w2", "1"), ("I2", "I", "J2"), ("R2", "R", "b")]:
        bg.add(*spec)
    for tail, head in [("T", "w1"), ("w1", "I1"), ("w1", "tf"), ("tf", "w2"), ("w2", "I2"),
                       ("w2", "R2")]:
        bg.bond(tail, head)
    return bg


def test_text_lines_read_back_as_the_hand_derived_equations():
    eq = torsional().equations(outputs={"speed": ("w", "flow")})
    lines = equations_text(eq).splitlines()
    assert eq.to_text() == equations_text(eq)
    T, K, B, J, p, q = S("T K B J p_I1 q_C1")
    want = {"dp_I1/dt": T - K * q - B * p / J, "dq_C1/dt": p / J, "speed": p / J}
    got = {}
    for line in lines:
        left, right = line.split(" = ")
        got[left] = parse_expression(right)
    assert set(got) == set(want)
    for key, value in want.items():
        assert_same(got[key], value)


def test_text_reports_merged_elements_and_effective_parameters():
    lines = equations_text(gear_pair().equations()).splitlines()
    assert lines[0].startswith("dp_I1/dt = ")
    assert "# I2 (derivative causality) eliminated: I1" in lines
    eff = [ln for ln in lines if ln.startswith("# effective parameter of I1: ")]
    assert len(eff) == 1
    J1, J2, n = S("J1 J2 n")
    assert_same(parse_expression(eff[0].split(": ", 1)[1]), J1 + J2 / n**2)


def test_latex_has_one_row_per_state_and_output():
    eq = torsional().equations(outputs={"shaft_speed": ("w", "flow")})
    tex = equations_latex(eq)
    assert eq.to_latex() == tex
    assert tex.startswith("\\begin{align*}\n") and tex.endswith("\n\\end{align*}")
    body = tex[len("\\begin{align*}\n"):-len("\n\\end{align*}")]
    rows = body.split(" \\\\\n")
    assert len(rows) == 3
    T, K, B, J, p, q = S("T K B J p_I1 q_C1")
    # each row's right-hand side is sympy's LaTeX of the hand-derived expression
    assert rows[0] == r"\frac{d p_{I1}}{dt} &= " + sp.latex(T - K * q - B * p / J)
    assert rows[1] == r"\frac{d q_{C1}}{dt} &= " + sp.latex(p / J)
    assert rows[2] == r"\mathrm{shaft\_speed} &= " + sp.latex(p / J)


_EDGE = re.compile(r'^\s*"(?P<tail>[^"]+)" -> "(?P<head>[^"]+)" \[(?P<attrs>.*)\];$')


def _edges(dot):
    edges = {}
    for line in dot.splitlines():
        m = _EDGE.match(line)
        if m:
            edges[(m["tail"], m["head"])] = m["attrs"]
    return edges


def test_dot_without_causality_has_half_arrows_only():
    bg = torsional()
    dot = graph_dot(bg)
    assert dot.startswith('digraph "torsion" {') and dot.endswith("}")
    edges = _edges(dot)
    assert set(edges) == {(b.tail, b.head) for b in bg.bonds}
    assert all(attrs == 'arrowhead="lnormal"' for attrs in edges.values())
    assert '"I1" [label="I:I1\\nJ"];' in dot
    assert '"w" [label="1"];' in dot


def test_dot_strokes_sit_where_the_effort_is_received():
    """Example 6.2.1 by hand: w receives T's effort, I1 receives w's, w receives C1's and R1's."""
    bg = torsional()
    edges = _edges(graph_dot(bg, assign_causality(bg)))
    stroke_at_head = 'arrowhead="teelnormal"'
    stroke_at_tail = 'arrowhead="lnormal", dir="both", arrowtail="tee"'
    assert edges[("T", "w")] == stroke_at_head
    assert edges[("w", "I1")] == stroke_at_head
    assert edges[("w", "C1")] == stroke_at_tail
    assert edges[("w", "R1")] == stroke_at_tail


def test_dot_quotes_names():
    bg = BondGraph('a "quoted" model')
    bg.add('E"1', "Se")
    bg.add("z", "0")
    bg.add("C", "C", "k")
    bg.bond('E"1', "z")
    bg.bond("z", "C")
    dot = graph_dot(bg)
    assert dot.splitlines()[0] == 'digraph "a \\"quoted\\" model" {'
    assert '"E\\"1" -> "z" [arrowhead="lnormal"];' in dot


# --- LaTeX names ---------------------------------------------------------------------
def _subscripts(tex: str) -> list[str]:
    """The contents of every ``_{...}`` group, nested groups included."""
    found = []
    for start in [i for i in range(len(tex) - 1) if tex[i : i + 2] == "_{"]:
        depth, i = 0, start + 1
        while True:
            depth += {"{": 1, "}": -1}.get(tex[i], 0)
            if depth == 0:
                break
            i += 1
        found.append(tex[start + 2 : i])
    return found


def _check_valid_latex(row: str) -> None:
    """Balanced braces, no bare space in a subscript, and matplotlib's mathtext parses it."""
    from matplotlib.mathtext import MathTextParser

    depth = 0
    for ch in row:
        depth += {"{": 1, "}": -1}.get(ch, 0)
        assert depth >= 0, row
    assert depth == 0, row
    for sub in _subscripts(row):
        # a bare space in a subscript is dropped by TeX: "final drive" reads "finaldrive"
        assert " " not in sub.replace("\\, ", "").replace("\\,", ""), sub
    MathTextParser("path").parse("$" + row.replace("&=", "=") + "$")


@pytest.mark.parametrize(
    ("name", "tex"),
    [
        ("p_final_drive.output_inertia", r"p_{\mathrm{final\,drive,\,output\,inertia}}"),
        ("q_clutch.spring", r"q_{\mathrm{clutch,\,spring}}"),
        ("k_S_propshaft", r"k_{\mathrm{S\,propshaft}}"),
        ("R_Cv", "R_{Cv}"),
        ("omega_1", r"\omega_{1}"),
        ("J", "J"),
    ],
)
def test_latex_names_are_single_upright_subscripts(name, tex):
    """Guards against ``p_{final drive.output inertia}``: sympy split a component's
    element name at each underscore into words with bare spaces, which TeX drops."""
    assert latex_name(name) == tex
    _check_valid_latex(tex)


def test_latex_of_a_driveline_model_is_valid():
    from drivetrain.models import build_model

    tex = build_model("clutch-driveshaft").equations.to_latex()
    rows = tex.splitlines()[1:-1]
    assert len(rows) == 5
    assert r"\frac{d p_{\mathrm{final\,drive,\,output\,inertia}}}{dt} &= " in tex
    for row in rows:
        _check_valid_latex(row.removesuffix(r" \\"))
