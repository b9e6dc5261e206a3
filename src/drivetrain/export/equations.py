"""The symbolic system an FMU runs: the model's state equations driven by a throttle input.

The engine torque is the one torque law of the manoeuvre segments
(:func:`drivetrain.simulation.compiled.maneuver_system`) with its segment read from
the input: the governed engine map (MT formula with the rev limiter) at a throttle u
above 0 %, and the released pedal, engine braking -c_b omega_e, at u <= 0 %, the
project's one rule for a closed throttle (:mod:`drivetrain.simulation.maneuvers`: a
segment at 0 % throughout is engine braking).

Steady motion is the model's equations with the engine torque as an unknown, as
:meth:`drivetrain.models.system.NumericModel.steady_state` solves them; its exact
Jacobian is derived here for the FMU's own Newton iteration.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from drivetrain.engine import EngineTorqueMap
from drivetrain.errors import ModelError
from drivetrain.models.model import ENGINE_TORQUE
from drivetrain.simulation.result import csv_output_names

__all__ = ["FmuEquations", "fmu_equations", "THROTTLE", "VEHICLE_SPEED_0"]

#: The throttle input u [%].
THROTTLE = sp.Symbol("throttle")
#: The vehicle speed of the initial steady motion, v0 [m/s] (a parameter of the FMU).
VEHICLE_SPEED_0 = sp.Symbol("v0")


@dataclass(frozen=True)
class FmuEquations:
    """The expressions of an exported model (sympy), over its states and parameters.

    Attributes
    ----------
    states : list of sympy.Symbol
        The continuous states, in the model's order.
    symbols : list of sympy.Symbol
        The parameter symbols of the expressions: the model's (sorted by name, as in
        :class:`drivetrain.models.system.ModelPlan`), the engine-braking coefficient
        ``seg_braking`` and :data:`VEHICLE_SPEED_0`.
    rhs : list of sympy.Expr
        dx/dt with the engine torque of the throttle :data:`THROTTLE`.
    outputs : list of str
        The outputs, named and ordered as the columns of the ``simulate`` CSV.
    output_signals : list of drivetrain.signals.Signal
    output_exprs : list of sympy.Expr
        Each output in its display unit (rpm, deg, m/s, m/s^2, N m).
    steady_unknowns : list of sympy.Symbol
        The states, then the engine torque ``T_e``.
    steady_residual : list of sympy.Expr
        f(x, T_e) and v(x) - v0: zero in steady motion at v0.
    steady_jacobian : sympy.Matrix
        Its exact Jacobian with respect to ``steady_unknowns``.
    map_torque, map_slope : sympy.Expr
        The fired engine's torque at the throttle (0 to 100 %, no clamp) and its
        derivative with respect to the throttle: the steady throttle is their root.
    """

    states: list
    symbols: list
    rhs: list
    outputs: list
    output_signals: list
    output_exprs: list
    steady_unknowns: list
    steady_residual: list
    steady_jacobian: sp.Matrix
    map_torque: sp.Expr
    map_slope: sp.Expr


def _law(model, engine_map):
    """The segment law's parameters and its expressions for the map and for braking."""
    from drivetrain.simulation.compiled import maneuver_system

    params, _, outputs = maneuver_system(model, engine_map)
    law = outputs["engine_torque"]
    mode, thr0, rate, _t0, _te0, braking = params[-6:]
    fired = law.xreplace({mode: sp.Integer(1), thr0: THROTTLE, rate: sp.Integer(0)})
    released = law.xreplace({mode: sp.Integer(2)})
    return params[:-6], braking, fired, released


def fmu_equations(model) -> FmuEquations:
    """The symbolic system of an FMU of `model` (a linear :class:`DrivelineModel`).

    Raises
    ------
    ModelError
        If the model's equations are not linear in its states (a lash, a slipping
        clutch, a multi-stage spring): the FMU has no state events for regime changes.
    """
    states = list(model.states)
    _check_linear(model, states)
    engine_map = EngineTorqueMap.from_vehicle(model.vehicle)
    own, braking, fired, released = _law(model, engine_map)
    extra = (fired.free_symbols | released.free_symbols) - set(states) - set(own) - {
        braking, THROTTLE}
    if extra:  # pragma: no cover - the segment law reads only these
        raise ModelError(f"the engine-torque law has unexpected symbols {sorted(map(str, extra))}")
    # u <= 0 %: the released pedal (engine braking); above it the fired engine on its map
    torque = sp.Piecewise((released, THROTTLE <= 0), (fired, True))
    sub = {ENGINE_TORQUE: torque}
    rhs = [sp.sympify(e).xreplace(sub) for e in model.equations.rhs]
    signals = dict(model.signals)
    names = csv_output_names(model.outputs, signals)
    output_exprs = [
        sp.Float(signals[n].factor) * sp.sympify(model.outputs[n]).xreplace(sub)
        if signals[n].factor != 1.0 else sp.sympify(model.outputs[n]).xreplace(sub)
        for n in names
    ]
    residual = [sp.sympify(e) for e in model.equations.rhs]
    residual.append(sp.sympify(model.outputs["vehicle_speed"]) - VEHICLE_SPEED_0)
    unknowns = [*states, ENGINE_TORQUE]
    jacobian = sp.Matrix(residual).jacobian(unknowns)
    # the steady throttle lies in 0..100 %, where the map's clamp of the throttle is idle
    clamp = sp.Max(0, sp.Min(100, THROTTLE))
    map_torque = fired.xreplace({clamp: THROTTLE})
    if map_torque.has(sp.Max(0, sp.Min(100, THROTTLE))):  # pragma: no cover
        raise ModelError("the engine map's throttle clamp was not found")
    map_slope = sp.diff(map_torque, THROTTLE)
    if map_slope.has(sp.Derivative, sp.Heaviside, sp.DiracDelta):  # pragma: no cover
        raise ModelError("the engine map's throttle slope is not a plain expression")
    return FmuEquations(
        states=states,
        symbols=[*own, braking, VEHICLE_SPEED_0],
        rhs=rhs,
        outputs=names,
        output_signals=[signals[n] for n in names],
        output_exprs=output_exprs,
        steady_unknowns=unknowns,
        steady_residual=residual,
        steady_jacobian=jacobian,
        map_torque=map_torque,
        map_slope=map_slope,
    )


def _check_linear(model, states) -> None:
    """ModelError for an element with a law of its own, or equations not affine in the
    states and T_e."""
    laws = [n for n, el in model.equations.graph.elements.items() if el.law is not None]
    unknowns = set(states) | {ENGINE_TORQUE}
    nonlinear = laws or any(
        sp.diff(e, s).free_symbols & unknowns
        for e in model.equations.rhs for s in unknowns
    )
    if nonlinear:
        where = f" (non-linear elements: {', '.join(laws)})" if laws else ""
        raise ModelError(
            f"model {model.name!r} is non-linear{where}: FMU export covers linear drivelines "
            "only (no lash, clutch slip, multi-stage springs or road loads with a law: their "
            "regime changes would need state events); export the model without them"
        )

