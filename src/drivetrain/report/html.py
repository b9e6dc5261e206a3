"""The report page: plain HTML with inline CSS, no JavaScript, no network resources.

Every number shown in a table also carries its full-precision value in a
``data-value`` attribute and a ``data-key`` naming what it is, so that the page can
be checked by a program as well as read.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from html import escape

from drivetrain.parameters import parameter_table
from drivetrain.report.content import (
    COMPLIANCE_MODELS,
    EXAMPLE_OF_MODEL,
    ReportContent,
    Scenario,
    StateSpaceTable,
    SteadyComparison,
)
from drivetrain.report.figures import FigureSpec

__all__ = ["render_html", "format_number", "png_size"]

CSS = """
body { font-family: "DejaVu Sans", Arial, sans-serif; font-size: 14px; color: #1d2329;
       max-width: 1140px; margin: 1.5em auto; padding: 0 1em; line-height: 1.45; }
h1 { font-size: 1.7em; margin-bottom: 0.2em; }
h2 { font-size: 1.3em; border-bottom: 2px solid #3a6ea5; padding-bottom: 0.15em;
     margin-top: 1.8em; }
h3 { font-size: 1.08em; margin-bottom: 0.3em; }
p.sub { color: #55606b; margin-top: 0; }
nav ol { columns: 2; font-size: 0.95em; }
table { border-collapse: collapse; margin: 0.5em 0 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #c6ccd2; padding: 0.2em 0.55em; }
th { background: #e9eef3; text-align: left; font-weight: 600; }
td.num { text-align: right; font-family: "DejaVu Sans Mono", monospace; white-space: nowrap; }
td.block { background: #f6f8fa; }
tr.sep td { border-top: 2px solid #7f8b96; }
.ok { color: #23743a; }
.bad { color: #b3261e; font-weight: 600; }
.figs { display: flex; flex-wrap: wrap; gap: 10px; }
figure { margin: 0 0 0.8em 0; background: #fafbfc; border: 1px solid #dde2e6; padding: 6px; }
figure img { display: block; max-width: 100%; height: auto; }
figcaption { font-size: 0.85em; color: #3d4650; margin-top: 4px; }
figure { max-width: calc(100% - 14px); }
.matrices { display: flex; flex-wrap: wrap; gap: 24px; align-items: flex-start; }
code { background: #eef1f4; padding: 0 3px; border-radius: 3px; }
footer { margin-top: 2.5em; color: #66707a; font-size: 0.85em; border-top: 1px solid #ccd;
         padding-top: 0.5em; }
"""

# outputs of the final-values table, in column order
_FINAL = (
    "engine_speed",
    "clutch_twist",
    "driveshaft_twist",
    "vehicle_speed",
    "vehicle_acceleration",
    "engine_torque",
)


def format_number(value: float | None, digits: int = 6) -> str:
    """Shown text of a number: ``digits`` significant digits, a dash for None."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if value == 0:
        return "0"
    if math.isinf(value):
        return "∞" if value > 0 else "−∞"
    text = f"{value:.{digits}g}"
    return text.replace("-", "−")


def _num(value: float | None, key: str, digits: int = 6, cls: str = "num") -> str:
    attr = f' data-key="{escape(key)}"'
    if value is not None:
        attr += f' data-value="{float(value)!r}"'
    return f'<td class="{cls}"{attr}>{format_number(value, digits)}</td>'


def _text(value: str) -> str:
    return escape(value)


def png_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) in pixels from a PNG's IHDR chunk, None if it is not a PNG."""
    if len(data) < 24 or data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        return None
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def _figure(spec: FigureSpec, sizes: Mapping[str, tuple[int, int]], wide: bool = False) -> str:
    cls = ' class="wide"' if wide else ""
    size = sizes.get(spec.filename)
    # The figure box takes the image's width, so a long caption wraps under the image.
    style = f' style="width: {size[0]}px"' if size else ""
    dims = f' width="{size[0]}" height="{size[1]}"' if size else ""
    return (
        f'<figure{cls}{style}><img src="{escape(spec.filename)}"{dims} '
        f'alt="{escape(spec.caption)}">'
        f"<figcaption>{escape(spec.caption)}</figcaption></figure>"
    )


def _steady_table(sc: SteadyComparison) -> str:
    rows = []
    for r in sc.rows:
        unit = f" [{r.unit}]" if r.unit else ""
        diff = r.relative_difference
        if diff is None:
            status = '<td class="num">—</td>'
        else:
            cls = "ok" if diff <= 1e-8 else "bad"
            status = f'<td class="num {cls}">{diff:.1e}</td>'
        closed = r.closed_value * r.factor if r.closed_value is not None else None
        base = f"steady/{sc.model}/{r.key}"
        rows.append(
            "<tr>"
            f"<td>{_text(r.label)}{_text(unit)}</td>"
            f"<td>{_text(r.closed_form)}</td>"
            f"{_num(r.model_value * r.factor, base + '/model', 8)}"
            f"{_num(closed, base + '/closed', 8)}"
            f"{status}</tr>"
        )
    if sc.model in COMPLIANCE_MODELS:
        title = f"{_text(sc.example)}a: {_text(sc.model)} model"
    else:
        title = f"{_text(sc.model.capitalize())} model, {_text(sc.example)}, for reference"
    return (
        f"<h3>{title}, v<sub>0</sub> = {sc.vehicle_speed:g} m/s</h3>"
        f'<table data-table="steady-{escape(sc.model)}">'
        "<tr><th>Quantity</th><th>Closed form</th><th>Model (steady_state)</th>"
        f"<th>Closed form value</th><th>Relative difference</th></tr>{''.join(rows)}</table>"
        f'<p class="sub">Closed-form column: {_text(sc.closed_source)}.</p>'
    )


def _modal_table(content: ReportContent) -> str:
    """Table 6.2 laid out as the chapter's: modes down, models across."""
    n_rows = max(len(m) for m in content.modal.values())
    ordinal = ("First", "Second", "Third", "Fourth", "Fifth", "Sixth", "Seventh", "Eighth")
    head1 = '<tr><th rowspan="2">Mode</th>' + "".join(
        f'<th colspan="3">{_text(m)} ({_text(EXAMPLE_OF_MODEL[m])})</th>' for m in content.modal
    )
    columns = "<th>ω<sub>n</sub> [rad/s]</th><th>f<sub>n</sub> [Hz]</th><th>ζ [-]</th>"
    head2 = "<tr>" + columns * len(content.modal) + "</tr>"
    eig_head = "<tr><th>Mode</th>" + "".join(f"<th>{_text(m)}</th>" for m in content.modal)
    body, eig_body = [], []
    for i in range(n_rows):
        label = ordinal[i] if i < len(ordinal) else str(i + 1)
        cells, eigs = [f"<td>{label}</td>"], [f"<td>{label}</td>"]
        for model, res in content.modal.items():
            if i >= len(res):
                cells.append('<td colspan="3"></td>')
                eigs.append("<td></td>")
                continue
            key = f"table-6.2/{model}/{i + 1}"
            cells.append(_num(res.natural_frequency[i], key + "/natural_frequency_rad_s"))
            cells.append(_num(res.natural_frequency_hz[i], key + "/natural_frequency_hz"))
            cells.append(_num(res.damping_ratio[i], key + "/damping_ratio"))
            lam = res.eigenvalues[i]
            text = format_number(float(lam.real), 5)
            if lam.imag != 0:
                sign = "+" if lam.imag > 0 else "−"
                text += f" {sign} {format_number(abs(float(lam.imag)), 5)}j"
            eigs.append(f'<td class="num">{text}</td>')
        body.append("<tr>" + "".join(cells) + "</tr>")
        eig_body.append("<tr>" + "".join(eigs) + "</tr>")
    eq = content.equivalents
    coast = -eq.rigid_damping / eq.rigid_inertia
    return (
        f'<table data-table="table-6.2">{head1}</tr>{head2}{"".join(body)}</table>'
        '<p class="sub">Rows as MATLAB\'s <code>[wn, z] = damp(A)</code>: sorted by natural '
        "frequency, both members of a complex pair listed. The eigenvalues:</p>"
        f'<table data-table="eigenvalues">{eig_head}</tr>{"".join(eig_body)}</table>'
        '<p class="sub">The slowest real eigenvalue is the coast-down of the whole vehicle, '
        f"close to −R<sub>eq</sub>/I<sub>eq</sub> = {format_number(coast, 4)} 1/s of the "
        "rigid model (Eq. 6.9).</p>"
    )


def _matrix_table(t: StateSpaceTable) -> str:
    ss = t.system
    cols = list(ss.state_names) + list(ss.input_names)
    head = "<tr><th></th>" + "".join(f"<th>{_text(c)}</th>" for c in cols) + "</tr>"
    rows = []
    base = f"ss/{t.model}/{t.variables}"
    for i, name in enumerate(ss.state_names):
        cells = [_num(ss.A[i, j], f"{base}/A/{i}/{j}", 5) for j in range(ss.n_states)]
        cells += [_num(ss.B[i, j], f"{base}/B/{i}/{j}", 5, "num block") for j in range(ss.n_inputs)]
        rows.append(f"<tr><th>d/dt {_text(name)}</th>{''.join(cells)}</tr>")
    for i, name in enumerate(ss.output_names):
        cells = [_num(ss.C[i, j], f"{base}/C/{i}/{j}", 5, "num block") for j in range(ss.n_states)]
        cells += [_num(ss.D[i, j], f"{base}/D/{i}/{j}", 5) for j in range(ss.n_inputs)]
        sep = ' class="sep"' if i == 0 else ""
        rows.append(f"<tr{sep}><th>{_text(name)}</th>{''.join(cells)}</tr>")
    what = "the chapter's variables" if t.variables == "chapter" else "bond-graph states"
    return (
        f'<div><p class="sub">[A B; C D] in {what}</p>'
        f'<table data-table="{escape(base)}">{head}{"".join(rows)}</table></div>'
    )


def _final_table(sc: Scenario) -> str:
    # the heading and display unit of each column: its Signal, in any result that has it
    signals = {}
    for result in sc.results.values():
        signals.update({n: result.signals[n] for n in _FINAL if n in result.signals})
    names = [n for n in _FINAL if n in signals]
    head = "<tr><th>Model</th>" + "".join(f"<th>{_text(signals[n].label)}</th>" for n in names)
    rows = []
    for model in sc.results:
        final = sc.final_values(model)
        cells = []
        for n in names:
            if n not in final:
                cells.append('<td class="num">—</td>')
            else:
                value = signals[n].to_display(final[n])
                cells.append(_num(value, f"final/{sc.key}/{model}/{n}", 6))
        rows.append(f"<tr><td>{_text(model)}</td>{''.join(cells)}</tr>")
    return (
        f'<table data-table="final-{escape(sc.key)}">{head}</tr>{"".join(rows)}</table>'
        f'<p class="sub">Values at t = {sc.t_end:g} s.</p>'
    )


def _parameters(content: ReportContent) -> str:
    rows = []
    for r in parameter_table(content.vehicle):
        value = r.value
        if isinstance(value, tuple | list):
            text = ", ".join(format_number(float(v)) for v in value)
        elif isinstance(value, bool) or value is None or isinstance(value, str):
            text = "—" if value is None else str(value)
        elif isinstance(value, int | float):
            text = format_number(float(value))
        else:
            text = str(getattr(value, "value", value))
        rows.append(
            f'<tr><td><code>{_text(r.name)}</code></td><td class="num">{_text(text)}</td>'
            f"<td>{_text(r.unit)}</td><td>{_text(r.meaning)}</td></tr>"
        )
    return (
        "<details><summary>Parameter values used (Table 6.1)</summary>"
        "<table><tr><th>Parameter</th><th>Value</th><th>Unit</th><th>Meaning</th></tr>"
        f"{''.join(rows)}</table></details>"
    )


def render_html(
    content: ReportContent,
    specs: list[FigureSpec],
    images: Mapping[str, bytes] | None = None,
    *,
    elapsed: float | None = None,
) -> str:
    """The whole page as text.

    Parameters
    ----------
    content : ReportContent
    specs : list of FigureSpec
        The figures, referenced by file name relative to the page.
    images : mapping of str to bytes, optional
        The rendered PNGs (:func:`render_figures`), for the image sizes.
    elapsed : float, optional
        Computation time to print in the footer [s].
    """
    sizes = {}
    for name, data in (images or {}).items():
        size = png_size(data)
        if size is not None:
            sizes[name] = size
    by_section: dict[str, list[FigureSpec]] = {}
    for s in specs:
        by_section.setdefault(s.section, []).append(s)
    v = content.vehicle
    out: list[str] = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>Driveline dynamics: the examples of section 6.5</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>Driveline dynamics: the examples of section 6.5</h1>",
        f'<p class="sub">Vehicle set <b>{_text(v.name)}</b> — {_text(v.source)}. '
        "Examples in gear 1 (n = "
        f"{v.overall_ratio(content.gear):g}), steady motion at 5 m/s before each event.</p>",
        "<nav><ol>",
        '<li><a href="#steady">Steady states (Examples 6.5.1a–6.5.3a)</a></li>',
        '<li><a href="#tip-in">Tip-in responses (Figs 6.26–6.39)</a></li>',
        '<li><a href="#state-space">State-space matrices (Example 6.5.4)</a></li>',
        '<li><a href="#modes">Frequencies and damping (Table 6.2)</a></li>',
        '<li><a href="#bode">Bode plot (Fig. 6.40)</a></li>',
        '<li><a href="#problems">Problems 6.8–6.10</a></li>',
        '<li><a href="#differences">Differences to the printed chapter</a></li>',
        "</ol></nav>",
        _parameters(content),
    ]

    out.append('<h2 id="steady">Steady states at 5 m/s (Examples 6.5.1a, 6.5.2a, 6.5.3a)</h2>')
    out.append(
        "<p>States, engine torque T<sub>e0</sub>, engine speed and twists from the model's "
        "general steady-state solver (f(x, T<sub>e</sub>) = 0 with v = v<sub>0</sub>), beside "
        "the chapter's closed forms. The rigid model (Eq. 6.9) is shown for reference.</p>"
    )
    out.extend(_steady_table(sc) for sc in content.steady)

    tip = content.tip_in
    out.append('<h2 id="tip-in">Tip-in from 5 m/s (Examples 6.5.1b–6.5.3b, Figs 6.26–6.39)</h2>')
    out.append(
        f"<p>{_text(tip.description)} Engine torque from the MT formula of the listing in "
        "Fig. 6.25 at full throttle.</p>"
    )
    tip_figs = by_section.get("tip-in", [])
    for model in tip.results:
        group = [s for s in tip_figs if s.group == model]
        if not group:
            continue
        if model in COMPLIANCE_MODELS:
            title = f"{EXAMPLE_OF_MODEL[model]}: {model} model"
        else:
            title = f"{model.capitalize()} model, {EXAMPLE_OF_MODEL.get(model, '')}, for reference"
        out.append(f"<h3>{_text(title)}</h3>")
        out.append('<div class="figs">' + "".join(_figure(s, sizes) for s in group) + "</div>")
    overlay = [s for s in tip_figs if s.group == "overlay"]
    if overlay:
        out.append("<h3>The models compared</h3>")
        out.extend(_figure(s, sizes, wide=True) for s in overlay)
    out.append("<h3>Values at the end of the tip-in simulation</h3>")
    out.append(_final_table(tip))

    out.append('<h2 id="state-space">State-space matrices (Example 6.5.4)</h2>')
    out.append(
        "<p>Input engine torque T<sub>e</sub> [N m]; outputs vehicle speed and acceleration. "
        "Upper left block A, upper right B, lower left C, lower right D.</p>"
    )
    for model in COMPLIANCE_MODELS:
        tables = content.state_space.get(model, ())
        out.append(f"<h3>{_text(EXAMPLE_OF_MODEL[model])}: {_text(model)} model</h3>")
        out.append('<div class="matrices">' + "".join(_matrix_table(t) for t in tables) + "</div>")

    out.append(
        '<h2 id="modes">Natural frequencies and damping ratios (Example 6.5.5a, Table 6.2)</h2>'
    )
    out.append(_modal_table(content))

    out.append('<h2 id="bode">Bode plot of the five-state model (Example 6.5.5b, Fig. 6.40)</h2>')
    out.extend(_figure(s, sizes, wide=True) for s in by_section.get("bode", []))

    out.append('<h2 id="problems">Problems 6.8, 6.9 and 6.10</h2>')
    for sc in content.problems:
        out.append(f'<h3 id="{escape(sc.key)}">{_text(sc.title)}</h3>')
        out.append(
            f"<p>{_text(sc.description)} Examples 6.5.1–6.5.3 repeated; the rigid model is "
            "drawn dashed for reference.</p>"
        )
        out.extend(_figure(s, sizes, wide=True) for s in by_section.get(sc.key, []))
        out.append(_final_table(sc))
    for text in content.skipped:
        out.append(f'<p class="bad">Not computed: {_text(text)}.</p>')

    out.append('<h2 id="differences">Differences to the printed chapter</h2>')
    out.append(
        "<p>The printed chapter has typographical errors; derivation is taken as the "
        "authority. The full list is kept in <code>docs/errata.md</code> in the "
        "repository; the points this page touches are:</p><ul>"
    )
    out.extend(f"<li><b>{_text(n.topic)}.</b> {_text(n.text)}</li>" for n in content.notes)
    out.append("</ul>")
    footer = "Generated by <code>drivetrain report</code>"
    if elapsed is not None:
        footer += f" in {elapsed:.1f} s"
    out.append(f"<footer>{footer}. rad/s internally; rpm, deg and Hz for display.</footer>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
