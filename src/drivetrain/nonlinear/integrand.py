"""What the integrator of a non-linear run evaluates: inputs, right-hand side, event functions.

The integrated vector is ``[x, c, W]``: the states of the current clutch phase, the
controller's states, and the quadrature states of the energy bookkeeping (the work
of every source group and the energy absorbed by every dissipating group, in one
layout for all phases so that they carry across a change of structure).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from drivetrain.components.clutch_friction import ClutchPhase
from drivetrain.nonlinear.regimes import Regimes
from drivetrain.nonlinear.result import RegimeEvent
from drivetrain.simulation.maneuvers import Launch, Segment

__all__ = ["Integrand", "split_segments", "event_functions", "set_directions", "on_boundary",
           "crossing_event"]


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


class Integrand:
    """Inputs and right-hand sides of one run of a model with regimes.

    The engine torque (the manoeuvre's law, shaped by the controller) is part of each
    phase's generated system (:class:`~drivetrain.nonlinear.numeric.PhaseSystem`);
    what is left here is the clutch pedal, which sets the friction amplitude.

    Parameters
    ----------
    regimes : Regimes
        The model's regimes.
    maneuver : Maneuver
        Sets the torque law of each segment and, for a launch, the pedal.
    controller : AntiJerkController or None
    steady_torque : float
        Torque of the manoeuvre's STEADY segments [N m].
    """

    def __init__(self, regimes: Regimes, maneuver, controller, steady_torque):
        self.regimes = regimes
        self.maneuver = maneuver
        self.controller = controller
        self.te0 = float(steady_torque)
        self.c_b = regimes.vehicle.engine.braking_coefficient
        self.friction = regimes.clutch_friction
        self.launch = isinstance(maneuver, Launch)
        self.inputs, self.losses = regimes.energy_layout
        self.n_w = len(self.inputs) + len(self.losses)
        self.nc = controller.n_states if controller is not None else 0
        control = None if controller is None else controller.structure
        #: the controller's structure (None without one): a key of the phases' systems
        self.control = control
        self.systems = {ph: regimes.compiled(ph, control) for ph in regimes.phases}
        self._control = [] if controller is None else controller.parameter_values(
            regimes.overall_ratio)
        self._pq: dict[tuple, tuple] = {}

    def system(self, phase: ClutchPhase):
        """The generated system of a phase in this run."""
        return self.systems[phase]

    def parameters(self, phase: ClutchPhase, seg: Segment):
        """(p, q) of a phase's system in a segment (kept for the run)."""
        hit = self._pq.get((phase, id(seg)))
        if hit is None or hit[0] is not seg:  # the segment itself is kept: its id stays
            c = self.systems[phase]
            p = c.parameters(seg, self.te0, self.c_b, self._control)
            hit = (seg, p, c.derived(p))
            self._pq[(phase, id(seg))] = hit
        return hit[1], hit[2]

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

    def amplitude(self, phase: ClutchPhase, sign: float, t):
        """The friction amplitude [N m] of the generated system (see its module)."""
        if self.friction is None or phase is ClutchPhase.LOCKED:
            return 0.0 * np.asarray(t, dtype=float)
        return self._amplitude_at(sign, self.clamp_force(t))

    def _amplitude_at(self, sign: float, clamp_force):
        """The slipping faces' friction amplitude [N m] at a clamp force [N]: the kinetic
        torque, signed by the slip direction for the exact law."""
        tk = self.friction.kinetic_torque(clamp_force)
        return tk if self.friction.smoothing_speed is not None else sign * tk

    # -- right-hand side --------------------------------------------------------------------
    def rhs(self, phase: ClutchPhase, sign: float, seg: Segment):
        """``f(t, y)`` of the integrated vector in one phase and segment."""
        c = self.systems[phase]
        p, q = self.parameters(phase, seg)
        f_gen = c.module._rhs
        size = c.n_all
        slipping = self.friction is not None and phase is ClutchPhase.SLIPPING
        if slipping and not self.launch:
            # a constant clamp force: the amplitude of the whole piece
            u = [float(self.amplitude(phase, sign, seg.t_start))]

            def f(t, y):
                out = [0.0] * size
                f_gen(t, y.tolist(), u, p, q, out)
                return out

        elif slipping:

            def f(t, y):
                out = [0.0] * size
                f_gen(t, y.tolist(), [float(self.amplitude(phase, sign, t))], p, q, out)
                return out

        else:
            u = [0.0]

            def f(t, y):
                out = [0.0] * size
                f_gen(t, y.tolist(), u, p, q, out)
                return out

        return f

    def kernel_parameters(self, phase: ClutchPhase, sign: float, seg: Segment) -> list[float]:
        """The parameter vector of a phase's compiled kernel in a segment
        (:meth:`Regimes.kernel`): the plan's, then
        :data:`~drivetrain.nonlinear.numeric.KERNEL_CLUTCH_PARAMETERS` (the clamp
        force is full but for a launch's pedal, the engagement)."""
        p = list(self.parameters(phase, seg)[0])
        engaged = (self.maneuver.engagement_polynomial(seg.t_start, seg.t_end)
                   if self.launch else (1.0, 0.0, 0.0, 0.0))
        if self.friction is None:
            return [*p, 0.0, 0.0, seg.t_start, *engaged]
        full = self.friction.clamp_force
        amplitude = 0.0 if phase is ClutchPhase.LOCKED else float(self._amplitude_at(sign, full))
        return [*p, amplitude, float(self.friction.static_capacity(full)), seg.t_start,
                *engaged]

    def locked_torque(self, seg, t, y) -> float:
        """Torque the locked faces transmit at a locked-phase vector ``[x, c, ...]`` [N m]."""
        c = self.systems[ClutchPhase.LOCKED]
        p, q = self.parameters(ClutchPhase.LOCKED, seg)
        y = [float(v) for v in y] + [0.0] * (c.n_all - len(y))
        return c.event_values(t, y, 0.0, p, q)[1]


def event_functions(run: Integrand, phase: ClutchPhase, sign: float, seg: Segment):
    """(event callables, descriptions) for one integration piece.

    Descriptions are ``("element", element, boundary)``, ``("stick", None, None)``
    (slip speed reaching zero) and ``("slip", None, +-1)`` (the locked torque reaching
    the static capacity in either direction).
    """
    regimes = run.regimes
    c = run.system(phase)
    events, info = [], []
    for el in regimes.elements:
        j = c.state_names.index(el.state)
        for beta in el.boundaries():

            def g(t, y, j=j, beta=beta):
                return y[j] - beta

            events.append(g)
            info.append(("element", el, beta))
    if run.friction is not None and regimes.exact_stick_slip:
        p, q = run.parameters(phase, seg)
        values = c.event_values
        if phase is ClutchPhase.SLIPPING:

            def g_stick(t, y):
                return sign * values(t, y.tolist(), 0.0, p, q)[0]

            events.append(g_stick)
            info.append(("stick", None, None))
        else:

            def g_hi(t, y):
                return run.static_capacity(t) - values(t, y.tolist(), 0.0, p, q)[1]

            def g_lo(t, y):
                return run.static_capacity(t) + values(t, y.tolist(), 0.0, p, q)[1]

            events += [g_hi, g_lo]
            info += [("slip", None, 1.0), ("slip", None, -1.0)]
    return events, info


def on_boundary(gap: float, boundary: float) -> bool:
    """True where an element's state is at its `boundary` to rounding (`gap`: the
    state minus the boundary)."""
    return abs(gap) <= 1e-12 * (1.0 + abs(boundary))


def crossing_event(t: float, element, boundary: float, direction: float) -> RegimeEvent:
    """The regime change of `element` crossing `boundary` in `direction` (+1 rising)
    at time `t` [s]."""
    step = direction * (1e-12 + 1e-9 * abs(boundary))
    return RegimeEvent(t, element.label, element.regime_of(boundary - step),
                       element.regime_of(boundary + step))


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
        elif not on_boundary(gv, extra):
            g.direction = -1.0 if gv > 0 else 1.0
        else:
            if probe is None:
                probe = y0 + 1e-9 * np.asarray(f(t0, y0))
            g.direction = -1.0 if g(t0, probe) >= 0 else 1.0
