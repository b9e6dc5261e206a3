"""From integration pieces to a :class:`NonlinearResult` on a uniform time grid.

Each piece of the run (between two restarts) has a dense-output interpolant in its
own phase's states. The grid is sampled piece by piece; the outputs are evaluated
with each phase's own functions, and the states are mapped into the layout of the
phase with the most states so that one array holds the whole run.
"""

from __future__ import annotations

import numpy as np

from drivetrain.components.clutch_friction import ClutchPhase
from drivetrain.components.damper_spring import damper_spring_stage
from drivetrain.nonlinear.elements import LashElement
from drivetrain.nonlinear.energy import EnergyBalance
from drivetrain.nonlinear.integrand import Integrand
from drivetrain.nonlinear.numeric import STORED_ENERGY
from drivetrain.nonlinear.regimes import CLUTCH, Regimes
from drivetrain.nonlinear.result import NonlinearResult, RegimeEvent
from drivetrain.signals import ANGULAR_SPEED, FORCE, TORQUE, Signal
from drivetrain.simulation.driver import RestartLoop

__all__ = ["record", "mapping_matrix"]

# the outputs the recording adds to the structures' own
_RECORDED = {
    s.name: s
    for s in (
        Signal("engine_torque", TORQUE, "engine torque applied (the manoeuvre's law, shaped)"),
        Signal("engine_torque_demand", TORQUE, "engine torque asked for before anti-jerk shaping"),
        Signal("clutch_friction_torque", TORQUE, "friction torque of the slipping clutch faces"),
        Signal("clutch_slip_speed", ANGULAR_SPEED,
               "engine speed minus clutch disc speed (zero while locked)"),
        Signal("clutch_clamp_force", FORCE, "clamp force on the clutch faces"),
        Signal("clutch_capacity", TORQUE, "static torque capacity of the clutch at that force"),
    )
}


def mapping_matrix(regimes: Regimes, source: ClutchPhase, target: ClutchPhase) -> np.ndarray:
    """The linear map of :meth:`Regimes.map_state` as a matrix (cached on the regimes)."""
    cache = regimes.__dict__.setdefault("_mapping_cache", {})
    key = (source, target)
    M = cache.get(key)
    if M is None:
        n = regimes.compiled(source).n
        M = np.column_stack([regimes.map_state(np.eye(n)[:, j], source, target) for j in range(n)])
        cache[key] = M
    return M


def record(
    run: Integrand,
    loop: RestartLoop,
    events: list[RegimeEvent],
    time: np.ndarray,
    maneuver,
    info: dict,
    driveline=None,
) -> NonlinearResult:
    """Sample the pieces on ``time`` and build the result (``driveline``: the model
    the metrics take their rigid-body trend from, or None)."""
    structures = run.regimes
    sup = structures.superset_phase
    sup_c = run.system(sup)
    N = time.size
    X = np.full((sup_c.n, N), np.nan)
    W = np.zeros((run.n_w, N))
    locked = np.zeros(N, dtype=int)
    loss = np.zeros(N)
    stored = np.zeros(N)
    te, td, tcl = np.zeros(N), np.zeros(N), np.zeros(N)
    outputs: dict[str, np.ndarray] = {}
    signals: dict[str, Signal] = {}
    nc = run.nc
    for p, idx in loop.sample(time):
        phase, sign = p.regime
        t = time[idx]
        Y = p.sol(t)
        comp = run.system(phase)
        n = comp.n
        Xp, Wp = Y[:n], Y[n + nc :]
        on_grid = getattr(p.sol, "outputs", None)  # a compiled kernel's, on the grid
        if on_grid is not None:
            values = on_grid(t)
        else:
            pv, qv = run.parameters(phase, p.segment)
            amplitude = np.asarray(run.amplitude(phase, sign, t), dtype=float)
            values = comp.outputs(t, Y, amplitude * np.ones(idx.size), pv, qv)
        te[idx] = values["engine_torque"]
        td[idx] = values["engine_torque_demand"]
        tcl[idx] = values["clutch_friction_torque"]
        stored[idx] = values[STORED_ENERGY]
        signals.update(comp.plan.structure.signals)
        for name in comp.plan.structure.outputs:
            outputs.setdefault(name, np.full(N, np.nan))[idx] = values[name]
        W[:, idx] = Wp
        loss[idx] = p.switch_loss
        locked[idx] = phase is ClutchPhase.LOCKED
        X[:, idx] = Xp if phase is sup else mapping_matrix(structures, phase, sup) @ Xp
    outputs["engine_torque"] = te
    if run.controller is not None:
        outputs["engine_torque_demand"] = td
    regimes: dict[str, np.ndarray] = {}
    if run.friction is not None:
        regimes[CLUTCH] = locked
        outputs["clutch_friction_torque"] = tcl
        slip = outputs["engine_speed"] - outputs["clutch_disc_speed"]
        outputs["clutch_slip_speed"] = np.where(locked == 1, 0.0, slip)
        force = np.asarray(run.clamp_force(time), dtype=float) * np.ones(N)
        outputs["clutch_clamp_force"] = force
        outputs["clutch_capacity"] = np.asarray(run.friction.static_capacity(force))
    names = sup_c.state_names
    for el in structures.elements:
        q = X[names.index(el.state)]
        if isinstance(el, LashElement):
            regimes[el.label] = el.contact(q)
        else:
            regimes[el.label] = damper_spring_stage(q, el.params)
    energy = EnergyBalance(
        time=time,
        input_work={g: W[i] for i, g in enumerate(run.inputs)},
        dissipated={g: W[len(run.inputs) + i] for i, g in enumerate(run.losses)},
        stored=stored,
        switch_losses=loss,
    )
    signals.update(_RECORDED)
    return NonlinearResult(
        time=time,
        states=X,
        state_names=list(names),
        outputs=outputs,
        signals={n: signals[n] for n in outputs},
        model=structures.name,
        maneuver=maneuver,
        event_time=maneuver.event_time,
        info=info,
        driveline=driveline,
        events=events,
        energy=energy,
        regimes=regimes,
    )
