"""Compiled solvers run models with lash: its regime events located in the step loop.

Against the regime loop on scipy's LSODA at tight tolerances: the same events (which
element, from which regime to which, when), the same response, and an energy balance
as exact, for lash in the driveshaft and on both sides of a split axle (whose two
lash elements close together: both loops record both).
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.errors import ParameterError
from drivetrain.models import build_model
from drivetrain.nonlinear import ClutchFrictionParameters
from drivetrain.simulation import TipOut, simulate

T_END = 3.0
# a tip-out from 10 m/s: the lash opens, crosses and closes on the coast flank
OPTIONS = {"v0": 10.0, "t_end": T_END, "rtol": 1e-10, "atol": 1e-10}


# each case compiles a kernel (15-20 s on 2 cores): both methods on one model, the
# symmetric axle on one
@pytest.mark.parametrize("name, solver", [
    ("clutch-driveshaft", "dopri5"),
    ("clutch-driveshaft", "rosenbrock"),
    ("full", "dopri5"),
])
def test_a_tip_out_through_the_lash_is_the_regime_loops(name, solver):
    model = build_model(name, lash={"driveshaft": 0.05})
    reference = simulate(model, TipOut(), solver="LSODA", **OPTIONS)
    run = simulate(model, TipOut(), solver=solver, **OPTIONS)
    assert run.info["method"] == solver
    # each element by itself: the two sides of a symmetric axle change regime at the
    # same instant, recorded by both loops in either order
    for el in model.elements:
        mine = [e for e in run.events if e.element == el.label]
        ref = [e for e in reference.events if e.element == el.label]
        assert len(ref) >= 2
        assert [(e.before, e.after) for e in mine] == [(e.before, e.after) for e in ref]
        assert_allclose([e.time for e in mine], [e.time for e in ref], rtol=0, atol=1e-6)
    for signal in ("vehicle_acceleration", "engine_speed", "driveshaft_torque"):
        ref = reference.outputs[signal]
        assert np.max(np.abs(run.outputs[signal] - ref)) <= 1e-5 * np.max(np.abs(ref)), signal
    assert run.energy.relative_error < 1e-6
    assert list(run.regimes) == list(reference.regimes)


def test_a_slipping_clutch_or_a_controller_needs_scipy():
    from drivetrain.control import AntiJerkController

    lash = build_model(lash={"driveshaft": 0.05})
    with pytest.raises(ParameterError, match="the compiled solvers run lash"):
        simulate(build_model(clutch_friction=ClutchFrictionParameters()), solver="dopri5")
    with pytest.raises(ParameterError, match="the compiled solvers run lash"):
        simulate(lash, solver="dopri5",
                 controller=AntiJerkController(gain=1.0, time_constant=0.05))


def test_a_warm_compiled_lash_command_imports_no_sympy(tmp_path):
    # the phase's kernel is kept as a plan per structure: a later process, with a new
    # lash width too, loads it without deriving anything
    env = dict(os.environ, MPLBACKEND="Agg")  # this worker's cache directory

    def command(width):
        proc = subprocess.run(
            [sys.executable, "-X", "importtime", "-m", "drivetrain.cli.main", "simulate",
             "--lash", f"driveshaft={width}", "--solver", "dopri5", "--out", "f.csv"],
            cwd=tmp_path, env=env, capture_output=True, text=True,
        )
        assert proc.returncode == 0, proc.stderr[-2000:]
        return {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines()
                if line.startswith("import time:")}

    command(0.05)  # stores the plans, if no test did
    warm = command(0.061)
    assert "sympy" not in warm and "numba" in warm
