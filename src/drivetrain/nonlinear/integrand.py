"""What the integrator of a non-linear run evaluates: inputs, right-hand side, event functions.

The integrated vector is ``[x, c, W]``: the states of the current clutch phase, the
controller's states, and the quadrature states of the energy bookkeeping (the work
of every source group and the energy absorbed by every dissipating group, in one
layout for all phases so that they carry across a change of structure).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import sympy as sp

from drivetrain.components.clutch_friction import ClutchPhase
from drivetrain.engine import EngineTorqueMap
from drivetrain.nonlinear.model import NonlinearModel
from drivetrain.simulation.maneuvers import Launch, Segment, TorqueMode
from drivetrain.simulation.simulate import engine_torque_law

__all__ = ["Integrand", "ScalarMap", "split_segments", "event_functions", "set_directions"]

_U0 = (0.0, 0.0)


def split_segments(segments: list[Segment], cuts) -> list[Segment]:
    """Segments cut at extra breakpoints (the throttle law continues across a cut)."""
    out = []
    for seg in segments:
        inner = sorted(c for c in cuts if seg.t_start < c < seg.t_end)
        t0 = seg.t_start
        for c in [*inner, seg.t_end]:
            out.append(replace(seg, t_start=t0, t_end=c, throttle_start=float(seg.throttle(t0))))
            t0 = c
    return out


class ScalarMap:
    """The governed engine torque as a compiled scalar function, checked against the numbers.

    The integrator calls the torque law at every right-hand-side evaluation; the
    vectorised map costs tens of microseconds a call, the compiled formula well under
    one. It is :meth:`EngineTorqueMap.governed_torque` (the map, its rev limiter and
    the fit below the map); speeds below zero are clamped to zero (the formula's
    power of the speed is not real there) and the throttle to 0-100 %.
    """

    def __init__(self, torque_map: EngineTorqueMap, braking_coefficient: float):
        self.map = torque_map
        self.c_b = float(braking_coefficient)
        w, thr = sp.symbols("w thr", real=True)
        fn = sp.lambdify([w, thr], torque_map.governed_sympy_expr(w, thr, self.c_b), "math")
        omegas = np.linspace(0.0, 1.2 * torque_map.speed_range[1], 25)[1:]
        ok = True
        for thr_v in (0.0, 30.0, 100.0):
            ref = torque_map.governed_torque(omegas, thr_v, self.c_b)
            got = np.array([fn(float(o), thr_v) for o in omegas])
            ok &= bool(np.allclose(got, ref, rtol=1e-8, atol=1e-8))
        self._fn = fn if ok else None

    def __call__(self, omega: float, throttle: float) -> float:
        omega = max(omega, 0.0)
        throttle = min(max(throttle, 0.0), 100.0)
        if self._fn is None:  # pragma: no cover - the shipped maps compile
            return float(self.map.governed_torque(omega, throttle, self.c_b))
        return float(self._fn(omega, throttle))


class Integrand:
    """Inputs and right-hand sides of one run of a non-linear model.

    Parameters
    ----------
    model : NonlinearModel
    maneuver : Maneuver
        Sets the torque law of each segment and, for a launch, the pedal.
    controller : AntiJerkController or None
    engine_torque : callable or None
        Prescribed torque demand ``(t, omega_e) -> T_d`` instead of the manoeuvre's.
    steady_torque : float
        Torque of the manoeuvre's STEADY segments [N m].
    """

    def __init__(self, model: NonlinearModel, maneuver, controller, engine_torque, steady_torque):
        self.model = model
        self.maneuver = maneuver
        self.controller = controller
        self.engine_torque = engine_torque
        self.te0 = float(steady_torque)
        self.law = engine_torque_law(model.phase_model(ClutchPhase.LOCKED), self.te0)
        self.map = EngineTorqueMap.from_vehicle(model.vehicle)
        self.c_b = model.vehicle.engine.braking_coefficient
        self.fast_map = ScalarMap(self.map, self.c_b)
        self.ratio = model.overall_ratio
        self.friction = model.clutch_friction
        self.launch = isinstance(maneuver, Launch)
        self.inputs: list[str] = []
        self.losses: list[str] = []
        for ph in model.phases:
            c = model.compiled(ph)
            self.inputs += [g for g in c.input_groups if g not in self.inputs]
            self.losses += [g for g in c.dissipation_groups if g not in self.losses]
        self.n_w = len(self.inputs) + len(self.losses)
        self.nc = controller.n_states if controller is not None else 0
        self.fns = {ph: self._phase_functions(ph) for ph in model.phases}

    def _phase_functions(self, phase: ClutchPhase) -> dict:
        c = self.model.compiled(phase)
        slots = [self.inputs.index(g) for g in c.input_groups]
        slots += [len(self.inputs) + self.losses.index(g) for g in c.dissipation_groups]
        fns = {
            "compiled": c,
            "slots": slots,
            "engine_speed": c.scalar_output("engine_speed"),
            "wheel_speed": c.scalar_output("wheel_speed"),
        }
        if self.friction is not None:
            fns["disc_speed"] = c.scalar_output("clutch_disc_speed")
            fns["interface"] = c.scalar_output("clutch_interface_torque")
        return fns

    # -- inputs ---------------------------------------------------------------------------
    def clamp_force(self, t):
        """Clamp force of the clutch faces [N] (full unless a launch releases the pedal)."""
        full = self.friction.clamp_force
        if self.launch:
            return full * self.maneuver.engagement(t)
        return full + 0.0 * np.asarray(t, dtype=float)

    def static_capacity(self, t) -> float:
        """Largest torque the locked faces hold at time t [N m]."""
        return float(self.friction.static_capacity(self.clamp_force(t)))

    def demand(self, seg: Segment, t, omega):
        """Driver's torque demand [N m] over arrays (for the outputs)."""
        if self.engine_torque is not None:
            return self.engine_torque(t, omega)
        return self.law(seg, t, omega)

    def demand_scalar(self, seg: Segment, t: float, omega: float) -> float:
        """The same at one state, through the compiled map."""
        if self.engine_torque is not None:
            return float(self.engine_torque(t, omega))
        if seg.mode == TorqueMode.STEADY:
            return self.te0
        if seg.mode == TorqueMode.BRAKING:
            return -self.c_b * omega
        return self.fast_map(omega, float(seg.throttle(t)))

    def torque(self, seg, t, x, c, fns) -> tuple[float, float]:
        """(engine torque, driver demand) [N m] at one state."""
        we = fns["engine_speed"](x, _U0)
        td = self.demand_scalar(seg, t, we)
        if self.controller is None:
            return td, td
        dw = we - self.ratio * fns["wheel_speed"](x, _U0)
        lower = upper = None
        if self.controller.saturate:
            upper = self.fast_map(we, 100.0)
            lower = -self.c_b * we
        return float(self.controller.torque(td, c, dw, lower, upper)), td

    def torque_grid(self, seg, t, outputs, c):
        """(engine torque, demand) over the samples of one piece."""
        we = outputs["engine_speed"]
        demand = np.asarray(self.demand(seg, t, we), dtype=float) * np.ones(t.size)
        if self.controller is None:
            return demand, demand
        dw = we - self.ratio * outputs["wheel_speed"]
        lower = upper = None
        if self.controller.saturate:
            upper = self.map.governed_torque(np.maximum(we, 0.0), 100.0, self.c_b)
            lower = -self.c_b * we
        torque = np.asarray(self.controller.torque(demand, c, dw, lower, upper), dtype=float)
        return torque * np.ones(t.size), demand

    def friction_torque(self, phase: ClutchPhase, sign: float, t, slip):
        """Torque of the slipping faces [N m]: ``sign mu_k F_n r_m N`` (or the tanh law)."""
        if self.friction is None or phase is ClutchPhase.LOCKED:
            return 0.0 * np.asarray(slip, dtype=float)
        tk = self.friction.kinetic_torque(self.clamp_force(t))
        eps = self.friction.smoothing_speed
        if eps is not None:
            return tk * np.tanh(np.asarray(slip, dtype=float) / eps)
        return sign * tk + 0.0 * np.asarray(slip, dtype=float)

    # -- right-hand side --------------------------------------------------------------------
    def rhs(self, phase: ClutchPhase, sign: float, seg: Segment):
        """``f(t, y)`` of the integrated vector in one phase and segment."""
        fns = self.fns[phase]
        c = fns["compiled"]
        n, nc, nw = c.n, self.nc, self.n_w
        slots = fns["slots"]
        ctrl = self.controller
        slipping = self.friction is not None and phase is ClutchPhase.SLIPPING
        kinetic = self.friction.kinetic_torque if self.friction is not None else None
        eps = self.friction.smoothing_speed if self.friction is not None else None

        def f(t, y):
            x = y[:n]
            cs = y[n : n + nc]
            te, td = self.torque(seg, t, x, cs, fns)
            tcl = 0.0
            if slipping:
                tk = float(kinetic(self.clamp_force(t)))
                if eps is None:
                    tcl = sign * tk
                else:
                    slip = fns["engine_speed"](x, _U0) - fns["disc_speed"](x, _U0)
                    tcl = tk * math.tanh(slip / eps)
            u = (te, tcl)
            out = np.zeros(n + nc + nw)
            out[:n] = c.rhs(x, u)
            if nc:
                out[n : n + nc] = ctrl.derivative(td, cs)
            out[n + nc + np.asarray(slots, dtype=int)] = c.powers(x, u)
            return out

        return f

    def locked_torque(self, seg, t, x, c) -> float:
        """Torque the locked faces transmit at a locked-phase state [N m]."""
        fns = self.fns[ClutchPhase.LOCKED]
        te, _ = self.torque(seg, t, x, c, fns)
        return fns["interface"](x, (te, 0.0))


def event_functions(run: Integrand, phase: ClutchPhase, sign: float, seg: Segment):
    """(event callables, descriptions) for one integration piece.

    Descriptions are ``("element", element, boundary)``, ``("stick", None, None)``
    (slip speed reaching zero) and ``("slip", None, +-1)`` (the locked torque reaching
    the static capacity in either direction).
    """
    model = run.model
    c = model.compiled(phase)
    n, nc = c.n, run.nc
    events, info = [], []
    for el in model.elements:
        j = c.state_names.index(el.state)
        for beta in el.boundaries():

            def g(t, y, j=j, beta=beta):
                return y[j] - beta

            events.append(g)
            info.append(("element", el, beta))
    if run.friction is not None and model.exact_stick_slip:
        fns = run.fns[phase]
        if phase is ClutchPhase.SLIPPING:

            def g_stick(t, y):
                x = y[:n]
                return sign * (fns["engine_speed"](x, _U0) - fns["disc_speed"](x, _U0))

            events.append(g_stick)
            info.append(("stick", None, None))
        else:

            def g_hi(t, y):
                return run.static_capacity(t) - run.locked_torque(seg, t, y[:n], y[n : n + nc])

            def g_lo(t, y):
                return run.static_capacity(t) + run.locked_torque(seg, t, y[:n], y[n : n + nc])

            events += [g_hi, g_lo]
            info += [("slip", None, 1.0), ("slip", None, -1.0)]
    return events, info


def set_directions(events, info, t0, y0, f, fired: dict[int, float]) -> None:
    """Watch each event only in the direction that leaves the current side.

    An event that has just fired, or whose function is zero to rounding (two lash
    elements of a symmetric axle close together), is given the side the motion is
    heading to, found from a tiny explicit step; otherwise its sign decides. The
    clutch's functions are positive on their phase's side and watched downwards.
    """
    probe = None
    for i, g in enumerate(events):
        g.terminal = True
        kind, _, extra = info[i]
        if kind in ("stick", "slip"):
            g.direction = -1.0
            continue
        gv = g(t0, y0)
        if i in fired:
            g.direction = -fired[i]
        elif abs(gv) > 1e-12 * (1.0 + abs(extra)):
            g.direction = -1.0 if gv > 0 else 1.0
        else:
            if probe is None:
                probe = y0 + 1e-9 * f(t0, y0)
            g.direction = -1.0 if g(t0, probe) >= 0 else 1.0
