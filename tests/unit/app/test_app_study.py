"""The app's requests, controls and tables, without a server."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.app import Study
from drivetrain.app.figures import MAX_PLOT_POINTS, metric_rows, time_figure
from drivetrain.app.study import finite_list, number_value
from drivetrain.errors import ParameterError
from drivetrain.parameters import parameter_info


@pytest.fixture(scope="module")
def study():
    return Study()


@pytest.mark.parametrize("text", ["2*400", "1e3+1", "__import__('os')", "", "nan", "inf", True])
def test_number_value_takes_plain_finite_numbers_only(text):
    with pytest.raises(ParameterError, match="t_end"):
        number_value("t_end", text)


def test_number_value_reads_decimal_numbers():
    assert number_value("v0", " 1.5e1 ") == 15.0
    assert number_value("v0", 3) == 3.0


def test_a_control_for_every_number_parameter_the_model_binds(study):
    controls = {c.name: c for c in study.controls}
    bound = {b.dotted for b in study.baseline_model.assembly.bindings.values()}
    # the gear ratio is chosen with the gear: gearbox.ratios[1] has no box of its own
    assert set(controls) == {n for n in bound if "[" not in n} | {"engine.braking_coefficient"}
    stiffness = controls["clutch.stiffness"]
    info = parameter_info("clutch.stiffness")
    assert (stiffness.unit, stiffness.meaning, stiffness.symbol) == (
        info.unit, info.meaning, info.symbol)
    assert stiffness.value == 500.0 and stiffness.minimum == 0.0
    assert [c.component for c in study.controls][:2] == ["engine", "engine"]


def test_a_request_reads_the_manoeuvre_and_the_overrides(study):
    req = study.request([("maneuver", "pulse"), ("throttle", "40"), ("gear", "2"),
                         ("lash", "gearbox=0.02"), ("clutch.damping", 15.0)])
    assert (req.maneuver, req.throttle, req.gear, req.lash) == ("pulse", 40.0, 2,
                                                                {"gearbox": 0.02})
    assert study.parameters(req).get("clutch.damping") == 15.0
    assert study.default_request().t_end == 5.0


@pytest.mark.parametrize("query, text", [
    ({"maneuver": "table"}, "maneuver = 'table': expected one of tip-in, tip-out"),
    ({"gear": "1.5"}, "gear = '1.5': expected an integer"),
    ({"vehicle": "/etc/passwd"}, "vehicle = '/etc/passwd': expected a shipped parameter set"),
    ({"model": "x"}, "model = 'x': expected one of"),
])
def test_a_request_refuses_what_the_app_does_not_run(study, query, text):
    with pytest.raises(ParameterError, match=text.replace("(", r"\(")):
        study.request(query)


def test_finite_list_turns_nan_and_infinity_into_none():
    assert finite_list(np.array([1.0, np.nan, -np.inf, 2.5])) == [1.0, None, None, 2.5]


def test_metric_rows_give_the_change_against_the_baseline():
    rows = metric_rows({"vdv": 1.2, "settled": True}, {"vdv": 1.5, "settled": False},
                       {"vdv": "m/s^1.75"})
    assert rows[0][:4] == ["vdv", "m/s^1.75", "1.2", "1.5"]
    diff, pct, unit = rows[0][4].split()
    assert math.isclose(float(diff), -0.3, rel_tol=1e-9)
    assert (pct, unit) == ("(-20.0", "%)")
    assert rows[1] == ["settled", "", "yes", "no", "-"]


def test_the_time_plot_draws_the_run_thinned_and_the_baseline_beside(study):
    from drivetrain.simulation import TipIn, simulate

    model = study.model_of(study.default_request())
    result = simulate(model, TipIn(), v0=5.0, t_end=5.0)
    fig = time_figure(result, result)
    acc = [t for t in fig["data"] if t["meta"]["output"] == "vehicle_acceleration"]
    assert [t["meta"]["design"] for t in acc] == ["baseline", "current"]
    assert len(acc[1]["y"]) <= MAX_PLOT_POINTS
    # thinned by taking every k-th sample: the points lie on the run
    assert_allclose(acc[1]["y"], np.interp(acc[1]["x"], result.time,
                                           result["vehicle_acceleration"]), rtol=1e-12)
    drawn = {t["meta"]["output"] for t in fig["data"]}
    assert drawn == {"vehicle_acceleration", "engine_speed", "clutch_twist",
                     "driveshaft_twist", "engine_torque", "clutch_torque",
                     "driveshaft_torque"}


def test_the_kernels_a_first_start_compiles_are_named(study, monkeypatch):
    from drivetrain.compiled.system import CompiledSystem

    asked = []
    compiled = {"value": False}

    def needs_compiling(self, name):
        asked.append(name)
        return not compiled["value"]

    monkeypatch.setattr(CompiledSystem, "needs_compiling", needs_compiling)
    default = study.request({})
    # a new cache directory: the model's kernel and the rigid model's (the metrics'
    # trend), both the batch kernel a compiled run is one variant of
    assert study.kernels_to_compile(default) == ["clutch-driveshaft", "rigid"]
    assert asked == ["batch_dopri5", "batch_dopri5"]
    compiled["value"] = True
    assert study.kernels_to_compile(default) == []
    # a run with lash is the regime loop's: no kernel is asked about
    asked.clear()
    assert study.kernels_to_compile(study.request({"lash": "driveshaft=0.05"})) == []
    assert asked == []
