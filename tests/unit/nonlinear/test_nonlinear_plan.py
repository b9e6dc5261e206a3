"""The plan of a non-linear model (nonlinear.model, nonlinear.numeric): a later process
runs the phases' stored numeric systems without deriving them, and gets the numbers
of a model built from its equations."""

import shutil

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.cache import cache_dir
from drivetrain.components.backlash import BacklashParameters
from drivetrain.components.clutch_friction import ClutchFrictionParameters
from drivetrain.components.damper_spring import DamperSpringParameters
from drivetrain.components.dual_mass import DualMassFlywheelParameters
from drivetrain.control import AntiJerkController
from drivetrain.models import build_model
from drivetrain.nonlinear import EnginePulsation, Regimes, regime_model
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
        # the controller's case has no element: a model with regimes all the same
        model = regime_model(build_model("clutch-driveshaft", **options))
        result = simulate(model, maneuver, t_end=2.0, dt=2e-3, controller=controller, **run)
        derived = bool(model.regimes._phase_models)
        assert derived == (attempt == "built"), attempt
        results.append(result)
    built, loaded = results
    assert loaded.events == built.events
    for name, values in built.outputs.items():
        assert_allclose(loaded.outputs[name], values, rtol=1e-10, atol=1e-10, err_msg=name)
    assert_allclose(loaded.states, built.states, rtol=1e-10, atol=1e-12)


def _dual_mass(**values):
    return DualMassFlywheelParameters(
        **{"primary_inertia": 0.14, "secondary_inertia": 0.08, "stiffness": 350.0,
           "damping": 1.5, **values})


NEW_VALUES = {
    "shaft stiffness": (dict(lash=LASH),
                        dict(overrides={"driveshaft.stiffness": 9000.0}, lash=LASH)),
    "lash width": (dict(lash=LASH), dict(lash={"driveshaft": 0.08})),
    "gearbox lash contact": (
        dict(lash={"gearbox": BacklashParameters(width=0.02, contact_stiffness=5e4)}),
        dict(lash={"gearbox": BacklashParameters(width=0.03, contact_stiffness=2e4)}),
    ),
    "dual-mass flywheel": (dict(dual_mass=_dual_mass()),
                           dict(dual_mass=_dual_mass(stiffness=500.0, damping=3.0))),
}


@pytest.mark.parametrize("case", sorted(NEW_VALUES))
def test_a_new_value_is_served_by_the_plan_of_its_structure(tmp_path, monkeypatch, case):
    """Another shaft stiffness, lash width, contact stiffness or dual-mass spring is a
    value, not a structure: the plan serves it without assembling a graph (each value
    read at its parameter's source), and the run is the one of a model built with that
    value."""
    first, second = NEW_VALUES[case]
    _fresh_cache(tmp_path, monkeypatch)
    # stores the plans: the phases' and the steady state's
    base = simulate(build_model("clutch-driveshaft", **first), TipIn(), t_end=1.5,
                    dt=2e-3)
    key = build_model("clutch-driveshaft", **first).regimes.plan_key()

    def no_graph(*args, **kwargs):
        raise AssertionError("a graph was assembled")

    with monkeypatch.context() as m:
        m.setattr(Regimes, "assembly", no_graph)
        loaded = build_model("clutch-driveshaft", **second)
        assert loaded.regimes.plan_key() == key
        got = simulate(loaded, TipIn(), t_end=1.5, dt=2e-3)
    _fresh_cache(tmp_path / "other", monkeypatch)
    built = build_model("clutch-driveshaft", **second)
    assert built.regimes._phase_models
    want = simulate(built, TipIn(), t_end=1.5, dt=2e-3)
    for name, values in want.outputs.items():
        assert_allclose(got.outputs[name], values, rtol=1e-10, atol=1e-10, err_msg=name)
    # and the value took effect (the lash width shows in the twist, which holds the
    # free play)
    assert max(np.max(np.abs(base.outputs[n] - v)) / np.max(np.abs(v))
               for n, v in want.outputs.items() if np.max(np.abs(v)) > 0) > 1e-6


def test_the_key_follows_the_structure_not_the_values():
    """Another lash location, another gear or a zero damping is another structure (its
    own plan); another value of a stiffness is not."""
    base = build_model("clutch-driveshaft", lash=LASH)
    others = [
        build_model("clutch-driveshaft", lash={"gearbox": 0.05}),
        build_model("clutch-driveshaft", gear=2, lash=LASH),
        build_model("clutch-driveshaft", overrides={"driveshaft.damping": 0.0},
                    lash=LASH),
        build_model("clutch-driveshaft", lash=LASH,
                    clutch_friction=ClutchFrictionParameters()),
    ]
    keys = [base.regimes.plan_key()] + [m.regimes.plan_key() for m in others]
    assert len(set(keys)) == len(keys)
    assert base.regimes.plan_key(AntiJerkController(1.0, 0.05).structure) != base.regimes.plan_key()
    same = build_model("clutch-driveshaft", overrides={"driveshaft.stiffness": 9000.0},
                       lash={"driveshaft": 0.08})
    assert same.regimes.plan_key() == base.regimes.plan_key()


def test_the_key_splits_what_the_laws_hold_as_numbers():
    """A lash's own contact stiffness (another symbol than the shaft's), another spring
    stage or another pulsation amplitude (numbers written into the laws) is another
    structure; another contact stiffness value is not."""
    def model(**options):
        return build_model("clutch-driveshaft", **options).regimes.plan_key()

    own = BacklashParameters(width=0.05, contact_stiffness=8000.0)
    stages = DamperSpringParameters(stiffnesses=(300.0, 900.0), breakpoints=(0.1,))
    keys = [
        model(lash=LASH),
        model(lash={"driveshaft": own}),
        model(clutch_spring=stages),
        model(clutch_spring=DamperSpringParameters(stiffnesses=(300.0, 900.0),
                                                   breakpoints=(0.2,))),
        model(pulsation=EnginePulsation(relative_amplitudes=(0.5,))),
        model(pulsation=EnginePulsation(relative_amplitudes=(0.4,))),
    ]
    assert len(set(keys)) == len(keys)
    other = BacklashParameters(width=0.07, contact_stiffness=12000.0)
    assert model(lash={"driveshaft": other}) == keys[1]


def test_a_phase_plan_holds_its_phase_model_s_structure_as_every_plan_does():
    """One plain-data form of a structure: a clutch phase's plan holds the structure plan
    of the phase's model, which reads back the phase's values from its sources."""
    model = build_model("clutch-driveshaft", lash=LASH, clutch_friction=ClutchFrictionParameters())
    regimes = model.regimes
    for phase in regimes.phases:
        structure = regimes.compiled(phase).plan.structure
        phase_model = regimes.phase_model(phase)
        assert structure == phase_model.structure_plan
        assert "lash.driveshaft.width" in dict(structure.parameter_sources)
        values = phase_model.parameter_values
        assert [values[s] for s in sorted(values, key=lambda s: s.name)] == [
            b.value for b in map(phase_model.assembly.bindings.get, structure.params)]
