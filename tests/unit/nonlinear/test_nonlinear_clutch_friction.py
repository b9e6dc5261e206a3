"""Clutch friction interface (components.clutch_friction): capacity and the two structures."""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.bondgraph import symbol
from drivetrain.components.clutch_friction import (
    ClutchFrictionParameters,
    ClutchPhase,
    mean_radius_uniform_pressure,
    mean_radius_uniform_wear,
    torque_capacity,
)
from drivetrain.errors import ParameterError
from drivetrain.models import build_model

FRICTION = ClutchFrictionParameters(disc_inertia=0.02)


@pytest.fixture(scope="module")
def model():
    return build_model("clutch-driveshaft", clutch_friction=FRICTION)


def test_capacity_is_mu_force_radius_faces():
    assert_allclose(torque_capacity(0.3, 3000.0, 0.1, 2), 180.0)
    p = ClutchFrictionParameters()
    assert_allclose(p.static_capacity(1000.0), 0.35 * 1000 * 0.1 * 2)
    assert_allclose(p.kinetic_torque(np.array([0.0, 2000.0])), [0.0, 0.3 * 2000 * 0.1 * 2])


def test_mean_radii_of_an_annulus():
    assert_allclose(mean_radius_uniform_wear(0.12, 0.08), 0.10)
    # uniform pressure: T = 2/3 mu F (ro^3 - ri^3)/(ro^2 - ri^2), here by integration
    r = np.linspace(0.08, 0.12, 200001)
    weights = r  # pressure uniform: dF ~ r dr, dT ~ r^2 dr
    expected = np.trapezoid(r * weights, r) / np.trapezoid(weights, r)
    assert_allclose(mean_radius_uniform_pressure(0.12, 0.08), expected, rtol=1e-9)
    with pytest.raises(ParameterError, match="inner < outer"):
        mean_radius_uniform_wear(0.05, 0.08)


def test_kinetic_coefficient_may_not_exceed_static():
    with pytest.raises(ParameterError, match="clutch_friction.kinetic_friction"):
        ClutchFrictionParameters(static_friction=0.3, kinetic_friction=0.4)
    with pytest.raises(ParameterError, match="clutch_friction.faces"):
        ClutchFrictionParameters(faces=0)


def test_locked_structure_merges_the_disc_into_the_engine(model):
    locked = model.regimes.phase_model(ClutchPhase.LOCKED)
    eq = locked.equations
    assert eq.eliminated["clutch_friction.disc_inertia"] == "engine.inertia"
    eff = float(eq.effective_parameters["engine.inertia"].xreplace(
        {k: sp.Float(v) for k, v in locked.parameter_values.items()}))
    assert_allclose(eff, 0.30 + 0.02)  # I_e (Table 6.1) + I_f
    assert symbol("T_cl") not in eq.inputs


def test_slipping_structure_applies_the_friction_torque_to_both_sides(model):
    slipping = model.regimes.phase_model(ClutchPhase.SLIPPING)
    eq = slipping.equations
    rhs = eq.rhs_dict()
    t_cl = symbol("T_cl")
    assert t_cl in eq.inputs
    assert sp.diff(rhs[symbol("p_engine.inertia")], t_cl) == -1
    assert sp.diff(rhs[symbol("p_clutch_friction.disc_inertia")], t_cl) == 1


def test_friction_power_is_a_loss_of_torque_times_slip(model):
    c = model.regimes.compiled(ClutchPhase.SLIPPING)
    assert "clutch_friction" in c.dissipation_groups
    assert "clutch_friction" not in c.input_groups
    x = np.array([30.0, 1.0, 0.01, 20.0, 0.002, 600.0])  # some slipping state
    u = (50.0, 40.0)
    powers = dict(zip(c.input_groups + c.dissipation_groups, c.powers(x, u), strict=True))
    omega_e = x[0] / 0.30
    omega_d = x[1] / 0.02
    assert_allclose(powers["clutch_friction"], 40.0 * (omega_e - omega_d), rtol=1e-12)
    assert_allclose(powers["engine_torque"], 50.0 * omega_e, rtol=1e-12)
