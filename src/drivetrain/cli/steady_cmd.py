"""``drivetrain steady``: states and engine torque for steady motion."""

from __future__ import annotations

import json

from drivetrain.cli.common import add_model_options, number, numeric_model_from_args

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser(
        "steady",
        help="steady state at a vehicle speed",
        description="Every state and the engine torque that holds a speed; the states in "
        "SI units, speeds in rpm and twists in degrees, each with its unit.",
    )
    add_model_options(p)
    p.add_argument("--v0", type=number, required=True, metavar="M_S", help="vehicle speed [m/s]")
    p.add_argument("--json", action="store_true", help="print JSON")
    return p


def run(args) -> int:
    model = numeric_model_from_args(args)
    ss = model.steady_state(args.v0)
    if args.json:
        print(json.dumps(ss.to_json_dict(), indent=2))
        return 0
    print(f"{model.name}, gear {model.gear}, v0 = {args.v0} m/s")
    for line in ss.summary().splitlines():
        print(f"  {line}")
    return 0
