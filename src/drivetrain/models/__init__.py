"""The chapter's driveline models, assembled from components through the bond-graph engine.

The names below load their modules on first use, so that the sympy-free part of the
package (:mod:`drivetrain.models.numeric`, the batch numerics a stored sweep plan
runs on) can be imported without the bond-graph engine.
"""

from __future__ import annotations

from drivetrain._lazy import lazy_names

_SOURCES = {
    "Assembly": "assembly",
    "assemble": "assembly",
    "Chain": "chain",
    "build_chain": "chain",
    "ComponentSpec": "chain",
    "CustomChain": "custom",
    "CustomModel": "custom",
    "build_custom_model": "custom",
    "load_custom_model": "custom",
    "read_custom_chain": "custom",
    "MODEL_NAMES": "library",
    "MODEL_SPECS": "library",
    "ModelSpec": "library",
    "assemble_model": "library",
    "model_chain": "library",
    "Model": "interface",
    "ENGINE_TORQUE": "model",
    "DrivelineModel": "model",
    "SteadyState": "steady",
    "build_model": "build",
}

__all__ = sorted(_SOURCES, key=lambda n: (not n.isupper(), n[0].islower(), n))


__getattr__, __dir__ = lazy_names(__name__, _SOURCES)
