"""Dual-mass flywheel: two inertias, a (two-stage) spring and a damper between them."""

import dataclasses

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.bondgraph import BondGraph, symbol
from drivetrain.components.dual_mass import (
    DualMassFlywheel,
    DualMassFlywheelParameters,
    two_stage_spring_torque,
)
from drivetrain.errors import ParameterError

LINEAR = DualMassFlywheelParameters(
    primary_inertia=0.14, secondary_inertia=0.08, stiffness=350.0, damping=1.5
)
TWO_STAGE = DualMassFlywheelParameters(
    primary_inertia=0.14,
    secondary_inertia=0.08,
    stiffness=350.0,
    damping=1.5,
    second_stage_stiffness=1200.0,
    stage_angle=0.35,
)


def driven(params):
    built = DualMassFlywheel(params).build()
    graph = BondGraph()
    ports = graph.add_fragment(built.fragment, "dmf")
    graph.add("torque", "Se", signal="T")
    graph.bond("torque", ports["in"])
    values = {symbol(b.symbol): b.value for b in built.bindings}
    return graph.equations(), values


def test_linear_equations_are_the_two_inertia_spring_damper():
    eq, _ = driven(LINEAR)
    assert eq.state_names() == [
        "p_dmf.primary_inertia",
        "q_dmf.spring",
        "p_dmf.secondary_inertia",
    ]
    p1, q, p2 = eq.states
    i1, i2, k, c, t = (symbol(s) for s in ("I_dm1", "I_dm2", "k_dm1", "R_dm", "T"))
    slip = p1 / i1 - p2 / i2
    hand = [t - k * q - c * slip, slip, k * q + c * slip]  # Newton on each mass
    for got, expected in zip(eq.rhs, hand, strict=True):
        assert sp.simplify(got - expected) == 0
    assert sp.simplify(eq.power_balance()) == 0


def test_two_stage_torque_function_by_hand():
    k1, k2, q1 = 350.0, 1200.0, 0.35
    q = np.array([-0.6, -0.35, -0.1, 0.0, 0.2, 0.35, 0.5])
    inside = np.abs(q) <= q1
    hand = np.where(inside, k1 * q, np.sign(q) * (k1 * q1 + k2 * (np.abs(q) - q1)))
    assert_allclose(two_stage_spring_torque(q, k1, k2, q1), hand, rtol=1e-15)


def test_two_stage_law_in_the_equations_matches_the_function():
    eq, values = driven(TWO_STAGE)
    _, q, _ = eq.states
    spring_torque = eq.effort("dmf.spring").xreplace(values)
    fn = sp.lambdify(q, spring_torque)
    qs = np.linspace(-0.8, 0.8, 33)
    expected = two_stage_spring_torque(qs, 350.0, 1200.0, 0.35)
    assert_allclose([float(fn(x)) for x in qs], expected, rtol=1e-14, atol=1e-12)


def test_linearisation_at_zero_twist_sees_the_first_stage():
    """Natural frequency of the free two-mass system: w^2 = k_1 (1/I_1 + 1/I_2)."""
    eq, values = driven(dataclasses.replace(TWO_STAGE, damping=0.0))
    A, *_ = eq.linearise({eq.states[1]: 0.0})
    a = np.array(A.xreplace(values), dtype=float)
    omega = np.abs(np.linalg.eigvals(a).imag).max()
    assert_allclose(omega**2, 350.0 * (1 / 0.14 + 1 / 0.08), rtol=1e-12)


def test_signals_and_ports():
    built = DualMassFlywheel(TWO_STAGE).build()
    assert built.fragment.ports == {"in": "primary", "out": "secondary"}
    twist = built.signals["dual_mass_twist"]
    assert (twist.element, twist.variable, twist.unit) == ("spring", "q", "rad")
    assert built.fragment.graph.elements["spring"].law is not None
    assert DualMassFlywheel(LINEAR).build().fragment.graph.elements["spring"].law is None


def test_second_stage_needs_both_values():
    with pytest.raises(ParameterError, match="dual_mass_flywheel.stage_angle"):
        DualMassFlywheelParameters(
            primary_inertia=0.1,
            secondary_inertia=0.1,
            stiffness=300.0,
            damping=1.0,
            second_stage_stiffness=900.0,
        )
    with pytest.raises(ParameterError, match="dual_mass_flywheel.primary_inertia"):
        DualMassFlywheelParameters(
            primary_inertia=0.0, secondary_inertia=0.1, stiffness=300.0, damping=1.0
        )
