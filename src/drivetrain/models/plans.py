"""Plans: a named model's structure as plain JSON data, stored under a key of the structure.

A plan holds what a command or a sweep needs of a model without sympy or the bond
graph (names, units, the generated module's source) and, for each model parameter,
where its value is in a vehicle parameter set: the attribute path and scale of the
component's binding (:attr:`drivetrain.components.base.Binding.path`).  The values
themselves are read from the parameter set when the plan is used
(:func:`read_values`), so one plan serves every parameter set of its structure.

Every plan holds its model's structure in one plain-data form,
:class:`StructurePlan` (states, outputs, signals, the parameter vector's names and
where each value comes from), beside the generated code of its job: the model plan
of a command (:class:`drivetrain.models.system.ModelPlan`), the sweep plan of a sweep
kernel (:class:`drivetrain.sweep.plan.SweepPlan`) and the plan of each clutch phase
of a model with regimes (:class:`drivetrain.nonlinear.numeric.PhasePlan`).  They are
frozen dataclasses of :class:`PlanData`, whose fields' types give their JSON form and
its check; the first two are stored under :func:`plan_key` (model, gear,
:func:`parameter_structure` of the set) in the ``plans`` folder of the cache
directory (:mod:`drivetrain.cache`).
"""

from __future__ import annotations

import functools
import re
import typing
from dataclasses import dataclass

from drivetrain.errors import ModelError
from drivetrain.signals import Signal

__all__ = [
    "MAX_PLANS",
    "PlanData",
    "StructurePlan",
    "load_plan",
    "number_structure",
    "parameter_structure",
    "plan_key",
    "read_values",
    "store_plan",
    "value_at",
]

#: Plans kept in the cache (model and sweep plans together); storing one more removes
#: the least recently written.
MAX_PLANS = 64


def parameter_structure(vehicle) -> tuple:
    """What of a vehicle parameter set decides a model's structure, not its values.

    For every number of the set: whether it is absent (None), zero, positive or
    negative (a list: its length and the same of each entry), since components
    leave out what is absent or zero (no crankshaft or tyre spring without a
    stiffness, no damper without a damping, no wheel mass of 0 kg, no road load
    that is off); a choice or an integer by value; and the whole engine map, whose
    fitted torque law is written into the generated source.  Being conservative,
    it splits more than the components do (a zero engine damping gets its own
    plan), never less.
    """
    from drivetrain.parameters import parameter_names

    out = []
    for dotted in parameter_names():
        if dotted.startswith("engine_map."):
            continue
        out.append((dotted, number_structure(vehicle.get(dotted))))
    return tuple(out), repr(vehicle.engine_map)


def number_structure(value):
    """What of a parameter's value :func:`parameter_structure` keeps: ``"none"``,
    ``"0"``, ``"+"`` or ``"-"`` for a number, the same of each entry of a tuple, an
    integer or a choice by ``repr``."""
    if isinstance(value, tuple):
        return tuple(map(number_structure, value))
    if value is None:
        return "none"
    if isinstance(value, float):
        return "0" if value == 0 else ("+" if value > 0 else "-")
    return repr(value)  # an integer or a choice


def plan_key(kind: str, model: str, gear: int, vehicle, *extra) -> str:
    """Key of a plan: its kind, the model, the gear and the structure of the parameter set.

    Parameters
    ----------
    kind : str
        ``"model plan"`` or ``"sweep plan"``.
    model : str
        Model name.
    gear : int
        Selected gear (a plan names the gear's ratio, ``gearbox.ratios[<gear>]``).
    vehicle : VehicleParameters
        The parameter set; only its :func:`parameter_structure` enters the key.
    *extra
        What else the plan depends on (a sweep's monitored outputs), by ``repr``.

    Returns
    -------
    str
        A hex digest (:func:`drivetrain.cache.entry_key`, which also covers the
        package's source and the library versions).
    """
    from drivetrain.cache import entry_key

    return entry_key("plans", kind, repr(model), repr(gear),
                     repr(parameter_structure(vehicle)), *map(repr, extra))


_PATH = re.compile(r"(\w+)\.(\w+)(?:\[(\d+)\])?")


def value_at(vehicle, path: str, model: str) -> float:
    """The number at an attribute path of a vehicle set (``section.name[i]``, i from 1).

    Raises
    ------
    ModelError
        If `path` is not a number of `vehicle` (`model` names the model asking).
    """
    from drivetrain.parameters import SECTIONS

    match = _PATH.fullmatch(path)
    value = None
    if match is not None and match[1] in SECTIONS and vehicle is not None:
        value = getattr(getattr(vehicle, match[1]), match[2], None)
        if match[3] is not None:
            i = int(match[3])
            value = value[i - 1] if isinstance(value, tuple) and 1 <= i <= len(value) else None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ModelError(f"model {model!r}: parameter source {path!r} is not a number of the "
                         "vehicle parameter set; the plan serves only the sets of a named model")
    return float(value)


def read_values(vehicle, sources, model: str) -> tuple[float, ...]:
    """The values [SI] ``scale * value_at(vehicle, path)`` of (path, scale) sources.

    Raises
    ------
    ModelError
        If a path is not a number of `vehicle` (a custom chain's parameters are its
        components', not a vehicle set's).
    """
    return tuple(scale * value_at(vehicle, path, model) for path, scale in sources)


def _encode(value):
    if hasattr(value, "data") and callable(value.data):  # a Signal
        return value.data()
    if isinstance(value, tuple | list):
        return [_encode(v) for v in value]
    if isinstance(value, dict):
        return {k: _encode(v) for k, v in value.items()}
    return value


def _decode(value, hint):
    """`value` of JSON data as type `hint`; TypeError or ValueError if it is not one."""
    if hint is str:
        if not isinstance(value, str):
            raise TypeError(f"{value!r} is not a string")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise TypeError(f"{value!r} is not true or false")
        return value
    if hint in (int, float):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TypeError(f"{value!r} is not a number")
        return hint(value)
    if hint is dict:  # plain JSON data, checked where it is used
        if not isinstance(value, dict):
            raise TypeError(f"{value!r} is not a mapping")
        return dict(value)
    if hasattr(hint, "from_data"):
        return hint.from_data(value)
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is tuple and isinstance(value, list):
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_decode(v, args[0]) for v in value)
        if len(value) != len(args):
            raise ValueError(f"{value!r} has not {len(args)} entries")
        return tuple(_decode(v, a) for v, a in zip(value, args, strict=True))
    if origin is dict and isinstance(value, dict):
        return {_decode(k, args[0]): _decode(v, args[1]) for k, v in value.items()}
    raise TypeError(f"{value!r} is not a {hint}")


@functools.cache
def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


class PlanData:
    """The JSON form of a plan, a frozen dataclass whose fields' types say what it holds.

    A subclass names itself in ``WHAT`` (``"model plan"``) and checks what the
    types cannot say in :meth:`check`.  Field types are ``str``, ``int``, ``float``,
    ``bool``, ``dict`` (plain JSON data), a class with ``data``/``from_data`` (a
    :class:`~drivetrain.signals.Signal`), and tuples and dicts of those.
    """

    WHAT = "plan"

    def data(self) -> dict:
        """The plan as JSON data (:meth:`from_data` reads it back)."""
        return {name: _encode(getattr(self, name)) for name in _hints(type(self))}

    @classmethod
    def from_data(cls, data):
        """The plan of :meth:`data`.

        Raises
        ------
        ValueError
            If `data` is not such a plan's (a damaged cache entry).
        """
        hints = _hints(cls)
        if not isinstance(data, dict) or sorted(data) != sorted(hints):
            raise ValueError(f"not a {cls.WHAT}")
        try:
            plan = cls(**{name: _decode(data[name], hint) for name, hint in hints.items()})
        except (AttributeError, KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"not a {cls.WHAT}: {exc}") from exc
        problem = plan.check()
        if problem:
            raise ValueError(f"not a {cls.WHAT}: {problem}")
        return plan

    def check(self) -> str | None:
        """What is inconsistent in the plan, or None (:meth:`from_data` refuses it then)."""
        return None


@dataclass(frozen=True)
class StructurePlan(PlanData):
    """A model structure as plain data: what its generated systems are named by, and where
    each of its parameters' values comes from (the values themselves are not part of it).

    Made in one place, :attr:`drivetrain.models.model.DrivelineModel.structure_plan`.

    Attributes
    ----------
    model : str
        Model name.
    gear : int
        Selected gear.
    state_names : tuple of str
        States in order.
    state_units : dict of str to str
        SI unit of each state.
    state_components : dict of str to str
        Component each state belongs to.
    outputs : tuple of str
        The model's outputs, in order (``engine_torque`` among them).
    signals : dict of str to Signal
        What each output is (unit, display convention).
    params : tuple of str
        The model's parameter symbols in the order of the parameter vector (by
        name); a generated system takes its own parameters after them (a
        manoeuvre segment's, a controller's).
    parameter_sources : tuple of (str, float)
        Where each parameter's value comes from: (attribute path, scale) with value
        = scale * the value at the path (``("final_drive.output_inertia", 0.5)``,
        ``("gearbox.ratios[2]", 1.0)``, ``("lash.driveshaft.width", 1.0)``;
        :attr:`drivetrain.components.base.Binding.path`), so that one plan serves
        every parameter set of its structure (:meth:`values`).
    """

    model: str
    gear: int
    state_names: tuple[str, ...]
    state_units: dict[str, str]
    state_components: dict[str, str]
    outputs: tuple[str, ...]
    signals: dict[str, Signal]
    params: tuple[str, ...]
    parameter_sources: tuple[tuple[str, float], ...]

    WHAT = "model structure"

    def check(self) -> str | None:
        """What is inconsistent in the structure (:meth:`PlanData.check`)."""
        if len(self.parameter_sources) != len(self.params):
            return "a source for each parameter is missing"
        if set(self.outputs) != set(self.signals) or set(self.state_units) != set(
                self.state_names):
            return "an output without a signal or a state without unit"
        return None

    def values(self, vehicle) -> tuple[float, ...]:
        """The value [SI] of each parameter in a vehicle parameter set.

        Only a named model's structure is read this way: a custom chain's parameters
        are its components' (their paths name its component instances), and a lash
        width is its element's, so their systems are given their values.

        Raises
        ------
        ModelError
            If a parameter's source is not a number of `vehicle`.
        """
        return read_values(vehicle, self.parameter_sources, self.model)


def load_plan(cls, key: str):
    """The stored plan `key` of class `cls`, or None if there is none that checks out
    (a damaged one is deleted, with one line on stderr)."""
    from drivetrain.cache import discard_entry, load_entry

    data = load_entry("plans", key)
    if data is None:
        return None
    try:
        return cls.from_data(data)
    except ValueError as exc:
        discard_entry("plans", key, str(exc))
        return None


def store_plan(key: str, plan: PlanData) -> None:
    """Write a plan (best effort: a failure only costs a later process time).

    The oldest plans beyond :data:`MAX_PLANS` are removed: a removed plan only makes
    the next command or sweep of its structure build the model again.
    """
    from drivetrain.cache import prune_entries, store_entry

    if store_entry("plans", key, plan.data()):
        prune_entries("plans", MAX_PLANS)
