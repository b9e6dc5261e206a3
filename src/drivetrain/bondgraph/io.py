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

Element keys: ``type``; ``value`` (alias ``ratio`` / ``modulus`` for two-ports);
``law`` for a non-linear I, C or R; ``signal`` for an MTF/MGY modulus input.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from drivetrain.bondgraph.elements import ELEMENT_TYPES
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
    unknown_top = set(data) - {"elements", "bonds", "integrators", "title"}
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
    return bg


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
