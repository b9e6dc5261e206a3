"""``drivetrain metrics``: driveability metrics of a simulated manoeuvre.

Also the options shared by the commands that reach the non-linear models: lash
(``--lash NAME=RAD``), the clutch's dry friction (implied by the ``launch``
manoeuvre, ``--clutch-slip`` for slip in the engaged phase) and the anti-jerk
controller (``--antijerk-gain``, ``--antijerk-tau``).
"""

from __future__ import annotations

import json
import math

from drivetrain.cli.common import add_model_options, number, numeric_model_from_args, parse_sets
from drivetrain.errors import ParameterError

__all__ = [
    "add_parser",
    "run",
    "add_element_options",
    "add_nonlinear_options",
    "add_lash_option",
    "linearisable_model_from_args",
    "add_operating_point_option",
    "has_nonlinear_elements",
    "parse_lash",
    "nonlinear_model_from_args",
    "simulate_from_args",
    "json_number",
]


def parse_lash(items: list[str]) -> dict[str, float]:
    """``["driveshaft=0.05", ...]`` -> ``{"driveshaft": 0.05}`` (widths in rad)."""
    from drivetrain.components.backlash import LASH_LOCATIONS

    out: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name or not value.strip():
            raise ParameterError(f"--lash {item!r}: expected NAME=RAD, e.g. driveshaft=0.05")
        if name not in LASH_LOCATIONS:
            raise ParameterError(
                f"--lash {item!r}: {name!r} is not a lash location; expected one of "
                f"{', '.join(LASH_LOCATIONS)}"
            )
        try:
            width = float(value)
        except ValueError:
            raise ParameterError(f"--lash {item!r}: {value.strip()!r} is not a number") from None
        if not math.isfinite(width) or width < 0:
            raise ParameterError(f"--lash {item!r}: the width must be a finite number >= 0 rad")
        out[name] = width
    return out


def add_lash_option(p, linearised: bool = False) -> None:
    """--lash NAME=RAD (repeatable); `linearised` for a command that linearises in the
    regime of steady motion."""
    p.add_argument(
        "--lash",
        action="append",
        default=[],
        metavar="NAME=RAD",
        help="lash (total free play, rad) in gearbox, final_drive or driveshaft (repeatable)"
        + ("; linearised in the regime of steady motion (lash in contact)"
           if linearised else ""),
    )


def add_operating_point_option(p) -> None:
    """--v0: the steady motion a command that linearises takes its state space at."""
    p.add_argument(
        "--v0", type=number, default=5.0, metavar="M_S",
        help="vehicle speed of the steady motion the state space is taken at [m/s] "
        "(default 5); with --lash it sets the flank each lash is on (a linear model's "
        "state space is the same at every speed)",
    )


def linearisable_model_from_args(args):
    """The model of a command that analyses a state space: with its ``--lash``, a model
    with regimes (its state space is its linearisation in the regimes of steady
    motion); without, the model's numeric system (no sympy where its plan is stored)."""
    if args.lash:
        from drivetrain.models import build_model

        return build_model(args.model, args.vehicle, args.gear, parse_sets(args.set) or None,
                           lash=parse_lash(args.lash))
    return numeric_model_from_args(args)


def add_nonlinear_options(p) -> None:
    """--lash, --clutch-slip, --clamp-force, --antijerk-gain, --antijerk-tau."""
    add_element_options(p)
    p.add_argument(
        "--antijerk-gain",
        type=number,
        default=0.0,
        metavar="NMS",
        help="anti-jerk feedback gain on engine minus wheel speed [N m s/rad] (default 0)",
    )
    p.add_argument(
        "--antijerk-tau",
        type=number,
        default=0.0,
        metavar="S",
        help="time constant of the anti-jerk torque shaping [s] (default 0: none)",
    )


def add_element_options(p) -> None:
    """--lash, --clutch-slip, --clamp-force: the non-linear elements of the model."""
    add_lash_option(p)
    p.add_argument(
        "--clutch-slip",
        action="store_true",
        help="let the clutch slip when the torque exceeds its capacity (dry friction)",
    )
    p.add_argument(
        "--clamp-force",
        type=number,
        default=None,
        metavar="N",
        help="clamp force of the engaged clutch [N] (default 3000; implies --clutch-slip)",
    )


def add_solver_options(p) -> None:
    """--rtol, --solver."""
    from drivetrain.simulation.solvers import SOLVER_NAMES

    p.add_argument("--rtol", type=number, default=1e-8, help="relative tolerance (default 1e-8)")
    p.add_argument(
        "--solver",
        default="auto",
        choices=SOLVER_NAMES,
        help="integrator: auto (scipy's LSODA, or Radau where the model is stiff), one of "
        "scipy's methods, or a compiled kernel, dopri5 or rosenbrock (numba); default auto",
    )


def has_nonlinear_elements(args) -> bool:
    """True when the options name non-linear elements of the model (lash, clutch
    friction); a launch and the anti-jerk controller are the simulation's to handle."""
    return bool(args.lash or args.clutch_slip or args.clamp_force is not None)


def nonlinear_model_from_args(args):
    """The non-linear model the options describe."""
    from drivetrain.models import build_model
    from drivetrain.nonlinear import ClutchFrictionParameters

    friction = None
    if args.clutch_slip or args.clamp_force is not None:
        force = {} if args.clamp_force is None else {"clamp_force": args.clamp_force}
        friction = ClutchFrictionParameters(**force)
    return build_model(
        args.model,
        args.vehicle,
        args.gear,
        parse_sets(args.set) or None,
        lash=parse_lash(args.lash) or None,
        clutch_friction=friction,
    )


def controller_from_args(args):
    """The anti-jerk controller of the options, or None."""
    if not (args.antijerk_gain or args.antijerk_tau):
        return None
    from drivetrain.control import AntiJerkController

    return AntiJerkController(gain=args.antijerk_gain, time_constant=args.antijerk_tau)


def simulate_from_args(args, maneuver):
    """(model, result) for the simulate options, non-linear where the options need it.

    A run in which the engine left its map says so in one line on stderr.
    """
    model, result = _simulate(args, maneuver)
    if result.map_excursions:
        import sys

        from drivetrain.engine import EngineTorqueMap
        from drivetrain.simulation.excursions import excursion_line

        speeds = EngineTorqueMap.from_vehicle(model.vehicle).speed_range
        command = getattr(args, "command", "simulate")
        print(f"drivetrain {command}: warning: {excursion_line(result.map_excursions, speeds)}",
              file=sys.stderr)
    return model, result


def _simulate(args, maneuver):
    from drivetrain.cli.progress import SimulationProgress
    from drivetrain.simulation import simulate
    from drivetrain.simulation.solvers import solver_of

    regimes = has_nonlinear_elements(args)
    if regimes:
        model = nonlinear_model_from_args(args)
    elif str(args.model).endswith(".toml"):
        # a custom chain is built every time; its kernel comes from its equations
        from drivetrain.cli.common import model_from_args

        model = model_from_args(args)
    else:
        model = numeric_model_from_args(args)
    command = f"drivetrain {getattr(args, 'command', 'simulate')}"
    controller = controller_from_args(args)
    solver = solver_of(args.solver)
    if solver.compiled:
        from drivetrain.simulation.simulate import model_for_run

        # the model simulate runs this on, to tell whether its kernels exist
        model = model_for_run(model, maneuver, controller)
        _announce_compiling(command, model, solver, controller)
    progress = SimulationProgress(command, args.t_end)
    try:
        result = simulate(model, maneuver, v0=args.v0, t_end=args.t_end, rtol=args.rtol,
                          progress=progress, controller=controller, solver=solver)
    finally:
        progress.close()
    return model, result


def _announce_compiling(command: str, model, solver, controller=None) -> None:
    """One line on stderr where a compiled solver's kernel is about to be compiled (the
    first run of its structure in a cache directory): the batch kernel a run of a
    linear model is one variant of, or the kernels with regime events of the phases of
    a model with regimes (with the controller's law, if there is one); `solver` is a
    compiled :class:`~drivetrain.simulation.solvers.Solver`."""
    import sys

    if model.regimes is not None:
        control = None if controller is None else controller.structure
        kernels = [(model.regimes.kernel(phase, control), f"events_{solver.name}")
                   for phase in model.regimes.phases]
    else:
        from drivetrain.sweep.kernel import model_kernel

        kernels = [(model_kernel(model).system, f"batch_{solver.name}")]
    n = sum(system.needs_compiling(kernel) for system, kernel in kernels)
    if n:
        what = "kernel" if n == 1 else f"kernels of its {n} clutch phases"
        print(f"{command}: compiling the {solver.name} {what} once for this model "
              f"structure ({10 * n}-{20 * n} s; later runs of it load the machine code "
              "from the cache)", file=sys.stderr, flush=True)


def json_number(v):
    """A JSON-safe value: NaN and infinities become null."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def add_parser(sub):
    from drivetrain.cli.simulate_cmd import add_maneuver_options

    p = sub.add_parser(
        "metrics",
        help="driveability metrics of a manoeuvre",
        description="Simulate a manoeuvre and report its driveability metrics "
        "(response delay, first peak, peak-to-peak, jerk, shuffle, settling, VDV).",
    )
    add_model_options(p)
    add_maneuver_options(p)
    add_nonlinear_options(p)
    add_solver_options(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    return p


def run(args) -> int:
    from drivetrain.cli.simulate_cmd import maneuver_from_args
    from drivetrain.metrics import DriveabilityMetrics

    maneuver = maneuver_from_args(args)
    model, result = simulate_from_args(args, maneuver)
    metrics = result.metrics
    values = metrics.to_dict()
    if args.json:
        doc = {
            "model": model.name,
            "maneuver": maneuver.name,
            "metrics": {k: json_number(v) for k, v in values.items()},
            "metric_units": DriveabilityMetrics.units(),
        }
        energy = getattr(result, "energy", None)
        if energy is not None:
            doc["energy_balance"] = energy.to_dict()
            doc["events"] = [e.to_dict() for e in result.events]
        print(json.dumps(doc, indent=2))
        return 0
    columns = DriveabilityMetrics.column_names()
    print(f"{model.name} {maneuver.name}: driveability metrics")
    for k, v in values.items():
        print(f"  {columns[k]:34s} {v!s:>14}" if isinstance(v, bool | int) else
              f"  {columns[k]:34s} {v:14.6g}")
    return 0
