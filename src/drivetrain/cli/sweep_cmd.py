"""``drivetrain sweep``: modes and manoeuvre response over many parameter variants."""

from __future__ import annotations

import os
import sys

from drivetrain.cli.common import (
    FIGURE,
    add_model_options,
    check_output,
    model_from_args,
    number,
    output_error,
    parse_sets,
)
from drivetrain.cli.metrics_cmd import (
    add_element_options,
    has_nonlinear_elements,
    nonlinear_model_from_args,
)
from drivetrain.cli.simulate_cmd import add_maneuver_options, maneuver_from_args
from drivetrain.errors import ParameterError
from drivetrain.figures import save_figure

__all__ = ["add_parser", "run", "OUT_FORMATS"]

#: Formats of ``--out``, chosen by the file's extension.
OUT_FORMATS = {".parquet": "Parquet", ".csv": "CSV"}

_EPILOG = """\
examples:
  drivetrain sweep --vary clutch.stiffness=300:700:21 --out clutch.parquet
  drivetrain sweep --vary clutch.stiffness=300:700:50 --vary driveshaft.stiffness=7e3:13e3:50 \\
      --out grid.parquet --plot sensitivity.png --heatmap map.png
  drivetrain sweep --design lhs --samples 2000 --seed 1 --vary clutch.damping=5:20 \\
      --vary driveshaft.damping=100:300 --out lhs.parquet
  drivetrain sweep --vary clutch.stiffness=300:700:1000 --scheduler tcp://10.0.0.5:8786 \\
      --out big.parquet
  drivetrain sweep --lash driveshaft=0.03 --vary lash.driveshaft.width=0.01:0.05:9 \\
      --vary clutch.damping=5:20:4 --out lash.parquet
"""


def _positive_int(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 1")
    return value


def _non_negative_int(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 0")
    return value


def add_parser(sub):
    import argparse

    from drivetrain.simulation.solvers import COMPILED_SOLVERS

    p = sub.add_parser(
        "sweep",
        help="modes and tip-in response over many parameter variants",
        description=(
            "Sweep parameters of a model: per variant the shuffle frequency and damping "
            "(and higher oscillatory modes) and the manoeuvre's response figures (peak, "
            "minimum and final vehicle acceleration, time of the peak, first-cycle "
            "peak-to-peak, peak shaft twists), written to a Parquet or CSV file, one row "
            "per variant. Runs on all cores, or on a Dask cluster with --scheduler."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_model_options(p)
    add_maneuver_options(p)
    add_element_options(p)
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        required=True,
        metavar="NAME=START:STOP:COUNT|NAME=V1,V2,...",
        help="a varied parameter (dotted name, see 'drivetrain params', or with --lash "
        "lash.<location>.width, .contact_stiffness, .contact_damping, with --clutch-slip "
        "clutch_friction.clamp_force, .static_friction, .kinetic_friction, .mean_radius, "
        ".disc_inertia); START:STOP:COUNT "
        "gives COUNT evenly spaced values including both ends, V1,V2,... explicit values, "
        "START:STOP a range for --design lhs/mc (repeatable)",
    )
    p.add_argument(
        "--design",
        default="grid",
        choices=("grid", "list", "lhs", "mc"),
        help="grid: every combination (default); list: the i-th values of all --vary lists "
        "form variant i; lhs: Latin hypercube; mc: Monte Carlo (uniform)",
    )
    p.add_argument(
        "--samples", type=_positive_int, default=None, metavar="N",
        help="number of variants of --design lhs or mc",
    )
    p.add_argument(
        "--seed", type=_non_negative_int, default=None, metavar="S",
        help="seed of --design lhs or mc (reproducible designs)",
    )
    p.add_argument(
        "--scheduler", default=None, metavar="ADDRESS",
        help="Dask scheduler address, e.g. tcp://10.0.0.5:8786 (default: this machine, "
        "all cores)",
    )
    p.add_argument(
        "--out", required=True, metavar="FILE.parquet|FILE.csv",
        help="result table, Parquet (with the sweep description) or CSV by its extension",
    )
    p.add_argument(
        "--plot", default=None, metavar="FILE.png",
        help="sensitivity plot: shuffle frequency, damping ratio and peak acceleration "
        "against each varied parameter",
    )
    p.add_argument(
        "--heatmap", default=None, metavar="FILE.png",
        help="heat map of --heatmap-output over the first two varied parameters",
    )
    p.add_argument(
        "--heatmap-output", default="peak_acceleration", metavar="OUTPUT",
        help="output shown by --heatmap (default peak_acceleration)",
    )
    p.add_argument("--dt", type=number, default=1e-3, metavar="S",
                   help="output interval of the response figures [s] (default 0.001)")
    p.add_argument("--rtol", type=number, default=1e-6, help="relative tolerance (default 1e-6)")
    p.add_argument("--atol", type=number, default=1e-9, help="absolute tolerance (default 1e-9)")
    p.add_argument("--method", default="dopri5", choices=list(COMPILED_SOLVERS),
                   help="compiled integrator (default dopri5)")
    p.add_argument("--chunk-size", type=_positive_int, default=None, metavar="N",
                   help="variants per chunk (default 1024 per thread, 2000 per Dask task)")
    p.add_argument("--threads", type=_positive_int, default=None, metavar="N",
                   help="numba threads (default all cores; per task on a cluster: 1)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    return p


def _target(args):
    """The sweep kernel from the plan an earlier run stored, else the model of the options.

    The plan spares a repeated sweep of the same model, gear and structure of the
    parameter set (new ``--set`` values and another vehicle file of the structure
    too) importing sympy and building the model; any problem with the options is reported by
    building the model, exactly as without a plan.
    """
    from drivetrain.sweep.kernel import kernel_from_plan

    if has_nonlinear_elements(args):
        # each variant a run of the compiled kernels of its clutch phases
        return nonlinear_model_from_args(args)
    if not str(args.model).endswith(".toml"):
        overrides = parse_sets(args.set) or None
        kernel = kernel_from_plan(args.model, args.vehicle, args.gear, overrides)
        if kernel is not None:
            return kernel
    return model_from_args(args)


def _notice(line: str) -> None:
    print(f"drivetrain sweep: {line}", file=sys.stderr, flush=True)


def run(args) -> int:
    from drivetrain.sweep import make_design, parse_vary, run_sweep
    from drivetrain.sweep.kernel import output_columns

    out_format = check_output(args.out, "--out", OUT_FORMATS)
    check_output(args.plot, "--plot", FIGURE)
    check_output(args.heatmap, "--heatmap", FIGURE)
    paths = [os.path.abspath(p) for p in (args.out, args.plot, args.heatmap) if p]
    if len(set(paths)) != len(paths):
        raise ParameterError("--out, --plot and --heatmap must be different files")
    design = make_design(
        [parse_vary(v) for v in args.vary], args.design, args.samples, args.seed
    )
    if args.heatmap and len(design.names) < 2:
        raise ParameterError("--heatmap needs two varied parameters (two --vary options)")
    if args.threads is not None:
        import numba

        if args.threads > numba.config.NUMBA_NUM_THREADS:
            raise ParameterError(
                f"--threads {args.threads}: at most {numba.config.NUMBA_NUM_THREADS} "
                "(NUMBA_NUM_THREADS)"
            )
    model = _target(args)
    maneuver = maneuver_from_args(args)
    outputs = [c for c, _ in output_columns(model)]
    if args.heatmap and args.heatmap_output not in outputs:
        raise ParameterError(
            f"--heatmap-output {args.heatmap_output!r} is not an output of model "
            f"{model.name!r}; outputs: {', '.join(outputs)}"
        )
    result = run_sweep(
        design,
        model,
        maneuver=maneuver,
        v0=args.v0,
        t_end=args.t_end,
        dt=args.dt,
        rtol=args.rtol,
        atol=args.atol,
        solver=args.method,
        scheduler=args.scheduler,
        chunk_size=args.chunk_size,
        num_threads=args.threads,
        progress=False if args.quiet else None,
        notify=None if args.quiet else _notice,
    )
    # the table first: a figure that fails to draw or write costs only that figure
    with output_error("--out", args.out):
        if out_format == "csv":
            result.to_csv(args.out)
        else:
            result.to_parquet(args.out)
    figures = []
    if args.plot:
        with output_error("--plot", args.plot):
            save_figure(result.plot(), args.plot)
        figures.append(args.plot)
    if args.heatmap:
        with output_error("--heatmap", args.heatmap):
            save_figure(result.plot_heatmap(output=args.heatmap_output), args.heatmap)
        figures.append(args.heatmap)
    left = int((result.column("left_engine_map") == 1.0).sum())
    if left:
        print(f"drivetrain sweep: warning: {left} of {result.n_variants} variants left the "
              "engine map's speed range (column left_engine_map; docs/parameters.md)",
              file=sys.stderr)
    if not args.quiet:
        info = result.info
        print(
            f"{model.name} {maneuver.name}: {result.n_variants} variants ({design.kind}), "
            f"{info['elapsed_s']:.2f} s, {result.n_failed} failed"
        )
        print(f"  wrote {args.out}")
        for path in figures:
            print(f"  wrote {path}")
    return 0

