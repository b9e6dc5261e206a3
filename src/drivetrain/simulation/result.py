"""Time responses: states and named outputs on a uniform time grid, with units."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from drivetrain.errors import ModelError
from drivetrain.io import csv_text, write_text
from drivetrain.signals import Signal

__all__ = ["TimeResult", "csv_output_names"]

CSV_COLUMNS = (
    "engine_speed",
    "vehicle_speed",
    "vehicle_acceleration",
    "engine_torque",
    "clutch_twist",
    "driveshaft_twist",
)


def csv_output_names(outputs, signals) -> list[str]:
    """The outputs a time-response CSV shows, in order: the standard ones of
    :data:`CSV_COLUMNS` among `outputs`, then the displacement of every other
    compliance (a signal of variable ``q``), in the order of `outputs`."""
    standard = [n for n in CSV_COLUMNS if n in outputs]
    return standard + [n for n in outputs if n not in standard and signals[n].variable == "q"]


@dataclass
class TimeResult:
    """Result of a time simulation.

    Attributes
    ----------
    time : ndarray
        Uniform time grid [s].
    states : ndarray
        State trajectories, shape (n_states, n_times).
    state_names : list of str
    outputs : dict[str, ndarray]
        Named outputs in SI units (rad/s, rad, m/s, m/s^2, N m).
    signals : dict[str, Signal]
        What each output is: SI unit, display unit and factor, column name
        (:mod:`drivetrain.signals`); files and plots show the display units (rpm,
        deg).
    model : str
        Model name.
    maneuver : object
        The manoeuvre that was simulated.
    event_time : float
        Time of the throttle event [s].
    info : dict
        How the run was made (method, steps, tolerances, initial speed ``v0`` [m/s]).
    driveline : object
        The model that was simulated, or None; the driveability :attr:`metrics`
        measure the shuffle about the response of its rigid-body counterpart.
    map_excursions : tuple of MapExcursion
        Every interval in which the engine map set the torque outside its speed
        range (:mod:`drivetrain.simulation.excursions`): above it the rev limiter
        cut the fuel, below it the fitted curve was continued. Empty for a run that
        stayed inside the map.
    """

    time: np.ndarray
    states: np.ndarray
    state_names: list[str]
    outputs: dict[str, np.ndarray]
    signals: dict[str, Signal]
    model: str
    maneuver: object = None
    event_time: float = 0.0
    info: dict = field(default_factory=dict)
    driveline: object = field(default=None, repr=False, compare=False)
    map_excursions: tuple = ()

    def __post_init__(self) -> None:
        missing = [n for n in self.outputs if n not in self.signals]
        if missing:
            raise ModelError(
                f"outputs {', '.join(missing)} have no Signal (unit and meaning); give one "
                "for every output"
            )

    @property
    def units(self) -> dict[str, str]:
        """SI unit of each output."""
        return {n: self.signals[n].unit for n in self.outputs}

    def __getitem__(self, name: str) -> np.ndarray:
        """An output or state by name (SI units)."""
        if name in self.outputs:
            return self.outputs[name]
        if name in self.state_names:
            return self.states[self.state_names.index(name)]
        raise KeyError(f"no output or state {name!r}; outputs: {', '.join(self.outputs)}")

    def display(self, name: str) -> tuple[str, np.ndarray]:
        """(column name with unit, values in display units) of an output."""
        sig = self.signals[name]
        return sig.column, sig.to_display(self.outputs[name])

    def to_dataframe(self, *, all_outputs: bool = True, include_states: bool = False):
        """Outputs in display units, one column each (each Signal's ``column``:
        ``engine_speed_rpm``, ``clutch_twist_deg``), after ``time_s``; the states
        (``include_states``) in SI units under their own names."""
        import pandas as pd

        names = list(self.outputs) if all_outputs else self.csv_outputs
        data = {"time_s": self.time}
        for n in names:
            col, values = self.display(n)
            data[col] = values
        if include_states:
            for i, n in enumerate(self.state_names):
                data[n] = self.states[i]
        return pd.DataFrame(data)

    def sample(self, times) -> object:
        """The standard columns (as :meth:`to_csv`) at the grid points nearest ``times`` [s]."""
        df = self.to_dataframe(all_outputs=False)
        idx = [int(np.argmin(np.abs(self.time - t))) for t in np.atleast_1d(times)]
        return df.iloc[idx]

    def summary(self) -> str:
        """First acceleration peak and shuffle of the response, as one line of text."""
        m = self.metrics
        shuffle = (
            f"shuffle {m.shuffle_frequency:.2f} Hz, damping ratio {m.damping_ratio:.3f}"
            if math.isfinite(m.shuffle_frequency)
            else "too damped for a shuffle frequency"
        )
        return (
            f"first acceleration peak {m.first_peak_acceleration:.3f} m/s^2, "
            f"{m.time_to_first_peak:.3f} s after the event; {shuffle}"
        )

    @property
    def csv_outputs(self) -> list[str]:
        """The columns of :meth:`to_csv`: the standard ones this model has, then the
        displacement of every other compliance (a propeller shaft's twist, a tyre's
        deflection), in the model's order."""
        return csv_output_names(self.outputs, self.signals)

    def csv_columns(self) -> dict[str, np.ndarray]:
        """The columns of :meth:`to_csv`: ``time_s``, then each of :attr:`csv_outputs`
        under its column name, in display units."""
        columns = {"time_s": self.time}
        columns.update(self.display(n) for n in self.csv_outputs)
        return columns

    def to_csv(self, path: str | Path) -> None:
        """Write time_s, engine_speed_rpm, vehicle_speed_m_s, vehicle_acceleration_m_s2,
        engine_torque_nm and the twist (or deflection) of every compliance the model
        has, atomically (:attr:`csv_outputs`)."""
        write_text(path, csv_text(self.csv_columns()))

    @cached_property
    def rigid_body_acceleration(self) -> np.ndarray | None:
        """The rigid-body model's acceleration under the same manoeuvre [m/s^2], or None.

        The trend the :attr:`metrics` measure the shuffle about
        (:func:`drivetrain.simulation.reference.rigid_body_acceleration`).
        """
        from drivetrain.simulation.reference import rigid_body_acceleration

        return rigid_body_acceleration(self)

    @cached_property
    def metrics(self):
        """Driveability metrics of the vehicle acceleration after the event.

        The oscillation and the demanded change are measured about
        :attr:`rigid_body_acceleration`; where the model has no rigid-body
        counterpart, about the record's settled value (docs/metrics.md).
        """
        from drivetrain.metrics import driveability_metrics

        return driveability_metrics(
            self.time,
            self.outputs["vehicle_acceleration"],
            self.event_time,
            trend=self.rigid_body_acceleration,
        )

    def figure_panels(self, names: list[str] | None = None) -> tuple[list, str]:
        """The panels of :meth:`plot`: ([(label, values in display units), ...], title).

        By default engine speed, the twists, vehicle speed and acceleration, where the
        model has them.
        """
        names = names or [
            n
            for n in (
                "engine_speed",
                "clutch_twist",
                "driveshaft_twist",
                "vehicle_speed",
                "vehicle_acceleration",
            )
            if n in self.outputs
        ]
        panels = [(self.signals[n].label, self.display(n)[1]) for n in names]
        return panels, f"{self.model}: {getattr(self.maneuver, 'name', '')}"

    def plot(self, names: list[str] | None = None, *, fig=None):
        """One panel per output (:meth:`figure_panels`); returns the matplotlib Figure."""
        from drivetrain.figures import time_panels

        panels, title = self.figure_panels(names)
        return time_panels(self.time, panels, title=title, fig=fig)
