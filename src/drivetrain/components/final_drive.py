"""Differential: final-drive transformer, pinion and crownwheel inertias, the DTF.

Section 6.3.5, Figs 6.11-6.13.
"""

from __future__ import annotations

from dataclasses import dataclass

from drivetrain.bondgraph import Fragment
from drivetrain.components.base import SIDES, Built, side_tag
from drivetrain.parameters import FinalDriveParameters
from drivetrain.signals import ANGULAR_SPEED

__all__ = ["FinalDrive"]


@dataclass(frozen=True)
class FinalDrive:
    """Final drive and differential.

    Port ``in`` is the pinion shaft's 1-junction (inertia I_p, friction R_p); the TF
    n_f leads to the crownwheel and carrier (I_cw). Straight ahead (``split=False``,
    section 6.4.2) the outputs turn with the carrier: I_d and R_d sit on the
    carrier junction, port ``out``. With ``split=True`` a DTF (e_L = e_R = e_in/2,
    f_L + f_R = 2 f_in) feeds ports ``left`` and ``right``, each with half of I_d
    and R_d (the parameters are totals per axle).

    Parameters
    ----------
    params : FinalDriveParameters
        ``ratio`` n_f [-], ``input_inertia`` I_p [kg m^2], ``input_damping`` R_p
        [N m s/rad], ``crownwheel_inertia`` I_cw [kg m^2], ``output_inertia`` I_d
        [kg m^2], ``output_damping`` R_d [N m s/rad].
    split : bool
        Build the differential with its DTF and two outputs.
    """

    params: FinalDriveParameters
    split: bool = False

    def build(self) -> Built:
        p = self.params
        frag = Fragment("final_drive")
        b = Built(frag)
        frag.add("pinion", "1")
        frag.add("pinion_inertia", "I", b.bind("I_p", p.input_inertia, "final_drive.input_inertia"))
        frag.add(
            "pinion_friction", "R", b.bind("R_p", p.input_damping, "final_drive.input_damping")
        )
        frag.add("ratio", "TF", b.bind("n_f", p.ratio, "final_drive.ratio"))
        frag.add("carrier", "1")
        frag.add(
            "crownwheel_inertia",
            "I",
            b.bind("I_cw", p.crownwheel_inertia, "final_drive.crownwheel_inertia"),
        )
        for t, h in [
            ("pinion", "pinion_inertia"),
            ("pinion", "pinion_friction"),
            ("pinion", "ratio"),
            ("ratio", "carrier"),
            ("carrier", "crownwheel_inertia"),
        ]:
            frag.bond(t, h)
        frag.expose("in", "pinion")
        b.signal("carrier_speed", "carrier", "f", ANGULAR_SPEED,
                 "speed of the differential carrier (final drive output)")
        if not self.split:
            frag.add(
                "output_inertia", "I", b.bind("I_d", p.output_inertia, "final_drive.output_inertia")
            )
            frag.add(
                "output_friction",
                "R",
                b.bind("R_d", p.output_damping, "final_drive.output_damping"),
            )
            frag.bond("carrier", "output_inertia")
            frag.bond("carrier", "output_friction")
            frag.expose("out", "carrier")
            # the output inertia carries the state of everything rigidly tied to it,
            # so the merged inertia is the chapter's I_deq (Eq 6.26)
            b.priority.append("output_inertia")
            return b
        frag.add("dtf", "DTF")
        frag.bond("carrier", "dtf")
        # crownwheel first: the rigid gear train merges into it (cf. Eq 6.26)
        b.priority.append("crownwheel_inertia")
        for side in SIDES:
            tag = side_tag(side)
            frag.add(side, "1")
            frag.add(
                f"{side}_inertia",
                "I",
                b.bind(f"I_d{tag}", p.output_inertia, "final_drive.output_inertia", 0.5),
            )
            frag.add(
                f"{side}_friction",
                "R",
                b.bind(f"R_d{tag}", p.output_damping, "final_drive.output_damping", 0.5),
            )
            frag.bond("dtf", side)
            frag.bond(side, f"{side}_inertia")
            frag.bond(side, f"{side}_friction")
            frag.expose(side, side)
            b.signal(f"{side}_output_speed", side, "f", ANGULAR_SPEED,
                     f"speed of the differential's {side} output")
        b.priority.append("left_inertia")
        return b
