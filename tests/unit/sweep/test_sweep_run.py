"""In-process sweeps against single scipy simulations and the modes of rebuilt models.

Each variant of a sweep is rebuilt here as its own model (``build_model`` with the
variant's values as overrides), simulated with the reference scipy path and
analysed with :func:`drivetrain.linear.modes`; the sweep's per-variant figures,
computed inside the compiled batch kernel from parameter matrices, must agree.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.errors import ParameterError
from drivetrain.linear import modes, modes_batch
from drivetrain.models import build_model
from drivetrain.simulation import Scipy, TipIn, TipOut, simulate
from drivetrain.sweep import list_design, run_sweep
from drivetrain.sweep.kernel import SweepSettings, oscillatory_modes
from figures_reference import first_cycle

MODEL = "clutch-driveshaft"
VARIANTS = {
    "clutch.stiffness": [350.0, 500.0, 650.0],
    "driveshaft.damping": [150.0, 260.0, 200.0],
    "vehicle.mass": [1100.0, 1200.0, 1500.0],
}
TOL = dict(rtol=1e-9, atol=1e-12)


def overrides(i):
    return {k: v[i] for k, v in VARIANTS.items()}


@pytest.fixture(scope="module")
def sweep():
    return run_sweep(list_design(VARIANTS), MODEL, keep_histories=[1], progress=False, **TOL)


@pytest.fixture(scope="module")
def references():
    out = []
    for i in range(3):
        model = build_model(MODEL, overrides=overrides(i))
        out.append((model, simulate(model, TipIn(), **TOL)))
    return out


def test_response_figures_equal_single_scipy_simulations(sweep, references):
    for i, (_, ref) in enumerate(references):
        t, a = ref.time, ref.outputs["vehicle_acceleration"]
        scale = np.max(np.abs(a))
        out = {k: v[i] for k, v in sweep.outputs.items()}
        assert sweep.status[i] == 0
        assert_allclose(out["peak_acceleration"], a.max(), rtol=1e-6)
        assert_allclose(out["min_acceleration"], a.min(), rtol=0, atol=1e-6 * scale)
        assert_allclose(out["final_acceleration"], a[-1], rtol=1e-6)
        assert_allclose(out["peak_time"], t[np.argmax(a)], rtol=0, atol=1.5e-3)
        assert_allclose(out["first_cycle_p2p"], first_cycle(t, a, 1.0), rtol=1e-5)
        assert_allclose(out["final_vehicle_speed"], ref.outputs["vehicle_speed"][-1], rtol=1e-8)
        for name in ("clutch_twist", "driveshaft_twist"):
            assert_allclose(
                out[f"peak_{name}"], np.max(np.abs(ref.outputs[name])), rtol=1e-6
            )


def test_modes_equal_those_of_rebuilt_models(sweep, references):
    for i, (model, _) in enumerate(references):
        m = modes(model.state_space())
        osc = np.abs(m.damping_ratio) < 1
        wn = m.natural_frequency[osc][::2]  # a conjugate pair gives two rows
        zeta = m.damping_ratio[osc][::2]
        assert_allclose(sweep.outputs["shuffle_frequency"][i], wn[0] / (2 * np.pi), rtol=1e-9)
        assert_allclose(sweep.outputs["shuffle_damping_ratio"][i], zeta[0], rtol=1e-9)
        if len(wn) > 1:
            assert_allclose(sweep.outputs["mode2_frequency"][i], wn[1] / (2 * np.pi), rtol=1e-9)
        else:
            assert np.isnan(sweep.outputs["mode2_frequency"][i])


def test_kept_history_equals_the_scipy_run(sweep, references):
    assert set(sweep.histories) == {1}
    h = sweep.history(1)
    _, ref = references[1]
    assert_allclose(h.time, ref.time, rtol=0, atol=1e-12)
    for name in ("engine_speed", "clutch_twist", "driveshaft_twist", "vehicle_acceleration"):
        scale = np.max(np.abs(ref.outputs[name]))
        assert_allclose(h.outputs[name], ref.outputs[name], rtol=0, atol=1e-6 * scale)
    assert h.info["parameters"] == overrides(1)
    with pytest.raises(ParameterError, match="no time history"):
        sweep.history(0)


def test_table_has_units_and_one_row_per_variant(sweep):
    df = sweep.to_dataframe()
    assert len(df) == 3
    assert "clutch.stiffness [N m/rad]" in df.columns
    assert "shuffle_frequency [Hz]" in df.columns
    assert "peak_acceleration [m/s^2]" in df.columns
    assert_allclose(df["vehicle.mass [kg]"], VARIANTS["vehicle.mass"], rtol=0)


def test_table_twists_are_degrees_of_the_scipy_runs(sweep, references):
    """The table shows the peak twists in degrees (the CSV convention of ``simulate``):
    180/pi times the largest |twist| [rad] of each variant's own scipy simulation."""
    df = sweep.to_dataframe()
    for name in ("clutch_twist", "driveshaft_twist"):
        expected = [math.degrees(np.max(np.abs(ref.outputs[name]))) for _, ref in references]
        assert_allclose(df[f"peak_{name} [deg]"], expected, rtol=1e-6)
        assert sweep.units[f"peak_{name}"] == "rad"


def test_chunks_do_not_change_the_results(sweep):
    again = run_sweep(list_design(VARIANTS), MODEL, chunk_size=2, num_threads=1,
                      progress=False, **TOL)
    for k, v in sweep.outputs.items():
        assert_allclose(again.outputs[k], v, rtol=1e-12, equal_nan=True)


def test_tip_out_with_the_braking_coefficient_varied():
    values = [0.05, 0.4]
    res = run_sweep(list_design({"engine.braking_coefficient": values}), MODEL,
                    maneuver=TipOut(), progress=False, **TOL)
    for i, c_b in enumerate(values):
        model = build_model(MODEL, overrides={"engine.braking_coefficient": c_b})
        ref = simulate(model, TipOut(), **TOL).outputs["vehicle_acceleration"]
        assert_allclose(res.outputs["min_acceleration"][i], ref.min(), rtol=1e-6)
        assert_allclose(res.outputs["final_acceleration"][i], ref[-1], rtol=1e-6)
    # stronger engine braking decelerates harder (Problem 6.9)
    assert res.outputs["min_acceleration"][1] < res.outputs["min_acceleration"][0]


def test_figures_start_at_the_last_grid_point_before_the_event():
    # The event between grid points: the figures start at the grid point before it,
    # still in the steady state, so a tip-out's largest acceleration is the steady
    # one before the event, as on the whole grid of a single simulation.
    settings = SweepSettings(maneuver=TipOut(t_step=1.0005), rtol=1e-9, atol=1e-12)
    t = settings.figure_times()
    assert_allclose(t[0], 1.0, rtol=0, atol=1e-12)
    assert_allclose(t[1] - t[0], 1e-3, rtol=1e-9)
    assert_allclose(t[-1], 5.0, rtol=0, atol=1e-12)
    assert_allclose(SweepSettings().figure_times()[0], 1.0, rtol=0, atol=1e-12)
    res = run_sweep(list_design({"clutch.stiffness": [400.0]}), MODEL,
                    maneuver=TipOut(t_step=1.0005), progress=False, rtol=1e-9, atol=1e-12)
    ref = simulate(build_model(MODEL, overrides={"clutch.stiffness": 400.0}),
                   TipOut(t_step=1.0005), **TOL)
    a = ref.outputs["vehicle_acceleration"]
    scale = np.max(np.abs(a))
    assert ref.time[np.argmax(a)] < 1.0005  # the largest value is before the event
    assert_allclose(res.outputs["peak_acceleration"][0], a.max(), rtol=0, atol=1e-8 * scale)
    assert_allclose(res.outputs["min_acceleration"][0], a.min(), rtol=1e-6)


def test_failed_variants_get_a_status_and_nan_figures():
    res = run_sweep(list_design({"clutch.stiffness": [400.0, 600.0]}), MODEL, max_steps=5,
                    progress=False)
    assert np.all(res.status == 1) and res.n_failed == 2
    assert np.all(np.isnan(res.outputs["peak_acceleration"]))
    # the modes come from the state matrices, not the integration
    assert np.all(np.isfinite(res.outputs["shuffle_frequency"]))


def test_parameters_the_model_does_not_have_fail_before_computing():
    with pytest.raises(ParameterError, match="cannot be varied in model 'driveshaft'"):
        run_sweep(list_design({"clutch.stiffness": [400.0]}), "driveshaft", progress=False)


def test_bad_arguments_are_refused():
    design = list_design({"clutch.stiffness": [400.0, 500.0]})
    with pytest.raises(ParameterError, match="variant indices from 0 to 1"):
        run_sweep(design, MODEL, keep_histories=[2], progress=False)
    with pytest.raises(ParameterError, match="already has them"):
        run_sweep(design, build_model(MODEL), gear=2, progress=False)
    with pytest.raises(ParameterError, match="must be a Design"):
        run_sweep({"clutch.stiffness": [1.0]}, MODEL)
    with pytest.raises(ParameterError, match="solver = 'euler'.*dopri5, rosenbrock, auto"):
        run_sweep(design, MODEL, solver="euler")
    with pytest.raises(ParameterError, match="compiled solver is needed"):
        run_sweep(design, MODEL, solver=Scipy("LSODA"))


def test_no_progress_bar_off_a_terminal(capsys):
    run_sweep(list_design({"clutch.stiffness": [400.0]}), MODEL)
    out, err = capsys.readouterr()
    assert out == "" and err == ""


def test_oscillatory_modes_agree_with_modes_batch():
    rng = np.random.default_rng(4)
    A = rng.normal(size=(200, 6, 6))
    freq, damp = oscillatory_modes(A, 3)
    wn, zeta = modes_batch(A)
    for v in range(len(A)):
        osc = np.abs(zeta[v]) < 1 - 1e-12
        w, z = wn[v][osc][::2], zeta[v][osc][::2]
        k = min(len(w), 3)
        assert_allclose(freq[v, :k], w[:k], rtol=1e-12)
        assert_allclose(damp[v, :k], z[:k], rtol=1e-10, atol=1e-12)
        assert np.all(np.isnan(freq[v, k:]))


def test_history_metrics_equal_those_of_the_scipy_run(sweep, references):
    df = sweep.history_metrics()
    assert list(df.index) == [1]
    ref = references[1][1].metrics
    names = type(ref).column_names()
    fields = ("first_peak_acceleration", "first_cycle_peak_to_peak", "shuffle_frequency",
              "damping_ratio", "response_delay", "vdv")
    for field in fields:
        assert_allclose(df[names[field]].iloc[0], getattr(ref, field), rtol=1e-4,
                        err_msg=field)
