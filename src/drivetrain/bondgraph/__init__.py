"""General bond-graph engine: elements, causality, state equations, linearisation.

Knows nothing about vehicles; the driveline components are one user of it.
"""

from drivetrain.bondgraph.causality import Causality, assign_causality
from drivetrain.bondgraph.elements import ELEMENT_TYPES, Element
from drivetrain.bondgraph.equations import StateEquations, StateInfo, derive
from drivetrain.bondgraph.expressions import parse_expression, symbol
from drivetrain.bondgraph.graph import Bond, BondGraph, Fragment
from drivetrain.bondgraph.render import equations_latex, equations_text, graph_dot, latex_name

__all__ = [
    "ELEMENT_TYPES",
    "Bond",
    "BondGraph",
    "Causality",
    "Element",
    "Fragment",
    "StateEquations",
    "StateInfo",
    "assign_causality",
    "derive",
    "equations_latex",
    "equations_text",
    "graph_dot",
    "latex_name",
    "parse_expression",
    "symbol",
]
