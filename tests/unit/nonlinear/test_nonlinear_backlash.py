"""Elasto-backlash laws of components.backlash against the characteristic written out here."""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.bondgraph import symbol
from drivetrain.components.backlash import (
    DEFAULT_CONTACT_DAMPING,
    DEFAULT_CONTACT_STIFFNESS,
    Backlash,
    BacklashParameters,
    backlash_damping_torque,
    backlash_energy,
    backlash_laws,
    backlash_spring_torque,
    backlash_torque,
    contact_state,
    resolve_backlash,
)
from drivetrain.errors import ParameterError
from drivetrain.parameters import load_vehicle

B, K, D = 0.04, 1.0e4, 150.0


def characteristic(q: float, w: float) -> float:
    """ElastoBacklash torque, case by case: no pull, damping limited by the spring part."""
    if q > B / 2:
        tc, td = K * (q - B / 2), D * w
        return 0.0 if tc + td <= 0 else tc + min(tc, td)
    if q < -B / 2:
        tc, td = K * (q + B / 2), D * w
        return 0.0 if tc + td >= 0 else tc + max(tc, td)
    return 0.0


@pytest.fixture(scope="module")
def grid():
    q = np.linspace(-0.06, 0.06, 121)
    w = np.linspace(-3.0, 3.0, 61)
    Q, W = np.meshgrid(q, w)
    return Q.ravel(), W.ravel()


def test_torque_follows_the_characteristic(grid):
    q, w = grid
    expected = np.array([characteristic(a, b) for a, b in zip(q, w, strict=True)])
    assert_allclose(backlash_torque(q, w, B, K, D), expected, rtol=1e-12, atol=1e-12)


def test_bond_graph_laws_add_up_to_the_characteristic(grid):
    q, w = grid
    qs = symbol("q_x.spring")
    spring, damper = backlash_laws(qs, sp.Float(B), sp.Float(K), sp.Float(D))
    c_fn = sp.lambdify([symbol("q")], spring, "numpy")
    r_fn = sp.lambdify([qs, symbol("f")], damper, "numpy")
    expected = np.array([characteristic(a, b) for a, b in zip(q, w, strict=True)])
    total = np.asarray(c_fn(q)) + np.asarray(r_fn(q, w))
    assert_allclose(total, expected, rtol=1e-12, atol=1e-12)


def test_damper_part_never_delivers_power(grid):
    q, w = grid
    power = backlash_damping_torque(q, w, B, K, D) * w
    assert np.all(power >= -1e-12)
    # and it is not trivially zero: in contact with a moderate rate it is d f^2
    assert_allclose(backlash_damping_torque(0.03, 0.2, B, K, D) * 0.2, D * 0.2**2, rtol=1e-12)


def test_contact_never_pulls(grid):
    q, w = grid
    tau = backlash_torque(q, w, B, K, D)
    assert np.all(tau[q > B / 2] >= 0.0)
    assert np.all(tau[q < -B / 2] <= 0.0)
    assert np.all(tau[np.abs(q) <= B / 2] == 0.0)


@pytest.mark.parametrize("h", [1e-3, 1e-5, 1e-7])
def test_torque_is_continuous_at_first_contact(h):
    # entering with d f > k h the damping part is limited to the spring part: 2 k h
    assert_allclose(backlash_torque(B / 2 + h, 1.0, B, K, D), 2 * K * h, rtol=1e-9)
    assert_allclose(backlash_torque(-B / 2 - h, -1.0, B, K, D), -2 * K * h, rtol=1e-9)


def test_energy_derivative_is_the_spring_torque():
    q = np.array([-0.05, -0.03, -0.021, 0.0, 0.015, 0.0205, 0.035, 0.05])
    h = 1e-7
    slope = (backlash_energy(q + h, B, K) - backlash_energy(q - h, B, K)) / (2 * h)
    assert_allclose(slope, backlash_spring_torque(q, B, K), rtol=1e-6, atol=1e-6)


def test_contact_codes():
    q = np.array([-0.03, -0.02, 0.0, 0.02, 0.021])
    assert contact_state(q, B).tolist() == [-1, 0, 0, 0, 1]


def test_driveshaft_lash_takes_the_shafts_stiffness_and_damping():
    textbook = load_vehicle("textbook")
    comp = resolve_backlash(
        "driveshaft",
        BacklashParameters(width=0.05),
        shaft_stiffness=textbook.driveshaft.stiffness,
        shaft_damping=textbook.driveshaft.damping,
    )
    assert (comp.stiffness, comp.damping) == (10000.0, 200.0)  # Table 6.1 k_S, R_Sv
    assert comp.name == "driveshaft_lash"
    half = comp.for_side("left")
    assert (half.name, half.signal_prefix) == ("driveshaft_left_lash", "driveshaft_left")
    built = half.build()
    bound = {b.symbol: b.value for b in built.bindings}
    assert_allclose([bound["k_SL"], bound["R_SvL"], bound["b_SL"]], [5000.0, 100.0, 0.05])
    assert set(built.signals) == {"driveshaft_left_twist", "driveshaft_left_torque"}


def test_gear_lash_defaults_and_explicit_values():
    default = resolve_backlash(
        "gearbox", BacklashParameters(width=0.01), shaft_stiffness=1.0, shaft_damping=1.0
    )
    assert (default.stiffness, default.damping) == (
        DEFAULT_CONTACT_STIFFNESS,
        DEFAULT_CONTACT_DAMPING,
    )
    given = resolve_backlash(
        "final_drive",
        BacklashParameters(width=0.01, contact_stiffness=3e4, contact_damping=5.0),
        shaft_stiffness=1.0,
        shaft_damping=1.0,
    )
    assert (given.stiffness, given.damping, given.name) == (3e4, 5.0, "final_drive_lash")


def test_invalid_values_name_the_parameter():
    with pytest.raises(ParameterError, match="lash.width"):
        BacklashParameters(width=-0.01)
    with pytest.raises(ParameterError, match="lash.contact_stiffness"):
        BacklashParameters(width=0.01, contact_stiffness=0.0)
    with pytest.raises(ParameterError, match="stiffness"):
        Backlash(width=0.01, stiffness=-1.0, damping=0.0)
    with pytest.raises(ParameterError, match="gearbox, final_drive, driveshaft"):
        resolve_backlash("clutch", BacklashParameters(width=0.01), shaft_stiffness=1.0,
                         shaft_damping=0.0)


def test_fragment_ports_share_the_torque_junction():
    built = Backlash(width=0.01, stiffness=1e4, damping=1.0, name="x").build()
    frag = built.fragment
    assert frag.ports == {"in": "torque", "out": "torque"}
    assert frag.graph.elements["torque"].kind == "0"
    assert {n: (s.element, s.variable, s.unit) for n, s in built.signals.items()} == {
        "lash_twist": ("spring", "q", "rad"),
        "lash_torque": ("torque", "e", "N m"),
    }
    # the damper's law reads the spring's state under the name it has once placed
    assert symbol("q_x.spring") in frag.graph.elements["damper"].law.free_symbols
