"""A run with a compiled solver is one variant of the kernel its model's sweeps run.

One generated module and one machine code per model structure: ``simulate(...,
solver=Dopri5())`` integrates with the batch kernel of the sweep kernel
(:func:`drivetrain.sweep.kernel.model_kernel`), so a sweep after it compiles nothing,
and a named model's numeric system runs it from the stored plans, without sympy.
"""

import os
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.compiled import CompiledSystem
from drivetrain.errors import SimulationError
from drivetrain.models import build_model
from drivetrain.models.system import numeric_model
from drivetrain.simulation import Dopri5, TipIn, TipOut, simulate
from drivetrain.sweep import grid_design, run_sweep
from drivetrain.sweep.kernel import model_kernel, sweep_kernel

MODEL = "clutch-driveshaft"


@pytest.fixture(scope="module")
def model():
    return build_model(MODEL)


def test_the_run_is_a_variant_of_the_sweep_kernel(model, monkeypatch):
    assert model_kernel(model).system.source == sweep_kernel(model).system.source

    def single(*args, **kwargs):
        raise AssertionError("a compiled run called the single-run kernel")

    monkeypatch.setattr(CompiledSystem, "simulate", single)
    run = simulate(model, TipOut(), solver=Dopri5(), rtol=1e-8, atol=1e-10)
    design = grid_design({"clutch.stiffness": [model.vehicle.clutch.stiffness]})
    kept = run_sweep(design, model, maneuver=TipOut(), rtol=1e-8, atol=1e-10,
                     keep_histories=1).histories[0]
    for name in ("vehicle_acceleration", "engine_speed", "clutch_twist"):
        # the same integrator; the two start from steady states solved by two routes
        # (Newton on the model, the batch solve of the sweep), whose difference drifts
        # before the event by up to a part in 1e7 of the response
        assert_allclose(run.outputs[name], kept.outputs[name], rtol=1e-7,
                        atol=1e-7 * np.max(np.abs(kept.outputs[name])))
    assert run.info["steps"] > 0 and run.info["solver"] == Dopri5()


def test_a_named_models_numeric_system_runs_the_same_kernel(model):
    a = simulate(model, TipIn(), solver=Dopri5())
    b = simulate(numeric_model(MODEL), TipIn(), solver=Dopri5())
    np.testing.assert_array_equal(a.outputs["vehicle_acceleration"],
                                  b.outputs["vehicle_acceleration"])
    scipy = simulate(model, TipIn())
    assert_allclose(a.outputs["vehicle_acceleration"], scipy.outputs["vehicle_acceleration"],
                    atol=2e-5)


def test_a_failed_run_says_when_and_where(model):
    with pytest.raises(SimulationError, match=r"too many steps .* at t=.* in segment 1"):
        simulate(model, TipIn(), solver=Dopri5(), max_steps=40)


def test_a_custom_chains_numeric_system_is_refused_with_the_reason(custom_chain):
    from drivetrain.errors import ParameterError

    with pytest.raises(ParameterError, match="custom chain: pass the model itself"):
        simulate(custom_chain.numeric, TipIn(), solver=Dopri5())


def test_a_warm_compiled_command_imports_no_sympy(model, tmp_path):
    simulate(model, TipIn(), solver=Dopri5())  # the kernel and its plan are in the cache
    env = dict(os.environ, MPLBACKEND="Agg")  # this worker's cache directory

    def command():
        proc = subprocess.run(
            [sys.executable, "-X", "importtime", "-m", "drivetrain.cli.main", "simulate",
             "--solver", "dopri5", "--out", "f.csv"],
            cwd=tmp_path, env=env, capture_output=True, text=True,
        )
        assert proc.returncode == 0, proc.stderr[-2000:]
        return {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines()
                if line.startswith("import time:")}

    command()  # stores the model plan, if no test did
    warm = command()
    assert "sympy" not in warm and "numba" in warm


def test_a_variant_of_a_named_graph_is_not_taken_for_the_named_model():
    """A DrivelineModel of a named model's graph with lash (a clutch phase of a model
    with regimes) is not what ``build_model(name)`` builds: a controller run refuses it
    rather than running the standard model in its place."""
    from drivetrain.control import AntiJerkController
    from drivetrain.errors import ParameterError

    phase = build_model(MODEL, lash={"driveshaft": 0.05}).regimes.phase_model()
    assert not phase.named and build_model(MODEL).named
    with pytest.raises(ParameterError, match="named models"):
        simulate(phase, TipIn(), t_end=1.5, controller=AntiJerkController(1.0, 0.05))
