"""A model's structure apart from its values: what every model of one bond graph shares.

Two models of the same structure (the same elements, laws and bonds: another
stiffness, mass or ratio is a value, not a structure) share one
:class:`ModelStructure`: the derived state equations, the output expressions, the
signals and the unit of each state. A model is its structure and its parameter
values, the bindings of its assembly (:class:`drivetrain.models.DrivelineModel`).

The equations are also kept on disk, per structure (:mod:`drivetrain.cache`), so that
a new process reads them instead of deriving them; in a process, the structures are
kept in one table, so that a process that builds many models of one structure (the
app, a study script, a sweep of new values) derives and reads them once
(``benchmarks/bench_cache.py``, "model structures (memory)").
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from drivetrain.bondgraph import StateEquations
    from drivetrain.models.assembly import Assembly

__all__ = ["ModelStructure", "model_structure"]


class ModelStructure:
    """What every model of one structure shares, whatever its parameter values.

    Attributes
    ----------
    key : tuple
        The structure's key: the graph's elements, laws and bonds
        (:func:`drivetrain.models.model.structure_key`), its signals' names and
        whether its axle is split.
    equations : StateEquations
        The derived state equations (symbolic; parameters are symbols).
    outputs : Mapping of str to sympy.Expr
        Each output as a function of the states and the engine torque ``T_e``.
    signals : Mapping of str to Signal
        What each output is (element, variable, unit, display convention).
    state_units : Mapping of str to str
        SI unit of each state (found on first use: a driveline without a signal for
        a state's unit is refused only where the unit is asked for).
    """

    def __init__(self, key: tuple, equations: StateEquations, outputs: Mapping,
                 signals: Mapping):
        self.key = key
        self.equations = equations
        self.outputs = outputs
        self.signals = signals

    @cached_property
    def state_units(self) -> Mapping:
        from drivetrain.models.model import state_units

        return state_units(self.equations, self.outputs, self.signals)

    def __repr__(self) -> str:
        return f"ModelStructure(states={self.equations.state_names()})"


def model_structure(assembly: Assembly, split: bool) -> ModelStructure:
    """The structure of `assembly`, derived once per structure (and cache directory).

    Parameters
    ----------
    assembly : Assembly
        A model's bond graph with its signals (its bindings' values play no part).
    split : bool
        True where the axle is split into two sides (the axle's outputs are then the
        mean or sum of the sides', :func:`drivetrain.models.model.axle_outputs`).
    """
    from drivetrain.cache import cache_dir, remember
    from drivetrain.models.model import (
        add_acceleration,
        axle_outputs,
        derive_equations,
        signal_outputs,
        structure_key,
    )

    key = (structure_key(assembly), tuple(sorted(assembly.signals)), bool(split))

    def build() -> ModelStructure:
        equations = derive_equations(assembly)
        outputs, signals = signal_outputs(equations, assembly.signals)
        if split:
            axle_outputs(outputs, signals)
        add_acceleration(equations, outputs, signals)
        return ModelStructure(key, equations, outputs, signals)

    # per cache directory: another one has its own equations file to read or write
    return remember("model structures", (str(cache_dir()), key), build, limit=32)
