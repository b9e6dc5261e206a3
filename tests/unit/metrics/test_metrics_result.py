"""DriveabilityMetrics: dictionary, data frame and plot."""

from __future__ import annotations

import dataclasses
import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from numpy.testing import assert_allclose  # noqa: E402

from drivetrain.metrics import DriveabilityMetrics, driveability_metrics  # noqa: E402

T = np.arange(0.0, 6.0, 1e-3)


def response():
    tau = T - 0.5
    zeta, wn = 0.15, 2 * np.pi * 3.0
    wd = wn * math.sqrt(1 - zeta**2)
    a = 1.0 - np.exp(-zeta * wn * tau) * (np.cos(wd * tau)
                                          + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * tau))
    return np.where(tau >= 0, a, 0.0)


@pytest.fixture(scope="module")
def metrics():
    return driveability_metrics(T, response(), 0.5)


def test_result_is_frozen(metrics):
    with pytest.raises(dataclasses.FrozenInstanceError):
        metrics.max_jerk = 0.0


def test_to_dict_holds_every_field(metrics):
    d = metrics.to_dict()
    assert list(d) == [f.name for f in dataclasses.fields(DriveabilityMetrics)]
    assert d["response_delay"] == metrics.response_delay
    assert isinstance(d["settled"], bool)
    assert isinstance(d["extremum_count"], int)


def test_to_dataframe_has_one_row_with_unit_columns(metrics):
    df = metrics.to_dataframe()
    assert isinstance(df, pd.DataFrame)
    assert df.shape == (1, len(dataclasses.fields(DriveabilityMetrics)))
    for column, field in [
        ("response_delay_s", "response_delay"),
        ("time_to_first_peak_s", "time_to_first_peak"),
        ("first_peak_acceleration_m_s2", "first_peak_acceleration"),
        ("max_jerk_m_s3", "max_jerk"),
        ("shuffle_frequency_hz", "shuffle_frequency"),
        ("vdv_m_s1_75", "vdv"),
        ("damping_ratio", "damping_ratio"),
    ]:
        assert_allclose(df[column].iloc[0], getattr(metrics, field), rtol=0)


def test_units_name_every_field_as_its_column_does(metrics):
    """The units the JSON documents carry: one per field, the column's suffix written out."""
    units = DriveabilityMetrics.units()
    assert list(units) == list(metrics.to_dict())
    assert units["response_delay"] == "s"
    assert units["first_peak_acceleration"] == "m/s^2"
    assert units["max_jerk"] == "m/s^3"
    assert units["shuffle_frequency"] == "Hz"
    assert units["vdv"] == "m/s^1.75"
    assert units["damping_ratio"] == units["settled"] == "-"
    assert units["jerk_cutoff_hz"] == "Hz"


def test_plot_marks_the_figures(metrics):
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    fig = metrics.plot(T, response())
    try:
        assert isinstance(fig, Figure)
        ax = fig.axes[0]
        curve = ax.lines[0]
        assert_allclose(curve.get_xdata(), T)
        markers = {tuple(np.ravel(line.get_xydata())) for line in ax.lines[1:]
                   if line.get_marker() in ("v", "^", "o")}
        peak = (0.5 + metrics.time_to_first_peak, metrics.first_peak_acceleration)
        assert any(np.allclose(m, peak) for m in markers)
    finally:
        plt.close(fig)
