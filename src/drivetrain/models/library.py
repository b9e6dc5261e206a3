"""The chapter's driveline models as component chains (section 6.4).

* ``full``: Fig 6.17, left and right wheels through the differential's DTF
  (a split final drive: :mod:`drivetrain.models.chain`);
* ``straight-ahead``: Fig 6.18, wheels combined, every compliance the vehicle has
  (clutch, driveshaft, and the crankshaft and tyres when the set gives them);
* ``rigid``: Figs 6.19-6.20, no compliance, one state;
* ``clutch``: Fig 6.21, clutch compliance only;
* ``driveshaft``: Fig 6.22, driveshaft compliance only;
* ``clutch-driveshaft``: Fig 6.23, both.

Each is the chain engine, clutch, gearbox, final drive, driveshaft, wheel, vehicle
of registered component types (:func:`model_chain`), built by
:func:`drivetrain.models.chain.build_chain` as a custom driveline is. A rigid
compliance is simply left out of the graph (``rigid = true``): the inertias it
separated fall into derivative causality and the engine merges them (section 6.4.3).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from drivetrain.components.backlash import LASH_LOCATIONS, BacklashParameters, resolve_backlash
from drivetrain.errors import ParameterError
from drivetrain.models.assembly import Assembly
from drivetrain.models.chain import ComponentSpec, build_chain
from drivetrain.models.specs import MODEL_NAMES, MODEL_SPECS, ModelSpec, model_spec
from drivetrain.parameters import VehicleParameters

__all__ = ["MODEL_NAMES", "ModelSpec", "MODEL_SPECS", "assemble_model", "model_chain"]


def model_chain(
    name: str,
    params: VehicleParameters,
    gear: int = 1,
    *,
    lash: Mapping[str, BacklashParameters] | None = None,
    engine_side: Sequence[tuple[str, Any]] = (),
) -> list:
    """The component chain of a named model (see :func:`assemble_model`).

    Without lash and engine-side parts every item is a :class:`ComponentSpec` whose
    values come from the vehicle set, the chain a TOML file of ``docs/drivelines.md``
    writes with the same types and options. Lash is placed as
    :class:`~drivetrain.components.backlash.Backlash` objects (a split model's
    driveshaft lash once per side, like the shafts).
    """
    spec = model_spec(name)
    for location in lash or {}:
        if location not in LASH_LOCATIONS:
            raise ParameterError(
                f"lash location {location!r} is not allowed; expected one of "
                f"{', '.join(LASH_LOCATIONS)}"
            )

    def lash_at(location: str) -> list:
        if not lash or location not in lash:
            return []
        d = params.driveshaft
        comp = resolve_backlash(
            location, lash[location], shaft_stiffness=d.stiffness, shaft_damping=d.damping
        )
        return [comp]

    # driveshaft lash takes the place of the shaft's spring and damper
    shaft_rigid = not spec.driveshaft or bool(lash and "driveshaft" in lash)
    return [
        ComponentSpec("engine", {"crank_compliance": spec.extras}),
        *engine_side,
        ComponentSpec("clutch", {"rigid": not spec.clutch}),
        *lash_at("gearbox"),
        ComponentSpec("gearbox", {"gear": gear}),
        *lash_at("final_drive"),
        ComponentSpec("final_drive", {"split": spec.split}),
        *lash_at("driveshaft"),
        ComponentSpec("shaft", {"rigid": shaft_rigid}),
        ComponentSpec("wheel", {"compliant_tyre": spec.extras}),
        ComponentSpec("vehicle"),
    ]


def assemble_model(
    name: str,
    params: VehicleParameters,
    gear: int = 1,
    *,
    lash: Mapping[str, BacklashParameters] | None = None,
    engine_side: Sequence[tuple[str, Any]] = (),
) -> Assembly:
    """Build the bond graph of a named model for a vehicle in a gear.

    Parameters
    ----------
    name, params, gear
        Model name, vehicle parameters and selected gear.
    lash : mapping of str to BacklashParameters, optional
        Lash by location (see :mod:`drivetrain.components.backlash`): ``"gearbox"``
        between the clutch hub and the gearbox input (angle on the input shaft),
        ``"final_drive"`` between the gearbox output and the pinion (angle on the
        pinion shaft), ``"driveshaft"``: the shaft's spring and damper become an
        elasto-backlash (a rigid driveshaft gets one with the shaft's stiffness; the
        ``full`` model one per side).
    engine_side : sequence of (name, component)
        Components placed in order between the engine and the clutch under their
        names, e.g. ``("dual_mass", DualMassFlywheel(...))`` or the clutch's
        friction interface.
    """
    chain = model_chain(name, params, gear, lash=lash, engine_side=engine_side)
    return build_chain(chain, params, name=name).assembly
