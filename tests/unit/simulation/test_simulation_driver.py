"""The restart loop (simulation.driver): pieces, regime changes at terminal events."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.errors import SimulationError
from drivetrain.simulation.driver import RestartLoop, StepLimit, StepWatch
from drivetrain.simulation.maneuvers import Segment, TorqueMode


class Triangle:
    """dx/dt = r with the regime r = +1 until x reaches 1, then -1 until it reaches 0."""

    switch_loss = 0.0

    def __init__(self):
        self.changes = []

    def rhs(self, regime, seg):
        return lambda t, y: [regime]

    def events(self, regime, seg, t, y, f, fired):
        def g(t, y):
            return y[0] - (1.0 if regime > 0 else 0.0)

        g.terminal = True
        g.direction = 1.0 if regime > 0 else -1.0
        return [g], ["turn"]

    def options(self, regime, seg):
        return {}

    def change(self, g, info, k, fired, seg, t, regime, y):
        self.changes.append(t)
        return -regime, y


def test_regimes_change_at_their_events_and_the_grid_is_sampled_piecewise():
    model = Triangle()
    loop = RestartLoop(model, "RK45", 1e-10, 1e-12)
    segments = [Segment(0.0, 1.5, TorqueMode.STEADY), Segment(1.5, 3.5, TorqueMode.STEADY)]
    regime, y = 1.0, np.array([0.0])
    for seg in segments:
        regime, y = loop.segment(seg, regime, y)
    # a triangle wave of period 2: turns at t = 1, 2, 3
    assert_allclose(model.changes, [1.0, 2.0, 3.0], atol=1e-9)
    assert regime == -1.0  # heading down from the turn at t = 3
    assert_allclose(y, [0.5], atol=1e-9)
    time = np.linspace(0.0, 3.5, 36)
    got = np.empty_like(time)
    for piece, idx in loop.sample(time):
        got[idx] = piece.sol(time[idx])[0]
    expected = np.where(time % 2 < 1, time % 2, 2 - time % 2)
    assert_allclose(got, expected, atol=1e-8)
    # each grid point is taken once, breakpoints by the later piece
    assert sum(idx.size for _, idx in loop.sample(time)) == time.size


def test_a_model_without_regimes_is_one_piece_per_segment():
    model = Triangle()
    model.events = lambda *args: ([], [])
    watch = StepWatch(10_000, None)
    loop = RestartLoop(model, "RK45", 1e-8, 1e-10, watch=watch)
    loop.segment(Segment(0.0, 2.0, TorqueMode.STEADY), 1.0, np.array([0.0]))
    assert len(loop.pieces) == 1 and model.changes == []
    assert watch.steps == loop.steps > 0


def test_the_step_limit_and_a_stalled_run_stop_the_loop():
    model = Triangle()
    with pytest.raises(StepLimit):
        RestartLoop(model, "RK45", 1e-12, 1e-14, watch=StepWatch(3, None)).segment(
            Segment(0.0, 5.0, TorqueMode.STEADY), 1.0, np.array([0.0]))

    class Stuck(Triangle):
        def events(self, regime, seg, t, y, f, fired):
            def g(t, y):
                return y[0] - 1.0

            g.terminal = True
            return [g], ["stuck"]

        def change(self, g, info, k, fired, seg, t, regime, y):
            return regime, np.array([1.0])  # back on the boundary, heading across it

    with pytest.raises(SimulationError, match="no progress"):
        RestartLoop(Stuck(), "RK45", 1e-8, 1e-10).segment(
            Segment(0.0, 5.0, TorqueMode.STEADY), 1.0, np.array([1.0]))
