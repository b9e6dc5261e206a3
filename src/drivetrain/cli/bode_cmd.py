"""``drivetrain bode``: engine torque to vehicle speed and acceleration (Example 6.5.5b)."""

from __future__ import annotations

import numpy as np
import sympy as sp

from drivetrain.cli.common import (
    CSV,
    FIGURE,
    add_model_options,
    check_output,
    model_from_args,
    output_error,
)
from drivetrain.cli.metrics_cmd import add_lash_option, add_operating_point_option
from drivetrain.errors import ParameterError
from drivetrain.figures import save_figure
from drivetrain.linear import frequency_response, transfer_function

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser(
        "bode",
        help="frequency response engine torque -> vehicle speed, accel.",
        description="Bode diagram of vehicle speed and acceleration per engine torque. "
        "Magnitudes are in dB re 1 output unit per input unit: 0 dB is 1 (m/s)/(N m) for "
        "the speed and 1 (m/s^2)/(N m) for the acceleration (the CSV headers and the plot "
        "say so too).",
    )
    add_model_options(p)
    add_lash_option(p, linearised=True)
    add_operating_point_option(p)
    p.add_argument("--csv", default=None, metavar="FILE.csv", help="write magnitude and phase CSV")
    p.add_argument("--plot", default=None, metavar="FILE.png", help="write the Bode plot")
    p.add_argument(
        "--points",
        type=int,
        default=400,
        help="frequency points from 0.01 to 100 Hz, at least 2 (default 400)",
    )
    p.add_argument(
        "--tf", action="store_true", help="print the transfer functions as rational functions of s"
    )
    return p


def run(args) -> int:
    if args.points < 2:
        raise ParameterError(
            f"--points {args.points}: a frequency grid needs at least 2 points (0.01 to 100 Hz)"
        )
    check_output(args.csv, "--csv", CSV)
    check_output(args.plot, "--plot", FIGURE)
    if args.lash:
        from drivetrain.cli.metrics_cmd import linearisable_model_from_args

        model = linearisable_model_from_args(args)
        # the driveline's own input: a slipping clutch's torque is no design input
        ss = model.state_space(("vehicle_speed", "vehicle_acceleration"),
                               vehicle_speed=args.v0).select(inputs="engine_torque")
    else:
        model = model_from_args(args)
        ss = model.state_space(("vehicle_speed", "vehicle_acceleration"),
                               vehicle_speed=args.v0)
    omega = 2 * np.pi * np.logspace(-2, 2, args.points)
    fr = frequency_response(ss, omega)
    if args.csv:
        with output_error("--csv", args.csv):
            fr.to_csv(args.csv)
    if args.plot:
        with output_error("--plot", args.plot):
            save_figure(fr.plot(), args.plot)
    if args.tf:
        for out in ss.output_names:
            tf = transfer_function(ss, "engine_torque", out, symbolic=True)
            print(f"{out} / engine_torque = {sp.sstr(sp.N(tf, 6))}")
    elif not args.csv and not args.plot:
        print(fr.to_dataframe().to_string(index=False, max_rows=40))
    return 0
