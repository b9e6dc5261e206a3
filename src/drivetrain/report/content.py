"""What the report shows, computed before anything is drawn or written (section 6.5).

:func:`compute_report` builds each model once per gear and runs every analysis of
the chapter's Examples 6.5.1-6.5.5 and Problems 6.8-6.10 through the public API
(``build_model``, ``simulate``, ``modes``, ``frequency_response``); the result is a
plain, frozen :class:`ReportContent` that the figure and HTML modules only read.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from drivetrain.errors import ParameterError
from drivetrain.linear import FrequencyResult, ModalResult, StateSpace, frequency_response, modes
from drivetrain.models import DrivelineModel, build_model
from drivetrain.parameters import VehicleParameters, load_vehicle
from drivetrain.physics import (
    DrivelineEquivalents,
    driveline_equivalents,
    evaluate_with_vehicle,
    steady_state_clutch_compliance,
    steady_state_clutch_driveshaft_compliance,
    steady_state_driveshaft_compliance,
    steady_state_rigid,
)
from drivetrain.simulation import Maneuver, TimeResult, TipIn, TipOut, simulate

__all__ = [
    "COMPLIANCE_MODELS",
    "REPORT_MODELS",
    "ChapterNote",
    "ReportContent",
    "Scenario",
    "StateSpaceTable",
    "SteadyComparison",
    "SteadyRow",
    "compute_report",
]

# The three compliance models of Examples 6.5.1-6.5.3, then the rigid one for reference.
COMPLIANCE_MODELS = ("clutch", "driveshaft", "clutch-driveshaft")
REPORT_MODELS = (*COMPLIANCE_MODELS, "rigid")

EXAMPLE_OF_MODEL = {
    "rigid": "Eq. (6.9)",
    "clutch": "Example 6.5.1",
    "driveshaft": "Example 6.5.2",
    "clutch-driveshaft": "Example 6.5.3",
}

# The chapter's own variables of each model, in the order of Eqs (6.35)-(6.47);
# carrier_speed is omega_d, the differential output speed of Eq. (6.45).
CHAPTER_VARIABLES = {
    "rigid": ("vehicle_speed",),
    "clutch": ("engine_speed", "clutch_twist", "vehicle_speed"),
    "driveshaft": ("engine_speed", "driveshaft_twist", "vehicle_speed"),
    "clutch-driveshaft": (
        "engine_speed",
        "clutch_twist",
        "carrier_speed",
        "driveshaft_twist",
        "vehicle_speed",
    ),
}
CHAPTER_SYMBOLS = {
    "engine_speed": "ω_e [rad/s]",
    "clutch_twist": "θ_C [rad]",
    "carrier_speed": "ω_d [rad/s]",
    "driveshaft_twist": "θ_S [rad]",
    "vehicle_speed": "v [m/s]",
    "vehicle_acceleration": "a [m/s²]",
    "engine_torque": "T_e [N m]",
}

_CLOSED_FORMS: dict[str, Callable[..., Any]] = {
    "rigid": steady_state_rigid,  # Eq. (6.9)
    "clutch": steady_state_clutch_compliance,  # Example 6.5.1a
    "driveshaft": steady_state_driveshaft_compliance,  # Example 6.5.2a
    "clutch-driveshaft": steady_state_clutch_driveshaft_compliance,  # Example 6.5.3a
}

# state name -> (closed form in words, unit, value from the closed-form steady state
# and the lumped inertias of Eqs (6.6)-(6.26)). A momentum state is the lumped
# inertia of its node times that node's speed.
_StateForm = tuple[str, str, Callable[[Any, DrivelineEquivalents, VehicleParameters], float]]
_STATE_FORMS: dict[str, dict[str, _StateForm]] = {
    "rigid": {
        "p_vehicle.mass": ("I_eq v_0", "N s", lambda c, e, p: e.rigid_inertia * c.vehicle_speed),
    },
    "clutch": {
        "p_engine.inertia": (
            "I_e ω_e0",
            "N m s",
            lambda c, e, p: p.engine.inertia * c.engine_speed,
        ),
        "q_clutch.spring": ("θ_C0", "rad", lambda c, e, p: c.clutch_twist),
        "p_vehicle.mass": (
            "I_CC v_0",
            "N s",
            lambda c, e, p: e.clutch_compliance_vehicle_inertia * c.vehicle_speed,
        ),
    },
    "driveshaft": {
        "p_engine.inertia": (
            "I_Eq ω_e0",
            "N m s",
            lambda c, e, p: e.driveshaft_compliance_engine_inertia * c.engine_speed,
        ),
        "q_driveshaft.spring": ("θ_S0", "rad", lambda c, e, p: c.driveshaft_twist),
        "p_vehicle.mass": (
            "I_DC v_0",
            "N s",
            lambda c, e, p: e.driveshaft_compliance_vehicle_inertia * c.vehicle_speed,
        ),
    },
    "clutch-driveshaft": {
        "p_engine.inertia": (
            "I_e ω_e0",
            "N m s",
            lambda c, e, p: p.engine.inertia * c.engine_speed,
        ),
        "q_clutch.spring": ("θ_C0", "rad", lambda c, e, p: c.clutch_twist),
        "p_final_drive.output_inertia": (
            "I_deq ω_d0",
            "N m s",
            lambda c, e, p: e.clutch_driveshaft_differential_inertia * c.differential_speed,
        ),
        "q_driveshaft.spring": ("θ_S0", "rad", lambda c, e, p: c.driveshaft_twist),
        "p_vehicle.mass": (
            "I_CDC v_0",
            "N s",
            lambda c, e, p: e.clutch_driveshaft_vehicle_inertia * c.vehicle_speed,
        ),
    },
}

# model -> output -> the closed form as the chapter writes it (corrected where noted)
_OUTPUT_FORMS = {
    "rigid": {
        "engine_torque": "r_W R_eq v_0 / n",  # Eq. (6.9) at rest
        "engine_speed": "n v_0 / r_W",
    },
    "clutch": {
        "engine_torque": "R_e ω_e0 + k_C θ_C0",
        "engine_speed": "n v_0 / r_W",
        "clutch_twist": "r_W R_CC v_0 / (n k_C)",
    },
    "driveshaft": {
        "engine_torque": "R_Eq ω_e0 + k_S θ_S0 / n",
        "engine_speed": "n v_0 / r_W",
        "driveshaft_twist": "r_W R_DC v_0 / k_S",
    },
    "clutch-driveshaft": {
        "engine_torque": "R_e ω_e0 + k_C θ_C0",
        "engine_speed": "n v_0 / r_W",
        "clutch_twist": "(r_W k_S θ_S0 + R_deq v_0) / (n r_W k_C)",  # see the θ_C0 note
        "driveshaft_twist": "r_W R_CDC v_0 / k_S",
        "carrier_speed": "v_0 / r_W",
    },
}

_RPM = 30.0 / math.pi
_DEG = 180.0 / math.pi
# output -> (row label, display unit, factor SI -> display, closed-form field)
_STEADY_OUTPUTS = (
    ("engine_torque", "T_e0, engine torque", "N m", 1.0, "engine_torque"),
    ("engine_speed", "ω_e0, engine speed", "rpm", _RPM, "engine_speed"),
    ("clutch_twist", "θ_C0, clutch twist", "deg", _DEG, "clutch_twist"),
    ("driveshaft_twist", "θ_S0, driveshaft twist", "deg", _DEG, "driveshaft_twist"),
    ("carrier_speed", "ω_d0, differential output speed", "rad/s", 1.0, "differential_speed"),
)

# Road loads the closed forms of Examples 6.5.1a-6.5.3a leave out (only R_v v is in them).
_ROAD_LOADS = ("vehicle.rolling_resistance", "vehicle.drag_coefficient", "vehicle.grade")


@dataclass(frozen=True)
class SteadyRow:
    """One quantity of a steady state, from the model and from the closed form.

    Attributes
    ----------
    key : str
        State or output name (``"q_clutch.spring"``, ``"engine_torque"``).
    label : str
        Text for the table.
    unit : str
        Display unit.
    factor : float
        SI value times ``factor`` is the displayed value.
    model_value : float
        From :meth:`DrivelineModel.steady_state` [SI].
    closed_value : float or None
        From the closed form [SI]; None where there is none.
    closed_form : str
        The closed form in the chapter's symbols (empty where there is none).
    is_state : bool
    """

    key: str
    label: str
    unit: str
    factor: float
    model_value: float
    closed_value: float | None
    closed_form: str
    is_state: bool

    @property
    def relative_difference(self) -> float | None:
        """|model - closed| / max(|closed|, tiny), or None without a closed form."""
        if self.closed_value is None:
            return None
        scale = max(abs(self.closed_value), 1e-300)
        return abs(self.model_value - self.closed_value) / scale


@dataclass(frozen=True)
class SteadyComparison:
    """Steady state of one model at ``vehicle_speed`` (Examples 6.5.1a-6.5.3a).

    Attributes
    ----------
    model : str
    example : str
        ``"Example 6.5.1"``, ...
    vehicle_speed : float
        v_0 [m/s].
    rows : tuple of SteadyRow
    closed_source : str
        Which closed form the comparison column holds, or why there is none.
    """

    model: str
    example: str
    vehicle_speed: float
    rows: tuple[SteadyRow, ...]
    closed_source: str


@dataclass(frozen=True)
class StateSpaceTable:
    """A, B, C, D of one model with row and column names (Example 6.5.4).

    Attributes
    ----------
    model : str
    variables : str
        ``"chapter"`` (omega_e, theta_C, v, ... as the chapter prints them) or
        ``"bond-graph"`` (the momenta and displacements the bond graph integrates).
    system : StateSpace
    """

    model: str
    variables: str
    system: StateSpace


@dataclass(frozen=True)
class Scenario:
    """One manoeuvre simulated with several models.

    Attributes
    ----------
    key : str
        Short identifier (``"tip-in"``, ``"problem-6.8"``).
    title : str
    description : str
    maneuver : Maneuver
    vehicle_speed : float
        v_0 [m/s].
    gear : int
    t_end : float
        [s].
    results : dict[str, TimeResult]
        Model name -> time response.
    """

    key: str
    title: str
    description: str
    maneuver: Maneuver
    vehicle_speed: float
    gear: int
    t_end: float
    results: Mapping[str, TimeResult]

    def final_values(self, model: str) -> dict[str, float]:
        """Output name -> value at ``t_end`` [SI] for the outputs the model has."""
        res = self.results[model]
        names = (
            "engine_speed",
            "clutch_twist",
            "driveshaft_twist",
            "vehicle_speed",
            "vehicle_acceleration",
            "engine_torque",
        )
        return {n: float(res.outputs[n][-1]) for n in names if n in res.outputs}


@dataclass(frozen=True)
class ChapterNote:
    """One difference between this report and the printed chapter."""

    topic: str
    text: str


@dataclass(frozen=True)
class ReportContent:
    """Everything the report shows, in SI units.

    Attributes
    ----------
    vehicle : VehicleParameters
    gear : int
        Gear of Examples 6.5.1-6.5.5 (1).
    steady : tuple of SteadyComparison
        Examples 6.5.1a-6.5.3a and the rigid model.
    tip_in : Scenario
        Examples 6.5.1b-6.5.3b, every model of :data:`REPORT_MODELS`.
    modal : dict[str, ModalResult]
        Example 6.5.5a (Table 6.2), the compliance models.
    state_space : dict[str, tuple of StateSpaceTable]
        Example 6.5.4: per compliance model, in chapter and bond-graph variables.
    bode : FrequencyResult
        Example 6.5.5b (Fig 6.40): engine torque to vehicle speed and acceleration of
        the model ``bode_model`` (clutch-driveshaft).
    equivalents : DrivelineEquivalents
        Lumped inertias and dampings of Eqs (6.6)-(6.27) in gear 1.
    problems : tuple of Scenario
        Problems 6.8-6.10 that the vehicle allows.
    skipped : tuple of str
        Problems left out, with the reason.
    notes : tuple of ChapterNote
        Differences to the printed chapter.
    """

    vehicle: VehicleParameters
    gear: int
    steady: tuple[SteadyComparison, ...]
    tip_in: Scenario
    modal: Mapping[str, ModalResult]
    state_space: Mapping[str, tuple[StateSpaceTable, ...]]
    bode: FrequencyResult
    bode_model: str
    equivalents: DrivelineEquivalents
    problems: tuple[Scenario, ...]
    skipped: tuple[str, ...] = ()
    notes: tuple[ChapterNote, ...] = field(default=())


class _Models:
    """Each (model, gear) built once: the derived equations and the numeric system are
    cached on the model object, so reusing it saves most of the set-up time."""

    def __init__(self, vehicle: VehicleParameters):
        self.vehicle = vehicle
        self._built: dict[tuple[str, int], DrivelineModel] = {}

    def __call__(self, name: str, gear: int) -> DrivelineModel:
        key = (name, gear)
        if key not in self._built:
            self._built[key] = build_model(name, self.vehicle, gear)
        return self._built[key]


def _closed_forms_apply(vehicle: VehicleParameters) -> str | None:
    """None when the chapter's closed forms hold for ``vehicle``, else the reason."""
    loads = [name for name in _ROAD_LOADS if vehicle.get(name) != 0]
    if loads:
        return (
            f"no closed form: the chapter's steady states have R_v v as the only road load, "
            f"this set also has {', '.join(loads)}"
        )
    return None


def _steady(model: DrivelineModel, v0: float, equivalents: DrivelineEquivalents):
    ss = model.steady_state(v0)
    reason = _closed_forms_apply(model.vehicle)
    closed = None
    if reason is None:
        closed = evaluate_with_vehicle(
            _CLOSED_FORMS[model.name], model.vehicle, model.gear, vehicle_speed=v0
        )
        source = f"closed form of {EXAMPLE_OF_MODEL[model.name]} (drivetrain.physics)"
    else:
        source = reason
    forms = _STATE_FORMS.get(model.name, {})
    rows = []
    for name, value in ss.states.items():
        form = forms.get(name)
        unit = form[1] if form else ""
        cv = float(form[2](closed, equivalents, model.vehicle)) if form and closed else None
        rows.append(SteadyRow(name, name, unit, 1.0, value, cv, form[0] if form else "", True))
    for key, label, unit, factor, closed_field in _STEADY_OUTPUTS:
        if key not in ss.outputs:
            continue
        if key == "carrier_speed" and model.name != "clutch-driveshaft":
            continue  # omega_d is a state of the five-state model only
        cv = getattr(closed, closed_field, None) if closed is not None else None
        rows.append(
            SteadyRow(
                key,
                label,
                unit,
                factor,
                float(ss.outputs[key]),
                None if cv is None else float(cv),
                _OUTPUT_FORMS.get(model.name, {}).get(key, "") if cv is not None else "",
                False,
            )
        )
    return SteadyComparison(model.name, EXAMPLE_OF_MODEL[model.name], v0, tuple(rows), source)


def _chapter_variables(model: DrivelineModel, bond: StateSpace) -> StateSpace | None:
    """The state space in the chapter's variables by the change of variables z = T x.

    T is the Jacobian of (omega_e, theta_C, ..., v) with respect to the bond-graph
    states (momenta p = I omega and twists q), so A' = T A T^-1, B' = T B,
    C' = C T^-1; the eigenvalues and transfer functions do not change.
    """
    names = CHAPTER_VARIABLES.get(model.name)
    if names is None or len(names) != bond.n_states:
        return None
    T = model.state_space(names).C
    try:
        T_inv = np.linalg.inv(T)
    except np.linalg.LinAlgError:
        return None
    return StateSpace(
        T @ bond.A @ T_inv,
        T @ bond.B,
        bond.C @ T_inv,
        bond.D,
        state_names=tuple(CHAPTER_SYMBOLS[n] for n in names),
        input_names=(CHAPTER_SYMBOLS["engine_torque"],),
        output_names=tuple(CHAPTER_SYMBOLS[n] for n in bond.output_names),
    )


def _scenario(models, key, title, description, maneuver, v0, gear, t_end, names):
    results = {n: simulate(models(n, gear), maneuver, v0=v0, t_end=t_end) for n in names}
    return Scenario(key, title, description, maneuver, v0, gear, t_end, results)


def _notes(vehicle: VehicleParameters, gear: int, equivalents, steady) -> tuple[ChapterNote, ...]:
    notes = []
    rp = vehicle.final_drive.input_damping
    notes.append(
        ChapterNote(
            "Parameter R_p",
            f"Table 6.1 prints R_p = 0.50 N m s/rad, the MATLAB listing of Fig. 6.24 uses "
            f"0.02 N m s/rad. This report uses the set {vehicle.name!r} with R_p = {rp:g} "
            f"N m s/rad (the shipped set 'textbook' follows the listing, 'textbook-table' "
            f"the table).",
        )
    )
    n = vehicle.overall_ratio(gear)
    r_w = vehicle.wheel.radius
    r_cv = vehicle.clutch.damping
    i_cc = equivalents.clutch_compliance_vehicle_inertia
    r_cc = equivalents.clutch_compliance_vehicle_damping
    printed = -r_cc / i_cc
    derived = -(r_cc + n**2 * r_cv / r_w**2) / i_cc
    notes.append(
        ChapterNote(
            "Example 6.5.4a, A[3,3] and C[2,3]",
            f"The chapter prints -R_CC/I_CC = {printed:.4g} 1/s. Eq. (6.38) puts R_Cv into "
            f"T_1 = k_C θ_C + R_Cv (ω_e - n v / r_W), so dv/dt also carries "
            f"-n² R_Cv v / (r_W² I_CC); the derivation, and the matrices here, give "
            f"-(R_CC + n² R_Cv / r_W²)/I_CC = {derived:.4g} 1/s.",
        )
    )
    cd = next((s for s in steady if s.model == "clutch-driveshaft"), None)
    rows = {r.key: r for r in cd.rows} if cd is not None else {}
    if "q_driveshaft.spring" in rows and rows["q_driveshaft.spring"].closed_value is not None:
        k_s, k_c = vehicle.driveshaft.stiffness, vehicle.clutch.stiffness
        theta_s = rows["q_driveshaft.spring"].closed_value
        r_deq = equivalents.clutch_driveshaft_differential_damping
        v0 = cd.vehicle_speed
        as_printed = (r_w * k_s * theta_s + r_deq) * v0 / (n * r_w * k_c)
        notes.append(
            ChapterNote(
                "Example 6.5.3a, θ_C0",
                f"The printed θ_C0 = (r_W k_S θ_S0 + R_deq) v_0 / (n r_W k_C) adds a torque to "
                f"a damping coefficient and gives {math.degrees(as_printed):.4g} deg; "
                f"Eq. (6.45) at rest gives (r_W k_S θ_S0 + R_deq v_0) / (n r_W k_C) = "
                f"{math.degrees(rows['q_clutch.spring'].closed_value):.4g} deg, which the "
                f"closed forms and the model agree on.",
            )
        )
    notes.append(
        ChapterNote(
            "State variables",
            "The bond graph integrates momenta (p = I ω, p = m v) and spring twists, not "
            "ω_e, θ_C, v. Example 6.5.4's matrices are shown in the chapter's variables "
            "(changed with z = T x) and in the bond-graph states; the eigenvalues of "
            "Table 6.2 and the Bode plot are the same in both.",
        )
    )
    notes.append(
        ChapterNote(
            "Table 6.2",
            "The body of Table 6.2 is not reproduced from the book; the values above "
            "are computed from this project's models.",
        )
    )
    return tuple(notes)


def compute_report(
    vehicle: str | VehicleParameters = "textbook",
    overrides: Mapping[str, Any] | None = None,
    *,
    t_end: float = 5.0,
    bode_points: int = 400,
    progress: Callable[[str], None] | None = None,
) -> ReportContent:
    """Run every analysis of the report; draws and writes nothing.

    Parameters
    ----------
    vehicle : str or VehicleParameters
        A shipped set name, a TOML path or a parameter object.
    overrides : mapping, optional
        Dotted parameter name -> value (as ``--set``).
    t_end : float
        End time of every simulation [s] (the chapter's listing uses 5 s).
    bode_points : int
        Frequency points of the Bode plot, 0.01 Hz to 100 Hz.
    progress : callable, optional
        Called with a short description before each stage (``"tip-in responses"``).

    Returns
    -------
    ReportContent
    """
    say = progress or (lambda stage: None)
    params = load_vehicle(vehicle) if isinstance(vehicle, str) else vehicle
    if not isinstance(params, VehicleParameters):
        raise ParameterError(
            f"vehicle must be a set name, a TOML path or VehicleParameters, got {vehicle!r}"
        )
    if overrides:
        params = params.with_overrides(dict(overrides))
    if isinstance(bode_points, bool) or not isinstance(bode_points, int) or bode_points < 2:
        raise ParameterError(f"bode_points = {bode_points!r} must be an integer >= 2")
    gear, v0 = 1, 5.0  # Examples 6.5.1-6.5.5: gear 1, 5 m/s
    models = _Models(params)
    equivalents = driveline_equivalents(params, gear)

    say("steady states")
    steady = tuple(_steady(models(n, gear), v0, equivalents) for n in REPORT_MODELS)
    say("tip-in responses (Examples 6.5.1b-6.5.3b)")
    tip_in = _scenario(
        models,
        "tip-in",
        "Examples 6.5.1b-6.5.3b: tip-in",
        f"Throttle fully pressed (100 %) at t = 1 s from steady motion at {v0:g} m/s, gear 1.",
        TipIn(throttle=100.0, t_step=1.0),
        v0,
        gear,
        t_end,
        REPORT_MODELS,
    )

    say("modes and state-space matrices (Example 6.5.5)")
    modal: dict[str, ModalResult] = {}
    tables: dict[str, tuple[StateSpaceTable, ...]] = {}
    for name in COMPLIANCE_MODELS:
        bond = models(name, gear).state_space(("vehicle_speed", "vehicle_acceleration"))
        modal[name] = modes(bond)  # Example 6.5.5a: damp(A)
        chapter = _chapter_variables(models(name, gear), bond)
        tables[name] = tuple(
            StateSpaceTable(name, kind, ss)
            for kind, ss in (("chapter", chapter), ("bond-graph", bond))
            if ss is not None
        )
    bode_model = "clutch-driveshaft"
    bode_ss = models(bode_model, gear).state_space(("vehicle_speed", "vehicle_acceleration"))
    bode = frequency_response(bode_ss, hz=np.logspace(-2.0, 2.0, bode_points))

    problems = []
    skipped = []
    n_gears = len(params.gearbox.ratios)
    specs = (  # Problems 6.8-6.10 repeat Examples 6.5.1-6.5.3
        (
            "problem-6.8",
            "Problem 6.8",
            "Tip-in (100 % at t = 1 s) from 15 m/s in gear 2.",
            TipIn(throttle=100.0, t_step=1.0),
            15.0,
            2,
        ),
        (
            "problem-6.9",
            "Problem 6.9",
            "Tip-out at t = 1 s from 10 m/s in gear 1; the engine brakes with "
            f"T_be = -{params.engine.braking_coefficient:g} ω_e.",
            TipOut(t_step=1.0),
            10.0,
            1,
        ),
        (
            "problem-6.10",
            "Problem 6.10",
            "Tip-out at t = 1 s from 15 m/s in gear 2; the engine brakes with "
            f"T_be = -{params.engine.braking_coefficient:g} ω_e.",
            TipOut(t_step=1.0),
            15.0,
            2,
        ),
    )
    for key, title, text, maneuver, speed, g in specs:
        say(title)
        if g > n_gears:
            skipped.append(f"{title}: the set {params.name!r} has no gear {g}")
            continue
        problems.append(
            _scenario(models, key, title, text, maneuver, speed, g, t_end, REPORT_MODELS)
        )
    return ReportContent(
        vehicle=params,
        gear=gear,
        steady=steady,
        tip_in=tip_in,
        modal=modal,
        state_space=tables,
        bode=bode,
        bode_model=bode_model,
        equivalents=equivalents,
        problems=tuple(problems),
        skipped=tuple(skipped),
        notes=_notes(params, gear, equivalents, steady),
    )
