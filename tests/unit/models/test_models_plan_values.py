"""One model plan serves every parameter set of its structure, and only those.

A plan made with one parameter set and run with the values of another must give
what a model built from the other set gives; a set of another structure (an absent
stiffness, a zero mass, a road load switched on, another engine map) must not
share its plan.
"""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.models import MODEL_NAMES
from drivetrain.models.model import DrivelineModel
from drivetrain.models.plans import parameter_structure
from drivetrain.models.system import NumericModel, numeric_model
from drivetrain.parameters import load_vehicle
from parameter_sets import RICH, STRUCTURAL, structural_pair, variants


def _symbolic_weights(model: DrivelineModel) -> np.ndarray:
    """The energy weights from the symbolic expressions with the model's values (sympy)."""
    values = {k: sp.Float(v, 30) for k, v in model.parameter_values.items()}
    return np.array([float(e.xreplace(values)) for e in model.energy_weight_expressions()])


@pytest.mark.parametrize("rich", [False, True], ids=["textbook", "rich"])
@pytest.mark.parametrize("name", MODEL_NAMES)
def test_a_plan_run_with_other_values_equals_a_model_built_with_them(name, rich):
    base = load_vehicle("textbook")
    if rich:
        base = base.with_overrides(RICH)
    plan = DrivelineModel(name, base, 2).numeric.plan
    for vehicle in variants(base, rich, 3, seed=len(name) + 10 * rich):
        assert parameter_structure(vehicle) == parameter_structure(base)
        from_plan = NumericModel(plan, vehicle)
        built = DrivelineModel(name, vehicle, 2)
        assert_allclose(from_plan.energy_weights, _symbolic_weights(built), rtol=1e-12)
        for v0 in (4.0, 15.0):
            got, want = from_plan.steady_state(v0), built.steady_state(v0)
            assert_allclose(got.engine_torque, want.engine_torque, rtol=1e-10, atol=1e-12)
            assert_allclose(got.state_vector, want.state_vector, rtol=1e-10,
                            atol=1e-12 * np.max(np.abs(want.state_vector)))
        outputs = ("vehicle_speed", "vehicle_acceleration", "engine_speed")
        for energy in (False, True):
            got = from_plan.state_space(outputs, vehicle_speed=9.0, energy_coordinates=energy)
            want = built.state_space(outputs, vehicle_speed=9.0, energy_coordinates=energy)
            for a, b in zip((got.A, got.B, got.C, got.D), (want.A, want.B, want.C, want.D),
                            strict=True):
                assert_allclose(a, b, rtol=1e-10, atol=1e-10 * max(1.0, np.max(np.abs(b))))


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_every_value_of_a_plan_is_read_from_the_parameter_set(name):
    """Each parameter of the plan names where its value is in the set (road loads too)."""
    vehicle = load_vehicle("textbook").with_overrides(RICH)
    numeric = DrivelineModel(name, vehicle, 2).numeric
    assert numeric.structure.values(vehicle) == numeric.values
    bound = DrivelineModel(name, vehicle, 2).parameter_values
    assert sorted(numeric.values) == sorted(bound.values())


@pytest.mark.parametrize("change", STRUCTURAL, ids=lambda c: next(iter(c)))
def test_a_change_of_structure_changes_the_plan_key(change):
    base, changed = structural_pair(load_vehicle("textbook").with_overrides(RICH), change)
    assert parameter_structure(changed) != parameter_structure(base)


def test_a_stored_plan_does_not_serve_another_structure(tmp_path, monkeypatch):
    """A rigid tyre after a compliant one: a new plan without the tyre's states, not the
    old one."""
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(tmp_path / "cache"))
    compliant = numeric_model("straight-ahead", "textbook", 1, {"wheel.tyre_stiffness": 2e5})
    rigid = numeric_model("straight-ahead", "textbook", 1, {"wheel.tyre_stiffness": None})
    built = DrivelineModel("straight-ahead", load_vehicle("textbook"), 1)
    assert "q_wheel.tyre" in compliant.state_names
    assert rigid.state_names == built.state_names
    want = built.steady_state(10.0)
    assert_allclose(rigid.steady_state(10.0).engine_torque, want.engine_torque, rtol=1e-12)
    # and a new stiffness is the stored compliant plan, with the new value
    stiffer = numeric_model("straight-ahead", "textbook", 1, {"wheel.tyre_stiffness": 4e5})
    assert stiffer.plan == compliant.plan
    vehicle = load_vehicle("textbook").with_overrides({"wheel.tyre_stiffness": 4e5})
    want = DrivelineModel("straight-ahead", vehicle, 1).state_space()
    assert_allclose(stiffer.state_space().A, want.A, rtol=1e-12)


def test_a_custom_chain_runs_on_the_values_of_its_components():
    """A custom chain's parameters are its components' (a propeller shaft is no part of a
    vehicle set): its numeric model takes them from the built model, and its plan cannot
    be read from a vehicle set."""
    from drivetrain.errors import ModelError
    from drivetrain.models.custom import build_custom_model

    model = build_custom_model(
        [("engine", {}), ("clutch", {}), ("gearbox", {"gear": 2}),
         ("shaft", {"role": "propeller", "stiffness": 2.0e4}, "propshaft"), ("final_drive", {}),
         ("shaft", {}), ("wheel", {}), ("vehicle", {})],
        vehicle="textbook", name="rwd")
    numeric = model.numeric
    assert sorted(numeric.values) == sorted(model.parameter_values.values())
    assert 2.0e4 in numeric.values
    with pytest.raises(ModelError, match="propshaft.stiffness"):
        numeric.structure.values(model.vehicle)
    assert_allclose(numeric.energy_weights, _symbolic_weights(model), rtol=1e-12)
