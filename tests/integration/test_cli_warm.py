"""A warm command imports only what it uses: the model's stored plan serves, not sympy."""

import os
import shutil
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
        # the figure is drawn by a second process, started before the computing
        assert not any(m.startswith("matplotlib") for m in warm)
        assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_new_set_value_is_served_by_the_stored_plan(tmp_path):
    """Another stiffness is a parameter value, not a new structure: the second process
    runs the plan the first one stored (no sympy) and gives what a model built with the
    new value gives (a process whose cache has no plan)."""
    env = dict(os.environ, DRIVETRAIN_CACHE_DIR=str(tmp_path / "cache"), MPLBACKEND="Agg")
    args = ["simulate", "--out", "f.csv"]

    def table():
        return np.loadtxt((tmp_path / "f.csv").read_text().splitlines(), delimiter=",",
                          skiprows=1)

    _run([*args, "--set", "clutch.stiffness=700"], tmp_path, env)
    before = table()
    new = [*args, "--set", "clutch.stiffness=950", "--set", "driveshaft.damping=180"]
    served, warm = _run(new, tmp_path, env)
    assert "sympy" not in warm
    got = table()
    # the same cache without the plans: the model is built (its equations still cached)
    shutil.copytree(tmp_path / "cache", tmp_path / "fresh", ignore=shutil.ignore_patterns("plans"))
    built, cold = _run(new, tmp_path, dict(env, DRIVETRAIN_CACHE_DIR=str(tmp_path / "fresh")))
    assert "sympy" in cold
    assert served == built
    want = table()
    assert_allclose(got, want, rtol=1e-10, atol=1e-12)
    # and the new values took effect: another response than the first run's
    assert np.max(np.abs(before - want)) > 1e-6 * np.max(np.abs(want))


@pytest.mark.parametrize("extra", [
    ["--lash", "driveshaft=0.05"],
    ["--antijerk-gain", "1", "--antijerk-tau", "0.05"],
    ["--maneuver", "launch", "--v0", "0"],
], ids=["lash", "antijerk", "launch"])
def test_a_warm_nonlinear_run_derives_nothing(tmp_path, extra):
    """A second non-linear run of a structure runs its stored plans: with the derived
    equations and generated sources removed it gives the same output, derives none
    again (it would store them anew) and imports no sympy."""
    cache = tmp_path / "cache"
    env = dict(os.environ, DRIVETRAIN_CACHE_DIR=str(cache), MPLBACKEND="Agg")
    args = ["simulate", *extra, "--t-end", "2", "--out", "f.csv"]
    first, _ = _run(args, tmp_path, env)
    csv = (tmp_path / "f.csv").read_bytes()
    for kind in ("equations", "sources"):
        shutil.rmtree(cache / kind)
    second, warm = _run(args, tmp_path, env)
    assert second == first
    assert (tmp_path / "f.csv").read_bytes() == csv
    # nor does it assemble a graph: the key and the values need no sympy
    for heavy in ("sympy", "pandas", "drivetrain.bondgraph"):
        assert heavy not in warm, heavy
    for kind in ("equations", "sources"):
        assert not (cache / kind).exists() or not any((cache / kind).iterdir()), kind
