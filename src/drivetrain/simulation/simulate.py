"""Time simulation of a driveline model through a manoeuvre (section 6.5).

The integration restarts at every input breakpoint (the tip-in step, the end of
a pulse, the corners of a throttle table): stepping across a torque jump in one
go costs the integrator its error control right where the response starts.
"""

from __future__ import annotations

import math

import numpy as np

from drivetrain.engine import EngineTorqueMap
from drivetrain.errors import ParameterError, SimulationError
from drivetrain.simulation.maneuvers import Maneuver, Segment, TipIn, TorqueMode
from drivetrain.simulation.result import TimeResult

__all__ = ["simulate", "engine_torque_law", "SCIPY_METHODS", "COMPILED_METHODS", "BACKENDS"]

SCIPY_METHODS = ("LSODA", "Radau", "BDF", "RK45", "DOP853")
COMPILED_METHODS = ("dopri5", "rosenbrock", "auto")
BACKENDS = ("scipy", "compiled")


def _positive(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r} must be a finite number")
    if value <= 0:
        raise ParameterError(f"{name} = {value!r} must be > 0")
    return float(value)


class _TorqueLaw:
    """Engine torque of a segment as a function of time and engine speed [N m]."""

    def __init__(self, model, steady_torque: float):
        self.map = EngineTorqueMap.from_vehicle(model.vehicle)
        self.c_b = model.vehicle.engine.braking_coefficient
        self.te0 = steady_torque

    def __call__(self, seg: Segment, t, omega):
        if seg.mode == TorqueMode.STEADY:
            return np.full(np.shape(omega), self.te0) if np.ndim(omega) else self.te0
        if seg.mode == TorqueMode.BRAKING:
            return -self.c_b * omega
        thr = np.clip(seg.throttle(t), 0.0, 100.0)
        return self.map.torque(omega, thr, extrapolate=True)


def engine_torque_law(model, steady_torque: float) -> _TorqueLaw:
    """The engine-torque law used by :func:`simulate` (map, braking or steady)."""
    return _TorqueLaw(model, steady_torque)


def simulate(
    model,
    maneuver: Maneuver | None = None,
    *,
    v0: float = 5.0,
    t_end: float = 5.0,
    dt: float = 1e-3,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    method: str | None = None,
    initial_state=None,
    backend: str = "scipy",
) -> TimeResult:
    """Simulate a manoeuvre from steady motion.

    Parameters
    ----------
    model : DrivelineModel
        The driveline (see :func:`drivetrain.models.build_model`).
    maneuver : Maneuver, optional
        Default :class:`TipIn` at 100 % throttle at 1 s.
    v0 : float
        Initial vehicle speed [m/s]; the initial state is the steady state there.
    t_end : float
        End time [s].
    dt : float
        Output interval [s] (1 ms by default).
    rtol, atol : float
        Integrator tolerances.
    method : str, optional
        With the scipy backend a ``solve_ivp`` method (default LSODA, which switches
        to a stiff method by itself); with the compiled backend ``dopri5`` (default),
        ``rosenbrock`` (RODAS4, stiff) or ``auto``.
    initial_state : array_like, optional
        States at t = 0 instead of the steady state (the steady torque is still the
        one of ``v0`` before the event).

    Returns
    -------
    TimeResult
    """
    maneuver = maneuver or TipIn()
    t_end = _positive("t_end", t_end)
    dt = _positive("dt", dt)
    rtol, atol = _positive("rtol", rtol), _positive("atol", atol)
    if backend not in BACKENDS:
        raise ParameterError(f"backend = {backend!r}; allowed: {', '.join(BACKENDS)}")
    allowed = SCIPY_METHODS if backend == "scipy" else COMPILED_METHODS
    method = method or allowed[0]
    if method not in allowed:
        raise ParameterError(
            f"method = {method!r} for the {backend} backend; allowed: {', '.join(allowed)}"
        )
    if dt > t_end:
        raise ParameterError(f"dt = {dt} s must not exceed t_end = {t_end} s")
    if maneuver.needs_clutch_slip:
        raise ParameterError(
            f"the {maneuver.name} manoeuvre needs a slipping clutch: simulate it with "
            "drivetrain.nonlinear.simulate_nonlinear (the command line does so by itself)"
        )
    segments = maneuver.segments(t_end)
    if isinstance(v0, bool) or not isinstance(v0, int | float) or not math.isfinite(v0) or v0 < 0:
        raise ParameterError(
            f"v0 = {v0!r} m/s is not allowed; the initial speed must be a finite number >= 0 "
            "(the engine map is defined for forward driving)"
        )
    steady = model.steady_state(v0)
    x = steady.state_vector if initial_state is None else np.asarray(initial_state, float)
    if x.shape != (len(model.states),):
        raise ParameterError(
            f"initial_state has shape {x.shape}; the model has {len(model.states)} states "
            f"({', '.join(model.state_names)})"
        )
    if backend == "compiled":
        return _simulate_compiled(
            model, maneuver, segments, steady, x, t_end, dt, rtol, atol, method, v0
        )
    # imported here: the compiled path and sweeps never need scipy's integrators (nor
    # sympy, which a sweep started from its stored plan does not import at all)
    import sympy as sp
    from scipy.integrate import solve_ivp

    law = _TorqueLaw(model, steady.engine_torque)
    omega_expr = model.numeric_expressions([model.outputs["engine_speed"]])[0]
    omega_fn = sp.lambdify([model.states], omega_expr, "numpy")
    rhs_fn = model._rhs_fn

    n_out = int(round(t_end / dt))
    time = np.arange(n_out + 1) * dt
    X = np.empty((len(x), n_out + 1))
    Te = np.empty(n_out + 1)
    n_steps = 0
    for k, seg in enumerate(segments):
        last = k == len(segments) - 1

        def f(t, y, seg=seg):
            try:
                return rhs_fn(y, law(seg, t, omega_fn(y)))
            except ParameterError:
                # A trial stage outside the engine map (negative speed, e.g. an explicit
                # method overshooting on a stiff model): NaN makes the step control reject
                # the step instead of ending the run with a misleading parameter error.
                return np.full(len(y), np.nan)

        sol = solve_ivp(
            f, (seg.t_start, seg.t_end), x, method=method, rtol=rtol, atol=atol, dense_output=True
        )
        if not sol.success:
            raise SimulationError(
                f"integration failed in [{seg.t_start}, {seg.t_end}] s: {sol.message}"
            )
        n_steps += len(sol.t) - 1
        upper = time <= seg.t_end + 1e-12 if last else time < seg.t_end - 1e-12
        idx = np.nonzero((time >= seg.t_start - 1e-12) & upper)[0]
        if len(idx):
            Xs = sol.sol(time[idx])
            X[:, idx] = Xs
            Te[idx] = law(seg, time[idx], np.asarray(omega_fn(Xs), dtype=float))
        x = sol.y[:, -1]
    outputs = model.evaluate_outputs(X, Te)
    outputs["engine_torque"] = Te
    signals = {n: model.signals[n] for n in outputs}
    return TimeResult(
        time=time,
        states=X,
        state_names=list(model.state_names),
        outputs=outputs,
        signals=signals,
        model=model.name,
        maneuver=maneuver,
        event_time=maneuver.event_time,
        info={
            "steady_state": steady,
            "steps": n_steps,
            "method": method,
            "rtol": rtol,
            "atol": atol,
            "v0": v0,
        },
    )


def _grid(t_end: float, dt: float) -> np.ndarray:
    return np.arange(int(round(t_end / dt)) + 1) * dt


def _simulate_compiled(
    model, maneuver, segments, steady, x0, t_end, dt, rtol, atol, method, v0
) -> TimeResult:
    try:
        from drivetrain.simulation.compiled import compiled_driveline
    except ImportError as exc:  # pragma: no cover - numba is in the fast extra
        raise SimulationError(
            "the compiled backend needs numba: pip install 'drivetrain[fast]'"
        ) from exc
    cd = compiled_driveline(model)
    base = cd.batch.parameter_matrix({})[0]
    P = cd.segment_matrix(
        base, segments, np.array(steady.engine_torque), model.vehicle.engine.braking_coefficient
    )[0]
    t_breaks = [s.t_start for s in segments] + [segments[-1].t_end]
    time = _grid(t_end, dt)
    time[-1] = min(time[-1], t_breaks[-1])
    _, X, Y = cd.system.simulate(x0, P, t_breaks, time, rtol=rtol, atol=atol, method=method)
    outputs = {n: Y[:, i].copy() for i, n in enumerate(cd.output_names)}
    signals = {n: model.signals[n] for n in outputs}
    return TimeResult(
        time=time,
        states=X.T.copy(),
        state_names=list(model.state_names),
        outputs=outputs,
        signals=signals,
        model=model.name,
        maneuver=maneuver,
        event_time=maneuver.event_time,
        info={
            "steady_state": steady,
            "method": method,
            "rtol": rtol,
            "atol": atol,
            "v0": v0,
            "backend": "compiled",
        },
    )
