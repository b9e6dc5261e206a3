"""Benchmark: what each layer of the cache saves, against the same work without it.

Every layer that drivetrain keeps is measured against its absence in the same run:

* the on-disk entries (``drivetrain.cache``), as whole processes of the commands that
  use them: ``drivetrain simulate --out f.csv`` without its model plan (derived
  equations: a warm one runs from its plan and reads none), a repeated
  ``drivetrain sweep`` (its sweep plan), and a sweep of new parameter values without
  a plan (plans are kept per structure, so they are removed first: derived
  equations, the recorded generated sources (the kernel's and the matrices' module)
  and numba's machine code),
  for the 5-state model and the 7-state ``full`` model.
  "Without" deletes that kind of entry before each run and keeps every other;
* the derived equations also as the time of ``build_model`` in a fresh process;
* the in-memory tables, within one process: the model structures (equations,
  outputs, signals: ``build_model`` of a new parameter value, the equations still
  read from disk without the table), the named models' assemblies (the graph
  kept per structure of the parameter set, only its values re-read), the generated
  plain-Python systems (``model.numeric`` of a new value), the compiled
  system of a structure (``simulate(..., solver="dopri5")`` of a custom chain built
  anew; a named model's run takes its stored sweep plan instead), the sweep kernel
  of a model or plan (repeated ``run_sweep``), and the rigid-ratio derivation of
  Problem 6.7;
* layers that were removed, for the record: an in-memory table of parsed parameter
  sets, and the model matrices on disk (a sweep's matrices are a generated module,
  cached with the other generated sources).

Processes are timed as the best of five runs (with and without alternating), wall
time and CPU time (user + system, which other load on the machine moves less); the
verdict compares CPU times.  Run with
``python benchmarks/bench_cache.py`` (``--quick``: one run per row and no
recompilation row).  The cache is a fresh temporary folder.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

MODEL = "clutch-driveshaft"


def cli() -> list[str]:
    script = Path(sys.executable).parent / "drivetrain"
    return [str(script)] if script.is_file() else [sys.executable, "-m", "drivetrain.cli.main"]


def _process(cmd, env, before=None) -> tuple[float, float]:
    """Wall and CPU time [s] of one run of a command, `before` run ahead of it."""
    if before is not None:
        before()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def compare(cmd, env, without, repeat: int = 5):
    """Best wall and CPU time of a command with the cache as it is and with `without` run first.

    The runs alternate, so that a change of the machine's load affects both alike.
    """
    runs = {True: [], False: []}
    for _ in range(repeat):
        runs[True].append(_process(cmd, env))
        runs[False].append(_process(cmd, env, without))
    best = {k: (min(w for w, _ in v), min(c for _, c in v)) for k, v in runs.items()}
    return best[True], best[False]


def call_time(fn, before=None, repeat: int = 3) -> float:
    """Best wall time [s] of a call, `before` run ahead of each."""
    best = float("inf")
    for _ in range(repeat):
        if before is not None:
            before()
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def child(model: str) -> None:
    """A fresh process: the time of building a model (equations derived or read) [s]."""
    from drivetrain.models import build_model

    t0 = time.perf_counter()
    build_model(model)
    print(time.perf_counter() - t0)


def build_time(model: str, env, without, repeat: int) -> tuple[float, float]:
    """Best time of build_model in a fresh process, with the cache and with `without` first."""
    cmd = [sys.executable, os.path.abspath(__file__), "--child", model]
    times = {True: [], False: []}
    for _ in range(repeat):
        for keep in (True, False):
            if not keep:
                without()
            out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True)
            times[keep].append(float(out.stdout.split()[-1]))
    return min(times[True]), min(times[False])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one run per row, no recompiling")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child)
        return
    root = Path(tempfile.mkdtemp(prefix="drivetrain-bench-cache-"))
    try:
        run(args, root)
    finally:
        shutil.rmtree(root, ignore_errors=True)


def run(args, root: Path) -> None:
    repeat = 1 if args.quick else 5
    os.environ["DRIVETRAIN_CACHE_DIR"] = str(root)
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    out = root.parent / f"{root.name}-out"
    out.mkdir()
    load0 = os.getloadavg()[0]

    def remove(*kinds):
        def clean():
            for kind in kinds:
                if kind == "numba":
                    for p in (root / "kernels" / "__pycache__").glob("*"):
                        p.unlink()
                    for p in (root / "kernels").glob("*.json"):
                        p.unlink()
                else:
                    for p in (root / kind).glob("*"):
                        p.unlink()
        return clean

    simulate = cli() + ["simulate", "--out", str(out / "f.csv")]
    sweep = cli() + ["sweep", "--quiet", "--out", str(out / "s.parquet"),
                     "--vary", "clutch.stiffness=500"]
    # other values, without a plan (plans are kept per structure and serve new values,
    # so they are removed before each run)
    def new_values(model):
        return cli() + ["sweep", "--model", model, "--quiet", "--out", str(out / "o.parquet"),
                        "--set", "vehicle.mass=1500", "--vary", "clutch.stiffness=500"]

    other, other_full = new_values(MODEL), new_values("full")
    simulate_full = simulate + ["--model", "full"]

    t0 = time.perf_counter()
    subprocess.run(sweep, env=env, check=True, capture_output=True)  # compiles the kernel
    t_first = time.perf_counter() - t0
    for cmd in (simulate, other, simulate_full, other_full):
        subprocess.run(cmd, env=env, check=True, capture_output=True)

    def without_plan(cmd, kind):
        """Each run without a plan, as for parameter values swept for the first time."""
        with_, without = [], []
        for _ in range(repeat):
            with_.append(_process(cmd, env, remove("plans")))
            without.append(_process(cmd, env, remove("plans", kind)))
        return ((min(w for w, _ in with_), min(c for _, c in with_)),
                (min(w for w, _ in without), min(c for _, c in without)))

    rows = []  # (layer, what is timed, with, without)
    rows.append(("sweep plan (disk)", "drivetrain sweep, repeated",
                 *compare(sweep, env, remove("plans"), repeat)))
    for model, sim, new in ((MODEL, simulate, other), ("full", simulate_full, other_full)):
        # a warm simulate runs from its model plan and reads no equations: without the
        # plan in both arms, what the equations save a simulate of a new structure
        rows.append(("equations (disk)", f"simulate --out f.csv, no plan, {model}",
                     *without_plan(sim, "equations")))
        rows.append(("equations (disk)", f"sweep, new values, {model}",
                     *without_plan(new, "equations")))
    rows.append(("generated sources (disk)", f"sweep, new values, {MODEL}",
                 *without_plan(other, "sources")))
    if not args.quick:
        base = rows[-1][2]
        rows.append(("numba machine code (disk)", f"sweep, new values, {MODEL}", base,
                     _process(other, env, remove("plans", "numba"))))

    builds = {m: build_time(m, env, remove("equations"), repeat) for m in (MODEL, "full")}

    # -- in one process -------------------------------------------------------------------
    from drivetrain.cache import forget
    from drivetrain.models import build_custom_model, build_model
    from drivetrain.parameters import load_vehicle
    from drivetrain.physics import rigid_ratio
    from drivetrain.simulation import TipIn
    from drivetrain.simulation import simulate as simulate_model
    from drivetrain.sweep import grid_design, run_sweep

    model = build_model(MODEL)
    tip_in = TipIn()
    design = grid_design(["clutch.stiffness=400:600:10"])

    def front_end():
        # a custom chain's model built anew (a named model's run reads its stored sweep
        # plan instead): the table serves its compiled system by structure
        chain = build_custom_model(
            [("engine", {}), ("clutch", {}), ("gearbox", {}), ("final_drive", {}),
             ("shaft", {}), ("wheel", {}), ("vehicle", {})], vehicle="textbook",
            name="bench-chain")
        simulate_model(chain, tip_in, solver="dopri5")

    def sweep_model():
        run_sweep(design, model, progress=False)

    def sweep_name():
        run_sweep(design, MODEL, progress=False)

    def ratio():
        rigid_ratio.optimal_overall_ratio(0.2, 50.0, engine_torque=100.0)

    values = iter(range(10**6))

    def new_value():
        # a value no model of the process had: the structure is the same
        return build_model(MODEL, overrides={"clutch.stiffness": 500.0 + next(values) * 1e-3})

    def new_numeric():
        return new_value().numeric

    def no_ratio_table():
        rigid_ratio._optimum_fn.cache_clear()
        rigid_ratio.derive_rigid_ratio.cache_clear()

    front_end(), sweep_model(), sweep_name(), ratio(), new_numeric()
    n = 3 * repeat
    memory = [
        ("model structures (memory)", "build_model, a new value", call_time(new_value,
         repeat=n), call_time(new_value, lambda: forget("model structures"), repeat)),
        ("named assemblies (memory)", "build_model, a new value", call_time(new_value,
         repeat=n), call_time(new_value, lambda: forget("named assemblies"), repeat)),
        ("plain systems (memory)", "its numeric system", call_time(new_numeric, repeat=n),
         call_time(new_numeric, lambda: forget("plain systems"), repeat)),
        ("compiled systems (memory)", "custom chain, simulate(dopri5)", call_time(front_end,
         repeat=n), call_time(front_end, lambda: forget("compiled systems"), repeat)),
        ("sweep kernels (memory)", "run_sweep(design, model), 10 variants",
         call_time(sweep_model, repeat=n),
         call_time(sweep_model, lambda: forget("sweep kernels"), repeat)),
        ("sweep kernels (memory)", "run_sweep(design, name), 10 variants",
         call_time(sweep_name, repeat=n),
         call_time(sweep_name, lambda: forget("sweep kernels"), repeat)),
        ("rigid-ratio derivation (memory)", "optimal_overall_ratio", call_time(ratio, repeat=n),
         call_time(ratio, no_ratio_table, repeat)),
    ]
    t_vehicle = call_time(lambda: load_vehicle("textbook"), repeat=n)

    # -- report ---------------------------------------------------------------------------
    print(f"Cache layers: {MODEL} model, tip-in; fresh cache {root}")
    print(f"machine: {os.cpu_count()} cores, load average at start {load0:.1f}, end "
          f"{os.getloadavg()[0]:.1f}; first sweep on the empty cache {t_first:.1f} s "
          "(compiles the kernel)")
    print()
    print("whole processes, best of runs: wall [s] / CPU [s]; ratio of the CPU times")
    print(f"{'layer':28s} {'process':38s} {'with':>13s} {'without':>13s} {'ratio':>8s}")
    best: dict[str, tuple[float, str]] = {}
    for layer, what, (w1, c1), (w0, c0) in rows:
        print(f"{layer:28s} {what:38s} {w1:5.2f} / {c1:5.2f} {w0:5.2f} / {c0:5.2f} "
              f"{c0 / c1:7.2f}x")
        if layer not in best or c0 / c1 > best[layer][0]:
            best[layer] = (c0 / c1, what)
    print("each layer where it saves most (it pays above 1.05x, the noise of these runs):")
    for layer, (ratio, what) in best.items():
        print(f"  {layer:28s} {ratio:6.2f}x  {what}: {'pays' if ratio > 1.05 else 'does not pay'}")
    print()
    print("building a model in a fresh process, best of runs [ms]:")
    for m, (t1, t0) in builds.items():
        print(f"  {'equations (disk)':26s} build_model({m!r}): {t1 * 1e3:6.0f} with, "
              f"{t0 * 1e3:6.0f} without ({t0 / t1:.2f}x)")
    print()
    print("within one process, best of calls [ms]")
    print(f"{'layer':32s} {'call':40s} {'with':>9s} {'without':>9s} {'ratio':>9s}")
    for layer, what, t1, t0 in memory:
        print(f"{layer:32s} {what:40s} {t1 * 1e3:9.2f} {t0 * 1e3:9.1f} {t0 / t1:8.1f}x")
    print()
    print("removed layers:")
    print(f"  parsed parameter sets in memory: load_vehicle('textbook') takes "
          f"{t_vehicle * 1e3:.1f} ms; a command loads its set once or twice, and the "
          f"simulate process above takes {rows[1][2][0]:.2f} s")
    print("  model matrices on disk: the matrices of a sweep are the constants of a generated "
          "module for arrays, recorded with the other generated sources (the 'generated sources' "
          "row)")


if __name__ == "__main__":
    main()
