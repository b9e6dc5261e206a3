"""``drivetrain app``: an interactive window with sliders for a design study."""

from __future__ import annotations

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser(
        "app",
        help="interactive study: sliders for stiffness, damping, inertia; live tip-in",
        description="Open an interactive window: move the sliders and watch the tip-in and "
        "the shuffle mode change. With --snapshot, save the window as an image instead.",
    )
    from drivetrain.cli.common import add_model_option

    add_model_option(p)
    p.add_argument(
        "--vehicle",
        default="textbook",
        metavar="SET_OR_TOML",
        help="shipped parameter set name or a TOML file the sliders start from (default "
        "textbook)",
    )
    p.add_argument("--gear", type=int, default=1, metavar="N", help="selected gear (default 1)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="start from this parameter value, e.g. --set clutch.stiffness=800 (repeatable)",
    )
    p.add_argument(
        "--snapshot",
        default=None,
        metavar="FILE.png",
        help="save the study window to a file instead of opening it",
    )
    return p


def run(args) -> int:
    from drivetrain.app import StudyApp
    from drivetrain.cli.common import FIGURE, check_output, output_error, parse_sets, save_figure

    check_output(args.snapshot, "--snapshot", FIGURE)
    app = StudyApp(
        model=args.model, vehicle=args.vehicle, gear=args.gear, overrides=parse_sets(args.set)
    )
    fig = app.figure()
    if args.snapshot:
        with output_error("--snapshot", args.snapshot):
            save_figure(fig, args.snapshot)
        return 0
    import matplotlib.pyplot as plt

    plt.show()
    return 0
