"""Energy balance over every kind of non-linear simulation: W_in = (E - E0) + W_diss.

The powers are integrated as quadrature states beside the model's own, so the
balance holds to the integrator's tolerance (rtol = atol = 1e-9 here): the 1e-6 bound
leaves three orders of magnitude for it, while a term missing from the bookkeeping
(the smallest loss below, the clutch springs' damper, is about 1e-4 of the input
work) would break it by two orders of magnitude.
"""

import numpy as np
import pytest

from drivetrain.components.clutch_friction import ClutchFrictionParameters
from drivetrain.control import AntiJerkController
from drivetrain.models import build_model
from drivetrain.nonlinear import (
    BacklashParameters,
    DamperSpringParameters,
    DualMassFlywheelParameters,
    EnginePulsation,
)
from drivetrain.simulation import Launch, ThrottlePulse, TipIn, TipOut, simulate

SPRING = DamperSpringParameters(stiffnesses=(120.0, 700.0, 3000.0), breakpoints=(0.005, 0.1))

CASES = {
    "tip-in through driveshaft lash": (
        "clutch-driveshaft",
        dict(overrides={"vehicle.grade": -0.03}, lash={"driveshaft": 0.05}),
        TipIn(),
        dict(t_end=2.0),
    ),
    "tip-out through gear lash": (
        "clutch-driveshaft",
        dict(lash={"final_drive": BacklashParameters(width=0.02)}),
        TipOut(),
        dict(t_end=2.0),
    ),
    "pulse, lash on both axle sides": (
        "full",
        dict(lash={"driveshaft": 0.03}),
        ThrottlePulse(duration=0.6),
        dict(t_end=2.0),
    ),
    "launch with gear rattle": (
        "clutch-driveshaft",
        dict(clutch_friction=ClutchFrictionParameters(), lash={"gearbox": 0.01}),
        Launch(),
        dict(t_end=2.5),
    ),
    "launch, smooth friction": (
        "driveshaft",
        dict(clutch_friction=ClutchFrictionParameters(smoothing_speed=0.5)),
        Launch(),
        dict(t_end=2.5),
    ),
    "slip in the engaged phase": (
        "clutch-driveshaft",
        dict(clutch_friction=ClutchFrictionParameters(clamp_force=1500.0)),
        TipIn(),
        dict(t_end=2.0),
    ),
    "multi-stage clutch spring": (
        "clutch-driveshaft",
        dict(clutch_spring=SPRING),
        TipIn(),
        dict(t_end=2.0),
    ),
    "dual-mass flywheel, pulsating engine": (
        "clutch-driveshaft",
        dict(
            overrides={"engine.inertia": 0.08},
            dual_mass=DualMassFlywheelParameters(
                primary_inertia=0.14,
                secondary_inertia=0.08,
                stiffness=350.0,
                damping=1.5,
                second_stage_stiffness=1200.0,
                stage_angle=0.35,
            ),
            pulsation=EnginePulsation(relative_amplitudes=(0.5, 0.1)),
        ),
        TipIn(),
        dict(t_end=1.3, dt=5e-4),
    ),
    "anti-jerk control with lash": (
        "clutch-driveshaft",
        dict(overrides={"vehicle.grade": -0.03}, lash={"driveshaft": 0.02}),
        TipIn(),
        dict(t_end=2.0, controller=AntiJerkController(gain=2.0, time_constant=0.03)),
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_input_work_equals_stored_plus_dissipated(case):
    name, build, maneuver, run = CASES[case]
    result = simulate(build_model(name, **build), maneuver, **run)
    if case not in ("launch, smooth friction", "dual-mass flywheel, pulsating engine"):
        assert result.events, "the case is meant to change regimes"
    bal = result.energy
    assert bal.relative_error < 1e-6, bal.to_dict()
    for group, w in bal.dissipated.items():
        # a loss is a loss: never negative, never decreasing
        assert np.all(np.diff(w) >= -1e-9 * bal.scale), group
    assert abs(bal.switch_losses[-1]) < 1e-9 * bal.scale

