"""What the study app computes: one design and manoeuvre in, results as plain data out.

A :class:`Study` holds the starting design (model, parameter set, gear and ``--set``
values) the server was started with. A :class:`Request` is one design and
manoeuvre, read from query parameters or the page's controls with the command
line's rules and messages: the manoeuvre goes through
:func:`drivetrain.cli.simulate_cmd.maneuver_from_args`, lash and launch through
:func:`drivetrain.simulation.simulate` as ``drivetrain simulate`` does,
every other run through the compiled kernel of the model's structure (compiled
once; a new parameter value only changes its runtime vector).

Nothing here keeps state per browser session: a request carries the whole design.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from drivetrain.errors import ParameterError
from drivetrain.simulation.maneuvers import MANEUVER_NAMES

__all__ = [
    "MANEUVERS",
    "MANEUVER_FIELDS",
    "ParameterControl",
    "Request",
    "Study",
    "finite_list",
    "number_value",
    "result_columns",
    "result_metrics",
]

#: Query fields of the manoeuvre and the design besides the dotted parameter names.
MANEUVER_FIELDS = ("model", "vehicle", "gear", "v0", "maneuver", "throttle", "t_step",
                   "t_end", "duration", "lash")

#: The manoeuvres a request may name (a throttle table needs a file, which a query
#: cannot carry).
MANEUVERS = tuple(m for m in MANEUVER_NAMES if m != "table")

#: Relative tolerance of every run (that of ``drivetrain simulate``).
RTOL = 1e-8

#: Frequencies of the Bode plot [Hz] (those of ``drivetrain bode``).
BODE_HZ = np.logspace(-2, 2, 400)


def number_value(name: str, text) -> float:
    """A finite number from a query value; ParameterError naming ``name`` otherwise.

    Only a plain decimal number is taken (``800``, ``1.5e3``): never an expression.
    """
    if isinstance(text, bool):
        raise ParameterError(f"{name} = {text!r} is not a number")
    try:
        value = float(text if isinstance(text, int | float) else str(text).strip())
    except ValueError:
        raise ParameterError(f"{name} = {text!r} is not a number") from None
    if not math.isfinite(value):
        raise ParameterError(f"{name} = {text!r} is not a finite number")
    return value


@dataclass(frozen=True)
class ParameterControl:
    """A parameter the page offers a control for.

    Attributes
    ----------
    name : str
        Dotted parameter name (``clutch.stiffness``).
    component : str
        The component (section) it belongs to.
    value : float
        Its value in the starting design [SI].
    unit, meaning, symbol : str
        From the parameter metadata.
    allowed : str
        The allowed values in words (``a number > 0``).
    minimum : float or None
        The smallest value allowed (exclusive for ``> 0``), None for any finite number.
    """

    name: str
    component: str
    value: float
    unit: str
    meaning: str
    symbol: str
    allowed: str
    minimum: float | None


@dataclass(frozen=True)
class Request:
    """One design and manoeuvre, validated.

    Attributes
    ----------
    model, vehicle : str
    gear : int
    v0, throttle, t_step, t_end : float
        As the options of ``drivetrain simulate`` [m/s, %, s, s].
    maneuver : str
    duration : float or None
    lash : dict of str to float
        Lash location -> total free play [rad].
    overrides : dict of str to str
        Dotted parameter name -> value [SI] as ``--set`` writes it, on top of the
        parameter set.
    """

    model: str
    vehicle: str
    gear: int
    v0: float
    maneuver: str
    throttle: float
    t_step: float
    t_end: float
    duration: float | None = None
    lash: dict[str, float] = field(default_factory=dict)
    overrides: dict[str, str] = field(default_factory=dict)

    def args(self) -> argparse.Namespace:
        """The options of ``drivetrain simulate`` this request stands for."""
        return argparse.Namespace(
            command="app", model=self.model, vehicle=self.vehicle, gear=self.gear,
            set=[f"{k}={v}" for k, v in self.overrides.items()],
            v0=self.v0, maneuver=self.maneuver, throttle=self.throttle, t_step=self.t_step,
            t_end=self.t_end, duration=self.duration, table=None,
            lash=[f"{k}={v!r}" for k, v in self.lash.items()], clutch_slip=False,
            clamp_force=None, antijerk_gain=0.0, antijerk_tau=0.0, rtol=RTOL,
        )


class Study:
    """The starting design of the app and the computations on a :class:`Request`.

    Parameters
    ----------
    model : str
        A named model (``drivetrain.models.MODEL_NAMES``).
    vehicle : str
        A shipped parameter set or a vehicle TOML file.
    gear : int
    overrides : mapping of str to str or float, optional
        ``--set`` values of the starting design.

    Raises
    ------
    ParameterError
        For an unknown model, parameter set or parameter, or a value not allowed.
    """

    def __init__(self, model: str = "clutch-driveshaft", vehicle: str = "textbook",
                 gear: int = 1, overrides: Mapping | None = None):
        from drivetrain.models import MODEL_NAMES, build_model

        if model not in MODEL_NAMES:
            raise ParameterError(
                f"--model {model!r}: the app studies a named model, one of "
                f"{', '.join(MODEL_NAMES)}"
            )
        self.model = model
        self.vehicle = str(vehicle)
        self.gear = gear
        self.vehicles = {self.vehicle: self._load(self.vehicle)}
        base = self.vehicles[self.vehicle]
        if overrides:
            base = base.with_overrides(dict(overrides))
        self.vehicles[self.vehicle] = base
        self.baseline_model = build_model(model, base, gear)
        self.controls = self._controls()

    # -- the design -----------------------------------------------------------------
    @staticmethod
    def _load(vehicle: str):
        from drivetrain.parameters import load_vehicle

        return load_vehicle(vehicle)

    def _vehicle(self, name: str):
        """A parameter set the API may name: a shipped one or the server's own."""
        if name not in self.vehicles:
            from drivetrain.parameters import available_vehicles

            shipped = available_vehicles()
            if name not in shipped:
                raise ParameterError(
                    f"vehicle = {name!r}: expected a shipped parameter set "
                    f"({', '.join(shipped)}) or {self.vehicle!r}, the one this app started with"
                )
            self.vehicles[name] = self._load(name)
        return self.vehicles[name]

    def _controls(self) -> tuple[ParameterControl, ...]:
        """A control for each number parameter the model binds, in driveline order.

        The gear ratios are chosen with the gear and the engine map is the parameter
        set's: a changed map is a new torque law, compiled anew.
        """
        from drivetrain.parameters import parameter_info, parameter_names
        from drivetrain.parameters._fields import Bound, Kind

        bound = {b.dotted for b in self.baseline_model.assembly.bindings.values()}
        bound.add("engine.braking_coefficient")  # the engine-braking law of a tip-out
        vehicle = self.baseline_model.vehicle
        out = []
        for name in parameter_names():
            info = parameter_info(name)
            if name not in bound or info.kind is not Kind.NUMBER:
                continue
            value = vehicle.get(name)
            if value is None:
                continue
            minimum = None if info.bound is Bound.FINITE else 0.0
            out.append(ParameterControl(
                name=name, component=name.split(".")[0], value=float(value), unit=info.unit,
                meaning=info.meaning, symbol=info.symbol, allowed=info.requirement(),
                minimum=minimum,
            ))
        return tuple(out)

    def default_request(self) -> Request:
        """The starting design under the default tip-in of ``drivetrain simulate``."""
        return self.request({})

    def request(self, query: Mapping[str, object] | Iterable[tuple[str, object]]) -> Request:
        """Read a request from query parameters (strings or numbers).

        Fields not given take the starting design's values and the defaults of
        ``drivetrain simulate``; a dotted parameter name sets that parameter, its value
        read as ``--set`` reads it (a number; a list or a choice where the parameter is
        one), never evaluated.

        Raises
        ------
        ParameterError
            For an unknown field or parameter, a value that is not a number, or a value
            the command line would refuse (with its message).
        """
        from drivetrain.cli.metrics_cmd import parse_lash
        from drivetrain.models import MODEL_NAMES
        from drivetrain.parameters import parameter_info

        items = list(query.items()) if isinstance(query, Mapping) else list(query)
        fields: dict[str, object] = {}
        lash: list[str] = []
        overrides: dict[str, str] = {}
        for key, value in items:
            if key == "lash":
                if str(value).strip():
                    lash.append(str(value))
            elif key in MANEUVER_FIELDS:
                fields[key] = value
            else:
                parameter_info(key)  # an unknown name: the message lists close ones
                # parsed as --set parses it (numbers, lists, choices: no expressions)
                overrides[key] = repr(value) if isinstance(value, float) else str(value)
        model = str(fields.get("model", self.model))
        if model not in MODEL_NAMES:
            raise ParameterError(f"model = {model!r}: expected one of {', '.join(MODEL_NAMES)}")
        maneuver = str(fields.get("maneuver", "tip-in"))
        if maneuver not in MANEUVERS:
            raise ParameterError(
                f"maneuver = {maneuver!r}: expected one of {', '.join(MANEUVERS)}")
        gear = number_value("gear", fields.get("gear", self.gear))
        if gear != int(gear):
            raise ParameterError(f"gear = {fields['gear']!r}: expected an integer")

        def num(name: str, default):
            return default if fields.get(name) in (None, "") else number_value(name, fields[name])

        req = Request(
            model=model,
            vehicle=str(fields.get("vehicle", self.vehicle)),
            gear=int(gear),
            v0=num("v0", 5.0),
            maneuver=maneuver,
            throttle=num("throttle", 100.0),
            t_step=num("t_step", 1.0),
            t_end=num("t_end", 5.0),
            duration=num("duration", None),
            lash=parse_lash(lash),
            overrides=overrides,
        )
        # the parameter set, the values and the gear are checked before anything runs
        self.parameters(req).gear_ratio(req.gear)
        return req

    def parameters(self, req: Request):
        """The validated parameter set of a request (the starting design's own changes
        included when it names the server's parameter set)."""
        params = self._vehicle(req.vehicle)
        return params.with_overrides(req.overrides) if req.overrides else params

    def kernels_to_compile(self, req: Request) -> list[str]:
        """Names of the models whose compiled kernels a request's tip-in needs and that
        numba has not compiled into the cache yet: the request's model, and the rigid
        model whose response is the trend of the metrics (``[]`` on scipy's solver)."""
        if _solver() != "dopri5" or req.lash:
            return []
        from drivetrain.models.model import DrivelineModel
        from drivetrain.sweep.kernel import model_kernel

        model = self.model_of(req)
        models = [model]
        if model.name != "rigid":
            models.append(DrivelineModel("rigid", model.vehicle, model.gear))
        return [m.name for m in models
                if model_kernel(m).system.needs_compiling("batch_dopri5")]

    def model_of(self, req: Request):
        """The model of a request: with its lash a model with regimes (analysed in the
        regimes of steady motion), else the linear model (its equations are derived
        once per structure)."""
        from drivetrain.models import build_model

        return build_model(req.model, self.parameters(req), req.gear, lash=req.lash or None)

    # -- computations ---------------------------------------------------------------
    def simulate(self, req: Request):
        """(model, TimeResult) of a request, as ``drivetrain simulate`` runs it: with
        lash a model with non-linear elements, on LSODA; otherwise the linear model on
        its compiled kernel, except where the manoeuvre needs a slipping clutch (a
        launch, which :func:`~drivetrain.simulation.simulate` runs with regime
        switching, on LSODA too)."""
        from drivetrain.cli.simulate_cmd import maneuver_from_args
        from drivetrain.simulation import simulate

        maneuver = maneuver_from_args(req.args())
        model = self.model_of(req)
        # a model with regimes on LSODA (some 0.1 s): a kernel of its own would take
        # 10-20 s to compile for every new structure the user clicks to
        solver = "auto" if req.lash or maneuver.needs_clutch_slip else _solver()
        return model, simulate(model, maneuver, v0=req.v0, t_end=req.t_end, rtol=RTOL,
                               solver=solver)

    def simulation_document(self, req: Request) -> dict:
        """``{"columns": {...}, "metrics": {...}, "units": {...}}`` of a request.

        The columns are those of the ``drivetrain simulate`` CSV (display units); the
        metrics those of ``drivetrain simulate --json`` (none for a launch).
        """
        _, result = self.simulate(req)
        return {
            "columns": result_columns(result),
            "metrics": result_metrics(result, req.maneuver),
            "units": {result.signals[n].column: result.signals[n].display_unit
                      for n in result.csv_outputs},
        }

    def modes_document(self, req: Request) -> dict:
        """The JSON of ``drivetrain modes --json`` for the request's design, taken at
        the steady motion at the request's initial speed."""
        from drivetrain.cli.modes_cmd import modes_document

        return modes_document(self.model_of(req), vehicle_speed=req.v0)

    def analysis(self, req: Request, model=None) -> dict:
        """Modes (with each mode's energy shares per state) and the Bode data of a design,
        at the steady motion at the request's initial speed.

        ``model`` is the request's linear model where the caller has it already.
        """
        from drivetrain.cli.modes_cmd import modes_document
        from drivetrain.linear import frequency_response, mode_shapes

        model = self.model_of(req) if model is None else model
        doc = modes_document(model, shapes=True, vehicle_speed=req.v0)
        energy = mode_shapes(model.state_space(vehicle_speed=req.v0, energy_coordinates=True))
        share = np.abs(energy.shapes) ** 2
        share = share / share.sum(axis=0, keepdims=True)
        for k, entry in enumerate(doc["modes"]):
            entry["energy_share"] = dict(zip(energy.state_names, share[:, k].tolist(),
                                             strict=True))
        ss = model.state_space(("vehicle_speed", "vehicle_acceleration"),
                               vehicle_speed=req.v0)
        fr = frequency_response(ss, 2 * np.pi * BODE_HZ)
        bode = {"frequency_hz": BODE_HZ.tolist()}
        for out in ss.output_names:
            h = fr.pair(out, "engine_torque")
            with np.errstate(divide="ignore"):
                bode[out] = {
                    "magnitude_db": finite_list(20 * np.log10(np.abs(h))),
                    "phase_deg": finite_list(np.degrees(np.unwrap(np.angle(h)))),
                    "reference": fr.reference_unit(out, "engine_torque"),
                }
        return {"modes": doc, "bode": bode}

    def csv_text(self, req: Request) -> str:
        """The run of a request as the CSV text ``drivetrain simulate --out`` writes."""
        from drivetrain.io.table import csv_text

        return csv_text(self.simulate(req)[1].csv_columns())

    def vehicle_toml(self, req: Request) -> str:
        """The request's design as a vehicle TOML that ``--vehicle FILE`` loads."""
        from drivetrain.parameters import vehicle_to_toml

        return vehicle_to_toml(self.parameters(req))

    def equations_text(self) -> str:
        """The starting model's state equations, as ``drivetrain equations`` prints them."""
        m = self.baseline_model
        return f"# {m.name}: {m.spec.description} ({m.spec.figure})\n{m.equations.to_text()}"

    def word_bond_graph(self) -> list[tuple[str, str]]:
        """The starting model's word bond graph: (component, component) power bonds."""
        return list(self.baseline_model.assembly.links)


def finite_list(values) -> list:
    """The values as a list of floats, NaN and infinities as None (JSON has neither)."""
    a = np.asarray(values, dtype=float)
    out = a.tolist()
    bad = np.flatnonzero(~np.isfinite(a))
    for i in bad:
        out[i] = None
    return out


def result_columns(result) -> dict[str, list[float | None]]:
    """The columns of a run's ``drivetrain simulate`` CSV (``TimeResult.csv_columns``)
    as lists, a value that is not finite as None."""
    return {name: finite_list(values) for name, values in result.csv_columns().items()}


def result_metrics(result, maneuver: str) -> dict | None:
    """The driveability metrics of ``drivetrain simulate --json`` (NaN as None), or None
    for a launch."""
    if maneuver == "launch":
        return None
    return {k: (None if isinstance(v, float) and v != v else v)
            for k, v in result.metrics.to_dict().items()}


@lru_cache(maxsize=1)
def _solver() -> str:
    """The compiled Dormand-Prince kernel where numba is installed, else scipy's solver."""
    try:
        import numba  # noqa: F401
    except ImportError:  # pragma: no cover - numba is in the fast extra
        return "auto"
    return "dopri5"
