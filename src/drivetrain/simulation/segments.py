"""The per-segment parameters of the engine-torque law, as numbers.

A manoeuvre is a list of segments (:class:`drivetrain.simulation.maneuvers.Segment`);
the one symbolic torque law of a model's numeric system
(:func:`drivetrain.simulation.compiled.maneuver_system`) reads the segment from six
parameters appended to the model's own.  This module writes them, for one run or a
batch of variants alike.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from drivetrain.errors import ParameterError

__all__ = ["SEGMENT_PARAMETERS", "segment_values", "segment_matrix", "steady_segments"]

#: Per-segment parameters appended to a model's parameter vector: the torque mode
#: (0 steady, 1 engine map, 2 engine braking), the throttle at the segment's start
#: [%] and its rate [%/s], the start time [s], the steady torque [N m] and the
#: engine-braking coefficient [N m s/rad].
SEGMENT_PARAMETERS = (
    "seg_mode",
    "seg_throttle",
    "seg_throttle_rate",
    "seg_t0",
    "seg_steady_torque",
    "seg_braking",
)


def steady_segments(segments, engine_torque) -> list:
    """`segments` with the torque law held at a constant demand `engine_torque` [N m].

    The breakpoints stay (and a launch's pedal with them); every segment takes the
    law's steady mode, whose torque is the run's steady torque.
    """
    if (isinstance(engine_torque, bool) or not isinstance(engine_torque, int | float)
            or not math.isfinite(engine_torque)):
        raise ParameterError(
            f"engine_torque = {engine_torque!r} must be a finite torque demand [N m]"
        )
    from drivetrain.simulation.maneuvers import TorqueMode

    return [replace(s, mode=TorqueMode.STEADY) for s in segments]


def segment_values(segment, steady_torque: float, braking: float) -> list[float]:
    """The values of :data:`SEGMENT_PARAMETERS` for one segment."""
    return [
        float(int(segment.mode)),
        float(segment.throttle_start),
        float(segment.throttle_rate),
        float(segment.t_start),
        float(steady_torque),
        float(braking),
    ]


def segment_matrix(base, segments, steady_torque, braking) -> np.ndarray:
    """Parameter vectors (nv x nseg x np) of variants `base` (nv x n_model_params).

    `steady_torque` [N m] and `braking` [N m s/rad] are one value each or one per
    variant.
    """
    base = np.atleast_2d(np.asarray(base, dtype=float))
    nv, nseg, nb = len(base), len(segments), base.shape[1]
    P = np.empty((nv, nseg, nb + len(SEGMENT_PARAMETERS)))
    P[:, :, :nb] = base[:, None, :]
    te0 = np.broadcast_to(np.asarray(steady_torque, dtype=float), (nv,))
    cb = np.broadcast_to(np.asarray(braking, dtype=float), (nv,))
    for k, s in enumerate(segments):
        P[:, k, nb:] = segment_values(s, 0.0, 0.0)
        P[:, k, nb + SEGMENT_PARAMETERS.index("seg_steady_torque")] = te0
        P[:, k, nb + SEGMENT_PARAMETERS.index("seg_braking")] = cb
    return P
