"""Energy bookkeeping (nonlinear.energy): dE/dt = input power - dissipated power, pointwise."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.components.clutch_friction import ClutchFrictionParameters, ClutchPhase
from drivetrain.models import build_model
from drivetrain.nonlinear import (
    DamperSpringParameters,
    EnergyBalance,
    EnginePulsation,
)

RNG = np.random.default_rng(6)


def rate_of_stored_energy(c, x, u, h=1e-6):
    """dE/dt = grad E . dx/dt, the gradient by central differences."""
    grad = np.zeros_like(x)
    for j in range(x.size):
        e = np.zeros_like(x)
        e[j] = h * max(1.0, abs(x[j]))
        grad[j] = (c.stored(x + e) - c.stored(x - e)) / (2 * e[j])
    return grad @ np.asarray(c.rhs(x, u))


def net_power(c, x, u):
    p = np.asarray(c.powers(x, u))
    k = len(c.input_groups)
    return p[:k].sum() - p[k:].sum()


MODELS = {
    "lash": dict(lash={"driveshaft": 0.05, "gearbox": 0.01}),
    "stages": dict(
        clutch_spring=DamperSpringParameters(stiffnesses=(100.0, 600.0), breakpoints=(0.05,))
    ),
    "slipping clutch": dict(clutch_friction=ClutchFrictionParameters(), lash={"driveshaft": 0.05}),
    "pulsation": dict(pulsation=EnginePulsation(relative_amplitudes=(0.6, 0.2))),
}


@pytest.mark.parametrize("case", list(MODELS))
def test_stored_energy_rate_equals_the_net_power(case):
    model = build_model("clutch-driveshaft", **MODELS[case])
    c = model.regimes.compiled(model.regimes.superset_phase)
    x0 = model.regimes.map_state(
        model.steady_state(5.0).state_vector, model.regimes.phases[0], model.regimes.superset_phase
    )
    for _ in range(12):
        x = x0 * (1 + 0.3 * RNG.standard_normal(x0.size))
        for el in model.elements:  # put each spring well inside one of its regimes
            j = c.state_names.index(el.state)
            bounds = np.array(el.boundaries())
            x[j] = RNG.choice([bounds.min() - 0.02, bounds.max() + 0.02, bounds.mean() + 0.001])
        u = (RNG.uniform(-50, 120), RNG.uniform(-80, 80))
        assert_allclose(rate_of_stored_energy(c, x, u), net_power(c, x, u), rtol=1e-5, atol=1e-3)


def test_lash_damper_dissipation_is_counted():
    model = build_model("clutch-driveshaft", lash={"driveshaft": 0.05})
    c = model.regimes.compiled(ClutchPhase.LOCKED)
    assert "driveshaft_lash" in c.dissipation_groups


def test_balance_arithmetic():
    t = np.linspace(0, 1, 11)
    bal = EnergyBalance(
        time=t,
        input_work={"engine_torque": 100 * t},
        dissipated={"a": 30 * t, "b": 10 * t},
        stored=5.0 + 60 * t,
        switch_losses=np.zeros_like(t),
    )
    assert_allclose(bal.residual, 0.0, atol=1e-12)
    assert_allclose(bal.scale, 100.0)
    assert bal.relative_error < 1e-14
    wrong = EnergyBalance(t, {"engine_torque": 100 * t}, {"a": 30 * t}, 5.0 + 60 * t)
    assert_allclose(wrong.relative_error, 0.1)
    assert set(bal.to_dict()) >= {"input_work_engine_torque_j", "dissipated_a_j", "relative_error"}
