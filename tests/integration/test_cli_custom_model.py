"""--model FILE.toml: a driveline assembled from a component list, through the CLI."""

import json
from pathlib import Path

import numpy as np
import pandas as pd

from drivetrain.cli.main import main
from drivetrain.linear import modes
from drivetrain.models import load_custom_model

RWD = Path(__file__).resolve().parents[2] / "examples" / "rwd_propshaft.toml"


def test_modes_of_a_toml_model_equal_the_python_ones(capsys):
    assert main(["modes", "--model", str(RWD), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    ref = modes(load_custom_model(RWD).state_space())
    np.testing.assert_allclose([m["natural_frequency_hz"] for m in doc["modes"]],
                               ref.natural_frequency_hz, rtol=1e-10)


def test_set_is_refused_for_a_toml_model(capsys):
    assert main(["modes", "--model", str(RWD), "--set", "clutch.stiffness=800"]) == 2
    assert "edit the file" in capsys.readouterr().err


def test_simulate_csv_has_the_propshaft_twist(tmp_path, capsys):
    """Guards against a custom model's compliance missing from the CSV: the propeller
    shaft of examples/rwd_propshaft.toml was simulated but its twist not written."""
    path = tmp_path / "rwd.csv"
    assert main(["simulate", "--model", str(RWD), "--out", str(path)]) == 0
    out = capsys.readouterr().out
    assert "final propshaft_twist [deg]" in out
    df = pd.read_csv(path)
    assert {"clutch_twist_deg", "driveshaft_twist_deg", "propshaft_twist_deg"} <= set(df.columns)
    # at t = 0 the driveline rests in its steady state at 5 m/s: the propeller shaft
    # carries the losses behind it, its bearing R_P and the pinion's R_p at the pinion
    # speed, the final drive's R_d, the driveshafts' R_s and the body's R_v v r_W
    # reduced by n_f; the values are those of the file
    v, r_w, n_f = 5.0, 0.30, 4.0
    w_wheel = v / r_w
    torque = (0.05 + 0.02) * n_f * w_wheel + (0.10 + 0.1) * w_wheel / n_f + 20.0 * v * r_w / n_f
    np.testing.assert_allclose(
        df["propshaft_twist_deg"].iloc[0], np.degrees(torque / 20000.0), rtol=1e-6
    )
