"""``drivetrain equations``: the derived state equations of a model."""

from __future__ import annotations

import json

from drivetrain.cli.common import add_model_options, model_from_args
from drivetrain.cli.metrics_cmd import (
    add_element_options,
    has_nonlinear_elements,
    nonlinear_model_from_args,
)
from drivetrain.errors import ParameterError

__all__ = ["add_parser", "run"]

#: ``--phase`` choices: the clutch phases of a model with clutch faces.
PHASES = ("locked", "slipping")


def add_parser(sub):
    p = sub.add_parser(
        "equations",
        help="state equations of a model",
        description="The state equations derived from the model's bond graph; with "
        "non-linear elements (--lash, --clutch-slip), those of one clutch phase's "
        "structure, with the elements' laws.",
    )
    add_model_options(p)
    add_element_options(p)
    p.add_argument(
        "--phase",
        default=None,
        choices=PHASES,
        help="with --clutch-slip: the structure of the locked or the slipping clutch "
        "(default: the model's first phase, locked)",
    )
    p.add_argument(
        "--format",
        default="text",
        choices=("text", "latex", "json", "dot", "word-dot"),
        help="text, LaTeX, JSON, or the bond graph (dot) / word bond graph (word-dot) "
        "as Graphviz DOT text",
    )
    return p


def _structure(args):
    """(the model, the model whose equations are shown, the regimes line or None)."""
    if not has_nonlinear_elements(args):
        if args.phase is not None:
            raise ParameterError("--phase is a clutch phase: it needs --clutch-slip")
        model = model_from_args(args)
        return model, model, None
    model = nonlinear_model_from_args(args)
    regimes = model.regimes
    phases = {ph.value: ph for ph in regimes.phases}
    phase = regimes.phases[0] if args.phase is None else phases.get(args.phase)
    if phase is None:
        raise ParameterError(
            f"--phase {args.phase}: this model's clutch phases are {', '.join(phases)}"
        )
    elements = ", ".join(el.label for el in model.elements)
    line = f"# {phase.value} clutch" + (f"; non-linear elements: {elements}" if elements else "")
    return model, regimes.phase_model(phase), line


def run(args) -> int:
    model, shown, regimes = _structure(args)
    eq = shown.equations
    if args.format == "json":
        doc = eq.to_json_dict()
        doc["model"] = model.name
        doc["parameter_values"] = {k.name: v for k, v in shown.parameter_values.items()}
        doc["parameter_units"] = {s: shown.parameters.unit(s) for s in shown.parameters}
        if regimes is not None:
            doc["regimes"] = regimes.removeprefix("# ")
        print(json.dumps(doc, indent=2))
    elif args.format == "dot":
        print(shown.bond_graph_dot())
    elif args.format == "word-dot":
        print(shown.word_bond_graph_dot())
    elif args.format == "latex":
        print(eq.to_latex())
    else:
        print(f"# {model.name}: {model.spec.description} ({model.spec.figure})")
        if regimes is not None:
            print(regimes)
        print(eq.to_text())
    return 0
