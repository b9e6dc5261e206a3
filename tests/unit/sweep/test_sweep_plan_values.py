"""One sweep plan serves every parameter set of its structure, and only those.

A sweep kernel read from the plan stored with one parameter set and given the
values of another set of the same structure must give what the kernel of a model
built from the other set gives; a set of another structure (an absent stiffness, a
zero mass, a road load switched off, another engine map), another model, gear or
monitors must have another plan.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from numpy.testing import assert_allclose

import drivetrain.cache
import drivetrain.models
from drivetrain.models import MODEL_NAMES, build_model
from drivetrain.parameters import load_vehicle
from drivetrain.sweep import list_design, run_sweep
from drivetrain.sweep.kernel import SweepSettings, kernel_from_plan, sweep_kernel
from drivetrain.sweep.plan import sweep_plan_key
from parameter_sets import RICH, STRUCTURAL, structural_pair, variants

MODEL = "clutch-driveshaft"
SHORT = dict(t_end=2.0)
#: Every compliance of :data:`RICH`, without its road loads (a sweep's batch numerics
#: need a linear model without forcing terms).
COMPLIANT = {k: v for k, v in RICH.items() if not k.startswith("vehicle.")}


@pytest.fixture
def no_plans(monkeypatch):
    """The session's cache without plans, and no kernel read from a plan yet."""
    from drivetrain.cache import cache_dir

    shutil.rmtree(cache_dir() / "plans", ignore_errors=True)
    drivetrain.cache.forget("sweep kernels")
    yield
    drivetrain.cache.forget("sweep kernels")


def _close(got, want, what):
    assert_allclose(got, want, rtol=1e-10, atol=1e-10 * max(1.0, float(np.max(np.abs(want)))),
                    err_msg=what)


@pytest.mark.parametrize("rich", [False, True], ids=["textbook", "compliant"])
@pytest.mark.parametrize("name", MODEL_NAMES)
def test_a_plan_with_other_values_equals_a_kernel_built_with_them(name, rich, no_plans):
    """Parameter rows, steady states and state matrices of variants (what a sweep's
    modes and initial states come from) from the stored plan with a new set's values
    equal those of a kernel of a model built from that set."""
    base = load_vehicle("textbook")
    if rich:
        base = base.with_overrides(COMPLIANT)
    first = sweep_kernel(build_model(name, base, 2))
    settings = SweepSettings(v0=8.0, **SHORT)
    names = ("engine.inertia", "vehicle.mass")
    for k, vehicle in enumerate(variants(base, rich, 3, seed=len(name) + 10 * rich)):
        from_plan = kernel_from_plan(name, vehicle, 2)
        assert from_plan is not None and from_plan.model is None
        assert from_plan.plan == first.plan
        built = sweep_kernel(build_model(name, vehicle, 2))
        assert from_plan.columns == built.columns
        _close(from_plan.batch.base, built.batch.base, "column values")
        rng = np.random.default_rng(k)
        values = np.column_stack([vehicle.get(n) * rng.uniform(0.5, 2.0, 4) for n in names])
        for got, want, what in zip(from_plan.prepare(names, values, settings),
                                   built.prepare(names, values, settings),
                                   ("initial states", "segment parameters", "state matrices"),
                                   strict=True):
            _close(got, want, what)


def test_a_sweep_with_a_new_base_value_equals_a_sweep_of_the_built_model(no_plans, monkeypatch):
    """The whole sweep (modes, response figures, a kept history) with random base
    values of the stored plan's structure, against the kernel of a freshly built model."""
    design = list_design({"driveshaft.damping": [150.0, 260.0], "vehicle.mass": [1100.0, 1600.0]})
    run_sweep(design, MODEL, progress=False, **SHORT)  # stores the plan of the textbook set
    textbook = load_vehicle("textbook")
    rng = np.random.default_rng(11)
    sets = []
    for _ in range(2):
        sets.append({n: textbook.get(n) * float(rng.uniform(0.5, 2.0))
                     for n in ("clutch.stiffness", "clutch.damping", "engine.inertia",
                               "wheel.radius", "engine.braking_coefficient")})
    built = [run_sweep(design, build_model(MODEL, textbook.with_overrides(s)),
                       keep_histories=[1], progress=False, **SHORT) for s in sets]

    def fail(*args, **kwargs):
        raise AssertionError("the model must not be built when its structure has a plan")

    monkeypatch.setattr(drivetrain.models, "build_model", fail)
    for overrides, want in zip(sets, built, strict=True):
        got = run_sweep(design, MODEL, overrides=overrides, keep_histories=[1], progress=False,
                        **SHORT)
        assert list(got.outputs) == list(want.outputs)
        for column in want.outputs:
            _close(got.outputs[column], want.outputs[column], column)
        assert np.all(got.status == 0) and np.array_equal(got.status, want.status)
        for signal, values in want.history(1).outputs.items():
            _close(got.history(1).outputs[signal], values, signal)
    # and the figures do depend on the base values
    assert not np.allclose(built[0].outputs["shuffle_frequency"],
                           built[1].outputs["shuffle_frequency"])


@pytest.mark.parametrize("change", STRUCTURAL, ids=lambda c: next(iter(c)))
def test_a_change_of_structure_changes_the_sweep_plan_key(change):
    base, changed = structural_pair(load_vehicle("textbook").with_overrides(RICH), change)
    for name in ("clutch-driveshaft", "full"):
        assert sweep_plan_key(name, changed, 1) != sweep_plan_key(name, base, 1)


def test_another_model_gear_or_monitors_has_another_sweep_plan_key():
    vehicle = load_vehicle("textbook")
    keys = {sweep_plan_key(MODEL, vehicle, 1), sweep_plan_key(MODEL, vehicle, 2),
            sweep_plan_key("full", vehicle, 1),
            sweep_plan_key(MODEL, vehicle, 1, monitors=("vehicle_acceleration",))}
    assert len(keys) == 4
    # another vehicle file of the same structure: the same plan
    other = vehicle.with_overrides({"vehicle.mass": 1750.0, "driveshaft.stiffness": 9.1e3})
    assert sweep_plan_key(MODEL, other, 1) == sweep_plan_key(MODEL, vehicle, 1)


def test_a_stored_plan_does_not_serve_another_structure(no_plans):
    """A rigid tyre after a compliant one: no plan (the model is built), not the
    compliant plan with its tyre states."""
    compliant = load_vehicle("textbook").with_overrides({"wheel.tyre_stiffness": 2e5})
    kernel = sweep_kernel(build_model("straight-ahead", compliant, 1))
    assert "q_wheel.tyre" in kernel.state_names
    rigid = compliant.with_overrides({"wheel.tyre_stiffness": None})
    assert kernel_from_plan("straight-ahead", rigid, 1) is None
    stiffer = compliant.with_overrides({"wheel.tyre_stiffness": 4e5})
    again = kernel_from_plan("straight-ahead", stiffer, 1)
    assert again is not None and again.plan == kernel.plan
    (col, scale), = again.plan.sources["wheel.tyre_stiffness"]
    assert again.batch.base[col] == scale * 4e5
    assert kernel.batch.base[col] == scale * 2e5
