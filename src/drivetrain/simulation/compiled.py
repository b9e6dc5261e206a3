"""The compiled path: a driveline model and its manoeuvre laws as one numba kernel.

The engine-torque law of every segment (steady torque, the engine map at a
throttle that is constant or ramps linearly, or engine braking) is one
``Piecewise`` expression selected by per-segment parameters, so the kernel is
compiled once per model structure and every variant, gear or manoeuvre only
changes the parameter vectors.
"""

from __future__ import annotations

import sympy as sp

from drivetrain.bondgraph import symbol
from drivetrain.engine import EngineTorqueMap
from drivetrain.models.model import ENGINE_TORQUE
from drivetrain.simulation.segments import SEGMENT_PARAMETERS

__all__ = [
    "segment_torque_law",
    "compiled_system",
    "maneuver_system",
    "structure_key",
    "SEGMENT_PARAMETERS",
]

TIME = symbol("t")


def segment_torque_law(omega, engine_map: EngineTorqueMap | None):
    """The engine torque of a manoeuvre segment [N m] as one expression.

    A ``Piecewise`` of the per-segment parameters (:data:`SEGMENT_PARAMETERS`): the
    steady torque T_e0, the governed engine map (MT formula, Fig 6.25, with the rev
    limiter: :meth:`EngineTorqueMap.governed_sympy_expr`) at a throttle that is
    constant or ramps linearly, or engine braking -c_b omega_e (Problem 6.9).

    Parameters
    ----------
    omega : sympy.Expr
        Engine speed [rad/s].
    engine_map : EngineTorqueMap or None
        None for a driveline without a vehicle set: steady segments only.

    Returns
    -------
    sympy.Expr
        The torque law; its free symbols are `omega`'s, :data:`TIME` and the
        segment parameters.
    """
    mode, thr0, rate, t0, te0, cb = (symbol(n) for n in SEGMENT_PARAMETERS)
    throttle = sp.Max(0, sp.Min(100, thr0 + rate * (TIME - t0)))
    governed = (-cb * omega if engine_map is None
                else engine_map.governed_sympy_expr(omega, throttle, cb))
    return sp.Piecewise((te0, mode < 0.5), (governed, mode < 1.5), (-cb * omega, True))


def maneuver_system(model, engine_map: EngineTorqueMap | None):
    """Parameters, right-hand sides and outputs of a model driven by the segment torque law.

    The engine torque is :func:`segment_torque_law` of the engine speed.

    Returns
    -------
    params : list of sympy.Symbol
        The model's parameters (sorted by name, the column order of
        :class:`BatchModel`) followed by :data:`SEGMENT_PARAMETERS`.
    rhs : list of sympy.Expr
    outputs : dict of str to sympy.Expr
        Every model output, and ``engine_torque``.
    """
    seg = [symbol(n) for n in SEGMENT_PARAMETERS]
    law = segment_torque_law(model.outputs["engine_speed"], engine_map)
    sub = {ENGINE_TORQUE: law}
    rhs = [e.xreplace(sub) for e in model.equations.rhs]
    outputs = {k: sp.sympify(v).xreplace(sub) for k, v in model.outputs.items()}
    outputs["engine_torque"] = law
    params = sorted(model.parameter_values, key=lambda s: s.name) + seg
    return params, rhs, outputs


def structure_key(model, monitors=None) -> tuple:
    """What the generated system of a model depends on: structure, outputs, engine map.

    Not its parameter values, which the generated functions take as a runtime vector.
    """
    from drivetrain.models.model import structure_key as assembly_key

    return (
        model.name,
        assembly_key(model.assembly),
        tuple(sorted(model.assembly.bindings)),
        tuple(sorted(model.assembly.signals.items())),
        # frozen parameters: hashed by value (a driveline without a vehicle set has none)
        None if model.vehicle is None else model.vehicle.engine_map,
        None if monitors is None else tuple(monitors),
    )


def compiled_system(model, monitors=None):
    """The compiled system of a model driven by the segment torque law.

    Compiled once per model structure, engine map and monitored outputs: later
    processes load it from the cache directory, later calls in a process get the
    same object (setting it up from the model again costs a quarter of a second,
    a hundred compiled tip-ins).

    Parameters
    ----------
    model : DrivelineModel
    monitors : sequence of str, optional
        Outputs with summary figures in batch runs; default all.

    Returns
    -------
    drivetrain.compiled.CompiledSystem
    """
    from drivetrain.cache import remember

    def build():
        from drivetrain.compiled import compile_system

        params, rhs, outputs = maneuver_system(model, EngineTorqueMap.from_vehicle(model.vehicle))
        return compile_system(
            model.states, params, rhs, outputs, time=TIME,
            monitors=None if monitors is None else list(monitors),
        )

    return remember("compiled systems", structure_key(model, monitors), build)
