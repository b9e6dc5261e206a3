"""``drivetrain modes``: natural frequencies and damping ratios (Example 6.5.5)."""

from __future__ import annotations

import json

from drivetrain.cli.common import add_model_options
from drivetrain.cli.metrics_cmd import (
    add_lash_option,
    add_operating_point_option,
    linearisable_model_from_args,
)

__all__ = ["add_parser", "run", "modes_document"]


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
    add_lash_option(p, linearised=True)
    add_operating_point_option(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--shapes",
        action="store_true",
        help="also print each mode's dominant states and components",
    )
    return p


def modes_document(model, *, shapes: bool = False, vehicle_speed: float = 5.0) -> dict:
    """The JSON document of ``drivetrain modes --json`` for a model.

    Parameters
    ----------
    model : Model
        The model (:class:`drivetrain.models.Model`: anything with ``name`` and
        ``state_space``).
    shapes : bool
        Also list each mode's dominant states and components.
    vehicle_speed : float
        Speed of the steady motion the state space is taken at [m/s] (it sets the
        regimes of a model with regimes).
    """
    from drivetrain.linear import mode_names, mode_shapes, modes

    result = modes(model.state_space(vehicle_speed=vehicle_speed))
    # compare mode shapes by stored energy, not by the states' mixed units
    energy = mode_shapes(model.state_space(vehicle_speed=vehicle_speed,
                                           energy_coordinates=True))
    doc = {"model": model.name, **result.to_json_dict()}
    regimes = _regimes(model, vehicle_speed)
    if regimes:
        doc["regimes"] = regimes
    for entry, name in zip(doc["modes"], mode_names(energy), strict=True):
        entry["name"] = name
    if shapes:
        for entry, states, comps in zip(
            doc["modes"], energy.dominant_states, energy.dominant_components, strict=True
        ):
            entry["dominant_states"] = list(states)
            entry["dominant_components"] = list(comps)
    return doc


def _regimes(model, vehicle_speed: float) -> dict[str, str]:
    """The regime of every element of a model with regimes at steady motion at
    `vehicle_speed` [m/s] (where its state space is taken), else {}."""
    if not getattr(model, "elements", ()):
        return {}
    return model.regimes.steady_regimes(vehicle_speed)


def run(args) -> int:
    from drivetrain.linear import mode_names, mode_shapes, modes

    model = linearisable_model_from_args(args)
    if args.json:
        print(json.dumps(modes_document(model, shapes=args.shapes, vehicle_speed=args.v0),
                         indent=2))
        return 0
    result = modes(model.state_space(vehicle_speed=args.v0))
    # compare mode shapes by stored energy, not by the states' mixed units
    shapes = mode_shapes(model.state_space(vehicle_speed=args.v0, energy_coordinates=True))
    names = mode_names(shapes)
    print(f"{model.name}, gear {model.gear}")
    regimes = _regimes(model, args.v0)
    if regimes:
        print("  regimes: " + ", ".join(f"{k} {v}" for k, v in regimes.items()))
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
