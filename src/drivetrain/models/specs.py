"""The chapter's six models by name: which compliances each keeps (section 6.4).

Plain data, apart from the bond graphs that :mod:`drivetrain.models.library`
assembles from it, so that a command can check a model name without importing
the bond-graph engine.
"""

from __future__ import annotations

from dataclasses import dataclass

from drivetrain.errors import ModelError

__all__ = ["MODEL_NAMES", "MODEL_SPECS", "ModelSpec", "model_spec"]


@dataclass(frozen=True)
class ModelSpec:
    """Which compliances a model keeps."""

    name: str
    clutch: bool
    driveshaft: bool
    extras: bool  # crankshaft and tyre compliance when the vehicle defines them
    split: bool  # left and right wheels through the DTF
    figure: str
    description: str


MODEL_SPECS = {
    s.name: s
    for s in (
        ModelSpec("rigid", False, False, False, False, "Figs 6.19-6.20", "rigid driveline"),
        ModelSpec("clutch", True, False, False, False, "Fig 6.21", "clutch compliance only"),
        ModelSpec(
            "driveshaft", False, True, False, False, "Fig 6.22", "driveshaft compliance only"
        ),
        ModelSpec(
            "clutch-driveshaft",
            True,
            True,
            False,
            False,
            "Fig 6.23",
            "clutch and driveshaft compliances",
        ),
        ModelSpec(
            "straight-ahead",
            True,
            True,
            True,
            False,
            "Fig 6.18",
            "straight-ahead motion, all compliances",
        ),
        ModelSpec(
            "full",
            True,
            True,
            True,
            True,
            "Fig 6.17",
            "left and right wheels through the differential, all compliances",
        ),
    )
}
MODEL_NAMES = tuple(MODEL_SPECS)


def model_spec(name: str) -> ModelSpec:
    """The spec of a model name; ModelError listing the names otherwise."""
    try:
        return MODEL_SPECS[name]
    except KeyError:
        raise ModelError(f"unknown model {name!r}; allowed: {', '.join(MODEL_NAMES)}") from None
