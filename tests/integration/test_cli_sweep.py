"""``drivetrain sweep``: Parquet output, plots, designs, and one-line errors without output."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cli_helpers import run_command
from drivetrain.cli.main import main
from drivetrain.linear import modes
from drivetrain.models import build_model


def read(path):
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pandas()


def shuffle_hz(overrides):
    m = modes(build_model("clutch-driveshaft", overrides=overrides).state_space())
    osc = np.abs(m.damping_ratio) < 1
    return m.natural_frequency[osc][0] / (2 * np.pi)


def test_grid_sweep_writes_one_row_per_variant_and_the_plots(capsys, tmp_path):
    out, png, heat = tmp_path / "s.parquet", tmp_path / "s.png", tmp_path / "h.png"
    rc, stdout, err = run_command(
        capsys, "sweep", "--vary", "clutch.stiffness=400:600:3", "--vary",
        "driveshaft.damping=150,250", "--out", out, "--plot", png, "--heatmap", heat,
        "--t-end", "3",
    )
    assert rc == 0, err
    assert "6 variants (grid)" in stdout and str(out) in stdout
    df = read(out)
    assert len(df) == 6
    assert_allclose(df["clutch.stiffness [N m/rad]"], [400, 400, 500, 500, 600, 600], rtol=0)
    assert_allclose(df["driveshaft.damping [N m s/rad]"], [150, 250] * 3, rtol=0)
    assert_allclose(df["shuffle_frequency [Hz]"].iloc[3],
                    shuffle_hz({"clutch.stiffness": 500, "driveshaft.damping": 250}), rtol=1e-9)
    assert (df["status"] == 0).all()
    assert png.stat().st_size > 1000 and heat.stat().st_size > 1000


def test_latin_hypercube_from_the_command_line(capsys, tmp_path):
    from drivetrain.sweep import latin_hypercube

    out = tmp_path / "lhs.parquet"
    rc, stdout, err = run_command(
        capsys, "sweep", "--design", "lhs", "--samples", "4", "--seed", "7", "--vary",
        "clutch.damping=5:20", "--vary", "vehicle.mass=1000:1400", "--out", out, "--quiet",
        "--t-end", "2",
    )
    assert rc == 0, err
    assert stdout == ""
    design = latin_hypercube(["clutch.damping=5:20", "vehicle.mass=1000:1400"], 4, seed=7)
    df = read(out)
    assert_allclose(df[["clutch.damping [N m s/rad]", "vehicle.mass [kg]"]].to_numpy(),
                    design.values, rtol=0)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--vary", "clutch.stiffness=300:700"], "a grid needs START:STOP:COUNT"),
        (["--vary", "clutch.stifness=300:700:3"], "did you mean clutch.stiffness"),
        (["--vary", "clutch.stiffness=-1,300"], "clutch.stiffness = -1.0 is not allowed"),
        (["--vary", "clutch.stiffness=1,2", "--samples", "3"], "belong to the lhs and mc"),
        (["--design", "mc", "--vary", "clutch.stiffness=1:2"], "needs the number of variants"),
        (["--vary", "clutch.stiffness=1,2", "--model", "driveshaft"],
         "cannot be varied in model 'driveshaft'"),
        (["--vary", "clutch.stiffness=1,2", "--heatmap", "{tmp}/h.png"],
         "--heatmap needs two varied parameters"),
        (["--vary", "clutch.stiffness=1,2", "--vary", "clutch.damping=1,2", "--heatmap",
          "{tmp}/h.png", "--heatmap-output", "peak_jerk"], "'peak_jerk' is not an output"),
        (["--vary", "clutch.stiffness=1,2", "--plot", "{tmp}/missing/p.png"],
         "does not exist"),
        (["--vary", "clutch.stiffness=1,2", "--t-step", "6"], "must be after --t-step"),
        (["--vary", "clutch.stiffness=1,2", "--scheduler", "nonsense://x"],
         "unknown scheme 'nonsense'"),
    ],
)
def test_errors_exit_2_with_one_line_and_write_nothing(capsys, tmp_path, args, message):
    out = tmp_path / "s.parquet"
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    rc, stdout, err = run_command(capsys, "sweep", *args, "--out", out)
    assert rc == 2
    assert stdout == ""
    assert err.startswith("drivetrain sweep: error: ") and err.count("\n") == 1
    assert message in err
    assert os.listdir(tmp_path) == []


def test_console_script_runs_a_sweep(tmp_path):
    script = Path(sys.executable).parent / "drivetrain"
    exe = str(script) if script.is_file() else shutil.which("drivetrain")
    if exe is None:
        pytest.skip("the drivetrain console script is not installed")
    out = tmp_path / "s.parquet"
    proc = subprocess.run(
        [exe, "sweep", "--vary", "vehicle.mass=1000,1300", "--out", str(out), "--t-end", "2"],
        capture_output=True, text=True, timeout=300, check=False,
        env=dict(os.environ, PYTHONWARNINGS="ignore"),
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no progress bar when stderr is not a terminal
    df = read(out)
    assert_allclose(df["vehicle.mass [kg]"], [1000, 1300], rtol=0)
    # a heavier vehicle accelerates less from the same engine torque
    a = df["peak_acceleration [m/s^2]"].to_numpy()
    assert a[1] < a[0]


def test_example_script_runs(tmp_path):
    script = Path(__file__).resolve().parents[2] / "examples" / "sweep_clutch.py"
    proc = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True,
                          text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "300 variants" in proc.stdout
    assert sorted(os.listdir(tmp_path)) == [
        "sweep_clutch.parquet", "sweep_clutch_map.png", "sweep_clutch_sensitivity.png"
    ]
    assert len(read(tmp_path / "sweep_clutch.parquet")) == 300


@pytest.mark.parametrize("compiles", [True, False])
def test_a_sweep_says_once_that_it_compiles_its_kernel(capsys, tmp_path, monkeypatch,
                                                       compiles):
    """The first sweep of a structure waits for numba: one line says so, and why."""
    from drivetrain.compiled.system import CompiledSystem

    monkeypatch.setattr(CompiledSystem, "needs_compiling", lambda self, name: compiles)
    rc = main(["sweep", "--t-end", "2", "--vary", "clutch.stiffness=400,600",
               "--out", str(tmp_path / "s.parquet")])
    err = capsys.readouterr().err
    said = [x for x in err.splitlines() if "compiling the dopri5 batch kernel" in x]
    assert rc == 0 and len(said) == (1 if compiles else 0)
    if compiles:
        assert said[0].startswith("drivetrain sweep: ")
        assert "once for this model structure" in said[0]
