"""``drivetrain export fmu``: the model as an FMU (FMI 2.0, Model Exchange and Co-Simulation)."""

from __future__ import annotations

from drivetrain.cli.common import (
    add_model_options,
    check_output,
    model_from_args,
    number,
    output_error,
)
from drivetrain.errors import ParameterError

__all__ = ["add_parser", "run"]

FMU = {".fmu": "Functional Mock-up Unit (FMI 2.0)"}


def add_parser(sub):
    p = sub.add_parser(
        "export",
        help="export a model for other tools (an FMU)",
        description="Export a model for other simulation tools.",
    )
    formats = p.add_subparsers(dest="format", metavar="FORMAT")
    formats.required = True
    fmu = formats.add_parser(
        "fmu",
        help="an FMI 2.0 FMU (Model Exchange and Co-Simulation)",
        description="Write an FMI 2.0 FMU of a linear model: C source generated from its "
        "equations, compiled with the system's C compiler, with the throttle as its input "
        "and the outputs of the simulate CSV. See docs/fmu.md.",
    )
    add_model_options(fmu)
    fmu.add_argument("--out", required=True, metavar="FILE.fmu", help="the FMU to write")
    fmu.add_argument(
        "--v0", type=number, default=5.0, metavar="M_S",
        help="vehicle speed of the steady motion the FMU starts in [m/s] (default 5)",
    )
    fmu.add_argument(
        "--source-only", action="store_true",
        help="write the sources without compiling a binary (no C compiler needed)",
    )
    fmu.add_argument(
        "--lash", action="append", default=[], metavar="NAME=RAD",
        help="not exported: a lash needs state events (the command refuses it)",
    )
    fmu.add_argument(
        "--clutch-slip", action="store_true",
        help="not exported: a slipping clutch needs state events (the command refuses it)",
    )
    return p


def run(args) -> int:
    from drivetrain.export import export_fmu

    if args.lash or args.clutch_slip:
        what = "--lash" if args.lash else "--clutch-slip"
        raise ParameterError(
            f"{what}: FMU export covers linear drivelines only; a lash or a slipping clutch "
            "switches regime, which the FMU has no state events for (see docs/fmu.md)"
        )
    check_output(args.out, "--out", FMU)
    model = model_from_args(args)
    with output_error("--out", args.out):
        done = export_fmu(args.out, model, v0=args.v0, source_only=args.source_only)
    kind = "source-only FMU" if done.binary is None else f"FMU with {done.binary}"
    print(f"{model.name}, gear {model.gear}: wrote {args.out} ({kind})")
    print(f"  {len(done.states)} states, outputs {', '.join(done.outputs)}")
    print(f"  {len(done.parameters)} parameters; throttle start {done.throttle_start:.6g} % "
          f"(steady motion at {args.v0:g} m/s, engine torque {done.steady_torque:.6g} N m)")
    return 0
