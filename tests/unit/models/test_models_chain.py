"""Driveline chains: the named models through the registry, and the split final drive."""

import pytest
from numpy.testing import assert_allclose

from drivetrain.bondgraph import BondGraph, symbol
from drivetrain.components.backlash import BacklashParameters, resolve_backlash
from drivetrain.errors import ModelError
from drivetrain.linear import modes
from drivetrain.models import MODEL_NAMES, build_model
from drivetrain.models.assembly import Assembly
from drivetrain.models.chain import ComponentSpec, build_chain, vehicle_first
from drivetrain.models.custom import build_custom_model, load_custom_model
from drivetrain.models.library import model_chain
from drivetrain.models.model import DrivelineModel, structure_key
from drivetrain.parameters import load_vehicle

TEXTBOOK = load_vehicle("textbook")
# the set with every compliance a named model may keep: crankshaft and tyres
EXTRAS = TEXTBOOK.with_overrides({
    "engine.crank_stiffness": 3.0e4, "engine.crank_inertia": 0.05,
    "wheel.tyre_stiffness": 1.5e5, "wheel.tyre_damping": 400.0,
})
SPLIT = [("engine", {}), ("clutch", {}), ("gearbox", {}), ("final_drive", {"split": True}),
         ("shaft", {}), ("wheel", {}), ("vehicle", {})]


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_named_models_are_registry_chains(name):
    """Guards against a second, hand-wired assembly of the named models: each is a chain
    of registered types that builds, as a custom driveline, the same model."""
    chain = model_chain(name, EXTRAS, 2)
    assert all(isinstance(c, ComponentSpec) for c in chain)
    assert [c.type for c in chain] == [
        "engine", "clutch", "gearbox", "final_drive", "shaft", "wheel", "vehicle"]
    named = DrivelineModel(name, EXTRAS, 2)
    custom = build_custom_model(chain, EXTRAS, name=name)
    assert structure_key(custom.assembly) == structure_key(named.assembly)
    assert custom.assembly.bindings == named.assembly.bindings
    assert custom.state_names == named.state_names
    assert custom.equations_text() == named.equations.to_text()
    assert set(custom.outputs) == set(named.outputs)
    got, ref = modes(custom.state_space()), modes(named.state_space())
    assert_allclose(got.natural_frequency, ref.natural_frequency, rtol=1e-10)


def test_split_builds_each_side_with_half_the_axle_values():
    """Section 6.4.1: after the DTF each side has its own shaft and wheel, the chapter's
    side symbols and half of the per-axle values; the vehicle joins the two sides."""
    asm = build_chain(SPLIT, TEXTBOOK, name="split").assembly
    assert asm.components == [
        "engine", "clutch", "gearbox", "final_drive", "driveshaft_left", "wheel_left",
        "driveshaft_right", "wheel_right", "vehicle"]
    assert asm.links[-6:] == [
        ("final_drive", "driveshaft_left"), ("driveshaft_left", "wheel_left"),
        ("wheel_left", "vehicle"), ("final_drive", "driveshaft_right"),
        ("driveshaft_right", "wheel_right"), ("wheel_right", "vehicle")]
    values = {k: b.value for k, b in asm.bindings.items()}
    for side in "LR":
        assert values[f"k_S{side}"] == 10000.0 / 2  # Table 6.1 k_S per axle
        assert values[f"R_Sv{side}"] == 200.0 / 2
        assert values[f"I_s{side}"] == 0.50 / 2
        assert values[f"I_W{side}"] == 2.00 / 2
        assert values[f"I_d{side}"] == 0.10 / 2
    assert values["r_W"] == 0.30  # one radius for both sides, not renamed per side
    assert not any(k.startswith(("k_S_", "r_W_")) for k in values)
    assert {"driveshaft_left_twist", "driveshaft_right_twist", "wheel_speedL",
            "wheel_speedR"} <= set(asm.signals)


def test_split_chain_from_toml_with_every_compliance_is_the_full_model(tmp_path):
    """A TOML chain with split = true and the crankshaft and tyre values in its tables
    gives the full model of the set that has them: equations and modes."""
    path = tmp_path / "full.toml"
    path.write_text(
        'vehicle = "textbook"\n'
        '[[component]]\ntype = "engine"\ncrank_stiffness = 3.0e4\ncrank_inertia = 0.05\n'
        '[[component]]\ntype = "clutch"\n'
        '[[component]]\ntype = "gearbox"\ngear = 2\n'
        '[[component]]\ntype = "final_drive"\nsplit = true\n'
        '[[component]]\ntype = "shaft"\n'
        '[[component]]\ntype = "wheel"\ntyre_stiffness = 1.5e5\ntyre_damping = 400.0\n'
        '[[component]]\ntype = "vehicle"\n',
        encoding="utf-8",
    )
    model = load_custom_model(path)
    reference = build_model("full", EXTRAS, gear=2)
    assert model.state_names == reference.state_names
    assert "q_wheel_left.tyre" in model.state_names
    assert model.equations_text() == reference.equations.to_text()
    assert model.parameter_values[symbol("k_tL")] == 1.5e5 / 2
    got, ref = modes(model.state_space()), modes(reference.state_space())
    assert_allclose(got.natural_frequency, ref.natural_frequency, rtol=1e-10)


def test_a_split_shaft_of_any_name_gives_the_axles_twist_and_torque():
    model = build_custom_model(
        [ComponentSpec("engine"), ComponentSpec("clutch"), ComponentSpec("gearbox"),
         ComponentSpec("final_drive", {"split": True}),
         ComponentSpec("shaft", {"role": "drive"}, name="halfshaft"), ComponentSpec("wheel"),
         ComponentSpec("vehicle")],
        vehicle="textbook", name="halfshafts")
    out, sigs = model.outputs, model.signals
    assert out["halfshaft_twist"] == (out["halfshaft_left_twist"]
                                      + out["halfshaft_right_twist"]) / 2
    assert out["halfshaft_torque"] == out["halfshaft_left_torque"] + out["halfshaft_right_torque"]
    assert (sigs["halfshaft_twist"].unit, sigs["halfshaft_torque"].unit) == ("rad", "N m")
    assert sigs["halfshaft_twist"].meaning == "mean twist of the left and right halfshafts"
    assert "driveshaft_twist" not in out
    # the axle's steady torque: each side carries half, the pair all of it
    steady = model.steady_state(5.0).outputs
    reference = build_model("full").steady_state(5.0).outputs
    assert steady["halfshaft_torque"] == pytest.approx(reference["driveshaft_torque"],
                                                        rel=1e-9)


def test_lash_after_the_split_is_placed_once_per_side():
    """The full model's driveshaft lash: one elasto-backlash per side, its contact values
    half the shaft's and its width the whole free play."""
    lash = resolve_backlash("driveshaft", BacklashParameters(width=0.03),
                            shaft_stiffness=1.0e4, shaft_damping=200.0)
    chain = [*SPLIT[:4], lash, ("shaft", {"rigid": True}), *SPLIT[5:]]
    asm = build_chain(chain, TEXTBOOK).assembly
    assert asm.components[4:8] == [
        "driveshaft_left_lash", "driveshaft_left", "wheel_left", "driveshaft_right_lash"]
    values = {k: b.value for k, b in asm.bindings.items()}
    assert (values["k_SL"], values["R_SvR"], values["b_SL"]) == (5000.0, 100.0, 0.03)
    # the contact damper's law reads its own side's spring state
    law = asm.graph.elements["driveshaft_right_lash.damper"].law
    assert symbol("q_driveshaft_right_lash.spring") in law.free_symbols
    assert {"driveshaft_left_twist", "driveshaft_right_torque"} <= set(asm.signals)


def test_a_type_without_sides_cannot_follow_the_split():
    chain = [*SPLIT[:4], ("gearbox", {}), *SPLIT[4:]]
    with pytest.raises(ModelError, match=r"component #5 \(gearbox_2\) cannot follow the split "
                                         r"at component #4 \(final_drive\)"):
        build_chain(chain, TEXTBOOK)


def test_vehicle_first_puts_the_bodies_before_the_chain_order():
    asm = Assembly(BondGraph("x"))
    asm.graph.state_priority = ["engine.inertia", "vehicle.mass", "final_drive.output_inertia",
                                "trailer.mass"]
    vehicle_first(asm, ["vehicle", "trailer"])
    assert asm.graph.state_priority == ["vehicle.mass", "trailer.mass", "engine.inertia",
                                        "final_drive.output_inertia"]
