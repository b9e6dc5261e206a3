"""Run a parameter sweep in-process (numba threads) or on a Dask cluster."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence

import numpy as np

from drivetrain.errors import ParameterError
from drivetrain.memory import check_memory
from drivetrain.simulation.solvers import solver_of
from drivetrain.sweep.designs import Design
from drivetrain.sweep.kernel import (
    SweepKernel,
    SweepSettings,
    SweepSpec,
    check_varied,
    kernel_from_plan,
    output_columns,
    sweep_kernel,
)
from drivetrain.sweep.regimes import RegimeSweepSpec, structure_representatives
from drivetrain.sweep.results import SweepResult

__all__ = ["run_sweep", "CHUNK_PER_THREAD", "CLUSTER_CHUNK"]

#: Default variants per chunk in-process, per numba thread (progress is per chunk).
CHUNK_PER_THREAD = 1024
#: Default variants per Dask task.
CLUSTER_CHUNK = 2000


def _target(model, vehicle, gear, overrides):
    """A SweepKernel (given, or from a stored plan) or the DrivelineModel to build one of.

    A model name whose plan an earlier process stored gives its kernel without
    importing sympy or building the model; otherwise the model is built. A model with
    regimes gives the spec its variants are built from
    (:class:`~drivetrain.sweep.regimes.RegimeSweepSpec`).
    """
    if isinstance(model, str):
        vehicle = vehicle or "textbook"
        gear = 1 if gear is None else gear
        kernel = kernel_from_plan(model, vehicle, gear, overrides)
        if kernel is not None:
            return kernel
        from drivetrain.models import build_model

        return build_model(model, vehicle, gear, overrides)
    target = model
    if not isinstance(model, SweepKernel):
        from drivetrain.models import DrivelineModel

        if not isinstance(model, DrivelineModel):
            raise ParameterError(
                f"model = {model!r} must be a model name, a DrivelineModel or a SweepKernel"
            )
        if model.regimes is not None:
            target = RegimeSweepSpec.of(model)
    if vehicle is not None or gear is not None or overrides:
        raise ParameterError(
            "give vehicle, gear and overrides when the model is a name; a built model "
            "already has them"
        )
    return target


def _keep(keep_histories, n: int) -> np.ndarray:
    if keep_histories is None or keep_histories is False:
        return np.empty(0, dtype=np.int64)
    if isinstance(keep_histories, bool):
        raise ParameterError("keep_histories = True: give a count K or a list of indices")
    if isinstance(keep_histories, int | np.integer):
        if keep_histories < 0:
            raise ParameterError(f"keep_histories = {keep_histories} must be >= 0")
        return np.arange(min(int(keep_histories), n), dtype=np.int64)
    idx = np.asarray(list(keep_histories))
    if idx.size and (idx.dtype.kind not in "iu" or idx.min() < 0 or idx.max() >= n):
        raise ParameterError(
            f"keep_histories must be variant indices from 0 to {n - 1}; got {list(idx)}"
        )
    return np.unique(idx.astype(np.int64))


def _chunks(n: int, size: int):
    return [(a, min(a + size, n)) for a in range(0, n, size)]


def _progress(show, total: int, desc: str):
    """A tqdm bar on a terminal for runs longer than a second, else a no-op counter."""
    if show is None:
        show = sys.stderr.isatty()
    if not show:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, unit="variant", desc=desc, delay=1.0, file=sys.stderr,
                leave=False, dynamic_ncols=True)


def _n_signals(target) -> int:
    """States and outputs of a time history of the kernel or model."""
    if isinstance(target, RegimeSweepSpec):
        return target.n_signals
    if isinstance(target, SweepKernel):
        return len(target.state_names) + len(target.system.output_names)
    return len(target.states) + len(target.outputs) + 1  # and the engine torque


def _threads(num_threads):
    if num_threads is None:
        import numba

        return numba.get_num_threads()
    if isinstance(num_threads, bool) or not isinstance(num_threads, int | np.integer):
        raise ParameterError(f"num_threads = {num_threads!r} must be an integer >= 1")
    return int(num_threads)


def run_sweep(
    design: Design,
    model="clutch-driveshaft",
    *,
    vehicle=None,
    gear: int | None = None,
    overrides: dict | None = None,
    maneuver=None,
    v0: float = 5.0,
    t_end: float = 5.0,
    dt: float = 1e-3,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    solver="dopri5",
    max_steps: int = 200_000,
    keep_histories: int | Sequence[int] = 0,
    scheduler=None,
    chunk_size: int | None = None,
    num_threads: int | None = None,
    progress: bool | None = None,
    notify: Callable[[str], None] | None = None,
) -> SweepResult:
    """Modes and manoeuvre response of every variant of a design.

    Parameters
    ----------
    design : Design
        Variants (:func:`drivetrain.sweep.grid_design`, ``latin_hypercube``, ...).
    model : str, DrivelineModel or SweepKernel
        A model name (built with `vehicle`, `gear`, `overrides`, or read from the
        plan an earlier sweep of the same model stored), a built model, or a kernel
        (:func:`drivetrain.sweep.kernel.sweep_kernel`, ``kernel_from_plan``).
    vehicle : str or VehicleParameters, optional
        Parameter set name or TOML file (default ``"textbook"``).
    gear : int, optional
        Selected gear (default 1).
    overrides : dict, optional
        Fixed parameter changes applied to every variant (dotted name -> value).
    maneuver : Maneuver, optional
        Default :class:`drivetrain.simulation.TipIn` (100 % at 1 s).
    v0 : float
        Initial vehicle speed [m/s]; each variant starts from its own steady state.
    t_end, dt : float
        End time and output interval [s]; the figures are taken on this grid.
    rtol, atol : float
        Integrator tolerances.
    solver : Solver or str
        A compiled solver (:mod:`drivetrain.simulation.solvers`): ``Dopri5()``
        (default), ``Rosenbrock()`` or ``Auto()``, or its name ``"dopri5"``,
        ``"rosenbrock"`` or ``"auto"``.
    max_steps : int
        Step limit per variant (a variant that reaches it gets status 1 and NaN figures).
    keep_histories : int or sequence of int
        Full time histories of the first K variants, or of the listed indices.
    scheduler : str or distributed.Client, optional
        Dask scheduler address (``tcp://host:8786``) or client: run the chunks on
        that cluster.  Default: in this process, on all cores.
    chunk_size : int, optional
        Variants per chunk (progress is reported per chunk); default 1024 per numba
        thread in-process, 2000 per task on a cluster.
    num_threads : int, optional
        numba threads: in-process default all; on a cluster per task, default 1.
    progress : bool, optional
        Progress bar on stderr for runs longer than a second; default only on a
        terminal.  False never shows it.
    notify : callable, optional
        Called with one line of text before anything that takes long once only:
        numba compiling the batch kernel of a model structure for the first time
        (in-process runs; a cluster's workers compile their own).

    Returns
    -------
    SweepResult

    Raises
    ------
    ParameterError
        For a parameter the model cannot vary (checked before any computing), bad
        settings or indices.
    MemoryLimitError
        Before any computing, if the figure grid and the kept histories would not
        fit the memory limit of :mod:`drivetrain.memory` (checked on this machine,
        also for a cluster, whose workers build the same figure grid).
    SimulationError
        If the cluster cannot be reached or a chunk fails there.
    """
    if not isinstance(design, Design):
        raise ParameterError(f"design must be a Design (see drivetrain.sweep); got {design!r}")
    from drivetrain.simulation import TipIn

    t_start = time.perf_counter()
    target = _target(model, vehicle, gear, overrides)
    regimes = isinstance(target, RegimeSweepSpec)
    maneuver = maneuver if maneuver is not None else TipIn()
    settings = SweepSettings(
        # a launch needs a slipping clutch: a model with regimes runs it (simulate)
        maneuver=maneuver if regimes else _linear_maneuver(maneuver),
        v0=v0,
        t_end=t_end,
        dt=dt,
        rtol=rtol,
        atol=atol,
        method=solver_of(solver, compiled_only=True).name,
        max_steps=max_steps,
    )
    n = design.n_variants
    keep = _keep(keep_histories, n)
    nbytes, what = settings.memory_estimate(len(keep), _n_signals(target))
    check_memory(nbytes, what)
    names = design.names
    distributed = scheduler is not None
    threads = 1 if (distributed and num_threads is None) else _threads(num_threads)
    if chunk_size is None:
        chunk_size = CLUSTER_CHUNK if distributed else CHUNK_PER_THREAD * threads
    valid = isinstance(chunk_size, int | np.integer) and not isinstance(chunk_size, bool)
    if not valid or chunk_size < 1:
        raise ParameterError(f"chunk_size = {chunk_size!r} must be an integer >= 1")
    bounds = _chunks(n, int(chunk_size))
    parts = [(design.values[a:b], keep[(keep >= a) & (keep < b)] - a) for a, b in bounds]
    kernel = target if isinstance(target, SweepKernel) else None
    bar = _progress(progress, n, f"{target.name} sweep")
    try:
        if distributed:
            from drivetrain.sweep.distributed import run_chunks_on_cluster

            # Names the model cannot vary fail here, before the cluster sees them.
            if kernel is not None:
                kernel.check(names)
                spec = kernel.spec
            elif regimes:
                target.check(names)
                spec = target
            else:
                check_varied(target, names)
                spec = SweepSpec.of(target)
            results = run_chunks_on_cluster(
                scheduler,
                spec,
                names,
                parts,
                settings,
                worker_threads=threads,
                on_chunk=bar.update if bar is not None else None,
            )
        else:
            if regimes:
                evaluator = target
                evaluator.check(names)
                # one variant of each sign pattern: a value that makes another structure
                # (an explicit contact damping, a zero) may lie anywhere in the range
                rows = design.values[structure_representatives(design.values)]
                compiling = target.needs_compiling(settings.method, names, rows)
                what = "kernels of its clutch phases (10-20 s each"
            else:
                evaluator = kernel = kernel if kernel is not None else sweep_kernel(target)
                evaluator.check(names)
                compiling = kernel.system.needs_compiling(f"batch_{settings.method}")
                what = "batch kernel (10-20 s"
            if notify is not None and compiling:
                notify(
                    f"compiling the {settings.method} {what}) once for this model structure; "
                    "later sweeps of it load the machine code from the cache"
                )
            results = []
            for values, local_keep in parts:
                results.append(evaluator.evaluate(names, values, settings, local_keep, threads))
                if bar is not None:
                    bar.update(len(values))
    finally:
        if bar is not None:
            bar.close()
    about = kernel if kernel is not None else target
    return _assemble(about, design, settings, results, bounds, threads, scheduler, t_start)


def _assemble(mdl, design, settings, results, bounds, threads, scheduler, t_start):
    """The SweepResult of the chunk results; `mdl` is the kernel, the model or the spec of
    a model with regimes (whose chunks hold their kept variants' results)."""
    from drivetrain.engine import EngineTorqueMap
    from drivetrain.simulation import TimeResult
    from drivetrain.simulation.excursions import map_excursions

    signals = {c: s for c, s in output_columns(mdl) if c in results[0]}
    outputs = {name: np.concatenate([r[name] for r in results]) for name in signals}
    status = np.concatenate([r["status"] for r in results])
    n_steps = np.concatenate([r["n_steps"] for r in results])
    # the whole grid only for the time histories (a fine grid is large)
    t_out = settings.grid()[1] if any(r["histories"] for r in results) else None
    histories = {}
    all_signals = mdl.signals
    segments = settings.maneuver.segments(settings.t_end)
    speed_range = EngineTorqueMap.from_vehicle(mdl.vehicle).speed_range
    for (a, _), r in zip(bounds, results, strict=True):
        for i, run in r.get("results", ()):
            variant = a + i
            run.info["variant"] = variant
            run.info["parameters"] = _varied(design, variant)
            histories[variant] = run
        if not r["histories"]:
            continue
        names = r["output_names"]
        for i, X, Y in r["histories"]:
            variant = a + i
            varied = _varied(design, variant)
            histories[variant] = TimeResult(
                time=t_out.copy(),
                states=X.T.copy(),
                state_names=list(mdl.state_names),
                outputs={n: Y[:, k].copy() for k, n in enumerate(names)},
                signals={n: all_signals[n] for n in names},
                model=mdl.name,
                maneuver=settings.maneuver,
                event_time=settings.maneuver.event_time,
                map_excursions=map_excursions(
                    t_out, Y[:, list(names).index("engine_speed")], segments, speed_range
                ),
                info={
                    "variant": variant,
                    "parameters": varied,
                    "method": settings.method,
                    "rtol": settings.rtol,
                    "atol": settings.atol,
                    "v0": settings.v0,
                    "solver": solver_of(settings.method, compiled_only=True),
                },
                # the variant's own parameters: its metrics' rigid-body trend
                driveline=SweepSpec(mdl.name, mdl.vehicle.with_overrides(varied), mdl.gear),
            )
    m = settings.maneuver
    info = {
        "model": mdl.name,
        "vehicle": mdl.vehicle.name,
        "gear": mdl.gear,
        "maneuver": m.name,
        "maneuver_repr": repr(m),
        "event_time_s": m.event_time,
        "v0_m_s": settings.v0,
        "t_end_s": settings.t_end,
        "dt_s": settings.dt,
        "rtol": settings.rtol,
        "atol": settings.atol,
        "method": settings.method,
        "design": design.kind,
        "seed": design.seed,
        "varied": list(design.names),
        "n_variants": design.n_variants,
        "n_chunks": len(bounds),
        "threads": threads,
        "scheduler": (
            None if scheduler is None else scheduler if isinstance(scheduler, str) else "client"
        ),
        "elapsed_s": time.perf_counter() - t_start,
    }
    return SweepResult(
        design=design,
        outputs=outputs,
        signals=signals,
        status=status,
        n_steps=n_steps,
        histories=histories,
        info=info,
    )


def _varied(design, variant: int) -> dict[str, float]:
    """The varied parameters' values of one variant, by name."""
    return {n: float(design.values[variant, j]) for j, n in enumerate(design.names)}


def _linear_maneuver(maneuver):
    """Sweeps run the linear kernel: a standing start with clutch slip is not one."""
    if maneuver.needs_clutch_slip:
        raise ParameterError(
            f"the {maneuver.name} manoeuvre needs a slipping clutch and cannot be swept; "
            "sweep a tip-in, tip-out, pulse, ramp or table"
        )
    return maneuver
