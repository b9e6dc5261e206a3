"""Linearisation that knows the regime of every non-linear element.

A piecewise law has no derivative at its kinks, and the Jacobian of the full law at a
point says nothing about which piece the motion is in. The model is therefore
linearised in the regime each element is actually in at the operating point: the
clutch locked or slipping (a different structure: slipping, the engine is decoupled
and the friction torque is an input), lash on a flank (the contact spring and
damper) or in the gap (no coupling at all), a damper spring on its current stage (the
stage's slope). Section 6.2.2: linear models hold "if the relative displacements of
the subsystems remain small" — here, small enough to stay in the regime.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from drivetrain.components.clutch_friction import FRICTION_TORQUE_SIGNAL, ClutchPhase
from drivetrain.errors import ModelError
from drivetrain.nonlinear.pulsation import CRANK_ANGLE_STATE

if TYPE_CHECKING:
    from drivetrain.linear import StateSpace
    from drivetrain.nonlinear.regimes import Regimes

__all__ = ["RegimeLinearisation", "linearise", "linearise_regimes"]


@dataclass(frozen=True)
class RegimeLinearisation:
    """A linear model valid in the regimes of an operating point.

    Attributes
    ----------
    state_space : StateSpace
        Inputs ``engine_torque`` (and ``clutch_friction_torque`` when slipping).
    regimes : dict[str, str]
        Element label (``clutch``, ``driveshaft_lash``, ``clutch_spring``, ...) ->
        its regime at the operating point.
    phase : ClutchPhase
        Structure that was linearised.
    states : dict[str, float]
        The operating point's states [SI].
    inputs : dict[str, float]
        The operating point's inputs [N m].
    """

    state_space: StateSpace
    regimes: dict[str, str]
    phase: ClutchPhase
    states: dict[str, float]
    inputs: dict[str, float]

    def to_json_dict(self) -> dict:
        """JSON-ready dict: regimes, phase, operating point and the matrices."""
        ss = self.state_space
        return {
            "phase": self.phase.value,
            "regimes": dict(self.regimes),
            "states": dict(self.states),
            "inputs": dict(self.inputs),
            "state_names": list(ss.state_names),
            "A": np.asarray(ss.A).tolist(),
            "B": np.asarray(ss.B).tolist(),
        }

    def to_dataframe(self):
        """One row per element: ``element, regime``."""
        import pandas as pd

        return pd.DataFrame(list(self.regimes.items()), columns=["element", "regime"])

    def regime_table(self) -> str:
        """One line per element: ``<label>  <regime>``."""
        width = max((len(k) for k in self.regimes), default=0)
        return "\n".join(f"{k:<{width}}  {v}" for k, v in self.regimes.items())


def linearise(model, states=None, **kwargs) -> RegimeLinearisation:
    """Linearise a model in the regimes of an operating point.

    Parameters
    ----------
    model : Model
        A model with regimes, or a named linear model, linearised as a model with
        regimes without elements.
    states, **kwargs
        As for :func:`linearise_regimes`.
    """
    from drivetrain.nonlinear.regimes import regime_model

    regimes = regime_model(model, why="linearise works on a model with regimes").regimes
    return linearise_regimes(regimes, states, **kwargs)


def linearise_regimes(
    regimes: Regimes,
    states=None,
    *,
    phase: ClutchPhase | None = None,
    vehicle_speed: float = 5.0,
    engine_torque: float | None = None,
    friction_torque: float = 0.0,
    outputs=("vehicle_speed", "vehicle_acceleration"),
) -> RegimeLinearisation:
    """Linearise a model's regimes at an operating point (:meth:`Regimes.linearise`).

    Parameters
    ----------
    regimes : Regimes
        The model's regimes (``model.regimes``).
    states : array_like, optional
        States of ``phase`` at the operating point; by default the steady state at
        ``vehicle_speed`` (clutch locked).
    phase : ClutchPhase, optional
        Structure of ``states``; by default the model's first phase.
    vehicle_speed : float
        Speed of the default operating point [m/s].
    engine_torque : float, optional
        Engine torque at the operating point [N m] (the steady one by default); only
        needed where a law is non-linear in the inputs.
    friction_torque : float
        Clutch friction torque at a slipping operating point [N m].
    outputs : sequence of str
        Outputs of the state-space model.

    Returns
    -------
    RegimeLinearisation
        The state-space model and the regime of every element. The pulsating part of
        the engine torque and the crank angle are left out: the linear model is about
        the mean motion.
    """
    # the derivation's modules, here: a simulation imports this module, not them
    import sympy as sp

    from drivetrain.bondgraph import symbol
    from drivetrain.linear import StateSpace
    from drivetrain.models.model import ENGINE_TORQUE

    phase = regimes.phases[0] if phase is None else phase
    if states is None:
        ss0 = regimes.steady_state(vehicle_speed)
        if phase != regimes.phases[0]:
            raise ModelError("give the states of the operating point for a non-default phase")
        x = ss0.state_vector
        te = ss0.engine_torque if engine_torque is None else engine_torque
    else:
        x = np.asarray(states, dtype=float)
        te = 0.0 if engine_torque is None else float(engine_torque)
    full_names = regimes.phase_model(phase).state_names
    if x.shape != (len(full_names),):
        raise ModelError(
            f"states have shape {x.shape}; the {phase.value} phase has {len(full_names)} "
            f"states ({', '.join(full_names)})"
        )
    at = regimes.regimes_at(x, phase)
    element_regimes = {el.label: at[el.label] for el in regimes.elements}
    rm = regimes.phase_model(phase, element_regimes, pulsation=False)
    eq = rm.equations
    for o in outputs:
        if o not in rm.outputs:
            raise ModelError(f"no output {o!r}; known: {', '.join(rm.outputs)}")
    point = {n: v for n, v in zip(full_names, x, strict=True) if n != CRANK_ANGLE_STATE}
    inputs = [ENGINE_TORQUE]
    in_values = {"engine_torque": te}
    if symbol(FRICTION_TORQUE_SIGNAL) in eq.inputs:
        inputs.append(symbol(FRICTION_TORQUE_SIGNAL))
        in_values["clutch_friction_torque"] = friction_torque
    A, B, _, _ = eq.linearise(inputs=inputs, outputs=[])
    from drivetrain.bondgraph.equations import _sparse_jacobian

    ys = [rm.outputs[o] for o in outputs]
    C = _sparse_jacobian(ys, eq.states)
    D = _sparse_jacobian(ys, inputs)
    subs = {k: sp.Float(v) for k, v in rm.parameter_values.items()}
    subs.update({symbol(n): sp.Float(v) for n, v in point.items()})
    subs[ENGINE_TORQUE] = sp.Float(te)
    subs[symbol(FRICTION_TORQUE_SIGNAL)] = sp.Float(friction_torque)
    mats = [np.array(M.xreplace(subs).evalf(), dtype=float).reshape(M.shape) for M in (A, B, C, D)]
    comp = {
        s.name: info.element.split(".")[0]
        for s, info in zip(eq.states, eq.state_info, strict=True)
    }
    ss = StateSpace(
        *mats,
        state_names=tuple(rm.state_names),
        input_names=tuple(in_values),
        output_names=tuple(outputs),
        state_units=tuple(rm.state_units[n] for n in rm.state_names),
        input_units=("N m",) * len(in_values),
        output_units=tuple(rm.signals[o].unit for o in outputs),
        state_components=comp,
        operating_point={**point, **in_values},
    )
    return RegimeLinearisation(ss, at, phase, point, in_values)
