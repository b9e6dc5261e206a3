"""Reading and writing vehicle parameter sets as TOML files.

A file has two top-level keys, ``name`` and ``source`` (the citation), and one
table per component section (``[engine]``, ``[engine_map]``, ``[clutch]``,
``[gearbox]``, ``[final_drive]``, ``[driveshaft]``, ``[wheel]``, ``[vehicle]``)
whose keys are the field names. Keys with a default (the optional ones) may be
left out; every other key must be present. Shipped sets live in
``drivetrain/data/vehicles/<name>.toml``.
"""

from __future__ import annotations

import difflib
import enum
import json
import math
import os
import re
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from drivetrain.errors import FileFormatError, ParameterError
from drivetrain.parameters.vehicle import SECTIONS, VehicleParameters

__all__ = [
    "available_vehicles",
    "load_vehicle",
    "read_vehicle_toml",
    "vehicle_to_toml",
]

_TOP_LEVEL = ("name", "source")


def _shipped_dir() -> Any:
    return resources.files("drivetrain") / "data" / "vehicles"


def available_vehicles() -> list[str]:
    """Names of the shipped parameter sets, sorted (e.g. ``["textbook", ...]``)."""
    return sorted(
        entry.name[: -len(".toml")]
        for entry in _shipped_dir().iterdir()
        if entry.name.endswith(".toml")
    )


def _is_explicit_path(text: str) -> bool:
    return text.endswith(".toml") or "/" in text or os.sep in text


def load_vehicle(name_or_path: str | os.PathLike[str]) -> VehicleParameters:
    """Load a shipped parameter set by name, or a TOML file by path.

    Parameters
    ----------
    name_or_path : str or path-like
        A shipped set name from :func:`available_vehicles` (``"textbook"``), or
        the path of a TOML file.

    Returns
    -------
    VehicleParameters

    Raises
    ------
    ParameterError
        If a name is neither shipped nor an existing file.
    FileFormatError
        If the file cannot be read or is not a valid parameter file; the message
        names the file and the key (or line for invalid TOML).
    """
    text = str(name_or_path)
    entry = _shipped_dir() / f"{text}.toml"
    # A shipped name wins over a same-named file in the working directory unless the
    # argument is clearly a path.
    is_path = isinstance(name_or_path, os.PathLike) or _is_explicit_path(text)
    if is_path or (not entry.is_file() and Path(text).is_file()):
        path = Path(name_or_path)
        try:
            content = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise FileFormatError(f"{path}: no such parameter file") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise FileFormatError(f"{path}: cannot be read as UTF-8 text: {exc}") from None
        return read_vehicle_toml(content, str(path))
    if not entry.is_file():
        names = available_vehicles()
        close = difflib.get_close_matches(text, names, n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        raise ParameterError(
            f"unknown vehicle {text!r}{hint} (shipped sets: {', '.join(names)}; "
            "or give the path of a .toml file)"
        )
    return _load_shipped(text)


def _load_shipped(name: str) -> VehicleParameters:
    entry = _shipped_dir() / f"{name}.toml"
    return read_vehicle_toml(entry.read_text(encoding="utf-8"), str(entry))


def _toml_line(exc: tomllib.TOMLDecodeError) -> int | None:
    line = getattr(exc, "lineno", None)
    if line is None:
        match = re.search(r"line (\d+)", str(exc))
        line = int(match.group(1)) if match else None
    return line


def read_vehicle_toml(text: str, where: str = "<string>") -> VehicleParameters:
    """Parse and validate the TOML text of a parameter set.

    Parameters
    ----------
    text : str
        TOML document.
    where : str
        File name used in error messages.

    Raises
    ------
    FileFormatError
        For invalid TOML (with the line), an unknown, missing or mistyped key, or
        a value physics does not allow (naming the key).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        line = _toml_line(exc)
        at = f":{line}" if line is not None else ""
        raise FileFormatError(f"{where}{at}: invalid TOML: {exc}") from None

    def fail(key: str, problem: str) -> FileFormatError:
        return FileFormatError(f"{where}: {key}: {problem}")

    allowed = (*_TOP_LEVEL, *SECTIONS)
    for key in data:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=2)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise fail(key, f"unknown key{hint} (allowed: {', '.join(allowed)})")
    for key in _TOP_LEVEL:
        if key not in data:
            raise fail(key, "missing key (a string)")
        if not isinstance(data[key], str):
            raise fail(key, f"wrong type {type(data[key]).__name__}: expected a string")

    sections: dict[str, Any] = {}
    for section, cls in SECTIONS.items():
        table = data.get(section)
        if table is None:
            raise fail(f"[{section}]", "missing table")
        if not isinstance(table, dict):
            raise fail(section, f"wrong type {type(table).__name__}: expected a table [{section}]")
        info = cls.field_info()
        for key in table:
            if key not in info:
                close = difflib.get_close_matches(key, info, n=3)
                hint = f"; did you mean {', '.join(close)}?" if close else ""
                raise fail(f"{section}.{key}", f"unknown key{hint}")
        for key in cls.required_fields():
            if key not in table:
                field = info[key]
                raise fail(
                    f"{section}.{key}",
                    f"missing key ({field.meaning} [{field.unit}]: {field.requirement()})",
                )
        try:
            sections[section] = cls(**table)
        except ParameterError as exc:
            raise _from_parameter_error(where, exc, section) from None
    try:
        return VehicleParameters(name=data["name"], source=data["source"], **sections)
    except ParameterError as exc:
        raise _from_parameter_error(where, exc, "name") from None


def _from_parameter_error(where: str, exc: ParameterError, default_key: str) -> FileFormatError:
    key = getattr(exc, "parameter", default_key)
    message = str(exc)
    # The message of a field error already starts with its dotted name.
    return FileFormatError(
        f"{where}: {message if message.startswith(key) else f'{key}: {message}'}"
    )


def _toml_value(value: Any) -> str:
    if isinstance(value, enum.Enum):
        value = value.value
    if isinstance(value, str):
        # JSON string escapes are a subset of TOML basic-string escapes.
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, float):
        assert math.isfinite(value)
        return repr(value)
    return str(value)


def vehicle_to_toml(params: VehicleParameters) -> str:
    """Write a parameter set as TOML text that :func:`read_vehicle_toml` reads back.

    Absent optional parameters are left out (absent is their default).
    """
    lines = [f"name = {_toml_value(params.name)}", f"source = {_toml_value(params.source)}"]
    for section, cls in SECTIONS.items():
        lines += ["", f"[{section}]"]
        component = getattr(params, section)
        for key, info in cls.field_info().items():
            value = getattr(component, key)
            if value is None:
                continue
            unit = f"  # [{info.unit}]" if info.unit != "-" else ""
            lines.append(f"{key} = {_toml_value(value)}{unit}")
    return "\n".join(lines) + "\n"
