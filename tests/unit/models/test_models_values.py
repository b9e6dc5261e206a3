"""A model's parameter vector (models.values): every value with its unit and source."""

from pathlib import Path

import pytest

from drivetrain.errors import ModelError
from drivetrain.models import MODEL_NAMES, build_model, load_custom_model
from drivetrain.models.plans import value_at
from drivetrain.nonlinear import ClutchFrictionParameters

ROAD_LOADS = {"vehicle.rolling_resistance": 0.01, "vehicle.grade": 0.02,
              "vehicle.drag_coefficient": 0.3, "vehicle.frontal_area": 2.0}
EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
UNITS = {"k_C": "N m/rad", "R_Cv": "N m s/rad", "I_e": "kg m^2", "m": "kg", "R_v": "N s/m",
         "n_g": "-", "r_W": "m", "F_r": "N", "F_g": "N", "c_a": "N s^2/m^2"}


def _models():
    for name in MODEL_NAMES:
        yield name, build_model(name, overrides=ROAD_LOADS)
    lash = build_model("clutch-driveshaft", lash={"driveshaft": 0.05},
                       clutch_friction=ClutchFrictionParameters())
    yield "lash, slipping clutch", lash.regimes.phase_model(lash.regimes.phases[-1])
    for name in ("rwd_propshaft.toml", "dual_mass_flywheel.toml"):
        yield name, load_custom_model(EXAMPLES / name)


@pytest.mark.parametrize(("label", "model"), list(_models()), ids=lambda v: str(v)[:24])
def test_every_parameter_has_its_value_unit_and_source(label, model):
    values = {s.name: v for s, v in model.parameter_values.items()}
    params = model.parameters
    assert set(params) == set(values)
    for symbol in params:
        entry = params.entry(symbol)
        assert entry.value == values[symbol] and entry.unit, symbol
        if symbol in UNITS:
            assert entry.unit == UNITS[symbol], symbol
        if not entry.source.startswith(("derived:", "lash.", "clutch_friction.",
                                        "dual_mass_flywheel.", "propshaft.")):
            # a vehicle parameter, times its scale (a side's share of an axle)
            assert entry.value == entry.scale * value_at(model.vehicle, entry.source, label)


def test_the_units_of_a_custom_chains_and_a_lashs_own_parameters():
    chain = load_custom_model(EXAMPLES / "rwd_propshaft.toml").parameters
    assert (chain.unit("k_P"), chain.unit("I_P")) == ("N m/rad", "kg m^2")
    lash = build_model("clutch-driveshaft", lash={"driveshaft": 0.05}).parameters
    assert lash.entry("b_S").source == "lash.driveshaft.width" and lash.unit("b_S") == "rad"
    frame = lash.to_dataframe()
    assert list(frame.columns) == ["symbol", "value", "unit", "source", "scale"]
    assert len(frame) == len(lash) and list(frame["symbol"]) == list(lash.names)
    with pytest.raises(ModelError, match="no parameter 'k_X'"):
        lash["k_X"]
