"""The report's figures: which there are, their captions, and how each is drawn.

Figures are drawn on :class:`matplotlib.figure.Figure` objects, not through
pyplot, so that building a report changes no global plotting state; each is
rendered to PNG bytes in memory and written only after every figure has been drawn.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass

from drivetrain.report.content import EXAMPLE_OF_MODEL, ReportContent, Scenario

__all__ = ["FigureSpec", "figure_specs", "render_figures", "SIGNALS", "CHAPTER_FIGURES"]

DPI = 100

SIGNALS = (
    "engine_speed",
    "clutch_twist",
    "driveshaft_twist",
    "vehicle_speed",
    "vehicle_acceleration",
)

# model -> signal -> chapter figure number (Figs 6.26-6.39)
CHAPTER_FIGURES = {
    "clutch": {
        "engine_speed": "6.26",
        "clutch_twist": "6.27",
        "vehicle_speed": "6.28",
        "vehicle_acceleration": "6.29",
    },
    "driveshaft": {
        "engine_speed": "6.30",
        "driveshaft_twist": "6.31",
        "vehicle_speed": "6.32",
        "vehicle_acceleration": "6.33",
    },
    "clutch-driveshaft": {
        "engine_speed": "6.35",
        "clutch_twist": "6.36",
        "driveshaft_twist": "6.37",
        "vehicle_speed": "6.38",
        "vehicle_acceleration": "6.39",
    },
}
_WHAT = {
    "engine_speed": "engine speed",
    "clutch_twist": "clutch spring torsion",
    "driveshaft_twist": "driveshaft torsion",
    "vehicle_speed": "vehicle speed",
    "vehicle_acceleration": "vehicle acceleration",
}
_STYLE = {
    "rigid": {"color": "0.45", "ls": "--", "lw": 1.1},
    "clutch": {"color": "tab:blue", "ls": "-", "lw": 1.2},
    "driveshaft": {"color": "tab:orange", "ls": "-", "lw": 1.2},
    "clutch-driveshaft": {"color": "tab:green", "ls": "-", "lw": 1.2},
}


@dataclass(frozen=True)
class FigureSpec:
    """One PNG of the report.

    Attributes
    ----------
    filename : str
        File name inside the report folder.
    section : str
        Report section the figure belongs to (``"tip-in"``, ``"bode"``, a problem key).
    group : str
        Model name or ``"overlay"``: where in the section it goes.
    caption : str
    draw : callable
        ``draw() -> matplotlib.figure.Figure``.
    """

    filename: str
    section: str
    group: str
    caption: str
    draw: Callable[[], object]


def _new_figure(width: float, height: float):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=DPI, layout="constrained")


def _label(scenario: Scenario, signal: str) -> str:
    """Axis label of an output (its Signal's), from the first result that has it."""
    result = next(r for r in scenario.results.values() if signal in r.signals)
    return result.signals[signal].label


def _signal_figure(scenario: Scenario, model: str, signal: str, number: str | None):
    result = scenario.results[model]
    fig = _new_figure(5.4, 3.1)
    ax = fig.add_subplot()
    _, values = result.display(signal)
    ax.plot(result.time, values, color=_STYLE[model]["color"], lw=1.3)
    ax.axvline(scenario.maneuver.event_time, color="0.7", lw=0.8, ls=":")
    ax.set_xlabel("Time [s]")
    ax.set_ylabel(_label(scenario, signal))
    title = f"{model} model: {_WHAT[signal]}"
    ax.set_title(f"Fig. {number}  {title}" if number else title, fontsize=9.5)
    ax.grid(True, alpha=0.35)
    ax.set_xlim(result.time[0], result.time[-1])
    return fig


def _overlay_figure(scenario: Scenario, title: str, zoom: tuple[float, float] | None):
    """Every signal of every model on shared axes; the last panel zooms into the shunt."""
    fig = _new_figure(10.0, 8.4)
    axes = fig.subplots(3, 2, sharex=False).ravel()
    panels = [
        ("engine_speed", None),
        ("vehicle_speed", None),
        ("clutch_twist", None),
        ("driveshaft_twist", None),
        ("vehicle_acceleration", None),
        ("vehicle_acceleration", zoom),
    ]
    for ax, (signal, window) in zip(axes, panels, strict=True):
        for model, result in scenario.results.items():
            if signal not in result.outputs:
                continue
            _, values = result.display(signal)
            t = result.time
            if window is not None:
                keep = (t >= window[0]) & (t <= window[1])
                t, values = t[keep], values[keep]
            ax.plot(t, values, label=model, **_STYLE.get(model, {}))
        ax.set_ylabel(_label(scenario, signal), fontsize=8.5)
        ax.set_xlabel("Time [s]", fontsize=8.5)
        ax.grid(True, alpha=0.35)
        ax.tick_params(labelsize=8)
        if window is not None:
            ax.set_title(f"acceleration, {window[0]:g}-{window[1]:g} s", fontsize=8.5)
    axes[0].legend(fontsize=8, loc="best")
    fig.suptitle(title, fontsize=11)
    return fig


def _bode_figure(content: ReportContent):
    """Fig 6.40 as MATLAB's bode(sys) lays out one input and two outputs."""
    fr = content.bode
    modal = content.modal.get(content.bode_model)
    fig = _new_figure(7.6, 8.4)
    axes = fig.subplots(4, 1, sharex=True)
    f = fr.frequency_hz
    names = {"vehicle_speed": "vehicle speed", "vehicle_acceleration": "vehicle acceleration"}
    units = {"vehicle_speed": "(m/s)/(N m)", "vehicle_acceleration": "(m/s²)/(N m)"}
    for i, out in enumerate(fr.output_names):
        ax_m, ax_p = axes[2 * i], axes[2 * i + 1]
        ax_m.semilogx(f, fr.magnitude_db[:, i, 0], color="tab:blue", lw=1.3)
        ax_p.semilogx(f, fr.phase_deg[:, i, 0], color="tab:blue", lw=1.3)
        ax_m.set_ylabel(f"|{names.get(out, out)}| [dB]\n{units.get(out, '')}", fontsize=8.5)
        ax_p.set_ylabel("Phase [deg]", fontsize=8.5)
    if modal is not None:
        osc = modal.oscillatory()
        for hz in osc.natural_frequency_hz:
            for ax in axes:
                ax.axvline(hz, color="tab:red", lw=0.8, ls=":")
            axes[0].annotate(
                f"{hz:.3g} Hz",
                (hz, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, -12),
                textcoords="offset points",
                fontsize=8,
                color="tab:red",
            )
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.tick_params(labelsize=8)
    axes[-1].set_xlabel("Frequency [Hz]")
    axes[-1].set_xlim(f[0], f[-1])
    fig.suptitle(
        f"{content.bode_model}: engine torque to vehicle speed and acceleration", fontsize=10
    )
    return fig


def figure_specs(content: ReportContent) -> list[FigureSpec]:
    """Every figure of the report, in page order (nothing is drawn yet)."""
    specs: list[FigureSpec] = []
    tip = content.tip_in
    for model, result in tip.results.items():
        numbers = CHAPTER_FIGURES.get(model, {})
        example = EXAMPLE_OF_MODEL.get(model, model)
        for signal in SIGNALS:
            if signal not in result.outputs:
                continue
            if model == "rigid" and signal.endswith("_twist"):
                continue
            number = numbers.get(signal)
            what = f"Variations of {_WHAT[signal]} for sudden throttle input"
            if number:
                caption = f"Fig. {number} {what} of {example} ({model} model)"
            else:
                caption = f"{what}, {model} model, {example} (no figure in the chapter)"
            stem = f"fig{number.replace('.', '-')}" if number else "tipin"
            specs.append(
                FigureSpec(
                    f"{stem}-{model}-{signal.replace('_', '-')}.png",
                    "tip-in",
                    model,
                    caption,
                    lambda m=model, s=signal, n=number: _signal_figure(tip, m, s, n),
                )
            )
    specs.append(
        FigureSpec(
            "tipin-overlay.png",
            "tip-in",
            "overlay",
            "Tip-in from 5 m/s: the four models compared; the last panel shows the "
            "acceleration from 0.9 s to 2.5 s.",
            lambda: _overlay_figure(tip, "Tip-in at t = 1 s from 5 m/s, gear 1", (0.9, 2.5)),
        )
    )
    specs.append(
        FigureSpec(
            "fig6-40-bode.png",
            "bode",
            content.bode_model,
            "Fig. 6.40 Bode diagram of the five-state (clutch-driveshaft) model: engine "
            "torque to vehicle speed and vehicle acceleration; dotted lines mark the "
            "natural frequency of the oscillatory mode.",
            lambda: _bode_figure(content),
        )
    )
    for sc in content.problems:
        t0 = sc.maneuver.event_time
        specs.append(
            FigureSpec(
                f"{sc.key.replace('.', '-')}.png",
                sc.key,
                "overlay",
                f"{sc.title}: {sc.description}",
                lambda s=sc, t0=t0: _overlay_figure(
                    s,
                    f"{s.title}: {s.maneuver.name}, {s.vehicle_speed:g} m/s, gear {s.gear}",
                    (t0 - 0.1, t0 + 1.5),
                ),
            )
        )
    return specs


def render_figures(specs: list[FigureSpec]) -> dict[str, bytes]:
    """Draw every figure and return file name -> PNG bytes (nothing is written)."""
    out: dict[str, bytes] = {}
    for spec in specs:
        fig = spec.draw()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=DPI)
        out[spec.filename] = buf.getvalue()
    return out
