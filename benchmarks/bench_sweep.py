"""Benchmark: sweeps of the 5-state clutch-driveshaft driveline through the product paths.

The model is ``build_model("clutch-driveshaft")`` (Fig 6.23, Table 6.1 values of the
shipped ``textbook`` set); the manoeuvre is the tip-in of Example 6.5.3: steady at
5 m/s until 1 s, then full throttle on the engine map (MT formula of Fig 6.25);
5 s with output every 1 ms, rtol 1e-6, atol 1e-9.  Every ratio is against a
baseline measured in the same run:

* ``simulate(..., solver="LSODA")``: scipy ``solve_ivp`` LSODA with
  the model's generated plain-Python right-hand side, the reference path;
* the compiled single run (the sweep kernel on prepared vectors, and the whole
  ``simulate(..., solver="dopri5")`` front end);
* a batch of 10,000 variants (a 100 x 100 grid of clutch and driveshaft stiffness)
  with the per-variant figures only (``run_sweep``, and the kernel call alone on the
  sweep's grid from the event on), and for information on the whole 0-5 s grid and
  with all 13 model outputs at every 1 ms (in chunks of 100 variants written into
  one reused array; the full-output target's problem, the states' history, is
  ``bench_kernels.py``'s);
* the ``drivetrain sweep`` command for the same 10,000 variants in a fresh process,
  start-up included, against 10,000 LSODA runs estimated from the median of 50;
* a 1,000-point frequency response (``drivetrain.linear.frequency_response``, the
  batched linear solve) against a Python loop of ``numpy.linalg.solve``;
* compilation once per model structure, and a second process that starts from the
  sweep plan the first one stored (no sympy, no model building).

Run with ``python benchmarks/bench_sweep.py`` (``--quick`` for fewer variants and
repetitions).  The kernel cache is a fresh temporary folder, so the compile times
are those of a first start.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

MODEL = "clutch-driveshaft"
RTOL, ATOL = 1e-6, 1e-9
GRID = ["clutch.stiffness=300:700:{n}", "driveshaft.stiffness=7000:13000:{n}"]

TARGETS = {
    "single": 40.0,  # x faster than LSODA
    "batch_full": 7_000.0,  # variants/s
    "batch_summary": 15_000.0,  # variants/s
    "cli": 150.0,  # x faster than 10,000 LSODA runs
    "frequency": 1e-3,  # s
    "cached_start": 1.0,  # s
}


def best_time(fn, repeat: int) -> float:
    """Best wall time of one call [s]."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def median_time(fn, repeat: int) -> float:
    """Median wall time of one call [s]: an estimate per run that other load barely moves."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def verdict(ok: bool | None) -> str:
    """PASS/MISS against a target; "info" for a figure the targets do not cover."""
    if ok is None:
        return "info"
    return "PASS" if ok else "MISS"


def child() -> None:
    """A second process: the sweep kernel from its stored plan, run once.

    The path of a repeated ``drivetrain sweep``: the plan written by the first
    process gives the kernel without sympy or building the model.  Prints the time
    of each phase of the start-up as JSON.
    """
    laps = {}
    t0 = last = time.perf_counter()

    def lap(name):
        nonlocal last
        now = time.perf_counter()
        laps[name] = now - last
        last = now

    import numpy  # noqa: F401

    lap("import numpy")
    import numba  # noqa: F401

    lap("import numba")
    import drivetrain.cli.sweep_cmd  # noqa: F401
    from drivetrain.sweep import grid_design
    from drivetrain.sweep.kernel import SweepSettings, kernel_from_plan

    lap("import drivetrain (sweep command)")
    kernel = kernel_from_plan(MODEL)
    if kernel is None:
        raise SystemExit("no sweep plan stored by the first process")
    lap("kernel from the stored plan")
    settings = SweepSettings(rtol=RTOL, atol=ATOL)
    design = grid_design(["clutch.stiffness=500"])
    X0, P, _ = kernel.prepare(design.names, design.values, settings)
    lap("parameter matrix, steady state, A")
    t_breaks, _ = settings.grid()
    kernel.system.simulate_batch(X0, P, t_breaks, settings.figure_times(), rtol=RTOL,
                                 atol=ATOL, t_from=1.0)
    lap("first batch call (numba cache load)")
    import pyarrow.parquet  # noqa: F401

    lap("import pyarrow")
    print(json.dumps({"laps": laps, "total": time.perf_counter() - t0,
                      "sympy_imported": "sympy" in sys.modules,
                      "cache": kernel.system.cache_stats()}))


def cli_command() -> list[str]:
    script = Path(sys.executable).parent / "drivetrain"
    return [str(script)] if script.is_file() else [sys.executable, "-m", "drivetrain.cli.main"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer variants and repetitions")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child()
        return
    cache = tempfile.mkdtemp(prefix="drivetrain-bench-sweep-")
    try:
        run(args, cache)
    finally:
        shutil.rmtree(cache, ignore_errors=True)


def run(args, cache: str) -> None:
    """All measurements, with the kernel cache in the fresh folder `cache`."""
    side = 40 if args.quick else 100
    repeat = 3 if args.quick else 7
    n_lsoda = 10 if args.quick else 50
    os.environ["DRIVETRAIN_CACHE_DIR"] = cache
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    load0 = os.getloadavg()[0]

    import numba

    from drivetrain.linear import frequency_response
    from drivetrain.models import build_model
    from drivetrain.simulation import TipIn, simulate
    from drivetrain.sweep import grid_design, run_sweep
    from drivetrain.sweep.kernel import SweepSettings, sweep_kernel

    model = build_model(MODEL)
    settings = SweepSettings(rtol=RTOL, atol=ATOL)
    t_breaks, t_out = settings.grid()
    design = grid_design([g.format(n=side) for g in GRID])
    nv = len(design)

    # -- compilation: once per model structure -----------------------------------------
    t0 = time.perf_counter()
    kernel = sweep_kernel(model)
    t_generate = time.perf_counter() - t0
    X0, P, _ = kernel.prepare(design.names, design.values, settings)
    t0 = time.perf_counter()
    kernel.system.simulate_batch(X0[:2], P[:2], t_breaks, t_out, rtol=RTOL, atol=ATOL,
                                 t_from=1.0)
    t_compile_batch = time.perf_counter() - t0
    t0 = time.perf_counter()
    kernel.system.simulate(X0[0], P[0], t_breaks, t_out, rtol=RTOL, atol=ATOL)
    t_compile_single = time.perf_counter() - t0
    misses = sum(m for _, m in kernel.system.cache_stats().values())
    others = [
        build_model(MODEL, gear=2),
        build_model(MODEL, overrides={"clutch.stiffness": 800, "vehicle.mass": 1500}),
    ]
    shared = [sweep_kernel(m).system is kernel.system for m in others]
    for m in others:
        k = sweep_kernel(m)
        x0, p, _ = k.prepare(design.names, design.values[:1], settings)
        k.system.simulate_batch(x0, p, t_breaks, t_out, rtol=RTOL, atol=ATOL, t_from=1.0)
    misses_after = sum(m for _, m in kernel.system.cache_stats().values())

    # -- baseline: scipy LSODA with the generated plain-Python right-hand side ----------
    tip_in = TipIn()

    def lsoda():
        return simulate(model, tip_in, solver="LSODA", rtol=RTOL, atol=ATOL)

    ref = lsoda()
    t_lsoda_best = best_time(lsoda, 3)
    t_lsoda_median = median_time(lsoda, n_lsoda)

    # -- single compiled run (the baseline's variant) -----------------------------------------
    k_c = model.vehicle.get("clutch.stiffness")
    X0d, Pd, _ = kernel.prepare(("clutch.stiffness",), np.array([[k_c]]), settings)

    def kernel_single():
        return kernel.system.simulate(X0d[0], Pd[0], t_breaks, t_out, rtol=RTOL, atol=ATOL)

    def front_end():
        return simulate(model, tip_in, solver="dopri5", rtol=RTOL, atol=ATOL)

    _, _, Y = kernel_single()
    ia = kernel.system.output_names.index("vehicle_acceleration")
    a_ref = ref.outputs["vehicle_acceleration"]
    deviation = np.max(np.abs(Y[:, ia] - a_ref)) / np.max(np.abs(a_ref))
    front_end()
    t_single = best_time(kernel_single, repeat * 10)
    t_front = best_time(front_end, repeat * 3)

    # -- batches ------------------------------------------------------------------------
    threads = numba.get_num_threads()
    chunk = 100  # full histories per call: 52 MB of output, written into one reused array

    def batch_full():
        # A sweep in chunks with full histories writes each chunk into one reused
        # (chunk, nt, nout) array (the ``out`` argument), allocated here once.
        buffer = np.empty((chunk, t_out.size, kernel.system.n_outputs))
        for a in range(0, nv, chunk):
            n = min(chunk, nv - a)
            kernel.system.simulate_batch(X0[a:a + n], P[a:a + n], t_breaks, t_out,
                                         rtol=RTOL, atol=ATOL, full=True,
                                         out=buffer[:n] if n < chunk else buffer)

    # The sweep takes its figures on the grid from the event on (SweepSettings.figure_times).
    t_fig = settings.figure_times()

    def batch_kernel_summary():
        return kernel.system.simulate_batch(X0, P, t_breaks, t_fig, rtol=RTOL, atol=ATOL,
                                            t_from=1.0)

    def batch_kernel_summary_whole_grid():
        return kernel.system.simulate_batch(X0, P, t_breaks, t_out, rtol=RTOL, atol=ATOL,
                                            t_from=1.0)

    def sweep_summary():
        return run_sweep(design, model, rtol=RTOL, atol=ATOL, progress=False)

    def touch_outputs():
        # what the full-output call costs before integrating: a fresh (chunk, nt, nout)
        # array per call, written once (page faults of newly mapped memory)
        for _ in range(0, nv, chunk):
            np.empty((chunk, t_out.size, kernel.system.n_outputs)).fill(0.0)

    t_full = best_time(batch_full, 1 if args.quick else 2)
    t_touch = best_time(touch_outputs, 2)
    t_kernel_summary = best_time(batch_kernel_summary, 2 if args.quick else 3)
    t_kernel_whole = best_time(batch_kernel_summary_whole_grid, 2 if args.quick else 3)
    n1 = min(nv, 2000)
    t_one_thread = best_time(lambda: kernel.system.simulate_batch(
        X0[:n1], P[:n1], t_breaks, t_fig, rtol=RTOL, atol=ATOL, t_from=1.0, num_threads=1), 2)
    t_sweep = best_time(sweep_summary, 2 if args.quick else 3)
    result = sweep_summary()
    failed = result.n_failed

    # -- the drivetrain sweep command, start-up included -------------------------------------
    out = Path(cache) / "sweep.parquet"
    cmd = cli_command() + ["sweep", "--model", MODEL, "--quiet", "--out", str(out),
                           "--rtol", str(RTOL), "--atol", str(ATOL)]
    for g in GRID:
        cmd += ["--vary", g.format(n=side)]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, capture_output=True)
    t_cli = time.perf_counter() - t0
    tiny = cli_command() + ["sweep", "--quiet", "--out", str(out), "--vary",
                            "clutch.stiffness=500"]
    t_cli_tiny = best_time(lambda: subprocess.run(tiny, check=True, env=env,
                                                  capture_output=True), 2)
    t_import = best_time(lambda: subprocess.run(
        [sys.executable, "-c", "import drivetrain.cli.sweep_cmd, drivetrain.sweep.run"],
        check=True, env=env, capture_output=True), 2)
    t_python = best_time(lambda: subprocess.run([sys.executable, "-c", "pass"], check=True,
                                                env=env, capture_output=True), 3)

    # -- frequency response -------------------------------------------------------------------
    ss = model.state_space()
    omega = 2 * np.pi * np.logspace(-2, 3, 1000)

    def loop():
        n = ss.A.shape[0]
        H = np.empty((omega.size, ss.C.shape[0], ss.B.shape[1]), dtype=complex)
        for k, w in enumerate(omega):
            H[k] = ss.C @ np.linalg.solve(1j * w * np.eye(n) - ss.A, ss.B) + ss.D
        return H

    H_ref = loop()
    H = frequency_response(ss, omega, method="solve").response
    fr_error = np.max(np.abs(H - H_ref) / np.abs(H_ref))
    t_fr_solve = best_time(lambda: frequency_response(ss, omega, method="solve"), repeat * 20)
    t_fr_auto = best_time(lambda: frequency_response(ss, omega), repeat * 20)
    t_fr_loop = best_time(loop, repeat)

    # -- second process, kernel from the disk cache ----------------------------------------------
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, os.path.abspath(__file__), "--child"], check=True,
                          env=env, capture_output=True, text=True)
    t_child = time.perf_counter() - t0
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    hits = sum(h for h, _ in info["cache"].values())
    child_misses = sum(m for _, m in info["cache"].values())
    laps = info["laps"]
    t_cached = sum(v for k, v in laps.items() if k.startswith(("kernel", "first", "param")))

    # -- report ------------------------------------------------------------------------------------
    lsoda_total = nv * t_lsoda_median
    print(f"Sweep benchmark: {MODEL} (5 states), tip-in at 1 s, 5 s at 1 ms output, "
          f"rtol {RTOL:g}, atol {ATOL:g}")
    print(f"machine: {os.cpu_count()} cores, numba threads {threads}, load average at start "
          f"{load0:.1f}, end {os.getloadavg()[0]:.1f}")
    print()
    print("baseline: simulate(solver='LSODA'), solve_ivp with the generated "
          f"right-hand side: best {t_lsoda_best * 1e3:.1f} ms, median of {n_lsoda} "
          f"{t_lsoda_median * 1e3:.1f} ms")
    print()
    rows = []
    r = t_lsoda_best / t_single
    rows.append(("single run, compiled kernel", f"{t_single * 1e3:.3f} ms",
                 f"{r:.0f}x LSODA", f">= {TARGETS['single']:.0f}x", r >= TARGETS["single"]))
    r = t_lsoda_best / t_front
    rows.append(("single run, simulate(solver='dopri5')", f"{t_front * 1e3:.3f} ms",
                 f"{r:.0f}x LSODA", f">= {TARGETS['single']:.0f}x", r >= TARGETS["single"]))
    rate = nv / t_full
    # All 13 outputs of the model at every grid point, the engine map among them;
    # the target's problem (the states' history) is bench_kernels.py's.
    rows.append((f"batch {nv}, all 13 outputs at 1 ms ({chunk}/call)", f"{t_full:.2f} s",
                 f"{rate:,.0f} /s", "", None))
    rate = nv / t_sweep
    rows.append((f"batch {nv}, figures only: run_sweep", f"{t_sweep:.2f} s",
                 f"{rate:,.0f} /s", f">= {TARGETS['batch_summary']:,.0f} /s",
                 rate >= TARGETS["batch_summary"]))
    rate = nv / t_kernel_summary
    rows.append((f"batch {nv}, figures only: kernel call", f"{t_kernel_summary:.2f} s",
                 f"{rate:,.0f} /s", f">= {TARGETS['batch_summary']:,.0f} /s",
                 rate >= TARGETS["batch_summary"]))
    rate = nv / t_kernel_whole
    # The same figures also over the steady second before the event (what sweeps
    # did before SweepSettings.figure_times).
    rows.append((f"batch {nv}, figures only: whole 0-5 s grid", f"{t_kernel_whole:.2f} s",
                 f"{rate:,.0f} /s", "", None))
    r = lsoda_total / t_cli
    rows.append((f"drivetrain sweep, {nv} variants, process", f"{t_cli:.2f} s",
                 f"{r:.0f}x LSODA", f">= {TARGETS['cli']:.0f}x", r >= TARGETS["cli"]))
    rows.append(("frequency response 1000 points (solve)", f"{t_fr_solve * 1e3:.3f} ms",
                 f"{t_fr_loop / t_fr_solve:.0f}x loop", "< 1 ms",
                 t_fr_solve < TARGETS["frequency"]))
    rows.append(("frequency response 1000 points (auto)", f"{t_fr_auto * 1e3:.3f} ms",
                 f"{t_fr_loop / t_fr_auto:.0f}x loop", "< 1 ms",
                 t_fr_auto < TARGETS["frequency"]))
    rows.append(("cached start: kernel load + first run", f"{t_cached:.2f} s", "", "< 1 s",
                 t_cached < TARGETS["cached_start"]))
    rows.append(("cached start: whole second process", f"{t_child:.2f} s", "", "< 1 s",
                 t_child < TARGETS["cached_start"]))
    print(f"{'figure':46s} {'time':>11s} {'ratio/rate':>15s}  {'target':>15s}")
    for name, t, ratio, target, ok in rows:
        print(f"{name:46s} {t:>11s} {ratio:>15s}  {target:>15s}  {verdict(ok)}")
    print()
    print(f"compiled vs LSODA vehicle acceleration: max deviation {deviation:.1e} of the peak; "
          f"failed variants in the sweep: {failed}")
    print(f"full output: {kernel.system.n_outputs} outputs x {t_out.size} times = "
          f"{t_out.size * kernel.system.n_outputs * 8 / 1e3:.0f} kB per variant; a new array "
          f"per call would add {t_touch:.2f} s (allocating and first writing them)")
    print(f"figures only, kernel on 1 thread: {n1 / t_one_thread:,.0f} variants/s "
          f"({threads} threads: {nv / t_kernel_summary:,.0f}/s)")
    lsoda_units = [
        ("single run", t_lsoda_best / t_single, TARGETS["single"]),
        ("batch, all 13 outputs at 1 ms", nv / t_full * t_lsoda_best,
         TARGETS["batch_full"] * 0.010),
        ("batch, figures only (run_sweep)", nv / t_sweep * t_lsoda_best,
         TARGETS["batch_summary"] * 0.010),
    ]
    print("speed-up over serial LSODA runs of this machine, against the targets in the same "
          "unit (rates x the issue's anchor of LSODA = 10 ms):")
    for name, value, target in lsoda_units:
        print(f"  {name:34s} {value:6.0f}x  target {target:4.0f}x  {verdict(value >= target)}")
    print(f"10,000 LSODA runs estimated at {lsoda_total:.0f} s ({nv} x median)"
          if nv == 10_000 else f"{nv} LSODA runs estimated at {lsoda_total:.0f} s")
    print(f"drivetrain sweep process: python start {t_python:.2f} s, imports {t_import:.2f} s, "
          f"whole run of a 1-variant sweep {t_cli_tiny:.2f} s, so about "
          f"{t_cli - t_cli_tiny:.2f} s of the {t_cli:.2f} s are the {nv - 1} further variants")
    print(f"compilation (fresh cache): code generation {t_generate:.2f} s, batch kernel "
          f"{t_compile_batch:.2f} s, then a single run (a batch of one: nothing "
          f"more to compile) {t_compile_single:.2f} s; "
          f"numba cache misses {misses}")
    print(f"same structure, other gear and values: kernel shared {all(shared)}, "
          f"new compilations {misses_after - misses}")
    print(f"second process, kernel from the stored sweep plan ({t_child:.2f} s wall; sympy "
          f"imported: {info['sympy_imported']}; numba cache hits {hits}, misses "
          f"{child_misses}):")
    for name, t in laps.items():
        print(f"  {name:42s} {t:6.2f} s")
    print(f"frequency response: Python loop {t_fr_loop * 1e3:.2f} ms; max relative deviation "
          f"{fr_error:.1e}")


if __name__ == "__main__":
    main()
