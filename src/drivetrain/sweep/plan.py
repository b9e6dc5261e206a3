"""The sweep plan: the numeric data of a sweep kernel, stored so that a later process starts fast.

Building a sweep kernel the first time imports sympy, builds the model's bond graph
and prints its expressions (about half a second of every sweep process).  What the
kernel then uses is plain data: parameter columns and values, the bindings of the
dotted names, the source of the lambdified matrix entries, and the source of the
generated kernel module with its state, parameter and output names.  The first
process stores that data as a :class:`SweepPlan` (plain JSON data) in the cache
directory (:mod:`drivetrain.cache`); a later process with the same model, vehicle,
gear and code reads it back and starts without sympy.

The key of a plan covers everything that determines it: the model name, the
complete parameter set, the gear and the monitored outputs (and, as every cache
key, the source of the ``drivetrain`` package and the versions of Python, numba,
sympy and numpy).  A missing or stale plan is simply not used (the kernel is built
from the model instead); a damaged one is deleted first.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from drivetrain.models.numeric import BatchNumerics, MatrixEntries
from drivetrain.signals import Signal

__all__ = [
    "MAX_PLANS",
    "SweepPlan",
    "load_plan",
    "plan_key",
    "store_plan",
]


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep kernel needs of its model, as plain data (no sympy objects).

    Attributes
    ----------
    model : str
        Model name.
    gear : int
        Selected gear.
    state_names : tuple of str
        States in order.
    outputs : tuple of str
        The model's outputs.
    signals : dict of str to Signal
        What every output of the compiled system is (unit, display convention).
    monitors : tuple of str
        Outputs with summary figures in the kernel.
    columns : tuple of str
        Parameter columns of the model (the first ``len(columns)`` kernel parameters).
    base : tuple of float
        Value of each column for the model's parameter set [SI].
    sources : dict of str to tuple of (int, float)
        Dotted parameter name -> (column, scale) pairs it writes.
    matrices : dict
        ``MatrixEntries.data()`` of A, B and d(vehicle speed)/dx.
    segment_parameters : tuple of str
        Per-segment kernel parameters after the columns
        (:data:`drivetrain.simulation.compiled.SEGMENT_PARAMETERS`).
    kernel_source : str
        Source of the generated kernel module (numba keeps its machine code next
        to the module's file in the kernel cache).
    system_names : tuple of tuple of str
        State, parameter, output and monitor names of the compiled system.
    """

    model: str
    gear: int
    state_names: tuple[str, ...]
    outputs: tuple[str, ...]
    signals: dict[str, Signal]
    monitors: tuple[str, ...]
    columns: tuple[str, ...]
    base: tuple[float, ...]
    sources: dict[str, tuple[tuple[int, float], ...]]
    matrices: dict
    segment_parameters: tuple[str, ...]
    kernel_source: str
    system_names: tuple[tuple[str, ...], ...]

    @classmethod
    def of(cls, model, batch, system, monitors) -> SweepPlan:
        """The plan of a built model, its ``BatchModel`` and its compiled sweep system."""
        from drivetrain.simulation.compiled import SEGMENT_PARAMETERS

        numerics = batch.numerics
        return cls(
            model=model.name,
            gear=model.gear,
            state_names=tuple(model.state_names),
            outputs=tuple(model.outputs),
            signals={n: model.signals[n] for n in system.output_names},
            monitors=tuple(monitors),
            columns=numerics.columns,
            base=tuple(float(v) for v in numerics.base),
            sources=dict(numerics.sources),
            matrices=numerics.matrices.data(),
            segment_parameters=tuple(SEGMENT_PARAMETERS),
            kernel_source=system.source,
            system_names=(
                tuple(system.state_names),
                tuple(system.param_names),
                tuple(system.output_names),
                tuple(system.monitor_names),
            ),
        )

    def data(self) -> dict:
        """The plan as JSON data (:meth:`from_data` reads it back)."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data["signals"] = {n: s.data() for n, s in self.signals.items()}
        return data

    @classmethod
    def from_data(cls, data) -> SweepPlan:
        """The plan of :meth:`data`.

        Raises
        ------
        ValueError
            If `data` is not a plan's (a damaged cache entry).
        """
        names = [f.name for f in fields(cls)]
        if not isinstance(data, dict) or sorted(data) != sorted(names):
            raise ValueError("not a sweep plan")
        try:
            plan = cls(
                model=str(data["model"]),
                gear=int(data["gear"]),
                state_names=tuple(map(str, data["state_names"])),
                outputs=tuple(map(str, data["outputs"])),
                signals={str(k): Signal.from_data(v) for k, v in data["signals"].items()},
                monitors=tuple(map(str, data["monitors"])),
                columns=tuple(map(str, data["columns"])),
                base=tuple(float(v) for v in data["base"]),
                sources={
                    str(k): tuple((int(c), float(s)) for c, s in v)
                    for k, v in data["sources"].items()
                },
                matrices=dict(data["matrices"]),
                segment_parameters=tuple(map(str, data["segment_parameters"])),
                kernel_source=data["kernel_source"],
                system_names=tuple(tuple(map(str, names)) for names in data["system_names"]),
            )
        except (AttributeError, KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"not a sweep plan: {exc}") from exc
        if not isinstance(plan.kernel_source, str) or len(plan.system_names) != 4:
            raise ValueError("not a sweep plan: no kernel module")
        if len(plan.base) != len(plan.columns):
            raise ValueError("not a sweep plan: a value for each column is missing")
        return plan

    def numerics(self) -> BatchNumerics:
        """Parameter matrices, state matrices and steady states of variants."""
        return BatchNumerics(
            self.model, self.columns, np.array(self.base), self.sources,
            MatrixEntries.from_data(self.matrices),
        )

    def load_system(self):
        """The compiled system (:class:`drivetrain.compiled.CompiledSystem`) of the plan.

        The generated module is imported from the cache (written there again if it
        went missing or was damaged), so numba loads its cached machine code.
        """
        from drivetrain.cache import load_kernel_module
        from drivetrain.compiled.system import CompiledSystem

        states, params, outputs, monitors = self.system_names
        module = load_kernel_module(self.kernel_source)
        return CompiledSystem(module, states, params, outputs, monitors, self.kernel_source)


def plan_key(model: str, vehicle, gear: int, monitors=None) -> str:
    """Key of the plan of a named model.

    Parameters
    ----------
    model : str
        Model name.
    vehicle : VehicleParameters
        The complete parameter set (its ``repr`` holds every value exactly).
    gear : int
        Selected gear.
    monitors : tuple of str, optional
        Monitored outputs as requested (None: the default ones).

    Returns
    -------
    str
        A hex digest (:func:`drivetrain.cache.entry_key`).
    """
    from drivetrain.cache import entry_key

    return entry_key(
        "plans",
        repr(model),
        repr(vehicle),
        repr(gear),
        repr(None if monitors is None else tuple(monitors)),
    )


def load_plan(key: str) -> SweepPlan | None:
    """The stored plan `key`, or None if there is none that checks out."""
    from drivetrain.cache import discard_entry, load_entry

    data = load_entry("plans", key)
    if data is None:
        return None
    try:
        return SweepPlan.from_data(data)
    except ValueError as exc:
        discard_entry("plans", key, str(exc))
        return None


#: Plans kept in the cache; storing one more removes the least recently written.
MAX_PLANS = 64


def store_plan(key: str, plan: SweepPlan) -> None:
    """Write a plan (best effort: a failure only costs a later process time).

    Every parameter set (``--set`` values included) and gear has its own plan, so
    the oldest beyond :data:`MAX_PLANS` are removed: a removed plan only makes the
    next sweep of its model build the model again.
    """
    from drivetrain.cache import prune_entries, store_entry

    if store_entry("plans", key, plan.data()):
        prune_entries("plans", MAX_PLANS)

