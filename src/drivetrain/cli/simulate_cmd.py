"""``drivetrain simulate``: tip-in, tip-out, pulse, ramp or table manoeuvre of a model."""

from __future__ import annotations

import contextlib
import json
import math

from drivetrain.cli.common import (
    CSV,
    FIGURE,
    add_model_options,
    check_output,
    number,
    output_error,
)
from drivetrain.cli.metrics_cmd import (
    add_nonlinear_options,
    add_solver_options,
    json_number,
    simulate_from_args,
)
from drivetrain.errors import ParameterError
from drivetrain.figures import FigureProcess
from drivetrain.simulation import (
    MANEUVER_NAMES,
    Launch,
    ThrottlePulse,
    ThrottleRamp,
    ThrottleTable,
    TipIn,
    TipOut,
)

__all__ = ["add_parser", "run", "maneuver_from_args", "add_maneuver_options"]


def add_maneuver_options(p):
    """--maneuver, --throttle, --t-step, --t-end, --v0, --duration, --table."""
    p.add_argument(
        "--v0",
        type=number,
        default=5.0,
        metavar="M_S",
        help="initial vehicle speed [m/s] (default 5)",
    )
    p.add_argument(
        "--maneuver", default="tip-in", choices=MANEUVER_NAMES, help="manoeuvre (default tip-in)"
    )
    p.add_argument(
        "--throttle",
        type=number,
        default=100.0,
        metavar="PCT",
        help="throttle after the event [%%] (default 100)",
    )
    p.add_argument(
        "--t-step",
        type=number,
        default=1.0,
        metavar="S",
        help="time of the throttle event [s] (default 1)",
    )
    p.add_argument(
        "--t-end", type=number, default=5.0, metavar="S", help="end time [s] (default 5)"
    )
    p.add_argument(
        "--duration",
        type=number,
        default=None,
        metavar="S",
        help="pulse length (default 3 s), ramp time (default 0.5 s) or clutch pedal "
        "release time of a launch (default 1 s)",
    )
    p.add_argument(
        "--table",
        default=None,
        metavar="CSV",
        help="throttle table for --maneuver table (columns time_s, throttle_pct)",
    )


def maneuver_from_args(args):
    """The manoeuvre object the options describe."""
    if args.t_end <= args.t_step and args.maneuver != "table":
        raise ParameterError(f"--t-end {args.t_end} must be after --t-step {args.t_step}")
    if args.maneuver == "tip-in":
        return TipIn(throttle=args.throttle, t_step=args.t_step)
    if args.maneuver == "tip-out":
        return TipOut(t_step=args.t_step)
    if args.maneuver == "pulse":
        return ThrottlePulse(
            throttle=args.throttle,
            t_step=args.t_step,
            duration=3.0 if args.duration is None else args.duration,
        )
    if args.maneuver == "ramp":
        return ThrottleRamp(
            throttle=args.throttle,
            t_step=args.t_step,
            duration=0.5 if args.duration is None else args.duration,
        )
    if args.maneuver == "launch":
        # from rest: throttle opens at --t-step, the pedal is released 0.1 s later
        return Launch(
            throttle=args.throttle,
            t_step=args.t_step,
            clutch_start=args.t_step + 0.1,
            clutch_duration=1.0 if args.duration is None else args.duration,
        )
    if args.table is None:
        raise ParameterError("--maneuver table needs --table FILE.csv")
    return ThrottleTable.from_csv(args.table)


def add_parser(sub):
    p = sub.add_parser(
        "simulate",
        help="simulate a throttle manoeuvre",
        description="Simulate a throttle manoeuvre from steady motion.",
    )
    add_model_options(p)
    add_maneuver_options(p)
    add_nonlinear_options(p)
    p.add_argument("--out", default=None, metavar="FILE.csv", help="write the time response CSV")
    p.add_argument("--plot", default=None, metavar="FILE.png", help="write a plot")
    p.add_argument(
        "--json",
        action="store_true",
        help="print the driveability metrics and final values (with their units) as JSON",
    )
    add_solver_options(p)
    return p


def run(args) -> int:
    check_output(args.out, "--out", CSV)
    check_output(args.plot, "--plot", FIGURE)
    maneuver = maneuver_from_args(args)
    # the figure is drawn by a second process, which imports matplotlib while this
    # one computes (drivetrain.figures); the command line starts it first of all
    with contextlib.ExitStack() as stack:
        painter = getattr(args, "_painter", None)
        if args.plot and painter is None:
            painter = stack.enter_context(FigureProcess())
        model, result = simulate_from_args(args, maneuver)
        if args.plot:
            panels, title = result.figure_panels()
            painter.send(args.plot, "time_panels", result.time, panels, title=title)
        if args.out:
            with output_error("--out", args.out):
                result.to_csv(args.out)
        if args.plot:
            with output_error("--plot", args.plot):
                painter.wait()
    shown = [result.signals[n] for n in result.csv_outputs]
    final = {s.column: float(s.to_display(result.outputs[s.name][-1])) for s in shown}
    if args.json:
        doc = {
            "model": model.name,
            "maneuver": maneuver.name,
            "method": result.info["method"],
            "final": final,
            "units": {s.column: s.display_unit for s in shown},
        }
        if maneuver.name in ("tip-in", "tip-out", "pulse", "ramp", "table"):
            doc["metrics"] = {
                k: (None if isinstance(v, float) and v != v else v)
                for k, v in result.metrics.to_dict().items()
            }
            doc["metric_units"] = type(result.metrics).units()
        if getattr(result, "energy", None) is not None:
            doc["energy_balance"] = {k: json_number(v) for k, v in result.energy.to_dict().items()}
            doc["events"] = [e.to_dict() for e in result.events]
        if maneuver.name == "launch":
            doc["lock_up_time_s"] = json_number(result.lock_up_time)
            doc["clutch_slip_energy_j"] = json_number(result.clutch_slip_energy)
        doc["map_excursions"] = [e.to_dict() for e in result.map_excursions]
        print(json.dumps(doc, indent=2))
    else:
        print(f"{model.name} {maneuver.name}: {len(result.time)} samples, t_end {args.t_end} s")
        for s in shown:
            print(f"  final {s.heading:28s} {final[s.column]:12.5g}")
        if maneuver.name == "launch":
            print(f"  {_launch_line(result)}")
        for line in _event_lines(result):
            print(f"  {line}")
        if args.out:
            print(f"  wrote {args.out}")
        if args.plot:
            print(f"  wrote {args.plot}")
    return 0


#: Regime changes listed in the text output; --json lists all of them.
EVENT_LINES = 20


def _launch_line(result) -> str:
    """Lock-up time, speeds there and the slip energy of a launch, in one line."""
    energy = f"the faces absorbed {result.clutch_slip_energy:.0f} J"
    t = result.lock_up_time
    if t != t:
        return f"clutch still slipping at {result.time[-1]:g} s; {energy}"
    rpm = result.at("engine_speed", t) * 30.0 / math.pi
    return (
        f"clutch lock-up at {t:.3f} s ({rpm:.0f} rpm, {result.at('vehicle_speed', t):.3g} "
        f"m/s); {energy} while slipping"
    )


def _event_lines(result) -> list[str]:
    """The lash and damper-stage events of a non-linear run, one per line."""
    events = [e for e in getattr(result, "events", []) if e.element != "clutch"]
    if not events:
        return []
    lines = [f"{len(events)} regime changes (lash, damper stages):"]
    lines += [
        f"  {e.time:9.4f} s  {e.element}: {e.before} -> {e.after}" for e in events[:EVENT_LINES]
    ]
    if len(events) > EVENT_LINES:
        lines.append(f"  ... {len(events) - EVENT_LINES} more (--json lists them all)")
    return lines
