"""The regimes of a driveline model: lash, clutch engagement, damper springs, pulsation.

A model with regimes is a :class:`~drivetrain.models.DrivelineModel` that holds a
:class:`Regimes` (``model.regimes``; None for a linear model). The regimes keep one
bond-graph structure per clutch phase (:class:`ClutchPhase`): ``LOCKED`` always, and
``SLIPPING`` when the clutch can slip. Each structure is one of the chapter's models
with components added or laws replaced, derived by the same engine. Non-linear laws
are piecewise smooth; :mod:`drivetrain.nonlinear.elements` describes their regimes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from drivetrain.components.backlash import Backlash, BacklashParameters, resolve_backlash
from drivetrain.components.base import SIDES
from drivetrain.components.clutch_friction import (
    ClutchFriction,
    ClutchFrictionParameters,
    ClutchPhase,
)
from drivetrain.components.damper_spring import DamperSpringParameters
from drivetrain.components.dual_mass import DualMassFlywheel, DualMassFlywheelParameters
from drivetrain.errors import ModelError, ParameterError, SimulationError
from drivetrain.models.specs import model_spec
from drivetrain.models.steady import SteadyState
from drivetrain.nonlinear.elements import LashElement, NonlinearElement, SpringStagesElement
from drivetrain.nonlinear.numeric import PhaseSystem
from drivetrain.nonlinear.pulsation import CRANK_ANGLE_STATE, EnginePulsation
from drivetrain.parameters import VehicleParameters, load_vehicle

if TYPE_CHECKING:
    import sympy as sp

    from drivetrain.models import DrivelineModel

__all__ = ["Regimes", "build_with_elements", "model_with_regimes", "regime_model", "CLUTCH"]

#: Key of the clutch in regime reports.
CLUTCH = "clutch"

#: The resolved lash's attribute at each source ``lash.<location>.<name>``.
_LASH_VALUES = {"width": "width", "contact_stiffness": "stiffness",
                "contact_damping": "damping"}


@dataclass(frozen=True)
class _Config:
    lash: tuple[tuple[str, BacklashParameters], ...]
    clutch_friction: ClutchFrictionParameters | None
    clutch_spring: DamperSpringParameters | None
    dual_mass: DualMassFlywheelParameters | None
    dual_mass_spring: DamperSpringParameters | None
    pulsation: EnginePulsation | None


class Regimes:
    """The regimes of one of the chapter's models with non-linear elements: the
    elements, the clutch phases and one structure per phase (``model.regimes``).

    A model with regimes is built by :func:`drivetrain.models.build_model` with its
    non-linear elements (``lash=...``, ``clutch_friction=...``);
    :func:`regime_model` gives a linear named model regimes.

    Attributes
    ----------
    name : str
        Base model name (``clutch-driveshaft``, ...).
    vehicle : VehicleParameters
    gear : int
    elements : tuple of NonlinearElement
        Lash and multi-stage springs, with their regimes.
    clutch_friction : ClutchFrictionParameters or None
        Dry friction of the clutch faces; with it the clutch can slip.
    pulsation : EnginePulsation or None
        Firing-order harmonics of the engine torque.
    """

    def __init__(self, name: str, vehicle: VehicleParameters, gear: int, config: _Config):
        model_spec(name)
        vehicle.gear_ratio(gear)
        self.name = name
        self.vehicle = vehicle
        self.gear = gear
        self._config = config
        self.lash = dict(config.lash)
        self.clutch_friction = config.clutch_friction
        self.clutch_spring = config.clutch_spring
        self.dual_mass = config.dual_mass
        self.pulsation = config.pulsation
        self._lash_components: dict[str, Backlash] = {}
        self.elements = self._elements()
        self._phase_models: dict[tuple, DrivelineModel] = {}
        self._plans: dict[tuple | None, tuple] = {}
        self._regime_models: dict[tuple, object] = {}
        self._compiled: dict[tuple, PhaseSystem] = {}
        self._kernels: dict[tuple, object] = {}
        # a structure without a stored plan is derived here, so that errors show at
        # build time
        self._phase_plans(None)

    @property
    def config(self):
        """The non-linear configuration the regimes were built from (lash, clutch faces,
        springs, dual-mass flywheel, pulsation): what makes another model of them with
        other values (:class:`drivetrain.sweep.regimes.RegimeSweepSpec`)."""
        return self._config

    # -- what the model with these regimes has (drivetrain.models.Model) ----------------
    @property
    def state_names(self) -> list[str]:
        """States of the first clutch phase (the structure of steady motion and of
        ``initial_state``) in order."""
        return list(self.compiled(self.phases[0]).state_names)

    @property
    def state_units(self) -> dict[str, str]:
        """SI unit of each state of :attr:`state_names`."""
        return dict(self.compiled(self.phases[0]).plan.structure.state_units)

    @property
    def output_names(self) -> tuple[str, ...]:
        """The outputs of the first clutch phase's structure, in order."""
        return tuple(self.compiled(self.phases[0]).plan.structure.outputs)

    @property
    def signals(self) -> dict:
        """What each output of :attr:`output_names` is (unit, meaning)."""
        return dict(self.compiled(self.phases[0]).plan.structure.signals)

    def state_space(
        self,
        outputs=("vehicle_speed", "vehicle_acceleration"),
        *,
        vehicle_speed: float | None = None,
        energy_coordinates: bool = False,
    ):
        """The state-space model in the regimes of steady motion at `vehicle_speed`
        [m/s] (default 5 m/s): :meth:`linearise` there, its ``state_space``.

        Each non-linear law is replaced by its law in the regime of the steady state
        (lash on the flank that carries the torque, a spring stage); the pulsating
        part of the engine torque and the crank angle are left out. With
        `energy_coordinates` the states are scaled by the energy weights of the
        springs and inertias in those regimes
        (:meth:`drivetrain.linear.StateSpace.in_energy_coordinates`).
        """
        speed = 5.0 if vehicle_speed is None else vehicle_speed
        if self.phases[0] is ClutchPhase.LOCKED:
            # the locked structure with each law of its steady regime is a linear model
            # of its own, whose numeric system the steady state already solved
            # (sympy-free where its plan is stored); the clutch's slipping structure
            # needs the symbolic linearisation, with the friction torque as an input
            regimes = self.steady_regimes(speed)
            num = self._regime_model({el.label: regimes[el.label] for el in self.elements})
            return num.state_space(outputs, vehicle_speed=speed,
                                   energy_coordinates=energy_coordinates)
        lin = self.linearise(vehicle_speed=speed, outputs=outputs)
        if not energy_coordinates:
            return lin.state_space
        regimes = {el.label: lin.regimes[el.label] for el in self.elements}
        weights = self.phase_model(lin.phase, regimes, pulsation=False).energy_weights()
        return lin.state_space.in_energy_coordinates(weights)

    # -- structure ------------------------------------------------------------------------
    @property
    def phases(self) -> tuple[ClutchPhase, ...]:
        """The clutch phases this model has."""
        if self.clutch_friction is None:
            return (ClutchPhase.LOCKED,)
        if self.clutch_friction.smoothing_speed is not None:
            return (ClutchPhase.SLIPPING,)
        return (ClutchPhase.LOCKED, ClutchPhase.SLIPPING)

    @property
    def exact_stick_slip(self) -> bool:
        """True when the clutch switches between locked and slipping structures."""
        return len(self.phases) == 2

    @property
    def superset_phase(self) -> ClutchPhase:
        """The phase with the most states (the layout of result states)."""
        return self.phases[-1]

    def _elements(self) -> tuple[NonlinearElement, ...]:
        spec = model_spec(self.name)
        out: list[NonlinearElement] = []
        d = self.vehicle.driveshaft
        for location, params in self.lash.items():
            sides = SIDES if (location == "driveshaft" and spec.split) else ("",)
            axle = resolve_backlash(
                location, params, shaft_stiffness=d.stiffness, shaft_damping=d.damping
            )
            self._lash_components[location] = axle
            for side in sides:
                comp = axle.for_side(side) if side else axle
                out.append(LashElement(comp.name, location, comp))
        if self.clutch_spring is not None:
            if not spec.clutch:
                raise ModelError(
                    f"model {self.name!r} has a rigid clutch; a multi-stage clutch spring "
                    "needs a model with the clutch compliance"
                )
            out.append(SpringStagesElement("clutch_spring", "clutch.spring", self.clutch_spring))
        stages = self.dual_mass_stages
        if stages is not None:
            out.append(SpringStagesElement("dual_mass_spring", "dual_mass.spring", stages))
        return tuple(out)

    @property
    def dual_mass_stages(self) -> DamperSpringParameters | None:
        """The arc spring's characteristic when it is not linear.

        The dual-mass flywheel's own two-stage spring (``second_stage_stiffness`` beyond
        ``stage_angle``, both ways) is the symmetric two-stage damper spring; a
        ``dual_mass_spring`` given to the builder replaces it.
        """
        dm = self.dual_mass
        if dm is None:
            return None
        if self._config.dual_mass_spring is not None:
            return self._config.dual_mass_spring
        if dm.two_stage:
            return DamperSpringParameters(
                stiffnesses=(dm.stiffness, dm.second_stage_stiffness),
                breakpoints=(dm.stage_angle,),
            )
        return None

    def assembly(
        self,
        phase: ClutchPhase = ClutchPhase.LOCKED,
        regimes: Mapping[str, str] | None = None,
        *,
        pulsation: bool = True,
    ):
        """The bond graph of one structure, optionally with each law of a regime.

        Parameters
        ----------
        phase : ClutchPhase
        regimes : mapping, optional
            Element label -> regime: its law is replaced by that regime's linear law.
        pulsation : bool
            Include the pulsating torque source and the crank angle state.
        """
        from drivetrain.bondgraph import Element
        from drivetrain.components.damper_spring import damper_spring_law
        from drivetrain.models.library import assemble_model
        from drivetrain.nonlinear.pulsation import add_pulsation

        engine_side = []
        if self.dual_mass is not None:
            engine_side.append(("dual_mass", DualMassFlywheel(self.dual_mass)))
        if self.clutch_friction is not None:
            engine_side.append(("clutch_friction", ClutchFriction(self.clutch_friction, phase)))
        asm = assemble_model(
            self.name, self.vehicle, self.gear, lash=self.lash or None, engine_side=engine_side
        )
        g = asm.graph
        # the stage laws are written here, so that law, regimes and energy agree
        for el in self.elements:
            if isinstance(el, SpringStagesElement):
                g.elements[el.spring] = Element(el.spring, "C", law=damper_spring_law(el.params))
        for el in self.elements:
            if regimes and el.label in regimes:
                for name, new in el.regime_elements(regimes[el.label]).items():
                    g.elements[name] = new
        if self.pulsation is not None and pulsation:
            add_pulsation(asm, self.pulsation)
        return asm

    def phase_model(
        self,
        phase: ClutchPhase = ClutchPhase.LOCKED,
        regimes: Mapping[str, str] | None = None,
        *,
        pulsation: bool = True,
    ) -> DrivelineModel:
        """The :class:`DrivelineModel` of one structure (cached).

        The locked structure exists for every model, also one whose clutch only ever
        slips (smooth friction): it gives the steady state.
        """
        key = (phase, tuple(sorted((regimes or {}).items())), pulsation)
        m = self._phase_models.get(key)
        if m is None:
            from drivetrain.models.model import DrivelineModel

            asm = self.assembly(phase, regimes, pulsation=pulsation)
            m = DrivelineModel(self.name, self.vehicle, self.gear, assembly=asm)
            self._phase_models[key] = m
        return m

    def _plan_key(self, kind: str, *parts: str) -> str:
        """The cache key of a plan of this model's structures, without building them.

        The model and gear, :func:`~drivetrain.models.plans.parameter_structure` of
        the vehicle set (engine map included), the non-linear configuration
        (:meth:`_config_structure`) and `parts`; as every cache key it also covers
        the package's source, which fixes how these assemble into graphs.
        """
        from drivetrain.cache import entry_key
        from drivetrain.models.plans import parameter_structure

        return entry_key("plans", kind, repr(self.name), repr(self.gear),
                         repr(parameter_structure(self.vehicle)),
                         repr(self._config_structure()), *parts)

    def _config_structure(self) -> tuple:
        """What of the non-linear configuration decides the graphs, not their values.

        The lash locations and, for each number of their parameters, of the clutch
        faces' and of the dual-mass flywheel's, whether it is absent, zero or of
        which sign (the values are read at the bindings' sources,
        :meth:`_source_value`); the spring stages and the pulsation by value, since
        their numbers are written into the laws; the non-linear elements' labels,
        springs and symbols.
        """
        from drivetrain.models.plans import number_structure

        def signs(params):
            if params is None:
                return None
            return tuple((f.name, number_structure(getattr(params, f.name)))
                         for f in fields(params))

        elements = []
        for el in self.elements:
            shape = el.component.symbols if isinstance(el, LashElement) else repr(el.params)
            elements.append((type(el).__name__, el.label, el.spring, shape))
        return (
            tuple((location, signs(p)) for location, p in self.lash.items()),
            signs(self.clutch_friction),
            signs(self.dual_mass),
            repr(self.clutch_spring),
            repr(self._config.dual_mass_spring),
            repr(self.pulsation),
            tuple(elements),
        )

    def _source_value(self, path: str, scale: float) -> float:
        """``value * scale`` of a binding's source `path` [SI].

        ``lash.<location>.width``, ``.contact_stiffness`` and ``.contact_damping`` are
        the resolved lash's (the location's default filled in);
        ``dual_mass_flywheel.<name>`` and ``clutch_friction.<name>`` the dual-mass
        flywheel's and the clutch faces' parameters; any other path a number of the
        vehicle set (:func:`~drivetrain.models.plans.value_at`).

        Raises
        ------
        ModelError
            If `path` names no number of these.
        """
        from drivetrain.models.plans import value_at

        section, _, name = path.partition(".")
        if section == "lash":
            location, _, name = name.partition(".")
            lash = self._lash_components.get(location)
            attribute = _LASH_VALUES.get(name)
            if lash is None or attribute is None:
                raise ModelError(f"model {self.name!r}: parameter source {path!r} is no lash's")
            return float(getattr(lash, attribute)) * scale
        owner = {"dual_mass_flywheel": self.dual_mass,
                 "clutch_friction": self.clutch_friction}.get(section)
        if owner is not None:
            value = getattr(owner, name, None)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ModelError(f"model {self.name!r}: parameter source {path!r} is not a "
                                 "number")
            return float(value) * scale
        return value_at(self.vehicle, path, self.name) * scale

    def _read_values(self, sources) -> list[float]:
        """The values of (path, scale) sources (:meth:`_source_value`)."""
        return [self._source_value(path, scale) for path, scale in sources]

    def _reproduces(self, sources, values) -> bool:
        """True when `sources` give exactly `values` (a plan is stored only then)."""
        try:
            return self._read_values(sources) == [float(v) for v in values]
        except ModelError:
            return False

    @property
    def _structures(self) -> tuple[ClutchPhase, ...]:
        # the locked structure also where the clutch only ever slips: it gives the
        # steady state
        return tuple(dict.fromkeys((ClutchPhase.LOCKED, *self.phases)))

    def plan_key(self, control: tuple | None = None) -> str:
        """The cache key of the model's plan (its phases' numeric systems as plain data)
        with a controller of structure `control` (:attr:`AntiJerkController.structure`).

        Equal for two models of the same structure, whatever their values, and made
        without assembling a graph: the model, gear and
        :func:`~drivetrain.models.system.parameter_structure` of the vehicle set, the
        structure of the non-linear configuration (:meth:`_config_structure`), the
        phases, the friction law and the controller.
        """
        friction = self.clutch_friction
        smooth = friction is not None and friction.smoothing_speed is not None
        return self._plan_key("nonlinear plan", repr([ph.value for ph in self._structures]),
                              repr(smooth), repr(control))

    def _phase_plans(self, control: tuple | None):
        """(energy layout, phase -> PhasePlan, phase -> values) with a controller of
        structure `control`.

        Read from the plan an earlier process stored for the same structures
        (:meth:`plan_key`; no graph, no symbolic derivation), the values from each
        parameter's source (:meth:`_source_value`); else derived from the phase
        models, the values their bindings', and stored when the sources give those
        values exactly.
        """
        hit = self._plans.get(control)
        if hit is not None:
            return hit
        from drivetrain.cache import discard_entry
        from drivetrain.models.plans import load_plan, store_plan
        from drivetrain.nonlinear.numeric import NonlinearPlan, phase_plan

        friction = self.clutch_friction
        smoothing = None if friction is None else friction.smoothing_speed
        structures = self._structures
        key = self.plan_key(control)
        stored = load_plan(NonlinearPlan, key)
        if stored is not None:
            try:
                plans = {ph: stored.phases[ph.value] for ph in structures}
                values = {ph: self._read_values(p.structure.parameter_sources)
                          for ph, p in plans.items()}
                hit = self._plans[control] = (
                    (list(stored.inputs), list(stored.losses)), plans, values)
                return hit
            except (KeyError, ModelError) as exc:
                discard_entry("plans", key, str(exc))
        from drivetrain.engine import EngineTorqueMap

        layout = self._derived_energy_layout()
        engine_map = EngineTorqueMap.from_vehicle(self.vehicle)
        plans = {
            ph: phase_plan(self.phase_model(ph), self.nonlinear_energy(), layout, engine_map,
                           smoothing, control)
            for ph in structures
        }
        values = {}
        for ph, plan in plans.items():
            bindings = self.phase_model(ph).assembly.bindings
            values[ph] = [bindings[n].value for n in plan.structure.params]
        if all(self._reproduces(plan.structure.parameter_sources, values[ph])
               for ph, plan in plans.items()):
            store_plan(key, NonlinearPlan(tuple(layout[0]), tuple(layout[1]),
                                          {ph.value: plan for ph, plan in plans.items()}))
        hit = self._plans[control] = (layout, plans, values)
        return hit

    def compiled(self, phase: ClutchPhase, control: tuple | None = None) -> PhaseSystem:
        """The generated numeric system of a phase (cached).

        Parameters
        ----------
        phase : ClutchPhase
        control : tuple, optional
            :attr:`AntiJerkController.structure` of a controller in the loop.
        """
        key = (phase, control)
        c = self._compiled.get(key)
        if c is None:
            _, plans, values = self._phase_plans(control)
            friction = self.clutch_friction
            c = PhaseSystem(plans[phase], values[phase],
                            None if friction is None else friction.smoothing_speed)
            self._compiled[key] = c
        return c

    def kernel(self, phase: ClutchPhase = ClutchPhase.LOCKED, control: tuple | None = None):
        """The compiled kernels of one phase's structure, for a compiled solver: the
        system of its plan with the clutch's engagement and events
        (:func:`drivetrain.nonlinear.numeric.phase_kernel`), read from the kernel plan
        an earlier process stored for the structure (no sympy), else derived and
        stored; numba's machine code is kept in the cache directory.

        Parameters
        ----------
        phase : ClutchPhase
            One of :attr:`phases`.
        control : tuple, optional
            :attr:`AntiJerkController.structure` of a controller in the loop.
        """
        if phase not in self.phases:
            raise ModelError(f"phase {phase.value!r} is not one of this model's "
                             f"({', '.join(p.value for p in self.phases)})")
        kernel = self._kernels.get((phase, control))
        if kernel is None:
            from drivetrain.models.plans import load_plan, store_plan
            from drivetrain.nonlinear.numeric import KernelPlan, phase_kernel

            # one kernel per structure, the values a runtime vector: the plan's key
            key = self._plan_key("kernel plan", repr(phase.value), repr(control))
            stored = load_plan(KernelPlan, key)
            if stored is not None:
                kernel = stored.load()
            else:
                from drivetrain.engine import EngineTorqueMap

                friction = self.clutch_friction
                kernel = phase_kernel(self.phase_model(phase), self.nonlinear_energy(),
                                      self.energy_layout,
                                      EngineTorqueMap.from_vehicle(self.vehicle),
                                      None if friction is None else friction.smoothing_speed,
                                      control)
                store_plan(key, KernelPlan.of(kernel))
            self._kernels[(phase, control)] = kernel
        return kernel

    @property
    def energy_layout(self) -> tuple[list[str], list[str]]:
        """(source groups, dissipating groups) of the quadrature states, over all phases."""
        return self._phase_plans(None)[0]

    def _derived_energy_layout(self) -> tuple[list[str], list[str]]:
        from drivetrain.nonlinear.energy import energy_expressions

        inputs: list[str] = []
        losses: list[str] = []
        for ph in self.phases:
            e = energy_expressions(self.phase_model(ph).equations, self.nonlinear_energy())
            inputs += [g for g in e.groups("input") if g not in inputs]
            losses += [g for g in e.groups("dissipated") if g not in losses]
        return inputs, losses

    def _regime_model(self, regimes: Mapping[str, str]):
        """The numeric system of the locked structure with each element's law of a regime
        (no pulsation): a :class:`~drivetrain.models.system.NumericModel` from the plan
        an earlier process stored for that structure (its values from each parameter's
        source, :meth:`_source_value`), else built and its plan stored when the
        sources give the built values exactly."""
        key = tuple(sorted(regimes.items()))
        hit = self._regime_models.get(key)
        if hit is not None:
            return hit
        from drivetrain.models.system import served_numeric_model

        hit = served_numeric_model(
            self._plan_key("regime model plan", repr(key)), self.vehicle, self._read_values,
            lambda: self.phase_model(ClutchPhase.LOCKED, regimes, pulsation=False).numeric,
            named=False,
        )
        self._regime_models[key] = hit
        return hit

    def nonlinear_energy(self) -> dict[str, sp.Expr]:
        """C element name -> stored energy of each non-linear spring."""
        from drivetrain.bondgraph import symbol

        return {el.spring: el.energy(symbol(el.state)) for el in self.elements}

    @cached_property
    def overall_ratio(self) -> float:
        """Engine speed / wheel speed when nothing slips, n_g n_f [-]."""
        return self.vehicle.overall_ratio(self.gear)

    # -- regimes ---------------------------------------------------------------------------
    def regimes_at(self, x, phase: ClutchPhase = ClutchPhase.LOCKED) -> dict[str, str]:
        """Regime of every non-linear element (and of the clutch) at states ``x``."""
        names = self.compiled(phase).state_names
        out = {}
        if self.clutch_friction is not None:
            out[CLUTCH] = phase.value
        for el in self.elements:
            out[el.label] = el.regime_of(float(np.asarray(x)[names.index(el.state)]))
        return out

    # -- state mapping ----------------------------------------------------------------------
    def map_state(self, x, source: ClutchPhase, target: ClutchPhase) -> np.ndarray:
        """States of ``target`` for the motion described by ``x`` in ``source``.

        Displacements and integrator states are carried by name; the momenta are the
        generalised momenta of the target structure,
        ``p = argmin sum_i I_i (f_i(p) - f_i)^2``, which for a rigid joining is the
        conservation of angular momentum (the inertias' speeds are equal at a lock-up
        event, so no energy is lost) and for a separation gives each inertia its own
        momentum at the common speed.
        """
        x = np.asarray(x, dtype=float)
        if source == target:
            return x.copy()
        src, dst = self.compiled(source), self.compiled(target)
        names_s, inertia_s, rows_s = src.flow_matrix
        names_d, inertia_d, rows_d = dst.flow_matrix
        flows = dict(zip(names_s, rows_s @ x, strict=True))
        f = np.array([flows[n] for n in names_d])
        out = np.zeros(dst.n)
        p_cols = list(dst.plan.momenta)
        A = rows_d[:, p_cols]
        M = A.T @ (inertia_d[:, None] * A)
        out[p_cols] = np.linalg.solve(M, A.T @ (inertia_d * f))
        for j in range(dst.n):
            if j in p_cols:
                continue
            name = dst.state_names[j]
            if name not in src.state_names:
                raise ModelError(f"state {name!r} of the {target.value} phase has no source value")
            out[j] = x[src.state_names.index(name)]
        return out

    # -- operating points --------------------------------------------------------------------
    def steady_state(self, vehicle_speed: float) -> SteadyState:
        """Steady motion at ``vehicle_speed`` [m/s] with the clutch locked.

        Each non-linear law is replaced by the linear law of a guessed regime (lash on
        its drive flank, a spring on its first drive stage) and the steady state of
        that model is computed; where the result lies in another regime the guess is
        updated, until it is consistent. The crank angle of a pulsating engine starts
        at zero.
        """
        guess = {el.label: _first_guess(el) for el in self.elements}
        seen = []
        for _ in range(12):
            ss = self._regime_model(guess).steady_state(vehicle_speed)
            new = {
                el.label: el.consistent_regime(ss.states[el.state], guess[el.label])
                for el in self.elements
            }
            if new == guess:
                break
            if new in seen:
                raise SimulationError(
                    f"no consistent steady state at {vehicle_speed} m/s: the lash is unloaded "
                    "(the transmitted torque is zero); start from an explicit state"
                )
            seen.append(guess)
            guess = new
        else:  # pragma: no cover - the stages are finite
            raise SimulationError(f"steady state at {vehicle_speed} m/s did not settle")
        locked = self.compiled(ClutchPhase.LOCKED)
        x = np.array([ss.states.get(n, 0.0) for n in locked.state_names])
        phase = self.phases[0]
        te = ss.engine_torque
        if phase != ClutchPhase.LOCKED:
            x = self.map_state(x, ClutchPhase.LOCKED, phase)
            x, te = self._smooth_friction_steady_state(x, te, vehicle_speed)
        structure = self.compiled(phase).plan.structure
        return SteadyState(
            self.name,
            ss.vehicle_speed,
            te,
            dict(zip(structure.state_names, map(float, x), strict=True)),
            ss.outputs,
            ss.signals,
            structure.state_units,
        )

    def _smooth_friction_steady_state(self, x0, te0, vehicle_speed):
        """Steady state of the slipping structure with the tanh friction law.

        The faces transmit the steady torque only with a small slip, ``eps
        artanh(T / T_k)``; starting from the locked steady state (no slip) the solution
        is a Newton step or two away.
        """
        from scipy.optimize import fsolve

        c = self.compiled(ClutchPhase.SLIPPING)
        f = self.clutch_friction
        tk = float(f.kinetic_torque(f.clamp_force))
        keep = [j for j, n in enumerate(c.state_names) if n != CRANK_ANGLE_STATE]

        def residual(z):
            x = x0.copy()
            x[keep] = z[:-1]
            # the generated system holds the tanh law: its input is the kinetic torque
            r = np.asarray(c.rhs(x, (z[-1], tk)))[keep]
            return np.append(r, c.output("vehicle_speed", x) - vehicle_speed)

        z, _, ok, msg = fsolve(residual, np.append(x0[keep], te0), full_output=True,
                               xtol=1e-13)
        if ok != 1:
            raise SimulationError(
                f"no steady state with the smooth clutch law at {vehicle_speed} m/s: {msg}"
            )
        x = x0.copy()
        x[keep] = z[:-1]
        return x, float(z[-1])

    def steady_regimes(self, vehicle_speed: float) -> dict[str, str]:
        """Regime of every element at the steady state at ``vehicle_speed`` [m/s]."""
        if (isinstance(vehicle_speed, bool) or not isinstance(vehicle_speed, int | float)
                or not np.isfinite(vehicle_speed) or vehicle_speed < 0):
            # backwards, each lash would sit on the other flank of a forward drive
            raise ParameterError(
                f"vehicle_speed = {vehicle_speed!r} m/s is not allowed; the regimes are "
                "those of steady forward motion, a finite speed >= 0")
        ss = self.steady_state(vehicle_speed)
        return self.regimes_at(ss.state_vector, self.phases[0])

    def linearise(self, states=None, **kwargs):
        """Linearise in the regimes of an operating point.

        See :func:`drivetrain.nonlinear.linearise` for the arguments.
        """
        from drivetrain.nonlinear.linearise import linearise_regimes

        return linearise_regimes(self, states, **kwargs)

    def standstill_state(self, engine_speed: float) -> np.ndarray:
        """Slipping-phase states of a vehicle at rest with the engine at ``engine_speed``.

        The engine (and a dual-mass flywheel) turns at ``engine_speed`` [rad/s];
        everything behind the clutch faces is at rest and every spring relaxed.
        """
        if self.clutch_friction is None:
            raise ModelError("a standing start needs a model with clutch_friction")
        if not np.isfinite(engine_speed) or engine_speed <= 0:
            raise ParameterError(f"idle_speed = {engine_speed!r} rad/s must be > 0")
        c = self.compiled(ClutchPhase.SLIPPING)
        names, inertias, rows = c.flow_matrix
        engine_side = {"engine", "dual_mass"}
        target = np.array(
            [engine_speed if n.split(".")[0] in engine_side else 0.0 for n in names]
        )
        x = np.zeros(c.n)
        p_cols = list(c.plan.momenta)
        A = rows[:, p_cols]
        M = A.T @ (inertias[:, None] * A)
        x[p_cols] = np.linalg.solve(M, A.T @ (inertias * target))
        return x

    def __repr__(self) -> str:
        parts = [f"{self.name!r}", f"vehicle={self.vehicle.name!r}", f"gear={self.gear}"]
        if self.lash:
            parts.append("lash=" + ",".join(f"{k}:{v.width:g}" for k, v in self.lash.items()))
        if self.clutch_friction is not None:
            parts.append("clutch_friction")
        if self.clutch_spring is not None:
            parts.append("clutch_spring")
        if self.dual_mass is not None:
            parts.append("dual_mass")
        if self.pulsation is not None:
            parts.append(f"pulsation({self.pulsation.cylinders} cyl)")
        return f"Regimes({', '.join(parts)})"


def regime_model(model, *, clutch_slip: bool = False, why: str = ""):
    """`model` as a model with regimes: the regime-switching loop runs it.

    Parameters
    ----------
    model : Model
        A model with regimes is itself; a named linear model (as
        :func:`drivetrain.models.build_model` builds it, or its numeric system) is the
        same design with regimes but no elements.
    clutch_slip : bool
        Give a clutch without friction faces those of :class:`ClutchFrictionParameters`
        (what a launch needs).
    why : str
        What needs the regimes, for the message of a refusal.

    Returns
    -------
    DrivelineModel
        With ``regimes`` set.

    Raises
    ------
    ParameterError
        For a custom driveline: drivetrain adds these elements to the named models only.
    """
    from drivetrain.models.specs import MODEL_NAMES

    regimes = getattr(model, "regimes", None)
    if regimes is None:
        if model.name not in MODEL_NAMES or not getattr(model, "named", False):
            raise ParameterError(
                f"model {model.name!r}: {why or 'regimes are needed'}, which drivetrain adds "
                f"to the named models ({', '.join(MODEL_NAMES)}) only"
            )
        regimes = Regimes(model.name, model.vehicle, model.gear,
                          _Config((), None, None, None, None, None))
    if clutch_slip and regimes.clutch_friction is None:
        config = replace(regimes.config, clutch_friction=ClutchFrictionParameters())
        regimes = Regimes(regimes.name, regimes.vehicle, regimes.gear, config)
    if regimes is getattr(model, "regimes", None):
        return model
    return model_with_regimes(regimes)


def model_with_regimes(regimes: Regimes):
    """The :class:`~drivetrain.models.DrivelineModel` that holds `regimes` (its
    structures are derived when asked for)."""
    from drivetrain.models.model import DrivelineModel

    return DrivelineModel(regimes.name, regimes.vehicle, regimes.gear, regimes=regimes)


def _first_guess(el: NonlinearElement) -> str:
    if isinstance(el, LashElement):
        return "positive_contact"
    return el.regime_of(0.0)


def build_with_elements(
    name: str = "clutch-driveshaft",
    vehicle: str | VehicleParameters = "textbook",
    gear: int = 1,
    overrides: dict | None = None,
    *,
    lash: Mapping[str, BacklashParameters | float] | None = None,
    clutch_friction: ClutchFrictionParameters | None = None,
    clutch_spring: DamperSpringParameters | None = None,
    dual_mass: DualMassFlywheelParameters | None = None,
    dual_mass_spring: DamperSpringParameters | None = None,
    pulsation: EnginePulsation | None = None,
) -> DrivelineModel:
    """One of the chapter's models with non-linear elements (what
    :func:`drivetrain.models.build_model` builds when it is given some).

    Parameters
    ----------
    name, vehicle, gear, overrides
        As for :func:`drivetrain.models.build_model`.
    lash : mapping, optional
        Location (``gearbox``, ``final_drive``, ``driveshaft``) -> lash width [rad]
        or :class:`BacklashParameters`.
    clutch_friction : ClutchFrictionParameters, optional
        Dry friction of the clutch faces: the clutch may slip (stick-slip with exact
        locking and unlocking, or a tanh law with ``smoothing_speed``).
    clutch_spring : DamperSpringParameters, optional
        Multi-stage characteristic of the clutch's damper springs (replaces k_C).
    dual_mass : DualMassFlywheelParameters, optional
        A dual-mass flywheel (:mod:`drivetrain.components.dual_mass`) between the engine
        and the clutch.
    dual_mass_spring : DamperSpringParameters, optional
        Multi-stage arc spring of the dual-mass flywheel instead of its own.
    pulsation : EnginePulsation, optional
        Firing-order harmonics of the engine torque.
    """
    if str(name).endswith(".toml"):
        from drivetrain.models.specs import MODEL_NAMES

        raise ParameterError(
            f"model {name!r} is a custom driveline: lash, clutch friction, damper "
            f"springs and pulsation are added to the named models ({', '.join(MODEL_NAMES)}) "
            "only"
        )
    model_spec(name)
    params = load_vehicle(vehicle) if isinstance(vehicle, str) else vehicle
    if overrides:
        params = params.with_overrides(overrides)
    lash_items = []
    for location, value in (lash or {}).items():
        if not isinstance(value, BacklashParameters):
            value = BacklashParameters(width=value)
        lash_items.append((location, value))
    if dual_mass_spring is not None and dual_mass is None:
        raise ParameterError("dual_mass_spring needs dual_mass")
    for label, obj, cls in (
        ("clutch_friction", clutch_friction, ClutchFrictionParameters),
        ("clutch_spring", clutch_spring, DamperSpringParameters),
        ("dual_mass", dual_mass, DualMassFlywheelParameters),
        ("dual_mass_spring", dual_mass_spring, DamperSpringParameters),
        ("pulsation", pulsation, EnginePulsation),
    ):
        if obj is not None and not isinstance(obj, cls):
            raise ParameterError(f"{label} must be {cls.__name__}, got {type(obj).__name__}")
    config = _Config(
        tuple(lash_items), clutch_friction, clutch_spring, dual_mass, dual_mass_spring, pulsation
    )
    return model_with_regimes(Regimes(name, params, gear, config))
