"""Benchmark: time responses of models with non-linear elements (regime switching).

Rows, each the best of ``--repeat`` runs in this process after one warm-up run (so
the model, its structures and their generated functions exist already):

* tip-in with driveshaft lash (``clutch-driveshaft`` 3 % downhill, 0.05 rad, 3 s):
  the lash crosses its gap and rattles, every change a restart of the integration;
  on scipy's LSODA, and in the compiled kernel with the events located in its step
  loop (``solver="dopri5"``; its compilation, once per cache directory, is not in
  the row: the warm-up run does it);
* the same with the anti-jerk controller (feedback and demand shaping), on LSODA and
  compiled;
* a launch with clutch stick-slip (``clutch-driveshaft``, 2 s): slipping, lock-up,
  a change of structure; on LSODA, and in the kernels of the two clutch phases
  (``solver="dopri5"``: the kernel stops at lock-up, the run goes on in the locked
  phase's);
* a sweep of 16 lash widths of the lash tip-in (``run_sweep``: each variant built,
  its modes and a compiled run with its figures), per variant.

The baseline, measured in the same run, is the linear model's tip-in over the same
time (``simulate`` of ``clutch-driveshaft``, scipy's LSODA): the ratio says what the
regimes cost on top of integrating the driveline.

Run with ``python benchmarks/bench_nonlinear.py [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from drivetrain.components.clutch_friction import ClutchFrictionParameters
from drivetrain.control import AntiJerkController
from drivetrain.models import build_model
from drivetrain.simulation import Launch, TipIn, simulate
from drivetrain.sweep import grid_design, run_sweep


def best(run, repeat: int) -> tuple[float, object]:
    """(best wall time [s], last result) of `repeat` calls after a warm-up call."""
    result = run()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = run()
        times.append(time.perf_counter() - t0)
    return min(times), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    linear = build_model("clutch-driveshaft")
    # downhill: the steady motion coasts on the lash's rear flank, so the tip-in
    # crosses the gap
    lash = build_model(
        "clutch-driveshaft", overrides={"vehicle.grade": -0.03}, lash={"driveshaft": 0.05}
    )
    clutch = build_model(
        "clutch-driveshaft", clutch_friction=ClutchFrictionParameters()
    )
    tip = TipIn(throttle=100.0, t_step=0.5)
    ctrl = AntiJerkController(gain=20.0, time_constant=0.05)
    widths = grid_design({"lash.driveshaft.width": np.linspace(0.02, 0.06, 16)})
    rows = [
        ("linear tip-in (baseline)", lambda: simulate(linear, tip, t_end=3.0)),
        ("tip-in with driveshaft lash", lambda: simulate(lash, tip, t_end=3.0)),
        ("same, compiled dopri5",
         lambda: simulate(lash, tip, t_end=3.0, solver="dopri5")),
        ("same, anti-jerk controller",
         lambda: simulate(lash, tip, t_end=3.0, controller=ctrl)),
        ("same, compiled dopri5",
         lambda: simulate(lash, tip, t_end=3.0, controller=ctrl, solver="dopri5")),
        ("launch, clutch stick-slip", lambda: simulate(clutch, Launch(), t_end=2.0)),
        ("same, compiled dopri5",
         lambda: simulate(clutch, Launch(), t_end=2.0, solver="dopri5")),
        ("sweep of lash, per variant",
         lambda: run_sweep(widths, lash, maneuver=tip, t_end=3.0, progress=False)),
    ]
    print(f"{'row':<32}{'time [ms]':>12}{'x baseline':>12}{'steps':>8}{'events':>8}")
    base = None
    for label, run in rows:
        seconds, result = best(run, args.repeat)
        if hasattr(result, "n_variants"):  # a sweep: per variant, the first's counts
            seconds /= result.n_variants
            result = result.history(0) if result.histories else result
        base = base or seconds
        events = len(getattr(result, "events", []))
        print(f"{label:<32}{seconds * 1e3:>12.1f}{seconds / base:>12.2f}"
              f"{result.info.get('steps', 0):>8}{events:>8}")


if __name__ == "__main__":
    main()
