"""A driveline model: its bond graph, derived equations, parameter values and outputs."""

from __future__ import annotations

from dataclasses import replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from drivetrain.errors import ModelError
from drivetrain.models.specs import model_spec
from drivetrain.models.steady import SteadyState
from drivetrain.signals import (
    ACCELERATION,
    ANGLE,
    ANGULAR_MOMENTUM,
    ANGULAR_SPEED,
    DISPLACEMENT,
    FORCE,
    MOMENTUM,
    SPEED,
    TORQUE,
    Signal,
)

if TYPE_CHECKING:
    import sympy as sp

    from drivetrain.bondgraph import StateEquations
    from drivetrain.models.assembly import Assembly
    from drivetrain.parameters import VehicleParameters

# ENGINE_TORQUE is made on first use (the module's __getattr__)
__all__ = ["DrivelineModel", "SteadyState", "ENGINE_TORQUE", "signal_outputs"]  # noqa: F822


def __getattr__(name: str):
    # the engine-torque symbol is made on first use: a model with regimes served from
    # stored plans runs without sympy (drivetrain.nonlinear.regimes)
    if name == "ENGINE_TORQUE":
        return _engine_torque()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _engine_torque():
    """The engine-torque input symbol ``T_e``."""
    from drivetrain.bondgraph import symbol

    return symbol("T_e")


def structure_key(asm: Assembly) -> tuple:
    """A hashable key of an assembly's structure (elements, laws, bonds), memoised on it.

    Parameter values are not part of it: they are symbols in the graph.
    """
    key = getattr(asm, "_structure_key", None)
    if key is None:
        key = _signature(asm)
        asm._structure_key = key
    return key


def _signature(asm: Assembly) -> tuple:
    import sympy as sp

    g = asm.graph
    els = tuple((n, e.kind, sp.srepr(e.value), sp.srepr(e.law)) for n, e in g.elements.items())
    bonds = tuple((b.tail, b.head) for b in g.bonds)
    return (els, bonds, tuple(g.state_priority), tuple(sorted(g.integrators.items())))


def derive_equations(asm: Assembly) -> StateEquations:
    """The state equations of an assembly's structure, read from the cache directory if
    derived before.

    The symbolic derivation costs more than the rest of building a model, so the
    equations of each structure are kept in the cache directory
    (:mod:`drivetrain.cache`; sympy objects, so pickled).  A structure whose laws
    cannot be pickled is derived by every process. Within a process, a structure's
    equations are kept with it (:func:`drivetrain.models.structure.model_structure`).
    """
    from drivetrain.bondgraph import StateEquations
    from drivetrain.cache import discard_entry, entry_key, load_entry, store_entry

    key = entry_key("equations", repr(structure_key(asm)))
    eq = load_entry("equations", key)
    if isinstance(eq, StateEquations):
        return eq
    if eq is not None:
        discard_entry("equations", key, "not state equations")
    eq = asm.graph.equations()
    store_entry("equations", key, eq)
    return eq


def _named_assembly(name: str, vehicle: VehicleParameters, gear: int) -> Assembly:
    """The bond graph of a named model for a parameter set, assembled once per structure.

    The structure is what :func:`drivetrain.models.plans.parameter_structure` says
    of the set (which values are absent or zero, the engine map), with the model and
    the gear; a later set of the same structure only has its values read at the
    bindings' paths and scales, as a model plan reads them.  An assembly whose paths
    do not give back its own values exactly is not kept.
    """
    from drivetrain.cache import remember
    from drivetrain.models.assembly import Assembly
    from drivetrain.models.library import assemble_model
    from drivetrain.models.plans import parameter_structure, value_at

    def rebound(asm: Assembly, params: VehicleParameters) -> dict:
        return {s: replace(b, value=float(value_at(params, b.path, name)) * b.scale)
                for s, b in asm.bindings.items()}

    def build() -> tuple[VehicleParameters, Assembly] | None:
        asm = assemble_model(name, vehicle, gear)
        try:
            exact = rebound(asm, vehicle) == asm.bindings
        except ModelError:
            exact = False
        return (vehicle, asm) if exact else None

    kept = remember("named assemblies", (name, gear, parameter_structure(vehicle)), build,
                    limit=32)
    if kept is None:
        return assemble_model(name, vehicle, gear)
    first, template = kept
    if first is vehicle:
        return template
    asm = Assembly(template.graph, rebound(template, vehicle), template.signals,
                   template.components, template.links)
    asm._structure_key = structure_key(template)
    return asm


class DrivelineModel:
    """One of the chapter's models for a vehicle and a gear, linear or with regimes.

    Build with :func:`build_model`. The symbolic equations are derived once per
    model structure and shared between vehicles; parameter values are bound
    separately, so changing a stiffness does not re-derive anything.

    A model with non-linear elements (lash, clutch faces that slip, damper-spring
    stages, a pulsating engine) holds its :class:`~drivetrain.nonlinear.Regimes`:
    one structure per clutch phase, whose laws change regime at events of the
    solver's loop (:func:`drivetrain.simulation.simulate`). Its states, signals,
    steady states and state spaces are those of the regimes, served from their stored
    plans without sympy; its graph, equations and outputs are those of its first
    clutch phase's structure, derived on first use.

    Attributes
    ----------
    name : str
        Model name (``"clutch-driveshaft"``, ...).
    vehicle : VehicleParameters
        The parameter set.
    gear : int
        Selected gear.
    assembly : Assembly
        Bond graph, bindings (the parameter values and where each comes from) and
        signals.
    structure : ModelStructure
        What every model of the same structure shares, whatever its values: the
        equations, outputs, signals and state units
        (:mod:`drivetrain.models.structure`); the model is its structure and the
        values of its bindings.
    equations : StateEquations
        The derived state equations (symbolic).
    outputs : dict[str, sympy.Expr]
        Named outputs as functions of states and the engine torque ``T_e``.
    signals : dict[str, Signal]
        What each output is (element, variable, unit, display convention).
    named : bool
        True for a model as ``build_model(name, vehicle, gear)`` builds it; False for a
        custom chain, a variant of a named model's graph (``assembly`` given) and a
        model with regimes.
    regimes : Regimes or None
        The non-linear elements and clutch phases; None for a linear model.
    """

    named = False
    regimes = None

    def __init__(
        self,
        name: str,
        vehicle: VehicleParameters,
        gear: int = 1,
        *,
        assembly: Assembly | None = None,
        regimes=None,
    ):
        self.name = name
        self.spec = model_spec(name)
        self.vehicle = vehicle
        vehicle.gear_ratio(gear)  # validates the gear
        self.gear = gear
        if regimes is not None:
            if assembly is not None:
                raise ModelError("a model with regimes assembles its own structures; "
                                 "give regimes or an assembly, not both")
            # its structures are the regimes' (one per clutch phase): derived on first
            # use (assembly, equations, outputs below)
            self.regimes = regimes
            return
        # a caller may pass a variant of the named model's graph (lash, a friction
        # interface, a non-linear spring: see drivetrain.nonlinear)
        self.named = assembly is None
        self.assembly = _named_assembly(name, vehicle, gear) if assembly is None else assembly
        self._bind_structure()

    def _bind_structure(self) -> None:
        """Take the equations, outputs and signals of the assembly's structure, shared by
        every model of that structure (:func:`drivetrain.models.structure.model_structure`)."""
        from drivetrain.models.structure import model_structure

        self.structure = model_structure(self.assembly, self.spec.split)
        self.equations = self.structure.equations
        self.outputs, self.signals = dict(self.structure.outputs), dict(self.structure.signals)

    # -- a model with regimes: its first clutch phase's structure -----------------------
    @cached_property
    def _structure(self) -> DrivelineModel:
        regimes = self.regimes
        return regimes.phase_model(regimes.phases[0])

    @cached_property
    def structure(self):
        """The structure of the first clutch phase (a model with regimes)."""
        return self._structure.structure

    @cached_property
    def assembly(self) -> Assembly:
        """Bond graph, bindings and signals (a model with regimes: of its first clutch
        phase, with the non-linear laws)."""
        return self._structure.assembly

    @cached_property
    def equations(self) -> StateEquations:
        """The derived state equations (symbolic)."""
        return self._structure.equations

    @cached_property
    def outputs(self) -> dict:
        """Named outputs as functions of states and the engine torque ``T_e``."""
        return self._structure.outputs

    @cached_property
    def signals(self) -> dict[str, Signal]:
        """What each output is (a model with regimes: from its stored plan)."""
        return self.regimes.signals

    def _linear_only(self, what: str) -> None:
        """ModelError for `what` of a model with regimes (a linear model's only)."""
        if self.regimes is not None:
            raise ModelError(
                f"model {self.name!r} has regimes ({self.regimes!r}): {what} is a linear "
                "model's; a model with regimes has one numeric system per clutch phase and "
                "regime (model.regimes), and its state space is taken in the regimes of "
                "steady motion (model.state_space(vehicle_speed=...))"
            )

    # -- symbols and values --------------------------------------------------------
    @property
    def states(self) -> list[sp.Symbol]:
        """State symbols in order."""
        return self.equations.states

    @property
    def state_names(self) -> list[str]:
        """State names in order."""
        if self.regimes is not None:
            return self.regimes.state_names
        return self.equations.state_names()

    @property
    def elements(self) -> tuple:
        """The non-linear elements (lash, spring stages) with their regimes; empty for a
        linear model."""
        return () if self.regimes is None else self.regimes.elements

    @property
    def inputs(self) -> list[sp.Symbol]:
        """Input symbols (the engine torque ``T_e``)."""
        return self.equations.inputs

    @cached_property
    def batch(self):
        """The model's numerics over parameter variants (a :class:`BatchModel`).

        Kept with the model: its parameter layout and matrix functions serve every
        later compiled run and sweep of it.
        """
        self._linear_only("the batch numerics of a sweep")
        from drivetrain.models.batch import BatchModel

        return BatchModel(self)

    @cached_property
    def numeric(self):
        """The model's numeric system (:class:`drivetrain.models.system.NumericModel`).

        Generated once per model structure from the state equations and the one
        symbolic engine-torque law of the manoeuvre segments, with the parameters
        as a runtime vector; the steady states and time responses run on it.
        """
        self._linear_only("the numeric system")
        from drivetrain.cache import remember
        from drivetrain.compiled.plain import plain_system
        from drivetrain.engine import EngineTorqueMap
        from drivetrain.models.system import ModelPlan, NumericModel
        from drivetrain.simulation.compiled import TIME, maneuver_system
        from drivetrain.simulation.compiled import structure_key as system_key

        def build():
            engine_map = (None if self.vehicle is None
                          else EngineTorqueMap.from_vehicle(self.vehicle))
            params, rhs, outputs = maneuver_system(self, engine_map)
            return params, plain_system(self.states, params, rhs, outputs, time=TIME,
                                        constants=self.energy_weight_expressions())

        # the generated functions take the parameters as a runtime vector: one system
        # serves every parameter value of a structure (and engine map)
        params, system = remember("plain systems", system_key(self), build)
        plan = ModelPlan(structure=self.structure_plan, source=system.source)
        if plan.params != tuple(system.param_names):  # pragma: no cover - one order
            raise ModelError(f"model {self.name!r}: the generated system's parameters are "
                             "not in the order of the structure's")
        values = self.parameter_values
        return NumericModel(plan, self.vehicle, system,
                            values=[values[s] for s in params if s in values], named=self.named)

    @cached_property
    def structure_plan(self):
        """The model's structure as plain data
        (:class:`drivetrain.models.plans.StructurePlan`): its states, outputs and
        signals, its parameters by name and where each value comes from (the path and
        scale of its binding).  Every plan of a model holds it: the model plan of a
        command, the sweep plan of a sweep kernel, a clutch phase's plan."""
        self._linear_only("a structure's plain data (a clutch phase's: model.regimes)")
        from drivetrain.models.plans import StructurePlan

        bindings = self.assembly.bindings
        params = sorted(self.parameter_values, key=lambda s: s.name)
        return StructurePlan(
            model=self.name,
            gear=self.gear,
            state_names=tuple(self.state_names),
            state_units=dict(self.state_units),
            state_components={
                s.name: info.element.split(".")[0]
                for s, info in zip(self.states, self.equations.state_info, strict=True)
            },
            outputs=tuple(self.outputs),
            signals={n: self.signals[n] for n in self.outputs},
            params=tuple(s.name for s in params),
            parameter_sources=tuple((bindings[s.name].path, bindings[s.name].scale)
                                    for s in params),
        )

    @cached_property
    def parameters(self):
        """The parameter values by symbol, each with its unit and source
        (:class:`drivetrain.models.values.ParameterVector`); a model with regimes: those
        of its first clutch phase's structure."""
        from drivetrain.models.values import parameter_vector

        return parameter_vector(self.assembly, self._instances())

    def _instances(self) -> dict[str, str]:
        """A custom chain's instance names and their component types (none here)."""
        return {}

    @cached_property
    def parameter_values(self) -> dict[sp.Symbol, float]:
        """Parameter symbol -> value [SI]."""
        from drivetrain.bondgraph import symbol

        values = {symbol(k): b.value for k, b in self.assembly.bindings.items()}
        missing = [p.name for p in self.equations.parameters if p not in values]
        if missing:  # pragma: no cover - components bind every symbol they use
            raise ModelError(f"model {self.name!r}: unbound parameters {', '.join(missing)}")
        return values

    @cached_property
    def state_units(self) -> dict[str, str]:
        """SI unit of each state, from the signal that shares its element or its flow.

        A displacement has the unit of a twist or deflection signal of its spring; a
        momentum is [N m s] where the inertia's flow is an angular-speed signal and
        [N s] where it is a speed; the integral of a flow has the flow's length unit.
        """
        if self.regimes is not None:
            return self.regimes.state_units
        return dict(self.structure.state_units)

    @property
    def has_clutch_compliance(self) -> bool:
        """True when the model has the clutch spring."""
        return self.spec.clutch

    @property
    def has_driveshaft_compliance(self) -> bool:
        """True when the model has the driveshaft spring(s)."""
        return self.spec.driveshaft

    # -- numeric functions -------------------------------------------------------------
    def numeric_expressions(self, exprs: list[sp.Expr]) -> list[sp.Expr]:
        """Expressions with the parameter values substituted."""
        import sympy as sp

        vals = {k: sp.Float(v) for k, v in self.parameter_values.items()}
        return [sp.sympify(e).xreplace(vals) for e in exprs]

    def rhs(self, x, engine_torque: float) -> np.ndarray:
        """dx/dt at state ``x`` and engine torque [N m] (the model's numeric system)."""
        num = self.numeric
        p = num._steady_parameters(float(engine_torque))
        x = [float(v) for v in x]
        return np.asarray(num.system.rhs(0.0, x, p, num.system.derived(p)), dtype=float)

    def evaluate_outputs(self, x, engine_torque) -> dict[str, np.ndarray]:
        """Every output for states ``x`` (n, or n x N) and engine torque (scalar or N)."""
        num = self.numeric
        x = np.asarray(x, dtype=float)
        te = np.asarray(engine_torque, dtype=float)
        shape = np.broadcast(x[0], te).shape
        X = np.broadcast_to(x.reshape(len(x), -1), (len(x), max(1, int(np.prod(shape)))))
        T = np.broadcast_to(te.reshape(-1), (X.shape[1],))
        Y = np.empty((X.shape[1], len(num.output_names)))
        # the torque enters as the steady segment's parameter: one call per value
        for value in np.unique(T):
            cols = np.nonzero(T == value)[0]
            p = num._steady_parameters(float(value))
            Y[cols] = num.system.outputs(np.zeros(len(cols)), X[:, cols], p,
                                         num.system.derived(p))
        return {
            n: Y[:, k].reshape(shape).copy()
            for k, n in enumerate(num.output_names)
            if n in self.outputs
        }

    # -- analyses ------------------------------------------------------------------------
    def steady_state(self, vehicle_speed: float) -> SteadyState:
        """States and engine torque for steady motion at ``vehicle_speed`` [m/s].

        Solves f(x, T_e) = 0 together with v(x) = v0 by Newton's method
        (:meth:`drivetrain.models.system.NumericModel.steady_state`), not by
        model-specific formulas. A model with regimes: with the clutch locked, each
        law in the regime of that motion (:meth:`Regimes.steady_state
        <drivetrain.nonlinear.Regimes.steady_state>`).
        """
        if self.regimes is not None:
            return self.regimes.steady_state(vehicle_speed)
        return self.numeric.steady_state(vehicle_speed)

    def symbolic_state_space(self, outputs=("vehicle_speed", "vehicle_acceleration")):
        """Symbolic A, B, C, D with T_e as input (Example 6.5.4)."""
        self._linear_only("the symbolic state space")
        eq = self.equations
        for o in outputs:
            if o not in self.outputs:
                raise ModelError(
                    f"model {self.name!r} has no output {o!r}; known: {', '.join(self.outputs)}"
                )
        A, B, _, _ = eq.linearise(inputs=[_engine_torque()], outputs=[])
        from drivetrain.bondgraph.equations import _sparse_jacobian

        ys = [self.outputs[o] for o in outputs]
        C = _sparse_jacobian(ys, self.states)
        D = _sparse_jacobian(ys, [_engine_torque()])
        return A, B, C, D

    def energy_weight_expressions(self) -> list[sp.Expr]:
        """Per-state weights w with stored energy = sum(w * x**2) for the linear storage,
        as expressions of the parameter symbols.

        ``1/(2 I)`` for a momentum, ``k/2`` for a displacement (merged elements with
        their effective inertia or stiffness), 1 for other states. Scaling states by
        ``sqrt(w)`` makes mode shapes comparable across units.
        """
        import sympy as sp

        eq = self.equations
        w = []
        for info in eq.state_info:
            el = eq.graph.elements[info.element]
            par = eq.effective_parameters.get(info.element, el.value)
            if el.law is not None or par is None or info.kind == "integral":
                w.append(sp.Integer(1))
                continue
            par = sp.sympify(par)
            w.append(1 / (2 * par) if info.kind == "p" else par / 2)
        return w

    def energy_weights(self) -> np.ndarray:
        """:meth:`energy_weight_expressions` at the model's values (the generated
        functions of its numeric system)."""
        return self.numeric.energy_weights

    def state_space(
        self,
        outputs=("vehicle_speed", "vehicle_acceleration"),
        *,
        vehicle_speed: float | None = None,
        energy_coordinates: bool = False,
    ):
        """Numeric state-space model (``drivetrain.linear.StateSpace``).

        Linear models need no operating point; with non-linear road loads the
        model is linearised at the steady state at ``vehicle_speed`` [m/s]
        (default 5 m/s). With ``energy_coordinates`` the states are scaled so that
        the stored energy is the sum of their squares (see :meth:`energy_weights`),
        which is the fair basis for comparing mode shapes.  The matrices come from
        the model's numeric system
        (:meth:`drivetrain.models.system.NumericModel.state_space`);
        :meth:`symbolic_state_space` gives them symbolically. A model with regimes
        is linearised in the regimes of steady motion at `vehicle_speed`
        (:meth:`Regimes.state_space <drivetrain.nonlinear.Regimes.state_space>`).
        """
        if self.regimes is not None:
            return self.regimes.state_space(outputs, vehicle_speed=vehicle_speed,
                                            energy_coordinates=energy_coordinates)
        return self.numeric.state_space(
            outputs, vehicle_speed=vehicle_speed, energy_coordinates=energy_coordinates
        )

    # -- drawings ----------------------------------------------------------------------
    def word_bond_graph_dot(self) -> str:
        """DOT text of the word bond graph (Fig 6.3): components joined by power bonds."""
        lines = [
            f'digraph "{self.name} (word bond graph)" {{',
            "  rankdir=LR;",
            "  node [shape=box];",
        ]
        for c in self.assembly.components:
            lines.append(f'  "{c}" [label="{c.replace("_", " ").title()}"];')
        for a, b in self.assembly.links:
            lines.append(f'  "{a}" -> "{b}" [arrowhead="lnormal"];')
        lines.append("}")
        return "\n".join(lines)

    def bond_graph_dot(self) -> str:
        """DOT text of the full bond graph with causal strokes."""
        from drivetrain.bondgraph import graph_dot

        return graph_dot(self.assembly.graph, self.equations.causality)

    def __repr__(self) -> str:
        with_regimes = "" if self.regimes is None else f", regimes={self.regimes!r}"
        return (
            f"DrivelineModel({self.name!r}, vehicle={self.vehicle.name!r}, gear={self.gear}, "
            f"states={self.state_names}{with_regimes})"
        )


def signal_outputs(
    eq: StateEquations, signals: dict[str, Signal]
) -> tuple[dict[str, sp.Expr], dict[str, Signal]]:
    """The output expression of each of an assembly's signals, and its Signal.

    A flow or effort signal is the element's port variable; a displacement is the
    spring's state when its law is non-linear (it is never merged), else its effort
    over its stiffness. A name two components declare keeps its dotted form
    (``<component>.<name>``) the second time.
    """
    import sympy as sp

    own_state = {
        info.element: s for s, info in zip(eq.states, eq.state_info, strict=True)
        if info.kind == "q"
    }
    out: dict[str, sp.Expr] = {}
    sigs: dict[str, Signal] = {}
    for name, sig in signals.items():
        key = name.split(".")[-1]
        key = key if key not in out else name
        el = sig.element
        if sig.variable == "f":
            expr = eq.flow(el)
        elif sig.variable == "e":
            expr = eq.effort(el)
        elif sig.variable == "q" and eq.graph.elements[el].law is not None:
            expr = own_state[el]
        elif sig.variable == "q":
            expr = sp.cancel(eq.effort(el) / eq.graph.elements[el].value)
        else:
            raise ModelError(
                f"signal {name!r}: variable {sig.variable!r} of element {el!r} cannot be an "
                "output; declare its effort (e), flow (f) or displacement (q)"
            )
        out[key] = expr
        sigs[key] = sig.renamed(key)
    return out, sigs


# outputs of a split axle as the straight-ahead models name them: (name, the two
# side outputs, their mean rather than their sum, quantity, meaning)
# Each split shaft's pair of signals, <shaft>_left_<kind> and <shaft>_right_<kind>,
# gives the axle's <shaft>_<kind>: (kind, mean of the two or their sum, quantity, meaning)
_SHAFT_PAIRS = (
    ("twist", True, ANGLE, "mean twist of the left and right {shaft}s"),
    ("torque", False, TORQUE, "torque of the left and right {shaft}s together"),
)
# the wheels' signals carry the side in a suffix, whatever the wheel is called
_WHEEL_PAIR = ("wheel_speed", ("wheel_speedL", "wheel_speedR"), ANGULAR_SPEED,
               "mean speed of the left and right wheels")


def axle_outputs(out: dict, sigs: dict) -> None:
    """Add each split shaft's twist (mean) and torque (sum) and the wheel speed (mean)
    from the two sides' signals."""
    pairs = []
    for kind, mean, quantity, meaning in _SHAFT_PAIRS:
        tail = f"_left_{kind}"
        for left in [n for n in out if n.endswith(tail)]:
            shaft = left[: -len(tail)]
            pairs.append((f"{shaft}_{kind}", left, f"{shaft}_right_{kind}", mean, quantity,
                          meaning.format(shaft=shaft)))
    name, (left, right), quantity, meaning = _WHEEL_PAIR
    pairs.append((name, left, right, True, quantity, meaning))
    for name, left, right, mean, quantity, meaning in pairs:
        if left in out and right in out and name not in out:
            total = out[left] + out[right]
            out[name] = total / 2 if mean else total
            sigs[name] = Signal(name, quantity, meaning)


def add_acceleration(eq: StateEquations, out: dict, sigs: dict) -> None:
    """Add d(vehicle speed)/dt along the state equations, where there is a vehicle speed."""
    import sympy as sp

    v = out.get("vehicle_speed")
    if v is None:
        return
    rhs = eq.rhs_dict()
    out["vehicle_acceleration"] = sum(
        (sp.diff(v, s) * rhs[s] for s in v.free_symbols if s in rhs), sp.Integer(0)
    )
    sigs["vehicle_acceleration"] = sigs["vehicle_speed"].derived(
        "vehicle_acceleration", "longitudinal acceleration of the vehicle body", ACCELERATION
    )


# the unit of a momentum, of an integrated flow and of a displacement, by the quantity
# of the flow or effort the storage element shares
_MOMENTUM_OF = {ANGULAR_SPEED: ANGULAR_MOMENTUM, SPEED: MOMENTUM}
_INTEGRAL_OF = {ANGULAR_SPEED: ANGLE, SPEED: DISPLACEMENT}
_DISPLACEMENT_OF = {TORQUE: ANGLE, FORCE: DISPLACEMENT}


def _sharing(graph, element: str, junction: str) -> set[str]:
    """`element` and every element that shares its port variable through `junction`s.

    A 1-junction gives every bond the same flow, a 0-junction the same effort;
    junctions of the same kind bonded together share it too.
    """
    seen = {element}
    todo = [element]
    while todo:
        name = todo.pop()
        if name != element and graph.elements[name].kind != junction:
            continue
        for b in graph.bonds_of(name):
            other = b.other(name)
            if other not in seen:
                seen.add(other)
                todo.append(other)
    return seen


def state_units(eq: StateEquations, outputs: dict, signals: dict[str, Signal]) -> dict[str, str]:
    """SI unit of every state (see :attr:`DrivelineModel.state_units`).

    The quantity comes from a signal of the storage element's own port: its
    displacement, a flow on the 1-junctions it shares its flow with (a momentum, an
    integrated flow), an effort on the 0-junctions it shares its effort with (a
    displacement); else, for a merged inertia, from the flow signal equal to its flow.
    """
    import sympy as sp

    graph = eq.graph
    by_element: dict[tuple[str, str], Signal] = {}
    for s in signals.values():
        if s.element is not None:
            by_element.setdefault((s.element, s.variable), s)
    flows = [(outputs[n], s) for n, s in signals.items() if s.quantity in _MOMENTUM_OF]
    units = {}
    for sym, info in zip(eq.states, eq.state_info, strict=True):
        el = info.element
        if info.kind == "q":
            table, variable, junction = _DISPLACEMENT_OF, "e", "0"
            own = by_element.get((el, "q"))
        else:
            table = _MOMENTUM_OF if info.kind == "p" else _INTEGRAL_OF
            variable, junction, own = "f", "1", None
        quantity = own.quantity if own is not None else None
        if quantity is None:
            for name in sorted(_sharing(graph, el, junction)):
                sig = by_element.get((name, variable))
                if sig is not None and sig.quantity in table:
                    quantity = table[sig.quantity]
                    break
        if quantity is None and variable == "f":
            flow = eq.flow(el)
            sig = next((s for e, s in flows if e == flow or sp.cancel(e - flow) == 0), None)
            quantity = None if sig is None else table[sig.quantity]
        if quantity is None:
            raise ModelError(
                f"state {sym.name}: no signal gives its unit; declare a signal of element "
                f"{el!r} or of the junction it is bonded to (a flow, or an effort for a spring)"
            )
        units[sym.name] = quantity.unit
    return units
