"""A warm command imports only what it uses: the model's stored plan serves, not sympy."""

import os
import subprocess
import sys

import pytest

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
