"""Time simulation of a driveline model through a manoeuvre (section 6.5).

The integration restarts at every input breakpoint (the tip-in step, the end of
a pulse, the corners of a throttle table): stepping across a torque jump in one
go costs the integrator its error control right where the response starts.  A
linear model runs in the restart loop of every time response
(:class:`drivetrain.simulation.driver.RestartLoop`) as a model without regimes.

The default solver, ``Scipy("auto")`` (:mod:`drivetrain.simulation.solvers`), is
LSODA, unless the model is stiff over the run: then Radau IIA with the model's
Jacobian.  A very stiff clutch or shaft (``clutch.stiffness = 1e9``) adds a lightly
damped mode far up the imaginary axis, where LSODA's BDF is not stable at large
steps and its Adams method must follow every oscillation: LSODA then takes over
300 s for a 5 s tip-in, Radau (A-stable) about 3000 steps, some 10 s.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from drivetrain.engine import EngineTorqueMap
from drivetrain.errors import ParameterError, SimulationError
from drivetrain.memory import check_memory, grid_samples, output_times
from drivetrain.simulation.driver import RestartLoop, StepLimit, StepWatch
from drivetrain.simulation.excursions import check_start_in_map, map_excursions
from drivetrain.simulation.maneuvers import Maneuver, TipIn
from drivetrain.simulation.result import TimeResult
from drivetrain.simulation.segments import segment_matrix, steady_segments
from drivetrain.simulation.solvers import Solver, solver_of

__all__ = [
    "simulate",
    "model_for_run",
    "check_steady_start",
    "stiffness_index",
    "STIFF_INDEX",
]

#: Stiffness index rho * t_end above which ``Scipy("auto")`` takes
#: Radau instead of LSODA (rho: spectral radius of the state matrix at the initial
#: state [1/s]).  Above it the fastest mode turns through more than 3000 cycles
#: (2e4 / 2 pi) over the run; the chapter's models stay below 1.2e4 (the full model,
#: rho = 1950 1/s, over 6 s), so their results are LSODA's.
STIFF_INDEX = 2.0e4


def _positive(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r} must be a finite number")
    if value <= 0:
        raise ParameterError(f"{name} = {value!r} must be > 0")
    return float(value)


def stiffness_index(model, x, engine_torque: float, t_span: float) -> float:
    """Stiffness index rho * t_span of a model at a state, as method ``"auto"`` uses it.

    Parameters
    ----------
    model : DrivelineModel or NumericModel
    x : array_like
        State.
    engine_torque : float
        Engine torque [N m] held while the state matrix is taken.
    t_span : float
        Length of the run [s].

    Returns
    -------
    float
        rho * t_span [-], rho the spectral radius of the state matrix A = df/dx [1/s].

    Notes
    -----
    An explicit method (and LSODA's Adams method) needs steps h with roughly
    rho h < 3 for stability alone, so rho * t_span / 3 steps at least; an implicit
    A-stable method's step is set by accuracy only.
    """
    num = _numeric(model)
    p = num._steady_parameters(engine_torque)
    a = num.system.jac(0.0, [float(v) for v in x], p, num.system.derived(p))
    return float(np.max(np.abs(np.linalg.eigvals(a)))) * float(t_span)


def model_for_run(model, maneuver: Maneuver, controller=None):
    """The model a run of `maneuver` with `controller` integrates: `model` itself, or
    with the regimes the run needs, a clutch that can slip for a manoeuvre that needs
    one (a launch) and the regime-switching loop for an engine-torque controller
    (:func:`drivetrain.nonlinear.regimes.regime_model`; a custom driveline is refused)."""
    if not (maneuver.needs_clutch_slip or controller is not None):
        return model
    from drivetrain.nonlinear.regimes import regime_model

    need = (f"the {maneuver.name} manoeuvre needs a clutch that can slip"
            if maneuver.needs_clutch_slip else "an engine-torque controller needs regimes")
    return regime_model(model, clutch_slip=maneuver.needs_clutch_slip, why=need)


def _numeric(model):
    """The numeric system of a model (a NumericModel is its own)."""
    return getattr(model, "numeric", model)


class _Linear:
    """A model without regimes, as :class:`~drivetrain.simulation.driver.RestartLoop`
    integrates it: the numeric system in each segment, no events."""

    switch_loss = 0.0

    def __init__(self, num, steady_torque: float, implicit: bool):
        self.system = num.system
        self.num = num
        self.te0 = steady_torque
        self.implicit = implicit
        self._pq: dict[int, tuple] = {}

    def parameters(self, seg):
        """(p, q) of a segment (the segment is kept with them: its id stays valid)."""
        hit = self._pq.get(id(seg))
        if hit is None or hit[0] is not seg:
            p = self.num.segment_parameters(seg, self.te0)
            hit = (seg, p, self.system.derived(p))
            self._pq[id(seg)] = hit
        return hit[1], hit[2]

    def rhs(self, regime, seg):
        system = self.system
        p, q = self.parameters(seg)

        def f(t, y):
            try:
                return system.rhs(t, y.tolist(), p, q)
            except (ValueError, TypeError, ZeroDivisionError, OverflowError):
                # A trial stage outside the engine map's domain (a negative speed: a
                # complex power or a math domain error in plain Python; e.g.
                # an explicit method overshooting on a stiff model): NaN makes the step
                # control reject the step instead of ending the run.
                return [math.nan] * len(y)

        return f

    def events(self, regime, seg, t, y, f, fired):
        return [], []

    def options(self, regime, seg) -> dict:
        if not self.implicit:
            return {}
        system = self.system
        p, q = self.parameters(seg)
        return {"jac": lambda t, y: system.jac(t, y.tolist(), p, q)}


def simulate(
    model,
    maneuver: Maneuver | None = None,
    *,
    solver: Solver | str = "auto",
    v0: float = 5.0,
    t_end: float = 5.0,
    dt: float = 1e-3,
    rtol: float | None = None,
    atol: float | None = None,
    initial_state=None,
    max_steps: int = 200_000,
    progress: Callable[[float], None] | None = None,
    controller=None,
    engine_torque: float | None = None,
    max_events: int = 5000,
) -> TimeResult:
    """Simulate a manoeuvre from steady motion.

    The one entry point for every model and every solver. A model with regimes (lash,
    a slipping clutch: :func:`drivetrain.models.build_model` with elements) runs with
    regime switching in the restart loop, every other on the model's numeric system
    in the same loop or in a compiled kernel. What the run needs is decided here: a
    manoeuvre that needs a slipping clutch (a launch) runs the model with the clutch
    faces of :class:`~drivetrain.components.clutch_friction.ClutchFrictionParameters`,
    and a controller runs it with regime switching.

    Parameters
    ----------
    model : Model
        The driveline (:class:`drivetrain.models.Model`: see
        :func:`drivetrain.models.build_model`), with regimes or without.
    maneuver : Maneuver, optional
        Default :class:`TipIn` at 100 % throttle at 1 s. A
        :class:`~drivetrain.simulation.Launch` starts from rest with the clutch open.
    solver : Solver or str
        The integrator (:mod:`drivetrain.simulation.solvers`): ``Scipy(method)``
        (default ``"auto"``: LSODA, or Radau with the model's Jacobian where
        :func:`stiffness_index` exceeds :data:`STIFF_INDEX`), or a compiled kernel,
        ``Dopri5()``, ``Rosenbrock()`` (RODAS4, stiff) or ``Auto()``; or a name of one
        (:func:`~drivetrain.simulation.solvers.solver_of`). A model with regimes runs
        with Scipy's LSODA (``"auto"``), Radau or BDF, or with a compiled kernel per
        clutch phase, its regime events located in the kernel's step loop
        (:mod:`drivetrain.compiled.events`).
    v0 : float
        Initial vehicle speed [m/s]; the initial state is the steady state there (not
        used by a launch, which starts from rest).
    t_end : float
        End time [s].
    dt : float
        Output interval [s] (1 ms by default).
    rtol, atol : float, optional
        Integrator tolerances; default 1e-8 and 1e-10, for a model with regimes 1e-9
        and 1e-9 (they bound its energy-balance error).
    initial_state : array_like, optional
        States at t = 0 instead of the steady state (the steady torque is still the
        one of ``v0`` before the event); for a model with regimes, the states of its
        first clutch phase.
    max_steps : int
        Largest number of integrator steps of the whole run (accepted steps with
        scipy, accepted and rejected with a compiled kernel); a model without regimes.
    progress : callable, optional
        Scipy, model without regimes: called with the time reached [s] after every
        step.
    controller : AntiJerkController, optional
        Engine-torque control between the driver's demand and the engine.
    engine_torque : float, optional
        A constant torque demand [N m] instead of the manoeuvre's torque law (the
        manoeuvre still sets the breakpoints and, for a launch, the pedal); the result
        then has no engine-map excursions and no rigid-body reference.
    max_events : int
        Model with regimes: the most regime changes (lash chatter) before the run is
        abandoned.

    Returns
    -------
    TimeResult
        ``info["method"]`` is the method that ran and ``info["solver"]`` the solver (a
        ``NonlinearResult``, with its events and energy balance, for a model with
        regimes).

    Raises
    ------
    ParameterError
        For a bad option, naming it and what is allowed.
    MemoryLimitError
        Before integrating, if the response would not fit the memory limit
        (:mod:`drivetrain.memory`).
    SimulationError
        If the integration fails or takes more than `max_steps` steps (the message
        gives the time reached and the state there).
    """
    maneuver = maneuver or TipIn()
    solver = solver_of(solver)
    model = model_for_run(model, maneuver, controller)
    regimes = model.regimes is not None
    # a model with regimes: its tolerances bound the energy-balance error
    default_rtol, default_atol = (1e-9, 1e-9) if regimes else (1e-8, 1e-10)
    t_end = _positive("t_end", t_end)
    dt = _positive("dt", dt)
    rtol = _positive("rtol", default_rtol if rtol is None else rtol)
    atol = _positive("atol", default_atol if atol is None else atol)
    if dt > t_end:
        raise ParameterError(f"dt = {dt} s must not exceed t_end = {t_end} s")
    if regimes:
        solver.check_regimes(model, controller)
        if (isinstance(max_events, bool) or not isinstance(max_events, int | np.integer)
                or max_events < 1):
            raise ParameterError(f"max_events = {max_events!r} must be an integer >= 1")
        from drivetrain.nonlinear.simulate import simulate_regimes

        scipy_auto = solver.name == "auto" and not solver.compiled
        result = simulate_regimes(
            model, maneuver, v0=v0, t_end=t_end, dt=dt, rtol=rtol, atol=atol,
            method="LSODA" if scipy_auto else solver.name,
            controller=controller, engine_torque=engine_torque,
            initial_state=initial_state, max_step=getattr(solver, "max_step", math.inf),
            max_events=max_events, compiled=solver.compiled, max_steps=max_steps,
        )
        result.info["solver"] = solver
        return result
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) or max_steps < 1:
        raise ParameterError(f"max_steps = {max_steps!r} must be an integer >= 1")
    segments = maneuver.segments(t_end)
    if engine_torque is not None:
        segments = steady_segments(segments, engine_torque)
    if isinstance(v0, bool) or not isinstance(v0, int | float) or not math.isfinite(v0) or v0 < 0:
        raise ParameterError(
            f"v0 = {v0!r} m/s is not allowed; the initial speed must be a finite number >= 0 "
            "(the engine map is defined for forward driving)"
        )
    n_samples = grid_samples(t_end, dt)
    num = _numeric(model)
    n_signals = 1 + num.n_states + len(num.output_names)  # time, states, outputs
    check_memory(
        8.0 * n_samples * n_signals,
        f"the time response ({n_samples:,} samples x {n_signals} signals x 8 bytes)",
    )
    steady = num.steady_state(v0)
    engine_map = num.engine_map
    if initial_state is None:
        check_steady_start(num, steady, engine_map, v0)
    x = steady.state_vector if initial_state is None else np.asarray(initial_state, float)
    if x.shape != (num.n_states,):
        raise ParameterError(
            f"initial_state has shape {x.shape}; the model has {num.n_states} states "
            f"({', '.join(num.state_names)})"
        )
    te0 = steady.engine_torque if engine_torque is None else float(engine_torque)
    if solver.compiled:
        time, X, outputs, info = _run_compiled(model, segments, te0, x, t_end, dt, rtol, atol,
                                               solver.name, max_steps)
    else:
        time, X, outputs, info = _run_scipy(num, segments, te0, x, t_end, dt, rtol, atol,
                                            solver, max_steps, progress)
    prescribed = engine_torque is not None
    return TimeResult(
        time=time,
        states=X,
        state_names=list(num.state_names),
        outputs=outputs,
        signals={n: num.signals[n] for n in outputs},
        model=num.name,
        maneuver=maneuver,
        event_time=maneuver.event_time,
        # a torque law of the caller's own has no rigid-body counterpart to measure
        # against, and does not use the map
        driveline=None if prescribed else model,
        map_excursions=[] if prescribed else map_excursions(
            time, outputs["engine_speed"], segments, engine_map.speed_range
        ),
        info={
            "steady_state": steady,
            **info,
            "solver": solver,
            "rtol": rtol,
            "atol": atol,
            "v0": v0,
        },
    )


def _run_scipy(num, segments, te0, x, t_end, dt, rtol, atol, solver, max_steps, progress):
    """Time, states, outputs and info of a run in the restart loop."""
    system = num.system
    method = solver.method
    index = None
    if method == "auto":
        index = stiffness_index(num, x, te0, t_end)
        method = "Radau" if index > STIFF_INDEX else "LSODA"
    implicit = method in ("Radau", "BDF")
    time = output_times(t_end, dt)
    X = np.empty((len(x), len(time)))
    Y = np.empty((len(time), len(system.output_names)))
    watch = StepWatch(int(max_steps), progress)
    linear = _Linear(num, te0, implicit)
    loop = RestartLoop(linear, method, rtol, atol, watch=watch, max_step=solver.max_step)
    try:
        for seg in segments:
            _, x = loop.segment(seg, None, x)
    except StepLimit:
        state = ", ".join(
            f"{n} = {v:.6g}" for n, v in zip(num.state_names, watch.y, strict=True)
        )
        raise SimulationError(
            f"{method} stopped after max_steps = {max_steps} steps at t = {watch.t:.6g} s "
            f"of {t_end:g} s ({state}); the model may be stiff: try solver=Scipy('Radau'), "
            "or raise max_steps"
        ) from None
    for piece, idx in loop.sample(time):
        p, q = linear.parameters(piece.segment)
        Xs = piece.sol(time[idx])
        X[:, idx] = Xs
        Y[idx] = system.outputs(time[idx], Xs, p, q)
    outputs = {n: Y[:, i].copy() for i, n in enumerate(system.output_names)}
    info = {"steps": loop.steps, "method": method, "stiffness_index": index}
    return time, X, outputs, info


def check_steady_start(model, steady, engine_map: EngineTorqueMap, v0: float) -> None:
    """ParameterError if the steady state at ``v0`` puts the engine outside its map.

    No engine runs steadily above its top speed or below its lowest mapped speed (at
    standstill the engine would stand still too: a start from rest is a launch).
    """
    omega = float(steady.outputs["engine_speed"])
    low, high = engine_map.speed_range
    if low <= omega <= high:
        return
    per_v = float(model.steady_state(1.0).outputs["engine_speed"])
    check_start_in_map(omega, engine_map.speed_range, v0=v0, gear=model.gear, speed_per_v=per_v)


def _run_compiled(model, segments, te0, x0, t_end, dt, rtol, atol, method, max_steps):
    """Time, states, outputs and info of a run in the compiled kernel of the model's
    structure, as one variant of its batch kernel: the machine code its sweeps run."""
    try:
        from drivetrain.sweep.kernel import model_kernel
    except ImportError as exc:  # pragma: no cover - numba is in the fast extra
        raise SimulationError(
            "the compiled solvers need numba: pip install 'drivetrain[fast]'"
        ) from exc
    kernel = model_kernel(model)
    system = kernel.system
    base = kernel.batch.parameter_matrix({})[:1]
    P = segment_matrix(base, segments, te0, model.vehicle.engine.braking_coefficient)
    t_breaks = np.array([s.t_start for s in segments] + [segments[-1].t_end])
    time = output_times(t_end, dt, t_breaks[-1])
    res = system.simulate_batch(
        x0[None, :], P, t_breaks, time, rtol=rtol, atol=atol, method=method,
        max_steps=max_steps, full=True, return_states=True, num_threads=1,
    )
    if res.status[0] != 0:
        raise system.failure(res, 0, t_breaks)
    outputs = {n: res.Y[0, :, i].copy() for i, n in enumerate(res.output_names)
               if n in model.signals}
    return time, res.X[0].T.copy(), outputs, {"method": method, "steps": int(res.n_steps[0])}
