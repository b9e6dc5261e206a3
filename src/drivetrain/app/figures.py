"""The app's figures and tables as plain data: plotly figure dictionaries and rows.

Each function takes the current and the baseline results and returns what the page
shows; none keeps state.
"""

from __future__ import annotations

import math

import numpy as np

from drivetrain.app.study import finite_list

__all__ = [
    "MAX_PLOT_POINTS",
    "TIME_PANELS",
    "bode_figure",
    "metric_rows",
    "mode_rows",
    "shape_rows",
    "time_figure",
]

#: Samples per plotted trace at most; the CSV and the API keep every sample.
MAX_PLOT_POINTS = 250

#: Panels of the time plots: (title, outputs drawn in it). An output the model lacks is
#: left out; a panel with none is not drawn.
TIME_PANELS = (
    ("Vehicle acceleration", ("vehicle_acceleration",)),
    ("Engine speed", ("engine_speed",)),
    ("Twists", ("clutch_twist", "driveshaft_twist")),
    ("Torques", ("engine_torque", "clutch_torque", "driveshaft_torque")),
)

_CURRENT = "#1f5fa8"
_BASELINE = "#9a9a9a"
_DASHES = ("solid", "dash", "dot")


def _stride(n: int) -> int:
    return max(1, math.ceil(n / MAX_PLOT_POINTS))


def _series(result, name: str):
    sig = result.signals[name]
    k = _stride(len(result.time))
    y = np.asarray(sig.to_display(result.outputs[name]), dtype=float)[::k]
    return finite_list(np.asarray(result.time, dtype=float)[::k]), finite_list(y), sig


def time_figure(current, baseline) -> dict:
    """Time plots of a run with the baseline's dashed in grey (a plotly figure dict)."""
    panels = [(t, [n for n in names if n in current.outputs]) for t, names in TIME_PANELS]
    panels = [(t, names) for t, names in panels if names]
    rows = len(panels)
    gap = 0.06
    height = (1.0 - gap * (rows - 1)) / rows
    data, layout = [], {}
    for i, (title, names) in enumerate(panels):
        axis = "" if i == 0 else str(i + 1)
        top = 1.0 - i * (height + gap)
        layout[f"yaxis{axis}"] = {"domain": [top - height, top], "anchor": f"x{axis}"}
        layout[f"xaxis{axis}"] = {"anchor": f"y{axis}", "matches": "x" if i else None,
                                  "showticklabels": i == rows - 1}
        units = set()
        for j, name in enumerate(names):
            for res, label, color in ((baseline, "baseline", _BASELINE),
                                      (current, "current", _CURRENT)):
                if res is None or name not in res.outputs:
                    continue
                x, y, sig = _series(res, name)
                units.add(sig.display_unit)
                data.append({
                    "type": "scatter", "mode": "lines", "x": x, "y": y,
                    "name": f"{name.replace('_', ' ')} ({label})",
                    "meta": {"output": name, "design": label},
                    "xaxis": f"x{axis}", "yaxis": f"y{axis}",
                    "line": {"color": color, "width": 1.2 if label == "baseline" else 1.8,
                             "dash": _DASHES[j % len(_DASHES)]},
                    "legendgroup": name,
                })
        layout[f"yaxis{axis}"]["title"] = {"text": f"{title} [{', '.join(sorted(units))}]"}
    layout[f"xaxis{rows if rows > 1 else ''}"]["title"] = {"text": "Time [s]"}
    layout.update(height=220 * rows + 60, margin={"l": 70, "r": 10, "t": 20, "b": 40},
                  showlegend=False, uirevision="time")
    return {"data": data, "layout": layout}


def bode_figure(current: dict, baseline: dict | None) -> dict:
    """Magnitude and phase of vehicle acceleration per engine torque (``drivetrain
    bode``'s units), with the baseline in grey."""
    data = []
    for bode, label, color in ((baseline, "baseline", _BASELINE), (current, "current", _CURRENT)):
        if bode is None:
            continue
        acc = bode["vehicle_acceleration"]
        f = bode["frequency_hz"]
        data.append({"type": "scatter", "mode": "lines", "x": f, "y": acc["magnitude_db"],
                     "name": f"magnitude ({label})", "line": {"color": color},
                     "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "mode": "lines", "x": f, "y": acc["phase_deg"],
                     "name": f"phase ({label})", "line": {"color": color, "dash": "dot"},
                     "xaxis": "x2", "yaxis": "y2", "showlegend": False})
    ref = current["vehicle_acceleration"]["reference"] or "1"
    layout = {
        "yaxis": {"domain": [0.55, 1.0], "title": {"text": f"|a/T_e| [dB re 1 {ref}]"}},
        "yaxis2": {"domain": [0.0, 0.45], "title": {"text": "Phase [deg]"}},
        "xaxis": {"type": "log", "anchor": "y", "matches": "x2", "showticklabels": False},
        "xaxis2": {"type": "log", "anchor": "y2", "title": {"text": "Frequency [Hz]"}},
        "height": 420, "margin": {"l": 70, "r": 10, "t": 20, "b": 40},
        "legend": {"orientation": "h", "y": -0.2}, "uirevision": "bode",
    }
    return {"data": data, "layout": layout}


def _shuffle(doc: dict) -> dict | None:
    return next((m for m in doc["modes"] if m["name"] == "shuffle"), None)


def shape_rows(current: dict, baseline: dict | None) -> list[tuple[str, float, float | None]]:
    """The shuffle mode's shape: (state, share of the mode's energy, the baseline's share)
    per state; empty where the design has no shuffle mode."""
    mode = _shuffle(current)
    if mode is None:
        return []
    base = None if baseline is None else _shuffle(baseline)
    return [(state, share, None if base is None else base["energy_share"].get(state))
            for state, share in mode["energy_share"].items()]


def _fmt(v, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    return f"{v:.{digits}g}"


def mode_rows(current: dict, baseline: dict | None) -> list[list[str]]:
    """Rows of the modes table: number, name, eigenvalue, frequency and damping, and the
    baseline's frequency and damping of the same mode number."""
    rows = []
    base = baseline["modes"] if baseline else []
    for k, m in enumerate(current["modes"]):
        re, im = m["eigenvalue"]
        b = base[k] if k < len(base) else None
        rows.append([
            str(k + 1), m["name"], f"{re:.4g} {'+' if im >= 0 else '-'} {abs(im):.4g}j",
            _fmt(m["natural_frequency_hz"]), _fmt(m["damping_ratio"]),
            _fmt(b["natural_frequency_hz"]) if b else "-", _fmt(b["damping_ratio"]) if b else "-",
        ])
    return rows


def metric_rows(current: dict | None, baseline: dict | None, units: dict) -> list[list[str]]:
    """Rows of the metrics table: metric, unit, current, baseline, change (and per cent)."""
    if current is None:
        return []
    rows = []
    for key, value in current.items():
        b = None if baseline is None else baseline.get(key)
        change = "-"
        if isinstance(value, float) and isinstance(b, float):
            diff = value - b
            pct = f" ({100 * diff / abs(b):+.1f} %)" if b else ""
            change = f"{diff:+.4g}{pct}"
        rows.append([key, units.get(key, ""), _fmt(value), _fmt(b), change])
    return rows
