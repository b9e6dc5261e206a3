"""The six models of Section 6.4: states, merged inertias, bound parameters, outputs, errors."""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.bondgraph import symbol
from drivetrain.errors import ModelError, ParameterError
from drivetrain.models import MODEL_NAMES, build_model

# Chapter states of each model (Sections 6.4.3-6.4.6) as the engine names them: the
# momentum of the element that carries each merged inertia, and each spring's displacement
STATES = {
    "rigid": ["p_vehicle.mass"],
    "clutch": ["p_engine.inertia", "q_clutch.spring", "p_vehicle.mass"],
    "driveshaft": ["p_engine.inertia", "q_driveshaft.spring", "p_vehicle.mass"],
    "clutch-driveshaft": ["p_engine.inertia", "q_clutch.spring", "p_final_drive.output_inertia",
                          "q_driveshaft.spring", "p_vehicle.mass"],
    "straight-ahead": ["p_engine.inertia", "q_clutch.spring", "p_final_drive.output_inertia",
                       "q_driveshaft.spring", "p_vehicle.mass"],
    "full": ["p_engine.inertia", "q_clutch.spring", "p_final_drive.crownwheel_inertia",
             "p_final_drive.left_inertia", "q_driveshaft_left.spring",
             "q_driveshaft_right.spring", "p_vehicle.mass"],
}


@pytest.fixture(scope="module")
def models():
    return {name: build_model(name, "textbook") for name in MODEL_NAMES}


def test_model_names():
    assert MODEL_NAMES == ("rigid", "clutch", "driveshaft", "clutch-driveshaft",
                           "straight-ahead", "full")


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_states(models, name):
    model = models[name]
    assert model.state_names == STATES[name]
    assert model.inputs == [symbol("T_e")]
    kinds = [info.kind for info in model.equations.state_info]
    assert kinds == [s[0] for s in STATES[name]]


def test_merged_members_are_the_rigidly_joined_inertias(models):
    """Section 6.4.3: each state's element lists the inertias that move rigidly with it."""
    info = {i.element: set(i.merged) for i in models["clutch-driveshaft"].equations.state_info}
    assert info["final_drive.output_inertia"] == {
        "clutch.inertia", "gearbox.inertia", "final_drive.pinion_inertia",
        "final_drive.crownwheel_inertia"}
    assert info["vehicle.mass"] == {"driveshaft.inertia", "wheel.inertia"}
    assert info["engine.inertia"] == set()
    rigid = models["rigid"].equations.state_info[0]
    assert len(rigid.merged) == 8


def test_parameter_values_follow_the_vehicle_gear_and_overrides():
    base = build_model("clutch", "textbook")
    assert base.parameter_values[symbol("k_C")] == 500.0
    assert base.parameter_values[symbol("n_g")] == 3.0
    assert build_model("clutch", "textbook", gear=2).parameter_values[symbol("n_g")] == 2.0
    # a new value does not change the structure: the symbolic equations are the same,
    # read from the cache rather than derived again
    from drivetrain.bondgraph import BondGraph

    def derive(self):
        raise AssertionError("the equations of a known structure must not be derived again")

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(BondGraph, "equations", derive)
        stiff = build_model("clutch", "textbook", overrides={"clutch.stiffness": 800.0})
    assert stiff.parameter_values[symbol("k_C")] == 800.0
    assert stiff.equations.states == base.equations.states
    assert list(stiff.equations.rhs) == list(base.equations.rhs)


def test_full_model_binds_half_of_each_axle_value_per_side(models):
    """Section 6.4.1: the per-axle driveline values split equally between the two sides."""
    values = {s.name: v for s, v in models["full"].parameter_values.items()}
    for side in "LR":
        assert values[f"k_S{side}"] == 5000.0
        assert values[f"R_Sv{side}"] == 100.0
        assert values[f"I_d{side}"] == 0.05
        assert values[f"I_W{side}"] == 1.0
        assert values[f"I_s{side}"] == 0.25
        assert values[f"R_s{side}"] == 0.05
        assert values[f"R_d{side}"] == 0.05


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_outputs_and_units(models, name):
    model = models[name]
    for output in ("engine_speed", "engine_torque", "vehicle_speed", "vehicle_acceleration",
                   "clutch_speed", "carrier_speed"):
        assert output in model.outputs
    assert model.signals["engine_speed"].unit == "rad/s"
    assert model.signals["vehicle_speed"].unit == "m/s"
    assert model.signals["vehicle_acceleration"].unit == "m/s^2"
    assert ("clutch_twist" in model.outputs) == model.has_clutch_compliance
    assert ("driveshaft_twist" in model.outputs) == model.has_driveshaft_compliance
    # every output is a function of the states and T_e only, plus parameters
    known = set(model.states) | {symbol("T_e")} | set(model.parameter_values)
    for expr in model.outputs.values():
        assert expr.free_symbols <= known


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_power_balance(models, name):
    """Stored energy changes by the engine's power minus the dissipated power, checked at
    random states with the parameter values (exact simplification of the full model's
    balance takes minutes)."""
    model = models[name]
    eq = model.equations
    balance = eq.power_balance()
    energy = eq.stored_energy()
    rates = [sp.diff(energy, s) * f for s, f in zip(eq.states, eq.rhs, strict=True)]
    rng = np.random.default_rng(7)
    values = {k: sp.Float(v) for k, v in model.parameter_values.items()}
    for _ in range(3):
        point = dict(values)
        point.update({s: sp.Float(rng.uniform(-50.0, 50.0)) for s in eq.states})
        point[symbol("T_e")] = sp.Float(rng.uniform(-100.0, 100.0))
        scale = sum(abs(float(r.xreplace(point))) for r in rates)
        assert scale > 0
        assert abs(float(balance.xreplace(point))) <= 1e-10 * scale


def test_rhs_matches_a_hand_computation_for_the_rigid_model(models):
    """Eq (6.9) with Table 6.1 numbers: at v = 5 m/s and T_e = 20 N m."""
    model = models["rigid"]
    n, r = 12.0, 0.3
    i_eq = 1200 + (0.1 + 0.1 + 0.5 + 2.0 + 16 * (0.05 + 0.01) + 144 * (0.3 + 0.04)) / r**2
    r_eq = 20 + (0.1 + 0.1 + 16 * (0.5 + 0.02) + 144 * 0.01) / r**2
    dp = model.rhs([i_eq * 5.0], 20.0)
    assert_allclose(dp, [n / r * 20.0 - r_eq * 5.0], rtol=1e-12)


def test_unknown_model_name():
    with pytest.raises(ModelError, match="unknown model 'stiff'.*rigid, clutch"):
        build_model("stiff")


def test_gear_that_does_not_exist():
    with pytest.raises(ParameterError, match="gear"):
        build_model("clutch", "textbook", gear=3)


def test_steady_state_rejects_a_non_finite_speed(models):
    with pytest.raises(ModelError, match="finite"):
        models["clutch"].steady_state(np.nan)


def test_state_space_names(models):
    ss = models["clutch-driveshaft"].state_space()
    assert ss.state_names == tuple(STATES["clutch-driveshaft"])
    assert ss.input_names == ("engine_torque",)
    assert ss.output_names == ("vehicle_speed", "vehicle_acceleration")
    with pytest.raises(ModelError, match="no output 'torque'"):
        models["clutch"].state_space(("torque",))


def test_steady_state_is_solved_once_per_speed_and_returned_as_a_copy(models):
    model = models["clutch"]
    first = model.steady_state(7.0)
    first.states[next(iter(first.states))] = 1e9  # a caller's edit must not stick
    first.outputs["vehicle_speed"] = -1.0
    again = model.steady_state(7.0)
    fresh = model.numeric._solve_steady_state(7.0)
    assert again.states == fresh.states and again.outputs == fresh.outputs
    assert_allclose(again.outputs["vehicle_speed"], 7.0, rtol=1e-12)
    other = model.steady_state(9.0)
    assert_allclose(other.outputs["vehicle_speed"], 9.0, rtol=1e-12)
