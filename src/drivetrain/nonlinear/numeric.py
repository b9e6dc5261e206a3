"""The numeric system of one structure (clutch phase) of a non-linear model.

Generated once per structure by the one code generator
(:func:`drivetrain.compiled.codegen.generate_source`, plain Python) from the
structure's symbolic equations with the manoeuvre's engine-torque law inside
(:func:`drivetrain.simulation.compiled.segment_torque_law`, the law of linear
models), the anti-jerk controller's law when there is one
(:func:`drivetrain.control.antijerk.anti_jerk_law`) and the friction law of the
slipping faces; the parameters are a runtime vector.

The integrated vector is ``[x, c, W]``: the structure's states, the controller's
states and the quadrature states of the energy bookkeeping (the work of every
source group and the energy absorbed by every dissipating group, in one layout for
all phases so that they carry across a change of structure).  Its one input is the
friction amplitude ``u`` [N m]: the faces' kinetic torque at the current clamp force,
signed by the slip direction for the exact stick-slip law (T_cl = u), unsigned for
the smooth law (T_cl = u tanh(slip / eps)); zero where the clutch is locked.

:func:`phase_plan` derives a structure's system once, as plain data
(:class:`PhasePlan`, stored with the model's plan in the cache directory by
:class:`~drivetrain.nonlinear.regimes.Regimes`); :class:`PhaseSystem` runs a plan
with the structure's parameter values, without sympy.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from drivetrain.cache import load_kernel_module
from drivetrain.errors import ModelError
from drivetrain.models.plans import PlanData, StructurePlan
from drivetrain.simulation.maneuvers import Segment, TorqueMode
from drivetrain.simulation.segments import SEGMENT_PARAMETERS, segment_values

__all__ = ["NonlinearPlan", "PhasePlan", "PhaseSystem", "KernelPlan", "phase_plan",
           "phase_kernel", "FRICTION_AMPLITUDE", "KERNEL_CLUTCH_PARAMETERS",
           "SMOOTHING_PARAMETER", "STORED_ENERGY"]

#: The input of the generated functions: the friction amplitude [N m].
FRICTION_AMPLITUDE = "clutch_friction_amplitude"
#: Runtime parameter of the smooth friction law: its smoothing speed eps [rad/s].
SMOOTHING_PARAMETER = "clutch_smoothing_speed"
#: Output holding the energy in the springs and inertias [J] (not a signal).
STORED_ENERGY = "stored_energy"

_STEADY = Segment(0.0, 1.0, TorqueMode.STEADY)


@dataclass(frozen=True)
class PhasePlan(PlanData):
    """The numeric system of one structure as plain data (no sympy objects).

    What :class:`PhaseSystem` needs besides the parameter values, which are read from
    the structure's bindings when it is loaded (one plan serves every value of its
    structure).

    Attributes
    ----------
    structure : StructurePlan
        The structure: its states ``x``, its own outputs (signals) and their
        signals, its parameters in the order of the parameter vector and where each
        value comes from (the path and scale of its binding, read by
        :class:`~drivetrain.nonlinear.regimes.Regimes` from the vehicle set or the
        model's non-linear elements).
    momenta : tuple of int
        Indices of the states that are momenta of inertias (``p``).
    output_names : tuple of str
        Outputs of the generated functions (see :class:`PhaseSystem`).
    nc, nw : int
        Numbers of controller and quadrature states.
    input_groups, dissipation_groups : tuple of str
        The structure's own source and dissipating groups.
    slots : tuple of int
        Quadrature state of each of those groups in the model's layout.
    inertias : tuple of str
        I element names; the module's constants are their inertias [kg m^2], then
        d flow / d state, row by row (:attr:`PhaseSystem.flow_matrix`).
    n_control : int
        Number of controller parameters in the vector.
    smooth : bool
        True for the smooth friction law (its eps is the last parameter).
    source : str
        Source of the generated plain module.
    """

    structure: StructurePlan
    momenta: tuple[int, ...]
    output_names: tuple[str, ...]
    nc: int
    nw: int
    input_groups: tuple[str, ...]
    dissipation_groups: tuple[str, ...]
    slots: tuple[int, ...]
    inertias: tuple[str, ...]
    n_control: int
    smooth: bool
    source: str

    WHAT = "phase plan"

    def check(self) -> str | None:
        if self.output_names[:len(self.structure.outputs)] != self.structure.outputs:
            return "the module's outputs are not the structure's"
        return None


@dataclass(frozen=True)
class NonlinearPlan(PlanData):
    """The plans of a non-linear model's structures, as one stored entry.

    Attributes
    ----------
    inputs, losses : tuple of str
        The energy layout over all phases: source and dissipating groups.
    phases : dict of str to PhasePlan
        Clutch phase (``ClutchPhase.value``) -> the plan of its structure.
    """

    WHAT = "non-linear plan"

    inputs: tuple[str, ...]
    losses: tuple[str, ...]
    phases: dict[str, PhasePlan]


@dataclass(frozen=True)
class KernelPlan(PlanData):
    """A structure's compiled kernels (:func:`phase_kernel`) as plain data: the names of
    the system's states, parameters, outputs and monitors, and the generated module's
    source, so that a later process loads the kernels without sympy."""

    WHAT = "kernel plan"

    state_names: tuple[str, ...]
    param_names: tuple[str, ...]
    output_names: tuple[str, ...]
    monitor_names: tuple[str, ...]
    source: str

    @classmethod
    def of(cls, system) -> KernelPlan:
        """The plan of a :class:`~drivetrain.compiled.CompiledSystem`."""
        return cls(system.state_names, system.param_names, system.output_names,
                   system.monitor_names, system.source)

    def load(self):
        """The :class:`~drivetrain.compiled.CompiledSystem` (numba loads its machine
        code from the cache where it compiled it before)."""
        from drivetrain.compiled.system import CompiledSystem

        module = load_kernel_module(self.source)
        return CompiledSystem(module, self.state_names, self.param_names, self.output_names,
                              self.monitor_names, self.source)


def _phase_equations(model, nonlinear_energy, layout, engine_map, smoothing_speed=None,
                     control=None) -> dict:
    """The symbolic system of one structure (sympy: its equations, energy and laws) and
    what its plan records of it; the arguments are those of :func:`phase_plan`, which
    generates the plain module of the system and :func:`phase_kernel` the compiled
    one."""
    import sympy as sp

    from drivetrain.bondgraph import symbol
    from drivetrain.components.clutch_friction import FRICTION_TORQUE_SIGNAL
    from drivetrain.control.antijerk import CONTROL_PARAMETERS, anti_jerk_law
    from drivetrain.models.model import ENGINE_TORQUE
    from drivetrain.nonlinear.energy import energy_expressions
    from drivetrain.simulation.compiled import segment_torque_law

    eq = model.equations
    states = list(eq.states)
    friction = symbol(FRICTION_TORQUE_SIGNAL)
    extra = [u.name for u in eq.inputs if u not in (ENGINE_TORQUE, friction)]
    if extra:
        raise ModelError(f"model inputs {extra} are not supplied by the simulation")
    energy = energy_expressions(eq, nonlinear_energy)
    input_groups = energy.groups("input")
    dissipation_groups = energy.groups("dissipated")
    inputs, losses = layout
    slots = [inputs.index(g) for g in input_groups]
    slots += [len(inputs) + losses.index(g) for g in dissipation_groups]

    outs = model.outputs
    omega = outs["engine_speed"]
    demand = segment_torque_law(omega, engine_map)
    cb = symbol(SEGMENT_PARAMETERS[-1])
    model_params = sorted(model.parameter_values, key=lambda s: s.name)
    params = model_params + [symbol(n) for n in SEGMENT_PARAMETERS]
    ctrl_states, ctrl_rhs, torque = [], [], demand
    if control is not None:
        torque, ctrl_states, ctrl_rhs = anti_jerk_law(
            control, demand, omega, outs["wheel_speed"], -cb * omega,
            engine_map.governed_sympy_expr(omega, sp.Integer(100), cb),
        )
        params += [symbol(n) for n in CONTROL_PARAMETERS]
    amplitude = symbol(FRICTION_AMPLITUDE)
    t_cl = amplitude
    if smoothing_speed is not None:
        eps = symbol(SMOOTHING_PARAMETER)
        t_cl = amplitude * sp.tanh((omega - outs["clutch_disc_speed"]) / eps)
        params.append(eps)
    slipping = friction in eq.inputs
    sub = {ENGINE_TORQUE: torque, friction: t_cl}

    def num(e):
        return sp.sympify(e).xreplace(sub)

    ins, dis = energy.grouped("input"), energy.grouped("dissipated")
    powers = [ins.get(g, sp.Integer(0)) for g in inputs]
    powers += [dis.get(g, sp.Integer(0)) for g in losses]
    work = [symbol(f"energy_work_{k}") for k in range(len(powers))]
    rhs = [num(e) for e in eq.rhs] + ctrl_rhs + [num(e) for e in powers]
    outputs = {name: num(e) for name, e in outs.items()}
    outputs["engine_torque"] = torque
    outputs["engine_torque_demand"] = demand
    outputs["clutch_friction_torque"] = t_cl if slipping else sp.Integer(0)
    outputs[STORED_ENERGY] = energy.stored
    groups = {}
    if "clutch_disc_speed" in outs:
        # the quantities the clutch's events watch: slip speed, interface torque
        groups["events"] = [omega - outs["clutch_disc_speed"],
                            num(outs["clutch_interface_torque"])]
    # the state mapping between phases: each inertia and the derivatives of its flow
    # (linear in the momenta), as parameter-only constants of the module
    inertias, rows = [], []
    for name, el in eq.graph.elements.items():
        if el.kind != "I":
            continue
        b = eq.graph.bonds_of(name)[0]
        flow = sp.sympify((1 if b.head == name else -1) * eq.flows[b.index])
        rows += [sp.diff(flow, s) for s in states]
        inertias.append((name, sp.sympify(el.value)))
    constants = [v for _, v in inertias] + rows
    return {
        "states": states + ctrl_states + work, "params": params, "rhs": rhs,
        "outputs": outputs, "amplitude": amplitude, "groups": groups,
        "constants": constants, "plan": dict(
            structure=model.structure_plan,
            momenta=tuple(j for j, info in enumerate(eq.state_info) if info.kind == "p"),
            nc=len(ctrl_states),
            nw=len(powers),
            input_groups=tuple(input_groups),
            dissipation_groups=tuple(dissipation_groups),
            slots=tuple(slots),
            inertias=tuple(n for n, _ in inertias),
            n_control=0 if control is None else len(CONTROL_PARAMETERS),
            smooth=smoothing_speed is not None,
        ),
    }


def phase_plan(model, nonlinear_energy, layout, engine_map, smoothing_speed=None,
               control=None) -> PhasePlan:
    """Derive the plan of one structure (sympy: its equations, energy and laws).

    Parameters
    ----------
    model : DrivelineModel
        One structure (clutch phase) of a non-linear model.
    nonlinear_energy : dict
        C element name -> stored energy expression (see
        :func:`drivetrain.nonlinear.energy.energy_expressions`).
    layout : tuple of (list of str, list of str)
        Source groups and dissipating groups of the model's quadrature states.
    engine_map : EngineTorqueMap
    smoothing_speed : float or None
        The smooth friction law's eps [rad/s]; None for the exact law.
    control : tuple or None
        :attr:`AntiJerkController.structure` of the controller in the loop.

    Raises
    ------
    ModelError
        If the structure has inputs the simulation does not supply.
    """
    from drivetrain.compiled.system import _cached_source, symbolic_system
    from drivetrain.simulation.compiled import TIME

    e = _phase_equations(model, nonlinear_energy, layout, engine_map, smoothing_speed,
                         control)
    symbolic, names = symbolic_system(
        e["states"], e["params"], e["rhs"], e["outputs"], time=TIME,
        inputs=[e["amplitude"]], groups=e["groups"], constants=e["constants"],
    )
    # no Jacobian: LSODA, Radau and BDF run as fast on their own difference
    # quotients (benchmarks/bench_nonlinear.py), and deriving it was four fifths
    # of the generation (docs/architecture.md)
    source = _cached_source(symbolic, compiled=False, jacobian=False)
    return PhasePlan(output_names=tuple(names[2]), source=source, **e["plan"])


#: The parameters a phase's compiled kernel takes after its plan's (in this order):
#: the friction amplitude at full clamp force [N m] (signed by the slip direction for
#: the exact law), the static capacity at full clamp force [N m], the start of the
#: segment t0 [s] and the clutch engagement on it as a cubic in t - t0 (e0 [-],
#: e1 [1/s], e2 [1/s^2], e3 [1/s^3]; see :meth:`Launch.engagement_polynomial`).
KERNEL_CLUTCH_PARAMETERS = (FRICTION_AMPLITUDE, "clutch_static_capacity",
                            "clutch_engagement_t0", "clutch_engagement_0",
                            "clutch_engagement_1", "clutch_engagement_2",
                            "clutch_engagement_3")


def phase_kernel(model, nonlinear_energy, layout, engine_map, smoothing_speed=None,
                 control=None):
    """The compiled kernels (:class:`~drivetrain.compiled.CompiledSystem`) of one
    structure, for the compiled solvers: the system of its plan (the arguments are
    :func:`phase_plan`'s; the same states and outputs; the parameters those of the
    plan, then :data:`KERNEL_CLUTCH_PARAMETERS`).

    Where the structure has a clutch, its events watch three quantities (group
    ``events``): the slip speed [rad/s] (a slipping clutch sticks where it reaches
    zero) and the torque of the faces less and plus the static capacity at the
    current clamp force [N m] (a locked one breaks away where either changes sign).
    The friction amplitude is the full clamp force's times the engagement, so a
    launch's pedal release runs inside the kernel.
    """
    import sympy as sp

    from drivetrain.bondgraph import symbol
    from drivetrain.compiled.system import compile_system
    from drivetrain.simulation.compiled import TIME

    e = _phase_equations(model, nonlinear_energy, layout, engine_map, smoothing_speed,
                         control)
    # the plan's input, the amplitude, is the kernel's parameter at full clamp force
    amplitude, capacity, t0, *c = (symbol(n) for n in KERNEL_CLUTCH_PARAMETERS)
    tau = TIME - t0
    engaged = c[0] + tau * (c[1] + tau * (c[2] + tau * c[3]))
    scaled = {amplitude: amplitude * engaged}
    events = []
    if "events" in e["groups"]:
        slip, torque = e["groups"]["events"]
        events = [slip, torque - capacity * engaged, torque + capacity * engaged]
    return compile_system(
        e["states"], e["params"] + [amplitude, capacity, t0, *c],
        [sp.sympify(r).xreplace(scaled) for r in e["rhs"]],
        {n: sp.sympify(v).xreplace(scaled) for n, v in e["outputs"].items()},
        time=TIME, events=events,
    )


class PhaseSystem:
    """Generated right-hand side, outputs, powers and event quantities of a structure.

    Parameters
    ----------
    plan : PhasePlan
        The structure's numeric system (:func:`phase_plan`).
    values : sequence of float
        The structure's parameter values [SI], one per ``plan.structure.params``.
    smoothing_speed : float or None
        The smooth friction law's eps [rad/s] (a plan with ``smooth``); None for the
        exact law.

    Attributes
    ----------
    n : int
        Number of the structure's states (``x``).
    nc, nw : int
        Numbers of controller and quadrature states.
    state_names : list of str
        The structure's states.
    input_groups, dissipation_groups : list of str
        The structure's own source and dissipating groups.
    output_names : tuple of str
        Outputs of the generated functions: the structure's outputs, then
        ``engine_torque``, ``engine_torque_demand``, ``clutch_friction_torque`` and
        :data:`STORED_ENERGY`.

    Raises
    ------
    ValueError
        If the plan and its module or the values do not match (a damaged cache entry).
    """

    def __init__(self, plan: PhasePlan, values, smoothing_speed=None):
        self.plan = plan
        self.state_names = list(plan.structure.state_names)
        self.n = len(self.state_names)
        self.nc, self.nw = plan.nc, plan.nw
        self.input_groups = list(plan.input_groups)
        self.dissipation_groups = list(plan.dissipation_groups)
        self.slots = list(plan.slots)
        self._base = [float(v) for v in values]
        if len(self._base) != len(plan.structure.params):
            raise ValueError("not a phase plan: a value for each parameter is missing")
        if plan.smooth != (smoothing_speed is not None):
            raise ValueError("not a phase plan of this friction law")
        self._n_control = plan.n_control
        self._smoothing = [] if smoothing_speed is None else [float(smoothing_speed)]
        self.module = load_kernel_module(plan.source)
        self.output_names = plan.output_names
        self.n_all = self.n + self.nc + self.nw
        n_params = len(self._base) + len(SEGMENT_PARAMETERS) + self._n_control + len(
            self._smoothing)
        n_const = len(plan.inertias) * (1 + self.n)
        if ((self.module.NX, self.module.NP, self.module.NOUT, self.module.NCONST)
                != (self.n_all, n_params, len(self.output_names), n_const)):
            raise ValueError("not a phase plan: the module does not match it")
        self._column = {n: i for i, n in enumerate(self.output_names)}

    # -- parameters ---------------------------------------------------------------------
    def parameters(self, segment: Segment, steady_torque: float, braking: float,
                   control_values=()) -> list[float]:
        """The parameter vector in a manoeuvre segment."""
        return (self._base + segment_values(segment, steady_torque, braking)
                + list(control_values) + self._smoothing)

    def derived(self, p) -> list[float]:
        """The derived parameters q of a parameter vector (once per segment)."""
        q = [0.0] * self.module.NQ
        self.module.derive(p, q)
        return q

    # -- at one point ----------------------------------------------------------------------
    def derivatives(self, t, y, u, p, q) -> list[float]:
        """d[x, c, W]/dt at time t [s], integrated vector y and friction amplitude u."""
        out = [0.0] * self.n_all
        self.module._rhs(t, y, [u], p, q, out)
        return out

    def event_values(self, t, y, u, p, q) -> tuple[float, float]:
        """(slip speed [rad/s], interface torque [N m]) of a model with clutch friction."""
        out = [0.0, 0.0]
        self.module._group_events(t, y, [u], p, q, out)
        return out[0], out[1]

    def outputs(self, t, Y, U, p, q) -> dict[str, np.ndarray]:
        """Every output at times ``t`` (m), vectors ``Y`` (n_all x m), amplitudes ``U`` (m)."""
        t = np.asarray(t, dtype=float).reshape(-1)
        m = t.size
        Y = np.asarray(Y, dtype=float).reshape(-1, m)
        if Y.shape[0] < self.n_all:
            Y = np.vstack([Y, np.zeros((self.n_all - Y.shape[0], m))])
        U = np.broadcast_to(np.asarray(U, dtype=float), (m,))
        out = [[0.0] * len(self.output_names) for _ in range(m)]
        self.module._outputs_block(t.tolist(), 0, Y.tolist(), [U.tolist()], m, p, q, out)
        values = np.array(out, dtype=float).reshape(m, len(self.output_names))
        return {n: values[:, i].copy() for i, n in enumerate(self.output_names)}

    # -- at given torques (no controller) -----------------------------------------------
    def _steady(self, engine_torque: float):
        p = self.parameters(_STEADY, engine_torque, 0.0, [0.0] * self._n_control)
        return p, self.derived(p)

    def rhs(self, x, u) -> list[float]:
        """dx/dt at states ``x``, engine torque ``u[0]`` and friction amplitude ``u[1]``."""
        p, q = self._steady(float(u[0]))
        y = [float(v) for v in x] + [0.0] * (self.n_all - self.n)
        return self.derivatives(0.0, y, float(u[1]), p, q)[: self.n]

    def powers(self, x, u) -> list[float]:
        """Input powers by group, then dissipated powers by group [W] (as :meth:`rhs`)."""
        p, q = self._steady(float(u[0]))
        y = [float(v) for v in x] + [0.0] * (self.n_all - self.n)
        d = self.derivatives(0.0, y, float(u[1]), p, q)
        return [d[self.n + self.nc + k] for k in self.slots]

    def output(self, name: str, x, u=(0.0, 0.0)) -> float:
        """One output at states ``x`` and inputs ``u`` (as :meth:`rhs`)."""
        if name not in self._column:
            raise ModelError(f"model has no output {name!r}")
        p, q = self._steady(float(u[0]))
        return float(self.outputs([0.0], np.asarray(x, float)[:, None], [u[1]], p, q)[name][0])

    def stored(self, x) -> float:
        """Energy in the springs and inertias [J]."""
        return self.output(STORED_ENERGY, x)

    # -- linear pieces ---------------------------------------------------------------------
    @cached_property
    def flow_matrix(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """(I element names, inertias, d flow / d state) for the state mapping.

        The flow of every inertia is linear in the momenta; row ``i`` holds the
        derivatives of inertia ``i``'s flow with respect to each state (the module's
        constants at the structure's values).
        """
        p, _ = self._steady(0.0)
        c = [0.0] * self.module.NCONST
        self.module._constants(p, c)
        k = len(self.plan.inertias)
        rows = np.array(c[k:], dtype=float).reshape(k, self.n)
        return list(self.plan.inertias), np.array(c[:k], dtype=float), rows

    def flows(self, x) -> np.ndarray:
        """Flow of every inertia (order of :attr:`flow_matrix`) at states ``x``."""
        return self.flow_matrix[2] @ np.asarray(x, dtype=float)
