"""A warm command imports only what it uses: the model's stored plan serves, not sympy."""

import os
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

COMMANDS = [
    ["simulate", "--out", "f.csv", "--plot", "f.png"],
    ["steady", "--v0", "5"],
    ["modes"],
]


def _run(args, cwd, env):
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "drivetrain.cli.main", *args],
        cwd=cwd, env=env, capture_output=True, text=True,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    imported = {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines()
                if line.startswith("import time:")}
    return proc.stdout, imported


@pytest.mark.parametrize("args", COMMANDS, ids=lambda a: a[0])
def test_second_run_imports_no_sympy_pandas_or_pyplot(tmp_path, args):
    env = dict(os.environ, DRIVETRAIN_CACHE_DIR=str(tmp_path / "cache"), MPLBACKEND="Agg")
    first, cold = _run(args, tmp_path, env)
    csv = (tmp_path / "f.csv").read_bytes() if args[0] == "simulate" else None
    second, warm = _run(args, tmp_path, env)
    assert "sympy" in cold  # the first run derived the model
    for heavy in ("sympy", "pandas", "matplotlib.pyplot", "numba", "scipy.signal"):
        assert heavy not in warm, heavy
    assert second == first
    if csv is not None:
        assert (tmp_path / "f.csv").read_bytes() == csv


@pytest.mark.parametrize("args", [COMMANDS[0][:3], COMMANDS[2]], ids=lambda a: a[0])
def test_a_new_set_value_is_served_by_the_stored_plan(tmp_path, args):
    """Another stiffness is a parameter value, not a new structure: the second process
    runs the plan the first one stored (no sympy) and gives what a model built with the
    new value gives (a process with an empty cache)."""
    env = dict(os.environ, DRIVETRAIN_CACHE_DIR=str(tmp_path / "cache"), MPLBACKEND="Agg")
    fresh_env = dict(env, DRIVETRAIN_CACHE_DIR=str(tmp_path / "fresh"))
    _run([*args, "--set", "clutch.stiffness=700"], tmp_path, env)
    new = [*args, "--set", "clutch.stiffness=950", "--set", "driveshaft.damping=180"]
    served, warm = _run(new, tmp_path, env)
    assert "sympy" not in warm
    csv = (tmp_path / "f.csv").read_text() if args[0] == "simulate" else None
    built, cold = _run(new, tmp_path, fresh_env)
    assert "sympy" in cold  # the model was built
    assert served == built
    if csv is not None:
        got = np.loadtxt(csv.splitlines(), delimiter=",", skiprows=1)
        want = np.loadtxt((tmp_path / "f.csv").read_text().splitlines(), delimiter=",",
                          skiprows=1)
        assert_allclose(got, want, rtol=1e-10, atol=1e-12)
        # and the stiffness took effect: another value, another response
        other = np.loadtxt(_csv_of([*args, "--set", "clutch.stiffness=700"], tmp_path, env),
                           delimiter=",", skiprows=1)
        assert np.max(np.abs(other - want)) > 1e-6 * np.max(np.abs(want))


def _csv_of(args, cwd, env):
    _run(args, cwd, env)
    return (cwd / "f.csv").read_text().splitlines()
