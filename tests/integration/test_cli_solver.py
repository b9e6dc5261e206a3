"""``--solver`` of ``drivetrain simulate`` and ``metrics``: the integrator by name.

The compiled kernels and scipy's methods integrate the same generated equations, so
their CSVs agree to the tolerances (a model with regimes on a compiled kernel:
tests/integration/test_compiled_regimes.py); a model with regimes refuses an
explicit scipy method with the reason (status 2, one line, no traceback, no file).
"""

import json

import numpy as np
import pandas as pd
import pytest

from drivetrain.cli.main import main


def run(args, capsys):
    code = main(args)
    out = capsys.readouterr()
    return code, out.out, out.err


# the compiled kernels share one path (tests/integration/test_compiled_runs.py): one
# of them here, not the compile of a second batch kernel
@pytest.mark.parametrize("solver, method", [("dopri5", "dopri5"), ("Radau", "Radau"),
                                            ("auto", "LSODA")])
def test_each_solver_gives_the_same_response(solver, method, tmp_path, capsys):
    ref = tmp_path / "ref.csv"
    out = tmp_path / f"{solver}.csv"
    assert run(["simulate", "--out", str(ref), "--solver", "BDF", "--rtol", "1e-10"],
               capsys)[0] == 0
    code, text, _ = run(["simulate", "--out", str(out), "--solver", solver, "--json"], capsys)
    assert code == 0
    assert json.loads(text)["method"] == method
    a, b = pd.read_csv(ref), pd.read_csv(out)
    assert list(a.columns) == list(b.columns)
    for col in a.columns[1:]:
        scale = np.max(np.abs(a[col]))
        # the CSV rounds to 6 significant digits; rtol 1e-8 against 1e-10
        assert np.max(np.abs(a[col] - b[col])) <= 2e-5 * scale, col


def test_a_model_with_regimes_refuses_an_explicit_scipy_method(tmp_path, capsys):
    out = tmp_path / "tipin.csv"
    code, _, err = run(["simulate", "--lash", "driveshaft=0.05", "--solver", "RK45",
                        "--out", str(out)], capsys)
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "a model with regimes" in err and "LSODA, Radau, BDF" in err
    assert not out.exists()


def test_metrics_take_the_solver_too(capsys):
    code, text, _ = run(["metrics", "--json"], capsys)
    ref = json.loads(text)["metrics"]
    code, text, _ = run(["metrics", "--json", "--solver", "dopri5"], capsys)
    assert code == 0
    got = json.loads(text)["metrics"]
    for key in ("first_peak_acceleration", "time_to_first_peak", "overshoot_ratio"):
        assert got[key] == pytest.approx(ref[key], rel=1e-4), key


def test_a_kernel_about_to_be_compiled_is_announced(tmp_path, capsys, monkeypatch):
    from drivetrain.compiled.system import CompiledSystem

    asked = []

    def needs_compiling(self, name):
        asked.append(name)
        return True  # as in a new cache directory

    monkeypatch.setattr(CompiledSystem, "needs_compiling", needs_compiling)
    code, _, err = run(["metrics", "--solver", "dopri5"], capsys)
    assert code == 0 and asked == ["batch_dopri5"]
    assert ("drivetrain metrics: compiling the dopri5 kernel once for this model "
            "structure") in err
    # scipy's solvers compile nothing: they neither ask nor say anything
    for args in (["simulate"], ["simulate", "--lash", "driveshaft=0.05"]):
        code, _, err = run([*args, "--out", str(tmp_path / "s.csv")], capsys)
        assert code == 0 and "compiling" not in err and asked == ["batch_dopri5"]
