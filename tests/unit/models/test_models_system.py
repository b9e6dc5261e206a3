"""A model's numeric system: plain data that round-trips, and the same numbers as the symbols."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.models import build_model
from drivetrain.models.model import ENGINE_TORQUE
from drivetrain.models.system import ModelPlan, NumericModel, numeric_model


@pytest.fixture(scope="module")
def model():
    return build_model("clutch-driveshaft")


def test_plan_round_trips_through_json(model):
    plan = model.numeric.plan
    again = ModelPlan.from_data(json.loads(json.dumps(plan.data())))
    assert again == plan
    num = NumericModel(again, model.vehicle)
    a, b = num.steady_state(7.0), model.numeric.steady_state(7.0)
    assert a.states == b.states and a.engine_torque == b.engine_torque


def test_the_model_plan_and_the_sweep_plan_hold_one_structure(model):
    """One plain-data form of a structure, made in one place, in every plan of a model."""
    from drivetrain.sweep.kernel import sweep_kernel

    structure = model.numeric.plan.structure
    assert structure == model.structure_plan == sweep_kernel(model).plan.structure
    values = model.parameter_values
    assert structure.values(model.vehicle) == tuple(
        values[s] for s in sorted(values, key=lambda s: s.name))
    assert structure.params == tuple(s.name for s in model.batch.parameters)


@pytest.mark.parametrize("damage", ["missing", "sources", "scale"])
def test_a_damaged_plan_is_refused(model, damage):
    data = json.loads(json.dumps(model.numeric.plan.data()))
    if damage == "missing":
        del data["source"]
    elif damage == "sources":
        data["structure"]["parameter_sources"] = data["structure"]["parameter_sources"][:-1]
    else:
        sources = data["structure"]["parameter_sources"]
        sources[0] = [sources[0][0], "half"]
    with pytest.raises(ValueError, match="not a model plan"):
        ModelPlan.from_data(data)


@pytest.mark.parametrize("name", ["rigid", "clutch", "driveshaft", "clutch-driveshaft", "full"])
def test_state_space_equals_the_symbolic_matrices_with_values(name):
    """A from the generated Jacobian, B, C, D by differences: the symbolic matrices' values."""
    m = build_model(name)
    ss = m.state_space()
    values = {k: sp.Float(v) for k, v in m.parameter_values.items()}
    for got, sym in zip((ss.A, ss.B, ss.C, ss.D), m.symbolic_state_space(), strict=True):
        want = np.array(sym.xreplace(values).evalf(), dtype=float).reshape(sym.shape)
        assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))


def test_steady_state_solves_the_symbolic_equations(model):
    """The residual of the symbolic right-hand side at the numeric steady state is zero."""
    ss = model.steady_state(12.0)
    values = {k: sp.Float(v) for k, v in model.parameter_values.items()}
    values.update(zip(model.states, map(sp.Float, ss.state_vector), strict=True))
    values[ENGINE_TORQUE] = sp.Float(ss.engine_torque)
    scale = max(abs(v) for v in ss.states.values())
    for e in model.equations.rhs:
        assert abs(float(e.xreplace(values))) < 1e-9 * scale
    assert_allclose(ss.outputs["vehicle_speed"], 12.0, rtol=1e-13)


def test_evaluate_outputs_broadcasts_states_and_torques(model):
    ss = model.steady_state(5.0)
    X = np.repeat(ss.state_vector[:, None], 3, axis=1)
    out = model.evaluate_outputs(X, [ss.engine_torque, 0.0, 50.0])
    assert out["vehicle_speed"].shape == (3,)
    assert_allclose(out["vehicle_speed"], 5.0, rtol=1e-12)
    # the acceleration is affine in the torque: equal steps in torque, equal steps out
    acc = out["vehicle_acceleration"]
    assert_allclose(acc[0], 0.0, atol=1e-9)
    slope = (acc[2] - acc[1]) / 50.0
    assert_allclose(acc[0] - acc[1], slope * ss.engine_torque, rtol=1e-9)


def test_numeric_model_checks_gear_and_name():
    from drivetrain.errors import DrivetrainError

    with pytest.raises(DrivetrainError, match="unknown model"):
        numeric_model("stiff")
    with pytest.raises(DrivetrainError, match="gear"):
        numeric_model("rigid", gear=9)


_PROBE = """
import sys
from drivetrain.models.system import numeric_model
num = numeric_model("clutch", "textbook", 2, {"clutch.stiffness": 777.0})
print(repr(num.steady_state(8.0).engine_torque))
print(",".join(m for m in ("sympy", "pandas", "numba", "scipy.signal") if m in sys.modules))
"""


def test_a_later_process_reads_the_plan_without_sympy(tmp_path):
    env = dict(os.environ, DRIVETRAIN_CACHE_DIR=str(tmp_path / "cache"))
    runs = [
        subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                       text=True, check=True).stdout.split("\n")
        for _ in range(2)
    ]
    assert runs[0][0] == runs[1][0]  # the same steady torque from the plan
    assert "sympy" in runs[0][1]  # the first process derived the model
    assert runs[1][1] == ""  # the second imported none of them
    want = build_model("clutch", "textbook", 2, {"clutch.stiffness": 777.0}).steady_state(8.0)
    assert_allclose(float(runs[1][0]), want.engine_torque, rtol=1e-12)
