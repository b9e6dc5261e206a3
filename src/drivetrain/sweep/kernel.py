"""The compiled kernel of a sweep and the evaluation of one chunk of variants.

One chunk is evaluated the same way in-process and on a Dask worker: the parameter
matrix of the variants (:class:`drivetrain.models.batch.BatchModel`), their steady
states, the eigenvalues of their stacked state matrices, and one call of the
compiled batch integrator that streams the 1 ms grid through the summary figures
inside the kernel, so memory stays flat however many variants a sweep has.

The kernel is the model's right-hand side with the manoeuvre's engine-torque law
(the same ``Piecewise`` law as :mod:`drivetrain.simulation.compiled`), compiled with
summary figures ("monitors") for only the outputs a sweep reports: every monitored
output costs work at every step of every variant.

A kernel runs from its :class:`~drivetrain.sweep.plan.SweepPlan`, the model's
structure reduced to plain data, with the values of one parameter set.  The first
kernel of a named model stores its plan in the cache; :func:`kernel_from_plan`
reads it back for any parameter set of the same structure, in a later process too,
which then starts without sympy and without building the model (the same data, so
the same results to the last bit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drivetrain.cache import discard_entry, remember
from drivetrain.errors import ModelError, ParameterError
from drivetrain.memory import grid_samples, output_times
from drivetrain.models.plans import load_plan, store_plan
from drivetrain.parameters import VehicleParameters
from drivetrain.signals import DIMENSIONLESS, FREQUENCY, TIME, Quantity, Signal
from drivetrain.simulation.maneuvers import Maneuver, TipIn
from drivetrain.simulation.segments import segment_matrix
from drivetrain.sweep.plan import SweepPlan, sweep_plan_key

__all__ = [
    "LEFT_ENGINE_MAP",
    "MONITORS",
    "RESPONSE_FIGURES",
    "ResponseFigure",
    "SweepKernel",
    "SweepSettings",
    "SweepSpec",
    "check_varied",
    "evaluate_spec_chunk",
    "kernel_from_plan",
    "mode_columns",
    "oscillatory_modes",
    "output_columns",
    "sweep_kernel",
]

#: Outputs with summary figures in a sweep (those a model lacks are left out).
MONITORS = ("vehicle_acceleration", "vehicle_speed", "clutch_twist", "driveshaft_twist")


@dataclass(frozen=True)
class ResponseFigure:
    """A per-variant figure of a monitored output, computed inside the kernel.

    Attributes
    ----------
    column : str
        Column of the sweep table.
    output : str
        The monitored output.
    figure : str
        The kernel's summary figure of it (``drivetrain.compiled.SUMMARY_FIELDS``).
    meaning : str
        One line.
    quantity : Quantity or None
        Its quantity when not that of the output (a time).
    """

    column: str
    output: str
    figure: str
    meaning: str
    quantity: Quantity | None = None

    def signal(self, signals: dict[str, Signal]) -> Signal:
        """The figure's Signal: the output's unit and display convention, unless a time."""
        return signals[self.output].derived(self.column, self.meaning, self.quantity)


#: The response figures of every variant (those of outputs a model lacks are left out).
RESPONSE_FIGURES = (
    ResponseFigure("peak_acceleration", "vehicle_acceleration", "max",
                   "maximum of the vehicle acceleration on the grid"),
    ResponseFigure("peak_time", "vehicle_acceleration", "t_max",
                   "first grid time at the maximum acceleration", TIME),
    ResponseFigure("min_acceleration", "vehicle_acceleration", "min",
                   "minimum of the vehicle acceleration on the grid"),
    ResponseFigure("final_acceleration", "vehicle_acceleration", "final",
                   "vehicle acceleration at the end time"),
    ResponseFigure("first_cycle_p2p", "vehicle_acceleration", "p2p_first_cycle",
                   "first maximum at or after the event minus the first minimum after it"),
    ResponseFigure("final_vehicle_speed", "vehicle_speed", "final",
                   "vehicle speed at the end time"),
    ResponseFigure("peak_clutch_twist", "clutch_twist", "abs_max",
                   "maximum of the absolute clutch twist"),
    ResponseFigure("peak_driveshaft_twist", "driveshaft_twist", "abs_max",
                   "maximum of the absolute driveshaft twist"),
)

#: Column of the sweep table: 1 where the engine map set the torque outside its speed
#: range at some grid time (the rev limiter acted, or the fit was continued below
#: the map), 0 where it did not, NaN for a failed variant.
LEFT_ENGINE_MAP = "left_engine_map"
_LEFT_ENGINE_MAP_SIGNAL = Signal(
    LEFT_ENGINE_MAP,
    DIMENSIONLESS,
    "1 if the engine map set the torque outside its speed range, else 0",
)
# The output whose extremes flag a variant that left the map, and the relative
# margin of the range's ends (speeds converted from rpm miss them by an ulp).
_ENGINE_SPEED = "engine_speed"
_EDGE = 1e-9

# A parameter of the manoeuvre's torque law, not of the model's equations.
_BRAKING = "engine.braking_coefficient"


@dataclass(frozen=True)
class SweepSpec:
    """What a worker needs to rebuild the model: small and picklable.

    Attributes
    ----------
    model : str
        Model name (``drivetrain.models.MODEL_NAMES``).
    vehicle : VehicleParameters
        The parameter set, overrides included.
    gear : int
        Selected gear.
    """

    model: str
    vehicle: VehicleParameters
    gear: int

    @classmethod
    def of(cls, model) -> SweepSpec:
        """The spec of a built :class:`drivetrain.models.DrivelineModel`."""
        return cls(model.name, model.vehicle, model.gear)

    def build(self):
        """The :class:`drivetrain.models.DrivelineModel` of the spec."""
        from drivetrain.models import build_model

        return build_model(self.model, self.vehicle, self.gear)


@dataclass(frozen=True)
class SweepSettings:
    """Manoeuvre, output grid and integrator of a sweep.

    Attributes
    ----------
    maneuver : Maneuver
        Throttle manoeuvre (default tip-in to 100 % at 1 s).
    v0 : float
        Initial vehicle speed [m/s]; every variant starts from its own steady state.
    t_end : float
        End time [s].
    dt : float
        Output interval [s] of the grid the figures are taken on.
    rtol, atol : float
        Integrator tolerances.
    method : str
        The name of a compiled solver, ``"dopri5"``, ``"rosenbrock"`` or ``"auto"``
        (:data:`drivetrain.simulation.solvers.COMPILED_SOLVERS`).
    max_steps : int
        Step limit per variant.
    """

    maneuver: Maneuver = TipIn()
    v0: float = 5.0
    t_end: float = 5.0
    dt: float = 1e-3
    rtol: float = 1e-6
    atol: float = 1e-9
    method: str = "dopri5"
    max_steps: int = 200_000

    def __post_init__(self) -> None:
        from drivetrain.simulation.solvers import COMPILED_SOLVERS

        if not isinstance(self.maneuver, Maneuver):
            raise ParameterError(f"maneuver = {self.maneuver!r} must be a Maneuver object")
        for name in ("t_end", "dt", "rtol"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
                raise ParameterError(f"{name} = {value!r} must be a finite number > 0")
        if not isinstance(self.v0, int | float) or not math.isfinite(self.v0):
            raise ParameterError(f"v0 = {self.v0!r} must be a finite number [m/s]")
        if not isinstance(self.atol, int | float) or not self.atol >= 0:
            raise ParameterError(f"atol = {self.atol!r} must be a number >= 0")
        if self.dt > self.t_end:
            raise ParameterError(f"dt = {self.dt} s must not exceed t_end = {self.t_end} s")
        if self.method not in COMPILED_SOLVERS:
            raise ParameterError(
                f"method = {self.method!r} is not allowed; allowed: {', '.join(COMPILED_SOLVERS)}"
            )
        self.maneuver.segments(self.t_end)  # t_end after the event, else ParameterError

    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """Segment boundaries and output times [s] (the grid of ``simulate``)."""
        t_breaks = self.breaks()
        return t_breaks, self._times(0, t_breaks[-1])

    def breaks(self) -> np.ndarray:
        """Segment boundaries [s] of the manoeuvre."""
        segments = self.maneuver.segments(self.t_end)
        return np.array([s.t_start for s in segments] + [segments[-1].t_end])

    @property
    def n_samples(self) -> int:
        """Points of the output grid of :meth:`grid`."""
        return grid_samples(self.t_end, self.dt)

    def _times(self, first: int, t_last: float) -> np.ndarray:
        """Points ``first, ..., n`` of the grid, the last capped at `t_last`
        (:func:`drivetrain.memory.output_times`)."""
        return output_times(self.t_end, self.dt, t_last, first)

    def _first_figure_point(self, t_last: float) -> int:
        """Index of the last grid point at or before the event (0 if none)."""
        n = self.n_samples - 1
        event = self.maneuver.event_time

        def at(k: int) -> float:
            return min(k * self.dt, t_last) if k == n else k * self.dt

        k = min(max(int(math.floor(event / self.dt)), 0), n)
        while k < n and at(k + 1) <= event:
            k += 1
        while k > 0 and at(k) > event:
            k -= 1
        return k

    def figure_times(self) -> np.ndarray:
        """Output times [s] the response figures are taken on.

        The grid of :meth:`grid` from its last point at or before the manoeuvre's
        event on.  Before the event every variant rests in the steady state it starts
        from (the steady torque holds it there), so the earlier grid points only
        repeat that point's values: the figures are those of the whole grid, without
        evaluating a fifth of it (the first second of the default 5 s tip-in).  Only
        these points are built, not the whole grid.
        """
        t_last = float(self.breaks()[-1])
        return self._times(self._first_figure_point(t_last), t_last)

    def memory_estimate(self, n_histories: int, n_signals: int) -> tuple[float, str]:
        """Bytes a chunk of a sweep holds and how they are counted.

        Parameters
        ----------
        n_histories : int
            Variants with full time histories.
        n_signals : int
            States and outputs of a history.

        Returns
        -------
        (bytes, description)
            The figure grid (8 bytes a point); with histories also the whole grid and
            each history twice (the integrator's arrays and the kept copy).  The
            summary figures themselves stream through the integrator: they need no
            memory that grows with the grid.
        """
        n_fig = self.n_samples - self._first_figure_point(float(self.breaks()[-1]))
        nbytes = 8.0 * n_fig
        what = f"the figure grid ({n_fig:,} points x 8 bytes)"
        if n_histories:
            # the grid, and per history the integrator's arrays, then the kept copy
            # with its own time column
            nbytes += 8.0 * self.n_samples * (1 + n_histories * (2 * n_signals + 1))
            what = (
                f"the figure grid and {n_histories} time histories ({self.n_samples:,} "
                f"samples x {n_signals} signals x 8 bytes, twice)"
            )
        return nbytes, what


def oscillatory_modes(A: np.ndarray, count: int):
    """Natural frequency and damping ratio of the lowest oscillatory modes of each matrix.

    Parameters
    ----------
    A : numpy.ndarray, shape (nv, n, n)
        Stacked state matrices.
    count : int
        Number of modes kept per variant.

    Returns
    -------
    freq, damping : numpy.ndarray, shape (nv, count)
        Natural frequency ``wn = |lambda|`` [rad/s] and damping ratio
        ``zeta = -Re(lambda) / |lambda|`` [-] (the convention of MATLAB's ``damp`` and
        :func:`drivetrain.linear.modes`) of the oscillatory modes in increasing
        frequency; NaN where a variant has fewer.

    Notes
    -----
    One batched ``numpy.linalg.eigvals`` call for all variants.  LAPACK returns the
    real eigenvalues of a real matrix with an imaginary part of exactly zero and a
    complex pair as exact conjugates, so ``Im(lambda) > 0`` marks each oscillatory
    mode once.  (numpy directly rather than :func:`drivetrain.linear.modes_batch`:
    importing ``drivetrain.linear`` loads scipy.signal, about a second of start-up
    for every sweep process.)
    """
    lam = np.asarray(np.linalg.eigvals(A), dtype=complex)
    wn = np.abs(lam)
    osc = lam.imag > 0.0
    key = np.where(osc, wn, np.inf)
    order = np.argsort(key, axis=1)[:, :count]
    wn_k = np.take_along_axis(key, order, axis=1)
    lam_k = np.take_along_axis(lam, order, axis=1)
    found = np.isfinite(wn_k)
    nv, n = key.shape
    freq = np.full((nv, count), np.nan)
    damp = np.full((nv, count), np.nan)
    width = min(count, n)
    freq[:, :width] = np.where(found, wn_k, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        damp[:, :width] = np.where(found, -lam_k.real / wn_k, np.nan)
    return freq, damp


def output_columns(model) -> list[tuple[str, Signal]]:
    """(column, Signal) of every per-variant output of a sweep of `model`, modes first.

    `model` is a :class:`drivetrain.models.DrivelineModel`, or a :class:`SweepKernel`
    or :class:`~drivetrain.sweep.regimes.RegimeSweepSpec` (then its ``columns``).
    """
    if getattr(model, "regimes", None) is not None:  # a model with regimes: its spec's
        from drivetrain.sweep.regimes import RegimeSweepSpec

        model = RegimeSweepSpec.of(model)
    columns = getattr(model, "columns", None)
    if columns is not None:
        return columns
    return sweep_columns(len(model.states), model.signals, model.outputs)


def sweep_columns(n_states: int, signals, outputs) -> list[tuple[str, Signal]]:
    """(column, Signal) of the per-variant outputs of a model with `n_states` states
    and these outputs (names) and signals: its modes, the response figures of its
    outputs and whether a variant left the engine map."""
    return (
        mode_columns(n_states)
        + [(f.column, f.signal(signals)) for f in RESPONSE_FIGURES if f.output in outputs]
        + [(LEFT_ENGINE_MAP, _LEFT_ENGINE_MAP_SIGNAL)]
    )


def mode_columns(n_states: int) -> list[tuple[str, Signal]]:
    """(column, Signal) of the modal figures of a model with `n_states` states."""
    modes = [("shuffle", "the lowest oscillatory mode")]
    modes += [(f"mode{k}", f"oscillatory mode {k}") for k in range(2, n_states // 2 + 1)]
    out = []
    for prefix, which in modes:
        for column, quantity, what in (
            (f"{prefix}_frequency", FREQUENCY, "natural frequency"),
            (f"{prefix}_damping_ratio", DIMENSIONLESS, "damping ratio"),
        ):
            out.append((column, Signal(column, quantity, f"{what} of {which}")))
    return out


def _probe(vehicle: VehicleParameters, names, batch) -> None:
    from drivetrain.sweep.designs import ELEMENT_SECTIONS, element_hint

    lash = [n for n in names if n.startswith("lash.")]
    if lash:
        raise ParameterError(
            f"{lash[0]} cannot be varied in a model without lash at that location: sweep "
            "a model built with it (build_model(..., lash=...), drivetrain sweep --lash)"
        )
    element = [n for n in names if n.partition(".")[0] in ELEMENT_SECTIONS]
    if element:
        section = element[0].partition(".")[0]
        raise ParameterError(
            f"{element[0]} cannot be varied in a model without {section}: sweep a model "
            f"built with it ({element_hint(section)})"
        )
    probe = {n: np.array([vehicle.get(n)], float) for n in names if n != _BRAKING}
    batch.parameter_matrix(probe)


def check_varied(model, names, batch=None) -> None:
    """Raise ParameterError if the model cannot vary one of the dotted names.

    A varied parameter must enter the model's equations as a parameter (then one
    compiled kernel serves every value); the engine braking coefficient enters the
    manoeuvre's torque law instead.  Parameters that change the model's structure
    (an absent compliance) or the compiled engine map cannot be varied.

    Parameters
    ----------
    model : DrivelineModel
    names : sequence of str
        Dotted parameter names.
    batch : BatchModel or BatchNumerics, optional
        The model's batch numerics, if already at hand.
    """
    _probe(model.vehicle, names, model.batch if batch is None else batch)


class SweepKernel:
    """The compiled sweep system of one model, with the model's parameter values.

    Create with :func:`sweep_kernel` from a built model (compiled once per model
    structure and engine map, loaded from the cache directory in later processes),
    or with :func:`kernel_from_plan` from a model name and a parameter set of a
    structure whose plan an earlier process stored.

    Parameters
    ----------
    plan : SweepPlan
    vehicle : VehicleParameters
    system : drivetrain.compiled.CompiledSystem
    model : DrivelineModel, optional
    values : sequence of float, optional
        The value [SI] of each of the plan's columns; default those of `vehicle`
        (:meth:`~drivetrain.models.plans.StructurePlan.values` of the plan's
        structure; a custom chain's are its built model's).

    Attributes
    ----------
    plan : SweepPlan
        The model's structure as plain data.
    vehicle : VehicleParameters
        The parameter set of the model.
    model : DrivelineModel or None
        The built model; None for a kernel read from a stored plan.
    batch : BatchNumerics
        Parameter matrices, steady states and state matrices of variants.
    system : drivetrain.compiled.CompiledSystem
    monitors : tuple of str
        Outputs with summary figures.
    """

    def __init__(self, plan: SweepPlan, vehicle: VehicleParameters, system, model=None,
                 values=None):
        self.plan = plan
        self.vehicle = vehicle
        self.model = model
        self.system = system
        self.batch = plan.numerics(plan.structure.values(vehicle) if values is None
                                   else values)
        self.monitors = plan.monitors
        self.figures = tuple(f for f in RESPONSE_FIGURES if f.output in self.monitors)
        self.modes = mode_columns(len(plan.structure.state_names))

    @property
    def name(self) -> str:
        """Model name."""
        return self.plan.structure.model

    @property
    def gear(self) -> int:
        """Selected gear."""
        return self.plan.structure.gear

    @property
    def state_names(self) -> list[str]:
        """State names in order."""
        return list(self.plan.structure.state_names)

    @property
    def spec(self) -> SweepSpec:
        """What a worker needs to build the same kernel."""
        return SweepSpec(self.name, self.vehicle, self.gear)

    @property
    def signals(self) -> dict[str, Signal]:
        """What each output of the compiled system is (unit, display convention)."""
        return self.plan.structure.signals

    @property
    def columns(self) -> list[tuple[str, Signal]]:
        """(name, Signal) of every per-variant output column, modes first."""
        return sweep_columns(len(self.plan.structure.state_names), self.signals, self.monitors)

    def check(self, names) -> None:
        """ParameterError now (before any computing) for names this model cannot vary."""
        _probe(self.vehicle, names, self.batch)

    def segment_parameters(self, base, settings: SweepSettings, steady_torque, braking):
        """Parameter vectors (nv, nseg, np) of variants ``base`` (nv, n_model_params)."""
        return segment_matrix(base, settings.maneuver.segments(settings.t_end), steady_torque,
                              braking)

    def prepare(self, names, values, settings: SweepSettings):
        """Initial states (nv, nx), segment parameters and state matrices of variants."""
        values = np.asarray(values, dtype=float)
        varied = {n: values[:, j] for j, n in enumerate(names) if n != _BRAKING}
        P = self.batch.parameter_matrix(varied)
        if len(P) != len(values):  # nothing varied in the equations
            P = np.repeat(P[:1], len(values), axis=0)
        braking = (
            values[:, list(names).index(_BRAKING)]
            if _BRAKING in names
            else self.vehicle.engine.braking_coefficient
        )
        X0, te0 = self.batch.steady_states(P, settings.v0)
        A, _ = self.batch.state_matrices(P)
        return X0, self.segment_parameters(P, settings, te0, braking), A

    def _left_engine_map(self, summary, settings: SweepSettings) -> np.ndarray:
        """:data:`LEFT_ENGINE_MAP` of each variant from the extremes of its engine speed.

        After the event the map sets the torque in every segment but engine-braking
        ones; a manoeuvre with no map segment after the event leaves the map never
        (it starts inside it), one with map segments whenever the engine speed
        leaves the map's range (in a manoeuvre that also brakes, a speed outside the
        range while braking counts as well). The engine speed is affine in the
        states, so its extremes come from each step's polynomial at no cost a grid
        point would add.
        """
        from drivetrain.engine import EngineTorqueMap
        from drivetrain.simulation.maneuvers import TorqueMode

        high = np.asarray(summary[f"{_ENGINE_SPEED}.max"], dtype=float)
        low = np.asarray(summary[f"{_ENGINE_SPEED}.min"], dtype=float)
        after = [seg for seg in settings.maneuver.segments(settings.t_end)
                 if seg.t_end > settings.maneuver.event_time]
        on_map = any(seg.mode == TorqueMode.MAP for seg in after)
        w_low, w_high = EngineTorqueMap.from_vehicle(self.vehicle).speed_range
        left = on_map & ((high > w_high * (1 + _EDGE)) | (low < w_low * (1 - _EDGE)))
        return np.where(np.isnan(high) | np.isnan(low), np.nan, left.astype(float))

    def evaluate(
        self, names, values, settings: SweepSettings, keep=(), num_threads: int | None = None
    ) -> dict:
        """Modes and response figures of a chunk of variants.

        Parameters
        ----------
        names : sequence of str
            Dotted names of the varied parameters.
        values : numpy.ndarray, shape (nv, len(names))
            Their values [SI units].
        settings : SweepSettings
        keep : sequence of int
            Indices (into the chunk) of variants whose full time histories are kept.
        num_threads : int, optional
            numba threads of the batch integrator.

        Returns
        -------
        dict
            ``status`` and ``n_steps`` per variant, every column of :attr:`columns`,
            and ``histories``: ``[(index, X (nt, nx), Y (nt, nout)), ...]``.
        """
        X0, P, A = self.prepare(names, values, settings)
        t_breaks = settings.breaks()
        count = len(self.modes) // 2
        freq, damp = oscillatory_modes(A, count)
        out: dict = {}
        for k in range(count):
            (fname, _), (dname, _) = self.modes[2 * k], self.modes[2 * k + 1]
            out[fname] = freq[:, k] / (2.0 * np.pi)
            out[dname] = damp[:, k]
        common = dict(
            rtol=settings.rtol,
            atol=settings.atol,
            method=settings.method,
            max_steps=settings.max_steps,
            num_threads=num_threads,
        )
        res = self.system.simulate_batch(
            X0, P, t_breaks, settings.figure_times(), full=False,
            t_from=settings.maneuver.event_time, **common
        )
        for f in self.figures:
            out[f.column] = np.asarray(res.summary[f"{f.output}.{f.figure}"], dtype=float)
        out[LEFT_ENGINE_MAP] = self._left_engine_map(res.summary, settings)
        out["status"] = np.asarray(res.status, dtype=np.int64)
        out["n_steps"] = np.asarray(res.n_steps, dtype=np.int64)
        histories = []
        keep = np.asarray(sorted(set(int(i) for i in keep)), dtype=np.int64)
        if keep.size:
            _, t_out = settings.grid()
            full = self.system.simulate_batch(
                X0[keep], P[keep], t_breaks, t_out, full=True, return_states=True, **common
            )
            for j, i in enumerate(keep):
                if full.status[j] == 0:
                    histories.append((int(i), full.X[j].copy(), full.Y[j].copy()))
        out["histories"] = histories
        out["output_names"] = self.system.output_names
        return out


#: The in-memory table of sweep kernels (by model, plan key or worker spec).
_TABLE = "sweep kernels"


def _is_named(model) -> bool:
    """True if `model` is exactly what ``build_model(model.name, vehicle, gear)`` builds.

    Only such a model has a plan a later process can find by name: a model of the
    same name with another graph (lash, a friction interface) must not leave one.
    """
    from drivetrain.models import DrivelineModel
    from drivetrain.models.library import assemble_model
    from drivetrain.models.model import structure_key

    if type(model) is not DrivelineModel:
        return False
    standard = assemble_model(model.name, model.vehicle, model.gear)
    asm = model.assembly
    return (
        structure_key(asm) == structure_key(standard)
        and asm.bindings == standard.bindings
        and asm.signals == standard.signals
    )


def _store_plan_of(model, requested, plan: SweepPlan) -> None:
    """Store the plan of a named model for later processes (best effort).

    Written once per structure, and again only if the stored one cannot be read (a
    corrupt file would otherwise send every later process down this slow path); kept
    only if its column sources give this model's values from the parameter set alone,
    exactly.
    """
    try:
        if not _is_named(model):
            return
        if plan.structure.values(model.vehicle) != tuple(model.batch.numerics.base.tolist()):
            return
        key = sweep_plan_key(model.name, model.vehicle, model.gear, requested)
        if load_plan(SweepPlan, key) is None:
            store_plan(key, plan)
    except Exception:  # noqa: BLE001 - the plan only saves a later process time
        pass


def sweep_kernel(model, monitors: tuple[str, ...] | None = None) -> SweepKernel:
    """The sweep kernel of a model (compiled once per structure and engine map).

    The first kernel of a named model (as ``build_model`` builds it) also stores
    its plan, which :func:`kernel_from_plan` reads in later processes.

    Parameters
    ----------
    model : DrivelineModel
    monitors : tuple of str, optional
        Outputs with summary figures; default those of :data:`MONITORS` the model has.
    """
    requested = None if monitors is None else tuple(monitors)
    if monitors is None:
        monitors = tuple(m for m in MONITORS if m in model.outputs)
    else:
        monitors = tuple(monitors)
        unknown = [m for m in monitors if m not in model.outputs]
        if unknown:
            raise ParameterError(
                f"monitors {unknown} are not outputs of model {model.name!r}; outputs: "
                f"{', '.join(model.outputs)}"
            )

    def build():
        from drivetrain.simulation.compiled import compiled_system

        # every variant reports whether it left the engine map (affine: the step
        # polynomials give its extremes)
        watched = monitors if _ENGINE_SPEED in monitors else (*monitors, _ENGINE_SPEED)
        system = compiled_system(model, watched)
        plan = SweepPlan.of(model, model.batch, system, watched)
        _store_plan_of(model, requested, plan)
        return SweepKernel(plan, model.vehicle, system, model, model.batch.numerics.base)

    # A new kernel of the same model evaluates its matrices and checks its plan
    # again (a few hundredths of a second per sweep); the table holds the model,
    # so its id stays its own.
    return remember(_TABLE, ("model", id(model), monitors), build, limit=4,
                    valid=lambda kernel: kernel.model is model)


def kernel_from_plan(
    model: str,
    vehicle="textbook",
    gear: int = 1,
    overrides: dict | None = None,
    monitors: tuple[str, ...] | None = None,
) -> SweepKernel | None:
    """The sweep kernel of a named model from the stored plan of its structure, without
    building the model.

    Parameters
    ----------
    model : str
        Model name.
    vehicle : str or VehicleParameters
        Parameter set name, TOML file or object.
    gear : int
        Selected gear.
    overrides : dict, optional
        Dotted parameter name -> value, applied to the vehicle.
    monitors : tuple of str, optional
        As in :func:`sweep_kernel`.

    Returns
    -------
    SweepKernel or None
        None when no usable plan is stored (none yet, unreadable, or for other
        code): build the model and call :func:`sweep_kernel` then, which also
        reports any error in the arguments.

    Notes
    -----
    The plan is the one of the model, gear, monitors and
    :func:`~drivetrain.models.plans.parameter_structure` of the parameter set; the
    kernel's values are read from the set (the plan's structure,
    :meth:`~drivetrain.models.plans.StructurePlan.values`).  A process keeps the plan
    and its compiled system, so a later call with other values of the same structure
    only reads the values.
    """
    if not isinstance(model, str):
        return None
    try:
        from drivetrain.parameters import load_vehicle

        params = load_vehicle(vehicle) if isinstance(vehicle, str) else vehicle
        if not isinstance(params, VehicleParameters):
            return None
        if overrides:
            params = params.with_overrides(overrides)
        key = sweep_plan_key(model, params, gear, monitors)
    except Exception:  # noqa: BLE001 - the model's builder reports bad arguments
        return None

    def build():
        plan = load_plan(SweepPlan, key)
        if plan is None or plan.structure.model != model or plan.structure.gear != gear:
            return None
        try:
            return SweepKernel(plan, params, plan.load_system())
        except Exception as exc:  # noqa: BLE001 - unusable data: build the model instead
            discard_entry("plans", key, f"unusable: {type(exc).__name__}")
            return None

    kernel = remember(_TABLE, ("plan", key), build, limit=4)
    if kernel is None or kernel.vehicle is params:
        return kernel
    try:
        return SweepKernel(kernel.plan, params, kernel.system)
    except ModelError:  # pragma: no cover - a plan of the set's structure reads its values
        return None


def model_kernel(model) -> SweepKernel:
    """The compiled kernel of a model for a run with a compiled solver: the one its
    sweeps run.

    A named model (:attr:`DrivelineModel.named`, or the numeric system of one) gets
    the kernel of its structure's stored plan, without building its equations; a
    model without a stored plan, a custom chain or a variant of a named model's graph
    gets :func:`sweep_kernel` of the model (built for a named model's numeric system).

    Parameters
    ----------
    model : DrivelineModel or NumericModel

    Raises
    ------
    ParameterError
        For the numeric system of a custom chain (its equations are not kept with
        it): pass the :class:`~drivetrain.models.DrivelineModel`.
    """
    named = getattr(model, "named", False)
    if named:
        kernel = kernel_from_plan(model.name, model.vehicle, model.gear)
        if kernel is not None:
            return kernel
    from drivetrain.models.model import DrivelineModel  # sympy: only to build a kernel

    if isinstance(model, DrivelineModel):
        return sweep_kernel(model)
    if named:
        return sweep_kernel(DrivelineModel(model.name, model.vehicle, model.gear))
    raise ParameterError(
        f"a compiled solver runs a DrivelineModel; model {model.name!r} is the numeric "
        "system of a custom chain: pass the model itself (drivetrain.models.custom)"
    )


def evaluate_spec_chunk(
    spec: SweepSpec,
    names,
    values,
    settings: SweepSettings,
    keep=(),
    num_threads: int | None = 1,
) -> dict:
    """Evaluate a chunk from a spec: the function a Dask worker runs.

    The worker reads the kernel's stored plan (or rebuilds the model) from `spec`
    once and keeps the kernel, so later chunks of the same sweep cost only the
    integration. The spec of a model with regimes
    (:class:`~drivetrain.sweep.regimes.RegimeSweepSpec`) runs each variant itself.
    """
    if not isinstance(spec, SweepSpec):
        return spec.evaluate(names, values, settings, keep, num_threads)

    def build():
        return kernel_from_plan(spec.model, spec.vehicle, spec.gear) or sweep_kernel(spec.build())

    kernel = remember(_TABLE, ("spec", spec), build, limit=4)
    return kernel.evaluate(names, values, settings, keep, num_threads)
