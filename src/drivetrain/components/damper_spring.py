"""Multi-stage (piecewise-linear) torsional damper spring of a clutch disc or dual-mass flywheel.

Clutch discs carry several sets of circumferential springs (Fig 6.6) that come into
action one after another as the disc winds up: a soft idle stage, then stiffer drive
stages, often a different characteristic on the coast side. The torque is a
continuous, piecewise-linear function of the twist ``q``: slope ``k_i`` on stage ``i``.
The chapter's clutch (section 6.3.2) is the one-stage special case ``e = k_C q``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from drivetrain.parameters._fields import ComponentParameters, Kind, parameter_error, spec

if TYPE_CHECKING:
    import sympy as sp

__all__ = [
    "DamperSpringParameters",
    "damper_spring_law",
    "damper_spring_energy_law",
    "damper_spring_torque",
    "damper_spring_energy",
    "damper_spring_stiffness",
    "damper_spring_stage",
]


@dataclass(frozen=True, kw_only=True)
class DamperSpringParameters(ComponentParameters):
    """Piecewise-linear spring characteristic, drive side and (optionally) coast side.

    Stage ``i`` (1-based) spans ``breakpoints[i-2] <= q < breakpoints[i-1]`` on the
    drive side (``q >= 0``), with slope ``stiffnesses[i-1]``; the coast side
    (``q < 0``) mirrors the drive side unless its own values are given.
    """

    section = "damper_spring"

    stiffnesses: tuple[float, ...] = spec(
        unit="N m/rad",
        symbol="k_i",
        kind=Kind.NUMBER_LIST,
        meaning="slope of each drive-side stage, from the centre outwards",
    )
    breakpoints: tuple[float, ...] = spec(
        unit="rad",
        symbol="theta_i",
        kind=Kind.NUMBER_LIST,
        meaning="twists where the next drive-side stage begins, increasing, one fewer "
        "than the stiffnesses",
    )
    coast_stiffnesses: tuple[float, ...] | None = spec(
        unit="N m/rad",
        kind=Kind.NUMBER_LIST,
        optional=True,
        meaning="slopes of the coast-side stages; absent = as the drive side",
    )
    coast_breakpoints: tuple[float, ...] | None = spec(
        unit="rad",
        kind=Kind.NUMBER_LIST,
        optional=True,
        meaning="magnitudes of the coast-side breakpoints, increasing; absent = as the "
        "drive side",
    )

    def _check_consistency(self) -> None:
        for kname, bname in (
            ("stiffnesses", "breakpoints"),
            ("coast_stiffnesses", "coast_breakpoints"),
        ):
            ks, bs = getattr(self, kname), getattr(self, bname)
            if (ks is None) != (bs is None):
                raise parameter_error(
                    f"damper_spring.{bname if bs is None else kname}",
                    None,
                    f"a value because damper_spring.{kname if bs is None else bname} is "
                    "given (give both or neither)",
                )
            if ks is None:
                continue
            if len(bs) != len(ks) - 1:
                raise parameter_error(
                    f"damper_spring.{bname}",
                    list(bs),
                    f"one breakpoint fewer than the {len(ks)} stiffnesses",
                    "rad",
                )
            if any(b2 <= b1 for b1, b2 in zip(bs, bs[1:], strict=False)):
                raise parameter_error(
                    f"damper_spring.{bname}", list(bs), "strictly increasing breakpoints", "rad"
                )

    def side(self, coast: bool) -> tuple[np.ndarray, np.ndarray]:
        """(stiffnesses, breakpoints) of one side, breakpoints as positive magnitudes."""
        if coast and self.coast_stiffnesses is not None:
            return np.asarray(self.coast_stiffnesses), np.asarray(self.coast_breakpoints)
        return np.asarray(self.stiffnesses), np.asarray(self.breakpoints)

    @property
    def stage_boundaries(self) -> tuple[float, ...]:
        """Every signed twist where a stage ends [rad], increasing, zero included.

        Zero separates the first coast stage from the first drive stage (their slopes
        may differ), so there is one interval between boundaries per stage label.
        """
        _, bc = self.side(True)
        _, bd = self.side(False)
        return tuple(float(-x) for x in bc[::-1]) + (0.0,) + tuple(float(x) for x in bd)

    def stage_labels(self) -> tuple[str, ...]:
        """Regime names, coast side outermost first: ``coast_stage_2``, ..., ``drive_stage_2``."""
        kc, _ = self.side(True)
        kd, _ = self.side(False)
        coast = [f"coast_stage_{i}" for i in range(len(kc), 0, -1)]
        drive = [f"drive_stage_{i}" for i in range(1, len(kd) + 1)]
        return tuple(coast + drive)


def _side_torque(x, ks, bs):
    """Torque of one side at magnitude x >= 0 (numpy)."""
    edges = np.concatenate(([0.0], bs))
    widths = np.diff(np.concatenate((edges, [np.inf])))
    total = np.zeros_like(x)
    for k, lo, w in zip(ks, edges, widths, strict=True):
        total = total + k * np.clip(x - lo, 0.0, w)
    return total


def damper_spring_torque(q, params: DamperSpringParameters):
    """Spring torque [N m] at twist ``q`` [rad] (continuous, piecewise linear)."""
    q = np.asarray(q, dtype=float)
    kd, bd = params.side(False)
    kc, bc = params.side(True)
    return np.where(q >= 0, _side_torque(np.abs(q), kd, bd), -_side_torque(np.abs(q), kc, bc))


def damper_spring_energy(q, params: DamperSpringParameters):
    """Stored energy [J] at twist ``q`` [rad]: the integral of the torque from 0."""
    q = np.asarray(q, dtype=float)
    out = np.zeros_like(q)
    for coast, sign in ((False, 1.0), (True, -1.0)):
        ks, bs = params.side(coast)
        x = np.where(sign * q > 0, np.abs(q), 0.0)
        edges = np.concatenate(([0.0], bs))
        widths = np.diff(np.concatenate((edges, [np.inf])))
        torque_at_edge = 0.0
        for k, lo, w in zip(ks, edges, widths, strict=True):
            s = np.clip(x - lo, 0.0, w)
            out = out + torque_at_edge * s + 0.5 * k * s**2
            if np.isfinite(w):
                torque_at_edge += k * w
    return out


def damper_spring_stiffness(q, params: DamperSpringParameters):
    """Local slope [N m/rad] at twist ``q`` [rad] (the stage's stiffness)."""
    q = np.asarray(q, dtype=float)
    kd, bd = params.side(False)
    kc, bc = params.side(True)
    i_d = np.searchsorted(bd, np.abs(q), side="right")
    i_c = np.searchsorted(bc, np.abs(q), side="right")
    return np.where(q >= 0, kd[i_d], kc[i_c])


def damper_spring_stage(q, params: DamperSpringParameters):
    """Index into :meth:`DamperSpringParameters.stage_labels` of each twist ``q``."""
    q = np.asarray(q, dtype=float)
    kc, bc = params.side(True)
    _, bd = params.side(False)
    i_d = np.searchsorted(bd, np.abs(q), side="right")
    i_c = np.searchsorted(bc, np.abs(q), side="right")
    n_coast = len(kc)
    return np.where(q >= 0, n_coast + i_d, n_coast - 1 - i_c).astype(int)


def damper_spring_law(params: DamperSpringParameters, q: sp.Symbol | None = None) -> sp.Expr:
    """The C law ``e(q)`` as a sympy Piecewise (``q`` defaults to the bond graph's ``q``)."""
    import sympy as sp

    from drivetrain.bondgraph import symbol

    q = symbol("q") if q is None else q
    pieces = []
    for coast in (True, False):
        ks, bs = params.side(coast)
        sign = -1 if coast else 1
        edges = [0.0, *bs.tolist()]
        torque_at_edge = 0.0
        side = []
        for i, k in enumerate(ks):
            lo = edges[i]
            expr = sign * sp.Float(torque_at_edge) + sp.Float(k) * (q - sign * sp.Float(lo))
            if i + 1 < len(ks):
                hi = edges[i + 1]
                cond = (q > -hi) if coast else (q < hi)
                torque_at_edge += k * (hi - lo)
            else:
                cond = True
            side.append((expr, cond))
        pieces.append(side)
    coast_pieces, drive_pieces = pieces
    return sp.Piecewise(
        (sp.Piecewise(*drive_pieces), q >= 0),
        (sp.Piecewise(*coast_pieces), True),
    )


def damper_spring_energy_law(params: DamperSpringParameters, q: sp.Symbol) -> sp.Expr:
    """Stored energy as a sympy Piecewise of the twist ``q``."""
    import sympy as sp

    pieces = []
    for coast in (True, False):
        ks, bs = params.side(coast)
        edges = [0.0, *bs.tolist()]
        x = -q if coast else q
        energy_at_edge = 0.0
        torque_at_edge = 0.0
        side = []
        for i, k in enumerate(ks):
            lo = edges[i]
            s = x - sp.Float(lo)
            expr = sp.Float(energy_at_edge) + sp.Float(torque_at_edge) * s + sp.Float(k) * s**2 / 2
            if i + 1 < len(ks):
                hi = edges[i + 1]
                side.append((expr, x < hi))
                energy_at_edge += torque_at_edge * (hi - lo) + 0.5 * k * (hi - lo) ** 2
                torque_at_edge += k * (hi - lo)
            else:
                side.append((expr, True))
        pieces.append(side)
    coast_pieces, drive_pieces = pieces
    return sp.Piecewise(
        (sp.Piecewise(*drive_pieces), q >= 0),
        (sp.Piecewise(*coast_pieces), True),
    )
