"""Every script in examples/ runs to completion as a user would start it.

Each runs in a subprocess with the non-interactive matplotlib backend, in an empty
temporary working folder, and must exit 0 within the time limit having printed a summary. The
worked examples of section 6.5 and Problems 6.8-6.11 write a figure into the working
folder only when asked with ``--plot``.
"""

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))
# scripts of section 6.5 with a --plot option (the others take no arguments)
PLOTTING = {
    "example_6_5_1",
    "example_6_5_2",
    "example_6_5_3",
    "example_6_5_5",
    "problem_6_8",
    "problem_6_9",
    "problem_6_10",
    "problem_6_11",
}
SECTION_6_5 = PLOTTING | {"example_6_5_4"}
# generous: on CI the numba kernel cache starts empty and two cores are shared
TIMEOUT_S = 180


def run_script(path: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = os.environ | {"MPLBACKEND": "Agg", "PYTHONWARNINGS": "ignore::DeprecationWarning"}
    return subprocess.run(
        [sys.executable, str(path), *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )


def test_section_6_5_scripts_are_present():
    assert SECTION_6_5 <= {p.stem for p in SCRIPTS}


@pytest.mark.parametrize("path", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_runs(path, tmp_path):
    args = ("--plot",) if path.stem in PLOTTING else ()
    proc = run_script(path, tmp_path, *args)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip(), "an example prints a summary"
    assert "Traceback" not in proc.stderr
    if path.stem in PLOTTING:
        assert [p.name for p in tmp_path.iterdir()] == [f"{path.stem}.png"]
        assert (tmp_path / f"{path.stem}.png").read_bytes()[:4] == b"\x89PNG"
    elif path.stem in SECTION_6_5:
        assert list(tmp_path.iterdir()) == []


def test_example_6_5_1_writes_nothing_unless_asked_and_prints_the_steady_state(tmp_path):
    """Example 6.5.1a: omega_e0 = n v0 / r_W = 12 x 5 / 0.3 rad/s, printed in rpm, and
    theta_C0 = r_W R_CC v0 / (n k_C) with R_CC of Eq. (6.11) and Table 6.1."""
    proc = run_script(EXAMPLES / "example_6_5_1.py", tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert list(tmp_path.iterdir()) == []
    rpm = float(re.search(r"engine_speed \[rpm\]\s+([\d.]+)", proc.stdout).group(1))
    assert rpm == pytest.approx(12 * 5 / 0.3 * 30 / math.pi, abs=0.006)
    twist = float(re.search(r"clutch_twist \[deg\]\s+([\d.]+)", proc.stdout).group(1))
    R_CC = 20 + (0.1 + 0.1 + 16 * (0.5 + 0.02)) / 0.3**2
    assert twist == pytest.approx(math.degrees(0.3 * R_CC * 5 / (12 * 500)), abs=6e-5)
