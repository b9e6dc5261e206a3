"""A named model of a structure built before: its graph is kept, only its values re-read."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.cache import forget
from drivetrain.models import MODEL_NAMES, build_model
from drivetrain.parameters import load_vehicle

CHANGES = {"clutch.stiffness": 713.0, "driveshaft.damping": 171.0, "vehicle.mass": 1234.0,
           "engine.inertia": 0.19, "wheel.radius": 0.31,
           "gearbox.ratios": (3.1, 2.0, 1.4, 1.0, 0.8)}


def _fresh(name, vehicle, gear):
    forget("named assemblies")
    forget("model structures")
    return build_model(name, vehicle, gear)


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_a_rebound_model_is_the_model_assembled_afresh(name):
    """Guards against a kept graph carrying the first parameter set's values into the
    next: every binding, the equations and the state space equal a fresh build's."""
    base = load_vehicle("textbook")
    other = base.with_overrides(CHANGES)
    _fresh(name, base, 2)
    rebound = build_model(name, other, 2)  # the structure of `base`, kept
    fresh = _fresh(name, other, 2)
    assert rebound.assembly.graph is not fresh.assembly.graph
    assert rebound.assembly.bindings == fresh.assembly.bindings
    assert rebound.state_names == fresh.state_names
    ss_a, ss_b = rebound.state_space(), fresh.state_space()
    for a, b in zip((ss_a.A, ss_a.B, ss_a.C, ss_a.D), (ss_b.A, ss_b.B, ss_b.C, ss_b.D),
                    strict=True):
        assert_allclose(a, b, rtol=1e-13, atol=0)
    # and the values did change: another model than the first set's
    first = build_model(name, base, 2).state_space()
    assert not np.allclose(first.A, ss_a.A, rtol=1e-6)


def test_another_structure_is_assembled_anew():
    """A crankshaft spring where the first set had none is another graph, not a rebinding."""
    base = load_vehicle("textbook")
    assert base.engine.crank_stiffness is None
    build_model("straight-ahead", base)
    crank = {"engine.crank_stiffness": 3e4, "engine.crank_inertia": 0.05}
    sprung = build_model("straight-ahead", base.with_overrides(crank))
    plain = build_model("straight-ahead", base)
    assert len(sprung.state_names) == len(plain.state_names) + 2  # crank inertia and spring


def test_models_of_one_structure_share_it_and_keep_their_own_values():
    """A model is its structure (equations, outputs, signals, state units: one object
    for every model of the structure) and its own values."""
    from drivetrain.bondgraph import symbol

    base = load_vehicle("textbook")
    a = build_model("clutch-driveshaft", base)
    b = build_model("clutch-driveshaft", base.with_overrides({"clutch.stiffness": 713.0}))
    assert a.structure is b.structure and a.equations is b.equations
    k_c = symbol("k_C")
    assert a.parameter_values[k_c] == base.clutch.stiffness
    assert b.parameter_values[k_c] == 713.0
    assert a.state_units == dict(a.structure.state_units)
    assert build_model("clutch", base).structure is not a.structure
    forget("model structures")
    c = build_model("clutch-driveshaft", base)
    assert c.structure is not a.structure  # derived (read) again, the same equations
    assert c.equations.rhs == a.equations.rhs
