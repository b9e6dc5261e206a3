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
  (:meth:`Regimes.map_state <drivetrain.nonlinear.Regimes.map_state>`).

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
from drivetrain.nonlinear.recording import record
from drivetrain.nonlinear.regimes import CLUTCH, Regimes
from drivetrain.nonlinear.result import NonlinearResult, RegimeEvent
from drivetrain.simulation.driver import Piece, RestartLoop
from drivetrain.simulation.excursions import map_excursions
from drivetrain.simulation.maneuvers import Launch, Maneuver
from drivetrain.simulation.segments import steady_segments
from drivetrain.simulation.simulate import check_steady_start

__all__ = ["simulate_regimes", "history_signals"]


def history_signals(regimes: Regimes) -> int:
    """Signals of a recorded run of a model with `regimes`, time not counted (for the
    memory a run or a sweep's kept histories take): the states and outputs of the phase
    with the most states, and about a dozen torques, energies and regime flags."""
    sup = regimes.compiled(regimes.superset_phase)
    return sup.n + len(sup.output_names) + 12


def idle_torque(regimes: Regimes, x0) -> float:
    """Engine torque that holds the engine's speed with the clutch open [N m]."""
    c = regimes.compiled(ClutchPhase.SLIPPING)
    names, _, rows = c.flow_matrix
    row = rows[names.index("engine.inertia")]
    a0 = row @ np.asarray(c.rhs(x0, (0.0, 0.0)))
    a1 = row @ np.asarray(c.rhs(x0, (1.0, 0.0)))
    return float(-a0 / (a1 - a0))


def _check_events(n: int, max_events: int, t: float) -> None:
    """SimulationError where a run has recorded more than `max_events` regime changes
    (`n`) by time `t` [s]."""
    if n > max_events:
        raise SimulationError(
            f"more than max_events = {max_events} regime changes by t = {t:.6g} s "
            "(lash or clutch chatter?); raise max_events or add contact damping"
        )


def clutch_change(run: Integrand, kind: str, extra, seg, t: float, phase: ClutchPhase,
                  sign: float, x, cs):
    """The clutch's regime change at its event (`kind` ``"stick"``: the slip speed
    reached zero; ``"slip"``: the locked torque reached the capacity): (phase, slip
    sign, states of that phase, energy lost by the change of structure [J], the
    event).

    At a stick the faces lock if the capacity holds the torque the locked faces would
    transmit; else slip goes on in the direction of that torque.
    """
    regimes = run.regimes
    if kind == "stick":
        xl = regimes.map_state(x, phase, ClutchPhase.LOCKED)
        tl = run.locked_torque(seg, t, np.concatenate([xl, cs]))
        if abs(tl) <= run.static_capacity(t):
            loss = run.system(phase).stored(x) - run.system(ClutchPhase.LOCKED).stored(xl)
            return (ClutchPhase.LOCKED, sign, xl, loss,
                    RegimeEvent(t, CLUTCH, "slipping", "locked"))
        return (phase, float(np.sign(tl)) or -sign, x, 0.0,
                RegimeEvent(t, CLUTCH, "slipping", "slipping"))
    tl = run.locked_torque(seg, t, np.concatenate([x, cs]))
    xs = regimes.map_state(x, phase, ClutchPhase.SLIPPING)
    return (ClutchPhase.SLIPPING, float(np.sign(tl)) or extra, xs, 0.0,
            RegimeEvent(t, CLUTCH, "locked", "slipping"))


class _Regimes:
    """A model with regimes as the restart loop integrates it: its phases, events and
    regime changes (the regime of a piece is ``(phase, slip sign)``)."""

    def __init__(self, run: Integrand, method: str, max_events: int):
        self.run = run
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
        run = self.run
        n = run.system(phase).n
        x, cs, w = y[:n], y[n : n + run.nc], y[n + run.nc :]
        if kind == "element":
            fired[k] = g.direction
            self.events_seen.append(crossing_event(t, el, extra, g.direction))
            self._simultaneous(k, fired, seg, t, regime, y)
        else:
            phase, sign, x, loss, event = clutch_change(run, kind, extra, seg, t, phase, sign,
                                                        x, cs)
            self.switch_loss += loss
            self.events_seen.append(event)
            y = np.concatenate([x, cs, w])
        _check_events(len(self.events_seen), self.max_events, t)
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


class _CompiledPieces:
    """The pieces of a compiled run, as the recording samples them
    (:meth:`RestartLoop.sample`): each with the grid points its kernel call wrote."""

    def __init__(self):
        self.pieces: list[Piece] = []
        self.steps = 0
        self._indices: list[np.ndarray] = []

    def add(self, piece: Piece, indices: np.ndarray) -> None:
        self.pieces.append(piece)
        self._indices.append(indices)

    def sample(self, time: np.ndarray):
        return [(p, idx) for p, idx in zip(self.pieces, self._indices, strict=True)
                if idx.size]


class _GridSolution:
    """The states of a kernel call at its grid points, as a piece's dense output is
    sampled there (the recording asks for those times only), and the outputs the
    kernel evaluated there, by name (the recording takes them instead of evaluating
    them again)."""

    def __init__(self, time: np.ndarray, X: np.ndarray, Y: np.ndarray, names):
        self.time = time
        self.X = X
        self.Y = Y
        self.names = names

    def __call__(self, t):
        return self.X[np.searchsorted(self.time, t)].T

    def outputs(self, t) -> dict[str, np.ndarray]:
        rows = self.Y[np.searchsorted(self.time, t)]
        return {n: rows[:, i] for i, n in enumerate(self.names)}


def _event_table(run: Integrand, phase: ClutchPhase, sign: float, seg, t: float, y):
    """(the event table of a kernel call from (t, y), the description of each row:
    :func:`event_functions`')."""
    evs, info = event_functions(run, phase, sign, seg)
    set_directions(evs, info, t, y, run.rhs(phase, sign, seg), {})
    names = run.system(phase).state_names
    # the clutch's rows watch the quantities of nonlinear.numeric.phase_kernel
    table = []
    for g, (kind, el, extra) in zip(evs, info, strict=True):
        if kind == "element":
            table.append((0, names.index(el.state), extra, g.direction, 0))
        elif kind == "stick":  # sign * slip falls through zero
            table.append((1, 0, 0.0, -sign, 1))
        else:  # torque - capacity rises through zero, or torque + capacity falls
            table.append((1, 1 if extra > 0 else 2, 0.0, extra, 1))
    return table, info


def _compiled_run(run: Integrand, segments, y0, time, phase, sign, rtol, atol, method,
                  max_steps, max_events):
    """The run in the compiled kernels of the model's phases with its regime events
    located in the step loop (:mod:`drivetrain.compiled.events`): (the pieces, the
    events, the structure-change loss [J]).

    Lash and spring-stage boundaries are events on a state that restart the segment
    in the kernel. The clutch's stick and break-away are events that stop it: the
    state is mapped to the other structure (:func:`clutch_change`) and the run goes on
    in that phase's kernel.
    """
    regimes = run.regimes
    loop = _CompiledPieces()
    events: list[RegimeEvent] = []
    loss, t, y, s0, k = 0.0, segments[0].t_start, np.asarray(y0, dtype=float), 0, 0
    while True:
        segs = segments[s0:]
        table, info = _event_table(run, phase, sign, segs[0], t, y)
        kernel = regimes.kernel(phase, run.control)
        out = kernel.simulate_events(
            y, [run.kernel_parameters(phase, sign, seg) for seg in segs],
            [t] + [seg.t_end for seg in segs], time[k:], table, rtol=rtol, atol=atol,
            method=method, max_steps=max(max_steps - loop.steps, 1),
            max_events=max(max_events - len(events), 1),
        )
        loop.steps += out.steps
        sol = _GridSolution(out.t_out, out.X, out.Y, kernel.output_names)
        idx = k + np.arange(out.t_out.size)
        for i, seg in enumerate(segs[: out.segment + 1]):
            t0, t1 = max(seg.t_start, t), min(seg.t_end, out.t_end)
            last = i == out.segment
            mine = (time[idx] >= seg.t_start) & ((time[idx] < seg.t_end) | last)
            loop.add(Piece(t0, t1, sol, (phase, sign), seg, loss), idx[mine])
        k += out.t_out.size
        stops = [r for r in out.record if info[int(r[1])][0] != "element"]
        events += [crossing_event(float(t_e), info[int(e)][1], info[int(e)][2], d)
                   for t_e, e, d in out.record if info[int(e)][0] == "element"]
        if not out.stopped:
            return loop, events, loss
        s0 += out.segment
        t = out.t_end
        kind, _, extra = info[int(stops[-1][1])]
        n = run.system(phase).n
        x, rest = out.x_end[:n], out.x_end[n:]
        cs, w = rest[: run.nc], rest[run.nc:]
        phase, sign, x, lost, event = clutch_change(run, kind, extra, segments[s0], t, phase,
                                                    sign, x, cs)
        loss += lost
        events.append(event)
        y = np.concatenate([x, cs, w])
        if t >= segments[-1].t_end:
            return loop, events, loss
        _check_events(len(events), max_events, t)


def simulate_regimes(
    model,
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
    method: :func:`_compiled_run`). `model` is a :class:`~drivetrain.models.DrivelineModel`
    with regimes.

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
    regimes = model.regimes
    n_signals = 1 + history_signals(regimes)  # and the time
    check_memory(
        8.0 * n_samples * n_signals,
        f"the time response ({n_samples:,} samples x {n_signals} signals x 8 bytes)",
    )
    steady = None
    if launch:
        phase = ClutchPhase.SLIPPING
        x0 = regimes.standstill_state(maneuver.idle_speed)
        te0 = idle_torque(regimes, x0)
        segments = split_segments(segments, maneuver.clutch_breakpoints)
    else:
        steady = model.steady_state(v0)
        if initial_state is None:
            check_steady_start(model, steady, engine_map, v0)
        phase = regimes.phases[0]
        x0, te0 = steady.state_vector, steady.engine_torque
    if initial_state is not None:
        names = regimes.compiled(phase).state_names
        x0 = np.asarray(initial_state, dtype=float)
        if x0.shape != (len(names),):
            raise ParameterError(
                f"initial_state has shape {x0.shape}; the {phase.value} phase has "
                f"{len(names)} states ({', '.join(names)})"
            )
    run = Integrand(regimes, maneuver, controller,
                    te0 if engine_torque is None else engine_torque)
    c0 = controller.initial_state(te0) if controller is not None else np.zeros(0)
    sign = 1.0
    if phase is ClutchPhase.LOCKED and regimes.exact_stick_slip:
        tl = run.locked_torque(segments[0], 0.0, np.concatenate([x0, c0]))
        if abs(tl) > run.static_capacity(0.0):  # above the capacity from the start
            x0 = regimes.map_state(x0, phase, ClutchPhase.SLIPPING)
            phase, sign = ClutchPhase.SLIPPING, float(np.sign(tl))
    y = np.concatenate([x0, c0, np.zeros(run.n_w)])
    time = output_times(t_end, dt)
    if compiled:
        loop, events_seen, switch_loss = _compiled_run(run, segments, y, time, phase, sign,
                                                       rtol, atol, method, max_steps,
                                                       max_events)
    else:
        switching = _Regimes(run, method, max_events)
        loop = RestartLoop(switching, method, rtol, atol, max_step=max_step)
        regime = (phase, sign)
        for seg in segments:
            regime, y = loop.segment(seg, regime, y)
        events_seen, switch_loss = switching.events_seen, switching.switch_loss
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
