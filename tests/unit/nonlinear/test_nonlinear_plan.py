"""The plan of a non-linear model (nonlinear.model, nonlinear.numeric): a later process
runs the phases' stored numeric systems without deriving them, and gets the numbers
of a model built from its equations."""

import shutil

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.cache import cache_dir
from drivetrain.components.clutch_friction import ClutchFrictionParameters
from drivetrain.control import AntiJerkController
from drivetrain.nonlinear import build_nonlinear_model
from drivetrain.simulation import Launch, TipIn, simulate

LASH = {"driveshaft": 0.05}


def _fresh_cache(tmp_path, monkeypatch):
    """A cache directory with the session's derived equations and generated sources but
    no plans: a model built there derives its phases (as a new structure does)."""
    here = cache_dir()
    fresh = tmp_path / "cache"
    fresh.mkdir(mode=0o700, parents=True)
    for kind in ("equations", "sources"):
        if (here / kind).is_dir():
            shutil.copytree(here / kind, fresh / kind)
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(fresh))


CASES = {
    "lash": (dict(lash=LASH), TipIn(), {}, None),
    "antijerk": ({}, TipIn(), {}, (1.0, 0.05)),
    "launch": (dict(clutch_friction=ClutchFrictionParameters()), Launch(), {"v0": 0.0}, None),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_stored_plan_gives_the_numbers_of_a_fresh_build(tmp_path, monkeypatch, case):
    """The run of a model loaded from its plan (no phase derived in the process) equals
    the run of a model built where no plan was stored."""
    _fresh_cache(tmp_path, monkeypatch)
    options, maneuver, run, control = CASES[case]
    controller = None if control is None else AntiJerkController(*control)
    results = []
    for attempt in ("built", "from plan"):
        model = build_nonlinear_model("clutch-driveshaft", **options)
        result = simulate(model, maneuver, t_end=2.0, dt=2e-3, controller=controller, **run)
        derived = bool(model._phase_models)
        assert derived == (attempt == "built"), attempt
        results.append(result)
    built, loaded = results
    assert loaded.events == built.events
    for name, values in built.outputs.items():
        assert_allclose(loaded.outputs[name], values, rtol=1e-10, atol=1e-10, err_msg=name)
    assert_allclose(loaded.states, built.states, rtol=1e-10, atol=1e-12)


def test_a_new_value_is_served_by_the_plan_of_its_structure(tmp_path, monkeypatch):
    """Another shaft stiffness is a value, not a structure: the plan serves it, and the
    run is the one of a model built with that value."""
    _fresh_cache(tmp_path, monkeypatch)
    build_nonlinear_model("clutch-driveshaft", lash=LASH)  # stores the plan
    stiff = {"driveshaft.stiffness": 9000.0}
    loaded = build_nonlinear_model("clutch-driveshaft", overrides=stiff, lash=LASH)
    assert not loaded._phase_models
    got = simulate(loaded, TipIn(), t_end=1.5, dt=2e-3)
    _fresh_cache(tmp_path / "other", monkeypatch)
    built = build_nonlinear_model("clutch-driveshaft", overrides=stiff, lash=LASH)
    assert built._phase_models
    want = simulate(built, TipIn(), t_end=1.5, dt=2e-3)
    for name, values in want.outputs.items():
        assert_allclose(got.outputs[name], values, rtol=1e-10, atol=1e-10, err_msg=name)
    base = simulate(build_nonlinear_model("clutch-driveshaft", lash=LASH), TipIn(), t_end=1.5,
                    dt=2e-3)
    # and the value took effect
    a, b = base.outputs["vehicle_acceleration"], want.outputs["vehicle_acceleration"]
    assert np.max(np.abs(a - b)) > 1e-6 * np.max(np.abs(b))

def test_the_key_follows_the_structure_not_the_values():
    """Another lash location, another gear or a zero damping is another structure (its
    own plan); another value of a stiffness is not."""
    base = build_nonlinear_model("clutch-driveshaft", lash=LASH)
    others = [
        build_nonlinear_model("clutch-driveshaft", lash={"gearbox": 0.05}),
        build_nonlinear_model("clutch-driveshaft", gear=2, lash=LASH),
        build_nonlinear_model("clutch-driveshaft", overrides={"driveshaft.damping": 0.0},
                              lash=LASH),
        build_nonlinear_model("clutch-driveshaft", lash=LASH,
                              clutch_friction=ClutchFrictionParameters()),
    ]
    keys = [base.plan_key()] + [m.plan_key() for m in others]
    assert len(set(keys)) == len(keys)
    assert base.plan_key(AntiJerkController(1.0, 0.05).structure) != base.plan_key()
    same = build_nonlinear_model("clutch-driveshaft", overrides={"driveshaft.stiffness": 9000.0},
                                 lash={"driveshaft": 0.08})
    assert same.plan_key() == base.plan_key()
