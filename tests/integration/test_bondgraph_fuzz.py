"""Random and mutated bond-graph files through ``drivetrain bondgraph``, in-process.

A file from anyone must give either the equations (exit 0) or one line on stderr
(exit 2): never a traceback, never a hang. Hypothesis builds graphs that are mostly
sound (junction trees with one-ports and two-ports) and then breaks them: wrong or
unknown types, numbers and expressions that are not finite, junk strings, unicode
and reserved names, self-bonds, bonds to nowhere, missing and extra keys, duplicated
keys, deleted and inserted lines. Each example is bounded in time by the deadline.
"""

import contextlib
import io
import json
import math
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, event, given, note, settings
from hypothesis import strategies as st

from drivetrain.bondgraph.elements import ELEMENT_TYPES
from drivetrain.bondgraph.expressions import FUNCTIONS
from drivetrain.cli.main import main

# storage and resistors more often than sources, which soon conflict
ONE_PORTS = ["Se", "Sf", "I", "I", "I", "C", "C", "C", "R", "R", "R"]
TWO_PORTS = ["TF", "GY", "MTF", "MGY"]
BAD_TYPES = ["X", "", "i", "se", "11", 1, 0, True, 2.5, ["I"]]

# inputs that are known to have broken the reader, or that look like numbers but are not
NASTY = [
    "", " ", "nan", "inf", "-inf", "1e400", "-1", "0", "1/0", "0/0", "sqrt(-1)", "log(0)",
    "x.y", "'abc'", "{J}", "J == 1", "J,K", "(p, 1)", "[1]", "J +", "9**9**9**9",
    "10**10**9", "exp(exp(exp(100)))", "exp(1000)", "2**1024", "(1/2)**(10**9)",
    "__import__('os')", "(lambda: 1)()", "sin.eval", "J[0]", "f'{J}'", "J if K else 1",
    "J and K", "not J", "J ^ 2", "J // 2", "J % 2", "~J", "*J", "(J := 1)", "Piecewise(1)",
    "Piecewise((1, J == 1))", "Piecewise((p, p > 0), (-p, True))", "Max()", "sin()",
    "atan2(J)", "sin(x=1)", "foo(J)", "sin", "True", "None", "...", "1j", "ω", "_z_J",
    "p_J", "_e0", "t", "pi", "E*I*S*N", "J\n+1", "(J\n+1)", "\x00", "-" * 300 + "J",
    "(" * 60 + "J" + ")" * 60, "+".join(["J"] * 300), "J" * 3000, "1" * 400,
    "tan(pi/2)", "atan2(0, 0)", "x - x", "1/(x - x)", "exp(x - x + 1000)",
]
NAMES = [
    "J", "J1", "k", "c", "n", "r", "T", "w", "p", "q", "e", "f", "t", "pi", "nan", "sin",
    "ω", "Ĵ", "名前", "a b", "x.y", "", "_z_J", "p_J", "0", "1", "élan", "\u200b", "'",
    '"', "\\", "J\nK",
]

atoms = st.sampled_from(
    ["J", "k", "c", "n", "p", "q", "e", "f", "t", "2", "0", "-1", "0.5", "1e-3", "1e300",
     "1e400", "pi", "I", "E"]
)


def _combine(children):
    funcs = st.sampled_from([*FUNCTIONS, "foo", "And"])
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*", "/", "**", "^", "<"]), children)
        .map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(funcs, st.lists(children, min_size=0, max_size=3))
        .map(lambda t: f"{t[0]}({', '.join(t[1])})"),
        st.tuples(children, children)
        .map(lambda t: f"Piecewise(({t[0]}, {t[1]} > 0), ({t[1]}, True))"),
        children.map(lambda c: f"-{c}"),
    )


expressions = st.recursive(atoms, _combine, max_leaves=8)
numbers = st.one_of(
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 0.0, 1e308, -1e-320, 2**64]),
)
junk_values = st.one_of(
    st.sampled_from(NASTY),
    st.text(max_size=12),
    st.booleans(),
    st.lists(st.integers(0, 3), max_size=3),
    st.dictionaries(st.sampled_from(["a", "b"]), st.integers(0, 3), max_size=2),
)
good_values = st.one_of(
    st.sampled_from(["J", "k", "c", "n", "r", "J_1 + J_2/n**2", "2*k", "0.02"]),
    st.floats(0.01, 100.0),
    st.integers(1, 10),
)


@st.composite
def values(draw, sound=False):
    """Mostly values that make a sound element, sometimes anything at all."""
    pick = draw(st.integers(0, 9))
    if sound or pick < 6:
        return draw(good_values)
    return draw([expressions, numbers, junk_values, junk_values][pick - 6])

laws = {
    "I": ["p/J", "p/J + a*p**3", "-J", "J", "Abs(p)", "p**2"],
    "C": ["k*q + k3*q**3", "k*q", "-J", "Piecewise((k*q, Abs(q) <= b), (0, True))",
          "sin(q)"],
    "R": ["c*f*Abs(f)", "c*f", "e/c", "c*f + d*f**3", "atan(e)", "c", "sin(f)", "exp(f)",
          "tanh(e)"],
}


@st.composite
def _law(draw, kind, sound=False):
    pick = draw(st.integers(0, 5))
    if sound or pick < 4:
        return draw(st.sampled_from(laws[kind]))
    return draw(expressions if pick == 4 else junk_values)


@st.composite
def graph_specs(draw, damage):
    """A mapping in the bond-graph TOML format: a junction tree with one-ports and
    two-ports, then (``damage`` 1) one mutation or (2) bad values and several."""
    sound = damage < 2
    elements: dict = {}
    bonds: list = []
    counter = iter(range(10_000))

    def new_name(prefix):
        i = next(counter)
        if draw(st.integers(0, 14)) == 14:
            return f"{draw(st.sampled_from(NAMES))}{i}"
        return f"{prefix}{i}"

    def add(prefix, spec):
        name = new_name(prefix)
        elements[name] = spec
        return name

    junctions = []
    for _ in range(draw(st.sampled_from([1, 2, 3, 4, 6, 8]))):
        j = add("j", {"type": draw(st.sampled_from(["0", "1"]))})
        if junctions:
            parent = draw(st.sampled_from(junctions))
            if draw(st.booleans()):
                kind = draw(st.sampled_from(TWO_PORTS))
                spec = {"type": kind}
                if kind.startswith("M") and draw(st.booleans()):
                    signals = ["u", "v"] if sound else ["u", "_u", "nan", "a b"]
                    spec["signal"] = draw(st.sampled_from(signals))
                else:
                    spec["value"] = draw(values(sound))
                tp = add("tp", spec)
                bonds += [[parent, tp], [tp, j]]
            else:
                bonds.append(draw(st.permutations([parent, j])))
        junctions.append(j)
        for _ in range(draw(st.integers(1, 3))):
            kind = draw(st.sampled_from(ONE_PORTS))
            spec = {"type": kind}
            if kind in ("I", "C", "R"):
                if draw(st.integers(0, 3)) == 3:
                    spec["law"] = draw(_law(kind, sound))
                else:
                    spec["value"] = draw(values(sound))
            elif draw(st.integers(0, 3)) == 3:
                spec["value"] = draw(values(sound))
            name = add(kind, spec)
            # sources point into the junction, the others out of it; now and then reversed
            reversed_ = draw(st.integers(0, 5)) == 5
            bonds.append([name, j] if (kind in ("Se", "Sf")) != reversed_ else [j, name])
    if draw(st.integers(0, 5)) == 5:
        # a DTF between a junction and two new ones
        d = add("dtf", {"type": "DTF"})
        bonds.append([draw(st.sampled_from(junctions)), d])
        for _ in range(2):
            out = add("jd", {"type": draw(st.sampled_from(["0", "1"]))})
            bonds.append([d, out])
            bonds.append([out, add("I", {"type": "I", "value": draw(good_values)})])

    data: dict = {"elements": elements, "bonds": bonds}
    if draw(st.integers(0, 4)) == 4:
        data["integrators"] = {
            draw(st.sampled_from(["theta", "phi"] if sound else ["_x", "p", "nan", "ω"])): draw(
                st.sampled_from([*elements, "nowhere"])
            )
        }

    # structural mutations
    names = list(elements)
    for _ in range([0, 1, draw(st.integers(1, 3))][damage]):
        what = draw(st.integers(0, 9))
        name = draw(st.sampled_from(names))
        spec = elements[name]
        if not isinstance(spec, dict):
            continue  # already replaced by a non-table
        if what == 0:
            spec["type"] = draw(st.sampled_from([*ELEMENT_TYPES, *BAD_TYPES]))
        elif what == 1:
            spec.pop(draw(st.sampled_from(["type", "value", "law"])), None)
        elif what == 2:
            spec[draw(st.sampled_from(["colour", "ratio", "modulus", "law", "signal"]))] = draw(
                st.one_of(values(), junk_values)
            )
        elif what == 3:
            bonds.append([name, name])
        elif what == 4:
            bonds.append(draw(st.permutations([name, "nowhere"])))
        elif what == 5 and bonds:
            bonds.pop(draw(st.integers(0, len(bonds) - 1)))
        elif what == 6:
            spec["value"] = draw(st.one_of(junk_values, numbers, expressions))
        elif what == 7:
            bonds.append(draw(st.sampled_from([[name], [name, 3], "ab", [name, name, name]])))
        elif what == 8:
            data[draw(st.sampled_from(["title", "colour", "integrators"]))] = draw(
                st.one_of(st.text(max_size=5), st.integers(0, 3))
            )
        else:
            elements[name] = draw(st.one_of(st.integers(0, 3), st.text(max_size=3)))
    return data


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # a TOML basic string
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        items = (f"{_toml_value(k)} = {_toml_value(v)}" for k, v in value.items())
        return "{" + ", ".join(items) + "}"
    raise TypeError(value)  # pragma: no cover - the strategies make no other values


def to_toml(data: dict) -> str:
    lines = []
    for key, value in data.items():
        if key not in ("elements", "integrators") or not isinstance(value, dict):
            lines.append(f"{_toml_value(key)} = {_toml_value(value)}")
    for section in ("elements", "integrators"):
        table = data.get(section)
        if not isinstance(table, dict):
            continue
        if section == "integrators":
            lines.append("[integrators]")
            lines += [f"{_toml_value(k)} = {_toml_value(v)}" for k, v in table.items()]
            continue
        for name, spec in table.items():
            if isinstance(spec, dict):
                lines.append(f"[elements.{_toml_value(name)}]")
                lines += [f"{_toml_value(k)} = {_toml_value(v)}" for k, v in spec.items()]
            else:
                lines.append(f"elements.{_toml_value(name)} = {_toml_value(spec)}")
    return "\n".join(lines) + "\n"


@st.composite
def files(draw):
    """TOML text of a generated graph, sometimes damaged line by line."""
    damage = draw(st.integers(0, 2))
    lines = to_toml(draw(graph_specs(damage))).splitlines()
    for _ in range(draw(st.integers(1, 2)) if damage == 2 and draw(st.booleans()) else 0):
        i = draw(st.integers(0, len(lines) - 1))
        what = draw(st.integers(0, 3))
        if what == 0:
            lines.insert(i, lines[i])  # duplicated key or table
        elif what == 1:
            del lines[i]
        elif what == 2:
            lines.insert(i, draw(st.text(max_size=15)).replace("\r", ""))
        else:
            lines[i] = lines[i][: draw(st.integers(0, len(lines[i])))]
    return "\n".join(lines) + "\n"


@settings(
    max_examples=300,
    derandomize=True,
    database=None,
    deadline=5000,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(text=files(), flag=st.sampled_from([[], ["--json"], ["--latex"], ["--dot"]]))
def test_any_file_exits_0_or_2_with_one_line(text, flag):
    """Guards against any file making ``drivetrain bondgraph`` raise, print a traceback
    or run unbounded: the result is the equations (0) or one error line (2)."""
    note(text)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "graph.toml"
        path.write_text(text, encoding="utf-8")
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(["bondgraph", str(path), *flag])
        assert sorted(p.name for p in Path(tmp).iterdir()) == ["graph.toml"]
    out, err = out.getvalue(), err.getvalue()
    note(err)
    event(f"exit status {rc}")
    assert rc in (0, 2)
    assert "Traceback" not in err
    if rc == 2:
        assert out == ""
        assert err.startswith("drivetrain bondgraph: error: ") and err.count("\n") == 1, err
    else:
        assert err == ""  # the output may be empty: a graph without states
