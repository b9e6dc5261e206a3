"""Compiled solvers run models with regimes: their events located in the step loop.

Against the regime loop on scipy's LSODA at tight tolerances: the same events (which
element, from which regime to which, when), the same response, and an energy balance
as exact, for lash in the driveshaft and on both sides of a split axle (whose two
lash elements close together: both loops record both), for a clutch that breaks
away and locks again, in a tip-in and in a launch (the structure changes there: the
run goes on in the other phase's kernel), and with the anti-jerk controller.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from drivetrain.models import build_model
from drivetrain.nonlinear import ClutchFrictionParameters
from drivetrain.simulation import Launch, TipIn, TipOut, simulate
from figures_reference import first_cycle

T_END = 3.0
# a tip-out from 10 m/s: the lash opens, crosses and closes on the coast flank
OPTIONS = {"v0": 10.0, "t_end": T_END, "rtol": 1e-10, "atol": 1e-10}


def _both(model, maneuver, solver, **options):
    """(the LSODA loop's run, the compiled solver's) of one manoeuvre."""
    return (simulate(model, maneuver, solver="LSODA", **options),
            simulate(model, maneuver, solver=solver, **options))


# each case compiles a kernel (15-20 s on 2 cores): both methods on one model, the
# symmetric axle on one
@pytest.mark.parametrize("name, solver", [
    ("clutch-driveshaft", "dopri5"),
    ("clutch-driveshaft", "rosenbrock"),
    ("full", "dopri5"),
])
def test_a_tip_out_through_the_lash_is_the_regime_loops(name, solver):
    model = build_model(name, lash={"driveshaft": 0.05})
    reference, run = _both(model, TipOut(), solver, **OPTIONS)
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


def test_the_lash_command_on_a_compiled_solver_writes_the_scipy_loops_table(tmp_path, capsys):
    # the structure of the first case above: its kernel, compiled once
    from drivetrain.cli.main import main

    tables = {}
    for solver in ("LSODA", "dopri5"):
        path = tmp_path / f"{solver}.csv"
        code = main(["simulate", "--lash", "driveshaft=0.05", "--solver", solver,
                     "--rtol", "1e-9", "--json", "--out", str(path)])
        assert code == 0 and json.loads(capsys.readouterr().out)["method"] == solver
        tables[solver] = pd.read_csv(path)
    a, b = tables["LSODA"], tables["dopri5"]
    assert list(a.columns) == list(b.columns)
    for col in a.columns[1:]:
        scale = np.max(np.abs(a[col])) or 1.0
        assert np.max(np.abs(a[col] - b[col])) <= 2e-5 * scale, col


def _same_run(run, reference, signals, atol=1e-6, rtol=1e-5):
    """The same events, at times within `atol` [s]; each signal within `rtol` of its
    largest magnitude; the energy balance as exact."""
    assert [(e.element, e.before, e.after) for e in run.events] == [
        (e.element, e.before, e.after) for e in reference.events]
    assert_allclose([e.time for e in run.events], [e.time for e in reference.events],
                    rtol=0, atol=atol)
    for signal in signals:
        ref = reference.outputs[signal]
        assert np.max(np.abs(run.outputs[signal] - ref)) <= rtol * np.max(np.abs(ref)), signal
    assert run.energy.relative_error < 1e-6
    for name, regime in reference.regimes.items():
        assert np.mean(run.regimes[name] != regime) < 1e-3, name


CLUTCH_SIGNALS = ("vehicle_acceleration", "engine_speed", "clutch_slip_speed",
                  "clutch_friction_torque", "driveshaft_torque")


# one structure for the clutch's tests (its two phases' kernels are compiled once):
# the clutch faces and lash in the gearbox, which rattles while the clutch slips
RATTLE = {"clutch_friction": ClutchFrictionParameters(), "lash": {"gearbox": 0.01}}


def test_a_clutch_that_breaks_away_and_locks_again_is_the_regime_loops():
    # faces of 1500 N: the tip-in's torque breaks them away, and they lock again
    weak = dict(RATTLE, clutch_friction=ClutchFrictionParameters(clamp_force=1500.0))
    model = build_model("clutch-driveshaft", **weak)
    reference, run = _both(model, TipIn(), "dopri5", t_end=2.0, rtol=1e-10, atol=1e-10)
    clutch = [(e.before, e.after) for e in run.events if e.element == "clutch"]
    assert clutch[:2] == [("locked", "slipping"), ("slipping", "locked")]
    _same_run(run, reference, CLUTCH_SIGNALS)
    assert run.info["switch_loss"] == pytest.approx(reference.info["switch_loss"], abs=1e-9)


def test_a_launch_with_gear_rattle_runs_its_pedal_release_in_the_kernels():
    # the pedal's engagement inside the kernel, a dozen lash events and the lock-up
    model = build_model("clutch-driveshaft", **RATTLE)
    reference, run = _both(model, Launch(), "dopri5", t_end=2.5)
    assert [(e.before, e.after) for e in run.events if e.element == "clutch"] == [
        ("slipping", "locked")]
    assert len(run.events) >= 10
    _same_run(run, reference, CLUTCH_SIGNALS, atol=1e-5, rtol=1e-4)
    assert run.clutch_slip_energy == pytest.approx(reference.clutch_slip_energy, rel=1e-5)


@pytest.mark.parametrize("k", range(9))
def test_designs_of_the_structure_are_the_regime_loops(k):
    # other lash widths, clamp forces and throttles of the same structure (its kernels
    # take them at run time): tip-ins, tip-outs and launches, each event as the scipy
    # loop's
    rng = np.random.default_rng(k)
    width, force, throttle = rng.uniform(0.002, 0.05), rng.uniform(1200.0, 6000.0), \
        rng.uniform(20.0, 100.0)
    maneuver = (TipIn(throttle=throttle), TipOut(), Launch(throttle=throttle))[k % 3]
    model = build_model("clutch-driveshaft", lash={"gearbox": width},
                        clutch_friction=ClutchFrictionParameters(clamp_force=force))
    reference, run = _both(model, maneuver, "dopri5", v0=8.0, t_end=2.5)
    _same_run(run, reference, ("vehicle_acceleration", "engine_speed"), atol=1e-5,
              rtol=1e-4)


def test_the_launch_command_with_a_compiled_solver(capsys, monkeypatch):
    # the structure of the tests above; the notice as a new cache directory gives it
    from drivetrain.cli.main import main
    from drivetrain.compiled.system import CompiledSystem

    monkeypatch.setattr(CompiledSystem, "needs_compiling", lambda self, name: True)
    docs = {}
    for solver in ("LSODA", "dopri5"):
        code = main(["simulate", "--maneuver", "launch", "--lash", "gearbox=0.01",
                     "--solver", solver, "--json"])
        text, err = capsys.readouterr()
        assert code == 0
        docs[solver] = json.loads(text)
    assert ("drivetrain simulate: compiling the dopri5 kernels of its 2 clutch phases once "
            "for this model structure") in err
    for key in ("lock_up_time_s", "clutch_slip_energy_j"):
        assert docs["dopri5"][key] == pytest.approx(docs["LSODA"][key], rel=1e-5), key
    assert len(docs["dopri5"]["events"]) == len(docs["LSODA"]["events"])


def test_the_smooth_friction_law_in_the_stiff_kernel():
    # tanh(slip / 0.05 rad/s): stiff while the faces grip, one phase, no clutch events
    model = build_model("clutch-driveshaft",
                        clutch_friction=ClutchFrictionParameters(smoothing_speed=0.05))
    reference, run = _both(model, Launch(), "rosenbrock", t_end=3.0, rtol=1e-9, atol=1e-9)
    assert run.events == reference.events == []
    for signal in CLUTCH_SIGNALS:
        ref = reference.outputs[signal]
        assert np.max(np.abs(run.outputs[signal] - ref)) <= 1e-4 * np.max(np.abs(ref)), signal
    assert run.energy.relative_error < 1e-6


def test_the_anti_jerk_controller_runs_in_the_kernel(capsys):
    # the controller's filter state and saturated law in the kernel, with lash; and
    # the command with the same structure
    from drivetrain.cli.main import main
    from drivetrain.control import AntiJerkController

    model = build_model("clutch-driveshaft", lash={"driveshaft": 0.05})
    ctrl = AntiJerkController(gain=20.0, time_constant=0.05)
    reference, run = _both(model, TipOut(), "dopri5", v0=10.0, t_end=3.0, rtol=1e-10,
                           atol=1e-10, controller=ctrl)
    _same_run(run, reference, ("vehicle_acceleration", "engine_speed", "engine_torque",
                               "engine_torque_demand", "driveshaft_torque"))
    docs = {}
    for solver in ("LSODA", "dopri5"):
        code = main(["simulate", "--lash", "driveshaft=0.05", "--antijerk-gain", "20",
                     "--antijerk-tau", "0.05", "--solver", solver, "--json"])
        assert code == 0
        docs[solver] = json.loads(capsys.readouterr().out)
    # the controller leaves no shuffle to measure: its delay, jerk and settling time
    for key in ("response_delay", "max_jerk", "settling_time"):
        assert docs["dopri5"]["metrics"][key] == pytest.approx(
            docs["LSODA"]["metrics"][key], rel=1e-4), key
    for key, value in docs["LSODA"]["final"].items():
        assert docs["dopri5"]["final"][key] == pytest.approx(value, rel=1e-6), key


def test_a_warm_compiled_lash_command_imports_no_sympy(tmp_path):
    # the phase's kernel is kept as a plan per structure: a later process, with a new
    # lash width too, loads it without deriving anything
    env = dict(os.environ, MPLBACKEND="Agg")  # this worker's cache directory

    def command(*args):
        proc = subprocess.run(
            [sys.executable, "-X", "importtime", "-m", "drivetrain.cli.main", *args],
            cwd=tmp_path, env=env, capture_output=True, text=True,
        )
        assert proc.returncode == 0, proc.stderr[-2000:]
        return {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines()
                if line.startswith("import time:")}

    def simulate_lash(width):
        return command("simulate", "--lash", f"driveshaft={width}", "--solver", "dopri5",
                       "--out", "f.csv")

    simulate_lash(0.05)  # stores the plans, if no test did
    warm = simulate_lash(0.061)
    assert "sympy" not in warm and "numba" in warm
    # and a sweep of it, each variant a new value
    sweep = ("sweep", "--lash", "driveshaft=0.05", "--maneuver", "tip-out", "--v0", "10",
             "--t-end", "1.5", "--out", "s.csv", "--vary")
    command(*sweep, "lash.driveshaft.width=0.02,0.04")
    assert "sympy" not in command(*sweep, "lash.driveshaft.width=0.03,0.05")


# -- sweeps of a model with regimes: each variant a run of the kernels above ---------------
# a tip-out from 10 m/s, as above: the lash crosses its gap, so its width matters
SWEEP = {"t_end": 2.5, "rtol": 1e-8, "atol": 1e-10}


def _figures_of(run, event_time=1.0):
    """The response figures of a run, from the event's grid point on (before it the
    run rests in its steady state)."""
    k = int(np.searchsorted(run.time, event_time - 1e-9))
    t, a = run.time[k:], run.outputs["vehicle_acceleration"][k:]
    return {"peak_acceleration": a.max(), "min_acceleration": a.min(),
            "final_acceleration": a[-1], "peak_time": t[np.argmax(a)],
            "first_cycle_p2p": first_cycle(t, a, event_time),
            "peak_driveshaft_twist": np.max(np.abs(run.outputs["driveshaft_twist"][k:]))}


def test_a_sweep_of_lash_widths_gives_each_variants_run_and_modes():
    """Each row of a sweep with regimes: the figures of that design's own run (computed
    here from its outputs) and the shuffle mode of its state space; the figures'
    columns are those of a linear sweep, and a kept history is the variant's run."""
    from drivetrain.linear import modes
    from drivetrain.sweep import grid_design, run_sweep

    model = build_model("clutch-driveshaft", lash={"driveshaft": 0.05})
    design = grid_design({"lash.driveshaft.width": [0.02, 0.05],
                          "clutch.damping": [5.0, 15.0]})
    result = run_sweep(design, model, maneuver=TipOut(), v0=10.0, keep_histories=[3],
                       progress=False, **SWEEP)
    assert list(result.status) == [0, 0, 0, 0]
    p2p = []
    for i, (width, damping) in enumerate(design.values):
        variant = build_model("clutch-driveshaft", overrides={"clutch.damping": damping},
                              lash={"driveshaft": width})
        run = simulate(variant, TipOut(), solver="dopri5", v0=10.0, **SWEEP)
        for name, value in _figures_of(run).items():
            assert_allclose(result.outputs[name][i], value, rtol=1e-9, atol=1e-12,
                            err_msg=name)
        m = modes(variant.state_space(vehicle_speed=10.0))
        oscillatory = m.eigenvalues.imag > 0
        shuffle = m.natural_frequency[oscillatory][0] / (2 * np.pi)  # the lowest
        assert_allclose(result.outputs["shuffle_frequency"][i], shuffle, rtol=1e-9)
        assert_allclose(result.outputs["shuffle_damping_ratio"][i],
                        m.damping_ratio[oscillatory][0], rtol=1e-9)
        p2p.append(result.outputs["first_cycle_p2p"][i])
    # more free play, a harder shunt: the first cycle swings wider
    assert p2p[2] > 1.05 * p2p[0] and p2p[3] > 1.05 * p2p[1]
    kept = result.histories[3]
    assert kept.info["parameters"] == {"lash.driveshaft.width": 0.05, "clutch.damping": 15.0}
    assert len(kept.events) == len(run.events)


def test_a_launch_sweep_of_clamp_forces_gives_each_variants_run():
    """The clutch faces' numbers vary in a sweep: each row is that clamp force's own
    launch (the figures from its outputs), and a harder clamp engages harder, an
    earlier and higher peak. At rest the gearbox lash sits in its gap, so steady motion
    is not unique and there are no modes: NaN, the figures all the same."""
    from drivetrain.sweep import grid_design, run_sweep

    design = grid_design({"clutch_friction.clamp_force": [2000.0, 4500.0]})
    launch = {"v0": 0.0, "t_end": 2.5, "rtol": 1e-8, "atol": 1e-10}
    result = run_sweep(design, build_model("clutch-driveshaft", **RATTLE), maneuver=Launch(),
                       progress=False, **launch)
    assert list(result.status) == [0, 0]
    assert np.isnan(result.outputs["shuffle_frequency"]).all()
    for i, (force,) in enumerate(design.values):
        faces = ClutchFrictionParameters(clamp_force=force)
        variant = build_model("clutch-driveshaft", **dict(RATTLE, clutch_friction=faces))
        run = simulate(variant, Launch(), solver="dopri5", **launch)
        for name, value in _figures_of(run, Launch().event_time).items():
            assert_allclose(result.outputs[name][i], value, rtol=1e-9, atol=1e-12,
                            err_msg=name)
    peak, when = result.outputs["peak_acceleration"], result.outputs["peak_time"]
    assert peak[1] > 1.2 * peak[0] and when[1] < when[0] - 0.2


def test_element_parameters_are_refused_by_a_model_without_the_element(tmp_path, capsys):
    from drivetrain.cli.main import main

    out = tmp_path / "s.csv"
    for argv, said in (
        (["--lash", "driveshaft=0.05", "--vary", "clutch_friction.clamp_force=2000,3000"],
         "it has no clutch_friction; sweep a model built with it (build_model(..., "
         "clutch_friction=...), drivetrain sweep --clutch-slip)"),
        (["--vary", "clutch_friction.clamp_force=2000,3000"],
         "cannot be varied in a model without clutch_friction"),
        (["--clutch-slip", "--vary", "dual_mass_flywheel.stiffness=100,200"],
         "it has no dual_mass_flywheel; sweep a model built with it (build_model(..., "
         "dual_mass=...))"),
        (["--clutch-slip", "--vary", "clutch_friction.clamp_force=-1,3000"],
         "clutch_friction.clamp_force = -1.0 is not allowed"),
        (["--clutch-slip", "--vary", "clutch_friction.grip=1,2"],
         "unknown parameter 'clutch_friction.grip' of clutch_friction"),
        (["--clutch-slip", "--vary", "clutch_friction.faces=1,2"], "a sweep varies numbers"),
    ):
        assert main(["sweep", *argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert said in err and "Traceback" not in err, err
    assert not out.exists()


def test_a_vanishing_lash_sweeps_as_the_linear_model():
    """Free play to zero, with the shaft's own stiffness as the contact's: the sweep's
    figures approach those of the linear model's runs. The shaft's damping is all but
    zero: the contact law limits the damper's torque to the spring's where the flanks
    part (docs/nonlinear.md), which the linear spring-damper does not."""
    from drivetrain.sweep import grid_design, run_sweep

    fixed = {"driveshaft.damping": 1e-6}  # > 0: the structure of the cases above
    model = build_model("clutch-driveshaft", overrides=fixed, lash={"driveshaft": 1e-7})
    design = grid_design({"clutch.stiffness": [400.0, 700.0]})
    result = run_sweep(design, model, progress=False, **SWEEP)
    for i, (k_c,) in enumerate(design.values):
        linear = build_model("clutch-driveshaft", overrides={**fixed, "clutch.stiffness": k_c})
        want = _figures_of(simulate(linear, TipIn(), solver="LSODA", **SWEEP))
        scale = abs(want["peak_acceleration"])
        for name in ("peak_acceleration", "final_acceleration", "first_cycle_p2p"):
            assert_allclose(result.outputs[name][i], want[name], rtol=0, atol=1e-5 * scale,
                            err_msg=name)
        assert_allclose(result.outputs["peak_time"][i], want["peak_time"], atol=1.5e-3)


def test_the_sweep_command_with_lash(tmp_path, capsys):
    from drivetrain.cli.main import main

    out = tmp_path / "lash.csv"
    code = main(["sweep", "--lash", "driveshaft=0.05", "--vary",
                 "lash.driveshaft.width=0.01:0.05:3", "--maneuver", "tip-out", "--v0", "10",
                 "--t-end", "2", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    table = pd.read_csv(out)
    assert list(table["lash.driveshaft.width [rad]"]) == [0.01, 0.03, 0.05]
    assert table["status"].eq(0).all()
    assert table["min_acceleration [m/s^2]"].is_monotonic_decreasing  # a deeper shunt
    capsys.readouterr()
    for argv, said in (
        (["--lash", "driveshaft=0.05", "--vary", "lash.gearbox.width=0.01:0.05:3"],
         "its lash parameters are lash.driveshaft.width"),
        (["--vary", "lash.driveshaft.width=0.01:0.05:3"], "without lash at that location"),
        (["--lash", "driveshaft=0.05", "--vary", "lash.driveshaft.width=-0.01,0.02"],
         "lash.driveshaft.width = -0.01"),
    ):
        assert main(["sweep", *argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert said in err and "Traceback" not in err, err


def test_a_sweep_says_so_when_its_variants_make_a_structure_to_compile(monkeypatch):
    """An explicit contact damping where the model takes the shaft's is another
    structure, and so is a zero damping anywhere in a range: the sweep asks about one
    variant of each sign pattern, not only about the model's own values, whether a
    kernel is to be compiled."""
    from drivetrain.sweep import grid_design, run_sweep
    from drivetrain.sweep.regimes import RegimeSweepSpec, structure_representatives

    model = build_model("clutch-driveshaft", lash={"driveshaft": 0.05})
    spec = RegimeSweepSpec.of(model)
    damped = spec.build({"lash.driveshaft.contact_damping": 150.0})
    assert damped.regimes.plan_key() != spec.base.regimes.plan_key()
    assert spec.build({"lash.driveshaft.width": 0.02}).regimes.plan_key() == \
        spec.base.regimes.plan_key()
    # a damper left out in the middle of a range: the one variant that says so is asked
    dampings = np.array([[200.0], [250.0], [0.0], [300.0]])
    keys = [spec.build({"driveshaft.damping": v}).regimes.plan_key() for (v,) in dampings]
    assert keys[2] != keys[0] == keys[1] == keys[3]
    assert structure_representatives(dampings).tolist() == [0, 2]
    asked = []

    def needs_compiling(self, method, names=(), rows=()):
        asked.append((method, tuple(names), np.asarray(rows).tolist()))
        return True

    monkeypatch.setattr(RegimeSweepSpec, "needs_compiling", needs_compiling)
    said = []
    # widths: the structure of the kernels above (a damping would compile another)
    design = grid_design({"lash.driveshaft.width": [0.02, 0.03, 0.04]})
    result = run_sweep(design, model, maneuver=TipOut(), v0=10.0, t_end=1.2, notify=said.append,
                       progress=False)
    # every width positive: one structure, asked about once
    assert asked == [("dopri5", ("lash.driveshaft.width",), [[0.02]])]
    assert len(said) == 1 and "kernels of its clutch phases" in said[0]
    assert list(result.status) == [0, 0, 0]
