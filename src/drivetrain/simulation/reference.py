"""The trend a driveability metric measures the shuffle about: the rigid-body response.

A tip-in does not settle at a constant acceleration: the vehicle keeps speeding up,
the engine moves along its map and the road load grows, so the acceleration drifts
for many seconds after the shuffle has died out. The drift is what a driveline
without compliance would do under the same torque law; the chapter's rigid model
(Figs 6.19-6.20) is that driveline. Its response to the same manoeuvre, from the
same speed, is the trend :func:`drivetrain.metrics.driveability_metrics` measures
the oscillation and the demanded change against (docs/metrics.md).
"""

from __future__ import annotations

import numpy as np

__all__ = ["rigid_body_acceleration"]


def rigid_body_acceleration(result) -> np.ndarray | None:
    """Vehicle acceleration of the rigid-body model under the result's manoeuvre [m/s^2].

    Parameters
    ----------
    result : TimeResult
        A response of a chapter model (linear or with non-linear elements), with the
        model that produced it in ``result.driveline``.

    Returns
    -------
    numpy.ndarray or None
        The rigid model's acceleration on ``result.time``: the same vehicle
        parameters and gear, the same manoeuvre and engine-torque law, from the same
        initial speed, on the kind of solver the result ran on. None where there is
        no such counterpart: no model recorded, a
        driveline assembled from a custom component list (its parameters need not be
        those of a vehicle set), or a manoeuvre a rigid driveline cannot drive (a
        launch, with its slipping clutch).
    """
    import sys

    from drivetrain.models.specs import MODEL_SPECS
    from drivetrain.models.system import NumericModel, numeric_model
    from drivetrain.parameters import VehicleParameters
    from drivetrain.simulation.simulate import simulate
    from drivetrain.simulation.solvers import Dopri5, Scipy

    model = result.driveline
    maneuver = result.maneuver
    if model is None or maneuver is None or getattr(maneuver, "needs_clutch_slip", False):
        return None
    vehicle, gear = getattr(model, "vehicle", None), getattr(model, "gear", None)
    custom = sys.modules.get("drivetrain.models.custom")  # loaded if there is a custom model
    if (
        (isinstance(model, NumericModel) and model.name not in MODEL_SPECS)  # a custom chain
        or (custom is not None and isinstance(model, custom.CustomModel))
        or not isinstance(vehicle, VehicleParameters)
        or not isinstance(gear, int)
    ):
        return None
    acceleration = result.outputs["vehicle_acceleration"]
    built = sys.modules.get("drivetrain.models.model")  # loaded if there is a built model
    linear = getattr(model, "regimes", None) is None and (isinstance(model, NumericModel) or (
        built is not None and isinstance(model, built.DrivelineModel)
    ))
    if linear and model.name == "rigid":
        return acceleration
    t = result.time
    # the trend runs on the kind of solver the result ran on: a compiled run's trend
    # through the rigid model's kernel (compiled once), every other one on scipy's
    solver = result.info.get("solver")
    if (solver is not None and solver.compiled and linear
            and not isinstance(model, NumericModel)):
        rigid_model, solver = built.DrivelineModel("rigid", vehicle, gear), Dopri5()
    else:
        rigid_model, solver = numeric_model("rigid", vehicle, gear), Scipy()
    rigid = simulate(
        rigid_model,
        maneuver,
        v0=float(result.info["v0"]),
        t_end=float(t[-1]),
        dt=float(t[1] - t[0]),
        rtol=min(float(result.info.get("rtol", 1e-8)), 1e-8),
        solver=solver,
    )
    return np.interp(t, rigid.time, rigid.outputs["vehicle_acceleration"])
