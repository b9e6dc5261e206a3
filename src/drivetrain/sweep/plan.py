"""The sweep plan: the numeric data of a sweep kernel, stored so that a later process starts fast.

Building a sweep kernel the first time imports sympy, builds the model's bond graph
and prints its expressions (about half a second of every sweep process).  What the
kernel then uses is plain data: parameter columns and values, the bindings of the
dotted names, the source of the lambdified matrix entries, and the source of the
generated kernel module with its state, parameter and output names.  The first
process stores that data as a :class:`SweepPlan` in the kernel cache directory; a
later process with the same model, vehicle, gear and code reads it back and starts
without sympy.

The key of a plan is a hash of everything that determines it: the model name, the
complete parameter set, the gear, the monitored outputs, the source of the
``drivetrain`` package and the versions of Python, numpy, sympy and numba.  A
missing, unreadable or stale plan is simply not used (the kernel is built from the
model instead).
"""

from __future__ import annotations

import hashlib
import pickle
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drivetrain.models.numeric import BatchNumerics, MatrixEntries
from drivetrain.signals import Signal

__all__ = [
    "MAX_PLANS",
    "PLAN_FORMAT",
    "SweepPlan",
    "load_plan",
    "plan_key",
    "plan_path",
    "store_plan",
]

#: Version of the stored layout; a new one never reads old plans.
PLAN_FORMAT = "1"


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep kernel needs of its model, as plain data (no sympy objects).

    Attributes
    ----------
    model : str
        Model name.
    gear : int
        Selected gear.
    state_names : tuple of str
        States in order.
    outputs : tuple of str
        The model's outputs.
    signals : dict of str to Signal
        What every output of the compiled system is (unit, display convention).
    monitors : tuple of str
        Outputs with summary figures in the kernel.
    columns : tuple of str
        Parameter columns of the model (the first ``len(columns)`` kernel parameters).
    base : tuple of float
        Value of each column for the model's parameter set [SI].
    sources : dict of str to tuple of (int, float)
        Dotted parameter name -> (column, scale) pairs it writes.
    matrices : tuple
        ``MatrixEntries.data()`` of A, B and d(vehicle speed)/dx.
    segment_parameters : tuple of str
        Per-segment kernel parameters after the columns
        (:data:`drivetrain.simulation.compiled.SEGMENT_PARAMETERS`).
    kernel_source : str
        Source of the generated kernel module (numba keeps its machine code next
        to the module's file in the kernel cache).
    system_names : tuple of tuple of str
        State, parameter, output and monitor names of the compiled system.
    """

    model: str
    gear: int
    state_names: tuple[str, ...]
    outputs: tuple[str, ...]
    signals: dict[str, Signal]
    monitors: tuple[str, ...]
    columns: tuple[str, ...]
    base: tuple[float, ...]
    sources: dict[str, tuple[tuple[int, float], ...]]
    matrices: tuple
    segment_parameters: tuple[str, ...]
    kernel_source: str
    system_names: tuple[tuple[str, ...], ...]

    @classmethod
    def of(cls, model, batch, system, monitors) -> SweepPlan:
        """The plan of a built model, its ``BatchModel`` and its compiled sweep system."""
        from drivetrain.simulation.compiled import SEGMENT_PARAMETERS

        numerics = batch.numerics
        return cls(
            model=model.name,
            gear=model.gear,
            state_names=tuple(model.state_names),
            outputs=tuple(model.outputs),
            signals={n: model.signals[n] for n in system.output_names},
            monitors=tuple(monitors),
            columns=numerics.columns,
            base=tuple(float(v) for v in numerics.base),
            sources=dict(numerics.sources),
            matrices=numerics.matrices.data(),
            segment_parameters=tuple(SEGMENT_PARAMETERS),
            kernel_source=system.source,
            system_names=(
                tuple(system.state_names),
                tuple(system.param_names),
                tuple(system.output_names),
                tuple(system.monitor_names),
            ),
        )

    def numerics(self) -> BatchNumerics:
        """Parameter matrices, state matrices and steady states of variants."""
        entries, shapes, source = self.matrices
        return BatchNumerics(
            self.model, self.columns, np.array(self.base), self.sources,
            MatrixEntries(entries, shapes, source),
        )

    def load_system(self):
        """The compiled system (:class:`drivetrain.compiled.CompiledSystem`) of the plan.

        The generated module is imported from the kernel cache (written there again
        if it went missing), so numba loads its cached machine code.
        """
        from drivetrain.compiled.cache import load_kernel_module
        from drivetrain.compiled.system import CompiledSystem

        states, params, outputs, monitors = self.system_names
        module = load_kernel_module(self.kernel_source)
        return CompiledSystem(module, states, params, outputs, monitors, self.kernel_source)


def _fingerprint() -> str | None:
    """Hash of the drivetrain package's source (a few milliseconds), None if unreadable."""
    try:
        root = Path(__file__).resolve().parent.parent
        h = hashlib.sha256()
        for path in sorted(root.rglob("*.py")):
            h.update(path.relative_to(root).as_posix().encode("utf-8") + b"\0")
            h.update(path.read_bytes() + b"\0")
        return h.hexdigest()
    except OSError:
        return None


# Taken when the package is imported, not when the first plan is written: a plan
# stored by code loaded before an edit must not carry the key of the edited code.
_FINGERPRINT = _fingerprint()


def _versions() -> str:
    """Versions of Python and of the packages whose output a plan holds."""
    from importlib import metadata

    parts = [sys.version, np.__version__]
    for name in ("sympy", "numba"):
        try:
            parts.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:
            parts.append(f"{name} absent")
    return "\n".join(parts)


def plan_key(model: str, vehicle, gear: int, monitors=None) -> str:
    """Key of the plan of a named model.

    Parameters
    ----------
    model : str
        Model name.
    vehicle : VehicleParameters
        The complete parameter set (its ``repr`` holds every value exactly).
    gear : int
        Selected gear.
    monitors : tuple of str, optional
        Monitored outputs as requested (None: the default ones).

    Returns
    -------
    str
        A hex digest.

    Raises
    ------
    OSError
        If the package's source cannot be read (then no plan is used).
    """
    if _FINGERPRINT is None:
        raise OSError("the drivetrain package's source cannot be read: no sweep plans")
    h = hashlib.sha256()
    for part in (
        PLAN_FORMAT,
        repr(model),
        repr(vehicle),
        repr(gear),
        repr(None if monitors is None else tuple(monitors)),
        _FINGERPRINT,
        _versions(),
    ):
        h.update(part.encode("utf-8") + b"\0")
    return h.hexdigest()[:32]


def plan_path(key: str) -> Path:
    """File of the plan `key` in the kernel cache directory."""
    from drivetrain.compiled.cache import kernel_cache_dir

    return kernel_cache_dir() / "plans" / f"{key}.pkl"


def load_plan(key: str) -> SweepPlan | None:
    """The stored plan `key`, or None if it is missing or cannot be read."""
    try:
        with open(plan_path(key), "rb") as fh:
            plan = pickle.load(fh)  # noqa: S301 - written by store_plan in the user's cache
    except Exception:  # noqa: BLE001 - missing or unusable: build the kernel instead
        return None
    return plan if isinstance(plan, SweepPlan) else None


#: Plans kept in the cache; storing one more removes the least recently written.
MAX_PLANS = 64


def store_plan(key: str, plan: SweepPlan) -> None:
    """Write a plan atomically (best effort: a failure only costs a later process time).

    Every parameter set (``--set`` values included) and gear has its own plan, so
    the oldest beyond :data:`MAX_PLANS` are removed: a removed plan only makes the
    next sweep of its model build the model again.
    """
    from drivetrain.compiled.cache import store_pickle

    path = plan_path(key)
    if not store_pickle(path, plan):
        return
    try:
        plans = sorted(path.parent.glob("*.pkl"), key=lambda p: p.stat().st_mtime)
        for old in plans[:-MAX_PLANS]:
            if old != path:
                old.unlink(missing_ok=True)
    except OSError:  # another process cleaning up at the same time
        pass
