"""Wheel and tyre: wheel inertia, effective radius, tyre deformation at the contact.

Section 6.3.6, Figs 6.14 and 6.15.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from drivetrain.bondgraph import Fragment
from drivetrain.components.base import Built, side_tag
from drivetrain.parameters import WheelParameters
from drivetrain.signals import ANGULAR_SPEED, DISPLACEMENT

__all__ = ["Wheel"]

_SIDE = {"": "", "L": "left ", "R": "right "}


@dataclass(frozen=True)
class Wheel:
    """Wheel component.

    Port ``in`` is the hub's 1-junction (inertia I_W); the TF with ratio 1/r_W
    turns hub speed into contact speed (omega_W = v / r_W, the TF convention
    f_in = n f_out). With a tyre stiffness, the tread deforms as a spring and
    damper on a common-flow joint before the wheel mass; port ``out`` is the
    contact (or wheel-mass) 1-junction.

    Parameters
    ----------
    params : WheelParameters
        ``radius`` r_W [m], ``inertia`` I_W [kg m^2], ``mass`` m_W [kg] (0: in the
        vehicle mass), ``tyre_stiffness`` k_t [N/m] (``None``: rigid tyre),
        ``tyre_damping`` R_t [N s/m].
    side : str
        ``""`` for the combined axle, ``"L"`` / ``"R"`` for one side (half the values).
    compliant_tyre : bool
        Include the tyre compliance when a stiffness is given.
    """

    params: WheelParameters
    side: str = ""
    compliant_tyre: bool = True

    def for_side(self, side: str) -> Wheel:
        """The wheel of one side of a split axle (``"left"`` or ``"right"``): half the values."""
        return replace(self, side=side_tag(side))

    def build(self) -> Built:
        p = self.params
        sc = 1.0 if not self.side else 0.5
        s = self.side
        frag = Fragment("wheel")
        b = Built(frag)
        frag.add("hub", "1")
        frag.add("inertia", "I", b.bind(f"I_W{s}", p.inertia, "wheel.inertia", sc))
        frag.add("radius", "TF", f"1/{b.bind('r_W', p.radius, 'wheel.radius')}")
        frag.bond("hub", "inertia")
        frag.bond("hub", "radius")
        frag.add("contact", "1")
        if self.compliant_tyre and p.tyre_stiffness is not None:
            frag.add("tread_force", "0")
            frag.add("tread", "1")
            frag.add("tyre", "C", b.bind(f"k_t{s}", p.tyre_stiffness, "wheel.tyre_stiffness", sc))
            frag.bond("radius", "tread_force")
            frag.bond("tread_force", "tread")
            frag.bond("tread", "tyre")
            if p.tyre_damping > 0:
                frag.add(
                    "tyre_damper", "R", b.bind(f"R_t{s}", p.tyre_damping, "wheel.tyre_damping", sc)
                )
                frag.bond("tread", "tyre_damper")
            frag.bond("tread_force", "contact")
            b.signal(f"tyre_deflection{s}", "tyre", "q", DISPLACEMENT,
                     f"longitudinal deflection of the {_SIDE[s]}tyre")
        else:
            frag.bond("radius", "contact")
        if p.mass > 0:
            frag.add("mass", "I", b.bind(f"m_W{s}", p.mass, "wheel.mass", sc))
            frag.bond("contact", "mass")
        frag.expose("in", "hub")
        frag.expose("out", "contact")
        b.signal(f"wheel_speed{s}", "hub", "f", ANGULAR_SPEED, f"speed of the {_SIDE[s]}wheel")
        return b
