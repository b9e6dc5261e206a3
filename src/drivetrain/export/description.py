"""The modelDescription.xml of an exported FMU (FMI 2.0, Model Exchange and Co-Simulation)."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

__all__ = ["FmuParameter", "model_description", "unit_definition"]


@dataclass(frozen=True)
class FmuParameter:
    """One parameter of the FMU.

    Attributes
    ----------
    name : str
        Its variable name: the dotted parameter name (``clutch.stiffness``) or ``v0``.
    value : float
        Start value [SI].
    unit : str or None
        SI unit (None for a dimensionless value).
    description : str
        What it is.
    minimum : float or None
        The lowest allowed value, where there is one.
    """

    name: str
    value: float
    unit: str | None
    description: str
    minimum: float | None = None


# SI base-unit exponents (kg, m, s, rad) and factor of each unit word the package uses
_WORDS = {
    "kg": ({"kg": 1}, 1.0),
    "m": ({"m": 1}, 1.0),
    "s": ({"s": 1}, 1.0),
    "N": ({"kg": 1, "m": 1, "s": -2}, 1.0),
    "rad": ({"rad": 1}, 1.0),
    "deg": ({"rad": 1}, math.pi / 180.0),
    "rpm": ({"rad": 1, "s": -1}, math.pi / 30.0),
    "%": ({}, 0.01),
}


def unit_definition(unit: str) -> tuple[dict[str, int], float] | None:
    """The base-unit exponents and factor of a unit such as ``N m s/rad``, or None.

    Words are separated by spaces, a power is ``^k``, and what follows one ``/`` is
    divided by; a word outside the package's units gives None.
    """
    top, _, bottom = unit.partition("/")
    exponents: dict[str, int] = {}
    factor = 1.0
    for sign, part in ((1, top), (-1, bottom)):
        for word in part.split():
            base, _, power = word.partition("^")
            if base not in _WORDS or (power and not re.fullmatch(r"-?\d+", power)):
                return None
            k = sign * (int(power) if power else 1)
            dims, f = _WORDS[base]
            factor *= f ** k
            for d, e in dims.items():
                exponents[d] = exponents.get(d, 0) + e * k
    return {d: e for d, e in exponents.items() if e}, factor


def _fmt(value: float) -> str:
    return repr(float(value))


def _units(root: ET.Element, units: list[str]) -> None:
    defs = ET.SubElement(root, "UnitDefinitions")
    for unit in units:
        el = ET.SubElement(defs, "Unit", name=unit)
        known = unit_definition(unit)
        if known is not None:
            exponents, factor = known
            attrs = {d: str(e) for d, e in exponents.items()}
            if factor != 1.0:
                attrs["factor"] = _fmt(factor)
            ET.SubElement(el, "BaseUnit", attrs)


def _real(parent, name, vr, description, causality, variability, initial=None, **real):
    attrs = {"name": name, "valueReference": str(vr), "description": description,
             "causality": causality, "variability": variability}
    if initial:
        attrs["initial"] = initial
    sv = ET.SubElement(parent, "ScalarVariable", attrs)
    ET.SubElement(sv, "Real", {k: v for k, v in real.items() if v is not None})
    return sv


def model_description(*, model_name: str, identifier: str, guid: str, description: str,
                      version: str, layout, eq, state_units: dict[str, str],
                      parameters: list[FmuParameter], throttle_start: float,
                      sources: list[str]) -> bytes:
    """The modelDescription.xml (UTF-8) of an FMU.

    Parameters
    ----------
    model_name, identifier, guid, description, version : str
        The FMU's model name, model identifier (the binary's and the sources' name),
        GUID, one-line description and the package version that wrote it.
    layout : CLayout
        Value references.
    eq : FmuEquations
        States and outputs.
    state_units : dict
        SI unit of each state.
    parameters : list of FmuParameter
        In value-reference order.
    throttle_start : float
        The input's start value [%].
    sources : list of str
        The C files under ``sources/``.
    """
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0",
        "modelName": model_name,
        "guid": guid,
        "description": description,
        "generationTool": f"drivetrain {version}",
        "variableNamingConvention": "structured",
        "numberOfEventIndicators": "0",
    })
    for kind, extra in (("ModelExchange", {}),
                        ("CoSimulation", {"canHandleVariableCommunicationStepSize": "true"})):
        el = ET.SubElement(root, kind, {"modelIdentifier": identifier,
                                        "canNotUseMemoryManagementFunctions": "true", **extra})
        files = ET.SubElement(el, "SourceFiles")
        for name in sources:
            ET.SubElement(files, "File", name=name)
    out_units = [s.display_unit for s in eq.output_signals]
    units = ["%", *out_units, *state_units.values(),
             *(p.unit for p in parameters if p.unit), "m/s", "N m"]
    _units(root, list(dict.fromkeys(u for u in units if u and u != "-")))
    cats = ET.SubElement(root, "LogCategories")
    ET.SubElement(cats, "Category", name="logStatusError",
                  description="errors: no steady state, a call in the wrong state")
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime="5.0",
                  tolerance="1e-08", stepSize="0.001")
    mv = ET.SubElement(root, "ModelVariables")
    index: dict[str, int] = {}  # name -> 1-based position in ModelVariables

    def add(name, *args, **kw):
        _real(mv, name, *args, **kw)
        index[name] = len(index) + 1

    for i, s in enumerate(eq.states):
        unit = state_units[s.name]
        add(s.name, layout.states + i, f"state of the driveline [{unit}]", "local",
            "continuous", "calculated", unit=unit)
    for i, s in enumerate(eq.states):
        add(f"der({s.name})", layout.derivatives + i, f"time derivative of {s.name}",
            "local", "continuous", "calculated", derivative=str(index[s.name]))
    add("throttle", layout.throttle,
        "accelerator pedal [%]: the engine map above 0 %, engine braking at 0 % and below",
        "input", "continuous", None, unit="%", start=_fmt(throttle_start), min="0.0",
        max="100.0")
    for k, sig in enumerate(eq.output_signals):
        add(sig.column, layout.outputs + k, sig.meaning, "output", "continuous",
            "calculated", unit=sig.display_unit if sig.display_unit != "-" else None)
    for k, par in enumerate(parameters):
        add(par.name, layout.parameters + k, par.description, "parameter", "fixed", "exact",
            unit=par.unit, start=_fmt(par.value),
            min=None if par.minimum is None else _fmt(par.minimum))
    add("steady_throttle", layout.steady_throttle,
        "throttle that holds the steady motion at v0 for the parameter values [%]",
        "calculatedParameter", "fixed", "calculated", unit="%")
    add("steady_engine_torque", layout.steady_torque,
        "engine torque of the steady motion at v0 for the parameter values [N m]",
        "calculatedParameter", "fixed", "calculated", unit="N m")
    ms = ET.SubElement(root, "ModelStructure")
    outs = ET.SubElement(ms, "Outputs")
    for sig in eq.output_signals:
        ET.SubElement(outs, "Unknown", index=str(index[sig.column]))
    ders = ET.SubElement(ms, "Derivatives")
    for s in eq.states:
        ET.SubElement(ders, "Unknown", index=str(index[f"der({s.name})"]))
    init = ET.SubElement(ms, "InitialUnknowns")
    unknown = [index[s.name] for s in eq.states] + [index[f"der({s.name})"] for s in eq.states]
    unknown += [index[sig.column] for sig in eq.output_signals]
    unknown += [index["steady_throttle"], index["steady_engine_torque"]]
    for i in sorted(unknown):
        ET.SubElement(init, "Unknown", index=str(i))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"
