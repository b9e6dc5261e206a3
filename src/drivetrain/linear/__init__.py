"""Linear analysis of numeric state-space models.

Modes (natural frequencies and damping ratios as MATLAB's ``damp``), mode shapes,
frequency responses (Bode), transfer functions and Campbell diagrams for
``dx/dt = A x + B u``, ``y = C x + D u`` (Eqs. (6.50)-(6.51) of the driveline chapter).
This package works on numeric matrices only; it does not depend on how they were made.
"""

from drivetrain._lazy import lazy_names

# Each public name's module, imported on first use: the modes of a model need
# neither scipy.signal (transfer functions) nor scipy.optimize (Campbell diagrams),
# which cost a warm command most of a second to import.
_SOURCES = {
    "DEFAULT_ORDERS": "orders",
    "CampbellResult": "orders",
    "Crossing": "orders",
    "campbell": "orders",
    "MODAL_CONDITION_LIMIT": "frequency",
    "FrequencyResult": "frequency",
    "ResponseMethod": "frequency",
    "default_frequency_grid": "frequency",
    "frequency_response": "frequency",
    "ModalResult": "modal",
    "damp_order": "modal",
    "damping_ratio": "modal",
    "modes": "modal",
    "modes_batch": "modal",
    "ModeShapeResult": "modeshapes",
    "mode_names": "modeshapes",
    "mode_shapes": "modeshapes",
    "normalise_mode_shapes": "modeshapes",
    "StateSpace": "statespace",
    "transfer_function": "transfer",
}

__all__ = [
    "DEFAULT_ORDERS",
    "MODAL_CONDITION_LIMIT",
    "CampbellResult",
    "Crossing",
    "FrequencyResult",
    "ModalResult",
    "ModeShapeResult",
    "ResponseMethod",
    "StateSpace",
    "campbell",
    "damp_order",
    "damping_ratio",
    "default_frequency_grid",
    "frequency_response",
    "mode_names",
    "mode_shapes",
    "modes",
    "modes_batch",
    "normalise_mode_shapes",
    "transfer_function",
]


__getattr__, __dir__ = lazy_names(__name__, _SOURCES)
