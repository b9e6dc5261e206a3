"""The integration loop of every time response: segments, pieces, regime changes.

A manoeuvre is a list of segments; the integration restarts at each breakpoint
(stepping across a torque jump in one go costs the integrator its error control
right where the response starts).  Within a segment a model with regimes (lash, a
clutch that sticks and slips) is integrated to the next terminal event of its
regimes, changes regime there and goes on; a linear model is a model without
regimes, one piece per segment.  Every piece keeps its dense output, from which the
caller samples the output grid.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from drivetrain.errors import SimulationError

__all__ = ["Piece", "RestartLoop", "StepLimit", "StepWatch"]


@dataclass
class Piece:
    """One stretch of integration without a restart."""

    t0: float
    t1: float
    sol: object  # dense output: callable of time
    regime: object  # the model's regime in the piece (None without regimes)
    segment: object  # the manoeuvre segment
    switch_loss: float = 0.0  # cumulative structure-change loss before this piece [J]


class StepWatch:
    """Called by ``solve_ivp`` after every accepted step (as an event that never fires).

    Counts the steps, reports progress and stops the run after ``max_steps``: an
    event function sees each accepted (t, y) without changing the integration.
    """

    def __init__(self, max_steps: int, progress: Callable[[float], None] | None):
        self.max_steps = max_steps
        self.progress = progress
        self.steps = 0
        self.t = 0.0
        self.y = None
        self.at_start = True

    def __call__(self, t, y) -> float:
        self.t, self.y = t, y
        if self.at_start:  # solve_ivp's first call, at the start of a piece
            self.at_start = False
            return 1.0
        self.steps += 1
        if self.progress is not None:
            self.progress(float(t))
        if self.steps > self.max_steps:
            raise StepLimit
        return 1.0


class StepLimit(Exception):
    """The step budget of a :class:`StepWatch` is spent."""


class RestartLoop:
    """Integrate a model segment by segment, restarting at its regimes' events.

    Parameters
    ----------
    model : object
        What is integrated, with ``rhs(regime, segment)`` (``f(t, y)``),
        ``events(regime, segment, t, y, f, fired)`` (terminal event functions with
        their directions set, and a description of each), ``options(regime,
        segment)`` (further ``solve_ivp`` arguments: a Jacobian or its sparsity) and
        ``change(event, description, index, fired, segment, t, regime, y)``
        (record the event; returns the regime and vector to go on with, and
        may mark the event in `fired`), and ``switch_loss``, the energy lost at
        structure changes so far [J].  A model without regimes returns no events.
    method : str
        A ``solve_ivp`` method.
    rtol, atol : float
    max_step : float
        Largest step [s].
    watch : StepWatch, optional
        Counts the steps (and reports progress).
    """

    def __init__(self, model, method, rtol, atol, *, max_step=math.inf, watch=None):
        self.model = model
        self.method, self.rtol, self.atol, self.max_step = method, rtol, atol, max_step
        self.watch = watch
        self.pieces: list[Piece] = []
        self.steps = 0
        self._stalls = 0

    def segment(self, seg, regime, y):
        """Integrate one segment from vector ``y``; returns the regime and vector at its end."""
        from scipy.integrate import solve_ivp

        t = seg.t_start
        fired: dict[int, float] = {}
        while t < seg.t_end:
            f = self.model.rhs(regime, seg)
            evs, info = self.model.events(regime, seg, t, y, f, fired)
            watched = evs + ([self.watch] if self.watch is not None else [])
            if self.watch is not None:
                self.watch.at_start = True
            sol = solve_ivp(
                f, (t, seg.t_end), y, method=self.method, rtol=self.rtol, atol=self.atol,
                dense_output=True, events=watched or None, max_step=self.max_step,
                **self.model.options(regime, seg),
            )
            if not sol.success:
                raise SimulationError(
                    f"integration failed in [{t:.6g}, {seg.t_end:.6g}] s: {sol.message}"
                )
            self.steps += len(sol.t) - 1
            t_new, y_new, k = float(sol.t[-1]), sol.y[:, -1], None
            if sol.status == 1:
                t_new, k = min((float(te[0]), i) for i, te in enumerate(sol.t_events[:len(evs)])
                               if len(te))
                y_new = sol.y_events[k][0]
            self.pieces.append(Piece(t, t_new, sol.sol, regime, seg, self.model.switch_loss))
            self._check_progress(t, t_new)
            t, y = t_new, np.array(y_new, dtype=float)
            fired = {}
            if k is not None:
                regime, y = self.model.change(evs[k], info[k], k, fired, seg, t, regime, y)
        return regime, y

    def _check_progress(self, t, t_new):
        if t_new > t + 1e-12 * (1.0 + abs(t)):
            self._stalls = 0
            return
        self._stalls += 1
        if self._stalls > 50:
            raise SimulationError(
                f"the integration makes no progress at t = {t:.6g} s (events keep firing)"
            )

    def sample(self, time: np.ndarray):
        """``[(piece, indices of time in it)]``: each grid point in the first piece that
        holds it (a point within 1e-12 s of a restart in the later piece), up to the
        end of the last piece."""
        done = np.zeros(time.size, dtype=bool)
        out = []
        for k, p in enumerate(self.pieces):
            upper = time <= p.t1 + 1e-12 if k == len(self.pieces) - 1 else time < p.t1 - 1e-12
            idx = np.nonzero((time >= p.t0 - 1e-12) & upper & ~done)[0]
            if idx.size:
                done[idx] = True
                out.append((p, idx))
        return out
