"""Assembling components: every compliance is an output."""

import pytest

from drivetrain.bondgraph import Fragment
from drivetrain.components.base import Built
from drivetrain.errors import ModelError
from drivetrain.models.assembly import assemble
from drivetrain.signals import ANGLE


def spring(declare: bool) -> Built:
    frag = Fragment("spring")
    b = Built(frag)
    frag.add("joint", "0")
    frag.add("twist", "1")
    frag.add("k", "C", b.bind("k_X", 100.0, "spring.stiffness"))
    frag.bond("joint", "twist")
    frag.bond("twist", "k")
    frag.expose("in", "joint")
    frag.expose("out", "twist")
    if declare:
        b.signal("spring_twist", "k", "q", ANGLE, "twist of the spring")
    return b


def test_a_compliance_without_a_signal_is_refused():
    """Guards against a compliance that is simulated but never written out (the
    propeller shaft twist of a custom driveline was missing from the CSV)."""
    with pytest.raises(ModelError, match=r"component 'spring': compliance 'k' has no signal"):
        assemble([("spring", spring(declare=False))], [])


def test_a_declared_compliance_is_a_signal_of_the_assembly():
    asm = assemble([("spring", spring(declare=True))], [])
    sig = asm.signals["spring_twist"]
    assert (sig.element, sig.variable, sig.unit, sig.display_unit) == (
        "spring.k", "q", "rad", "deg"
    )
