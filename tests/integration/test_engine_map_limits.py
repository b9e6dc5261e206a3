"""The engine outside its torque map: refused at the start, limited and reported in a run.

Every path applies the one governed law (scipy, the compiled kernel, the non-linear
simulation, sweeps) and reports the same excursions.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.engine import EngineTorqueMap
from drivetrain.errors import ParameterError
from drivetrain.models import build_model
from drivetrain.nonlinear import (
    ClutchFrictionParameters,
)
from drivetrain.simulation import Launch, TipIn, TipOut, simulate
from drivetrain.sweep import make_design, parse_vary, run_sweep

RPM = 30.0 / math.pi
MODEL = build_model("clutch-driveshaft")
MAP = EngineTorqueMap.from_vehicle(MODEL.vehicle)
LOW, HIGH = MAP.speed_range


@pytest.fixture(scope="module")
def limited():
    """Full throttle from 12 m/s in gear 1: the engine reaches 5300 rpm after 1.4 s."""
    return simulate(MODEL, TipIn(), v0=12.0, t_end=5.0)


@pytest.mark.parametrize("v0, rpm", [(50.0, 19099), (0.0, 0)])
def test_a_start_outside_the_map_is_refused(v0, rpm):
    """Guards against --v0 50 at 19,099 rpm (-842 N m) and --v0 0 at 0 rpm (55 N m)."""
    for maneuver in (TipIn(), TipOut()):
        with pytest.raises(ParameterError, match=rf"at {rpm} rpm, outside its map's 1000-5300 rpm"):
            simulate(MODEL, maneuver, v0=v0)
    nonlinear = build_model("clutch-driveshaft", lash={"driveshaft": 0.05})
    with pytest.raises(ParameterError, match="--maneuver launch"):
        simulate(nonlinear, TipIn(), v0=v0)


def test_the_rev_limiter_holds_the_engine_in_its_band(limited):
    rpm = limited["engine_speed"] * RPM
    assert 5300.0 < rpm.max() < 5400.0  # inside the fuel cut's band, never beyond it
    (above,) = limited.map_excursions
    assert above.kind == "above" and above.limit == pytest.approx(HIGH)
    first = limited.time[np.argmax(limited["engine_speed"] > HIGH * (1 + 1e-9))]
    assert above.t_start == pytest.approx(first) and above.t_end == pytest.approx(5.0)
    assert above.extreme_speed == pytest.approx(limited["engine_speed"].max())


def test_at_the_limiter_the_engine_torque_balances_the_road_load(limited):
    """Quasi-steady at the limit: the torque is what the steady state at that speed needs."""
    v_end = float(limited["vehicle_speed"][-1])
    assert abs(limited["vehicle_acceleration"][-1]) < 0.01
    steady = MODEL.steady_state(v_end)
    assert_allclose(limited["engine_torque"][-1], steady.engine_torque, rtol=0.02)
    assert_allclose(limited["engine_speed"][-1], steady.outputs["engine_speed"], rtol=1e-3)


def test_compiled_kernel_applies_the_same_limiter(limited):
    compiled = simulate(MODEL, TipIn(), v0=12.0, t_end=5.0, solver="dopri5")
    assert_allclose(compiled["engine_speed"], limited["engine_speed"], rtol=1e-6)
    assert [(e.kind, e.t_start) for e in compiled.map_excursions] == [
        (e.kind, e.t_start) for e in limited.map_excursions
    ]


def test_chapter_tip_in_stays_inside_the_map():
    """Examples 6.5.1-6.5.3 (gear 1, 5 m/s, 5 s): nothing to report, nothing changed."""
    assert simulate(MODEL, TipIn(), v0=5.0, t_end=5.0).map_excursions == ()


def test_launch_from_idle_reports_its_time_below_the_map():
    """The engine idles at 800 rpm, below the 1000 rpm table: a launch runs there at first."""
    model = build_model("clutch-driveshaft", clutch_friction=ClutchFrictionParameters())
    launch = Launch(throttle=40.0, t_step=0.2, clutch_start=0.3, clutch_duration=1.5)
    result = simulate(model, launch, t_end=3.0)
    below = [e for e in result.map_excursions if e.kind == "below"]
    assert below and below[0].t_start == pytest.approx(0.2)
    assert below[0].extreme_speed == pytest.approx(launch.idle_speed, rel=1e-3)
    assert all(e.kind == "below" for e in result.map_excursions)
    # the figures of docs/nonlinear.md: lock-up at 1.461 s, 7328 J in the faces
    assert result.lock_up_time == pytest.approx(1.461, abs=1e-3)
    assert result.clutch_slip_energy == pytest.approx(7328.0, rel=1e-3)


def test_sweep_flags_each_variant_that_left_the_map():
    design = make_design([parse_vary("clutch.stiffness=400,800")], "list")
    inside = run_sweep(design, v0=5.0, t_end=3.0)
    limited = run_sweep(design, v0=12.0, t_end=3.0, keep_histories=[0])
    assert_allclose(inside.column("left_engine_map"), [0.0, 0.0])
    assert_allclose(limited.column("left_engine_map"), [1.0, 1.0])
    assert "left_engine_map [-]" in limited.to_dataframe().columns
    # the kept history reports the excursion the scipy run of the same variant finds
    variant = build_model(overrides={"clutch.stiffness": 400.0})
    reference = simulate(variant, TipIn(), v0=12.0, t_end=3.0)
    (kept,) = limited.histories[0].map_excursions
    assert kept.kind == "above"
    assert kept.t_start == pytest.approx(reference.map_excursions[0].t_start, abs=2e-3)
