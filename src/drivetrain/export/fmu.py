"""Export a driveline model as an FMU (FMI 2.0, Model Exchange and Co-Simulation).

The FMU holds C source generated from the model's symbolic equations
(:mod:`drivetrain.export.equations`, :mod:`drivetrain.export.csource`), the FMI
functions and the Co-Simulation integrator (the package files under
``drivetrain/export/c``), the binary compiled from them with the system's C
compiler, and its modelDescription.xml (:mod:`drivetrain.export.description`).
docs/fmu.md describes what an importing tool sees.
"""

from __future__ import annotations

import hashlib
import io
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from drivetrain.errors import DrivetrainError, ModelError, ParameterError

__all__ = [
    "CompilerError",
    "FmuExport",
    "STATIC_SOURCES",
    "export_fmu",
    "find_compiler",
    "steady_throttle",
]

#: The fixed C files of every FMU (package data), copied to ``sources/``.
STATIC_SOURCES = ("fmi2Functions.h", "drivetrain_model.h", "drivetrain_fmu.c")

# a name of the structured naming convention: identifiers with an optional [index],
# joined by dots
_STRUCTURED = re.compile(r"[A-Za-z_]\w*(\[\d+\])?(\.[A-Za-z_]\w*(\[\d+\])?)*")


class CompilerError(DrivetrainError):
    """No C compiler, or the compiler failed on the generated sources."""


@dataclass(frozen=True)
class FmuExport:
    """What :func:`export_fmu` wrote.

    Attributes
    ----------
    path : Path
        The .fmu file.
    identifier : str
        Model identifier (the binary is ``binaries/<platform>/<identifier>.so``).
    binary : str or None
        The binary's path inside the FMU; None for a source-only FMU.
    states, outputs, parameters : tuple of str
        The FMU's continuous states, output and parameter names.
    throttle_start : float
        The throttle input's start value [%]: the steady throttle at v0.
    steady_torque : float
        The engine torque of that steady motion [N m].
    """

    path: Path
    identifier: str
    binary: str | None
    states: tuple[str, ...]
    outputs: tuple[str, ...]
    parameters: tuple[str, ...]
    throttle_start: float
    steady_torque: float


def find_compiler() -> str:
    """The C compiler: ``$CC`` when set, else ``cc`` or ``gcc`` on the PATH.

    Raises
    ------
    CompilerError
        When there is none.
    """
    named = os.environ.get("CC")
    if named:
        found = shutil.which(named)
        if found is None:
            raise CompilerError(f"the C compiler CC={named!r} was not found; set CC to a C "
                                "compiler, or write a source-only FMU with --source-only")
        return found
    for name in ("cc", "gcc"):
        found = shutil.which(name)
        if found is not None:
            return found
    raise CompilerError("no C compiler found (looked for $CC, cc and gcc on the PATH); "
                        "install one, or write a source-only FMU with --source-only")


def _platform() -> tuple[str, str]:
    """The FMI platform folder and the binary's suffix of this machine."""
    machine = platform.machine().lower()
    bits = "64" if machine in ("x86_64", "amd64", "aarch64", "arm64") else "32"
    if sys.platform.startswith("linux"):
        return f"linux{bits}", ".so"
    if sys.platform == "darwin":
        return f"darwin{bits}", ".dylib"
    raise CompilerError(f"compiling an FMU at export is supported on Linux and macOS, not "
                        f"{sys.platform!r}; write a source-only FMU with --source-only")


def _identifier(path: Path) -> str:
    """A C identifier from the file name (the FMI standard's recommendation)."""
    name = re.sub(r"\W", "_", path.stem, flags=re.ASCII) or "driveline"
    return name if not name[0].isdigit() else f"fmu_{name}"


def _field_info(model, dotted: str):
    """The FieldInfo of a dotted name: a vehicle parameter's, else, in a custom chain,
    the field of the component instance it names (``propshaft.stiffness``)."""
    from drivetrain.parameters import parameter_info

    try:
        return parameter_info(dotted)
    except ParameterError:
        pass
    from drivetrain.components.registry import component_type
    from drivetrain.models.chain import ComponentSpec

    instance, _, name = dotted.partition(".")
    # a custom model's parts, in order, are its component specs, in order
    specs = dict(zip(model.assembly.components, getattr(model, "components", ()), strict=False))
    spec = specs.get(instance)
    if isinstance(spec, ComponentSpec):
        return component_type(spec.type).parameters.field_info().get(name)
    return None


def _parameter_meta(model, dotted: str):
    """(unit, description, minimum) of a dotted name from the parameter metadata."""
    from drivetrain.parameters._fields import Bound

    base, _, index = dotted.partition("[")
    info = _field_info(model, base)
    if info is None:
        return None, dotted, None
    meaning = info.meaning
    if index:
        meaning = f"{meaning} (gear {index.rstrip(']')})"
    unit = None if info.unit == "-" else info.unit
    minimum = 0.0 if info.bound in (Bound.POSITIVE, Bound.NON_NEGATIVE) else None
    return unit, meaning, minimum


def _parameters(model, eq, v0: float):
    """The FMU's parameters and, for each of ``eq.symbols``, its source and scale."""
    from drivetrain.export.description import FmuParameter

    by_symbol = {b.symbol: b for b in model.assembly.bindings.values()}
    order: dict[str, float] = {}
    sources, scales = [], []
    for sym in eq.symbols[:-2]:
        b = by_symbol[sym.name]
        if not _STRUCTURED.fullmatch(b.dotted):
            raise ModelError(f"parameter symbol {sym.name!r} comes from {b.dotted!r}, which is "
                             "not a parameter name; the FMU cannot offer it as a parameter")
        value = b.value / b.scale
        known = order.setdefault(b.dotted, value)
        if abs(known - value) > 1e-12 * abs(value):  # pragma: no cover - bindings agree
            raise ModelError(f"{b.dotted} is bound with two values ({known}, {value})")
        sources.append(list(order).index(b.dotted))
        scales.append(b.scale)
    braking = "engine.braking_coefficient"
    order.setdefault(braking, float(model.vehicle.engine.braking_coefficient))
    sources.append(list(order).index(braking))
    scales.append(1.0)
    # the model's parameters in driveline order (the parameter table's), then the rest
    from drivetrain.parameters import parameter_names

    rank = {n: k for k, n in enumerate(parameter_names())}
    listed = sorted(order, key=lambda n: (rank.get(n.partition("[")[0], len(rank)), n))
    sources = [listed.index(list(order)[k]) for k in sources]
    params = []
    for name in listed:
        value = order[name]
        unit, meaning, minimum = _parameter_meta(model, name)
        params.append(FmuParameter(name, float(value), unit, meaning, minimum))
    params.append(FmuParameter("v0", float(v0), "m/s",
                               "vehicle speed of the steady motion the FMU starts in"))
    sources.append(len(params) - 1)
    scales.append(1.0)
    return params, sources, scales


def steady_throttle(model, v0: float) -> tuple[float, float]:
    """(throttle [%], engine torque [N m]) of steady motion at `v0` [m/s].

    The steady state of the model's numeric system, then the throttle at which the
    governed engine map gives its torque at its engine speed (Brent's method).

    Raises
    ------
    ParameterError
        If no throttle from 0 to 100 % gives the steady torque.
    """
    from scipy.optimize import brentq

    from drivetrain.engine import EngineTorqueMap

    ss = model.steady_state(v0)
    omega = ss.outputs["engine_speed"]
    engine = EngineTorqueMap.from_vehicle(model.vehicle)
    braking = model.vehicle.engine.braking_coefficient

    def excess(u):
        return engine.governed_torque(omega, u, braking) - ss.engine_torque

    low, high = excess(0.0), excess(100.0)
    if low > 0 or high < 0:
        raise ParameterError(
            f"v0 = {v0} m/s: the steady torque {ss.engine_torque:.6g} N m is outside the "
            f"engine map at {omega * 30 / 3.141592653589793:.6g} rpm ({low + ss.engine_torque:.6g}"
            f" to {high + ss.engine_torque:.6g} N m from 0 to 100 % throttle); choose another "
            "v0 or gear"
        )
    return float(brentq(excess, 0.0, 100.0, xtol=1e-13, rtol=4 * sys.float_info.epsilon)), float(
        ss.engine_torque)


def _compile(compiler: str, folder: Path, files: list[str], target: Path) -> None:
    cmd = [compiler, "-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-I", str(folder),
           *(str(folder / f) for f in files), "-o", str(target), "-lm"]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    except OSError as exc:
        raise CompilerError(f"the C compiler {compiler!r} could not run: {exc}") from exc
    if done.returncode != 0:
        tail = " | ".join(done.stderr.strip().splitlines()[-3:])
        raise CompilerError(f"the C compiler {compiler!r} failed on the generated sources "
                            f"(exit {done.returncode}): {tail}")


def export_fmu(path, model="clutch-driveshaft", vehicle="textbook", gear: int = 1,
               v0: float = 5.0, overrides: dict | None = None, *,
               source_only: bool = False) -> FmuExport:
    """Write an FMU of a linear driveline model.

    Parameters
    ----------
    path : str or path-like
        The .fmu file (written atomically).
    model : str or DrivelineModel
        A model name (with `vehicle`, `gear` and `overrides` as for
        :func:`drivetrain.models.build_model`) or a built model.
    v0 : float
        Vehicle speed [m/s] of the steady motion the FMU starts in (its parameter
        ``v0``) and of the throttle input's start value.
    source_only : bool
        Leave out the binary: the FMU holds its sources only (no compiler needed).

    Returns
    -------
    FmuExport

    Raises
    ------
    ModelError
        For a non-linear model.
    ParameterError
        For a v0 whose steady torque the engine map cannot give.
    CompilerError
        When there is no C compiler or it fails (unless `source_only`).
    """
    from drivetrain import __version__
    from drivetrain.export.csource import CLayout, model_source
    from drivetrain.export.description import model_description
    from drivetrain.export.equations import fmu_equations
    from drivetrain.io import atomic_output

    path = Path(path)
    if isinstance(model, str):
        from drivetrain.models import build_model

        model = build_model(model, vehicle, gear, overrides)
    if not (isinstance(v0, int | float) and v0 == v0 and abs(v0) != float("inf")) or v0 <= 0:
        raise ParameterError(f"v0 = {v0!r} is not allowed: expected a number > 0 [m/s]")
    compiler = None if source_only else find_compiler()
    folder_name, suffix = (None, None) if source_only else _platform()
    eq = fmu_equations(model)
    throttle0, torque0 = steady_throttle(model, float(v0))
    params, sources, scales = _parameters(model, eq, float(v0))
    layout = CLayout(len(eq.states), len(eq.outputs), len(params))
    identifier = _identifier(path)
    title = f"{model.name}, gear {model.gear}, vehicle {model.vehicle.name}"

    # the GUID names the generated content: the same export gives the same GUID
    placeholder = "@GUID@"
    source = model_source(eq, layout, guid=placeholder, title=title,
                          parameter_start=[p.value for p in params],
                          symbol_source=sources, symbol_scale=scales, throttle_start=throttle0)
    digest = hashlib.sha256(source.encode() + identifier.encode()).hexdigest()
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"drivetrain-fmu:{digest}")) + "}"
    source = source.replace(placeholder, guid)
    generated = f"{identifier}_model.c"
    c_files = ["drivetrain_fmu.c", generated]
    xml = model_description(
        model_name=model.name, identifier=identifier, guid=guid,
        description=f"{model.name} driveline ({title}), from its bond-graph equations",
        version=__version__, layout=layout, eq=eq, state_units=dict(model.state_units),
        parameters=params, throttle_start=throttle0, sources=c_files,
    )
    files = {"modelDescription.xml": xml, f"sources/{generated}": source.encode()}
    package = resources.files("drivetrain.export") / "c"
    for name in STATIC_SOURCES:
        files[f"sources/{name}"] = (package / name).read_bytes()
    binary = None
    if not source_only:
        with tempfile.TemporaryDirectory(prefix="drivetrain-fmu-") as tmp:
            folder = Path(tmp)
            for name, data in files.items():
                if name.startswith("sources/"):
                    (folder / name[len("sources/"):]).write_bytes(data)
            target = folder / f"{identifier}{suffix}"
            _compile(compiler, folder, c_files, target)
            binary = f"binaries/{folder_name}/{identifier}{suffix}"
            files[binary] = target.read_bytes()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in files.items():
            zf.writestr(name, data)
    with atomic_output(path) as fh:
        fh.write(buffer.getvalue())
    return FmuExport(
        path=path, identifier=identifier, binary=binary,
        states=tuple(s.name for s in eq.states),
        outputs=tuple(s.column for s in eq.output_signals),
        parameters=tuple(p.name for p in params),
        throttle_start=throttle0, steady_torque=torque0,
    )
