"""The same manoeuvre on several models: the chapter's way of showing what each compliance adds."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drivetrain.simulation.maneuvers import Maneuver
from drivetrain.simulation.result import TimeResult
from drivetrain.simulation.simulate import simulate

__all__ = ["ModelComparison", "compare_models"]


@dataclass
class ModelComparison:
    """Results of one manoeuvre on several models (Examples 6.5.1-6.5.3, Problems 6.8-6.11)."""

    results: list[TimeResult]
    maneuver: Maneuver
    v0: float
    gear: int
    title: str = ""

    def to_dataframe(self):
        """One row per model: steady torque and speed, extreme and final values."""
        import pandas as pd

        rows = []
        for r in self.results:
            ss = r.info["steady_state"]
            after = r.time >= self.maneuver.event_time
            # rounded first, so a round-off -1e-12 shows as 0.000, not -0.000
            a = np.round(r["vehicle_acceleration"][after], 6) + 0.0
            rows.append(
                {
                    "model": r.model,
                    "steady_engine_torque_nm": ss.engine_torque,
                    "steady_engine_speed_rpm": ss.engine_speed * 30 / math.pi,
                    "max_acceleration_m_s2": a.max(),
                    "min_acceleration_m_s2": a.min(),
                    "final_vehicle_speed_m_s": r["vehicle_speed"][-1],
                    "final_engine_speed_rpm": r["engine_speed"][-1] * 30 / math.pi,
                }
            )
        return pd.DataFrame(rows)

    def table(self) -> str:
        """The comparison as fixed-width text."""
        df = self.to_dataframe()
        head = f"{self.maneuver.name} from {self.v0} m/s in gear {self.gear}"
        return head + "\n" + df.to_string(index=False, float_format=lambda x: f"{x:.3f}")

    def plot(self):
        """Vehicle acceleration and engine speed of every model; returns the Figure."""
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
        for r in self.results:
            ax1.plot(r.time, r.display("vehicle_acceleration")[1], label=r.model)
            ax2.plot(r.time, r.display("engine_speed")[1])
        first = self.results[0].signals
        ax1.set_ylabel(first["vehicle_acceleration"].label)
        ax2.set_ylabel(first["engine_speed"].label)
        ax2.set_xlabel("Time [s]")
        ax1.legend()
        for ax in (ax1, ax2):
            ax.grid(True, alpha=0.4)
        fig.suptitle(self.title or f"{self.maneuver.name} from {self.v0} m/s, gear {self.gear}")
        fig.tight_layout()
        return fig


def compare_models(
    models=("clutch", "driveshaft", "clutch-driveshaft"),
    maneuver: Maneuver | None = None,
    *,
    vehicle="textbook",
    gear: int = 1,
    v0: float = 5.0,
    t_end: float = 5.0,
    title: str = "",
    **options,
) -> ModelComparison:
    """Simulate one manoeuvre on several named models of a vehicle.

    Parameters
    ----------
    models : sequence of str
        Model names (default: the chapter's three compliance models).
    maneuver : Maneuver, optional
        Default a full-throttle tip-in at 1 s.
    vehicle, gear, v0, t_end
        As for :func:`drivetrain.models.build_model` and :func:`simulate`.
    options
        Passed on to :func:`simulate` (tolerances, solver, ...).
    """
    from drivetrain.models import build_model
    from drivetrain.simulation.maneuvers import TipIn

    maneuver = maneuver or TipIn()
    results = [
        simulate(build_model(name, vehicle, gear), maneuver, v0=v0, t_end=t_end, **options)
        for name in models
    ]
    return ModelComparison(results, maneuver, v0, gear, title)
