"""An interactive study: sliders for stiffnesses, dampings and inertias, live tip-in and modes.

The figure shows the vehicle acceleration and the engine speed of a tip-in for
the current parameters beside the starting design, and the shuffle mode's
frequency and damping; every slider change re-simulates (the compiled kernel
when numba is installed makes this instant).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drivetrain.linear import modes
from drivetrain.models import build_model
from drivetrain.simulation import TipIn, simulate

__all__ = ["StudyApp", "DEFAULT_SLIDERS", "Slider"]


@dataclass(frozen=True)
class Slider:
    """A parameter the study varies: dotted name and its range as factors of the base value."""

    name: str
    low: float = 0.25
    high: float = 4.0


DEFAULT_SLIDERS = (
    Slider("clutch.stiffness"),
    Slider("clutch.damping"),
    Slider("driveshaft.stiffness"),
    Slider("driveshaft.damping"),
    Slider("engine.inertia"),
    Slider("vehicle.mass", 0.5, 2.0),
)


@dataclass
class StudyApp:
    """State and computation of the study; :meth:`figure` draws it with sliders.

    Parameters
    ----------
    model : str
        Model name (default the five-state clutch-driveshaft model).
    vehicle : str
        Parameter set.
    gear : int
        Gear.
    v0 : float
        Initial speed [m/s].
    throttle : float
        Tip-in throttle [%].
    sliders : tuple of Slider
        Parameters to vary.
    overrides : dict
        Dotted name -> value of the starting design (as ``--set``); the sliders
        start from these values and span their factors of them.
    """

    model: str = "clutch-driveshaft"
    vehicle: str = "textbook"
    gear: int = 1
    v0: float = 5.0
    throttle: float = 100.0
    t_end: float = 4.0
    sliders: tuple[Slider, ...] = DEFAULT_SLIDERS
    values: dict[str, float] = field(default_factory=dict)
    overrides: dict[str, float | str] = field(default_factory=dict)

    def __post_init__(self):
        base = build_model(self.model, self.vehicle, self.gear, overrides=self.overrides or None)
        self.base_values = {s.name: float(base.vehicle.get(s.name)) for s in self.sliders}
        self.values = dict(self.base_values) | dict(self.values)
        self._backend = _fast_backend()
        self.baseline = self.compute(self.base_values)
        self.current = self.compute(self.values)

    def compute(self, values: dict[str, float]) -> dict:
        """Tip-in response and modes for parameter values (dotted name -> value)."""
        model = build_model(
            self.model, self.vehicle, self.gear, overrides=dict(self.overrides) | dict(values)
        )
        result = simulate(
            model,
            TipIn(throttle=self.throttle),
            v0=self.v0,
            t_end=self.t_end,
            backend=self._backend,
            rtol=1e-7,
        )
        modal = modes(model.state_space())
        osc = modal.is_oscillatory
        shuffle = (
            (float(modal.natural_frequency_hz[osc][0]), float(modal.damping_ratio[osc][0]))
            if np.any(osc)
            else (float("nan"), float("nan"))
        )
        m = result.metrics
        return {
            "time": result.time,
            "acceleration": result["vehicle_acceleration"],
            "engine_rpm": result["engine_speed"] * 30 / np.pi,
            "shuffle": shuffle,
            "peak_to_peak": m.first_cycle_peak_to_peak,
            "settling": m.settling_time,
        }

    def set_value(self, name: str, value: float) -> dict:
        """Change one parameter and recompute; returns the new result."""
        if name not in self.values:
            raise KeyError(f"{name!r} is not a slider; sliders: {', '.join(self.values)}")
        self.values[name] = float(value)
        self.current = self.compute(self.values)
        return self.current

    def summary(self) -> str:
        """One line on the shuffle mode and the first cycle, current vs start."""
        (f0, z0), (f1, z1) = self.baseline["shuffle"], self.current["shuffle"]
        return (
            f"shuffle {f1:.2f} Hz (start {f0:.2f}), damping {z1:.3f} (start {z0:.3f}), "
            f"first-cycle p2p {self.current['peak_to_peak']:.2f} m/s² "
            f"(start {self.baseline['peak_to_peak']:.2f})"
        )

    def figure(self):
        """The interactive matplotlib figure (sliders update it in place)."""
        import matplotlib.pyplot as plt
        from matplotlib.widgets import Slider as MplSlider

        fig = plt.figure(figsize=(10, 7))
        ax_a = fig.add_axes([0.08, 0.58, 0.6, 0.36])
        ax_w = fig.add_axes([0.08, 0.12, 0.6, 0.36], sharex=ax_a)
        for ax, key, label in (
            (ax_a, "acceleration", "Vehicle acceleration [m/s²]"),
            (ax_w, "engine_rpm", "Engine speed [rpm]"),
        ):
            ax.plot(self.baseline["time"], self.baseline[key], color="0.6", lw=1, label="start")
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.4)
        (line_a,) = ax_a.plot(
            self.current["time"], self.current["acceleration"], lw=1.5, label="current"
        )
        (line_w,) = ax_w.plot(self.current["time"], self.current["engine_rpm"], lw=1.5)
        ax_a.legend(loc="lower right")
        ax_w.set_xlabel("Time [s]")
        text = fig.text(0.08, 0.02, self.summary(), fontsize=9)
        widgets = []
        for k, s in enumerate(self.sliders):
            ax_s = fig.add_axes([0.78, 0.9 - k * 0.08, 0.17, 0.03])
            base = self.base_values[s.name]
            w = MplSlider(ax_s, s.name, base * s.low, base * s.high, valinit=self.values[s.name])
            w.label.set_fontsize(8)
            w.label.set_position((0.5, 1.6))
            w.label.set_horizontalalignment("center")

            def update(value, name=s.name):
                cur = self.set_value(name, value)
                line_a.set_ydata(cur["acceleration"])
                line_w.set_ydata(cur["engine_rpm"])
                ax_a.relim()
                ax_a.autoscale_view()
                text.set_text(self.summary())
                fig.canvas.draw_idle()

            w.on_changed(update)
            widgets.append(w)
        fig._drivetrain_widgets = widgets  # keep the sliders alive with the figure
        fig.suptitle(f"{self.model}: tip-in to {self.throttle:.0f} % from {self.v0} m/s")
        return fig


def _fast_backend() -> str:
    try:
        import numba  # noqa: F401
    except ImportError:  # pragma: no cover - numba is in the fast extra
        return "scipy"
    return "compiled"
