"""The one builder of the named models, with or without non-linear elements.

Kept apart from :mod:`drivetrain.models.model` so that building a model with regimes
whose plans are stored imports no sympy.
"""

from __future__ import annotations

from drivetrain.models.specs import MODEL_SPECS, model_spec
from drivetrain.parameters import VehicleParameters, load_vehicle

__all__ = ["build_model"]


def build_model(
    name: str = "clutch-driveshaft",
    vehicle: str | VehicleParameters = "textbook",
    gear: int = 1,
    overrides: dict | None = None,
    *,
    lash=None,
    clutch_friction=None,
    clutch_spring=None,
    dual_mass=None,
    dual_mass_spring=None,
    pulsation=None,
):
    """Build a named model, with non-linear elements where they are given.

    Parameters
    ----------
    name : str
        One of ``rigid, clutch, driveshaft, clutch-driveshaft, straight-ahead, full``.
    vehicle : str or VehicleParameters
        A shipped parameter set name, a TOML path, or a parameter object.
    gear : int
        Selected gear, 1-based.
    overrides : dict, optional
        Dotted parameter name -> value, applied to the vehicle.
    lash, clutch_friction, clutch_spring, dual_mass, dual_mass_spring, pulsation : optional
        Non-linear elements (:func:`drivetrain.nonlinear.regimes.build_with_elements`
        documents each): lash by location [rad] or ``BacklashParameters``, the clutch
        faces' ``ClutchFrictionParameters``, multi-stage ``DamperSpringParameters``, a
        ``DualMassFlywheelParameters`` and ``EnginePulsation``.

    Returns
    -------
    DrivelineModel
        Without non-linear elements a linear model; with any, a model with regimes
        (``model.regimes``: :class:`drivetrain.nonlinear.Regimes`), which
        :func:`drivetrain.simulation.simulate` runs with regime switching.
    """
    elements = dict(lash=lash or None, clutch_friction=clutch_friction,
                    clutch_spring=clutch_spring, dual_mass=dual_mass,
                    dual_mass_spring=dual_mass_spring, pulsation=pulsation)
    if any(v is not None for v in elements.values()):
        from drivetrain.nonlinear.regimes import build_with_elements

        return build_with_elements(name, vehicle, gear, overrides, **elements)
    if name not in MODEL_SPECS:
        model_spec(name)
    params = load_vehicle(vehicle) if isinstance(vehicle, str) else vehicle
    if overrides:
        params = params.with_overrides(overrides)
    from drivetrain.models.model import DrivelineModel  # sympy: the linear model derives

    return DrivelineModel(name, params, gear)
