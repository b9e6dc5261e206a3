"""Driveline components: each builds a bond-graph fragment with named ports.

Engine, clutch, gearbox, shafts, final drive and differential, wheel and tyre,
vehicle body (chapter section 6.3).

The names below load their modules on first use: the components build sympy
expressions, which a run from a stored plan does not need.
"""

from __future__ import annotations

from drivetrain._lazy import lazy_names

_SOURCES = {
    "Binding": "base",
    "Built": "base",
    "VehicleBody": "body",
    "Clutch": "clutch",
    "CrankTrain": "crank",
    "CrankTrainParameters": "crank",
    "SingleCylinderEngine": "crank",
    "SliderCrankParameters": "crank",
    "crank_angles_from_firing_order": "crank",
    "piston_displacement": "crank",
    "slider_crank_ratio": "crank",
    "DualMassFlywheel": "dual_mass",
    "DualMassFlywheelParameters": "dual_mass",
    "two_stage_spring_torque": "dual_mass",
    "Engine": "engine",
    "FinalDrive": "final_drive",
    "Gearbox": "gearbox",
    "ConstantMeshGearbox": "multispeed",
    "ConstantMeshGearboxParameters": "multispeed",
    "Lumping": "multispeed",
    "ThreeShaftGearbox": "multispeed",
    "ThreeShaftGearboxParameters": "multispeed",
    "Member": "planetary",
    "PlanetaryGearSet": "planetary",
    "PlanetaryParameters": "planetary",
    "planetary_ratio": "planetary",
    "COMPONENT_TYPES": "registry",
    "ComponentType": "registry",
    "ShaftParameters": "registry",
    "component_type": "registry",
    "component_type_names": "registry",
    "Shaft": "shaft",
    "Wheel": "wheel",
}

__all__ = [
    "COMPONENT_TYPES",
    "Binding",
    "Built",
    "Clutch",
    "ComponentType",
    "ConstantMeshGearbox",
    "ConstantMeshGearboxParameters",
    "CrankTrain",
    "CrankTrainParameters",
    "DualMassFlywheel",
    "DualMassFlywheelParameters",
    "Engine",
    "FinalDrive",
    "Gearbox",
    "Lumping",
    "Member",
    "PlanetaryGearSet",
    "PlanetaryParameters",
    "Shaft",
    "ShaftParameters",
    "SingleCylinderEngine",
    "SliderCrankParameters",
    "ThreeShaftGearbox",
    "ThreeShaftGearboxParameters",
    "VehicleBody",
    "Wheel",
    "component_type",
    "component_type_names",
    "crank_angles_from_firing_order",
    "piston_displacement",
    "planetary_ratio",
    "slider_crank_ratio",
    "two_stage_spring_torque",
]


__getattr__, __dir__ = lazy_names(__name__, _SOURCES)
