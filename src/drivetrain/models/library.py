"""The chapter's driveline models, assembled from components (section 6.4).

* ``full``: Fig 6.17, left and right wheels through the differential's DTF;
* ``straight-ahead``: Fig 6.18, wheels combined, every compliance the vehicle has
  (clutch, driveshaft, and the crankshaft and tyres when the set gives them);
* ``rigid``: Figs 6.19-6.20, no compliance, one state;
* ``clutch``: Fig 6.21, clutch compliance only;
* ``driveshaft``: Fig 6.22, driveshaft compliance only;
* ``clutch-driveshaft``: Fig 6.23, both.

A rigid compliance is simply left out of the graph: the inertias it separated
fall into derivative causality and the engine merges them (section 6.4.3).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from drivetrain.components import (
    Clutch,
    Engine,
    FinalDrive,
    Gearbox,
    Shaft,
    VehicleBody,
    Wheel,
)
from drivetrain.components.backlash import LASH_LOCATIONS, BacklashParameters, resolve_backlash
from drivetrain.components.base import Built
from drivetrain.errors import ParameterError
from drivetrain.models.assembly import Assembly, assemble, assemble_chain
from drivetrain.models.specs import MODEL_NAMES, MODEL_SPECS, ModelSpec, model_spec
from drivetrain.parameters import VehicleParameters

__all__ = ["MODEL_NAMES", "ModelSpec", "MODEL_SPECS", "assemble_model"]


def _driveshaft(params: VehicleParameters, compliant: bool, side: str = "") -> Shaft:
    d = params.driveshaft
    tag = side[:1].upper()
    return Shaft(
        stiffness=d.stiffness if compliant else None,
        damping=d.damping,
        output_inertia=d.output_inertia,
        output_damping=d.output_damping,
        name="driveshaft" + (f"_{side}" if side else ""),
        symbols=(f"k_S{tag}", f"R_Sv{tag}", f"I_s{tag}", f"R_s{tag}"),
        dotted="driveshaft",
        scale=0.5 if side else 1.0,
    )


def _lash_parts(location: str, lash, params: VehicleParameters, side: str = "") -> list:
    """The backlash part for ``location`` (empty when there is no lash there)."""
    if not lash or location not in lash:
        return []
    comp = resolve_backlash(
        location,
        lash[location],
        shaft_stiffness=params.driveshaft.stiffness,
        shaft_damping=params.driveshaft.damping,
        side=side,
    )
    return [(comp.name, comp.build())]


def assemble_model(
    name: str,
    params: VehicleParameters,
    gear: int = 1,
    *,
    lash: Mapping[str, BacklashParameters] | None = None,
    engine_side: Sequence[tuple[str, Built]] = (),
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
        elasto-backlash (a rigid driveshaft gets one with the shaft's stiffness).
    engine_side : sequence of (name, Built)
        Components placed in order between the engine and the clutch, e.g. a
        dual-mass flywheel or the clutch's friction interface.
    """
    spec = model_spec(name)
    for location in lash or {}:
        if location not in LASH_LOCATIONS:
            raise ParameterError(
                f"lash location {location!r} is not allowed; expected one of "
                f"{', '.join(LASH_LOCATIONS)}"
            )
    shaft_compliant = spec.driveshaft and not (lash and "driveshaft" in lash)
    engine = Engine(params.engine, crank_compliance=spec.extras).build()
    clutch = Clutch(params.clutch, rigid=not spec.clutch).build()
    gearbox = Gearbox(params.gearbox, gear=gear).build()
    final = FinalDrive(params.final_drive, split=spec.split).build()
    body = VehicleBody(params.vehicle).build()
    upstream = [
        ("engine", engine),
        *engine_side,
        ("clutch", clutch),
        *_lash_parts("gearbox", lash, params),
        ("gearbox", gearbox),
        *_lash_parts("final_drive", lash, params),
        ("final_drive", final),
    ]
    if not spec.split:
        parts = [
            *upstream,
            *_lash_parts("driveshaft", lash, params),
            ("driveshaft", _driveshaft(params, shaft_compliant).build()),
            ("wheel", Wheel(params.wheel, compliant_tyre=spec.extras).build()),
            ("vehicle", body),
        ]
        asm = assemble_chain(parts, name=name)
    else:
        parts = list(upstream)
        links = [
            (upstream[i][0], "out", upstream[i + 1][0], "in") for i in range(len(upstream) - 1)
        ]
        for side in ("left", "right"):
            tag = side[0].upper()
            shaft = _driveshaft(params, shaft_compliant, side).build()
            wheel = Wheel(params.wheel, side=tag, compliant_tyre=spec.extras).build()
            side_lash = _lash_parts("driveshaft", lash, params, side)
            chain = [*side_lash, (f"driveshaft_{side}", shaft), (f"wheel_{side}", wheel)]
            parts += chain
            links.append(("final_drive", side, chain[0][0], "in"))
            links += [(chain[i][0], "out", chain[i + 1][0], "in") for i in range(len(chain) - 1)]
            links.append((f"wheel_{side}", "out", "vehicle", "in"))
        parts.append(("vehicle", body))
        asm = assemble(parts, links, name=name)
    # The vehicle mass carries the state of everything rigidly tied to it (I_eq,
    # I_CC, I_DC, I_CDC of Eqs 6.6-6.24), then the engine, then the final drive.
    prio = asm.graph.state_priority
    asm.graph.state_priority = [p for p in prio if p.startswith("vehicle.")] + [
        p for p in prio if not p.startswith("vehicle.")
    ]
    return asm
