"""Power balance of derived bond-graph equations: dE/dt = source power - dissipated power.

``StateEquations.power_balance()`` is dE/dt along the derived equations minus (power
from the sources - power into the resistors). Junctions, transformers, gyrators and
the DTF are power-conserving, so for every correct derivation this is identically
zero, whatever the structure, the bond directions or the causality chosen.
Random linear graphs are generated with hypothesis; fixed graphs cover derivative
causality (merged and coupled elimination), an algebraic loop and non-linear laws,
whose stored energy is the integral of the law.
"""

import itertools

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, assume, given, note, settings
from hypothesis import strategies as st

from drivetrain.bondgraph import BondGraph
from drivetrain.errors import BondGraphError, CausalityError

ONE_PORTS = ("Se", "Sf", "I", "C", "R")
PARAMETER = {"I": "J", "C": "k", "R": "c"}


def vanishes(expr) -> bool:
    """Exact zero test for the rational expressions a linear graph produces."""
    expr = sp.cancel(sp.together(expr))
    return expr == 0 or sp.simplify(expr) == 0


def graph_text(bg):
    els = ", ".join(f"{n}:{e.kind}" for n, e in bg.elements.items())
    bonds = ", ".join(f"{b.tail}->{b.head}" for b in bg.bonds)
    return f"elements [{els}] bonds [{bonds}]"


@st.composite
def linear_bond_graphs(draw, max_one_ports=5, max_elements=9):
    """A random tree of 0/1 junctions carrying sources, storage and resistors.

    Junction-to-junction links are a plain bond or go through a TF or GY with a
    symbolic modulus; every bond direction is drawn at random. A tree of alternating
    junction types is a series-parallel network (two equal junction types joined
    directly act as one, which is also allowed); one extra bond between two
    junctions may close a loop.
    """
    bg = BondGraph("random")
    ids = itertools.count(1)
    budget = [draw(st.integers(2, max_one_ports))]

    def link(a, b):
        if draw(st.booleans()):
            bg.bond(a, b)
        else:
            bg.bond(b, a)

    def grow(junction, depth):
        n_children = draw(st.integers(1, 3))
        for _ in range(n_children):
            if budget[0] <= 0:
                return
            room = len(bg.elements) + 2 <= max_elements - budget[0]
            if depth < 2 and room and draw(st.integers(0, 3)) == 0:
                sub = bg.add(f"j{next(ids)}", draw(st.sampled_from(["0", "1"])))
                via = draw(st.sampled_from(["bond", "TF", "GY"]))
                if via == "bond":
                    link(junction, sub)
                else:
                    two = bg.add(f"{via.lower()}{next(ids)}", via, f"n{next(ids)}")
                    # the bond into a two-port is its input: either side may be the input
                    first, second = (junction, sub) if draw(st.booleans()) else (sub, junction)
                    bg.bond(first, two)
                    bg.bond(two, second)
                grow(sub, depth + 1)
            else:
                kind = draw(st.sampled_from(ONE_PORTS))
                i = next(ids)
                name = f"{kind}{i}"
                value = f"{PARAMETER[kind]}{i}" if kind in PARAMETER else None
                bg.add(name, kind, value)
                link(junction, name)
                budget[0] -= 1

    root = bg.add("j0", draw(st.sampled_from(["0", "1"])))
    grow(root, 0)
    while budget[0] > 0 and len(bg.bonds_of(root)) < 2:
        grow(root, 0)
    # optionally one more bond between two junctions: a loop in the junction structure
    junctions = [n for n, e in bg.elements.items() if e.kind in ("0", "1")]
    if len(junctions) >= 2 and draw(st.booleans()):
        a, b = draw(st.permutations(junctions))[:2]
        link(a, b)
    return bg


def equations_or_skip(bg):
    try:
        return bg.equations()
    except CausalityError:
        assume(False)
    except BondGraphError as exc:
        # structural limits of explicit state equations (an input's derivative fed back
        # into the states, a higher-index system, a loop without resistance whose flow
        # split is undefined) are reported to the user; they are not derivation bugs
        if "derivative causality" in str(exc) or "cannot solve the algebraic loop" in str(exc):
            assume(False)
        raise


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(linear_bond_graphs())
def test_random_linear_graphs_conserve_power(bg):
    note(graph_text(bg))
    eq = equations_or_skip(bg)
    note(f"rhs {eq.rhs}")
    assert vanishes(eq.power_balance())


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(linear_bond_graphs())
def test_random_linear_graphs_satisfy_tellegen(bg):
    """Tellegen's theorem, computed from the bond variables instead of the stored energy:
    the power into all one-ports together (storage at its derived rate, sources, resistors)
    vanishes, because junctions and two-ports pass every watt on."""
    note(graph_text(bg))
    eq = equations_or_skip(bg)
    total = sp.Integer(0)
    for name, el in bg.elements.items():
        if el.kind in ONE_PORTS:
            b = bg.bonds_of(name)[0]
            sign = 1 if b.head == name else -1
            total += sign * eq.efforts[b.index] * eq.flows[b.index]
    assert vanishes(total)


# -- fixed graphs ---------------------------------------------------------------------------


def build(elements, bonds):
    bg = BondGraph()
    for name, kind, *rest in elements:
        bg.add(name, kind, rest[0] if rest else None)
    for a, b in bonds:
        bg.bond(a, b)
    return bg


def test_example_6_2_1_power_balance_by_hand():
    """E = p^2/(2J) + K q^2/2; dE/dt = (p/J)(T - K q - B p/J) + K q p/J = T w - B w^2."""
    eq = build(
        [("T", "Se"), ("w", "1"), ("I1", "I", "J"), ("C1", "C", "K"), ("R1", "R", "B")],
        [("T", "w"), ("w", "I1"), ("w", "C1"), ("w", "R1")],
    ).equations()
    T, J, K, p, q = sp.symbols("T J K p_I1 q_C1", real=True)
    assert vanishes(eq.stored_energy() - (p**2 / (2 * J) + K * q**2 / 2))
    assert vanishes(eq.power_balance())


def test_rigid_gear_pair_merged_inertia():
    eq = build(
        [("T", "Se"), ("w1", "1"), ("I1", "I", "J1"), ("tf", "TF", "n"), ("w2", "1"),
         ("I2", "I", "J2"), ("R2", "R", "b")],
        [("T", "w1"), ("w1", "I1"), ("w1", "tf"), ("tf", "w2"), ("w2", "I2"), ("w2", "R2")],
    ).equations()
    assert eq.eliminated == {"I2": "I1"}
    # the merged state's energy is that of the combined inertia: p^2 / (2 (J1 + J2/n^2))
    J1, J2, n, p = sp.symbols("J1 J2 n p_I1", real=True)
    assert vanishes(eq.stored_energy() - p**2 / (2 * (J1 + J2 / n**2)))
    assert vanishes(eq.power_balance())


def test_springs_in_series_merged_compliance():
    eq = build(
        [("F", "Sf"), ("a", "0"), ("C1", "C", "k1"), ("m", "1"), ("b", "0"),
         ("C2", "C", "k2"), ("R", "R", "c")],
        [("F", "a"), ("a", "C1"), ("a", "m"), ("m", "b"), ("b", "C2"), ("b", "R")],
    ).equations()
    assert eq.eliminated == {"C2": "C1"}
    assert vanishes(eq.power_balance())


def test_dtf_with_carrier_inertia_coupled_elimination():
    eq = build(
        [("T", "Se"), ("c", "1"), ("Ic", "I", "Ic"), ("d", "DTF"), ("L", "1"),
         ("IL", "I", "JL"), ("RL", "R", "bL"), ("R", "1"), ("IR", "I", "JR"),
         ("RR", "R", "bR")],
        [("T", "c"), ("c", "Ic"), ("c", "d"), ("d", "L"), ("d", "R"), ("L", "IL"),
         ("L", "RL"), ("R", "IR"), ("R", "RR")],
    ).equations()
    assert len(eq.states) == 2
    assert list(eq.eliminated.values())[0].startswith("coupled")
    assert vanishes(eq.power_balance())


def test_inertia_on_a_flow_source_and_spring_on_an_effort_source():
    """Decoupled derivative causality: their energy follows the inputs, at rates dF_dt, dE_dt.

    Guards against power_balance() leaving out the energy rate of storage elements
    whose energy depends on an input rather than a state.
    """
    eq = build(
        [("E", "Se"), ("z", "0"), ("C", "C", "k"), ("R1", "R", "r"), ("F", "Sf"), ("o", "1"),
         ("M", "I", "m"), ("R2", "R", "c")],
        [("E", "z"), ("z", "C"), ("z", "R1"), ("F", "o"), ("o", "M"), ("o", "R2")],
    ).equations()
    assert eq.states == []
    assert vanishes(eq.power_balance())


def test_algebraic_loop_of_resistors():
    """C discharging through R1 in series with R2 || R3 (solved symbolically)."""
    eq = build(
        [("C", "C", "k"), ("A", "0"), ("B", "1"), ("R1", "R", "R1"), ("D", "0"),
         ("R2", "R", "R2"), ("E", "1"), ("R3", "R", "R3")],
        [("A", "C"), ("A", "B"), ("B", "R1"), ("B", "D"), ("D", "R2"), ("D", "E"),
         ("E", "R3")],
    ).equations()
    assert "R1" in eq.causality.arbitrary
    assert vanishes(eq.power_balance())


def test_two_inertia_shaft_through_gyrator_and_transformer():
    """A DC motor (GY) driving a geared load through a compliant shaft."""
    eq = build(
        [("V", "Se"), ("i", "1"), ("L", "I", "L"), ("Ra", "R", "Ra"), ("gy", "GY", "Km"),
         ("wm", "1"), ("Jm", "I", "Jm"), ("tf", "TF", "n"), ("z", "0"), ("rel", "1"),
         ("K", "C", "k"), ("Rs", "R", "cs"), ("wl", "1"), ("Jl", "I", "Jl")],
        [("V", "i"), ("i", "L"), ("i", "Ra"), ("i", "gy"), ("gy", "wm"), ("wm", "Jm"),
         ("wm", "tf"), ("tf", "z"), ("z", "rel"), ("rel", "K"), ("rel", "Rs"),
         ("z", "wl"), ("wl", "Jl")],
    ).equations()
    assert len(eq.states) == 4
    assert vanishes(eq.power_balance())


def test_dependent_spring_whose_flow_is_the_whole_state_equation():
    """Two springs on one 1-junction and nothing else: dq_C1/dt is exactly the dependent
    spring's unknown flow. Guards against that unknown being replaced by a Python int 0
    (sympy's xreplace of a bare symbol), which crashed the derivation with AttributeError.
    """
    bg = build([("j", "1"), ("C1", "C", "k1"), ("C2", "C", "k2")], [("C1", "j"), ("C2", "j")])
    eq = bg.equations()
    k1, k2 = sp.symbols("k1 k2", real=True)
    # k1 q1 + k2 q2 = 0 and dq1/dt = dq2/dt: nothing can move
    assert eq.eliminated == {"C2": "C1"}
    assert eq.rhs == [0]
    assert vanishes(eq.effective_parameters["C1"] - k1 * k2 / (k1 + k2))
    assert vanishes(eq.power_balance())


# -- non-linear laws ------------------------------------------------------------------------


def nonlinear_oscillator(spring_law, inertia_law=None):
    """Torque T on an inertia with a spring and a quadratic damper on one 1-junction."""
    bg = BondGraph()
    bg.add("T", "Se")
    bg.add("w", "1")
    if inertia_law is None:
        bg.add("J", "I", "J")
    else:
        bg.add("J", "I", law=inertia_law)
    bg.add("K", "C", law=spring_law)
    bg.add("D", "R", law="c*f*Abs(f)")
    for name in ("J", "K", "D"):
        bg.bond("w", name)
    bg.bond("T", "w")
    return bg


def test_duffing_spring_energy_and_power_balance():
    """Guards against stored_energy() leaving out elements with a non-linear law: the power
    balance of a Duffing spring was minus the spring's power, -(k q + k3 q**3) p/J, instead
    of zero."""
    eq = nonlinear_oscillator("k*q + k3*q**3").equations()
    J, k, k3, p, q = sp.symbols("J k k3 p_J q_K", real=True)
    assert vanishes(eq.stored_energy() - (p**2 / (2 * J) + k * q**2 / 2 + k3 * q**4 / 4))
    assert vanishes(eq.power_balance())


def test_nonlinear_inertia_energy_is_the_integral_of_its_flow_law():
    eq = nonlinear_oscillator("k*q", inertia_law="p/m0 + a*p**3").equations()
    m0, a, k, p, q = sp.symbols("m0 a k p_J q_K", real=True)
    assert vanishes(eq.stored_energy() - (p**2 / (2 * m0) + a * p**4 / 4 + k * q**2 / 2))
    assert vanishes(eq.power_balance())


def test_backlash_spring_power_balance_at_random_points():
    """A piecewise law: the balance is zero on every branch (checked away from the kinks)."""
    law = "Piecewise((k*(q - b/2), q > b/2), (k*(q + b/2), q < -b/2), (0, True))"
    eq = nonlinear_oscillator(law).equations()
    balance = eq.power_balance()
    rng = np.random.default_rng(5)
    names = ("T", "J", "k", "b", "c", "p_J", "q_K")
    for q in (-0.37, -0.05, 0.02, 0.41):  # both contact flanks and inside the gap (b = 0.2)
        values = zip(names, rng.uniform(0.5, 2.0, len(names)), strict=True)
        point = {sp.Symbol(n, real=True): v for n, v in values}
        point[sp.Symbol("b", real=True)] = 0.2
        point[sp.Symbol("q_K", real=True)] = q
        assert abs(complex(balance.xreplace(point))) < 1e-9
    # the energy is the dead zone's: nothing inside the gap, k (|q| - b/2)**2 / 2 outside
    energy = eq.stored_energy().xreplace({sp.Symbol("p_J", real=True): 0})
    for q, want in ((0.05, 0.0), (0.3, 2.0 * (0.3 - 0.1) ** 2 / 2), (-0.5, 2.0 * 0.4**2 / 2)):
        value = energy.xreplace({sp.Symbol("q_K", real=True): q, sp.Symbol("k", real=True): 2.0,
                                 sp.Symbol("b", real=True): 0.2})
        assert abs(float(value) - want) < 1e-12


def test_law_without_a_closed_form_integral_is_reported():
    eq = nonlinear_oscillator("k*exp(sin(q))").equations()
    with pytest.raises(BondGraphError, match=r"'K': cannot integrate its law k\*exp\(sin\(q\)\)"):
        eq.power_balance()
