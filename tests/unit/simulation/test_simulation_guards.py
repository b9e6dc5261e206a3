"""Guards of ``simulate``: memory before allocating, stiff models, bounded effort."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from drivetrain.errors import MemoryLimitError, SimulationError
from drivetrain.memory import MEMORY_LIMIT_VARIABLE
from drivetrain.models import build_model
from drivetrain.parameters import load_vehicle
from drivetrain.simulation import TipIn, simulate
from drivetrain.simulation.simulate import STIFF_INDEX, stiffness_index


@pytest.fixture(scope="module")
def stiff_clutch():
    return build_model("clutch-driveshaft", overrides={"clutch.stiffness": 1e9})


def test_a_response_larger_than_the_limit_is_refused_before_integrating(monkeypatch):
    """Guards against t_end = 1e6 s (a billion samples) allocating arrays of 100+ GB and
    dying with an allocation traceback: the estimate is refused first, naming both sizes."""
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "8GB")
    model = build_model("clutch-driveshaft")
    with pytest.raises(MemoryLimitError) as info:
        simulate(model, TipIn(), t_end=1e6)
    text = str(info.value)
    assert "1,000,000,001 samples" in text and "limit of 8.0 GB" in text
    # time, states and the engine torque at least, 8 bytes each
    size = float(text.split("needs about ")[1].split(" GB")[0]) * 1e9
    assert size >= 8 * 1_000_000_001 * (len(model.states) + 2)


def test_auto_keeps_lsoda_and_its_numbers_for_the_chapter_models():
    """The default method is LSODA's result to the last bit on a nominal model."""
    model = build_model("clutch-driveshaft")
    auto = simulate(model, TipIn(), t_end=2.0)
    lsoda = simulate(model, TipIn(), t_end=2.0, solver="LSODA")
    assert auto.info["method"] == "LSODA"
    assert auto.info["stiffness_index"] < STIFF_INDEX
    assert_array_equal(auto.states, lsoda.states)
    assert_array_equal(auto["vehicle_acceleration"], lsoda["vehicle_acceleration"])


def test_stiffness_index_of_a_very_stiff_clutch(stiff_clutch):
    """rho of k_C = 1e9 N m/rad is the clutch mode sqrt(k (1/I_e + 1/I_2)): I_2 is the
    clutch disc with everything up to the driveshaft spring reflected to it (gearbox output
    and pinion through n_g^2, crownwheel and differential through (n_g n_f)^2); the soft
    driveshaft decouples the rest at this frequency. 1 % for the neglected coupling."""
    p = load_vehicle("textbook")
    n_g, f = p.gearbox.ratios[0], p.final_drive
    i_2 = (
        p.clutch.inertia
        + (p.gearbox.inertia + f.input_inertia) / n_g**2
        + (f.crownwheel_inertia + f.output_inertia) / (n_g * f.ratio) ** 2
    )
    rho = math.sqrt(1e9 * (1 / p.engine.inertia + 1 / i_2))
    x0 = stiff_clutch.steady_state(5.0)
    index = stiffness_index(stiff_clutch, x0.state_vector, x0.engine_torque, 1.5)
    assert_allclose(index, rho * 1.5, rtol=0.01)
    assert index > STIFF_INDEX


def test_lsoda_on_a_stiff_model_stops_after_max_steps_naming_time_and_state(stiff_clutch):
    """Guards against a silent hang: LSODA needs millions of steps on k_C = 1e9 (over
    300 s); with a step budget it stops and says where it got to."""
    with pytest.raises(SimulationError) as info:
        simulate(stiff_clutch, TipIn(), t_end=1.5, solver="LSODA", max_steps=3000)
    text = str(info.value)
    assert "max_steps = 3000" in text and "of 1.5 s" in text
    t_reached = float(text.split(" at t = ")[1].split(" s")[0])
    assert 1.0 <= t_reached < 1.5  # past the steady second, stuck in the tip-in
    for name in stiff_clutch.state_names:
        assert f"{name} = " in text
    assert "solver=Scipy('Radau')" in text


def test_max_steps_must_be_a_positive_integer():
    from drivetrain.errors import ParameterError

    for bad in (0, -1, 2.5, True):
        with pytest.raises(ParameterError, match="max_steps"):
            simulate(build_model("rigid"), TipIn(), t_end=2.0, max_steps=bad)


def test_progress_is_called_with_the_time_reached():
    times = []
    result = simulate(build_model("clutch"), TipIn(), t_end=2.0, progress=times.append)
    assert len(times) == result.info["steps"]
    assert np.all(np.diff(times) >= 0)
    assert_allclose(times[-1], 2.0, rtol=1e-12)
