"""Manoeuvres: their segments (breakpoints, torque modes, throttle) and their validation."""

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.errors import FileFormatError, ParameterError
from drivetrain.simulation import (
    Launch,
    Segment,
    ThrottlePulse,
    ThrottleRamp,
    ThrottleTable,
    TipIn,
    TipOut,
    TorqueMode,
)

STEADY, MAP, BRAKING = TorqueMode.STEADY, TorqueMode.MAP, TorqueMode.BRAKING


def rows(segments):
    return [(s.t_start, s.t_end, s.mode, s.throttle_start, s.throttle_rate) for s in segments]


def test_tip_in_is_steady_then_constant_throttle():
    """Examples 6.5.1b-6.5.3b: T_e0 up to the step, then the map at the throttle."""
    assert rows(TipIn(throttle=60.0, t_step=1.5).segments(5.0)) == [
        (0.0, 1.5, STEADY, 0, 0),
        (1.5, 5.0, MAP, 60.0, 0.0),
    ]


def test_tip_out_brakes_after_the_step():
    """Problem 6.9: engine braking from the step on."""
    assert rows(TipOut(t_step=0.5).segments(2.0)) == [
        (0.0, 0.5, STEADY, 0, 0),
        (0.5, 2.0, BRAKING, 0, 0),
    ]


def test_pulse_has_three_segments_and_is_clipped_to_t_end():
    """Problem 6.11: a 3 s pulse from 1 s; a run ending inside the pulse drops the rest."""
    assert rows(ThrottlePulse(100.0, 1.0, 3.0).segments(6.0)) == [
        (0.0, 1.0, STEADY, 0, 0),
        (1.0, 4.0, MAP, 100.0, 0.0),
        (4.0, 6.0, BRAKING, 0, 0),
    ]
    assert rows(ThrottlePulse(100.0, 1.0, 3.0).segments(2.5)) == [
        (0.0, 1.0, STEADY, 0, 0),
        (1.0, 2.5, MAP, 100.0, 0.0),
    ]


def test_ramp_rate_is_throttle_change_over_duration():
    seg = ThrottleRamp(throttle=80.0, t_step=1.0, duration=0.5, throttle_from=20.0).segments(3.0)
    assert rows(seg) == [
        (0.0, 1.0, STEADY, 0, 0),
        (1.0, 1.5, MAP, 20.0, 120.0),
        (1.5, 3.0, MAP, 80.0, 0.0),
    ]
    # Segment.throttle is the straight line through its start
    assert_allclose(seg[1].throttle(1.25), 50.0, rtol=1e-15)
    assert_allclose(seg[1].throttle(1.5), 80.0, rtol=1e-15)


def test_table_segments_follow_the_rows():
    table = ThrottleTable((1.0, 2.0, 4.0), (10.0, 50.0, 30.0))
    assert table.t_step == 1.0 and table.event_time == 1.0
    assert rows(table.segments(5.0)) == [
        (0.0, 1.0, STEADY, 0, 0),
        (1.0, 2.0, MAP, 10.0, 40.0),
        (2.0, 4.0, MAP, 50.0, -10.0),
        (4.0, 5.0, MAP, 30.0, 0.0),
    ]
    # a run ending between rows keeps the segments up to t_end
    assert rows(table.segments(3.0))[-1] == (2.0, 3.0, MAP, 50.0, -10.0)


def test_table_from_csv(tmp_path):
    path = tmp_path / "thr.csv"
    path.write_text("time_s,throttle_pct,comment\n0.5,0,a\n1.0,100,b\n", encoding="utf-8")
    table = ThrottleTable.from_csv(path)
    assert table.times == (0.5, 1.0) and table.throttles == (0.0, 100.0)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "header"),
        ("t,throttle_pct\n1,2\n", "time_s, throttle_pct"),
        ("time_s,throttle_pct\n1,\n", "not a number"),
        ("time_s,throttle_pct\n1,10\n1,20\n", "increasing"),
        ("time_s,throttle_pct\n-1,10\n", ">= 0"),
        ("time_s,throttle_pct\n1,-5\n", "0 to 100"),
    ],
)
def test_table_csv_errors_name_the_file(tmp_path, text, match):
    path = tmp_path / "thr.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(FileFormatError, match=match) as info:
        ThrottleTable.from_csv(path)
    assert "thr.csv" in str(info.value)


def test_missing_table_file(tmp_path):
    with pytest.raises(FileFormatError, match="cannot read"):
        ThrottleTable.from_csv(tmp_path / "none.csv")


def test_event_times():
    assert TipIn(t_step=2.0).event_time == 2.0
    assert TipOut(t_step=0.3).event_time == 0.3
    assert ThrottlePulse(t_step=1.2).event_time == 1.2


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: TipIn(throttle=-1.0), "throttle = -1.0"),
        (lambda: TipIn(throttle=100.5), "0 to 100"),
        (lambda: TipIn(throttle=True), "throttle"),
        (lambda: TipIn(throttle="50"), "throttle"),
        (lambda: TipIn(t_step=-0.1), "t_step"),
        (lambda: TipIn(t_step=float("inf")), "t_step"),
        (lambda: TipOut(t_step=float("nan")), "t_step"),
        (lambda: ThrottlePulse(duration=0.0), "duration"),
        (lambda: ThrottlePulse(duration=-3.0), "duration"),
        (lambda: ThrottleRamp(duration=0.0), "duration"),
        (lambda: ThrottleRamp(throttle_from=101.0), "throttle_from"),
        (lambda: ThrottleTable((1.0,), (10.0, 20.0)), "same"),
        (lambda: ThrottleTable((2.0, 1.0), (10.0, 20.0)), "increasing"),
        (lambda: ThrottleTable((float("nan"),), (10.0,)), "finite"),
        (lambda: ThrottleTable((1.0,), (110.0,)), "row 1"),
    ],
)
def test_invalid_manoeuvres_raise_parameter_error(make, match):
    with pytest.raises(ParameterError, match=match):
        make()


@pytest.mark.parametrize(
    "maneuver", [TipIn(t_step=2.0), TipOut(t_step=2.0), ThrottlePulse(t_step=2.0)]
)
@pytest.mark.parametrize("t_end", [1.0, 2.0])
def test_t_end_must_be_after_the_event(maneuver, t_end):
    with pytest.raises(ParameterError, match="t_end"):
        maneuver.segments(t_end)


def test_manoeuvres_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        TipIn().throttle = 50.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        Segment(0.0, 1.0, STEADY).t_end = 2.0


@pytest.mark.parametrize("launch", [Launch(), Launch(clutch_start=0.1, clutch_duration=0.0)])
def test_the_engagement_polynomial_of_a_segment_is_the_pedal_release(launch):
    # segments cut at the throttle's and the pedal's breakpoints, as a launch runs
    cuts = sorted({0.0, 0.2, 0.5, 1.1, *launch.clutch_breakpoints, 3.0})
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        if b <= a:
            continue
        t = np.linspace(a, b, 41)[1:-1]  # inside: a step release is either side
        e0, e1, e2, e3 = launch.engagement_polynomial(a, b)
        tau = t - a
        assert_allclose(e0 + tau * (e1 + tau * (e2 + tau * e3)), launch.engagement(t),
                        rtol=0, atol=1e-13)
