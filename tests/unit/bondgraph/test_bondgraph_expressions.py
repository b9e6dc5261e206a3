"""The expression grammar of bond-graph values and laws (drivetrain.bondgraph.expressions).

Accepted expressions are compared with the sympy expression written out by hand;
refused ones must raise a BondGraphError naming where the text came from and the
offending piece, without evaluating any of it.
"""

import builtins
import math
import time

import pytest
import sympy as sp

from drivetrain.bondgraph import BondGraph
from drivetrain.bondgraph.expressions import (
    MAX_DEPTH,
    MAX_EXPONENT,
    MAX_LENGTH,
    name_problem,
    parse_expression,
    symbol,
)
from drivetrain.errors import BondGraphError

J, K, k, q, f, x, y, b = (symbol(n) for n in ("J", "K", "k", "q", "f", "x", "y", "b"))


def parse(text):
    return parse_expression(text, where="element 'J'")


def refused(text):
    with pytest.raises(BondGraphError) as info:
        parse(text)
    msg = str(info.value)
    assert msg.startswith("element 'J': "), msg
    assert "\n" not in msg
    return msg


# -- what the grammar accepts ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("2", sp.Integer(2)),
        ("0.02", sp.Float(0.02)),
        ("1e-3", sp.Float(0.001)),
        ("J", J),
        ("J + K - 2*k", J + K - 2 * k),
        ("J/K", J / K),
        ("1/2", sp.Rational(1, 2)),
        ("-J", -J),
        ("+J", J),
        ("k**3", k**3),
        ("-k**2", -(k**2)),  # ** binds tighter than the sign, as in Python
        ("(J + K)*k", (J + K) * k),
        ("2**-1", sp.Rational(1, 2)),
        ("x**(1/3)", x ** sp.Rational(1, 3)),
        ("sin(x) + cos(x) + tan(x)", sp.sin(x) + sp.cos(x) + sp.tan(x)),
        ("sinh(x)*cosh(x)*tanh(x)", sp.sinh(x) * sp.cosh(x) * sp.tanh(x)),
        ("atan(x) + atan2(y, x)", sp.atan(x) + sp.atan2(y, x)),
        ("exp(x)*log(x)*sqrt(x)", sp.exp(x) * sp.log(x) * sp.sqrt(x)),
        ("log(x, 2)", sp.log(x) / sp.log(2)),
        ("Abs(f)*sign(f)", sp.Abs(f) * sp.sign(f)),
        ("Min(x, y) + Max(x, 0)", sp.Min(x, y) + sp.Max(x, 0)),
        ("Heaviside(x) + Heaviside(y, 0.5)", sp.Heaviside(x) + sp.Heaviside(y, 0.5)),
        ("r*sin(theta + pi/2)", symbol("r") * sp.sin(symbol("theta") + sp.pi / 2)),
        (" J ", J),
        ("(J\n + K)", J + K),
    ],
)
def test_accepted_expressions_match_the_hand_written_sympy(text, expected):
    got = parse(text)
    assert sp.simplify(got - expected) == 0, got
    assert all(s.is_real for s in got.free_symbols)


def test_sympy_constant_names_are_real_parameters_and_pi_is_the_constant():
    """I, E, S, N, Q, O are parameters (as before the parser was rewritten); pi is pi."""
    got = parse("I + E + S + N + Q + O + pi")
    names = ("I", "E", "S", "N", "Q", "O")
    assert got == sum((symbol(n) for n in names), sp.Integer(0)) + sp.pi


def test_piecewise_with_comparisons_and_boolean_combinations():
    """The backlash dead zone of the docs, a chained comparison and And/Or/Not."""
    got = parse("Piecewise((k*(q - b/2), q > b/2), (k*(q + b/2), q < -b/2), (0, True))")
    expected = sp.Piecewise(
        (k * (q - b / 2), q > b / 2), (k * (q + b / 2), q < -b / 2), (0, True)
    )
    assert got == expected
    got = parse("Piecewise((1, 0 <= q < 1), (2, Or(q >= 3, Not(q > -1))), (3, And(q > 1)))")
    expected = sp.Piecewise(
        (1, sp.And(q >= 0, q < 1)), (2, sp.Or(q >= 3, sp.Not(q > -1))), (3, q > 1)
    )
    assert got == expected


def test_long_sums_and_products_do_not_recurse():
    """Guards against a RecursionError on a long flat sum (one level per term)."""
    n = MAX_LENGTH // 2
    assert parse("+".join(["x"] * n)) == n * x
    assert parse("*".join(["x"] * n)) == x**n


# -- what it refuses ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "needles"),
    [
        ("x.y", ["attribute access 'x.y'"]),
        ("'abc'", ["string"]),
        ("b'abc'", ["bytes"]),
        ("{J}", ["set '{J}'"]),
        ("{J: 1}", ["dict"]),
        ("[J]", ["list"]),
        ("J, K", ["tuple 'J, K'"]),
        ("J == 1", ["comparison 'J == 1'", "Piecewise conditions"]),
        ("J < 1", ["comparison"]),
        ("J[0]", ["subscript"]),
        ("lambda: 1", ["lambda"]),
        ("(lambda: 1)()", ["lambda"]),
        ("J if K else 1", ["conditional expression", "Piecewise"]),
        ("J and K", ["'and'/'or'"]),
        ("not J", ["'not'"]),
        ("J ^ 2", ["'^'", "use ** for a power"]),
        ("J // 2", ["'//'"]),
        ("J % 2", ["'%'"]),
        ("J @ K", ["'@'"]),
        ("J & K", ["'&'"]),
        ("~J", ["'~'"]),
        ("f'{J}'", ["f-string"]),
        ("(J := 1)", ["assignment expression"]),
        ("[J for J in K]", ["comprehension"]),
        ("sin(*J)", ["starred"]),
        ("sin(x=1)", ["keyword argument"]),
        ("True", ["constant 'True'"]),
        ("None", ["constant 'None'"]),
        ("1j", ["complex number"]),
        ("gamma(J)", ["'gamma' is not a known function"]),
        ("J(K)", ["'J' is not a known function"]),
        ("sin(J)(K)", ["call of 'sin(J)'"]),
        ("sin", ["function 'sin' is used without arguments"]),
        ("sin()", ["sin takes 1 argument(s), got 0"]),
        ("atan2(J)", ["atan2 takes 2 argument(s), got 1"]),
        ("Max()", ["Max takes 1 or more argument(s)"]),
        ("And(J > 1, K > 1)", ["only allowed in a Piecewise condition"]),
        ("Piecewise(J)", ["(expression, condition) pairs"]),
        ("Piecewise((J, J == 1))", ["conditions use <, <=, > and >="]),
        ("Piecewise((J, K))", ["condition 'K' is not allowed"]),
        ("ω", ["name 'ω'", "ASCII"]),
        ("ﬁ", ["name 'ﬁ'", "ASCII"]),  # not silently read as 'fi' (NFKC)
        ("_z_J", ["name '_z_J'", "leading underscore"]),
        ("J +", ["cannot parse"]),
        ("\x00", ["cannot parse"]),
        ("", ["empty"]),
        ("  ", ["empty"]),
        ("__import__('os').system('true')", ["attribute access"]),
        ("sin.eval.__globals__", ["attribute access"]),
    ],
)
def test_refused_constructs_are_named(text, needles):
    msg = refused(text)
    for needle in needles:
        assert needle in msg, msg


@pytest.mark.parametrize(
    "text",
    ["nan", "NaN", "inf", "Infinity", "oo", "zoo", "1e400", "-1e400", "1/0", "0/0", "J/0",
     "1/(J - J)", "0**-1", "sqrt(-1)", "log(0)", "log(-1)", "(-8)**(1/3)", "exp(1000)",
     "cosh(1000)", "2**1000*2**24", "10**300*10**300*J", "tan(pi/2)", "atan2(0, 0)", "1" * 400,
     "Piecewise((1, sqrt(-1) < 1))"],
)
def test_numbers_must_be_finite_and_real(text):
    """Guards against nan, infinities and complex numbers reaching the equations, and
    against ``inf`` or ``nan`` being read as parameters of that name."""
    assert "finite" in refused(text)


def test_constants_that_would_need_sympy_to_evaluate_them_are_refused():
    """exp(exp(exp(100))) and its disguised forms made sympy run without end."""
    assert "not a finite real number" in refused("exp(exp(exp(100)))")
    assert "reduces to a constant" in refused("exp(exp(exp(100) + x - x))")


def test_non_numbers_are_refused_with_their_type():
    for value in (True, [1], {"a": 1}, None, (1, 2)):
        with pytest.raises(BondGraphError, match="element 'J': expected a number"):
            parse(value)
    for value in (math.nan, math.inf, -math.inf, 10**400):
        with pytest.raises(BondGraphError, match="finite real number"):
            parse(value)


# -- limits ------------------------------------------------------------------------------------


def test_limits_on_length_depth_and_exponent():
    assert "too long" in refused("J+" * (MAX_LENGTH // 2) + "J")
    assert "nesting deeper" in refused("-" * (MAX_DEPTH + 1) + "J")
    assert "nesting deeper" in refused("sin(" * (MAX_DEPTH + 1) + "J" + ")" * (MAX_DEPTH + 1))
    assert parse("-" * (MAX_DEPTH - 1) + "J") in (J, -J)
    assert parse(f"J**{MAX_EXPONENT}") == J**MAX_EXPONENT
    assert "too large" in refused(f"J**{MAX_EXPONENT + 1}")
    assert "too large" in refused(f"J**-{MAX_EXPONENT + 1}")
    assert parse("10**300") == sp.Integer(10) ** 300


@pytest.mark.parametrize(
    "text", ["9**9**9**9", "10**10**9", "(1/2)**(10**9)", "((J*10**30)**10)**10", "2**2**2**2**2"]
)
def test_towers_of_powers_fail_fast(text):
    """Guards against 9**9**9**9 and 10**10**9, which took over 20 s with sympify."""
    start = time.perf_counter()
    refused(text)
    assert time.perf_counter() - start < 1.0


# -- nothing is evaluated --------------------------------------------------------------------


def test_the_parser_never_calls_eval_or_sympify(monkeypatch):
    """The expression text is walked as a syntax tree; neither eval, exec nor sympy's
    string parser (which sympify uses, and which evaluates Python) sees it."""
    import sympy.parsing.sympy_parser as sympy_parser

    def forbidden(*args, **kwargs):
        raise AssertionError("called with the expression text")

    for name in ("eval", "exec"):
        monkeypatch.setattr(builtins, name, forbidden)
    for name in ("parse_expr", "eval_expr", "stringify_expr"):
        monkeypatch.setattr(sympy_parser, name, forbidden)
    got = parse("Piecewise((k*q, Abs(q) <= 1), (k, True)) + sin(J)")
    monkeypatch.undo()
    assert got == sp.Piecewise((k * q, sp.Abs(q) <= 1), (k, True)) + sp.sin(J)


# -- names -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "ok"),
    [("u", True), ("T_e", True), ("theta2", True), ("_u", False), ("nan", False),
     ("Inf", False), ("sin", False), ("pi", False), ("Piecewise", False), ("a b", False),
     ("ω", False), ("", False), ("lambda", False), ("2x", False)],
)
def test_name_rule(name, ok):
    assert (name_problem(name) is None) == ok


def test_signals_and_integrator_states_follow_the_name_rule():
    """Guards against a signal or state colliding with the engine's placeholders
    (``_z_J``, ``_e3``) or reading as a number (``nan``)."""
    bg = BondGraph()
    with pytest.raises(BondGraphError, match="element 'm': signal must be a name"):
        bg.add("m", "MTF", signal="_e0")
    bg.add("w", "1")
    with pytest.raises(BondGraphError, match="integrator 'nan'"):
        bg.add_integrator("nan", "w")


def test_numeric_value_whose_sign_sympy_cannot_decide_is_an_error_not_a_crash():
    """Guards against a bare TypeError from ``bool(value > 0)`` on an exact constant
    that is zero but not recognised as such."""
    bg = BondGraph()
    with pytest.raises(BondGraphError, match="element 'J': inertia must be positive"):
        bg.add("J", "I", "sin(pi/7)**2 + cos(pi/7)**2 - 1")
    bg.add("K", "C", "sin(pi/7)**2 + cos(pi/7)**2")
    assert bg.elements["K"].value == sp.sin(sp.pi / 7) ** 2 + sp.cos(sp.pi / 7) ** 2
