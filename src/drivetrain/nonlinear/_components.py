"""The parameters of the components a non-linear model adds, under the package's names."""

from drivetrain.components.backlash import BacklashParameters, Contact
from drivetrain.components.clutch_friction import ClutchFrictionParameters, ClutchPhase
from drivetrain.components.damper_spring import DamperSpringParameters
from drivetrain.components.dual_mass import DualMassFlywheelParameters

__all__ = [
    "BacklashParameters",
    "ClutchFrictionParameters",
    "ClutchPhase",
    "Contact",
    "DamperSpringParameters",
    "DualMassFlywheelParameters",
]
