"""Plain-text, LaTeX and Graphviz DOT presentations of a bond graph and its equations."""

from __future__ import annotations

import sympy as sp

__all__ = ["equations_text", "equations_latex", "graph_dot", "latex_name"]


def equations_text(eq) -> str:
    """``dp_I1/dt = ...`` lines, then eliminated elements and outputs."""
    lines = [f"d{s.name}/dt = {sp.sstr(e)}" for s, e in zip(eq.states, eq.rhs, strict=True)]
    for dep, into in eq.eliminated.items():
        lines.append(f"# {dep} (derivative causality) eliminated: {into}")
    for name, value in eq.effective_parameters.items():
        lines.append(f"# effective parameter of {name}: {sp.sstr(value)}")
    for name, e in eq.outputs.items():
        lines.append(f"{name} = {sp.sstr(e)}")
    return "\n".join(lines)


def latex_name(name: str) -> str:
    """LaTeX for a symbol name that stays valid and readable.

    A name with one subscript (``k_S``, ``R_Cv``, ``omega_1``) is written as sympy
    writes it (``k_{S}``, ``\\omega_{1}``). A longer subscript, such as the state of
    an element of a component (``p_final_drive.output_inertia``), becomes one upright
    subscript with thin spaces for the underscores and a comma for the dot:
    ``p_{\\mathrm{final\\,drive,\\,output\\,inertia}}``. sympy would split it at each
    underscore into words separated by bare spaces, which LaTeX drops.
    """
    base, sep, sub = name.partition("_")
    if not sep or not base or not sub or ("_" not in sub and "." not in sub):
        return sp.latex(sp.Symbol(name))
    words = ",\\,".join(
        "\\,".join(w for w in part.split("_") if w) for part in sub.split(".")
    )
    return f"{sp.latex(sp.Symbol(base))}_{{\\mathrm{{{words}}}}}"


def _latex(expr, names: dict) -> str:
    return sp.latex(expr, symbol_names=names)


def equations_latex(eq) -> str:
    """An ``align*`` environment with one state equation per row.

    Symbols are written by :func:`latex_name`, outputs as upright names.
    """
    symbols = set(eq.states)
    for e in list(eq.rhs) + list(eq.outputs.values()):
        symbols |= e.free_symbols
    names = {s: latex_name(s.name) for s in symbols}
    rows = [
        rf"\frac{{d {names[s]}}}{{dt}} &= {_latex(e, names)}"
        for s, e in zip(eq.states, eq.rhs, strict=True)
    ]
    for name, e in eq.outputs.items():
        label = name.replace("_", r"\_").replace(".", ",")
        rows.append(rf"\mathrm{{{label}}} &= {_latex(e, names)}")
    return "\\begin{align*}\n" + " \\\\\n".join(rows) + "\n\\end{align*}"


_SHAPES = {"0": "circle", "1": "circle"}


def _quote(name: str) -> str:
    return '"' + name.replace('"', r"\"") + '"'


def graph_dot(graph, causality=None) -> str:
    """Graphviz DOT text: half arrows for power, a tee for the causal stroke.

    The stroke sits at the end of the bond where the effort is received.
    """
    lines = [f"digraph {_quote(graph.name)} {{", "  rankdir=LR;", "  node [shape=plaintext];"]
    for name, el in graph.elements.items():
        label = el.kind if el.kind in ("0", "1") else f"{el.kind}:{name}"
        if el.value is not None and el.kind not in ("0", "1"):
            label += f"\\n{sp.sstr(el.value)}"
        lines.append(f"  {_quote(name)} [label={_quote(label)}];")
    for b in graph.bonds:
        attrs = ['arrowhead="lnormal"']
        if causality is not None:
            if causality.effort_into[b.index] == b.head:
                attrs = ['arrowhead="teelnormal"']
            else:
                attrs += ['dir="both"', 'arrowtail="tee"']
        lines.append(f"  {_quote(b.tail)} -> {_quote(b.head)} [{', '.join(attrs)}];")
    lines.append("}")
    return "\n".join(lines)
