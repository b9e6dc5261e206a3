"""A driveline model: its bond graph, derived equations, parameter values and outputs."""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import sympy as sp

from drivetrain.bondgraph import StateEquations, graph_dot, symbol
from drivetrain.errors import ModelError, SimulationError
from drivetrain.models.assembly import Assembly
from drivetrain.models.library import MODEL_SPECS, assemble_model, model_spec
from drivetrain.parameters import VehicleParameters, load_vehicle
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

__all__ = ["DrivelineModel", "SteadyState", "build_model", "ENGINE_TORQUE", "signal_outputs"]

ENGINE_TORQUE = symbol("T_e")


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
    g = asm.graph
    els = tuple((n, e.kind, sp.srepr(e.value), sp.srepr(e.law)) for n, e in g.elements.items())
    bonds = tuple((b.tail, b.head) for b in g.bonds)
    return (els, bonds, tuple(g.state_priority), tuple(sorted(g.integrators.items())))


def _derive_cached(asm: Assembly) -> StateEquations:
    """The state equations of an assembly's structure, read from the cache if derived before.

    The symbolic derivation costs more than the rest of building a model, so the
    equations of each structure are kept in the cache directory
    (:mod:`drivetrain.cache`; sympy objects, so pickled).  A structure whose laws
    cannot be pickled is derived by every process.
    """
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


@dataclass(frozen=True)
class SteadyState:
    """Steady motion at a constant vehicle speed (Examples 6.5.1a-6.5.3a).

    Attributes
    ----------
    states : dict[str, float]
        Every state variable in SI units (momenta [N m s] or [N s], twists [rad];
        :attr:`state_units`).
    engine_torque : float
        Engine torque that holds the speed [N m].
    outputs : dict[str, float]
        Every named output at the steady state (SI units).
    signals : dict[str, Signal]
        What each output is: its unit and display convention.
    state_units : dict[str, str]
        SI unit of each state.
    """

    model: str
    vehicle_speed: float
    engine_torque: float
    states: dict[str, float]
    outputs: dict[str, float]
    signals: dict[str, Signal]
    state_units: dict[str, str]

    @property
    def engine_speed(self) -> float:
        """Engine speed [rad/s]."""
        return self.outputs["engine_speed"]

    @property
    def state_vector(self) -> np.ndarray:
        """States in model order."""
        return np.array(list(self.states.values()))

    # what the text and the JSON document show besides the states
    _SHOWN = ("engine_torque", "engine_speed", "vehicle_speed", "clutch_twist", "driveshaft_twist")

    def _shown(self) -> list[tuple[Signal, float]]:
        values = dict(self.outputs, engine_torque=self.engine_torque)
        return [
            (self.signals[n], float(self.signals[n].to_display(values[n])))
            for n in self._SHOWN
            if n in self.signals
        ]

    def to_json_dict(self) -> dict:
        """The ``drivetrain steady --json`` document.

        The states in SI units; the engine torque, engine and vehicle speed and the
        twists under their column names (``clutch_twist_deg``), every output in
        ``outputs`` the same way, and the unit of each entry in ``units``.
        """
        doc: dict = {"model": self.model, "states": dict(self.states)}
        units: dict = {"states": dict(self.state_units)}
        for sig, value in self._shown():
            doc[sig.column] = value
            units[sig.column] = sig.display_unit
        doc["outputs"] = {
            self.signals[n].column: float(self.signals[n].to_display(v))
            for n, v in self.outputs.items()
        }
        units["outputs"] = {
            self.signals[n].column: self.signals[n].display_unit for n in self.outputs
        }
        doc["units"] = units
        return doc

    def summary(self) -> str:
        """The states [SI], then engine torque, speeds and twists in display units, as text."""
        rows = [(f"{k} [{self.state_units[k]}]", v) for k, v in self.states.items()]
        rows += [(sig.heading, v) for sig, v in self._shown()]
        return "\n".join(f"{label:40s} {value:14.6g}" for label, value in rows)

    def to_dataframe(self):
        """One row per state and output (SI values), with units."""
        import pandas as pd

        rows = [("state", k, v, self.state_units[k]) for k, v in self.states.items()]
        rows += [("output", k, v, self.signals[k].unit) for k, v in self.outputs.items()]
        rows.append(("input", "engine_torque", self.engine_torque, "N m"))
        return pd.DataFrame(rows, columns=["kind", "name", "value", "unit"])


class DrivelineModel:
    """One of the chapter's models for a vehicle and a gear.

    Build with :func:`build_model`. The symbolic equations are derived once per
    model structure and shared between vehicles; parameter values are bound
    separately, so changing a stiffness does not re-derive anything.

    Attributes
    ----------
    name : str
        Model name (``"clutch-driveshaft"``, ...).
    vehicle : VehicleParameters
        The parameter set.
    gear : int
        Selected gear.
    assembly : Assembly
        Bond graph, bindings and signals.
    equations : StateEquations
        The derived state equations (symbolic).
    outputs : dict[str, sympy.Expr]
        Named outputs as functions of states and the engine torque ``T_e``.
    signals : dict[str, Signal]
        What each output is (element, variable, unit, display convention).
    """

    def __init__(
        self,
        name: str,
        vehicle: VehicleParameters,
        gear: int = 1,
        *,
        assembly: Assembly | None = None,
    ):
        self.name = name
        self.spec = model_spec(name)
        self.vehicle = vehicle
        vehicle.gear_ratio(gear)  # validates the gear
        self.gear = gear
        # a caller may pass a variant of the named model's graph (lash, a friction
        # interface, a non-linear spring: see drivetrain.nonlinear)
        self.assembly = assemble_model(name, vehicle, gear) if assembly is None else assembly
        self.equations = _derive_cached(self.assembly)
        self.outputs, self.signals = self._outputs()

    # -- symbols and values --------------------------------------------------------
    @property
    def states(self) -> list[sp.Symbol]:
        """State symbols in order."""
        return self.equations.states

    @property
    def state_names(self) -> list[str]:
        """State names in order."""
        return self.equations.state_names()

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
        from drivetrain.models.batch import BatchModel

        return BatchModel(self)

    @cached_property
    def parameter_values(self) -> dict[sp.Symbol, float]:
        """Parameter symbol -> value [SI]."""
        values = {symbol(k): b.value for k, b in self.assembly.bindings.items()}
        missing = [p.name for p in self.equations.parameters if p not in values]
        if missing:  # pragma: no cover - components bind every symbol they use
            raise ModelError(f"model {self.name!r}: unbound parameters {', '.join(missing)}")
        return values

    def _outputs(self) -> tuple[dict[str, sp.Expr], dict[str, Signal]]:
        out, sigs = signal_outputs(self.equations, self.assembly.signals)
        if self.spec.split:
            out["driveshaft_twist"] = (
                out["driveshaft_left_twist"] + out["driveshaft_right_twist"]
            ) / 2
            sigs["driveshaft_twist"] = Signal(
                "driveshaft_twist", ANGLE, "mean twist of the left and right driveshafts"
            )
            out["driveshaft_torque"] = (
                out["driveshaft_left_torque"] + out["driveshaft_right_torque"]
            )
            sigs["driveshaft_torque"] = Signal(
                "driveshaft_torque", TORQUE, "torque of the left and right driveshafts together"
            )
            out["wheel_speed"] = (out["wheel_speedL"] + out["wheel_speedR"]) / 2
            sigs["wheel_speed"] = Signal(
                "wheel_speed", ANGULAR_SPEED, "mean speed of the left and right wheels"
            )
        _add_acceleration(self.equations, out, sigs)
        return out, sigs

    @cached_property
    def state_units(self) -> dict[str, str]:
        """SI unit of each state, from the signal that shares its element or its flow.

        A displacement has the unit of a twist or deflection signal of its spring; a
        momentum is [N m s] where the inertia's flow is an angular-speed signal and
        [N s] where it is a speed; the integral of a flow has the flow's length unit.
        """
        return state_units(self.equations, self.outputs, self.signals)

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
        vals = {k: sp.Float(v) for k, v in self.parameter_values.items()}
        return [sp.sympify(e).xreplace(vals) for e in exprs]

    @cached_property
    def _rhs_fn(self):
        exprs = self.numeric_expressions(self.equations.rhs)
        return sp.lambdify([self.states, ENGINE_TORQUE], exprs, modules="numpy", cse=True)

    def rhs(self, x, engine_torque: float) -> np.ndarray:
        """dx/dt at state ``x`` and engine torque [N m]."""
        return np.asarray(self._rhs_fn(list(x), engine_torque), dtype=float)

    @cached_property
    def _out_fn(self):
        names = list(self.outputs)
        exprs = self.numeric_expressions([self.outputs[n] for n in names])
        fn = sp.lambdify([self.states, ENGINE_TORQUE], exprs, modules="numpy", cse=True)
        return names, fn

    def evaluate_outputs(self, x, engine_torque) -> dict[str, np.ndarray]:
        """Every output for states ``x`` (n, or n x N) and engine torque (scalar or N)."""
        names, fn = self._out_fn
        x = np.asarray(x, dtype=float)
        te = np.asarray(engine_torque, dtype=float)
        vals = fn(list(x), te)
        shape = np.broadcast(x[0], te).shape
        return {
            n: np.broadcast_to(np.asarray(v, dtype=float), shape).copy()
            for n, v in zip(names, vals, strict=True)
        }

    @cached_property
    def _jac_fns(self):
        eq = self.equations
        A, B, _, _ = eq.linearise(inputs=[ENGINE_TORQUE], outputs=[])
        An, Bn = (sp.Matrix(self.numeric_expressions(list(M))).reshape(*M.shape) for M in (A, B))
        v = self.outputs["vehicle_speed"]
        cv = sp.Matrix(self.numeric_expressions([sp.diff(v, s) for s in self.states])).T
        args = [self.states, ENGINE_TORQUE]
        return (
            sp.lambdify(args, An, "numpy"),
            sp.lambdify(args, Bn, "numpy"),
            sp.lambdify(args, cv, "numpy"),
        )

    @cached_property
    def _speed_fn(self):
        v = self.numeric_expressions([self.outputs["vehicle_speed"]])[0]
        return sp.lambdify([self.states], v, "numpy")

    # -- analyses ------------------------------------------------------------------------
    def steady_state(self, vehicle_speed: float) -> SteadyState:
        """States and engine torque for steady motion at ``vehicle_speed`` [m/s].

        Solves f(x, T_e) = 0 together with v(x) = v0 by Newton's method on the exact
        Jacobian (one step for a linear model), not by model-specific formulas.
        """
        v0 = float(vehicle_speed)
        if not np.isfinite(v0):
            raise ModelError(f"vehicle speed must be finite, got {vehicle_speed!r}")
        # A model's parameters are fixed: each speed is solved once (simulations of
        # the same model, as in a comparison or the study app, start from it again).
        hit = self._steady_states.get(v0)
        if hit is None:
            hit = self._solve_steady_state(v0)
            if len(self._steady_states) >= 16:
                self._steady_states.pop(next(iter(self._steady_states)))
            self._steady_states[v0] = hit
        return replace(hit, states=dict(hit.states), outputs=dict(hit.outputs),
                       signals=dict(hit.signals), state_units=dict(hit.state_units))

    @cached_property
    def _steady_states(self) -> dict[float, SteadyState]:
        return {}

    def _solve_steady_state(self, v0: float) -> SteadyState:
        n = len(self.states)
        fA, fB, fc = self._jac_fns
        _, out_fn = self._out_fn
        z = np.zeros(n + 1)
        vf = self._speed_fn
        for _ in range(50):
            x, u = z[:n], z[n]
            r = np.append(self.rhs(x, u), float(vf(list(x))) - v0)
            J = np.zeros((n + 1, n + 1))
            J[:n, :n] = np.asarray(fA(list(x), u), dtype=float)
            J[:n, n] = np.asarray(fB(list(x), u), dtype=float).ravel()
            J[n, :n] = np.asarray(fc(list(x), u), dtype=float).ravel()
            try:
                step = np.linalg.solve(J, -r)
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
        outs = {k: float(v) for k, v in self.evaluate_outputs(x, u).items()}
        states = dict(zip(self.state_names, map(float, x), strict=True))
        return SteadyState(self.name, v0, u, states, outs, dict(self.signals), self.state_units)

    def symbolic_state_space(self, outputs=("vehicle_speed", "vehicle_acceleration")):
        """Symbolic A, B, C, D with T_e as input (Example 6.5.4)."""
        eq = self.equations
        for o in outputs:
            if o not in self.outputs:
                raise ModelError(
                    f"model {self.name!r} has no output {o!r}; known: {', '.join(self.outputs)}"
                )
        A, B, _, _ = eq.linearise(inputs=[ENGINE_TORQUE], outputs=[])
        from drivetrain.bondgraph.equations import _sparse_jacobian

        ys = [self.outputs[o] for o in outputs]
        C = _sparse_jacobian(ys, self.states)
        D = _sparse_jacobian(ys, [ENGINE_TORQUE])
        return A, B, C, D

    def energy_weights(self) -> np.ndarray:
        """Per-state weights w with stored energy = sum(w * x**2) for the linear storage.

        ``1/(2 I)`` for a momentum, ``k/2`` for a displacement (merged elements with
        their effective inertia or stiffness), 1 for other states. Scaling states by
        ``sqrt(w)`` makes mode shapes comparable across units.
        """
        eq = self.equations
        vals = {k: sp.Float(v) for k, v in self.parameter_values.items()}
        w = []
        for info in eq.state_info:
            el = eq.graph.elements[info.element]
            par = eq.effective_parameters.get(info.element, el.value)
            if el.law is not None or par is None or info.kind == "integral":
                w.append(1.0)
                continue
            par = float(sp.sympify(par).xreplace(vals))
            w.append(1.0 / (2.0 * par) if info.kind == "p" else par / 2.0)
        return np.array(w)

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
        which is the fair basis for comparing mode shapes.
        """
        from drivetrain.linear import StateSpace

        A, B, C, D = self.symbolic_state_space(outputs)
        point: dict = {}
        mats = [A, B, C, D]
        free = set().union(*(M.free_symbols for M in mats)) - set(self.parameter_values)
        if free:
            ss0 = self.steady_state(5.0 if vehicle_speed is None else vehicle_speed)
            point = dict(zip(self.states, ss0.state_vector, strict=True))
            point[ENGINE_TORQUE] = ss0.engine_torque
        vals = {k: sp.Float(v) for k, v in self.parameter_values.items()}
        vals.update({k: sp.Float(v) for k, v in point.items()})
        num = [np.array(M.xreplace(vals).evalf(), dtype=float).reshape(M.shape) for M in mats]
        if energy_coordinates:
            scale = np.sqrt(self.energy_weights())
            num[0] = (scale[:, None] * num[0]) / scale[None, :]
            num[1] = scale[:, None] * num[1]
            num[2] = num[2] / scale[None, :]
        comp = {
            s.name: info.element.split(".")[0]
            for s, info in zip(self.states, self.equations.state_info, strict=True)
        }
        return StateSpace(
            *num,
            state_names=tuple(self.state_names),
            input_names=("engine_torque",),
            output_names=tuple(outputs),
            # energy coordinates are scaled states, of unit sqrt(J)
            state_units=None if energy_coordinates else tuple(self.state_units.values()),
            input_units=("N m",),
            output_units=tuple(self.signals[o].unit for o in outputs),
            state_components=comp,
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
        return graph_dot(self.assembly.graph, self.equations.causality)

    def __repr__(self) -> str:
        return (
            f"DrivelineModel({self.name!r}, vehicle={self.vehicle.name!r}, gear={self.gear}, "
            f"states={self.state_names})"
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


def _add_acceleration(eq: StateEquations, out: dict, sigs: dict) -> None:
    """Add d(vehicle speed)/dt along the state equations, where there is a vehicle speed."""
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


def build_model(
    name: str = "clutch-driveshaft",
    vehicle: str | VehicleParameters = "textbook",
    gear: int = 1,
    overrides: dict | None = None,
) -> DrivelineModel:
    """Build a named model.

    Parameters
    ----------
    name : str
        One of ``rigid, clutch, driveshaft, clutch-driveshaft, straight-ahead, full``.
    vehicle : str or VehicleParameters
        A shipped parameter set name, a TOML path, or a parameter object.
    gear : int
        Selected gear, 1-based.
    overrides : dict, optional
        Dotted parameter name -> value, applied to the vehicle.
    """
    if name not in MODEL_SPECS:
        model_spec(name)
    params = load_vehicle(vehicle) if isinstance(vehicle, str) else vehicle
    if overrides:
        params = params.with_overrides(overrides)
    return DrivelineModel(name, params, gear)
