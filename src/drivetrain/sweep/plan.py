"""The sweep plan: the numeric data of a sweep kernel, stored so that a later process starts fast.

Building a sweep kernel the first time imports sympy, builds the model's bond graph
and prints its expressions (about half a second of every sweep process).  What the
kernel then uses is plain data: parameter columns, where each column's value is in
a vehicle parameter set, the bindings of the dotted names, the source of the
generated module of the matrices, and the source of the generated kernel module with its
state, parameter and output names.  The first process stores that data as a
:class:`SweepPlan` (plain JSON data, :class:`drivetrain.models.plans.PlanData`) in
the cache directory (:mod:`drivetrain.cache`); a later process with the same model,
gear and structure of the parameter set reads it back and starts without sympy.

A plan is a structure without values, as a model plan is
(:mod:`drivetrain.models.plans`): its key covers the model name, the gear, the
monitored outputs and :func:`~drivetrain.models.plans.parameter_structure` of the
parameter set (which numbers are absent, zero or of which sign, and the engine map
the kernel's torque law holds as numbers), so a new ``--set`` value or another
vehicle file of the same structure reads its values into the stored plan.  A
missing or stale plan is simply not used (the kernel is built from the model
instead); a damaged one is deleted first.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from drivetrain.models.numeric import BatchNumerics
from drivetrain.models.plans import PlanData, StructurePlan, plan_key

__all__ = ["SweepPlan", "sweep_plan_key"]


@dataclass(frozen=True)
class SweepPlan(PlanData):
    """What a sweep kernel needs of its model, as plain data (no sympy objects).

    Attributes
    ----------
    structure : StructurePlan
        The model's structure: states, outputs, signals, and the parameter columns
        (its parameters, the first ``len(params)`` kernel parameters) with where
        each column's value is in a vehicle parameter set
        (:meth:`StructurePlan.values`).
    monitors : tuple of str
        Outputs with summary figures in the kernel.
    sources : dict of str to tuple of (int, float)
        Dotted parameter name -> (column, scale) pairs it writes.
    matrix_source : str
        Source of the generated module (for numpy arrays) whose constants are A, B,
        d(vehicle speed)/dx and the constant forcing c
        (:attr:`drivetrain.models.batch.BatchModel.system`).
    segment_parameters : tuple of str
        Per-segment kernel parameters after the columns
        (:data:`drivetrain.simulation.compiled.SEGMENT_PARAMETERS`).
    kernel_source : str
        Source of the generated kernel module (numba keeps its machine code next
        to the module's file in the kernel cache).
    system_names : tuple of tuple of str
        State, parameter, output and monitor names of the compiled system.
    """

    structure: StructurePlan
    monitors: tuple[str, ...]
    sources: dict[str, tuple[tuple[int, float], ...]]
    matrix_source: str
    segment_parameters: tuple[str, ...]
    kernel_source: str
    system_names: tuple[tuple[str, ...], ...]

    WHAT = "sweep plan"

    @classmethod
    def of(cls, model, batch, system, monitors) -> SweepPlan:
        """The plan of a built model, its ``BatchModel`` and its compiled sweep system."""
        from drivetrain.simulation.compiled import SEGMENT_PARAMETERS

        numerics = batch.numerics
        return cls(
            structure=model.structure_plan,
            monitors=tuple(monitors),
            sources=dict(numerics.sources),
            matrix_source=numerics.system.source,
            segment_parameters=tuple(SEGMENT_PARAMETERS),
            kernel_source=system.source,
            system_names=(
                tuple(system.state_names),
                tuple(system.param_names),
                tuple(system.output_names),
                tuple(system.monitor_names),
            ),
        )

    def check(self) -> str | None:
        """What is inconsistent in the plan (:meth:`PlanData.check`)."""
        if len(self.system_names) != 4:
            return "no kernel module"
        if self.system_names[1][:len(self.structure.params)] != self.structure.params:
            return "the kernel's parameters are not the structure's"
        return None

    @cached_property
    def matrix_system(self):
        """The matrices' generated module (imported once per plan object)."""
        from drivetrain.compiled.plain import PlainSystem

        structure = self.structure
        return PlainSystem.from_source(self.matrix_source, structure.state_names,
                                       structure.params, ("vehicle_speed",))

    def numerics(self, values) -> BatchNumerics:
        """Parameter matrices, state matrices and steady states of variants of the
        parameter set whose column values [SI] are `values`."""
        return BatchNumerics(self.structure.model, self.structure.params,
                             np.array(values, dtype=float), self.sources, self.matrix_system)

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


def sweep_plan_key(model: str, vehicle, gear: int, monitors=None) -> str:
    """Key of the sweep plan of a named model.

    Parameters
    ----------
    model : str
        Model name.
    vehicle : VehicleParameters
        The parameter set; only its structure enters the key
        (:func:`drivetrain.models.plans.parameter_structure`).
    gear : int
        Selected gear.
    monitors : tuple of str, optional
        Monitored outputs as requested (None: the default ones).

    Returns
    -------
    str
        A hex digest (:func:`drivetrain.models.plans.plan_key`).
    """
    return plan_key("sweep plan", model, gear, vehicle,
                    None if monitors is None else tuple(monitors))
