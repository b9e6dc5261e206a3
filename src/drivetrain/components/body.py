"""Vehicle body: mass, the chapter's linear resistance R_v, optional road loads.

Section 6.3.7, Fig 6.16.
"""

from __future__ import annotations

from dataclasses import dataclass

from drivetrain.bondgraph import Fragment
from drivetrain.components.base import Built
from drivetrain.parameters import VehicleBodyParameters
from drivetrain.signals import SPEED

__all__ = ["VehicleBody"]

# speed [m/s] over which rolling resistance builds up from standstill, so that it
# never pushes a stationary vehicle backwards (a smooth sign function)
_ROLLING_SPEED_SCALE = 0.05


@dataclass(frozen=True)
class VehicleBody:
    """Vehicle body component; port ``in`` is the body's 1-junction (speed v).

    Parameters
    ----------
    params : VehicleBodyParameters
        ``mass`` m [kg], ``damping`` R_v [N s/m]; road loads, off by default so
        the chapter's results are unchanged: ``rolling_resistance`` f_r [-]
        (force f_r m g cos(grade) tanh(v / 0.05 m/s)), ``drag_coefficient`` C_d [-]
        with ``frontal_area`` A [m^2] and ``air_density`` rho [kg/m^3] (force
        rho C_d A v|v|/2), ``grade`` [rad] (force m g sin(grade)).
    """

    params: VehicleBodyParameters

    def build(self) -> Built:
        p = self.params
        frag = Fragment("vehicle")
        b = Built(frag)
        frag.add("body", "1")
        frag.add("mass", "I", b.bind("m", p.mass, "vehicle.mass"))
        frag.add("resistance", "R", b.bind("R_v", p.damping, "vehicle.damping"))
        frag.bond("body", "mass")
        frag.bond("body", "resistance")
        # a road load is in the graph only when it is on (the value is part of the
        # structure: an inactive load is no element, not a zero one)
        if p.rolling_resistance > 0:
            sym = b.bind("F_r", p.rolling_force, "derived: vehicle.rolling_resistance, mass, grade",
                         source="vehicle.rolling_force", unit="N")
            frag.add("rolling", "R", law=f"{sym}*tanh(f/{_ROLLING_SPEED_SCALE})")
            frag.bond("body", "rolling")
        if p.drag_coefficient > 0 and p.frontal_area > 0:
            sym = b.bind("c_a", p.drag_factor,
                         "derived: vehicle.drag_coefficient, frontal_area, air_density",
                         source="vehicle.drag_factor", unit="N s^2/m^2")
            frag.add("drag", "R", law=f"{sym}*f*Abs(f)")
            frag.bond("body", "drag")
        if p.grade != 0:
            sym = b.bind("F_g", p.grade_force, "derived: vehicle.grade, mass",
                         source="vehicle.grade_force", unit="N")
            frag.add("grade", "Se", f"-{sym}")
            frag.bond("grade", "body")
        frag.expose("in", "body")
        b.signal("vehicle_speed", "body", "f", SPEED, "longitudinal speed of the vehicle body")
        b.priority.append("mass")
        return b
