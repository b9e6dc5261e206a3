"""Benchmark: whole ``drivetrain`` processes, as a user at a terminal feels them.

Each row runs one command line in a new process and takes the median wall time of
``--repeat`` runs. The baseline, measured in the same run, is ``python -c "import
numpy"``: the least any numeric Python command costs on this machine, so the ratio
says how many of those start-ups a command is worth.

Rows (targets from the numeric-pipeline plan, in seconds on the machine it was written
on, where ``import numpy`` took 0.121 s; a row is "ok" when it is within as many
start-ups here, so a slow day does not fail a row nor a fast one pass it):

* warm caches: ``simulate --out f.csv`` (<= 1.0), the same with ``--plot f.png``
  (<= 1.5), ``modes``, ``steady --v0 5`` and ``equations`` (<= 1.0 each), and a model
  with a non-linear element, ``simulate --lash driveshaft=0.05 --out f.csv``, one with
  the anti-jerk controller and a launch (<= 1.0 each);
* a new machine: the main job, ``simulate --out f.csv --plot f.png``, with an empty
  cache directory (<= 5.0), and the first ``sweep`` of 16 variants (<= 15.0);
* the model plan's worth: warm ``simulate --out f.csv`` with the plan removed before
  each run (the derived equations and generated sources still cached);
* a new value: warm ``simulate --out f.csv --set clutch.stiffness=V`` with a value V
  no run used before (the plan is kept per model structure, so it serves), and
  ``simulate --lash driveshaft=B --out f.csv`` with a lash width B no run used before.
* sweeps: the sweep of 16 variants again (warm), and with ``--set
  driveshaft.stiffness=V``, a base value no run used before (the sweep plan is kept
  per model structure as well, so it serves: the two rows should be alike).

"Warm" means the same command ran once before with the same cache directory. The
cache directory is a fresh temporary folder of this run (``DRIVETRAIN_CACHE_DIR``),
so the user's own cache is neither used nor touched. The commands run with Python's
bytecode cache on, as an installed package runs, also where the shell sets
``PYTHONDONTWRITEBYTECODE`` (which would add the compilation of every imported
module to every row, about 0.3-0.6 s here). With ``--imports`` the script
also prints, for each warm row, whether sympy or pandas was imported (from
``python -X importtime``).

Run with ``python benchmarks/bench_cli.py [--repeat 3] [--skip-cold] [--imports]``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PY = sys.executable

# name, arguments after ``drivetrain``, target [s]
WARM = [
    ("simulate --out f.csv", ["simulate", "--out", "f.csv"], 1.0),
    ("simulate --out f.csv --plot f.png", ["simulate", "--out", "f.csv", "--plot", "f.png"], 1.5),
    ("modes", ["modes"], 1.0),
    ("steady --v0 5", ["steady", "--v0", "5"], 1.0),
    ("equations", ["equations"], 1.0),
    ("simulate --lash driveshaft=0.05 --out f.csv",
     ["simulate", "--lash", "driveshaft=0.05", "--out", "f.csv"], 1.0),
    ("simulate --antijerk-gain 1 --antijerk-tau 0.05 --out f.csv",
     ["simulate", "--antijerk-gain", "1", "--antijerk-tau", "0.05", "--out", "f.csv"], 1.0),
    ("simulate --maneuver launch --v0 0 --out f.csv",
     ["simulate", "--maneuver", "launch", "--v0", "0", "--out", "f.csv"], 1.0),
]
COLD = [
    ("main job, empty cache", ["simulate", "--out", "f.csv", "--plot", "f.png"], 5.0),
    (
        "first sweep (16 variants), empty cache",
        ["sweep", "--vary", "clutch.stiffness=300:900:4", "--vary",
         "driveshaft.damping=100:400:4", "--out", "s.parquet"],
        15.0,
    ),
]
HEAVY = ("sympy", "pandas")


def drivetrain(args: list[str]) -> list[str]:
    """The command line of ``drivetrain ARGS`` with this interpreter."""
    return [PY, "-m", "drivetrain.cli.main", *args]


def wall(cmd: list[str], cwd: Path, env: dict[str, str]) -> float:
    """Wall time [s] of one process; a failing command stops the benchmark."""
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed with {proc.returncode}:\n{proc.stderr}")
    return elapsed


def median_wall(cmd, cwd, env, repeat: int) -> float:
    return statistics.median(wall(cmd, cwd, env) for _ in range(repeat))


def heavy_imports(args: list[str], cwd: Path, env: dict[str, str]) -> list[str]:
    """Which of :data:`HEAVY` a command imports (from ``-X importtime``)."""
    proc = subprocess.run([PY, "-X", "importtime", "-m", "drivetrain.cli.main", *args],
                          cwd=cwd, env=env, capture_output=True, text=True)
    seen = {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines()}
    return [name for name in HEAVY if name in seen]


#: ``python -c "import numpy"`` [s] on the machine the targets were set on. The
#: speed of a shared machine varies by a factor of two and more from day to day, so a
#: target is judged as this many start-ups: target / TARGET_BASELINE x the baseline
#: measured in the same run (the column "target here").
TARGET_BASELINE = 0.121


def verdict(ratio: float, target: float) -> str:
    """"ok" when `ratio` (time / baseline) is within the target's own ratio."""
    return "ok" if ratio <= target / TARGET_BASELINE else "MISSED"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per warm row (median)")
    parser.add_argument("--skip-cold", action="store_true", help="only the warm rows")
    parser.add_argument("--imports", action="store_true", help="report sympy/pandas imports")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="drivetrain-bench-cli-") as tmp:
        work = Path(tmp)
        env = dict(os.environ, DRIVETRAIN_CACHE_DIR=str(work / "cache"), MPLBACKEND="Agg")
        # as an installed package runs: Python keeps each module's compiled bytecode
        # (a shell with PYTHONDONTWRITEBYTECODE set compiles every module on every run)
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        base = median_wall([PY, "-c", "import numpy"], work, env, max(args.repeat, 5))
        rows = []
        if not args.skip_cold:
            for i, (name, cmd, target) in enumerate(COLD):
                cold_env = dict(env, DRIVETRAIN_CACHE_DIR=str(work / f"cold{i}"))
                rows.append((name, wall(drivetrain(cmd), work, cold_env), target, None))
        for name, cmd, target in WARM:
            wall(drivetrain(cmd), work, env)  # fill the cache
            t = median_wall(drivetrain(cmd), work, env, args.repeat)
            imports = heavy_imports(cmd, work, env) if args.imports else None
            rows.append((name, t, target, imports))
        # what the model plan saves: the same command with every other cache entry
        # (derived equations, generated sources) but without the plan
        cmd = WARM[0][1]
        times = []
        for _ in range(args.repeat):
            shutil.rmtree(work / "cache" / "plans", ignore_errors=True)
            times.append(wall(drivetrain(cmd), work, env))
        rows.append((f"{WARM[0][0]}, no model plan", statistics.median(times), None, None))
        # a value no earlier run used: the same structure, another parameter vector
        times = [wall(drivetrain([*cmd, "--set", f"clutch.stiffness={610 + 10 * i}"]), work, env)
                 for i in range(args.repeat)]
        rows.append((f"{WARM[0][0]}, new --set value", statistics.median(times), 1.0, None))
        # the same for a non-linear model: a lash width no earlier run used
        times = [wall(drivetrain(["simulate", "--lash", f"driveshaft={0.061 + 0.001 * i}",
                                  "--out", "f.csv"]), work, env) for i in range(args.repeat)]
        rows.append(("simulate --lash driveshaft=B --out f.csv, new B", statistics.median(times),
                     1.0, None))
        # the sweep of the cold rows again (its kernel compiled there), and with a base
        # value no earlier run used
        sweep = COLD[1][1]
        sweep_env = env if args.skip_cold else dict(env, DRIVETRAIN_CACHE_DIR=str(work / "cold1"))
        wall(drivetrain(sweep), work, sweep_env)  # with --skip-cold: compiles the kernel
        rows.append(("sweep (16 variants), warm", median_wall(drivetrain(sweep), work, sweep_env,
                                                              args.repeat), None, None))
        times = [wall(drivetrain([*sweep, "--set", f"driveshaft.stiffness={9100 + 10 * i}"]),
                      work, sweep_env) for i in range(args.repeat)]
        rows.append(("sweep, new --set base value", statistics.median(times), None, None))

    print(f"CLI benchmark: whole processes, {os.cpu_count()} cores, median of {args.repeat}")
    print(f"baseline: python -c 'import numpy' {base:.3f} s")
    print()
    print(f"targets: seconds where import numpy takes {TARGET_BASELINE} s, and as many "
          f"start-ups here ({base / TARGET_BASELINE:.2f} x those seconds)")
    print()
    print(f"{'command':62s} {'time':>8s} {'x baseline':>11s} {'target':>8s} "
          f"{'target here':>12s}")
    for name, t, target, imports in rows:
        extra = "" if imports is None else f"  imports: {', '.join(imports) or 'neither'}"
        goal = "" if target is None else (
            f"{target:7.1f}s {target * base / TARGET_BASELINE:11.2f}s  "
            f"{verdict(t / base, target)}")
        print(f"{name:62s} {t:7.2f}s {t / base:10.1f}x {goal}{extra}")


if __name__ == "__main__":
    main()
