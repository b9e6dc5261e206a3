"""``drivetrain cache``: where the cache is, what it holds, and clearing it."""

from __future__ import annotations

import json

__all__ = ["add_parser", "run"]

_LABELS = {
    "kernels": "generated kernel modules",
    "sources": "recorded kernel sources",
    "equations": "derived equations",
    "plans": "model and sweep plans",
}


def add_parser(sub):
    p = sub.add_parser(
        "cache",
        help="show or clear the cache of compiled kernels and derived equations",
        description=(
            "The cache directory ($DRIVETRAIN_CACHE_DIR, else $XDG_CACHE_HOME/drivetrain, "
            "else ~/.cache/drivetrain) keeps compiled kernels, derived equations and model "
            "and sweep plans between runs."
        ),
    )
    actions = p.add_subparsers(dest="action", metavar="ACTION")
    actions.required = True
    info = actions.add_parser("info", help="where the cache is, how big, what it holds")
    info.add_argument("--json", action="store_true", help="print JSON")
    actions.add_parser("clear", help="delete everything drivetrain put in the cache")
    return p


def _size(n: int) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{n} B"


def run(args) -> int:
    from drivetrain.cache import cache_info, clear_cache

    if args.action == "clear":
        done = clear_cache()
        print(f"removed {done['files']} files ({_size(done['bytes'])}) from {done['path']}")
        if done["other_files"]:
            print(f"left {done['other_files']} files that drivetrain did not write")
        return 0
    info = cache_info()
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"cache directory {info['path']} ({info['state']})")
    sizes = info["bytes_by_kind"]
    for kind, label in _LABELS.items():
        print(f"  {label:26s} {info['entries'][kind]:6d}  {_size(sizes[kind]):>9s}")
    print(f"  {'compiled code (numba)':26s} {info['numba_files']:6d}  "
          f"{_size(info['numba_bytes']):>9s}  files")
    if info["legacy_files"]:
        print(f"  {'entries of earlier releases':26s} {info['legacy_files']:6d}  "
              f"{_size(sizes['legacy']):>9s}")
    print(f"  {'total':26s} {'':6s}  {_size(info['bytes']):>9s}")
    if info["other_files"]:
        print(f"  and {info['other_files']} files that drivetrain did not write "
              "(clear leaves them)")
    return 0
