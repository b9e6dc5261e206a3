"""Driveability metrics describe the manoeuvre, not the record length.

The same tip-in, ``drivetrain metrics --gear 1 --v0 5 --t-end T`` (textbook vehicle,
clutch-driveshaft model), gave damping ratios of 0.172 / 0.103 / none and settling
times of 1.19 / 3.46 s / none at T = 2.5 / 5 / 10 s while the settled acceleration
was taken from the last samples of a vehicle that keeps accelerating. Measured
about the rigid-body trend, every figure must agree across the three lengths:
within 3 %, frequency and damping within 5 % (the 10 s record is the reference).
"""

from __future__ import annotations

import json

import pytest
from numpy.testing import assert_allclose

from drivetrain.cli.main import main
from drivetrain.models import build_model
from drivetrain.simulation import TipIn, TipOut, simulate

T_ENDS = (2.5, 5.0)
REFERENCE_T_END = 10.0
WITHIN_3 = ("response_delay", "time_to_first_peak", "first_peak_acceleration",
            "overshoot_ratio", "first_cycle_peak_to_peak", "settling_time", "max_jerk",
            "vdv", "reference_acceleration")
WITHIN_5 = ("shuffle_frequency", "damping_ratio")


def assert_same_figures(short: dict, long: dict, where: str) -> None:
    for name in WITHIN_3:
        assert_allclose(short[name], long[name], rtol=0.03, err_msg=f"{where}: {name}")
    for name in WITHIN_5:
        assert_allclose(short[name], long[name], rtol=0.05, err_msg=f"{where}: {name}")
    assert short["settled"] and long["settled"], where


def cli_metrics(capsys, t_end: float) -> dict:
    rc = main(["metrics", "--gear", "1", "--v0", "5", "--t-end", str(t_end), "--json"])
    out, _ = capsys.readouterr()
    assert rc == 0
    return json.loads(out)["metrics"]


def test_the_metrics_command_gives_the_same_figures_at_every_record_length(capsys):
    long = cli_metrics(capsys, REFERENCE_T_END)
    for name in WITHIN_3 + WITHIN_5:
        assert long[name] is not None, name
    for t_end in T_ENDS:
        assert_same_figures(cli_metrics(capsys, t_end), long, f"t_end = {t_end} s")


@pytest.mark.parametrize("maneuver", [TipIn(), TipOut()], ids=["tip-in", "tip-out"])
@pytest.mark.parametrize("name", ["clutch", "driveshaft", "clutch-driveshaft"])
def test_chapter_models_give_the_same_figures_at_every_record_length(name, maneuver):
    model = build_model(name, "textbook", 1)
    long = simulate(model, maneuver, v0=5.0, t_end=REFERENCE_T_END).metrics.to_dict()
    for t_end in T_ENDS:
        short = simulate(model, maneuver, v0=5.0, t_end=t_end).metrics.to_dict()
        assert_same_figures(short, long, f"{name} {maneuver.name}, t_end = {t_end} s")


def test_lash_tip_in_figures_do_not_depend_on_the_record_length():
    """The non-linear runs measure against the same rigid-body trend: downhill, with
    the engine in overrun, the lash must close before the torque reaches the wheels,
    which delays the response behind the demanded change at any record length."""
    downhill = {"vehicle.grade": -0.03}
    model = build_model("clutch-driveshaft", "textbook", 1, downhill,
                        lash={"driveshaft": 0.05})
    long = simulate(model, TipIn(), v0=5.0, t_end=5.0).metrics.to_dict()
    short = simulate(model, TipIn(), v0=5.0, t_end=2.5).metrics.to_dict()
    assert_same_figures(short, long, "driveshaft lash 0.05 rad")
    plain = simulate(build_model("clutch-driveshaft", "textbook", 1, downhill), TipIn(),
                     v0=5.0, t_end=2.5).metrics
    assert long["response_delay"] > plain.response_delay + 0.02
