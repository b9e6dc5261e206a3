"""Reading a bond graph from a TOML file.

Format::

    bonds = [["T", "w"], ["w", "I1"]]      # [from, to] = power direction
    [elements.T]
    type = "Se"                            # no value: an input signal named T
    [elements.w]
    type = "1"
    [elements.I1]
    type = "I"
    value = "J"                            # number or expression of parameters
    [integrators]                          # optional extra states
    theta = "w"                            # integral of the flow at w
    [outputs]                              # optional outputs y = g(x, u)
    speed = { flow = "I1" }                # flow at an element, or
    torque = { effort = 1 }                # effort of bond 1 (the first in bonds)
    [parameters]                           # optional numbers for symbols
    J = 0.5                                # for numeric A, B, C, D

Element keys: ``type``; ``value`` (alias ``ratio`` / ``modulus`` for two-ports);
``law`` for a non-linear I, C or R; ``signal`` for an MTF/MGY modulus input.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

from drivetrain.bondgraph.elements import ELEMENT_TYPES
from drivetrain.bondgraph.expressions import name_problem
from drivetrain.bondgraph.graph import BondGraph
from drivetrain.errors import BondGraphError, FileFormatError

__all__ = ["load_bondgraph", "bondgraph_from_dict"]

_KEYS = {"type", "value", "ratio", "modulus", "law", "signal"}


def load_bondgraph(path: str | Path) -> BondGraph:
    """Read a bond-graph TOML file.

    Raises
    ------
    FileFormatError
        For an unreadable or invalid file; the message names the file and the
        offending element, bond or line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise FileFormatError(f"{path}: cannot read file ({exc.strerror})") from exc
    except UnicodeDecodeError as exc:
        raise FileFormatError(f"{path}: not UTF-8 text (byte {exc.start})") from exc
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise FileFormatError(f"{path}: invalid TOML: {exc}") from exc
    try:
        return bondgraph_from_dict(data, name=path.stem)
    except BondGraphError as exc:
        raise FileFormatError(f"{path}: {exc}") from exc


def bondgraph_from_dict(data: dict, *, name: str = "model") -> BondGraph:
    """Build a :class:`BondGraph` from the parsed TOML mapping."""
    elements = data.get("elements")
    if not isinstance(elements, dict) or not elements:
        raise BondGraphError("missing [elements] table")
    bonds = data.get("bonds")
    if not isinstance(bonds, list) or not bonds:
        raise BondGraphError("missing 'bonds' list")
    unknown_top = set(data) - {
        "elements", "bonds", "integrators", "outputs", "parameters", "title"
    }
    if unknown_top:
        raise BondGraphError(f"unknown top-level key(s): {', '.join(sorted(unknown_top))}")
    bg = BondGraph(name)
    for el_name, spec in elements.items():
        where = f"element {el_name!r}"
        if not isinstance(spec, dict):
            raise BondGraphError(f"{where}: expected a table")
        extra = set(spec) - _KEYS
        if extra:
            raise BondGraphError(f"{where}: unknown key(s) {', '.join(sorted(extra))}")
        kind = spec.get("type")
        if kind is None:
            raise BondGraphError(f"{where}: missing 'type'")
        kind = str(kind)
        if kind not in ELEMENT_TYPES:
            raise BondGraphError(
                f"{where}: unknown type {kind!r}; allowed: {', '.join(ELEMENT_TYPES)}"
            )
        given = [k for k in ("value", "ratio", "modulus") if k in spec]
        if len(given) > 1:
            raise BondGraphError(f"{where}: give only one of {', '.join(given)}")
        value = spec[given[0]] if given else None
        bad_type = value is not None and not isinstance(value, int | float | str)
        if isinstance(value, bool) or bad_type:
            raise BondGraphError(
                f"{where}: value must be a number or an expression string, "
                f"got {_toml_type(value)}"
            )
        signal = spec.get("signal")
        if signal is not None and not isinstance(signal, str):
            raise BondGraphError(f"{where}: signal must be a name, got {signal!r}")
        law = spec.get("law")
        if law is not None and (isinstance(law, bool) or not isinstance(law, int | float | str)):
            raise BondGraphError(
                f"{where}: law must be an expression string, got {_toml_type(law)}"
            )
        bg.add(el_name, kind, value, law=law, signal=signal)
    for i, pair in enumerate(bonds):
        if (
            not isinstance(pair, list)
            or len(pair) != 2
            or not all(isinstance(p, str) for p in pair)
        ):
            raise BondGraphError(f"bond {i + 1}: expected [\"from\", \"to\"], got {pair!r}")
        bg.bond(pair[0], pair[1])
    integrators = data.get("integrators", {})
    if not isinstance(integrators, dict):
        raise BondGraphError(
            f"'integrators' must be a table of state = element, got {_toml_type(integrators)}"
        )
    for state, el in integrators.items():
        if not isinstance(el, str):
            raise BondGraphError(f"integrator {state!r}: expected an element name")
        bg.add_integrator(state, el)
    bg.validate()
    _read_outputs(bg, data.get("outputs", {}))
    _read_parameters(bg, data.get("parameters", {}))
    return bg


def _read_outputs(bg: BondGraph, outputs) -> None:
    """``name = { effort = "element" }``, ``{ flow = "element" }`` or a bond number."""
    if not isinstance(outputs, dict):
        raise BondGraphError(
            f"'outputs' must be a table of name = {{ effort|flow = element or bond }}, "
            f"got {_toml_type(outputs)}"
        )
    for name, spec in outputs.items():
        where = f"output {name!r}"
        problem = name_problem(name)
        if problem:
            raise BondGraphError(f"{where}: the name must be a name: {problem}")
        if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in (
            "effort", "flow"
        ):
            raise BondGraphError(
                f"{where}: expected {{ effort = \"element\" }} or {{ flow = \"element\" }} "
                "(or a bond number, 1 = the first bond)"
            )
        variable, at = next(iter(spec.items()))
        if isinstance(at, bool) or not isinstance(at, str | int):
            raise BondGraphError(
                f"{where}: {variable} must be an element name or a bond number, got "
                f"{_toml_type(at)}"
            )
        if isinstance(at, int):
            if not 1 <= at <= len(bg.bonds):
                raise BondGraphError(
                    f"{where}: bond {at} does not exist (bonds are numbered 1 to "
                    f"{len(bg.bonds)} in the order of 'bonds')"
                )
            bg.outputs[name] = (at - 1, variable)
            continue
        el = bg.elements.get(at)
        if el is None:
            raise BondGraphError(f"{where}: unknown element {at!r}")
        if el.kind in ("TF", "GY", "MTF", "MGY", "DTF") or (variable, el.kind) in (
            ("effort", "1"), ("flow", "0")
        ):
            raise BondGraphError(
                f"{where}: element {at!r} ({el.kind}) has no single {variable}; give the "
                "number of one of its bonds instead"
            )
        bg.outputs[name] = (at, variable)


def _read_parameters(bg: BondGraph, values) -> None:
    """``symbol = number`` for the parameters of the elements' values and laws."""
    if not isinstance(values, dict):
        raise BondGraphError(
            f"'parameters' must be a table of symbol = number, got {_toml_type(values)}"
        )
    known: set[str] = set()
    for el in bg.elements.values():
        for expr in (el.value, el.law):
            if expr is not None:
                known |= {s.name for s in expr.free_symbols}
    inputs = {n for n, el in bg.elements.items() if el.is_input} | bg.signals
    states = {f"{'p' if el.kind == 'I' else 'q'}_{n}" for n, el in bg.elements.items()
              if el.kind in ("I", "C")}
    known -= inputs | states | {"p", "q", "e", "f", "t"} | set(bg.integrators)
    for name, value in values.items():
        where = f"parameter {name!r}"
        if name not in known:
            listed = ", ".join(sorted(known)) or "none"
            raise BondGraphError(
                f"{where}: not a symbol of any element's value or law (parameters: {listed})"
            )
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise BondGraphError(f"{where}: expected a number, got {_toml_type(value)}")
        if not math.isfinite(value):
            raise BondGraphError(f"{where}: expected a finite number, got {value}")
        bg.parameter_values[name] = float(value)


def _toml_type(value) -> str:
    """What a TOML value is, in the format's own words."""
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, int | float):
        return "a number"
    return "a date or time"
