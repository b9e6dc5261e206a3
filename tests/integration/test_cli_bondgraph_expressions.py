"""Values and laws from a bond-graph file are read, never run: ``drivetrain bondgraph``.

Each input below once gave a traceback, ran Python code from the file, or took
tens of seconds; each must now exit with status 2 and one line on stderr naming
the element, for every output format. All run in-process through
:func:`drivetrain.cli.main.main`.
"""

import json
import time

import pytest
import sympy as sp

from drivetrain.cli.main import main

HEAD = """\
bonds = [["T", "w"], ["w", "J"]]
[elements.T]
type = "Se"
[elements.w]
type = "1"
[elements.J]
type = "I"
"""

FLAGS = [[], ["--json"], ["--latex"], ["--dot"]]

# the element line(s) of J -> words the message must contain
BAD_ELEMENTS = {
    "attribute": ('value = "x.y"', ["attribute access", "'x.y'"]),
    "string": ("value = \"'abc'\"", ["string", "'abc'"]),
    "set": ('value = "{J}"', ["set", "'{J}'"]),
    "comparison": ('value = "J == 1"', ["comparison", "'J == 1'"]),
    "tuple_law": ('law = "J,K"', ["tuple", "'J,K'"]),
    "parenthesised_tuple_law": ('law = "(p, 1)"', ["tuple", "'(p, 1)'"]),
    "boolean_value": ("value = true", ["boolean"]),
    "array_value": ("value = [1, 2]", ["array"]),
    "table_value": ("value = {a = 1}", ["table"]),
    "array_law": ('law = ["p", 1]', ["law", "array"]),
    "tower_of_powers": ('value = "9**9**9**9"', ["exponent", "too large"]),
    "huge_power": ('value = "10**10**9"', ["exponent", "too large"]),
    "nan_string": ('value = "nan"', ["'nan'", "not a finite real number"]),
    "inf_string": ('value = "inf"', ["'inf'", "not a finite real number"]),
    "overflowing_literal": ('value = "1e400"', ["'1e400'", "not a finite real number"]),
    "overflowing_function": ('value = "exp(1000)"', ["'exp(1000)'", "not a finite real number"]),
    "negative": ('value = "-1"', ["inertia must be positive"]),
    "empty": ('value = ""', ["empty"]),
    "xor_for_power": ('value = "J^2"', ["'^'", "use **"]),
    "unknown_function": ('value = "gamma(J)"', ["'gamma' is not a known function"]),
    "keyword_argument": ('value = "sin(x=J)"', ["keyword argument"]),
    "reserved_name": ('value = "_z_J + 1"', ["'_z_J'", "leading underscore"]),
}


def _run(capsys, path, flags):
    rc = main(["bondgraph", str(path), *flags])
    out, err = capsys.readouterr()
    return rc, out, err


def _assert_one_line(rc, out, err, needles):
    assert rc == 2
    assert out == ""
    assert "Traceback" not in err
    assert err.startswith("drivetrain bondgraph: error: ") and err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err


@pytest.mark.parametrize("flags", FLAGS, ids=["text", "json", "latex", "dot"])
@pytest.mark.parametrize("case", list(BAD_ELEMENTS))
def test_bad_value_or_law_exits_2_naming_the_element(capsys, tmp_path, case, flags):
    """Guards against a value or law from a file reaching sympify: tracebacks
    (AttributeError, TypeError) for constructs outside the grammar, minutes of work
    for towers of powers, and parameters silently named ``nan`` or ``inf``."""
    line, needles = BAD_ELEMENTS[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(HEAD + line + "\n", encoding="utf-8")
    start = time.perf_counter()
    rc, out, err = _run(capsys, path, flags)
    elapsed = time.perf_counter() - start
    _assert_one_line(rc, out, err, [f"{case}.toml", "element 'J'", *needles])
    # 9**9**9**9 and 10**10**9 took over 20 s; refusing them is immediate
    assert elapsed < 5.0


def _payloads(target):
    return {
        "globals_through_a_function": (
            f'law = "sin.eval.__globals__[\'__builtins__\'][\'__import__\']'
            f"('os').system('touch {target}')\"",
            ["attribute access"],
        ),
        "immediately_called_lambda": (
            f"value = '''(lambda: __import__('os').system('touch {target}'))()'''",
            ["lambda"],
        ),
    }


@pytest.mark.parametrize("flags", FLAGS, ids=["text", "json", "latex", "dot"])
@pytest.mark.parametrize("case", ["globals_through_a_function", "immediately_called_lambda"])
def test_code_in_an_expression_is_not_run(capsys, tmp_path, case, flags):
    """Guards against the file running code: both payloads created a file through
    ``sympify`` when ``drivetrain bondgraph FILE --json`` read them."""
    target = tmp_path / "created_by_the_file"
    line, needles = _payloads(target)[case]
    path = tmp_path / "payload.toml"
    path.write_text(HEAD + line + "\n", encoding="utf-8")
    rc, out, err = _run(capsys, path, flags)
    assert not target.exists()
    _assert_one_line(rc, out, err, ["element 'J'", *needles])


GEAR_PAIR = """\
bonds = [["T", "w1"], ["w1", "J1"], ["w1", "gear"], ["gear", "w2"], ["w2", "J2"], ["w2", "b"]]
[elements.T]
type = "Se"
[elements.w1]
type = "1"
[elements.gear]
type = "TF"
ratio = "n"
[elements.w2]
type = "1"
[elements.b]
type = "R"
value = 0.02
"""


def test_rigid_gear_pair_with_a_constant_inertia_law_is_derived(capsys, tmp_path):
    """Guards against the TypeError in ``derive`` for a rigid gear pair whose state
    inertia has ``law = "-J"``: its flow is the constant -J, so the output inertia
    J2 does not accelerate and the damper b sees the speed -J/n.

    By hand: the output speed is w2 = -J/n, the damper torque b w2 reaches the input
    as b w2 / n, so dp/dt = T - b (-J/n) / n = T + b J / n^2.
    """
    path = tmp_path / "gears.toml"
    path.write_text(
        GEAR_PAIR + '[elements.J1]\ntype = "I"\nlaw = "-J"\n'
        '[elements.J2]\ntype = "I"\nvalue = "J_2"\n',
        encoding="utf-8",
    )
    rc = main(["bondgraph", "--json", str(path)])
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    data = json.loads(out)
    assert data["states"] == ["p_J1"]
    assert data["eliminated"] == {"J2": "constant (no state)"}
    T, J, n = (sp.Symbol(s, real=True) for s in ("T", "J", "n"))
    rhs = sp.sympify(data["equations"]["p_J1"], locals={"T": T, "J": J, "n": n})
    assert sp.simplify(rhs - (T + sp.Rational(2, 100) * J / n**2)) == 0


def test_rigid_gear_pair_with_the_law_on_the_dependent_inertia_exits_2(capsys, tmp_path):
    """The law on the inertia in derivative causality cannot be eliminated: one line."""
    path = tmp_path / "gears.toml"
    path.write_text(
        GEAR_PAIR + '[elements.J1]\ntype = "I"\nvalue = "J_1"\n'
        '[elements.J2]\ntype = "I"\nlaw = "-J"\n',
        encoding="utf-8",
    )
    rc, out, err = _run(capsys, path, ["--json"])
    _assert_one_line(rc, out, err, ["'J2'", "derivative causality"])


SINE_IN_A_LOOP = """\
bonds = [["F", "z"], ["z", "R2"], ["z", "tf"], ["tf", "o"], ["o", "C"], ["o", "R"], ["E", "o"]]
[elements.z]
type = "0"
[elements.F]
type = "Sf"
[elements.R2]
type = "R"
law = "sin(f)"
[elements.o]
type = "1"
[elements.tf]
type = "TF"
value = 0.02
[elements.C]
type = "C"
value = 4
[elements.R]
type = "R"
value = "r"
[elements.E]
type = "Se"
value = 27.1
"""


def test_algebraic_loop_through_a_transcendental_law_exits_2_quickly(capsys, tmp_path):
    """Guards against sympy.solve running for minutes and gigabytes on the loop equation
    x + sin(a + b x) (found by the fuzz test): a loop that is not a rational function of
    its variables is refused with one line."""
    path = tmp_path / "loop.toml"
    path.write_text(SINE_IN_A_LOOP, encoding="utf-8")
    start = time.perf_counter()
    rc, out, err = _run(capsys, path, ["--json"])
    assert time.perf_counter() - start < 10.0
    _assert_one_line(rc, out, err, ["algebraic loop through R2", "rational function"])


def test_law_that_sympy_cannot_invert_exits_2(capsys, tmp_path):
    """Guards against NotImplementedError from sympy.solve (a traceback) when a law
    such as e = c*f + sin(f) must be inverted for the causality (a flow source
    drives the resistor through a 0-junction, so it receives its effort)."""
    path = tmp_path / "law.toml"
    path.write_text(
        'bonds = [["F", "z"], ["z", "C"], ["z", "R"]]\n'
        '[elements.F]\ntype = "Sf"\n[elements.z]\ntype = "0"\n'
        '[elements.C]\ntype = "C"\nvalue = "k"\n'
        '[elements.R]\ntype = "R"\nlaw = "c*f + sin(f)"\n',
        encoding="utf-8",
    )
    rc, out, err = _run(capsys, path, [])
    _assert_one_line(rc, out, err, ["element 'R'", "cannot invert its law"])
