"""One unit convention in every output: simulate's CSV and JSON, steady's text and JSON,
and the sweep's CSV and Parquet tables name each value with the same unit (speeds in
rpm, twists in degrees), and the values agree with each other and a closed form.

Closed form: the steady driveshaft twist of the clutch-driveshaft model at 5 m/s in
gear 1, theta_S0 = r_W R_CDC v0 / k_S with R_CDC = R_v + R_s / r_W^2 (Eq. 6.25,
Table 6.1), in degrees.
"""

import contextlib
import io
import json
import math

import pandas as pd
import pytest
from numpy.testing import assert_allclose

from drivetrain.cli.main import main

r_W, R_v, R_s, k_S = 0.3, 20.0, 0.1, 10000.0
THETA_S0_DEG = math.degrees(r_W * (R_v + R_s / r_W**2) * 5.0 / k_S)


def run(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return out


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """simulate --out f.csv --json of the default model, t_end 2 s (once for the module)."""
    path = tmp_path_factory.mktemp("units") / "f.csv"
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(["simulate", "--t-end", "2", "--out", str(path), "--json"]) == 0
    return pd.read_csv(path), json.loads(buffer.getvalue())


def test_simulate_csv_and_json_name_the_same_units(simulated):
    df, doc = simulated
    columns = [c for c in df.columns if c != "time_s"]
    assert list(doc["final"]) == columns
    assert doc["units"] == {
        "engine_speed_rpm": "rpm",
        "vehicle_speed_m_s": "m/s",
        "vehicle_acceleration_m_s2": "m/s^2",
        "engine_torque_nm": "N m",
        "clutch_twist_deg": "deg",
        "driveshaft_twist_deg": "deg",
    }
    for c in columns:
        assert_allclose(doc["final"][c], df[c].iloc[-1], rtol=1e-8)  # the CSV has 9 digits
    assert set(doc["metric_units"]) == set(doc["metrics"])
    assert doc["metric_units"]["first_peak_acceleration"] == "m/s^2"
    # the run starts from the steady state: its twist in degrees
    assert_allclose(df["driveshaft_twist_deg"].iloc[0], THETA_S0_DEG, rtol=1e-8)


def test_steady_text_and_json_carry_the_units_of_the_csv(capsys, simulated):
    df, _ = simulated
    doc = json.loads(run(capsys, "steady", "--v0", "5", "--json"))
    assert_allclose(doc["driveshaft_twist_deg"], THETA_S0_DEG, rtol=1e-10)
    assert_allclose(doc["clutch_twist_deg"], df["clutch_twist_deg"].iloc[0], rtol=1e-8)
    assert_allclose(doc["engine_speed_rpm"], df["engine_speed_rpm"].iloc[0], rtol=1e-8)
    for key in ("clutch_twist_deg", "driveshaft_twist_deg", "engine_speed_rpm",
                "engine_torque_nm", "vehicle_speed_m_s"):
        assert doc["units"][key] == doc["units"]["outputs"][key]
    assert doc["units"]["clutch_twist_deg"] == "deg"
    assert doc["units"]["engine_speed_rpm"] == "rpm"
    assert doc["units"]["states"]["q_driveshaft.spring"] == "rad"
    assert_allclose(math.degrees(doc["states"]["q_driveshaft.spring"]), THETA_S0_DEG, rtol=1e-10)
    text = run(capsys, "steady", "--v0", "5")
    rows = {line[:42].strip(): float(line[42:]) for line in text.splitlines()[1:]}
    assert_allclose(rows["driveshaft_twist [deg]"], THETA_S0_DEG, rtol=1e-5)
    assert_allclose(rows["clutch_twist [deg]"], doc["clutch_twist_deg"], rtol=1e-5)
    assert_allclose(rows["engine_speed [rpm]"], doc["engine_speed_rpm"], rtol=1e-5)
    assert_allclose(rows["q_driveshaft.spring [rad]"], doc["states"]["q_driveshaft.spring"],
                    rtol=1e-5)
    assert "p_vehicle.mass [N s]" in rows and "p_engine.inertia [N m s]" in rows


def test_sweep_tables_show_twists_in_degrees_like_the_csv(capsys, tmp_path, simulated):
    """The default parameters as variant 0: its peak twists [deg] are the largest
    |twist| of the simulate CSV [deg] of the same tip-in (same grid, 2 s)."""
    import pyarrow.parquet as pq

    df, _ = simulated
    csv_path, parquet_path = tmp_path / "s.csv", tmp_path / "s.parquet"
    for path in (csv_path, parquet_path):
        run(capsys, "sweep", "--vary", "clutch.stiffness=500,600", "--t-end", "2", "--out",
            path, "--quiet")
    table = pd.read_csv(csv_path)
    parquet = pq.read_table(parquet_path).to_pandas()
    assert list(parquet.columns) == list(table.columns)
    for name in ("clutch_twist", "driveshaft_twist"):
        column = f"peak_{name} [deg]"
        assert f"peak_{name} [rad]" not in table.columns
        expected = df[f"{name}_deg"].abs().max()
        assert_allclose(table[column].iloc[0], expected, rtol=1e-5)
        assert_allclose(parquet[column].to_numpy(), table[column].to_numpy(), rtol=0)
    assert_allclose(table["final_vehicle_speed [m/s]"].iloc[0], df["vehicle_speed_m_s"].iloc[-1],
                    rtol=1e-6)
