"""``drivetrain modes``: natural frequencies and damping ratios (Example 6.5.5)."""

from __future__ import annotations

import json

from drivetrain.cli.common import add_model_options, numeric_model_from_args

__all__ = ["add_parser", "run"]


def add_parser(sub):
    p = sub.add_parser(
        "modes",
        help="natural frequencies and damping ratios",
        description="Eigenvalues, natural frequencies and damping ratios, as damp, each "
        "mode named from where its energy lies: rigid-body (no twist), shuffle (the "
        "lowest oscillatory mode that moves the vehicle) or the component holding most "
        "of it (clutch, driveshaft, final_drive).",
    )
    add_model_options(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--shapes",
        action="store_true",
        help="also print each mode's dominant states and components",
    )
    return p


def run(args) -> int:
    from drivetrain.linear import mode_names, mode_shapes, modes

    model = numeric_model_from_args(args)
    ss = model.state_space()
    result = modes(ss)
    # compare mode shapes by stored energy, not by the states' mixed units
    shapes = mode_shapes(model.state_space(energy_coordinates=True))
    names = mode_names(shapes)
    if args.json:
        doc = {"model": model.name, **result.to_json_dict()}
        for entry, name in zip(doc["modes"], names, strict=True):
            entry["name"] = name
        if args.shapes:
            for entry, states, comps in zip(
                doc["modes"], shapes.dominant_states, shapes.dominant_components, strict=True
            ):
                entry["dominant_states"] = list(states)
                entry["dominant_components"] = list(comps)
        print(json.dumps(doc, indent=2))
        return 0
    print(f"{model.name}, gear {model.gear}")
    header, rule, *rows = result.table().split("\n")
    print(f"{header}  Mode")
    print(rule + "-" * 12)
    for row, name in zip(rows, names, strict=True):
        print(f"{row}  {name}")
    if args.shapes:
        print("\nDominant components of each mode:")
        for k, (lam, comps) in enumerate(
            zip(result.eigenvalues, shapes.dominant_components, strict=True)
        ):
            print(f"  mode {k + 1} ({lam:.4g}): {', '.join(comps)}")
    return 0
