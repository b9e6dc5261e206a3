"""Every kind of model is a Model: the same names, steady states and state spaces.

The analyses of a state space take any of them; a model with lash, linearised in
the regime of steady motion, has the modes of the linear model where the lash's
contact is as stiff as the shaft it sits in (the default), and stiffer modes where
the contact is stiffer.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.components.backlash import BacklashParameters
from drivetrain.linear import modes
from drivetrain.models import Model, build_model
from drivetrain.models.system import numeric_model


@pytest.fixture(scope="module")
def models(custom_chain):
    return {
        "named": build_model(),
        "numeric": numeric_model(),
        "custom": custom_chain,
        "with regimes": build_model(lash={"driveshaft": 0.05}),
    }


@pytest.mark.parametrize("kind", ["named", "numeric", "custom", "with regimes"])
def test_every_kind_is_a_model_with_units_and_a_state_space(models, kind):
    m = models[kind]
    assert isinstance(m, Model)
    assert set(m.state_units) == set(m.state_names)
    assert m.signals["vehicle_speed"].unit == "m/s"
    ss = m.state_space(("vehicle_speed",), vehicle_speed=8.0)
    assert list(ss.state_names) == m.state_names
    assert ss.state_units == tuple(m.state_units[n] for n in m.state_names)
    assert ss.output_units == ("m/s",) and ss.input_units[0] == "N m"
    steady = m.steady_state(8.0)
    assert steady.vehicle_speed == pytest.approx(8.0)
    assert len(modes(ss).eigenvalues) == len(m.state_names)


def _eigenvalues(model):
    return np.sort_complex(np.linalg.eigvals(model.state_space().A))


def test_lash_in_contact_as_stiff_as_the_shaft_has_the_linear_modes(models):
    assert_allclose(_eigenvalues(models["with regimes"]), _eigenvalues(models["named"]),
                    rtol=1e-10)


def test_a_stiffer_contact_stiffens_the_shuffle_mode():
    linear = build_model()
    k = linear.vehicle.driveshaft.stiffness
    stiff = build_model(lash={"driveshaft": BacklashParameters(width=0.05,
                                                               contact_stiffness=4 * k)})
    shuffle = [np.max(np.abs(_eigenvalues(m).imag)) for m in (linear, stiff)]
    assert shuffle[1] > 1.2 * shuffle[0]
    # the same as the linear model with the driveshaft that stiff
    stiffer_shaft = build_model(overrides={"driveshaft.stiffness": 4 * k})
    assert_allclose(_eigenvalues(stiff), _eigenvalues(stiffer_shaft), rtol=1e-10)


@pytest.mark.parametrize("lash", [{"driveshaft": 0.05}, {"gearbox": 0.03},
                                  {"final_drive": 0.02, "driveshaft": 0.04}])
def test_a_regime_models_state_space_is_its_symbolic_linearisation(lash):
    # state_space runs the numeric system of the regime's linear model; the symbolic
    # linearisation in the same regimes is the independent route
    model = build_model(lash=lash)
    for speed in (5.0, 20.0):
        fast = model.state_space(vehicle_speed=speed)
        symbolic = model.regimes.linearise(vehicle_speed=speed).state_space
        assert fast.state_names == symbolic.state_names
        for got, ref in ((fast.A, symbolic.A), (fast.B, symbolic.B), (fast.C, symbolic.C)):
            assert_allclose(got, ref, rtol=1e-9, atol=1e-12 * np.max(np.abs(ref)))
