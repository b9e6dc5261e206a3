"""Time simulation: manoeuvres, solvers, the integrator driver and time results."""

from drivetrain.simulation.compare import ModelComparison, compare_models
from drivetrain.simulation.maneuvers import (
    MANEUVER_NAMES,
    Launch,
    Maneuver,
    Segment,
    ThrottlePulse,
    ThrottleRamp,
    ThrottleTable,
    TipIn,
    TipOut,
    TorqueMode,
)
from drivetrain.simulation.result import TimeResult
from drivetrain.simulation.simulate import simulate
from drivetrain.simulation.solvers import (
    SCIPY_METHODS,
    Auto,
    Compiled,
    Dopri5,
    Rosenbrock,
    Scipy,
    Solver,
    solver_of,
)

__all__ = [
    "Auto",
    "Compiled",
    "Dopri5",
    "Rosenbrock",
    "Scipy",
    "Solver",
    "solver_of",
    "ModelComparison",
    "compare_models",
    "MANEUVER_NAMES",
    "SCIPY_METHODS",
    "Launch",
    "Maneuver",
    "Segment",
    "ThrottlePulse",
    "ThrottleRamp",
    "ThrottleTable",
    "TimeResult",
    "TipIn",
    "TipOut",
    "TorqueMode",
    "simulate",
]
