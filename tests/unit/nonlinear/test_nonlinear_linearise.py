"""Regime-aware linearisation (nonlinear.linearise) against independently built linear models."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.components.clutch_friction import ClutchFrictionParameters, ClutchPhase
from drivetrain.linear import modes
from drivetrain.models import build_model
from drivetrain.nonlinear import DamperSpringParameters, linearise
from drivetrain.parameters import load_vehicle


def sorted_eigenvalues(ss):
    ev = np.linalg.eigvals(np.asarray(ss.A))
    return ev[np.lexsort((ev.imag, ev.real))]


def test_lash_in_contact_is_the_chapters_shaft():
    model = build_model("clutch-driveshaft", lash={"driveshaft": 0.05})
    lin = model.regimes.linearise(vehicle_speed=5.0)
    assert lin.regimes == {"driveshaft_lash": "positive_contact"}
    assert lin.phase is ClutchPhase.LOCKED
    chapter = build_model("clutch-driveshaft").state_space()
    assert_allclose(sorted_eigenvalues(lin.state_space), sorted_eigenvalues(chapter), rtol=1e-10)
    assert_allclose(lin.state_space.B, chapter.B, rtol=1e-12)


def test_lash_on_the_coast_flank_is_reported():
    model = build_model(
        "driveshaft", overrides={"vehicle.grade": -0.03}, lash={"driveshaft": 0.05}
    )
    lin = linearise(model)
    assert lin.regimes == {"driveshaft_lash": "negative_contact"}
    chapter = build_model("driveshaft", overrides={"vehicle.grade": -0.03}).state_space()
    assert_allclose(sorted_eigenvalues(lin.state_space), sorted_eigenvalues(chapter), rtol=1e-10)


def test_lash_in_the_gap_decouples_engine_side_and_wheel_side():
    p = load_vehicle("textbook")
    model = build_model("driveshaft", lash={"driveshaft": 0.05})
    x = model.steady_state(5.0).state_vector.copy()
    x[model.regimes.phase_model().state_names.index("q_driveshaft_lash.spring")] = 0.0
    lin = linearise(model, x, engine_torque=20.0)
    assert lin.regimes == {"driveshaft_lash": "gap"}
    # by hand: two rigid bodies referred to the carrier, and a free twist (eigenvalue 0)
    e, c, g, f = p.engine, p.clutch, p.gearbox, p.final_drive
    ng, nf = p.gear_ratio(1), f.ratio
    n = ng * nf
    i_up = (e.inertia + c.inertia) * n**2 + g.inertia * nf**2 + f.input_inertia * nf**2
    i_up += f.crownwheel_inertia + f.output_inertia
    r_up = e.damping * n**2 + g.damping * nf**2 + f.input_damping * nf**2 + f.output_damping
    rw = p.wheel.radius
    i_dn = p.driveshaft.output_inertia + p.wheel.inertia + p.vehicle.mass * rw**2
    r_dn = p.driveshaft.output_damping + p.vehicle.damping * rw**2
    expected = np.sort([0.0, -r_up / i_up, -r_dn / i_dn])
    assert_allclose(np.sort(sorted_eigenvalues(lin.state_space).real), expected, atol=1e-12)


def test_slipping_clutch_leaves_the_engine_on_its_own():
    p = load_vehicle("textbook")
    model = build_model("clutch-driveshaft", clutch_friction=ClutchFrictionParameters())
    x = model.regimes.standstill_state(90.0)
    lin = linearise(model, x, phase=ClutchPhase.SLIPPING, engine_torque=30.0, friction_torque=20.0)
    assert lin.regimes == {"clutch": "slipping"}
    assert lin.state_space.input_names == ("engine_torque", "clutch_friction_torque")
    ev = sorted_eigenvalues(lin.state_space)
    # the engine's own mode: I_e dw/dt = -R_e w
    assert np.min(np.abs(ev - (-p.engine.damping / p.engine.inertia))) < 1e-12
    # the friction torque enters with opposite signs on the two sides
    b = np.asarray(lin.state_space.B)[:, 1]
    names = lin.state_space.state_names
    assert b[names.index("p_engine.inertia")] == -1.0
    assert b[names.index("p_clutch_friction.disc_inertia")] == 1.0
    locked = linearise(model)
    assert locked.regimes == {"clutch": "locked"}


def test_damper_spring_is_linearised_with_its_stage_slope():
    spring = DamperSpringParameters(stiffnesses=(120.0, 700.0, 3000.0), breakpoints=(0.005, 0.3))
    model = build_model("clutch-driveshaft", clutch_spring=spring)
    lin = linearise(model, vehicle_speed=5.0)
    assert lin.regimes == {"clutch_spring": "drive_stage_2"}
    stage = build_model("clutch-driveshaft", overrides={"clutch.stiffness": 700.0}).state_space()
    assert_allclose(sorted_eigenvalues(lin.state_space), sorted_eigenvalues(stage), rtol=1e-10)
    table = lin.regime_table()
    assert "clutch_spring  drive_stage_2" in table
    assert lin.to_json_dict()["regimes"] == {"clutch_spring": "drive_stage_2"}
    assert lin.to_dataframe().to_dict("records") == [
        {"element": "clutch_spring", "regime": "drive_stage_2"}
    ]


def test_modes_of_a_regime_model_run_through_the_linear_tools():
    model = build_model("clutch-driveshaft", lash={"gearbox": 0.01})
    m = modes(linearise(model).state_space)
    assert m.natural_frequency_hz.size == 7
    with pytest.raises(Exception, match="states have shape"):
        linearise(model, np.zeros(3))
