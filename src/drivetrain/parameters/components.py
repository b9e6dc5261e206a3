"""Typed parameter sets of the driveline components (SI units).

One frozen dataclass per component of the chapter's straight-ahead driveline
(Section 6.4.2, Figure 6.18). Every field is validated on construction; the
unit, meaning and chapter symbol of each field is in its metadata (see
:func:`drivetrain.parameters.parameter_table`).

Inertias, stiffnesses and dampings of driveline parts downstream of the
differential are totals per axle (left and right sides together): in
straight-ahead motion the chapter combines the two wheels and the two
driveshafts into one (Section 6.4.2), and Table 6.1 gives the combined values.

References
----------
B. Mashadi and D. Crolla, *Vehicle Powertrain Systems*, Wiley, 2012,
Chapter 6 "Driveline Dynamics", Table 6.1 and Figures 6.24 and 6.25.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from drivetrain.parameters._fields import (
    Bound,
    ComponentParameters,
    Kind,
    parameter_error,
    spec,
)

__all__ = [
    "ClutchParameters",
    "DriveshaftParameters",
    "EngineMapFit",
    "EngineMapParameters",
    "EngineParameters",
    "FinalDriveParameters",
    "GearboxParameters",
    "VehicleBodyParameters",
    "WheelParameters",
]


class EngineMapFit(enum.StrEnum):
    """How the wide-open-throttle (WOT) curve is built from its table points."""

    POLYNOMIAL = "polynomial"
    """Least-squares polynomial of ``engine_map.degree`` (the listing of Fig. 6.24 uses 2)."""
    INTERPOLATE = "interpolate"
    """Shape-preserving piecewise-cubic (PCHIP) interpolation through every point."""


@dataclass(frozen=True, kw_only=True)
class EngineParameters(ComponentParameters):
    """Engine as a quasi-steady torque source with inertia (Section 6.3.1, Fig. 6.4)."""

    section = "engine"

    inertia: float = spec(
        unit="kg m^2",
        symbol="I_e",
        meaning="flywheel, crankshaft and clutch assembly rotating at engine speed",
    )
    damping: float = spec(
        unit="N m s/rad",
        symbol="R_e",
        bound=Bound.NON_NEGATIVE,
        meaning="viscous friction of the crankshaft bearings",
    )
    braking_coefficient: float = spec(
        unit="N m s/rad",
        symbol="c_b",
        bound=Bound.NON_NEGATIVE,
        meaning="engine braking with the pedal released, T_be = -c_b * omega_e (Problem 6.9)",
    )
    crank_stiffness: float | None = spec(
        unit="N m/rad",
        symbol="k_e",
        optional=True,
        meaning="torsional stiffness of the crankshaft between bearing and flywheel "
        "(Fig. 6.5); absent = rigid crankshaft",
    )
    crank_inertia: float | None = spec(
        unit="kg m^2",
        symbol="I_ce",
        optional=True,
        meaning="inertia on the crank side of the crankshaft elasticity; given only "
        "together with engine.crank_stiffness",
    )

    def _check_consistency(self) -> None:
        # An elastic crankshaft needs an inertia on each side of the spring, and a crank
        # inertia without elasticity would silently do nothing.
        if (self.crank_stiffness is None) != (self.crank_inertia is None):
            given, missing = (
                ("engine.crank_stiffness", "engine.crank_inertia")
                if self.crank_inertia is None
                else ("engine.crank_inertia", "engine.crank_stiffness")
            )
            raise parameter_error(
                missing,
                None,
                f"a value because {given} is given (give both or neither)",
            )


@dataclass(frozen=True, kw_only=True)
class EngineMapParameters(ComponentParameters):
    """Engine torque map: WOT table and the MT formula constants (Figs 6.24, 6.25)."""

    section = "engine_map"

    wot_speed: tuple[float, ...] = spec(
        unit="rpm",
        kind=Kind.NUMBER_LIST,
        meaning="engine speeds of the wide-open-throttle torque table, strictly increasing",
    )
    wot_torque: tuple[float, ...] = spec(
        unit="N m",
        kind=Kind.NUMBER_LIST,
        bound=Bound.NON_NEGATIVE,
        meaning="wide-open-throttle torque at each engine_map.wot_speed",
    )
    fit: EngineMapFit = spec(
        unit="-",
        kind=Kind.CHOICE,
        choices=EngineMapFit,
        default=EngineMapFit.POLYNOMIAL,
        meaning="WOT curve: least-squares 'polynomial' or piecewise-cubic 'interpolate'",
    )
    degree: int = spec(
        unit="-",
        kind=Kind.INTEGER,
        bound=Bound.NON_NEGATIVE,
        default=2,
        meaning="degree of the least-squares WOT polynomial (used when fit = 'polynomial')",
    )
    mt_a: float = spec(
        unit="-",
        symbol="A",
        bound=Bound.FINITE,
        meaning="MT formula constant A in T = T_WOT / (1 + exp(A - B*throttle))^((C*N)^D)",
    )
    mt_b: float = spec(
        unit="1/%",
        symbol="B",
        meaning="MT formula throttle coefficient B (throttle in percent)",
    )
    mt_c: float = spec(
        unit="1/rpm",
        symbol="C",
        meaning="MT formula speed coefficient C (engine speed N in rpm)",
    )
    mt_d: float = spec(
        unit="-",
        symbol="D",
        meaning="MT formula speed exponent D",
    )

    def _check_consistency(self) -> None:
        n = len(self.wot_speed)
        if len(self.wot_torque) != n:
            raise parameter_error(
                "engine_map.wot_torque",
                list(self.wot_torque),
                f"one torque per engine_map.wot_speed point ({n} values)",
                "N m",
            )
        if n < 2:
            raise parameter_error(
                "engine_map.wot_speed", list(self.wot_speed), "at least two points", "rpm"
            )
        if any(b <= a for a, b in zip(self.wot_speed, self.wot_speed[1:], strict=False)):
            raise parameter_error(
                "engine_map.wot_speed", list(self.wot_speed), "strictly increasing speeds", "rpm"
            )
        if self.fit is EngineMapFit.POLYNOMIAL and self.degree >= n:
            raise parameter_error(
                "engine_map.degree",
                self.degree,
                f"an integer below the number of WOT points ({n}) for a least-squares fit",
            )


@dataclass(frozen=True, kw_only=True)
class ClutchParameters(ComponentParameters):
    """Engaged clutch: torsional springs with viscous damping (Section 6.3.2, Fig. 6.7)."""

    section = "clutch"

    inertia: float = spec(
        unit="kg m^2",
        symbol="I_c",
        meaning="clutch output inertia (hub, spline and attachments)",
    )
    stiffness: float = spec(
        unit="N m/rad",
        symbol="k_C",
        meaning="circumferential (torsional) stiffness of the clutch springs",
    )
    damping: float = spec(
        unit="N m s/rad",
        symbol="R_Cv",
        bound=Bound.NON_NEGATIVE,
        meaning="viscous damping of the clutch springs",
    )
    slip_damping: float | None = spec(
        unit="N m s/rad",
        symbol="R_Cd",
        optional=True,
        meaning="damping of the friction surfaces while slipping; absent = infinite "
        "(fully engaged clutch)",
    )


@dataclass(frozen=True, kw_only=True)
class GearboxParameters(ComponentParameters):
    """Gearbox with inertia lumped at its output (Section 6.3.3, Fig. 6.9b)."""

    section = "gearbox"

    ratios: tuple[float, ...] = spec(
        unit="-",
        symbol="n_g",
        kind=Kind.NUMBER_LIST,
        meaning="transmission ratio (input speed / output speed) of each gear, gear 1 first",
    )
    inertia: float = spec(
        unit="kg m^2",
        symbol="I_g",
        meaning="transmission inertia lumped at the output shaft",
    )
    damping: float = spec(
        unit="N m s/rad",
        symbol="R_g",
        bound=Bound.NON_NEGATIVE,
        meaning="viscous damping in the transmission, at the output shaft",
    )


@dataclass(frozen=True, kw_only=True)
class FinalDriveParameters(ComponentParameters):
    """Final drive and differential in straight-ahead motion (Section 6.3.5, Fig. 6.13)."""

    section = "final_drive"

    ratio: float = spec(
        unit="-",
        symbol="n_f",
        meaning="final drive ratio (pinion speed / crownwheel speed)",
    )
    input_inertia: float = spec(
        unit="kg m^2",
        symbol="I_p",
        meaning="inertia at the differential input (pinion side)",
    )
    input_damping: float = spec(
        unit="N m s/rad",
        symbol="R_p",
        bound=Bound.NON_NEGATIVE,
        meaning="damping at the differential input (0.50 in Table 6.1, 0.02 in the "
        "listing of Fig. 6.24)",
    )
    crownwheel_inertia: float = spec(
        unit="kg m^2",
        symbol="I_cw",
        meaning="crownwheel and carrier inertia",
    )
    output_inertia: float = spec(
        unit="kg m^2",
        symbol="I_d",
        meaning="differential output inertia (both output shafts)",
    )
    output_damping: float = spec(
        unit="N m s/rad",
        symbol="R_d",
        bound=Bound.NON_NEGATIVE,
        meaning="damping at the differential output (both output shafts)",
    )


@dataclass(frozen=True, kw_only=True)
class DriveshaftParameters(ComponentParameters):
    """Driveshafts as one elastic shaft per axle (Section 6.3.4, Fig. 6.10)."""

    section = "driveshaft"

    stiffness: float = spec(
        unit="N m/rad",
        symbol="k_S",
        meaning="torsional stiffness of the driveshafts (both sides together)",
    )
    damping: float = spec(
        unit="N m s/rad",
        symbol="R_Sv",
        bound=Bound.NON_NEGATIVE,
        meaning="internal (material) damping of the driveshafts",
    )
    output_inertia: float = spec(
        unit="kg m^2",
        symbol="I_s",
        meaning="driveshaft inertia lumped at the wheel end",
    )
    output_damping: float = spec(
        unit="N m s/rad",
        symbol="R_s",
        bound=Bound.NON_NEGATIVE,
        meaning="damping at the driveshaft output (wheel bearings)",
    )


@dataclass(frozen=True, kw_only=True)
class WheelParameters(ComponentParameters):
    """Driven wheels and tyres, both sides together (Section 6.3.6, Figs 6.14, 6.15)."""

    section = "wheel"

    radius: float = spec(
        unit="m",
        symbol="r_W",
        meaning="tyre effective rolling radius",
    )
    inertia: float = spec(
        unit="kg m^2",
        symbol="I_W",
        meaning="rotating inertia of the driven wheels",
    )
    mass: float = spec(
        unit="kg",
        symbol="m_W",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="mass of the driven wheels carried separately from the body; 0 = "
        "included in vehicle.mass",
    )
    tyre_stiffness: float | None = spec(
        unit="N/m",
        symbol="k_t",
        optional=True,
        meaning="longitudinal stiffness of the tyre deformation at the contact patch; "
        "absent = rigid tyre",
    )
    tyre_damping: float = spec(
        unit="N s/m",
        symbol="R_t",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="longitudinal damping of the tyre deformation (used with wheel.tyre_stiffness)",
    )


@dataclass(frozen=True, kw_only=True)
class VehicleBodyParameters(ComponentParameters):
    """Vehicle body in longitudinal motion with its road loads (Section 6.3.7, Fig. 6.16)."""

    section = "vehicle"

    mass: float = spec(
        unit="kg",
        symbol="m",
        meaning="vehicle mass (the chapter's I_v)",
    )
    damping: float = spec(
        unit="N s/m",
        symbol="R_v",
        bound=Bound.NON_NEGATIVE,
        meaning="linear resistance to vehicle motion",
    )
    rolling_resistance: float = spec(
        unit="-",
        symbol="f_R",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="rolling resistance coefficient; 0 = off",
    )
    drag_coefficient: float = spec(
        unit="-",
        symbol="C_D",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="aerodynamic drag coefficient; 0 = off",
    )
    frontal_area: float = spec(
        unit="m^2",
        symbol="A_F",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="frontal area for aerodynamic drag (needed when vehicle.drag_coefficient > 0)",
    )
    air_density: float = spec(
        unit="kg/m^3",
        symbol="rho",
        default=1.2,
        meaning="air density",
    )
    grade: float = spec(
        unit="rad",
        symbol="theta",
        bound=Bound.FINITE,
        default=0.0,
        meaning="road grade angle, positive uphill",
    )
    gravity: float = spec(
        unit="m/s^2",
        symbol="g",
        default=9.81,
        meaning="gravitational acceleration",
    )

    @property
    def rolling_force(self) -> float:
        """Rolling resistance force at speed, F_R = f_R m g cos(theta) [N]."""
        return self.rolling_resistance * self.mass * self.gravity * math.cos(self.grade)

    @property
    def drag_factor(self) -> float:
        """Aerodynamic drag factor c_a = rho C_D A_F / 2 [kg/m] (drag force c_a v|v|)."""
        return 0.5 * self.air_density * self.drag_coefficient * self.frontal_area

    @property
    def grade_force(self) -> float:
        """Weight component along the road, F_G = m g sin(theta) [N], positive uphill."""
        return self.mass * self.gravity * math.sin(self.grade)

    def _check_consistency(self) -> None:
        if not abs(self.grade) < math.pi / 2:
            raise parameter_error(
                "vehicle.grade", self.grade, "an angle between -pi/2 and pi/2", "rad"
            )
        if self.drag_coefficient > 0.0 and self.frontal_area == 0.0:
            raise parameter_error(
                "vehicle.frontal_area",
                self.frontal_area,
                "a number > 0 when vehicle.drag_coefficient > 0",
                "m^2",
            )
