"""Sweeps of a model with regimes: each variant one run of the compiled event kernels.

A model with lash or a slipping clutch cannot run in the batch kernel of a linear
structure: its structure changes at events, variant by variant. Each variant is
therefore a run of :func:`drivetrain.simulation.simulate` on a compiled solver (one
kernel per clutch phase, compiled once per structure and cache directory, its
parameter values a runtime vector), and its modes are those of its state space in the
regimes of steady motion at the initial speed. The figures are the batch kernels'
(:data:`drivetrain.sweep.kernel.RESPONSE_FIGURES`, by the same streamed rule,
:func:`drivetrain.compiled.summary.grid_figures`), so a sweep with regimes has the
columns of a linear one, and the same :class:`~drivetrain.sweep.SweepResult`.

Besides the vehicle set's parameters, a variant may change the lash of the model's
locations: ``lash.<location>.width``, ``.contact_stiffness`` and ``.contact_damping``
[rad, N m/rad, N m s/rad], and the numbers of the model's clutch faces and dual-mass
flywheel: ``clutch_friction.<field>`` (the clamp force, the friction coefficients,
...) and ``dual_mass_flywheel.<field>``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from drivetrain.errors import ParameterError, SimulationError
from drivetrain.parameters import VehicleParameters

__all__ = ["RegimeSweepSpec", "LASH_FIELDS", "structure_representatives"]

#: The lash parameters a variant may change, ``lash.<location>.<field>``: their units.
LASH_FIELDS = {"width": "rad", "contact_stiffness": "N m/rad", "contact_damping": "N m s/rad"}


def structure_representatives(values) -> np.ndarray:
    """Indices of the first variant of each pattern of signs (zero, positive, negative) of
    the varied values (rows of `values`).

    What of a number decides a model's structure is its sign or its being zero (a zero
    damping leaves the damper out; :func:`drivetrain.models.plans.parameter_structure`
    keys the plans and kernels by it), so every structure the variants of a sweep make
    is made by one of these, wherever in the range it lies.
    """
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return np.zeros(0, dtype=int)
    _, first = np.unique(np.sign(values.reshape(len(values), -1)), axis=0, return_index=True)
    return np.sort(first)


@dataclass(frozen=True)
class RegimeSweepSpec:
    """A model with regimes as a sweep rebuilds it for each variant: small and picklable.

    Attributes
    ----------
    model : str
        Model name.
    vehicle : VehicleParameters
        The parameter set, fixed overrides included.
    gear : int
    config : object
        The model's non-linear configuration (``model.regimes`` builds it).
    """

    model: str
    vehicle: VehicleParameters
    gear: int
    config: object

    @classmethod
    def of(cls, model) -> RegimeSweepSpec:
        """The spec of a built model with regimes."""
        regimes = model.regimes
        return cls(regimes.name, regimes.vehicle, regimes.gear, regimes.config)

    @property
    def name(self) -> str:
        """Model name."""
        return self.model

    @property
    def base(self):
        """The model with the spec's own values (built once per process)."""
        from drivetrain.cache import remember

        return remember("regime sweep models", self, self.build, limit=4)

    @property
    def state_names(self) -> list[str]:
        """States of the model's first clutch phase."""
        return self.base.state_names

    @property
    def signals(self) -> dict:
        """What each output of the model is."""
        return self.base.signals

    @property
    def columns(self) -> list:
        """(column, Signal) of every per-variant output, modes first (those of a linear
        sweep of the model: :func:`drivetrain.sweep.kernel.output_columns`)."""
        from drivetrain.sweep.kernel import sweep_columns

        signals = self.signals
        return sweep_columns(len(self.state_names), signals, signals)

    @property
    def n_signals(self) -> int:
        """States and outputs of a variant's time history
        (:func:`drivetrain.nonlinear.simulate.history_signals`)."""
        from drivetrain.nonlinear.simulate import history_signals

        return history_signals(self.base.regimes)

    def needs_compiling(self, method: str, names=(), rows=()) -> bool:
        """True where a kernel of a clutch phase is not yet in the cache directory, for
        the model's own values or for those of the variants `rows` (values of `names`:
        a variant's value may make another structure, an explicit contact damping
        where the model takes the shaft's, a zero that leaves an element out; pass
        one row of each :func:`structure_representatives`)."""
        variants = [dict(zip(names, map(float, row), strict=True)) for row in rows] or [{}]
        for varied in variants:
            regimes = self.build(varied).regimes if varied else self.base.regimes
            if any(regimes.kernel(phase).needs_compiling(f"events_{method}")
                   for phase in regimes.phases):
                return True
        return False

    def build(self, varied: dict[str, float] | None = None):
        """The model of a variant: the vehicle set and the lash with `varied` values
        (checked as :meth:`check` checks the names)."""
        from drivetrain.nonlinear.regimes import Regimes, model_with_regimes

        varied = dict(varied or {})
        lash = dict(self.config.lash)
        for name in [n for n in varied if n.startswith("lash.")]:
            _, location, field = name.split(".")
            lash[location] = replace(lash[location], **{field: float(varied.pop(name))})
        config = replace(self.config, lash=tuple(lash.items()))
        from drivetrain.sweep.designs import ELEMENT_SECTIONS

        for section, attribute in ELEMENT_SECTIONS.items():
            fields = {n.partition(".")[2]: float(varied.pop(n))
                      for n in [n for n in varied if n.partition(".")[0] == section]}
            if fields:  # the dataclass checks the values as it is made
                config = replace(config, **{attribute: replace(getattr(config, attribute),
                                                               **fields)})
        vehicle = self.vehicle.with_overrides(varied) if varied else self.vehicle
        return model_with_regimes(Regimes(self.model, vehicle, self.gear, config))

    def check(self, names) -> None:
        """ParameterError for a name a variant cannot change: a number of the vehicle
        set, a lash parameter of one of the model's lash locations, or a parameter of
        an element the model has (:func:`drivetrain.sweep.designs.variable_info`
        checked the names)."""
        from drivetrain.sweep.designs import ELEMENT_SECTIONS, element_hint

        locations = dict(self.config.lash)
        for name in names:
            if name.startswith("lash.") and name.split(".")[1] not in locations:
                allowed = [f"lash.{loc}.{f}" for loc in locations for f in LASH_FIELDS]
                raise ParameterError(
                    f"{name} cannot be varied in this model: its lash parameters are "
                    f"{', '.join(allowed) or 'none (it has no lash)'}"
                )
            section = name.partition(".")[0]
            if section in ELEMENT_SECTIONS:
                if getattr(self.config, ELEMENT_SECTIONS[section]) is None:
                    raise ParameterError(
                        f"{name} cannot be varied in this model: it has no {section}; "
                        f"sweep a model built with it ({element_hint(section)})"
                    )

    def evaluate(self, names, values, settings, keep=(), num_threads=None) -> dict:
        """Modes and response figures of a chunk of variants (the columns of
        :meth:`drivetrain.sweep.kernel.SweepKernel.evaluate`); ``results`` holds
        ``(index, result)`` of the kept variants, their own runs (``histories``, the
        batch kernels' arrays, is empty). `num_threads` plays no part: a variant is
        one run."""
        from drivetrain.compiled.layout import NSUMMARY, SUMMARY_FIELDS
        from drivetrain.compiled.summary import grid_figures
        from drivetrain.simulation import simulate
        from drivetrain.sweep.kernel import (
            LEFT_ENGINE_MAP,
            RESPONSE_FIGURES,
            mode_columns,
            oscillatory_modes,
        )

        base = self.base
        count = len(base.state_names) // 2
        modes = [c for c, _ in mode_columns(len(base.state_names))]
        figures = [f for f in RESPONSE_FIGURES if f.output in base.signals]
        nv = len(values)
        out: dict = {c: np.full(nv, np.nan) for c in modes}
        out.update({f.column: np.full(nv, np.nan) for f in figures})
        out[LEFT_ENGINE_MAP] = np.full(nv, np.nan)
        status = np.zeros(nv, dtype=np.int64)
        n_steps = np.zeros(nv, dtype=np.int64)
        keep = set(int(i) for i in keep)
        kept = []
        t_fig = settings.figure_times()
        rows = list(dict.fromkeys(f.output for f in figures))  # each output's figures once
        where = [(rows.index(f.output), SUMMARY_FIELDS.index(f.figure)) for f in figures]
        for i, row in enumerate(np.asarray(values, dtype=float)):
            varied = dict(zip(names, map(float, row), strict=True))
            try:
                model = self.build(varied)
                result = simulate(
                    model, settings.maneuver, solver=settings.method, v0=settings.v0,
                    t_end=settings.t_end, dt=settings.dt, rtol=settings.rtol,
                    atol=settings.atol, max_steps=settings.max_steps,
                )
            except (SimulationError, ParameterError):
                status[i] = 1  # the figures stay NaN, as for a failed batch variant
                continue
            try:
                A = model.state_space(vehicle_speed=settings.v0).A
                freq, damp = oscillatory_modes(np.asarray(A)[None], count)
            except (SimulationError, np.linalg.LinAlgError):
                # no unique steady motion at v0 (a lash in its gap at rest, before a
                # launch): no modes, the run's figures all the same
                freq = damp = np.full((1, count), np.nan)
            for k in range(count):
                out[modes[2 * k]][i] = freq[0, k] / (2.0 * math.pi)
                out[modes[2 * k + 1]][i] = damp[0, k]
            first = int(np.searchsorted(result.time, t_fig[0] - 0.5 * settings.dt))
            t = np.ascontiguousarray(result.time[first:])
            Y = np.ascontiguousarray([result.outputs[name][first:] for name in rows])
            S = np.empty((len(rows), NSUMMARY))
            grid_figures(t, Y, S, np.empty((len(rows), 5)), settings.maneuver.event_time)
            for f, (j, m) in zip(figures, where, strict=True):
                out[f.column][i] = S[j, m]
            out[LEFT_ENGINE_MAP][i] = float(bool(result.map_excursions))
            n_steps[i] = int(result.info.get("steps", 0))
            if i in keep:
                kept.append((i, result))
        out["status"] = status
        out["n_steps"] = n_steps
        out["histories"] = []
        out["results"] = kept
        return out
