"""Drivelines built from an ordered list of components, in Python or from a TOML file.

The components are built through the registry and joined in order by
:func:`drivetrain.models.chain.build_chain`, as the chapter's six models are: each
``out`` port to the next one's ``in`` port, so a rear-wheel-drive car is the
chapter's chain with a propeller shaft between gearbox and final drive, and a
``final_drive`` with ``split = true`` gives each side its own driveshaft and wheel
(the ``full`` model, Fig 6.17). The result is a :class:`CustomModel`, a
:class:`~drivetrain.models.DrivelineModel` with the same equations, steady state,
state-space model and drawings.

TOML format::

    name = "rwd-propshaft"
    source = "where the values come from"
    vehicle = "textbook"          # optional: values a component leaves out

    [[component]]
    type = "engine"               # see drivetrain.components.registry
    inertia = 0.30                # fields of the type's parameter dataclass
    damping = 0.01
    braking_coefficient = 0.1

    [[component]]
    type = "shaft"
    name = "propshaft"            # optional instance name (signal prefix)
    role = "propeller"            # options choose a variant
    stiffness = 20000.0

A parameter symbol that two components would share (two driveshafts both
binding ``k_S``) is renamed in the later one to ``<symbol>_<instance>``.
``docs/drivelines.md`` documents every component type with its keys, units, ports
and signals.
"""

from __future__ import annotations

import dataclasses
import difflib
import os
import re
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from drivetrain.components.clutch import Clutch
from drivetrain.components.engine import Engine
from drivetrain.components.final_drive import FinalDrive
from drivetrain.components.gearbox import Gearbox
from drivetrain.components.multispeed import ConstantMeshGearbox
from drivetrain.components.registry import component_type, component_type_names
from drivetrain.components.shaft import Shaft
from drivetrain.errors import DrivetrainError, FileFormatError, ModelError, ParameterError
from drivetrain.models.chain import Chain, ComponentSpec, build_chain
from drivetrain.models.model import ENGINE_TORQUE, DrivelineModel
from drivetrain.models.specs import ModelSpec
from drivetrain.parameters import VehicleParameters, load_vehicle

__all__ = [
    "ComponentSpec",
    "CustomChain",
    "CustomModel",
    "build_custom_model",
    "load_custom_model",
    "read_custom_chain",
]

_TOP_LEVEL = ("name", "source", "vehicle", "component")
_RESERVED = ("type", "name")


@dataclass(frozen=True)
class CustomChain:
    """The contents of a custom-driveline TOML file."""

    name: str
    source: str
    vehicle: str | None
    components: tuple[ComponentSpec, ...]


def _vehicle(vehicle: str | os.PathLike | VehicleParameters | None) -> VehicleParameters | None:
    if vehicle is None or isinstance(vehicle, VehicleParameters):
        return vehicle
    return load_vehicle(vehicle)


def _spec_of(name: str, chain: Chain) -> ModelSpec:
    objects = chain.objects
    clutch = any(isinstance(o, Clutch) and not o.rigid for o in objects)
    driveshaft = any(
        isinstance(o, Shaft) and o.stiffness is not None and o.symbols[0].startswith("k_S")
        for o in objects
    )
    split = any(isinstance(o, FinalDrive) and o.split for o in objects)
    parts = " -> ".join(chain.assembly.components)
    return ModelSpec(name, clutch, driveshaft, False, split, "custom", f"custom chain: {parts}")


class CustomModel(DrivelineModel):
    """A driveline assembled from an ordered list of components.

    Build with :func:`build_custom_model` or :func:`load_custom_model`. Everything a
    :class:`~drivetrain.models.DrivelineModel` offers works the same way
    (``state_names``, ``equations``, ``rhs``, ``steady_state``, ``state_space``,
    ``bond_graph_dot``, ``word_bond_graph_dot``); the steady state needs an engine
    (the input ``T_e``) and a vehicle body (the output ``vehicle_speed``).

    Attributes
    ----------
    components : tuple
        The :class:`ComponentSpec` (or component object) of each part, in the order
        of ``assembly.components`` (both sides of a split part name the same one).
    component_objects : tuple
        The components that were built (``Engine``, ``Shaft``, ...), in the same order.
    vehicle : VehicleParameters or None
        The parameter set that supplied values left out, with its ``engine`` section
        replaced by the chain's engine; a simulation takes the engine map and the
        engine braking from it (:func:`drivetrain.simulation.simulate` needs one).
    gear : int or None
        The engaged gear of the first gearbox, if there is one.
    """

    def __init__(self, name: str, chain: Chain, *, vehicle: VehicleParameters | None = None):
        self.name = name
        self.vehicle = vehicle
        self.components = chain.specs
        self.component_objects = chain.objects
        gearboxes = [o for o in chain.objects if isinstance(o, Gearbox | ConstantMeshGearbox)]
        self.gear = gearboxes[0].gear if gearboxes else None
        self.spec = _spec_of(name, chain)
        self.assembly = chain.assembly
        self._bind_structure()
        extra = [u for u in self.equations.inputs if u != ENGINE_TORQUE]
        if extra:
            raise ModelError(
                f"model {name!r}: inputs {', '.join(map(str, extra))} besides the engine torque "
                "T_e are not supported by a custom model; derive the bond graph's equations "
                "directly (model.assembly.graph.equations())"
            )

    def _instances(self) -> dict[str, str]:
        """Each part's instance name and its component type (the units of its own
        parameters, ``propshaft.stiffness``)."""
        return {part: spec.type
                for part, spec in zip(self.assembly.components, self.components, strict=True)
                if isinstance(spec, ComponentSpec)}

    def equations_text(self) -> str:
        """The state equations as plain text, one per line."""
        return self.equations.to_text()

    def steady_state(self, vehicle_speed: float):
        """States and engine torque for steady motion at ``vehicle_speed`` [m/s].

        See :meth:`DrivelineModel.steady_state`; needs an engine and a vehicle body.
        """
        if "vehicle_speed" not in self.outputs:
            raise ModelError(
                f"model {self.name!r} has no vehicle body, so no vehicle speed to hold; "
                "add a 'vehicle' component at the end of the chain"
            )
        if ENGINE_TORQUE not in self.equations.inputs:
            raise ModelError(
                f"model {self.name!r} has no engine torque T_e to hold the speed with; "
                "add an 'engine' component at the start of the chain"
            )
        return super().steady_state(vehicle_speed)

    def __repr__(self) -> str:
        chain = ", ".join(p for p in self.assembly.components)
        return f"CustomModel({self.name!r}, components=[{chain}], states={self.state_names})"


def build_custom_model(
    components: Iterable[ComponentSpec | tuple[str, Mapping[str, Any]] | Any],
    vehicle: str | os.PathLike | VehicleParameters | None = None,
    name: str = "custom",
) -> CustomModel:
    """Build a driveline from components joined in order (each ``out`` to the next ``in``).

    Parameters
    ----------
    components : iterable
        Each a :class:`ComponentSpec`, a ``(type, parameters)`` or
        ``(type, parameters, name)`` tuple, or a component object with ``build()``
        (used as it is; ``(name, component)`` places it under a name). The first may
        lack an ``in`` port (an engine), the last an ``out`` port (a vehicle body);
        after a ``final_drive`` with ``split = true`` each component but the last is
        built once per side (:func:`drivetrain.models.chain.build_chain`).
    vehicle : str, path or VehicleParameters, optional
        Parameter set for values a component leaves out (an ``engine`` takes the
        set's ``[engine]``, a ``shaft`` of role ``drive`` its ``[driveshaft]``).
    name : str
        Model name.

    Returns
    -------
    CustomModel

    Raises
    ------
    ParameterError
        For an unknown type, key or a value that is not allowed; the message starts
        with ``component #<position> (<type>)`` and names the key.
    ModelError
        When a component cannot take its place in the chain.

    Examples
    --------
    >>> model = build_custom_model(
    ...     [("engine", {}), ("clutch", {}), ("gearbox", {"gear": 2}),
    ...      ("shaft", {"role": "propeller", "stiffness": 2.0e4}), ("final_drive", {}),
    ...      ("shaft", {}), ("wheel", {}), ("vehicle", {})],
    ...     vehicle="textbook", name="rwd")
    >>> model.state_names[0]
    'p_engine.inertia'
    """
    params = _vehicle(vehicle)
    chain = build_chain(components, params, name=name)
    engines = [o for o in chain.objects if isinstance(o, Engine)]
    if params is not None and len(engines) == 1:
        # what reads the model's vehicle set (engine braking in a simulation) must see
        # the chain's engine, not the set's
        params = dataclasses.replace(params, engine=engines[0].params)
    return CustomModel(name, chain, vehicle=params)


def read_custom_chain(text: str, where: str = "<string>") -> CustomChain:
    """Parse the TOML text of a custom driveline (format in the module docstring).

    The component tables are checked for their type and keys here; values are
    validated when the model is built (:func:`load_custom_model`).

    Raises
    ------
    FileFormatError
        For invalid TOML (with the line), an unknown top-level key, a missing or
        unknown component type or key; the message names the file, the component's
        position (``component #3``) and the key.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        line = getattr(exc, "lineno", None)
        if line is None:  # Python 3.11 has the line only in the message
            match = re.search(r"line (\d+)", str(exc))
            line = match.group(1) if match else None
        at = f":{line}" if line is not None else ""
        raise FileFormatError(f"{where}{at}: invalid TOML: {exc}") from None
    for key in data:
        if key not in _TOP_LEVEL:
            close = difflib.get_close_matches(key, _TOP_LEVEL, n=2)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise FileFormatError(
                f"{where}: {key}: unknown key{hint} (allowed: {', '.join(_TOP_LEVEL)})"
            )
    for key in ("name", "source", "vehicle"):
        if key in data and not isinstance(data[key], str):
            raise FileFormatError(
                f"{where}: {key}: wrong type {type(data[key]).__name__}: expected a string"
            )
    tables = data.get("component")
    if not isinstance(tables, list) or not tables or not all(isinstance(t, dict) for t in tables):
        raise FileFormatError(
            f"{where}: component: expected one or more [[component]] tables, in driveline order"
        )
    specs = []
    for index, table in enumerate(tables, start=1):
        at = f"{where}: component #{index}"
        kind = table.get("type")
        if kind is None:
            raise FileFormatError(
                f"{at}: type: missing key (one of {', '.join(component_type_names())})"
            )
        try:
            ctype = component_type(kind)
        except ParameterError as exc:
            raise FileFormatError(f"{at}: type: {exc}") from None
        allowed = ctype.keys()
        values = {k: v for k, v in table.items() if k not in _RESERVED}
        for key in values:
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=2)
                hint = f"; did you mean {', '.join(close)}?" if close else ""
                raise FileFormatError(
                    f"{at} ({kind}): {key}: unknown key{hint} "
                    f"(allowed: type, name, {', '.join(allowed)})"
                )
        try:
            specs.append(ComponentSpec(kind, values, table.get("name")))
        except ParameterError as exc:
            raise FileFormatError(f"{at} ({kind}): name: {exc}") from None
    name = data.get("name") or Path(where).stem or "custom"
    return CustomChain(name, data.get("source", ""), data.get("vehicle"), tuple(specs))


def load_custom_model(
    path: str | os.PathLike,
    vehicle: str | os.PathLike | VehicleParameters | None = None,
) -> CustomModel:
    """Build the driveline of a TOML file (format in the module docstring).

    Parameters
    ----------
    path : str or path-like
        The file.
    vehicle : str, path or VehicleParameters, optional
        Parameter set for values left out; overrides the file's ``vehicle`` key. A
        relative path in the file is taken from the file's folder.

    Raises
    ------
    FileFormatError
        For an unreadable or invalid file or a value that is not allowed; the
        message names the file, the component's position and the key.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileFormatError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FileFormatError(f"{path}: cannot be read as UTF-8 text: {exc}") from None
    chain = read_custom_chain(text, str(path))
    source = vehicle if vehicle is not None else chain.vehicle
    if isinstance(source, str) and (source.endswith(".toml") or "/" in source):
        if not Path(source).is_absolute():
            source = str(path.parent / source)
    try:
        params = _vehicle(source)
    except DrivetrainError as exc:
        raise FileFormatError(f"{path}: vehicle: {exc}") from None
    try:
        return build_custom_model(chain.components, params, chain.name)
    except (ParameterError, ModelError) as exc:
        raise FileFormatError(f"{path}: {exc}") from None
