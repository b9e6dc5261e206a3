"""SweepResult: table, Parquet file, sensitivities and plots on hand-made results."""

import json
import os

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from drivetrain.errors import FileFormatError, ParameterError
from drivetrain.signals import ACCELERATION, ANGLE, DIMENSIONLESS, FREQUENCY, Signal
from drivetrain.sweep import SweepResult, grid_design, latin_hypercube
from drivetrain.sweep.plots import main_effect
from drivetrain.sweep.results import PARQUET_METADATA_KEY


def make_result(design, f, twist=False):
    x = design.to_dict()
    y = f(x)
    outputs = {
        "shuffle_frequency": y,
        "shuffle_damping_ratio": 0.1 + 0.0 * y,
        "peak_acceleration": 2.0 * y,
    }
    quantities = {"shuffle_frequency": FREQUENCY, "shuffle_damping_ratio": DIMENSIONLESS,
                  "peak_acceleration": ACCELERATION, "peak_clutch_twist": ANGLE}
    if twist:
        outputs["peak_clutch_twist"] = 1e-4 * y  # rad
    signals = {k: Signal(k, quantities[k], f"test {k}") for k in outputs}
    n = len(design)
    status = np.zeros(n, dtype=np.int64)
    return SweepResult(design, outputs, signals, status, np.full(n, 7),
                       info={"model": "clutch-driveshaft", "maneuver": "tip-in", "seed": None})


@pytest.fixture
def grid_result():
    d = grid_design(["clutch.stiffness=300:700:5", "driveshaft.damping=100,150,200"])
    return make_result(d, lambda x: 2.0 * x["clutch.stiffness"] + 3.0 * x["driveshaft.damping"] + 1)


def test_dataframe_has_parameters_outputs_and_units(grid_result):
    df = grid_result.to_dataframe()
    assert list(df.columns) == [
        "clutch.stiffness [N m/rad]",
        "driveshaft.damping [N m s/rad]",
        "shuffle_frequency [Hz]",
        "shuffle_damping_ratio [-]",
        "peak_acceleration [m/s^2]",
        "status",
        "n_steps",
    ]
    assert df.index.name == "variant" and len(df) == 15
    k, c = df["clutch.stiffness [N m/rad]"], df["driveshaft.damping [N m s/rad]"]
    assert_allclose(df["shuffle_frequency [Hz]"], 2 * k + 3 * c + 1, rtol=1e-15)


def test_parquet_round_trip_with_metadata(grid_result, tmp_path):
    import pyarrow.parquet as pq

    path = tmp_path / "sweep.parquet"
    grid_result.to_parquet(path)
    assert os.listdir(tmp_path) == ["sweep.parquet"]  # no temporary file left behind
    table = pq.read_table(path)
    assert_array_equal(table.column("variant").to_numpy(), np.arange(15))
    df = grid_result.to_dataframe()
    for col in df.columns:
        assert_allclose(table.column(col).to_numpy(), df[col].to_numpy(), rtol=0)
    info = json.loads(table.schema.metadata[PARQUET_METADATA_KEY])
    assert info == {"model": "clutch-driveshaft", "maneuver": "tip-in", "seed": None}


def test_parquet_into_a_missing_folder_fails_cleanly(grid_result, tmp_path):
    with pytest.raises(FileFormatError, match="does not exist"):
        grid_result.to_parquet(tmp_path / "nope" / "sweep.parquet")


def test_csv_has_the_parquet_columns_and_reads_back_exactly(tmp_path):
    """``sweep --out s.csv`` is a CSV table, not Parquet under a .csv name."""
    import pandas as pd

    d = grid_design(["clutch.stiffness=300:700:7", "driveshaft.damping=100,150"])
    res = make_result(d, lambda x: x["clutch.stiffness"] / 3.0 + x["driveshaft.damping"] / 7.0)
    res.outputs["peak_acceleration"][2] = np.nan
    res.status[2] = 1
    path = tmp_path / "sweep.csv"
    res.to_csv(path)
    assert os.listdir(tmp_path) == ["sweep.csv"]  # no temporary file left behind
    assert path.read_text(encoding="utf-8").startswith(
        "variant,clutch.stiffness [N m/rad],driveshaft.damping [N m s/rad],"
        "shuffle_frequency [Hz],"
    )
    df = pd.read_csv(path)
    assert list(df.columns) == ["variant", *res.to_dataframe().columns]
    assert_array_equal(df["variant"], np.arange(14))
    k, c = df["clutch.stiffness [N m/rad]"], df["driveshaft.damping [N m s/rad]"]
    assert_allclose(k, np.repeat(np.linspace(300, 700, 7), 2), rtol=0)
    # shortest round-trip digits: the figures come back bit for bit
    assert_allclose(df["shuffle_frequency [Hz]"], k / 3.0 + c / 7.0, rtol=0, atol=0)
    assert np.isnan(df["peak_acceleration [m/s^2]"][2])
    assert_array_equal(df["status"], [0, 0, 1] + [0] * 11)


def test_sensitivities_are_elasticities_of_the_fitted_plane(grid_result):
    s = grid_result.sensitivities()
    k = grid_result.column("clutch.stiffness")
    c = grid_result.column("driveshaft.damping")
    y = 2 * k + 3 * c + 1
    assert_allclose(s.loc["shuffle_frequency", "clutch.stiffness"], 2 * k.mean() / y.mean(),
                    rtol=1e-10)
    assert_allclose(s.loc["shuffle_frequency", "driveshaft.damping"], 3 * c.mean() / y.mean(),
                    rtol=1e-10)
    # a constant output does not depend on anything
    assert_allclose(s.loc["shuffle_damping_ratio"].to_numpy(), 0.0, atol=1e-12)


def test_sensitivity_plot_shows_the_mean_over_the_other_parameters(grid_result):
    import matplotlib.figure

    fig = grid_result.plot()
    assert isinstance(fig, matplotlib.figure.Figure)
    axes = np.array(fig.axes).reshape(3, 2)
    # the trend line of the first panel: mean over the damping values at each stiffness
    line = axes[0, 0].get_lines()[1]
    levels = np.linspace(300, 700, 5)
    expected = 2 * levels + 3 * np.mean([100, 150, 200]) + 1
    assert_allclose(line.get_xdata(), levels, rtol=1e-15)
    assert_allclose(line.get_ydata(), expected, rtol=1e-12)
    assert axes[2, 1].get_xlabel() == "driveshaft.damping [N m s/rad]"


def test_heatmap_cells_are_the_grid_values(grid_result):
    fig = grid_result.plot_heatmap(output="peak_acceleration")
    mesh = fig.axes[0].collections[0]
    Z = np.asarray(mesh.get_array()).reshape(3, 5)  # rows: damping, columns: stiffness
    k, c = np.meshgrid(np.linspace(300, 700, 5), [100.0, 150.0, 200.0])
    assert_allclose(Z, 2 * (2 * k + 3 * c + 1), rtol=1e-12)


def test_heatmap_of_a_random_design_and_its_errors():
    d = latin_hypercube(["clutch.stiffness=300:700", "vehicle.mass=1000:1500"], 60, seed=1)
    res = make_result(d, lambda x: x["clutch.stiffness"] / x["vehicle.mass"])
    assert res.plot_heatmap() is not None
    with pytest.raises(ParameterError, match="not varied"):
        res.plot_heatmap("clutch.stiffness", "clutch.damping")
    one = make_result(grid_design(["clutch.stiffness=1,2"]), lambda x: x["clutch.stiffness"])
    with pytest.raises(ParameterError, match="two varied parameters"):
        one.plot_heatmap()


def test_main_effect_in_quantile_bins():
    x = np.linspace(0.0, 1.0, 1200)
    xm, ym = main_effect(x, 3.0 * x, bins=12)
    assert len(xm) == 12
    assert_allclose(ym, 3.0 * xm, rtol=1e-12)


def test_unknown_columns_are_named(grid_result):
    with pytest.raises(ParameterError, match="no parameter or output 'peak_jerk'"):
        grid_result.column("peak_jerk")
    with pytest.raises(ParameterError, match="no parameter or output"):
        grid_result.plot(outputs=["peak_jerk"])


def test_parquet_keeps_nan_figures_of_failed_variants(tmp_path):
    import pyarrow.parquet as pq

    d = grid_design(["clutch.stiffness=300,400,500"])
    res = make_result(d, lambda x: x["clutch.stiffness"])
    res.outputs["peak_acceleration"][1] = np.nan
    res.status[1] = 1
    res.to_parquet(tmp_path / "s.parquet")
    table = pq.read_table(tmp_path / "s.parquet")
    got = table.column("peak_acceleration [m/s^2]").to_numpy()
    assert_allclose(got, [600.0, np.nan, 1000.0], rtol=0, equal_nan=True)
    assert_array_equal(table.column("status").to_numpy(), [0, 1, 0])


def test_twists_are_degrees_in_the_table_files_and_plots(tmp_path):
    """A twist [rad] in memory is ``<name> [deg]`` in the table, the CSV and Parquet
    files and on the plots' axes, its values times 180/pi."""
    import pandas as pd
    import pyarrow.parquet as pq

    d = grid_design(["clutch.stiffness=300:700:5", "driveshaft.damping=100,200"])
    res = make_result(d, lambda x: x["clutch.stiffness"] + x["driveshaft.damping"], twist=True)
    rad = 1e-4 * (d.column("clutch.stiffness") + d.column("driveshaft.damping"))
    deg = rad * 180.0 / np.pi
    assert_allclose(res.column("peak_clutch_twist"), rad, rtol=1e-15)  # SI in memory
    assert res.units["peak_clutch_twist"] == "rad"
    assert_allclose(res.to_dataframe()["peak_clutch_twist [deg]"], deg, rtol=1e-15)
    res.to_csv(tmp_path / "s.csv")
    assert_allclose(pd.read_csv(tmp_path / "s.csv")["peak_clutch_twist [deg]"], deg, rtol=1e-15)
    res.to_parquet(tmp_path / "s.parquet")
    table = pq.read_table(tmp_path / "s.parquet")
    assert_allclose(table.column("peak_clutch_twist [deg]").to_numpy(), deg, rtol=1e-15)
    fig = res.plot(outputs=["peak_clutch_twist"])
    ax = fig.axes[0]
    assert ax.get_ylabel() == "peak_clutch_twist [deg]"
    assert_allclose(np.sort(ax.get_lines()[0].get_ydata()), np.sort(deg), rtol=1e-15)
    fig = res.plot_heatmap(output="peak_clutch_twist")
    Z = np.asarray(fig.axes[0].collections[0].get_array()).reshape(2, 5)
    k, c = np.meshgrid(np.linspace(300, 700, 5), [100.0, 200.0])
    assert_allclose(Z, 1e-4 * (k + c) * 180.0 / np.pi, rtol=1e-12)
    assert fig.axes[1].get_ylabel() == "peak_clutch_twist [deg]"  # the colour bar


def test_an_output_without_a_signal_is_refused():
    d = grid_design(["clutch.stiffness=300,400"])
    with pytest.raises(ParameterError, match="peak_time have no Signal"):
        SweepResult(d, {"peak_time": np.zeros(2)}, {}, np.zeros(2, dtype=np.int64),
                    np.zeros(2, dtype=np.int64))
