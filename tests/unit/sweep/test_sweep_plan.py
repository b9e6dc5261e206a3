"""Stored sweep plans: a later sweep starts from plain data, without sympy, with the same results.

The first sweep of a named model stores the plan of its structure in the cache; a
later one of the same structure (other values too) reads it back instead of
building the model.  The two paths must give the same
numbers to the last bit, a process that starts from the plan must not import sympy,
and a plan that cannot be used must only cost the time of building the model.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import drivetrain.cache
import drivetrain.models
import drivetrain.sweep.kernel as kernel_module
from drivetrain.cache import entry_path
from drivetrain.cli.main import main
from drivetrain.models import DrivelineModel, build_model, load_custom_model
from drivetrain.models.library import assemble_model
from drivetrain.models.plans import load_plan, store_plan
from drivetrain.parameters import load_vehicle
from drivetrain.sweep import list_design, run_sweep
from drivetrain.sweep.kernel import kernel_from_plan
from drivetrain.sweep.plan import SweepPlan, sweep_plan_key

MODEL = "clutch-driveshaft"
VARIANTS = {"clutch.stiffness": [350.0, 650.0], "driveshaft.damping": [150.0, 260.0]}
SHORT = dict(t_end=2.0)
RWD = Path(__file__).resolve().parents[3] / "examples" / "rwd_propshaft.toml"


@pytest.fixture(scope="module")
def kernel_dir():
    """The session's cache directory (numba compiles the kernel once); plans are removed."""
    return Path(os.environ["DRIVETRAIN_CACHE_DIR"])


@pytest.fixture
def cache_dir(kernel_dir, monkeypatch):
    shutil.rmtree(kernel_dir / "plans", ignore_errors=True)
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(kernel_dir))
    monkeypatch.setattr(drivetrain.cache, "_SAID", set())
    # as in a new process: no kernel read from a plan yet
    drivetrain.cache.forget("sweep kernels")
    return kernel_dir


def plan_path(key):
    return entry_path("plans", key)


def _forbid_building(monkeypatch):
    def fail(*args, **kwargs):
        raise AssertionError("the model must not be built when its plan is stored")

    monkeypatch.setattr(drivetrain.models, "build_model", fail)


def _assert_same(a, b):
    assert list(a.outputs) == list(b.outputs)
    for name in a.outputs:
        assert_array_equal(a.outputs[name], b.outputs[name], err_msg=name)
    assert_array_equal(a.status, b.status)
    assert_array_equal(a.n_steps, b.n_steps)
    assert sorted(a.histories) == sorted(b.histories)
    for i in a.histories:
        for name, values in a.history(i).outputs.items():
            assert_array_equal(values, b.history(i).outputs[name], err_msg=name)


def test_the_stored_plan_gives_the_results_of_the_built_model_bit_for_bit(cache_dir, monkeypatch):
    design = list_design(VARIANTS)
    cold = run_sweep(design, MODEL, keep_histories=[1], progress=False, **SHORT)
    key = sweep_plan_key(MODEL, load_vehicle("textbook"), 1)
    assert plan_path(key).is_file()
    _forbid_building(monkeypatch)
    kernel = kernel_from_plan(MODEL)
    assert kernel is not None and kernel.model is None
    warm = run_sweep(design, MODEL, keep_histories=[1], progress=False, **SHORT)
    _assert_same(warm, cold)
    assert warm.info["model"] == MODEL and warm.info["vehicle"] == "textbook"
    assert warm.history(1).units == cold.history(1).units
    # the kernel's base values are the parameter set's: the clutch column holds k_C
    (col, scale), = kernel.plan.sources["clutch.stiffness"]
    assert_allclose(kernel.batch.base[col], scale * load_vehicle("textbook").clutch.stiffness,
                    rtol=0)


def test_other_values_share_the_plan_and_another_gear_has_its_own(cache_dir):
    textbook = load_vehicle("textbook")
    stiffer = textbook.with_overrides({"clutch.stiffness": 800.0})
    keys = {
        sweep_plan_key(MODEL, textbook, 1),
        sweep_plan_key(MODEL, textbook, 2),
        sweep_plan_key("clutch", textbook, 1),
        sweep_plan_key(MODEL, textbook, 1, monitors=("vehicle_acceleration",)),
    }
    assert len(keys) == 4
    assert sweep_plan_key(MODEL, stiffer, 1) == sweep_plan_key(MODEL, textbook, 1)

    run_sweep(list_design({"driveshaft.damping": [200.0]}), MODEL, gear=2,
              overrides={"clutch.stiffness": 800.0}, progress=False, **SHORT)
    assert kernel_from_plan(MODEL, overrides={"clutch.stiffness": 800.0}) is None  # gear 1
    stiff = kernel_from_plan(MODEL, gear=2, overrides={"clutch.stiffness": 800.0})
    assert stiff is not None and stiff.gear == 2
    # the same plan with the values of the other set, read from it
    kernel = kernel_from_plan(MODEL, gear=2)
    assert kernel is not None and kernel.plan is stiff.plan
    (col, _), = kernel.plan.sources["clutch.stiffness"]
    assert stiff.batch.base[col] == 800.0
    assert kernel.batch.base[col] == textbook.clutch.stiffness


def test_a_corrupt_plan_falls_back_to_building_the_model(cache_dir, capsys):
    design = list_design(VARIANTS)
    cold = run_sweep(design, MODEL, progress=False, **SHORT)
    key = sweep_plan_key(MODEL, load_vehicle("textbook"), 1)
    plan_path(key).write_bytes(b"\x80\x05not a plan")
    drivetrain.cache.forget("sweep kernels")
    assert kernel_from_plan(MODEL) is None
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "discarded a corrupt cache entry (plans/" in err
    again = run_sweep(design, MODEL, progress=False, **SHORT)
    _assert_same(again, cold)
    # building the model stored a readable plan again
    assert load_plan(SweepPlan, key) is not None


def test_a_plan_with_unusable_data_is_not_used(cache_dir, capsys):
    run_sweep(list_design(VARIANTS), MODEL, progress=False, **SHORT)
    key = sweep_plan_key(MODEL, load_vehicle("textbook"), 1)
    plan = load_plan(SweepPlan, key)
    store_plan(key, dataclasses.replace(plan, matrix_source="def broken(:"))
    drivetrain.cache.forget("sweep kernels")
    assert kernel_from_plan(MODEL) is None
    assert "plans/" in capsys.readouterr().err
    assert load_plan(SweepPlan, key) is None  # discarded: the next sweep stores a good one


def test_models_with_another_graph_leave_no_plan():
    """Guards against a plan under a model's name that holds another graph's numbers."""
    textbook = load_vehicle("textbook")
    assert kernel_module._is_named(build_model(MODEL))
    stiffer = textbook.with_overrides({"clutch.stiffness": 800.0})
    mixed = DrivelineModel(MODEL, textbook, 1, assembly=assemble_model(MODEL, stiffer, 1))
    assert not kernel_module._is_named(mixed)
    assert not kernel_module._is_named(load_custom_model(RWD))


def test_command_line_errors_are_the_same_from_a_plan(cache_dir, capsys, tmp_path):
    out = tmp_path / "s.parquet"
    # the model of the other sweep tests: its kernel is compiled once for all of them
    args = ["sweep", "--model", MODEL, "--t-end", "2", "--out", str(out), "--quiet"]
    assert main([*args, "--vary", "driveshaft.damping=150,250"]) == 0
    assert kernel_from_plan(MODEL) is not None
    os.unlink(out)
    capsys.readouterr()
    assert main([*args, "--vary", "wheel.tyre_damping=1,2"]) == 2
    _, err = capsys.readouterr()
    assert err.startswith("drivetrain sweep: error: ") and err.count("\n") == 1
    assert f"cannot be varied in model '{MODEL}'" in err
    assert main([*args, "--vary", "driveshaft.damping=1,2", "--vary", "vehicle.mass=1e3,2e3",
                 "--heatmap", str(tmp_path / "h.png"), "--heatmap-output", "peak_jerk"]) == 2
    _, err = capsys.readouterr()
    assert f"'peak_jerk' is not an output of model '{MODEL}'" in err
    assert os.listdir(tmp_path) == []


_CHILD = """
import json, sys
from drivetrain.cli.main import main
rc = main(["sweep", "--quiet", "--out", sys.argv[1], "--t-end", "2",
           "--vary", "clutch.stiffness=350,650", "--vary", "driveshaft.damping=150,260"])
print(json.dumps({"rc": rc, "sympy": "sympy" in sys.modules}))
"""


def test_a_process_started_with_the_plan_does_not_import_sympy(cache_dir, tmp_path):
    import pyarrow.parquet as pq

    env = dict(os.environ, PYTHONWARNINGS="ignore")
    runs = []
    for name in ("cold.parquet", "warm.parquet"):
        proc = subprocess.run([sys.executable, "-c", _CHILD, str(tmp_path / name)],
                              capture_output=True, text=True, env=env, timeout=300, check=False)
        assert proc.returncode == 0, proc.stderr
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    assert runs == [{"rc": 0, "sympy": True}, {"rc": 0, "sympy": False}]
    cold = pq.read_table(tmp_path / "cold.parquet")
    warm = pq.read_table(tmp_path / "warm.parquet")
    assert cold.column_names == warm.column_names
    for name in cold.column_names:
        assert_array_equal(np.asarray(warm[name]), np.asarray(cold[name]), err_msg=name)


def test_the_oldest_plans_beyond_the_limit_are_removed(cache_dir, monkeypatch):
    import os

    import drivetrain.models.plans as plan_module

    run_sweep(list_design(VARIANTS), MODEL, progress=False, **SHORT)
    key = sweep_plan_key(MODEL, load_vehicle("textbook"), 1)
    plan = load_plan(SweepPlan, key)
    monkeypatch.setattr(plan_module, "MAX_PLANS", 3)
    os.utime(plan_path(key), (999_999, 999_999))
    keys = [f"{i:032x}" for i in range(5)]
    for age, k in enumerate(keys):
        store_plan(k, plan)
        stamp = 1_000_000 + age  # written in this order, oldest first
        os.utime(plan_path(k), (stamp, stamp))
    names = sorted(p.stem for p in plan_path(key).parent.glob("*.json"))
    assert names == sorted(keys[-3:])  # the model's own, older plan went first
    assert load_plan(SweepPlan, keys[-1]) is not None
