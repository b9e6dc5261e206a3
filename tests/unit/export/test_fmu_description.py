"""The unit definitions of the modelDescription: SI base-unit exponents and factors."""

import math

import pytest

from drivetrain.export.description import unit_definition


@pytest.mark.parametrize("unit, exponents, factor", [
    ("N m s/rad", {"kg": 1, "m": 2, "s": -1, "rad": -1}, 1.0),  # a damping coefficient
    ("kg m^2", {"kg": 1, "m": 2}, 1.0),
    ("m/s^2", {"m": 1, "s": -2}, 1.0),
    ("rpm", {"rad": 1, "s": -1}, 2 * math.pi / 60),  # one revolution a minute
    ("deg", {"rad": 1}, math.pi / 180),
    ("%", {}, 0.01),
    ("N s/m", {"kg": 1, "s": -1}, 1.0),  # N = kg m s^-2
])
def test_units_reduce_to_si_base_units(unit, exponents, factor):
    got, got_factor = unit_definition(unit)
    assert got == exponents
    assert got_factor == pytest.approx(factor, rel=1e-15)


def test_a_word_outside_the_package_units_has_no_definition():
    assert unit_definition("furlong/fortnight") is None
    assert unit_definition("m^x") is None
