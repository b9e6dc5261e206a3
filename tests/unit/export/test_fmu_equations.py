"""The FMU's engine torque: the governed map above 0 % throttle, engine braking at 0 %."""

import pytest
import sympy as sp

from drivetrain.engine import EngineTorqueMap
from drivetrain.export.equations import THROTTLE, VEHICLE_SPEED_0, fmu_equations
from drivetrain.models import build_model


@pytest.fixture(scope="module")
def system():
    model = build_model("clutch-driveshaft")
    return model, fmu_equations(model)


def torque_at(model, eq, omega, throttle):
    """The FMU's engine_torque output at the state with engine speed `omega` [rad/s]."""
    values = dict(model.parameter_values)
    values[eq.symbols[-2]] = model.vehicle.engine.braking_coefficient
    values[VEHICLE_SPEED_0] = 5.0
    inertia = next(v for s, v in model.parameter_values.items() if s.name == "I_e")
    values.update({s: 0.0 for s in eq.states})
    values[eq.states[0]] = omega * inertia  # p_engine.inertia = I_e omega_e
    values[THROTTLE] = throttle
    expr = eq.output_exprs[eq.outputs.index("engine_torque")]
    return float(expr.xreplace({k: sp.Float(v) for k, v in values.items()}))


@pytest.mark.parametrize("omega", [150.0, 400.0, 640.0])  # 640 rad/s: in the rev limiter's band
@pytest.mark.parametrize("throttle", [0.001, 23.0, 100.0])
def test_an_open_throttle_gives_the_governed_map(system, omega, throttle):
    model, eq = system
    engine = EngineTorqueMap.from_vehicle(model.vehicle)
    expected = engine.governed_torque(omega, throttle, model.vehicle.engine.braking_coefficient)
    # sympy's arithmetic of the expression against numpy's of the map: 1e-9 apart
    assert torque_at(model, eq, omega, throttle) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("throttle", [0.0, -5.0])
def test_a_closed_throttle_is_engine_braking(system, throttle):
    """Problem 6.9: -c_b omega_e once the pedal is released (0 % and below)."""
    model, eq = system
    c_b = model.vehicle.engine.braking_coefficient
    assert torque_at(model, eq, 300.0, throttle) == pytest.approx(-c_b * 300.0, rel=1e-14)


def test_a_throttle_above_100_is_read_as_100(system):
    model, eq = system
    assert torque_at(model, eq, 300.0, 130.0) == pytest.approx(
        torque_at(model, eq, 300.0, 100.0), rel=1e-15)
