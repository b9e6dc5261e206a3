"""Signal and Quantity: units, display convention and names of every model's outputs."""

import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.errors import ModelError
from drivetrain.models import MODEL_NAMES, build_model, load_custom_model
from drivetrain.signals import (
    ANGLE,
    ANGULAR_SPEED,
    QUANTITIES,
    SPEED,
    TORQUE,
    VARIABLES,
    Quantity,
    Signal,
)

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def models():
    built = {name: build_model(name) for name in MODEL_NAMES}
    built["rwd_propshaft.toml"] = load_custom_model(EXAMPLES / "rwd_propshaft.toml")
    return built


@pytest.mark.parametrize("name", [*MODEL_NAMES, "rwd_propshaft.toml"])
def test_every_output_has_a_signal_with_unit_and_meaning(models, name):
    model = models[name]
    assert set(model.signals) == set(model.outputs)
    for key, sig in model.signals.items():
        assert sig.name == key
        assert sig.unit and sig.display_unit and sig.meaning.strip(), key
        assert sig.quantity in QUANTITIES and sig.variable in VARIABLES
        if sig.variable != "derived":  # read from an element of the model's graph
            assert sig.element in model.assembly.graph.elements, key


@pytest.mark.parametrize("name", [*MODEL_NAMES, "rwd_propshaft.toml"])
def test_twists_speeds_and_the_vehicle_speed(models, name):
    """A twist is rad shown in deg (x 180/pi), a shaft speed rad/s shown in rpm
    (x 30/pi), the vehicle speed and acceleration m/s and m/s^2 shown as they are."""
    sig = models[name].signals
    twists = [n for n in sig if n.endswith("_twist")]
    assert twists or name == "rigid"
    for n in twists:
        assert (sig[n].unit, sig[n].display_unit, sig[n].column) == ("rad", "deg", f"{n}_deg")
        assert_allclose(sig[n].factor, 180.0 / math.pi, rtol=1e-15)
        assert_allclose(sig[n].to_display(math.pi / 2), 90.0, rtol=1e-15)
    for n in ("engine_speed", "clutch_speed", "carrier_speed", "wheel_speed"):
        assert (sig[n].unit, sig[n].display_unit, sig[n].column) == ("rad/s", "rpm", f"{n}_rpm")
        assert_allclose(sig[n].to_display(2 * math.pi), 60.0, rtol=1e-15)  # 1 rev/s
    assert (sig["vehicle_speed"].unit, sig["vehicle_speed"].column) == ("m/s", "vehicle_speed_m_s")
    assert sig["vehicle_speed"].factor == 1.0
    assert sig["vehicle_acceleration"].unit == "m/s^2"
    assert sig["vehicle_acceleration"].column == "vehicle_acceleration_m_s2"
    assert (sig["engine_torque"].unit, sig["engine_torque"].column) == ("N m", "engine_torque_nm")


def test_signals_name_their_bond_graph_variable(models):
    sig = models["clutch-driveshaft"].signals
    assert (sig["clutch_twist"].element, sig["clutch_twist"].variable) == ("clutch.spring", "q")
    assert (sig["engine_speed"].element, sig["engine_speed"].variable) == ("engine.flywheel", "f")
    assert (sig["clutch_torque"].element, sig["clutch_torque"].variable) == ("clutch.torque", "e")
    assert sig["vehicle_acceleration"].variable == "derived"
    full = models["full"].signals
    assert full["driveshaft_twist"].variable == "derived" and full["driveshaft_twist"].unit == "rad"
    assert full["wheel_speedL"].element == "wheel_left.hub"


def test_state_units(models):
    """A momentum is N m s on a shaft and N s on the vehicle; a spring's state is its twist."""
    assert models["clutch"].state_units == {
        "p_engine.inertia": "N m s",
        "q_clutch.spring": "rad",
        "p_vehicle.mass": "N s",
    }
    for name, model in models.items():
        assert list(model.state_units) == model.state_names, name


def _chains():
    """Drivelines that together use every component type, and compliances the textbook
    set leaves out (crankshaft, tyres, wheel mass), and the non-linear structures."""
    from drivetrain.models.custom import build_custom_model
    from drivetrain.nonlinear import ClutchFrictionParameters
    from drivetrain.parameters import load_vehicle

    textbook = load_vehicle("textbook")
    mesh = {"input_inertia": 0.005, "layshaft_inertia": 0.008, "output_inertia": 0.006,
            "constant_mesh_ratio": 1.6, "pair_ratios": [2.0, 1.0],
            "gear_inertias": [0.003, 0.002], "gear": 1}
    three = {"input_shaft_inertia": 0.01, "layshaft_inertia": 0.02,
             "output_shaft_inertia": 0.03, "first_stage_ratio": 1.5,
             "second_stage_ratio": 2.0, "lumping": "none"}
    ends = [("final_drive", {}), ("shaft", {}), ("wheel", {}), ("vehicle", {})]
    for middle in (
        [("constant_mesh_gearbox", mesh)],
        [("three_shaft_gearbox", three),
         ("planetary", {"sun_teeth": 30, "ring_teeth": 72, "fixed": "ring"})],
        [("dual_mass_flywheel", {"primary_inertia": 0.14, "secondary_inertia": 0.08,
                                  "stiffness": 350.0, "damping": 1.5}),
         ("gearbox", {"gear": 2})],
    ):
        chain = [("engine", {}), ("clutch", {}), *middle, *ends]
        if middle[0][0] == "dual_mass_flywheel":  # between the engine and the clutch
            chain[1], chain[2] = chain[2], chain[1]
        yield [t for t, _ in chain], build_custom_model(chain, vehicle=textbook)
    extras = {"wheel.tyre_stiffness": 1e5, "wheel.tyre_damping": 100.0, "wheel.mass": 15.0,
              "engine.crank_stiffness": 5e3, "engine.crank_inertia": 0.05}
    for name in ("straight-ahead", "full"):
        yield [name], build_model(name, overrides=extras)
    nonlinear = build_model("clutch-driveshaft", lash={"driveshaft": 0.05},
                            clutch_friction=ClutchFrictionParameters())
    for phase in nonlinear.regimes.phases:
        yield ["lash", phase.value], nonlinear.regimes.phase_model(phase)


def test_every_component_type_gives_signals_and_state_units():
    """Every output of every component type has a Signal, and every state a unit (a
    momentum N m s or N s, a twist rad, a tyre deflection m)."""
    from drivetrain.components.registry import component_type_names

    used = set()
    chains = list(_chains())
    for label, model in chains:
        used |= set(label)
        assert set(model.signals) == set(model.outputs), label
        assert all(s.unit and s.meaning for s in model.signals.values()), label
        units = model.state_units
        assert list(units) == model.state_names, label
        for state, unit in units.items():
            expected = {"p": ("N m s", "N s"), "q": ("rad", "m")}[state[0]]
            assert unit in expected, (label, state, unit)
        if "lash" not in label:  # a linear model: no operating point needed
            ss = model.state_space()
            assert ss.state_units == tuple(units.values())
            assert ss.output_units == ("m/s", "m/s^2")
    assert set(component_type_names()) <= used
    full = next(m for label, m in chains if label == ["full"]).state_units
    assert full["q_wheel_left.tyre"] == "m" and full["p_engine.crank_inertia"] == "N m s"


def test_steady_state_text_and_json_carry_the_units(models):
    ss = models["clutch"].steady_state(5.0)
    theta = ss.outputs["clutch_twist"]  # rad
    doc = ss.to_json_dict()
    assert_allclose(doc["clutch_twist_deg"], math.degrees(theta), rtol=1e-15)
    assert doc["units"]["clutch_twist_deg"] == "deg"
    assert doc["units"]["states"]["q_clutch.spring"] == "rad"
    assert_allclose(doc["outputs"]["engine_speed_rpm"], ss.engine_speed * 60 / (2 * math.pi))
    assert doc["units"]["outputs"]["engine_speed_rpm"] == "rpm"
    text = ss.summary()
    assert "q_clutch.spring [rad]" in text and "p_vehicle.mass [N s]" in text
    line = next(li for li in text.splitlines() if li.startswith("clutch_twist [deg]"))
    assert_allclose(float(line.split()[-1]), math.degrees(theta), rtol=1e-5)


def test_names_and_labels():
    s = Signal("clutch_twist", ANGLE, "twist of the clutch spring", "clutch.spring", "q")
    assert s.heading == "clutch_twist [deg]"
    assert s.label == "Clutch twist [deg]"
    assert s.renamed("x").name == "x" and s.renamed("x").element == "clutch.spring"
    peak = s.derived("peak_clutch_twist", "largest |twist|")
    assert (peak.unit, peak.variable, peak.element) == ("rad", "derived", "clutch.spring")
    assert s.to_dict()["display_unit"] == "deg"
    assert_allclose(s.to_display(np.array([0.0, math.pi])), [0.0, 180.0], rtol=1e-15)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("", TORQUE, "x"), "needs a name"),
        (("t", TORQUE, "x", "a", "flow"), "variable 'flow' is not one of e, f, p, q, derived"),
        (("t", TORQUE, "x", None, "e"), "needs the element"),
        (("t", TORQUE, "  "), "one non-empty line"),
        (("t", TORQUE, "two\nlines"), "one non-empty line"),
    ],
)
def test_invalid_signals_are_refused(args, message):
    with pytest.raises(ModelError, match=message):
        Signal(*args)


def test_invalid_quantities_are_refused():
    with pytest.raises(ModelError, match="factor must be a finite number > 0"):
        Quantity("angle", "rad", "deg", 0.0, "deg")
    with pytest.raises(ModelError, match="unit and the display unit"):
        Quantity("angle", "", "deg", 1.0, "deg")


def test_one_convention_for_every_quantity():
    """Display = SI except rpm for angular speeds and degrees for angles."""
    for q in QUANTITIES:
        if q in (ANGULAR_SPEED, ANGLE):
            continue
        assert (q.display_unit, q.factor) == (q.unit, 1.0), q.name
    assert SPEED.token == "m_s"


def test_the_suffix_guessing_is_gone():
    """Units come from Signals only: no table of units by name, no unit by name suffix."""
    import drivetrain.models as models_pkg
    import drivetrain.models.model as model_module
    import drivetrain.simulation.result as result_module

    for name in models_pkg.__all__:
        getattr(models_pkg, name)  # every advertised name exists
    assert not hasattr(model_module, "OUTPUT_UNITS")
    assert not hasattr(model_module.DrivelineModel, "output_unit")
    assert not hasattr(result_module, "DISPLAY")
