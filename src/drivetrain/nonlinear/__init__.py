"""Non-linear driveline phenomena: lash, clutch engagement with stick-slip, damper springs,
engine torque pulsation, and the linearisation and the regime switching that know their
regimes (a model with them runs through :func:`drivetrain.simulation.simulate`).

The chapter keeps to linear models (section 6.2.2) but names what matters beyond them:
lash amplifies shunt (section 6.1), the clutch slips in its transient phase
(section 6.3.2), engine torque fluctuates (section 6.5.5). See docs/nonlinear.md.

The names below load their modules on first use, so that a simulation does not
import the Campbell diagram's modules (scipy.optimize).
"""

from __future__ import annotations

from drivetrain._lazy import lazy_names

# a submodule of the same name as the function: imported here, so that the package's
# attribute is the function, not the module the import of the submodule would set
from drivetrain.nonlinear.linearise import RegimeLinearisation, linearise

_SOURCES = {
    "BacklashParameters": "_components",
    "Contact": "_components",
    "ClutchFrictionParameters": "_components",
    "ClutchPhase": "_components",
    "DamperSpringParameters": "_components",
    "DualMassFlywheelParameters": "_components",
    "CampbellDiagram": "campbell",
    "campbell_diagram": "campbell",
    "LashElement": "elements",
    "NonlinearElement": "elements",
    "SpringStagesElement": "elements",
    "EnergyBalance": "energy",
    "CLUTCH": "regimes",
    "Regimes": "regimes",
    "regime_model": "regimes",
    "EnginePulsation": "pulsation",
    "firing_orders": "pulsation",
    "pulsation_torque": "pulsation",
    "NonlinearResult": "result",
    "RegimeEvent": "result",
}

__all__ = [
    "CLUTCH",
    "BacklashParameters",
    "CampbellDiagram",
    "ClutchFrictionParameters",
    "ClutchPhase",
    "Contact",
    "DamperSpringParameters",
    "DualMassFlywheelParameters",
    "EnergyBalance",
    "EnginePulsation",
    "LashElement",
    "NonlinearElement",
    "NonlinearResult",
    "RegimeEvent",
    "RegimeLinearisation",
    "Regimes",
    "SpringStagesElement",
    "regime_model",
    "campbell_diagram",
    "firing_orders",
    "linearise",
    "pulsation_torque",
]


__getattr__, __dir__ = lazy_names(__name__, _SOURCES)
