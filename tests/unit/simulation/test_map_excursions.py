"""Excursions outside the engine map found on the grid, the check of the start, closed throttle."""

import math

import numpy as np
import pytest

from drivetrain.errors import ParameterError
from drivetrain.simulation import (
    Segment,
    ThrottlePulse,
    ThrottleRamp,
    ThrottleTable,
    TipIn,
    TipOut,
    TorqueMode,
)
from drivetrain.simulation.excursions import (
    check_start_in_map,
    excursion_line,
    map_excursions,
)

RPM = math.pi / 30.0
RANGE = (1000.0 * RPM, 5300.0 * RPM)


def test_excursions_are_the_map_segments_outside_the_range():
    t = np.arange(0.0, 4.001, 0.5)
    rpm = np.array([900, 900, 1200, 5000, 5350, 5390, 900, 900, 900], dtype=float)
    segments = [Segment(0.0, 1.0, TorqueMode.STEADY), Segment(1.0, 3.5, TorqueMode.MAP, 100.0),
                Segment(3.5, 4.0, TorqueMode.BRAKING)]
    found = map_excursions(t, rpm * RPM, segments, RANGE)
    # 900 rpm before the event (steady torque) and after 3.5 s (braking) is not the map's
    assert [(e.kind, e.t_start, e.t_end) for e in found] == [
        ("above", 2.0, 2.5),
        ("below", 3.0, 3.0),
    ]
    assert found[0].extreme_speed == pytest.approx(5390.0 * RPM)
    assert found[1].extreme_speed == pytest.approx(900.0 * RPM)
    line = excursion_line(found, RANGE)
    assert line.startswith(
        "the engine left its map (1000-5300 rpm): above 5300 rpm from 2 to 2.5 s"
    )
    assert "up to 5390 rpm, rev limiter's fuel cut" in line and "down to 900 rpm" in line
    assert excursion_line((), RANGE) == ""


def test_a_start_outside_the_map_names_speed_range_and_remedy():
    per_v = 19099.0 * RPM / 50.0  # the textbook's gear 1
    with pytest.raises(ParameterError) as err:
        check_start_in_map(50.0 * per_v, RANGE, v0=50.0, gear=1, speed_per_v=per_v)
    text = str(err.value)
    assert "19099 rpm" in text and "1000-5300 rpm" in text
    assert f"v0 = {1000 * RPM / per_v:.3g}-{5300 * RPM / per_v:.3g} m/s" in text
    assert "--gear" in text and "--maneuver launch" in text
    check_start_in_map(3000.0 * RPM, RANGE, v0=7.85, gear=1, speed_per_v=per_v)  # inside


@pytest.mark.parametrize(
    "maneuver",
    [TipIn(throttle=0.0), ThrottlePulse(throttle=0.0), ThrottleTable((1.0, 2.0), (0.0, 0.0))],
    ids=["tip-in at 0 %", "pulse at 0 %", "table of 0 % rows"],
)
def test_a_closed_throttle_is_engine_braking_as_a_tip_out(maneuver):
    """Guards against two rules: a 0 % table row gave ~0 N m, a tip-out -c_b omega."""
    after = [s for s in maneuver.segments(5.0) if s.t_start >= 1.0]
    assert after and all(s.mode == TorqueMode.BRAKING for s in after)
    assert [s.mode for s in TipOut().segments(5.0)] == [TorqueMode.STEADY, TorqueMode.BRAKING]


def test_a_ramp_from_zero_stays_on_the_map():
    modes = [s.mode for s in ThrottleRamp(throttle_from=0.0).segments(5.0)]
    assert modes == [TorqueMode.STEADY, TorqueMode.MAP, TorqueMode.MAP]
    table = ThrottleTable((1.0, 2.0, 3.0), (0.0, 50.0, 0.0)).segments(5.0)
    assert [s.mode for s in table] == [TorqueMode.STEADY, TorqueMode.MAP, TorqueMode.MAP,
                                       TorqueMode.BRAKING]
