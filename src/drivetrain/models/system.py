"""A model's numeric system: plain data and generated functions, without sympy.

A :class:`~drivetrain.models.model.DrivelineModel` derives its equations
symbolically; everything a time response or a steady state then needs is numbers
and the generated functions of one system: the right-hand side with the one
symbolic engine-torque law of the manoeuvre segments inside, its exact Jacobian
and the outputs, with the parameters as a runtime vector
(:func:`drivetrain.simulation.compiled.maneuver_system`,
:mod:`drivetrain.compiled.plain`).  :class:`ModelPlan` is that system as plain
JSON data (names, units, where each parameter value comes from in a vehicle
parameter set, the module source): the structure, without the values.
:class:`NumericModel` runs it with the values of one parameter set.

:func:`numeric_model` is how a command gets a model's numeric system: from the
plan stored in the cache directory by an earlier process with the same model,
gear and structure of the parameter set (:mod:`drivetrain.models.plans`; no
sympy, no bond graph: a warm command starts in well under a second, also with
new ``--set`` values), or else by building the model and storing its plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drivetrain.errors import ModelError, ParameterError, SimulationError
from drivetrain.models.plans import PlanData, StructurePlan, read_values
from drivetrain.models.steady import SteadyState
from drivetrain.signals import Signal
from drivetrain.simulation.segments import SEGMENT_PARAMETERS, segment_values

__all__ = ["ModelPlan", "NumericModel", "numeric_model"]

# the torque law's mode of a steady segment (T_e = seg_steady_torque)
_STEADY_MODE = 0.0


@dataclass(frozen=True)
class ModelPlan(PlanData):
    """A model's numeric system as plain data (no sympy objects).

    Attributes
    ----------
    structure : StructurePlan
        The model's structure: states, outputs (the system's, ``engine_torque``
        among them: the torque law's value), signals, parameters and their sources
        (:meth:`StructurePlan.values`), so that one plan serves every parameter set
        of its structure.
    source : str
        Source of the generated plain-Python module
        (:class:`drivetrain.compiled.plain.PlainSystem`), whose parameters are the
        structure's, then
        :data:`~drivetrain.simulation.segments.SEGMENT_PARAMETERS`; its constants
        are the per-state energy weights (:attr:`NumericModel.energy_weights`).
    """

    structure: StructurePlan
    source: str

    WHAT = "model plan"

    @property
    def params(self) -> tuple[str, ...]:
        """The system's parameter names: the structure's, then the segment's."""
        return self.structure.params + tuple(SEGMENT_PARAMETERS)


class NumericModel:
    """A model's numeric system with its parameter values: steady states and the functions
    a time response integrates.

    Parameters
    ----------
    plan : ModelPlan
    vehicle : VehicleParameters
        The parameter set the values come from (its engine and name).
    system : PlainSystem, optional
        The plan's generated functions (imported from the plan's source if not given).
    values : sequence of float, optional
        The model's parameter values [SI], one per ``plan.structure.params``;
        default :meth:`StructurePlan.values` of `vehicle`.
    named : bool
        True for the system of a named model as ``build_model(name, vehicle, gear)``
        builds it (what :func:`numeric_model` serves), False for that of a custom
        chain or of a variant of a named model's graph.

    Attributes
    ----------
    structure : StructurePlan
        The plan's structure.
    values : tuple of float
        The model's parameter values [SI].
    named : bool
    regimes : None
        A linear model's system has no regimes (:class:`drivetrain.models.Model`).
    """

    regimes = None

    def __init__(self, plan: ModelPlan, vehicle, system=None, values=None, named=True):
        from drivetrain.compiled.plain import PlainSystem

        self.plan = plan
        self.structure = structure = plan.structure
        self.vehicle = vehicle
        self.system = system or PlainSystem.from_source(
            plan.source, structure.state_names, plan.params, structure.outputs
        )
        if self.system.n_constants != len(structure.state_names):
            raise ValueError("not a model plan: the module has no energy weight for each state")
        self.values = (structure.values(vehicle) if values is None
                       else tuple(float(v) for v in values))
        if len(self.values) != len(structure.params):
            raise ValueError("not a model plan: a value for each parameter is missing")
        self.named = bool(named)
        self._steady: dict[float, SteadyState] = {}

    # -- what the model is -----------------------------------------------------------
    @property
    def name(self) -> str:
        """Model name."""
        return self.structure.model

    @property
    def gear(self) -> int:
        """Selected gear."""
        return self.structure.gear

    @property
    def state_names(self) -> list[str]:
        """State names in order."""
        return list(self.structure.state_names)

    @property
    def state_units(self) -> dict[str, str]:
        """SI unit of each state."""
        return dict(self.structure.state_units)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Outputs of the system, ``engine_torque`` among them."""
        return self.structure.outputs

    @property
    def signals(self) -> dict[str, Signal]:
        """What each output is (unit, display convention)."""
        return dict(self.structure.signals)

    @property
    def n_states(self) -> int:
        """Number of states."""
        return len(self.structure.state_names)

    @property
    def energy_weights(self) -> np.ndarray:
        """Per-state weights w with stored energy sum(w x**2) for the linear storage
        (:meth:`drivetrain.models.model.DrivelineModel.energy_weight_expressions`
        at the model's values)."""
        return np.asarray(self.system.constants(self._steady_parameters(0.0)), dtype=float)

    # -- parameters ------------------------------------------------------------------
    def _vehicle_set(self):
        """The vehicle set; ParameterError for a driveline without one."""
        if self.vehicle is None:
            raise ParameterError(
                f"model {self.name!r} has no vehicle parameter set, so no engine map: it "
                "gives steady states and state spaces, but a manoeuvre needs the map; "
                "build it with a vehicle set (vehicle=...)"
            )
        return self.vehicle

    @property
    def engine_map(self):
        """The engine map of the model's vehicle set (:class:`EngineTorqueMap`);
        ParameterError for a driveline without a vehicle set."""
        from drivetrain.engine import EngineTorqueMap

        return EngineTorqueMap.from_vehicle(self._vehicle_set())

    def segment_parameters(self, segment, steady_torque: float) -> list[float]:
        """The system's parameter vector in a manoeuvre segment."""
        braking = self._vehicle_set().engine.braking_coefficient
        return list(self.values) + segment_values(segment, steady_torque, braking)

    def _steady_parameters(self, torque: float) -> list[float]:
        # engine braking plays no part in steady motion (the torque is given)
        braking = 0.0 if self.vehicle is None else self.vehicle.engine.braking_coefficient
        return list(self.values) + [_STEADY_MODE, 0.0, 0.0, 0.0, float(torque), braking]

    # -- steady motion ---------------------------------------------------------------
    def steady_state(self, vehicle_speed: float) -> SteadyState:
        """States and engine torque for steady motion at `vehicle_speed` [m/s].

        Solves f(x, T_e) = 0 together with v(x) = v0 by Newton's method (one step
        for a linear model), not by model-specific formulas.  The Jacobian is the
        generated exact df/dx with df/dT_e and dv/dx by central differences, which
        are exact for the affine dependence every model here has on them (a
        Newton step only needs them approximately).
        """
        v0 = float(vehicle_speed)
        if not math.isfinite(v0):
            raise ModelError(f"vehicle speed must be finite, got {vehicle_speed!r}")
        hit = self._steady.get(v0)
        if hit is None:
            hit = self._solve_steady_state(v0)
            if len(self._steady) >= 16:
                self._steady.pop(next(iter(self._steady)))
            self._steady[v0] = hit
        return SteadyState(hit.model, hit.vehicle_speed, hit.engine_torque, dict(hit.states),
                           dict(hit.outputs), dict(hit.signals), dict(hit.state_units))

    def _evaluate(self, x, torque: float, cols) -> tuple[np.ndarray, np.ndarray]:
        """(dx/dt, the outputs `cols`) at state `x` and engine torque [N m]."""
        p = self._steady_parameters(torque)
        q = self.system.derived(p)
        y = self.system.outputs(np.zeros(1), np.asarray(x, float), p, q)[0, cols]
        return np.asarray(self.system.rhs(0.0, [float(v) for v in x], p, q)), y

    def _linearised(self, x, torque: float, cols):
        """f, y and A = df/dx (the generated exact Jacobian), B = df/dT_e, C = dy/dx,
        D = dy/dT_e (central differences: exact for an affine dependence, to
        rounding) at state `x` and engine torque [N m], for the outputs `cols`."""
        x = np.asarray(x, dtype=float)
        f, y = self._evaluate(x, torque, cols)
        p = self._steady_parameters(torque)
        A = self.system.jac(0.0, x.tolist(), p, self.system.derived(p))
        h = 1.0 + abs(torque)
        fu, yu = self._evaluate(x, torque + h, cols)
        fd, yd = self._evaluate(x, torque - h, cols)
        B = ((fu - fd) / (2 * h)).reshape(-1, 1)
        D = ((yu - yd) / (2 * h)).reshape(-1, 1)
        C = np.zeros((len(cols), len(x)))
        for i in range(len(x)):
            hi = 1.0 + abs(x[i])
            up, dn = x.copy(), x.copy()
            up[i] += hi
            dn[i] -= hi
            C[:, i] = (self._evaluate(up, torque, cols)[1]
                       - self._evaluate(dn, torque, cols)[1]) / (2 * hi)
        return f, y, A, B, C, D

    def _solve_steady_state(self, v0: float) -> SteadyState:
        n = self.n_states
        speed = [self.structure.outputs.index("vehicle_speed")]
        z = np.zeros(n + 1)
        for _ in range(50):
            f, y, A, B, C, _ = self._linearised(z[:n], z[n], speed)
            J = np.block([[A, B], [C, np.zeros((1, 1))]])
            try:
                step = np.linalg.solve(J, -np.append(f, y[0] - v0))
            except np.linalg.LinAlgError as exc:
                raise SimulationError(
                    f"model {self.name!r}: no unique steady state at {v0} m/s"
                ) from exc
            z = z + step
            if np.max(np.abs(step)) <= 1e-12 * (1.0 + np.max(np.abs(z))):
                break
        else:  # pragma: no cover - only non-linear loads iterate
            raise SimulationError(f"model {self.name!r}: steady state at {v0} m/s did not converge")
        x, u = z[:n], float(z[n])
        p = self._steady_parameters(u)
        y = self.system.outputs(np.zeros(1), x, p, self.system.derived(p))[0]
        outs = {k: float(v) for k, v in zip(self.structure.outputs, y, strict=True)}
        states = dict(zip(self.structure.state_names, map(float, x), strict=True))
        return SteadyState(self.name, v0, u, states, outs, self.signals, self.state_units)

    # -- linearisation -----------------------------------------------------------------
    def state_space(
        self,
        outputs=("vehicle_speed", "vehicle_acceleration"),
        *,
        vehicle_speed: float | None = None,
        energy_coordinates: bool = False,
    ):
        """The state-space model (``drivetrain.linear.StateSpace``) at steady motion.

        A = df/dx is the generated exact Jacobian at the steady state at
        `vehicle_speed` [m/s] (default 5 m/s; a linear model's matrices are the same
        at every speed; a driveline without a vehicle body at rest); B = df/dT_e,
        C = dy/dx and D = dy/dT_e are central differences, exact for the affine
        dependence of every model here on the engine torque and of its outputs on
        the states (to rounding, 1e-13 relative).  With `energy_coordinates` the
        states are scaled so that the stored energy is the sum of their squares
        (the fair basis for comparing mode shapes).
        """
        from drivetrain.linear import StateSpace

        unknown = [o for o in outputs if o not in self.structure.outputs]
        if unknown:
            raise ModelError(
                f"model {self.name!r} has no output {unknown[0]!r}; known: "
                f"{', '.join(self.structure.outputs)}"
            )
        if "vehicle_speed" in self.structure.outputs:
            ss0 = self.steady_state(5.0 if vehicle_speed is None else vehicle_speed)
            x0, te = ss0.state_vector, ss0.engine_torque
        else:  # no vehicle to hold at a speed (a test rig): at rest, without torque
            x0, te = np.zeros(self.n_states), 0.0
        cols = [self.structure.outputs.index(o) for o in outputs]
        _, _, A, B, C, D = self._linearised(x0, te, cols)
        ss = StateSpace(
            A, B, C, D,
            state_names=tuple(self.structure.state_names),
            input_names=("engine_torque",),
            output_names=tuple(outputs),
            state_units=tuple(self.structure.state_units[s] for s in self.structure.state_names),
            input_units=("N m",),
            output_units=tuple(self.structure.signals[o].unit for o in outputs),
            state_components=dict(self.structure.state_components),
        )
        return ss.in_energy_coordinates(self.energy_weights) if energy_coordinates else ss

    def __repr__(self) -> str:
        return (f"NumericModel({self.name!r}, vehicle={self.vehicle.name!r}, gear={self.gear}, "
                f"states={self.state_names})")


def numeric_model(name: str = "clutch-driveshaft", vehicle="textbook", gear: int = 1,
                  overrides: dict | None = None) -> NumericModel:
    """The numeric system of a named model, from its stored plan when there is one.

    Parameters are those of :func:`drivetrain.models.build_model`.

    A plan is stored per structure, not per parameter set: its key
    (:func:`drivetrain.models.plans.plan_key`) covers the model name, the gear (the
    plan names the gear's ratio, ``gearbox.ratios[<gear>]``), the structure of the
    set (which numbers are absent, zero or of which sign, and the engine map, which
    the generated torque law holds as numbers) and, as every cache key, the
    package's source and the library versions.  The plan's values are read from
    the parameter set at load (:meth:`StructurePlan.values`: attribute paths
    and scales) and its energy weights are generated functions of them, so a new
    ``--set`` value of a stiffness, damping, inertia, mass or ratio is served by
    the stored plan, without sympy.  A missing plan is made by building the model
    (and its equations, themselves cached per structure) and stored when the
    plan's sources reproduce the built model's values exactly.
    """
    from drivetrain.models.plans import plan_key
    from drivetrain.models.specs import MODEL_SPECS, model_spec
    from drivetrain.parameters import load_vehicle

    if name not in MODEL_SPECS:
        model_spec(name)
    params = load_vehicle(vehicle) if isinstance(vehicle, str) else vehicle
    if overrides:
        params = params.with_overrides(overrides)
    params.gear_ratio(gear)  # validates the gear before anything is read or built

    def build():
        from drivetrain.models.model import DrivelineModel

        return DrivelineModel(name, params, gear).numeric

    return served_numeric_model(plan_key("model plan", name, gear, params), params,
                                lambda sources: read_values(params, sources, name), build)


def served_numeric_model(key: str, vehicle, read, build, *, named: bool = True
                         ) -> NumericModel:
    """The numeric model of the plan stored under `key`, else `build()`'s, whose plan is
    then stored if its sources reproduce its values.

    Parameters
    ----------
    key : str
        The plan's cache key (a structure's).
    vehicle : VehicleParameters
        The parameter set of the model.
    read : callable
        ``read(parameter_sources)``: the values [SI] of a plan's (path, scale) sources;
        ModelError where a source is not there.
    build : callable
        Builds the model and returns its :class:`NumericModel` (sympy).
    named : bool
        As :class:`NumericModel` takes it, for a model served from the plan.

    Notes
    -----
    A plan that cannot be used (unreadable source, values that do not fit) is removed
    from the cache, and the model is built instead. A plan is kept only if it gives
    the built model's values from its sources alone.
    """
    from drivetrain.cache import discard_entry
    from drivetrain.models.plans import load_plan, store_plan

    plan = load_plan(ModelPlan, key)
    if plan is not None:
        try:
            return NumericModel(plan, vehicle, values=read(plan.structure.parameter_sources),
                                named=named)
        except (ValueError, KeyError, SyntaxError, AttributeError, ImportError,
                ModelError) as exc:
            discard_entry("plans", key, str(exc))
    numeric = build()
    try:
        reproduces = tuple(read(numeric.structure.parameter_sources)) == tuple(numeric.values)
    except ModelError:
        reproduces = False
    if reproduces:
        store_plan(key, numeric.plan)
    return numeric
