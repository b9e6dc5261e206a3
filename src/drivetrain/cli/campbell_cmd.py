"""``drivetrain campbell``: natural frequencies over engine speed against engine orders."""

from __future__ import annotations

import json

import numpy as np

from drivetrain.cli.common import (
    FIGURE,
    add_model_options,
    check_output,
    number,
    output_error,
    parse_sets,
)
from drivetrain.cli.metrics_cmd import add_lash_option, parse_lash
from drivetrain.errors import ParameterError
from drivetrain.figures import save_figure

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser(
        "campbell",
        help="Campbell diagram: modes over engine speed against engine orders",
        description="Linearise the model about steady motion at each engine speed (in the "
        "regime every lash is in there) and cross its modes with the engine-order lines.",
    )
    add_model_options(p)
    add_lash_option(p, linearised=True)
    p.add_argument(
        "--cylinders",
        type=int,
        default=4,
        metavar="N",
        help="cylinders of the four-stroke engine: firing orders N/2, N, 3N/2 (default 4)",
    )
    p.add_argument(
        "--orders",
        type=number,
        nargs="+",
        default=None,
        metavar="ORDER",
        help="engine orders instead of the firing orders",
    )
    p.add_argument("--rpm-min", type=number, default=1000.0, help="lowest speed [rpm] (1000)")
    p.add_argument("--rpm-max", type=number, default=6000.0, help="highest speed [rpm] (6000)")
    p.add_argument("--points", type=int, default=51, help="number of speeds (default 51)")
    p.add_argument("--plot", default=None, metavar="FILE.png", help="write the diagram")
    p.add_argument("--json", action="store_true", help="print JSON")
    return p


def run(args) -> int:
    from drivetrain.models import build_model
    from drivetrain.nonlinear import campbell_diagram, firing_orders

    check_output(args.plot, "--plot", FIGURE)
    if not 0 < args.rpm_min < args.rpm_max:
        raise ParameterError(
            f"--rpm-min {args.rpm_min} and --rpm-max {args.rpm_max}: expected 0 < min < max"
        )
    if args.points < 2:
        raise ParameterError(f"--points {args.points}: expected at least 2")
    orders = args.orders if args.orders else firing_orders(args.cylinders)
    model = build_model(
        args.model,
        args.vehicle,
        args.gear,
        parse_sets(args.set) or None,
        lash=parse_lash(args.lash) or None,
    )
    speeds = np.linspace(args.rpm_min, args.rpm_max, args.points)
    diagram = campbell_diagram(model, speeds, orders)
    if args.plot:
        with output_error("--plot", args.plot):
            save_figure(diagram.plot(), args.plot)
    if args.json:
        doc = diagram.to_json_dict()
        doc["gear"] = model.gear
        doc["no_crossing_reason"] = diagram.result.no_crossing_reason()
        print(json.dumps(doc, indent=2))
        return 0
    result = diagram.result
    print(f"{model.name}, gear {model.gear}: {result.n_modes} oscillatory modes, "
          f"orders {', '.join(f'{o:g}' for o in result.orders)}")
    f = result.natural_frequency_hz
    for k in range(result.n_modes):
        col = f[:, k]
        ok = np.isfinite(col)
        if ok.any():
            print(f"  mode {k + 1}: {np.min(col[ok]):8.3f} to {np.max(col[ok]):8.3f} Hz")
    if not result.crossings:
        print(f"  {result.no_crossing_reason()}")
    for c in result.crossings:
        print(f"  mode {c.mode + 1} meets order {c.order:g} at {c.speed_rpm:8.1f} rpm "
              f"({c.frequency_hz:.2f} Hz)")
    if diagram.regimes and diagram.regimes[0]:
        print("  regimes: " + ", ".join(f"{k} {v}" for k, v in diagram.regimes[0].items()))
    if args.plot:
        print(f"  wrote {args.plot}")
    return 0
