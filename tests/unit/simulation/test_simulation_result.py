"""TimeResult: named access, display units, data frame, CSV file and plot."""

import math

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from drivetrain.signals import ACCELERATION, ANGLE, ANGULAR_SPEED, SPEED, TORQUE, Signal
from drivetrain.simulation import TimeResult, TipIn


def make_result(with_clutch=True, with_shaft=True):
    t = np.linspace(0.0, 1.0, 11)
    outputs = {
        "engine_speed": 100.0 + 10.0 * t,  # rad/s
        "vehicle_speed": 5.0 + t,  # m/s
        "vehicle_acceleration": np.ones_like(t),  # m/s^2
        "engine_torque": 50.0 * np.ones_like(t),  # N m
        "wheel_speed": (5.0 + t) / 0.3,  # rad/s
    }
    if with_clutch:
        outputs["clutch_twist"] = 0.01 * t  # rad
    if with_shaft:
        outputs["driveshaft_twist"] = 0.002 * t  # rad
    quantities = {
        "engine_speed": ANGULAR_SPEED,
        "vehicle_speed": SPEED,
        "vehicle_acceleration": ACCELERATION,
        "engine_torque": TORQUE,
        "wheel_speed": ANGULAR_SPEED,
        "clutch_twist": ANGLE,
        "driveshaft_twist": ANGLE,
    }
    states = np.vstack([30.0 + 3.0 * t, 6000.0 + 1200.0 * t])
    return TimeResult(
        time=t,
        states=states,
        state_names=["p_engine.inertia", "p_vehicle.mass"],
        outputs=outputs,
        signals={k: Signal(k, quantities[k], f"test {k}") for k in outputs},
        model="test",
        maneuver=TipIn(t_step=0.5),
        event_time=0.5,
    )


def test_getitem_outputs_then_states():
    r = make_result()
    assert_allclose(r["engine_speed"], 100.0 + 10.0 * r.time)
    assert_allclose(r["p_vehicle.mass"], 6000.0 + 1200.0 * r.time)
    with pytest.raises(KeyError, match="no output or state 'nope'"):
        r["nope"]


def test_display_units():
    """rpm = rad/s * 30 / pi, degrees = rad * 180 / pi; SI kept otherwise."""
    r = make_result()
    col, values = r.display("engine_speed")
    assert col == "engine_speed_rpm"
    assert_allclose(values, (100.0 + 10.0 * r.time) * 30.0 / math.pi, rtol=1e-15)
    col, values = r.display("clutch_twist")
    assert col == "clutch_twist_deg"
    assert_allclose(values, 0.01 * r.time * 180.0 / math.pi, rtol=1e-15)
    assert r.display("vehicle_acceleration")[0] == "vehicle_acceleration_m_s2"


def test_dataframe_has_every_output_in_display_units():
    r = make_result()
    df = r.to_dataframe()
    assert list(df.columns)[0] == "time_s"
    assert len(df) == 11
    assert_allclose(df["wheel_speed_rpm"], (5.0 + r.time) / 0.3 * 30.0 / math.pi, rtol=1e-15)
    df_states = r.to_dataframe(include_states=True)
    assert_allclose(df_states["p_engine.inertia"], 30.0 + 3.0 * r.time)


@pytest.mark.parametrize(
    ("clutch", "shaft", "twists"),
    [
        (True, True, ["clutch_twist_deg", "driveshaft_twist_deg"]),
        (True, False, ["clutch_twist_deg"]),
        (False, True, ["driveshaft_twist_deg"]),
        (False, False, []),
    ],
)
def test_csv_columns(tmp_path, clutch, shaft, twists):
    """The CSV has exactly the standard columns, and only the twists the model has."""
    r = make_result(clutch, shaft)
    path = tmp_path / "out.csv"
    r.to_csv(path)
    df = pd.read_csv(path)
    expected = [
        "time_s",
        "engine_speed_rpm",
        "vehicle_speed_m_s",
        "vehicle_acceleration_m_s2",
        "engine_torque_nm",
        *twists,
    ]
    assert list(df.columns) == expected
    assert_allclose(df["time_s"], r.time, atol=1e-12)
    assert_allclose(df["engine_speed_rpm"], r["engine_speed"] * 30 / math.pi, rtol=1e-8)
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]  # no temporary left


def test_plot_one_panel_per_present_signal():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = make_result().plot()
    assert len(fig.axes) == 5  # engine speed, two twists, vehicle speed, acceleration
    line = fig.axes[0].lines[0]
    assert_allclose(line.get_ydata(), make_result()["engine_speed"] * 30 / math.pi)
    plt.close(fig)
    fig = make_result(False, False).plot()
    assert len(fig.axes) == 3
    plt.close(fig)
    fig = make_result().plot(["vehicle_speed"])
    assert len(fig.axes) == 1
    plt.close(fig)


def test_plot_labels_are_the_signals():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = make_result().plot()
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["Engine speed [rpm]", "Clutch twist [deg]", "Driveshaft twist [deg]",
                      "Vehicle speed [m/s]", "Vehicle acceleration [m/s²]"]
    assert_allclose(fig.axes[1].lines[0].get_ydata(), np.degrees(0.01 * make_result().time))
    plt.close(fig)


def test_an_output_without_a_signal_is_refused():
    """Every output states its unit: a TimeResult refuses one without a Signal."""
    from drivetrain.errors import ModelError

    r = make_result()
    with pytest.raises(ModelError, match="outputs extra have no Signal"):
        TimeResult(r.time, r.states, r.state_names, {**r.outputs, "extra": r.time},
                   r.signals, "test")
    assert r.units["clutch_twist"] == "rad" and r.units["engine_speed"] == "rad/s"
