"""Profile: where numba's compile time of the first sweep goes.

Runs the first sweep of ``bench_cli.py`` (16 variants of the clutch-driveshaft
tip-in) in this process with an empty cache directory, records numba's compiler
events (``numba.core.event``: ``numba:compile``, ``numba:run_pass``,
``numba:llvm_lock``) and charges the time between events to the innermost open
one, so each second is counted once.  It prints

* the totals: the whole command, the time inside numba's compiler, of which LLVM
  (optimisation and machine code, under numba's LLVM lock), and the number of
  compilations;
* the time by compiler stage (type inference, lowering, inlining, LLVM, ...);
* the time by compiled function, of which LLVM, with the number of its
  compilations (a function compiled more than once has several signatures; they
  are listed at the end).

A function that is inlined (``inline="always"``) is not compiled on its own; its
time is that of the caller it is inlined into.  The figures are wall times of one
run: on a shared machine repeat it and compare the shares rather than the seconds.

Run with ``python benchmarks/profile_compile.py [--top N]``.
"""

from __future__ import annotations

import argparse
import collections
import os
import sys
import tempfile
import time

SWEEP = ["sweep", "--vary", "clutch.stiffness=300:900:4", "--vary",
         "driveshaft.damping=100:400:4", "--out"]

# numba's compiler passes, by stage
STAGES = {
    "nopython_type_inference": "type inference",
    "native_lowering": "lowering",
    "inline_inlinables": "inlining",
    "inline_overloads": "inlining",
    "inline_closure_likes": "inlining",
    "translate_bytecode": "bytecode to IR",
}


def function_name(data: dict) -> str:
    """``module.qualname`` of the function an event is about (module's last part)."""
    if "dispatcher" in data:
        func = getattr(data["dispatcher"], "py_func", None)
        module = getattr(func, "__module__", "?")
        qualname = getattr(func, "__qualname__", "?")
    else:
        module, qualname = data.get("module", "?"), data.get("qualname", "?")
    module = module.rsplit(".", 1)[-1]
    if module.startswith("drivetrain_kernel_"):
        module = "kernel"  # the generated module of the model
    return f"{module}.{qualname}"


class Recorder:
    """Exclusive times of numba's compiler events."""

    def __init__(self):
        self.by_stage = collections.Counter()
        self.by_function = collections.Counter()
        self.llvm_by_function = collections.Counter()
        self.compilations = collections.Counter()
        self.stack: list[tuple[str, str, str]] = []
        self.last: float | None = None

    def _charge(self, now: float) -> None:
        if self.last is not None and self.stack:
            kind, function, stage = self.stack[-1]
            dt = now - self.last
            self.by_function[function] += dt
            if kind == "llvm":
                self.llvm_by_function[function] += dt
                self.by_stage["LLVM"] += dt
            else:
                self.by_stage[stage] += dt
        self.last = now

    def event(self, event, start: bool) -> None:
        self._charge(time.perf_counter())
        if not start:
            self.stack.pop()
            return
        if event.kind == "numba:llvm_lock":
            function = next((f for k, f, _ in reversed(self.stack) if k != "llvm"), "?")
            self.stack.append(("llvm", function, "LLVM"))
        elif event.kind == "numba:run_pass":
            name = event.data["name"].split(" [", 1)[0]  # "pass [function]"
            self.stack.append(("pass", function_name(event.data), STAGES.get(name, name)))
        else:
            function = function_name(event.data)
            self.compilations[function] += 1
            self.stack.append(("compile", function, "other"))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=25, help="functions listed")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="drivetrain-profile-") as tmp:
        os.environ["DRIVETRAIN_CACHE_DIR"] = os.path.join(tmp, "cache")
        from numba.core import event as ev

        recorder = Recorder()

        class Listener(ev.Listener):
            def on_start(self, event):
                recorder.event(event, True)

            def on_end(self, event):
                recorder.event(event, False)

        listener = Listener()
        for kind in ("numba:compile", "numba:run_pass", "numba:llvm_lock"):
            ev.register(kind, listener)
        from drivetrain.cli.main import main as drivetrain

        t0, c0 = time.perf_counter(), time.process_time()
        rc = drivetrain([*SWEEP, os.path.join(tmp, "s.parquet")])
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if rc:
            sys.exit(f"the sweep failed with {rc}")

    inside = sum(recorder.by_stage.values())
    print(f"first sweep (16 variants), empty cache: {wall:.2f} s wall, {cpu:.2f} s CPU, "
          f"load average {os.getloadavg()[0]:.1f}")
    print(f"inside numba's compiler: {inside:.2f} s, of which LLVM "
          f"{recorder.by_stage['LLVM']:.2f} s; {sum(recorder.compilations.values())} "
          "compilations\n")
    print("by stage                          s   share")
    for stage, t in recorder.by_stage.most_common():
        print(f"  {stage:28s} {t:7.2f}  {t / inside:6.1%}")
    print("\nby function                       s   share    LLVM  compilations")
    for function, t in recorder.by_function.most_common(args.top):
        print(f"  {function[:30]:30s} {t:6.2f}  {t / inside:6.1%}  "
              f"{recorder.llvm_by_function[function]:6.2f}  {recorder.compilations[function]}")
    several = {f: n for f, n in recorder.compilations.items() if n > 1}
    if several:
        print("\ncompiled more than once (one signature each):")
        for function, n in sorted(several.items()):
            print(f"  {function}: {n}")


if __name__ == "__main__":
    main()
