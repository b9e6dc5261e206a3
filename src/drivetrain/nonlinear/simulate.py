"""Event-driven time simulation of models with lash, clutch stick-slip and pulsation.

The integration restarts wherever a law changes its smooth piece:

* at every input breakpoint of the manoeuvre and of the clutch pedal;
* where lash closes or opens and where a damper spring enters another stage
  (terminal events on the spring's state, so the step control never straddles a kink);
* at clutch lock-up, when the slip speed reaches zero and the static capacity can
  hold the torque the locked faces would transmit; and at break-away, when that
  torque reaches the static capacity. The model then changes structure (slipping:
  friction torque as a source on both sides; locked: the two sides joined, the disc
  inertia merged into the engine's) and the state is mapped by momentum conservation
  (:meth:`NonlinearModel.map_state`).

The loop itself is the one every time response runs in
(:class:`drivetrain.simulation.driver.RestartLoop`); this module gives it the model's
events and regime changes.

There is no regularisation of the dry friction unless the model asks for the tanh
law (``ClutchFrictionParameters.smoothing_speed``). The engine, damper and friction
powers are integrated as quadrature states beside the model's, so that the energy
balance of the run is exact to the integrator's tolerance
(:class:`~drivetrain.nonlinear.energy.EnergyBalance`).
"""

from __future__ import annotations

import math

import numpy as np

from drivetrain.components.clutch_friction import ClutchPhase
from drivetrain.engine import EngineTorqueMap
from drivetrain.errors import ParameterError, SimulationError
from drivetrain.memory import check_memory, grid_samples, output_times
from drivetrain.nonlinear.integrand import (
    Integrand,
    crossing_event,
    event_functions,
    on_boundary,
    set_directions,
    split_segments,
)
from drivetrain.nonlinear.model import CLUTCH, NonlinearModel
from drivetrain.nonlinear.recording import record
from drivetrain.nonlinear.result import NonlinearResult, RegimeEvent
from drivetrain.simulation.driver import Piece, RestartLoop
from drivetrain.simulation.excursions import map_excursions
from drivetrain.simulation.maneuvers import Launch, Maneuver
from drivetrain.simulation.segments import steady_segments
from drivetrain.simulation.simulate import check_steady_start

__all__ = ["simulate_regimes"]


def idle_torque(model: NonlinearModel, x0) -> float:
    """Engine torque that holds the engine's speed with the clutch open [N m]."""
    c = model.compiled(ClutchPhase.SLIPPING)
    names, _, rows = c.flow_matrix
    row = rows[names.index("engine.inertia")]
    a0 = row @ np.asarray(c.rhs(x0, (0.0, 0.0)))
    a1 = row @ np.asarray(c.rhs(x0, (1.0, 0.0)))
    return float(-a0 / (a1 - a0))


class _Regimes:
    """A non-linear model as the restart loop integrates it: its phases, events and
    regime changes (the regime of a piece is ``(phase, slip sign)``)."""

    def __init__(self, run: Integrand, method: str, max_events: int):
        self.run = run
        self.model = run.model
        self.method = method
        self.max_events = max_events
        self.events_seen: list[RegimeEvent] = []
        self.switch_loss = 0.0

    def rhs(self, regime, seg):
        return self.run.rhs(*regime, seg)

    def events(self, regime, seg, t, y, f, fired):
        evs, info = event_functions(self.run, *regime, seg)
        set_directions(evs, info, t, y, f, fired)
        self._watched = (evs, info)
        return evs, info

    def options(self, regime, seg) -> dict:
        if self.method not in ("Radau", "BDF"):
            return {}
        # the quadrature states feed nothing back: their Jacobian columns are zero
        nx = self.run.system(regime[0]).n + self.run.nc
        sparsity = np.zeros((nx + self.run.n_w, nx + self.run.n_w))
        sparsity[:, :nx] = 1.0
        return {"jac_sparsity": sparsity}

    def change(self, g, info, k, fired, seg, t, regime, y):
        """Record an event and return the regime and vector to go on with."""
        phase, sign = regime
        kind, el, extra = info
        model, run = self.model, self.run
        n = run.system(phase).n
        x, cs, w = y[:n], y[n : n + run.nc], y[n + run.nc :]
        if kind == "element":
            fired[k] = g.direction
            self.events_seen.append(crossing_event(t, el, extra, g.direction))
            self._simultaneous(k, fired, seg, t, regime, y)
        elif kind == "stick":
            xl = model.map_state(x, phase, ClutchPhase.LOCKED)
            tl = run.locked_torque(seg, t, np.concatenate([xl, cs]))
            if abs(tl) <= run.static_capacity(t):
                locked = run.system(ClutchPhase.LOCKED)
                self.switch_loss += run.system(phase).stored(x) - locked.stored(xl)
                self.events_seen.append(RegimeEvent(t, CLUTCH, "slipping", "locked"))
                phase, y = ClutchPhase.LOCKED, np.concatenate([xl, cs, w])
            else:
                # the faces cannot hold it: slip goes on in the direction of that torque
                self.events_seen.append(RegimeEvent(t, CLUTCH, "slipping", "slipping"))
                sign = float(np.sign(tl)) or -sign
        else:
            tl = run.locked_torque(seg, t, np.concatenate([x, cs]))
            xs = model.map_state(x, phase, ClutchPhase.SLIPPING)
            self.events_seen.append(RegimeEvent(t, CLUTCH, "locked", "slipping"))
            phase, sign = ClutchPhase.SLIPPING, float(np.sign(tl)) or extra
            y = np.concatenate([xs, cs, w])
        if len(self.events_seen) > self.max_events:
            raise SimulationError(
                f"more than max_events = {self.max_events} regime changes by t = {t:.6g} s "
                "(lash chatter?); raise max_events or add contact damping"
            )
        return (phase, sign), y

    def _simultaneous(self, k, fired, seg, t, regime, y) -> None:
        """Record the other elements on a boundary at the event that just fired (the two
        sides of a symmetric axle close together), in the direction they move, and
        watch each the other way from now on (as the fired one)."""
        _, info = self._watched
        f = None
        for i, (kind, el, beta) in enumerate(info):
            if i == k or kind != "element":
                continue
            j = self.run.system(regime[0]).state_names.index(el.state)
            if not on_boundary(y[j] - beta, beta):
                continue
            if f is None:
                f = np.asarray(self.rhs(regime, seg)(t, y))
            if f[j] == 0.0:
                continue
            fired[i] = 1.0 if f[j] > 0 else -1.0
            self.events_seen.append(crossing_event(t, el, beta, fired[i]))


class _GridSolution:
    """The states of a compiled run at its output grid, as a piece's dense output is
    sampled there (:meth:`RestartLoop.sample` asks for grid times only)."""

    def __init__(self, time: np.ndarray, X: np.ndarray):
        self.time = time
        self.X = X

    def __call__(self, t):
        return self.X[np.searchsorted(self.time, t)].T


def _compiled_run(run: Integrand, segments, y0, time, rtol, atol, method, max_steps,
                  max_events):
    """The run in the model's compiled kernel with its regime events located in the
    step loop (:mod:`drivetrain.compiled.events`): (the loop's pieces, one per
    segment, sampled at the grid; the events).

    Each lash and spring-stage boundary is an event on its state, watched first in the
    direction the scipy loop watches it (:func:`set_directions`).
    """
    phase = ClutchPhase.LOCKED
    c = run.system(phase)
    P = np.array([run.parameters(phase, seg)[0] for seg in segments])
    tb = np.array([s.t_start for s in segments] + [segments[-1].t_end])
    # the element events and their first directions, as the scipy loop watches them
    evs, info = event_functions(run, phase, 1.0, segments[0])
    set_directions(evs, info, tb[0], np.asarray(y0), run.rhs(phase, 1.0, segments[0]), {})
    table = [(c.state_names.index(el.state), beta, g.direction)
             for g, (_, el, beta) in zip(evs, info, strict=True)]
    out = run.model.kernel().simulate_events(
        y0, P, tb, time, table, rtol=rtol, atol=atol, method=method, max_steps=max_steps,
        max_events=max_events,
    )
    X, record_, steps = out.X, out.record, out.steps
    events = [crossing_event(float(t_e), info[int(e)][1], info[int(e)][2], d)
              for t_e, e, d in record_]
    loop = RestartLoop(None, method, rtol, atol)
    sol = _GridSolution(time, X)
    loop.pieces = [Piece(seg.t_start, seg.t_end, sol, (phase, 1.0), seg) for seg in segments]
    loop.steps = steps
    return loop, events


def simulate_regimes(
    model: NonlinearModel,
    maneuver: Maneuver,
    *,
    v0: float,
    t_end: float,
    dt: float,
    rtol: float,
    atol: float,
    method: str,
    controller=None,
    engine_torque: float | None = None,
    initial_state=None,
    max_step: float = math.inf,
    max_events: int = 5000,
    compiled: bool = False,
    max_steps: int = 200_000,
) -> NonlinearResult:
    """Simulate a manoeuvre of a model with regimes (for
    :func:`drivetrain.simulation.simulate`, which documents and checks the arguments;
    `method` is one of scipy's LSODA, Radau or BDF, or with `compiled` a compiled
    method, for a model without clutch friction and controller: :func:`_compiled_run`).

    Returns
    -------
    NonlinearResult
        Outputs, ``events``, ``energy`` balance, ``regimes`` and driveability
        ``metrics``.
    """
    launch = isinstance(maneuver, Launch)  # the model has clutch friction then (simulate)
    segments = maneuver.segments(t_end)
    if engine_torque is not None:
        segments = steady_segments(segments, engine_torque)
    engine_map = EngineTorqueMap.from_vehicle(model.vehicle)
    n_samples = grid_samples(t_end, dt)
    sup = model.compiled(model.superset_phase)
    # time, states, outputs, and about a dozen torques, energies and regime flags
    n_signals = 1 + sup.n + len(sup.output_names) + 12
    check_memory(
        8.0 * n_samples * n_signals,
        f"the time response ({n_samples:,} samples x {n_signals} signals x 8 bytes)",
    )
    steady = None
    if launch:
        phase = ClutchPhase.SLIPPING
        x0 = model.standstill_state(maneuver.idle_speed)
        te0 = idle_torque(model, x0)
        segments = split_segments(segments, maneuver.clutch_breakpoints)
    else:
        steady = model.steady_state(v0)
        if initial_state is None:
            check_steady_start(model, steady, engine_map, v0)
        phase = model.phases[0]
        x0, te0 = steady.state_vector, steady.engine_torque
    if initial_state is not None:
        names = model.compiled(phase).state_names
        x0 = np.asarray(initial_state, dtype=float)
        if x0.shape != (len(names),):
            raise ParameterError(
                f"initial_state has shape {x0.shape}; the {phase.value} phase has "
                f"{len(names)} states ({', '.join(names)})"
            )
    run = Integrand(model, maneuver, controller, te0 if engine_torque is None else engine_torque)
    c0 = controller.initial_state(te0) if controller is not None else np.zeros(0)
    sign = 1.0
    if phase is ClutchPhase.LOCKED and model.exact_stick_slip:
        tl = run.locked_torque(segments[0], 0.0, np.concatenate([x0, c0]))
        if abs(tl) > run.static_capacity(0.0):  # above the capacity from the start
            x0 = model.map_state(x0, phase, ClutchPhase.SLIPPING)
            phase, sign = ClutchPhase.SLIPPING, float(np.sign(tl))
    y = np.concatenate([x0, c0, np.zeros(run.n_w)])
    time = output_times(t_end, dt)
    if compiled:
        loop, events_seen = _compiled_run(run, segments, y, time, rtol, atol, method,
                                          max_steps, max_events)
        switch_loss = 0.0
    else:
        regimes = _Regimes(run, method, max_events)
        loop = RestartLoop(regimes, method, rtol, atol, max_step=max_step)
        regime = (phase, sign)
        for seg in segments:
            regime, y = loop.segment(seg, regime, y)
        events_seen, switch_loss = regimes.events_seen, regimes.switch_loss
    info = {
        "method": method,
        "rtol": rtol,
        "atol": atol,
        "steps": loop.steps,
        "pieces": len(loop.pieces),
        "steady_state": steady,
        "v0": v0,
        "controller": controller,
        "steady_torque": te0,
        "switch_loss": switch_loss,
    }
    # a torque law of the caller's own has no rigid-body counterpart to measure against
    driveline = model if engine_torque is None else None
    result = record(run, loop, events_seen, time, maneuver, info, driveline)
    if engine_torque is None:  # a prescribed torque does not use the map
        result.map_excursions = map_excursions(
            time, result.outputs["engine_speed"], maneuver.segments(t_end),
            engine_map.speed_range,
        )
    return result
