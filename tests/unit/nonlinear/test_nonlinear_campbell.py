"""Campbell diagram of a model (nonlinear.campbell) against the order-line closed form."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.linear import modes
from drivetrain.models import build_model
from drivetrain.nonlinear import (
    BacklashParameters,
    EnginePulsation,
    campbell_diagram,
)


@pytest.fixture(scope="module")
def model():
    # gear lash in contact adds a mesh mode of a few hundred hertz
    lash = {"gearbox": BacklashParameters(width=0.01, contact_stiffness=2e4)}
    return build_model("clutch-driveshaft", lash=lash)


def test_crossings_are_where_order_lines_meet_the_mode_frequencies(model):
    speeds = np.linspace(1000, 6000, 26)
    diagram = campbell_diagram(model, speeds)
    result = diagram.result
    assert result.orders == (2.0, 4.0, 6.0)  # four cylinders, four-stroke
    # the linear modes do not depend on speed here: f_k from one linearisation
    ev = modes(model.regimes.linearise(vehicle_speed=5.0).state_space).eigenvalues
    f = np.sort(np.abs(ev[ev.imag > 0]) / (2 * np.pi))  # the oscillatory modes
    assert_allclose(np.nanmedian(result.natural_frequency_hz, axis=0), np.sort(f), rtol=1e-9)
    expected = sorted(
        (60.0 * fk / order, order)
        for fk in f
        for order in result.orders
        if speeds[0] <= 60.0 * fk / order <= speeds[-1]
    )
    got = sorted((c.speed_rpm, c.order) for c in result.crossings)
    assert len(got) == len(expected) > 0
    assert_allclose([g[0] for g in got], [e[0] for e in expected], rtol=1e-9)
    assert all(r == {"gearbox_lash": "positive_contact"} for r in diagram.regimes)


def test_orders_follow_the_pulsating_engine_and_json_is_clean():
    model = build_model(
        "driveshaft", pulsation=EnginePulsation(cylinders=6, relative_amplitudes=(0.3,))
    )
    diagram = campbell_diagram(model, [1000.0, 2000.0, 3000.0])
    assert diagram.result.orders == (3.0, 6.0, 9.0)
    doc = diagram.to_json_dict()
    assert doc["speeds_rpm"] == [1000.0, 2000.0, 3000.0]
    assert len(doc["modes"]) == diagram.result.n_modes
    df = diagram.to_dataframe()
    assert set(df["speed_rpm"]) == {1000.0, 2000.0, 3000.0}
    explicit = campbell_diagram(model, [1000.0, 2000.0], orders=[1.0])
    assert explicit.result.orders == (1.0,)
