"""Causality assignment (SCAP): determinism, conflicts, integral/derivative storage, R causality.

Expected strokes are worked out by hand from the junction rules: a 0-junction has
exactly one bond bringing effort in, a 1-junction exactly one bond bringing flow in
(i.e. all other bonds bring effort in).
"""

import pytest

from drivetrain.bondgraph import BondGraph, assign_causality
from drivetrain.errors import BondGraphError, CausalityError


def build(elements, bonds):
    bg = BondGraph()
    for name, kind, *rest in elements:
        bg.add(name, kind, rest[0] if rest else None)
    for a, b in bonds:
        bg.bond(a, b)
    return bg


def torsional():
    """Example 6.2.1: T drives J, K and B on one common-speed junction."""
    return build(
        [("T", "Se"), ("w", "1"), ("I1", "I", "J"), ("C1", "C", "K"), ("R1", "R", "B")],
        [("T", "w"), ("w", "I1"), ("w", "C1"), ("w", "R1")],
    )


def two_inertias_on_one_junction(first, second):
    """Two inertias forced to the same speed: exactly one can hold a state."""
    elements = {"I1": ("I1", "I", "J1"), "I2": ("I2", "I", "J2")}
    return build(
        [("T", "Se"), ("w", "1"), elements[first], elements[second]],
        [("T", "w"), ("w", "I1"), ("w", "I2")],
    )


# -- the strokes of a simple graph, by hand ---------------------------------------------


def test_example_6_2_1_strokes_by_hand():
    """Se gives effort to the 1-junction; the I takes effort (integral); C and R give effort."""
    c = assign_causality(torsional())
    # bond order: T->w, w->I1, w->C1, w->R1
    assert c.effort_into == {0: "w", 1: "I1", 2: "w", 3: "w"}
    assert c.integral == ["I1", "C1"]
    assert c.derivative == []
    assert c.conductance == []
    assert c.arbitrary == []  # the I fixes the common flow, so R1 is forced


def test_every_bond_gets_a_causality_and_junction_rules_hold():
    """On every junction exactly one bond imposes the common variable."""
    bg = build(
        [("T", "Se"), ("w1", "1"), ("J1", "I", "J1"), ("z", "0"), ("rel", "1"),
         ("K", "C", "k"), ("Rs", "R", "c"), ("w2", "1"), ("J2", "I", "J2")],
        [("T", "w1"), ("w1", "J1"), ("w1", "z"), ("z", "rel"), ("rel", "K"), ("rel", "Rs"),
         ("z", "w2"), ("w2", "J2")],
    )
    c = assign_causality(bg)
    assert set(c.effort_into) == set(range(len(bg.bonds)))
    for name, el in bg.elements.items():
        if el.kind not in ("0", "1"):
            continue
        bonds = bg.bonds_of(name)
        effort_in = sum(1 for b in bonds if c.effort_into[b.index] == name)
        # 0: one bond brings effort in; 1: all but one bond bring effort in
        expected = 1 if el.kind == "0" else len(bonds) - 1
        assert effort_in == expected, name


# -- determinism ------------------------------------------------------------------------


def test_same_graph_twice_gives_the_same_assignment():
    bg = two_inertias_on_one_junction("I1", "I2")
    first = assign_causality(bg)
    second = assign_causality(bg)
    again = assign_causality(two_inertias_on_one_junction("I1", "I2"))
    for other in (second, again):
        assert other.effort_into == first.effort_into
        assert other.integral == first.integral
        assert other.derivative == first.derivative


@pytest.mark.parametrize(
    ("first", "second"),
    [("I1", "I2"), ("I2", "I1")],
)
def test_order_of_elements_decides_which_storage_is_integral(first, second):
    """The storage element added first gets integral causality, the other derivative."""
    c = assign_causality(two_inertias_on_one_junction(first, second))
    assert c.integral == [first]
    assert c.derivative == [second]


def test_order_of_springs_in_series_decides_the_independent_one():
    """Two springs carrying one torque (0-junctions joined by a 1-junction)."""
    def springs(order):
        els = {"C1": ("C1", "C", "k1"), "C2": ("C2", "C", "k2")}
        return build(
            [("F", "Sf"), ("a", "0"), ("m", "1"), ("b", "0"), ("R", "R", "c"),
             *(els[n] for n in order)],
            [("F", "a"), ("a", "C1"), ("a", "m"), ("m", "b"), ("b", "C2"), ("b", "R")],
        )

    assert assign_causality(springs(["C1", "C2"])).derivative == ["C2"]
    assert assign_causality(springs(["C2", "C1"])).derivative == ["C1"]


# -- conflicts --------------------------------------------------------------------------


def _conflict_message(bg):
    with pytest.raises(CausalityError) as info:
        assign_causality(bg)
    return str(info.value)


def test_two_effort_sources_on_one_zero_junction_conflict():
    msg = _conflict_message(build(
        [("E1", "Se"), ("E2", "Se"), ("z", "0"), ("C", "C", "k")],
        [("E1", "z"), ("E2", "z"), ("z", "C")],
    ))
    assert "'E1'" in msg and "'E2'" in msg
    assert "effort" in msg


def test_two_flow_sources_on_one_one_junction_conflict():
    """Guards against the message calling the flow sources' clash an 'effort' clash."""
    msg = _conflict_message(build(
        [("F1", "Sf"), ("F2", "Sf"), ("o", "1"), ("M", "I", "m")],
        [("F1", "o"), ("F2", "o"), ("o", "M")],
    ))
    assert "'F1'" in msg and "'F2'" in msg
    assert "flow" in msg and "effort" not in msg


def test_effort_sources_through_a_transformer_conflict():
    """The TF passes E1's effort on: E1 and E2 then impose the effort of one 0-junction."""
    msg = _conflict_message(build(
        [("E1", "Se"), ("tf", "TF", "n"), ("z", "0"), ("E2", "Se"), ("C", "C", "k")],
        [("E1", "tf"), ("tf", "z"), ("E2", "z"), ("z", "C")],
    ))
    assert "'E1'" in msg and "'E2'" in msg


def test_flow_sources_through_a_gyrator_conflict():
    """A GY turns F1's flow into an effort: F1 and an effort source clash at the 0-junction."""
    msg = _conflict_message(build(
        [("F1", "Sf"), ("gy", "GY", "r"), ("z", "0"), ("E2", "Se")],
        [("F1", "gy"), ("gy", "z"), ("E2", "z")],
    ))
    assert "'F1'" in msg and "'E2'" in msg


def test_effort_sources_on_both_dtf_outputs_and_input_conflict():
    """DTF: one effort fixes all three (e_L = e_R = e_in/2), so a second Se clashes."""
    msg = _conflict_message(build(
        [("E1", "Se"), ("d", "DTF"), ("L", "0"), ("R", "0"), ("E2", "Se"), ("C", "C", "k")],
        [("E1", "d"), ("d", "L"), ("d", "R"), ("L", "E2"), ("R", "C")],
    ))
    assert "'E1'" in msg and "'E2'" in msg


def test_parallel_rigid_paths_conflict_names_the_junction():
    """Two storage-free paths bring E's effort to one 0-junction: the flow split is undefined."""
    msg = _conflict_message(build(
        [("E", "Se"), ("z1", "0"), ("a", "1"), ("b", "1"), ("z2", "0"), ("C", "C", "k")],
        [("E", "z1"), ("z1", "a"), ("z1", "b"), ("a", "z2"), ("b", "z2"), ("z2", "C")],
    ))
    assert "'z2'" in msg and "'E'" in msg


def test_conflict_messages_name_each_element_once():
    """Guards against "'E', 'E' all impose its effort" and "'E1' all demand it": each
    element is named once, with a verb that agrees with one or many."""
    msg = _conflict_message(build(
        [("E", "Se"), ("z1", "0"), ("a", "1"), ("b", "1"), ("z2", "0"), ("C", "C", "k")],
        [("E", "z1"), ("z1", "a"), ("z1", "b"), ("a", "z2"), ("b", "z2"), ("z2", "C")],
    ))
    assert msg == "causality conflict at 'z2' (0): 'E' imposes its effort through 2 bonds"
    msg = _conflict_message(build([("E1", "Se"), ("o", "1")], [("E1", "o")]))
    assert msg == "causality conflict at 'o' (1): no element imposes its flow; 'E1' demands it"
    msg = _conflict_message(build(
        [("E1", "Se"), ("E2", "Se"), ("z", "0"), ("C", "C", "k")],
        [("E1", "z"), ("E2", "z"), ("z", "C")],
    ))
    assert msg == "causality conflict on bond ['E2', 'z']: 'E1' and 'E2' both impose its effort"


@pytest.mark.parametrize(
    ("names", "phrase"),
    [
        (["A"], "'A' imposes"),
        (["A", "A", "A"], "'A' imposes"),
        (["A", "B"], "'A' and 'B' both impose"),
        (["A", "B", "A"], "'A' and 'B' both impose"),
        (["A", "B", "C"], "'A', 'B' and 'C' all impose"),
    ],
)
def test_conflict_subject_grammar(names, phrase):
    from drivetrain.bondgraph.causality import _subject

    assert _subject(names, "imposes", "impose") == phrase


def test_conflict_is_a_bond_graph_error():
    assert issubclass(CausalityError, BondGraphError)


# -- storage and resistor causality ------------------------------------------------------


def test_rigid_gear_pair_puts_the_second_inertia_in_derivative_causality():
    bg = build(
        [("T", "Se"), ("w1", "1"), ("I1", "I", "J1"), ("tf", "TF", "n"), ("w2", "1"),
         ("I2", "I", "J2")],
        [("T", "w1"), ("w1", "I1"), ("w1", "tf"), ("tf", "w2"), ("w2", "I2")],
    )
    c = assign_causality(bg)
    assert c.integral == ["I1"]
    assert c.derivative == ["I2"]
    # the dependent inertia gives effort to its junction (bond w2->I2 is index 4)
    assert c.effort_into[4] == "w2"


def test_spring_across_an_effort_source_is_derivative_and_inertia_on_flow_source_too():
    bg = build(
        [("E", "Se"), ("z", "0"), ("C", "C", "k"), ("F", "Sf"), ("o", "1"), ("M", "I", "m")],
        [("E", "z"), ("z", "C"), ("F", "o"), ("o", "M")],
    )
    c = assign_causality(bg)
    assert c.integral == []
    assert sorted(c.derivative) == ["C", "M"]


def test_resistor_on_a_flow_driven_zero_junction_is_in_conductance_causality():
    """Sf into a 0-junction with a C: the C gives the effort, so the R must take it (f = e/R)."""
    bg = build(
        [("F", "Sf"), ("j", "0"), ("C", "C", "k"), ("R", "R", "r")],
        [("F", "j"), ("j", "C"), ("j", "R")],
    )
    c = assign_causality(bg)
    assert c.conductance == ["R"]
    assert c.effort_into[2] == "R"
    assert c.arbitrary == []  # forced by the C, not chosen


def test_resistor_on_an_effort_driven_one_junction_is_in_resistance_causality():
    """On a 1-junction whose flow comes from an I, the R gives effort (e = R f)."""
    c = assign_causality(torsional())
    assert "R1" not in c.conductance
    assert c.effort_into[3] == "w"


def test_resistor_behind_a_transformer_follows_the_spring():
    """The spring's effort passes the TF: the R downstream receives it (conductance)."""
    bg = build(
        [("V", "Sf"), ("j", "0"), ("C", "C", "k"), ("tf", "TF", "n"), ("R", "R", "R")],
        [("V", "j"), ("j", "C"), ("j", "tf"), ("tf", "R")],
    )
    c = assign_causality(bg)
    assert c.conductance == ["R"]


def test_resistor_only_loop_is_reported_as_arbitrary():
    """R1 in series with R2 || R3 discharging a C: the first R's causality is a free choice."""
    bg = build(
        [("C", "C", "k"), ("A", "0"), ("B", "1"), ("R1", "R", "R1"), ("D", "0"),
         ("R2", "R", "R2"), ("E", "1"), ("R3", "R", "R3")],
        [("A", "C"), ("A", "B"), ("B", "R1"), ("B", "D"), ("D", "R2"), ("D", "E"),
         ("E", "R3")],
    )
    c = assign_causality(bg)
    assert c.arbitrary[0] == "R1"
    assert c.integral == ["C"]


def test_effort_and_flow_source_in_series_leave_nothing_to_choose():
    """Se and Sf on one 1-junction: the Sf sets the flow, the Se's effort goes in."""
    bg = build(
        [("E", "Se"), ("o", "1"), ("F", "Sf")],
        [("E", "o"), ("o", "F")],
    )
    c = assign_causality(bg)
    assert c.effort_into == {0: "o", 1: "F"}
    assert c.arbitrary == []


def test_two_effort_sources_in_series_leave_the_flow_undefined():
    """Two Se on a 1-junction and nothing else: nobody sets the common flow."""
    msg = _conflict_message(build(
        [("E1", "Se"), ("o", "1"), ("E2", "Se")],
        [("E1", "o"), ("o", "E2")],
    ))
    assert "'E1'" in msg and "'E2'" in msg
