"""Planetary gear set: Willis kinematics, torque balance, power balance, member inertias.

Reference values come from Willis' equation w_s N_s + w_r N_r = (N_s + N_r) w_c,
solved in each test for the case at hand, and from the kinetic energy of the members.
"""

import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.bondgraph import BondGraph, symbol
from drivetrain.components.planetary import (
    Member,
    PlanetaryGearSet,
    PlanetaryParameters,
    planetary_ratio,
)
from drivetrain.errors import ParameterError

N_S, N_R = symbol("N_sun"), symbol("N_ring")
PARAMS = PlanetaryParameters(
    sun_teeth=30, ring_teeth=72, sun_inertia=0.004, ring_inertia=0.02, carrier_inertia=0.012
)
CASES = [  # held member, input, output (Problem 6.6 a-c)
    ("carrier", "ring", "sun"),
    ("sun", "ring", "carrier"),
    ("ring", "sun", "carrier"),
]


def willis_speeds(fixed: str, driver: str, w_in):
    """Each member's speed with ``fixed`` at rest and ``driver`` at ``w_in`` (Willis)."""
    w = {m: sp.Symbol(f"w_{m}") for m in ("sun", "ring", "carrier")}
    eqs = [
        sp.Eq(w["sun"] * N_S + w["ring"] * N_R, (N_S + N_R) * w["carrier"]),
        sp.Eq(w[fixed], 0),
        sp.Eq(w[driver], w_in),
    ]
    sol = sp.solve(eqs, list(w.values()), dict=True)[0]
    return {m: sp.simplify(sol[s]) for m, s in w.items()}


def subs_teeth(expr, params=PARAMS):
    return float(expr.xreplace({N_S: params.sun_teeth, N_R: params.ring_teeth}))


@pytest.mark.parametrize("fixed, driver, driven", CASES)
def test_default_ports_follow_problem_6_6(fixed, driver, driven):
    gear_set = PlanetaryGearSet(PARAMS, fixed=fixed)
    assert (gear_set.held, gear_set.input_member, gear_set.output_member) == (
        Member(fixed),
        Member(driver),
        Member(driven),
    )
    ports = gear_set.build().fragment.ports
    assert (ports["in"], ports["out"]) == (driver, driven)


@pytest.mark.parametrize("fixed, driver, driven", CASES)
def test_graph_kinematics_satisfy_willis(fixed, driver, driven):
    """Flows of all three junctions, with the input driven by a flow source."""
    w_in = symbol("w_in")
    graph = BondGraph()
    ports = graph.add_fragment(PlanetaryGearSet(PARAMS, fixed=fixed).build().fragment, "ps")
    graph.add("speed", "Sf", signal="w_in")
    graph.bond("speed", ports["in"])
    eq = graph.equations()
    expected = willis_speeds(fixed, driver, w_in)
    for member in ("sun", "ring", "carrier"):
        got = eq.flow(ports[member])
        assert sp.simplify(got - expected[member]) == 0, member


@pytest.mark.parametrize("fixed, driver, driven", CASES)
def test_ratio_functions_agree_with_willis(fixed, driver, driven):
    expected = sp.simplify(1 / willis_speeds(fixed, driver, 1)[driven])
    gear_set = PlanetaryGearSet(PARAMS, fixed=fixed)
    assert sp.simplify(gear_set.derive_effective_ratio() - expected) == 0
    assert sp.simplify(planetary_ratio(N_S, N_R, fixed) - expected) == 0
    assert_allclose(gear_set.effective_ratio, subs_teeth(expected), rtol=1e-14)


def test_chosen_input_member_reverses_the_ratio():
    forward = PlanetaryGearSet(PARAMS, fixed="ring", input="sun").effective_ratio
    backward = PlanetaryGearSet(PARAMS, fixed="ring", input="carrier").effective_ratio
    assert_allclose(forward * backward, 1.0, rtol=1e-14)


@pytest.mark.parametrize("fixed, driver, driven", CASES)
def test_lossless_torque_balance_and_power(fixed, driver, driven):
    """Massless set driven in speed against a load torque: power in = power out, and the
    external torques satisfy T_s/N_s = T_r/N_r = -T_c/(N_s+N_r) with zero sum."""
    bare = PlanetaryParameters(sun_teeth=PARAMS.sun_teeth, ring_teeth=PARAMS.ring_teeth)
    graph = BondGraph()
    ports = graph.add_fragment(PlanetaryGearSet(bare, fixed=fixed).build().fragment, "ps")
    graph.add("speed", "Sf", signal="w_in")
    graph.add("load", "Se", signal="T_L")
    b_in = graph.bond("speed", ports["in"])
    b_out = graph.bond(ports["out"], "load")
    eq = graph.equations()
    p_in = eq.efforts[b_in.index] * eq.flows[b_in.index]
    p_out = eq.efforts[b_out.index] * eq.flows[b_out.index]
    assert sp.simplify(p_in - p_out) == 0
    # torques applied to the set by its surroundings, on bonds pointing into it
    held = graph.bonds_of("ps.held")[0]
    torque = {
        driver: eq.efforts[b_in.index],
        driven: -eq.efforts[b_out.index],
        fixed: eq.efforts[held.index],
    }
    assert sp.simplify(sum(torque.values())) == 0
    assert sp.simplify(torque["sun"] / N_S - torque["ring"] / N_R) == 0
    assert sp.simplify(torque["carrier"] / (N_S + N_R) + torque["sun"] / N_S) == 0


@pytest.mark.parametrize("fixed, driver, driven", CASES)
def test_member_inertias_merge_into_the_energy_equivalent(fixed, driver, driven):
    gear_set = PlanetaryGearSet(PARAMS, fixed=fixed)
    graph = BondGraph()
    ports = graph.add_fragment(gear_set.build().fragment, "ps")
    graph.add("torque", "Se", signal="T_in")
    graph.bond("torque", ports["in"])
    eq = graph.equations()
    assert eq.state_names() == [f"p_ps.{driver}_inertia"]
    speeds = willis_speeds(fixed, driver, 1)
    inertia = {"sun": PARAMS.sun_inertia, "ring": PARAMS.ring_inertia}
    inertia["carrier"] = PARAMS.carrier_inertia
    # kinetic energy of the moving members per unit input speed squared, times 2
    expected = sum(inertia[m] * subs_teeth(speeds[m]) ** 2 for m in (driver, driven))
    values = {symbol(b.symbol): b.value for b in gear_set.build().bindings}
    got = float(eq.effective_parameters[f"ps.{driver}_inertia"].xreplace(values))
    assert_allclose(got, expected, rtol=1e-13)
    assert sp.simplify(eq.power_balance()) == 0


def test_reaction_torque_signal_is_the_held_members_effort():
    built = PlanetaryGearSet(PARAMS, fixed="sun").build()
    torque = built.signals["planetary_reaction_torque"]
    assert (torque.element, torque.variable, torque.unit) == ("held", "e", "N m")
    assert built.fragment.graph.elements["held"].kind == "Sf"
    assert built.fragment.graph.elements["held"].value == 0
    # the held member's inertia stores nothing and is left out
    assert "sun_inertia" not in built.fragment.graph.elements


def test_parameter_validation_names_the_field():
    with pytest.raises(ParameterError, match="planetary.ring_teeth"):
        PlanetaryParameters(sun_teeth=40, ring_teeth=40)
    with pytest.raises(ParameterError, match="planetary.sun_teeth"):
        PlanetaryParameters(sun_teeth=30.5, ring_teeth=72)
    with pytest.raises(ParameterError, match="planetary.carrier_inertia"):
        PlanetaryParameters(sun_teeth=30, ring_teeth=72, carrier_inertia=-1.0)
    with pytest.raises(ParameterError, match="fixed = 'planet'"):
        PlanetaryGearSet(PARAMS, fixed="planet").build()
    with pytest.raises(ParameterError, match="held member"):
        PlanetaryGearSet(PARAMS, fixed="ring", input="ring").build()
