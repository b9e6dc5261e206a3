"""``drivetrain bondgraph FILE``: the equations of a bond graph written in TOML."""

from __future__ import annotations

import json

import sympy as sp

from drivetrain.bondgraph import graph_dot, latex_name
from drivetrain.bondgraph.causality import assign_causality
from drivetrain.bondgraph.io import load_bondgraph
from drivetrain.errors import ParameterError

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser(
        "bondgraph",
        help="derive the state equations of a bond graph TOML file",
        description="Assign causality and print the state equations of a bond graph file, "
        "or with --state-space its matrices A, B, C, D.",
    )
    p.add_argument("file", help="bond graph TOML file")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true", help="print JSON")
    fmt.add_argument("--latex", action="store_true", help="print LaTeX")
    fmt.add_argument("--dot", action="store_true", help="print Graphviz DOT with causal strokes")
    p.add_argument(
        "--state-space",
        action="store_true",
        help="print A, B, C, D of dx/dt = A x + B u, y = C x + D u (states p and q, the "
        "file's [outputs] as y): symbolic, and numeric with the file's [parameters]",
    )
    return p


def run(args) -> int:
    graph = load_bondgraph(args.file)
    if args.dot:
        if args.state_space:
            raise ParameterError("--state-space prints matrices; it does not combine with --dot")
        print(graph_dot(graph, assign_causality(graph)))
        return 0
    eq = graph.equations()
    if args.state_space:
        print(_state_space(eq, graph.parameter_values, args))
    elif args.json:
        print(json.dumps(eq.to_json_dict(), indent=2))
    elif args.latex:
        print(eq.to_latex())
    else:
        print(eq.to_text())
    return 0


def _state_space(eq, values: dict[str, float], args) -> str:
    symbolic = dict(zip("ABCD", eq.linearise(), strict=True))
    numeric = None
    if values:
        sub = {sp.Symbol(k, real=True): v for k, v in values.items()}
        numeric = {k: m.xreplace(sub).evalf() for k, m in symbolic.items()}
    names = {
        "states": eq.state_names(),
        "inputs": [s.name for s in eq.inputs],
        "outputs": list(eq.outputs),
    }
    if args.json:
        doc = dict(names)
        doc["parameters"] = dict(values)
        doc["symbolic"] = {k: [[sp.sstr(x) for x in row] for row in m.tolist()]
                           for k, m in symbolic.items()}
        if numeric is not None:
            doc["numeric"] = {k: [[_number(x) for x in row] for row in m.tolist()]
                              for k, m in numeric.items()}
        return json.dumps(doc, indent=2)
    if args.latex:
        tex = {s: latex_name(s.name) for m in symbolic.values() for s in m.free_symbols}
        rows = [rf"{k} &= {sp.latex(m, symbol_names=tex)}" for k, m in symbolic.items()]
        if numeric is not None:
            rows += [rf"{k}_{{\mathrm{{num}}}} &= {sp.latex(m, symbol_names=tex)}"
                     for k, m in numeric.items()]
        return "\\begin{align*}\n" + " \\\\\n".join(rows) + "\n\\end{align*}"
    lines = [f"{k}: {', '.join(v) or '(none)'}" for k, v in names.items()]
    for k, m in symbolic.items():
        lines.append(f"{k} = {_rows(m)}")
    if numeric is not None:
        given = ", ".join(f"{k} = {v:g}" for k, v in values.items())
        lines.append(f"# with {given}")
        for k, m in numeric.items():
            lines.append(f"{k} = {_rows(m)}")
    return "\n".join(lines)


def _rows(m: sp.Matrix) -> str:
    """``[[a, b], [c, d]]``, numbers to 10 significant digits."""
    cells = [[_cell(x) for x in row] for row in m.tolist()]
    return "[" + ", ".join("[" + ", ".join(row) + "]" for row in cells) + "]"


def _cell(x: sp.Expr) -> str:
    return f"{float(x):.10g}" if x.is_number and x.is_real else sp.sstr(x)


def _number(x: sp.Expr):
    """A JSON number where the entry is one, else its expression as text."""
    return float(x) if x.is_number and x.is_real else sp.sstr(x)
