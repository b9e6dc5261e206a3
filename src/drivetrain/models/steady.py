"""Steady motion of a model at a constant vehicle speed, as plain numbers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drivetrain.signals import Signal

__all__ = ["SteadyState"]


@dataclass(frozen=True)
class SteadyState:
    """Steady motion at a constant vehicle speed (Examples 6.5.1a-6.5.3a).

    Attributes
    ----------
    states : dict[str, float]
        Every state variable in SI units (momenta [N m s] or [N s], twists [rad];
        :attr:`state_units`).
    engine_torque : float
        Engine torque that holds the speed [N m].
    outputs : dict[str, float]
        Every named output at the steady state (SI units).
    signals : dict[str, Signal]
        What each output is: its unit and display convention.
    state_units : dict[str, str]
        SI unit of each state.
    """

    model: str
    vehicle_speed: float
    engine_torque: float
    states: dict[str, float]
    outputs: dict[str, float]
    signals: dict[str, Signal]
    state_units: dict[str, str]

    @property
    def engine_speed(self) -> float:
        """Engine speed [rad/s]."""
        return self.outputs["engine_speed"]

    @property
    def state_vector(self) -> np.ndarray:
        """States in model order."""
        return np.array(list(self.states.values()))

    # what the text and the JSON document show besides the states
    _SHOWN = ("engine_torque", "engine_speed", "vehicle_speed", "clutch_twist", "driveshaft_twist")

    def _shown(self) -> list[tuple[Signal, float]]:
        values = dict(self.outputs, engine_torque=self.engine_torque)
        return [
            (self.signals[n], float(self.signals[n].to_display(values[n])))
            for n in self._SHOWN
            if n in self.signals
        ]

    def to_json_dict(self) -> dict:
        """The ``drivetrain steady --json`` document.

        The states in SI units; the engine torque, engine and vehicle speed and the
        twists under their column names (``clutch_twist_deg``), every output in
        ``outputs`` the same way, and the unit of each entry in ``units``.
        """
        doc: dict = {"model": self.model, "states": dict(self.states)}
        units: dict = {"states": dict(self.state_units)}
        for sig, value in self._shown():
            doc[sig.column] = value
            units[sig.column] = sig.display_unit
        doc["outputs"] = {
            self.signals[n].column: float(self.signals[n].to_display(v))
            for n, v in self.outputs.items()
        }
        units["outputs"] = {
            self.signals[n].column: self.signals[n].display_unit for n in self.outputs
        }
        doc["units"] = units
        return doc

    def summary(self) -> str:
        """The states [SI], then engine torque, speeds and twists in display units, as text."""
        rows = [(f"{k} [{self.state_units[k]}]", v) for k, v in self.states.items()]
        rows += [(sig.heading, v) for sig, v in self._shown()]
        return "\n".join(f"{label:40s} {value:14.6g}" for label, value in rows)

    def to_dataframe(self):
        """One row per state and output (SI values), with units."""
        import pandas as pd

        rows = [("state", k, v, self.state_units[k]) for k, v in self.states.items()]
        rows += [("output", k, v, self.signals[k].unit) for k, v in self.outputs.items()]
        rows.append(("input", "engine_torque", self.engine_torque, "N m"))
        return pd.DataFrame(rows, columns=["kind", "name", "value", "unit"])
