"""Regime events in the compiled loop: a state crossing a boundary, located on the step.

A mass coasting at 1 m/s into a spring that only pushes beyond x = 0.5 m: the event
times and the motion between them are known in closed form.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.compiled import compile_system
from drivetrain.errors import ParameterError, SimulationError

x, v, a = sp.symbols("x v a")
BOUNDARY = 0.5
# beyond the boundary a constant deceleration a: x = b + s - a s^2 / 2, s = t - 0.5 s
RHS = [v, sp.Piecewise((-a, x > BOUNDARY), (0.0, True))]


t_sym = sp.Symbol("t")


@pytest.fixture(scope="module")
def system():
    """The coasting mass, with two quantities its events may watch besides the
    states: x + t (time enters the located crossing) and the speed (one module for
    every test: each method's event kernel is compiled once)."""
    return compile_system([x, v], [a], RHS, {"position": x}, time=t_sym,
                          events=[x + t_sym, v])


def _closed_form(t, decel):
    out = np.empty_like(t)
    t_back = 0.5 + 2.0 / decel  # back at the boundary, at -1 m/s
    s = t - 0.5
    out[t <= 0.5] = t[t <= 0.5]
    inside = (t > 0.5) & (t <= t_back)
    out[inside] = BOUNDARY + s[inside] - decel * s[inside] ** 2 / 2
    out[t > t_back] = BOUNDARY - (t[t > t_back] - t_back)
    return out, t_back


@pytest.mark.parametrize("method", ["dopri5", "rosenbrock"])
def test_events_at_the_crossings_and_the_motion_between(system, method):
    decel = 10.0
    t_out = np.linspace(0.0, 1.0, 1001)
    events = [[0, 0, BOUNDARY, 1.0, 0]]  # x, watched rising first, restarting
    out = system.simulate_events(
        [0.0, 1.0], [[decel]], [0.0, 1.0], t_out, events, rtol=1e-10, atol=1e-12,
        method=method)
    X, Y, record, steps = out.X, out.Y, out.record, out.steps
    assert not out.stopped and out.x_end is None and out.t_end == 1.0
    exact, t_back = _closed_form(t_out, decel)
    assert record.shape == (2, 3)
    assert_allclose(record[:, 0], [0.5, t_back], rtol=0, atol=1e-8)
    assert list(record[:, 1]) == [0, 0] and list(record[:, 2]) == [1.0, -1.0]
    assert_allclose(X[:, 0], exact, rtol=0, atol=1e-8)
    assert_allclose(Y[:, 0], X[:, 0])
    assert steps > 0


def test_a_bound_on_the_events_ends_the_run(system):
    with pytest.raises(SimulationError, match="more regime events than max_events"):
        system.simulate_events([0.0, 1.0], [[10.0]], [0.0, 1.0], np.linspace(0, 1, 11),
                               [[0, 0, BOUNDARY, 1.0, 0]], max_events=1)


def test_the_event_table_is_checked(system):
    with pytest.raises(ParameterError, match="events must be rows"):
        system.simulate_events([0.0, 1.0], [[10.0]], [0.0, 1.0], [0.0, 1.0],
                               [[0, 2, BOUNDARY, 1.0, 0]])  # two states only
    with pytest.raises(ParameterError, match="events must be rows"):
        system.simulate_events([0.0, 1.0], [[10.0]], [0.0, 1.0], [0.0, 1.0],
                               [[0, 0, BOUNDARY, 0.5, 0]])  # a direction is +1 or -1


@pytest.mark.parametrize("method", ["dopri5", "rosenbrock"])
def test_an_event_on_a_quantity_stops_the_run_at_its_crossing(system, method):
    # x + t = 2 t at 1 m/s: it crosses 0.7 at t = 0.35 s, before the spring
    t_out = np.linspace(0.0, 1.0, 101)
    out = system.simulate_events([0.0, 1.0], [[10.0]], [0.0, 1.0], t_out,
                                 [[1, 0, 0.7, 1.0, 1.0]], rtol=1e-10, atol=1e-12,
                                  method=method)
    assert out.stopped and out.segment == 0
    assert out.t_end == pytest.approx(0.35, abs=1e-10)
    assert_allclose(out.x_end, [0.35, 1.0], atol=1e-10)
    assert out.record.shape == (1, 3) and out.record[0, 1] == 0
    # the grid up to the stop only, as far as it got
    assert out.t_out[-1] <= out.t_end < out.t_out[-1] + 0.01 + 1e-12
    assert_allclose(out.X[:, 0], out.t_out, atol=1e-10)


def test_a_quantity_event_that_restarts_is_watched_the_other_way(system):
    # the spring is entered at 0.5 s, the speed falls through 0 where it stops the
    # mass (0.6 s at a = 10 m/s^2), the spring is left at 0.7 s; the speed, watched
    # rising from then on, stays negative
    decel = 10.0
    t_out = np.linspace(0.0, 1.0, 1001)
    out = system.simulate_events([0.0, 1.0], [[decel]], [0.0, 1.0], t_out,
                                  [[1, 1, 0.0, -1.0, 0.0], [0, 0, BOUNDARY, 1.0, 0.0]],
                                  rtol=1e-10, atol=1e-12)
    assert not out.stopped
    assert_allclose(out.record[:, 0], [0.5, 0.5 + 1.0 / decel, 0.5 + 2.0 / decel], atol=1e-8)
    assert list(out.record[:, 1]) == [1, 0, 1] and list(out.record[:, 2]) == [1, -1, -1]
    assert_allclose(out.X[:, 0], _closed_form(t_out, decel)[0], atol=1e-8)


def test_quantity_events_are_checked(system):
    with pytest.raises(ParameterError, match="events must be rows"):
        system.simulate_events([0.0, 1.0], [[10.0]], [0.0, 1.0], [0.0, 1.0],
                               [[1, 2, 0.0, 1.0, 0.0]])  # two quantities only
    with pytest.raises(ParameterError, match="events must be rows"):
        system.simulate_events([0.0, 1.0], [[10.0]], [0.0, 1.0], [0.0, 1.0],
                               [[0, 0, 0.0, 1.0, 0.5]])  # stop is 0 or 1
    assert system.n_events == 2
    plain = compile_system([x, v], [a], RHS, {"position": x})  # no kernel is compiled
    assert plain.n_events == 0
