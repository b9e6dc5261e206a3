"""Campbell diagram of a model's linear modes against the engine's firing orders.

At each engine speed the model is linearised about its steady motion in the gear
(vehicle speed ``omega_e r_W / (n_g n_f)``), in the regime every non-linear element is
in there; its oscillatory modes are tracked over speed and crossed with the order
lines ``f = order N / 60`` (a four-stroke engine with ``n`` cylinders fires at order
``n/2``; :func:`~drivetrain.nonlinear.pulsation.firing_orders`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from drivetrain.linear import CampbellResult, campbell
from drivetrain.nonlinear.pulsation import firing_orders

__all__ = ["CampbellDiagram", "campbell_diagram"]


@dataclass(frozen=True)
class CampbellDiagram:
    """Campbell diagram of a model with the regimes it was linearised in.

    Attributes
    ----------
    result : CampbellResult
        Modes over speed and their order-line crossings.
    regimes : tuple of dict
        Regime of every non-linear element at each speed.
    model : str
        Model name.
    """

    result: CampbellResult
    regimes: tuple[dict[str, str], ...]
    model: str

    def to_json_dict(self) -> dict:
        """Speeds, mode frequencies and damping, crossings and regimes, JSON-ready."""
        r = self.result
        f = r.natural_frequency_hz
        z = r.damping_ratio

        def clean(a):
            return [None if not np.isfinite(v) else float(v) for v in a]

        return {
            "model": self.model,
            "speeds_rpm": [float(s) for s in r.speeds_rpm],
            "orders": list(r.orders),
            "modes": [
                {
                    "mode": k + 1,
                    "frequency_hz": clean(f[:, k]),
                    "damping_ratio": clean(z[:, k]),
                }
                for k in range(r.n_modes)
            ],
            "crossings": [
                {
                    "mode": c.mode + 1,
                    "order": c.order,
                    "speed_rpm": c.speed_rpm,
                    "frequency_hz": c.frequency_hz,
                }
                for c in r.crossings
            ],
            "regimes": list(self.regimes),
        }

    def to_dataframe(self):
        """Long table ``speed_rpm, mode, natural_frequency_hz, damping_ratio``."""
        return self.result.to_dataframe()

    def plot(self, ax=None):
        """The Campbell diagram (see :meth:`CampbellResult.plot`)."""
        return self.result.plot(ax)


def campbell_diagram(
    model,
    speeds_rpm: Sequence[float],
    orders: Sequence[float] | None = None,
    *,
    cylinders: int = 4,
    harmonics: int = 3,
) -> CampbellDiagram:
    """Linear modes of ``model`` over engine speed against engine orders.

    Parameters
    ----------
    model : Model
        Any named model, with regimes or without (without non-linear elements it is
        the chapter's linear model).
    speeds_rpm : sequence of float
        Engine speeds [rpm], positive and increasing.
    orders : sequence of float, optional
        Engine orders; by default the firing orders of ``cylinders``.
    cylinders, harmonics : int
        Four-stroke firing orders ``j cylinders / 2``, j = 1..harmonics, when
        ``orders`` is not given.
    """
    from drivetrain.nonlinear.regimes import regime_model

    model = regime_model(model, why="a Campbell diagram follows the regimes").regimes
    if orders is None:
        if model.pulsation is not None:
            cylinders = model.pulsation.cylinders
        orders = firing_orders(cylinders, harmonics)
    r_w = model.vehicle.wheel.radius
    n = model.overall_ratio
    regimes: list[dict[str, str]] = []

    def at(speed_rpm: float):
        v = speed_rpm * np.pi / 30.0 * r_w / n
        regimes.append(model.steady_regimes(v))
        return model.state_space(vehicle_speed=v)

    result = campbell(at, speeds_rpm, orders)
    return CampbellDiagram(result, tuple(regimes), model.name)
