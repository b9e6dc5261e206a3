"""Parameter sets for the tests of plans: values of one structure, and changes of structure.

A plan (a model's or a sweep kernel's) is kept per structure of the parameter set;
the tests run one made with one set with the values of others of its structure,
and check that a change of structure gives another key.
"""

from __future__ import annotations

import numpy as np

__all__ = ["EXTRAS", "RICH", "STRUCTURAL", "VARIED", "structural_pair", "variants"]

#: Every compliance and road load on: the extras of ``straight-ahead`` and ``full``
#: (crankshaft and tyre springs, wheel mass) and the body's derived road-load values.
RICH = {
    "engine.crank_stiffness": 9000.0,
    "engine.crank_inertia": 0.05,
    "wheel.tyre_stiffness": 2.0e5,
    "wheel.tyre_damping": 300.0,
    "wheel.mass": 40.0,
    "vehicle.rolling_resistance": 0.012,
    "vehicle.drag_coefficient": 0.32,
    "vehicle.frontal_area": 2.1,
    "vehicle.grade": 0.03,
}

#: Positive numbers varied by a factor within [0.5, 2] (the sign, so the structure, kept).
VARIED = (
    "engine.inertia", "engine.damping", "clutch.inertia", "clutch.stiffness", "clutch.damping",
    "gearbox.inertia", "gearbox.damping", "final_drive.ratio", "final_drive.input_inertia",
    "final_drive.input_damping", "final_drive.crownwheel_inertia", "final_drive.output_inertia",
    "final_drive.output_damping", "driveshaft.stiffness", "driveshaft.damping",
    "driveshaft.output_inertia", "driveshaft.output_damping", "wheel.radius", "wheel.inertia",
    "vehicle.mass", "vehicle.damping", "engine.braking_coefficient",
)
#: The numbers of :data:`RICH` and the air density, varied as well in a rich set.
EXTRAS = ("engine.crank_stiffness", "engine.crank_inertia", "wheel.tyre_stiffness",
          "wheel.tyre_damping", "wheel.mass", "vehicle.rolling_resistance",
          "vehicle.drag_coefficient", "vehicle.frontal_area", "vehicle.grade",
          "vehicle.air_density")


def variants(base, rich: bool, n: int, seed: int) -> list:
    """`n` parameter sets of the structure of `base`, every positive number of
    :data:`VARIED` (and :data:`EXTRAS` if `rich`) and every gear ratio scaled by a
    random factor within [0.5, 2]."""
    rng = np.random.default_rng(seed)
    names = VARIED + (EXTRAS if rich else ())
    out = []
    for _ in range(n):
        changes = {k: base.get(k) * float(rng.uniform(0.5, 2.0)) for k in names
                   if base.get(k) is not None and base.get(k) > 0}
        changes["gearbox.ratios"] = [r * float(rng.uniform(0.5, 2.0))
                                     for r in base.gearbox.ratios]
        out.append(base.with_overrides(changes))
    return out


#: Changes of a :data:`RICH` set that change a model's structure (an absent or zero
#: number removes an element, a road load switched off or reversed, another engine map
#: or number of gears).
STRUCTURAL = [
    {"engine.crank_stiffness": None, "engine.crank_inertia": None},
    {"wheel.tyre_stiffness": None},
    {"wheel.mass": 0.0},
    {"wheel.tyre_damping": 0.0},
    {"driveshaft.damping": 0.0},
    {"driveshaft.output_damping": 0.0},
    {"clutch.slip_damping": 20.0},
    {"vehicle.rolling_resistance": 0.0},
    {"vehicle.drag_coefficient": 0.0},
    {"vehicle.grade": 0.0},
    {"vehicle.grade": -0.03},
    {"engine_map.mt_a": 1.2},
    {"engine_map.wot_torque": [100.0, 150.0, 160.0, 140.0]},
    {"gearbox.ratios": [3.0, 2.0, 1.4]},
]


def structural_pair(base, change: dict) -> tuple:
    """(a set, the same with `change`) for a :data:`STRUCTURAL` change of `base`.

    A change of the full-load curve needs a curve of the same length first.
    """
    if "engine_map.wot_torque" in change:
        speeds = [1000.0, 2500.0, 4000.0, 5500.0]
        base = base.with_overrides({"engine_map.wot_speed": speeds,
                                    "engine_map.wot_torque": [90.0, 150.0, 160.0, 140.0]})
    return base, base.with_overrides(change)
