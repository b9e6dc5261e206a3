"""``drivetrain report``: an HTML page with PNG figures of the chapter's section 6.5."""

from __future__ import annotations

import sys
import time

from drivetrain.cli.common import parse_sets
from drivetrain.report import build_report

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser(
        "report",
        help="HTML report of the chapter's examples 6.5.1-6.5.5, problems 6.8-6.10",
        description=(
            "Write DIR/index.html and DIR/*.png: steady states, tip-in responses, "
            "state-space matrices, Table 6.2, the Bode plot and problems 6.8-6.10."
        ),
    )
    p.add_argument(
        "--out", required=True, metavar="DIR", help="report folder (created; its parent must exist)"
    )
    p.add_argument(
        "--vehicle",
        default="textbook",
        metavar="SET_OR_TOML",
        help="shipped parameter set name or a TOML file (default textbook)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter, e.g. --set clutch.stiffness=800 (repeatable)",
    )
    return p


def run(args) -> int:
    start = time.monotonic()

    def progress(stage: str) -> None:
        # the report takes a quarter of a minute or more: say what it is doing
        print(f"drivetrain report: {stage} ({time.monotonic() - start:.0f} s)",
              file=sys.stderr, flush=True)

    index = build_report(
        args.out, vehicle=args.vehicle, overrides=parse_sets(args.set) or None,
        progress=progress,
    )
    print(f"wrote {index}")
    return 0
