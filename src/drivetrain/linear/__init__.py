"""Linear analysis of numeric state-space models.

Modes (natural frequencies and damping ratios as MATLAB's ``damp``), mode shapes,
frequency responses (Bode), transfer functions and Campbell diagrams for
``dx/dt = A x + B u``, ``y = C x + D u`` (Eqs. (6.50)-(6.51) of the driveline chapter).
This package works on numeric matrices only; it does not depend on how they were made.
"""

from drivetrain.linear.campbell import DEFAULT_ORDERS, CampbellResult, Crossing, campbell
from drivetrain.linear.frequency import (
    MODAL_CONDITION_LIMIT,
    FrequencyResult,
    ResponseMethod,
    default_frequency_grid,
    frequency_response,
)
from drivetrain.linear.modal import ModalResult, damp_order, damping_ratio, modes, modes_batch
from drivetrain.linear.modeshapes import (
    ModeShapeResult,
    mode_names,
    mode_shapes,
    normalise_mode_shapes,
)
from drivetrain.linear.statespace import StateSpace
from drivetrain.linear.transfer import transfer_function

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
