"""Plots of sweep results: sensitivity to each varied parameter and two-parameter heat maps."""

from __future__ import annotations

import numpy as np

from drivetrain.errors import ParameterError

__all__ = ["plot_heatmap", "plot_sensitivity", "main_effect"]

_TITLES = {
    "shuffle_frequency": "Shuffle frequency",
    "shuffle_damping_ratio": "Shuffle damping ratio",
    "peak_acceleration": "Peak acceleration",
}


def main_effect(x: np.ndarray, y: np.ndarray, bins: int = 12):
    """Mean of `y` at each value of `x` (few distinct values) or in quantile bins of `x`.

    Returns
    -------
    xm, ym : numpy.ndarray
        Sorted x positions and the mean of the finite y there.
    """
    use = np.isfinite(x) & np.isfinite(y)
    x, y = x[use], y[use]
    if x.size == 0:
        return np.empty(0), np.empty(0)
    levels = np.unique(x)
    if levels.size <= max(bins, 25):
        idx = np.searchsorted(levels, x)
        counts = np.bincount(idx, minlength=levels.size)
        sums = np.bincount(idx, weights=y, minlength=levels.size)
        return levels, sums / counts
    edges = np.quantile(x, np.linspace(0.0, 1.0, bins + 1))
    idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, bins - 1)
    counts = np.bincount(idx, minlength=bins)
    keep = counts > 0
    xs = np.bincount(idx, weights=x, minlength=bins)[keep] / counts[keep]
    ys = np.bincount(idx, weights=y, minlength=bins)[keep] / counts[keep]
    return xs, ys


def plot_sensitivity(result, outputs=None):
    """Each output against each varied parameter, with the mean trend.

    Parameters
    ----------
    result : SweepResult
    outputs : sequence of str, optional
        Rows of the figure; default the shuffle frequency, its damping ratio and
        the peak acceleration.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per (output, parameter): every variant as a dot, and the mean over
        the other parameters at each value (grid) or in quantile bins (random
        designs) as a line.
    """
    import matplotlib.pyplot as plt

    from drivetrain.sweep.results import _default_outputs

    outputs = list(outputs or _default_outputs(result))
    for name in outputs:
        result.column(name)  # ParameterError for an unknown name
    names = result.design.names
    fig, axes = plt.subplots(
        len(outputs),
        len(names),
        figsize=(3.2 * len(names) + 0.6, 2.4 * len(outputs) + 0.6),
        squeeze=False,
        sharex="col",
    )
    ok = result.ok
    for j, pname in enumerate(names):
        x = result.column(pname)
        for i, oname in enumerate(outputs):
            ax = axes[i, j]
            y = np.where(ok, result.display(oname)[1], np.nan)
            ax.plot(x, y, ".", ms=2.5, alpha=0.35, color="C0")
            xm, ym = main_effect(x, y)
            ax.plot(xm, ym, "-", lw=1.6, color="C3")
            ax.grid(True, alpha=0.4)
            if j == 0:
                ax.set_ylabel(result.label(oname), fontsize=8)
            if i == len(outputs) - 1:
                ax.set_xlabel(result.label(pname), fontsize=8)
            ax.tick_params(labelsize=7)
    title = result.info.get("model", "")
    maneuver = result.info.get("maneuver", "")
    fig.suptitle(f"Sensitivity: {title} {maneuver}, {result.n_variants} variants", fontsize=10)
    fig.tight_layout()
    return fig


def plot_heatmap(result, x: str | None = None, y: str | None = None,
                 output: str = "peak_acceleration"):
    """Heat map of an output over two varied parameters.

    Parameters
    ----------
    result : SweepResult
    x, y : str, optional
        Dotted names of two varied parameters; default the first two of the design.
    output : str
        Output shown in colour (default the peak acceleration).

    Returns
    -------
    matplotlib.figure.Figure
        A grid design gives cells at the grid values (the mean over any other varied
        parameters); a random design gives filled contours of the scattered variants.

    Raises
    ------
    ParameterError
        If fewer than two parameters are varied or a name is not in the result.
    """
    import matplotlib.pyplot as plt

    names = result.design.names
    if x is None or y is None:
        if len(names) < 2:
            raise ParameterError(
                f"a heat map needs two varied parameters; this sweep varies {names[0]} only"
            )
        x = x or next(n for n in names if n != y)
        y = y or next(n for n in names if n != x)
    for n in (x, y):
        if n not in names:
            raise ParameterError(f"{n} is not varied in this sweep; varied: {', '.join(names)}")
    if x == y:
        raise ParameterError(f"a heat map needs two different parameters; got {x} twice")
    xv, yv = result.column(x), result.column(y)
    zv = np.where(result.ok, result.display(output)[1], np.nan)
    fig, ax = plt.subplots(figsize=(6.0, 4.6))
    xl, yl = np.unique(xv), np.unique(yv)
    if xl.size * yl.size <= xv.size and xl.size > 1 and yl.size > 1:
        ix, iy = np.searchsorted(xl, xv), np.searchsorted(yl, yv)
        Z = np.full((yl.size, xl.size), np.nan)
        use = np.isfinite(zv)
        sums = np.zeros_like(Z)
        counts = np.zeros_like(Z)
        np.add.at(sums, (iy[use], ix[use]), zv[use])
        np.add.at(counts, (iy[use], ix[use]), 1.0)
        with np.errstate(invalid="ignore"):
            Z = np.where(counts > 0, sums / np.where(counts > 0, counts, 1.0), np.nan)
        mesh = ax.pcolormesh(_edges(xl), _edges(yl), Z, shading="flat", cmap="viridis")
    else:
        use = np.isfinite(zv)
        try:
            mesh = ax.tricontourf(xv[use], yv[use], zv[use], levels=14, cmap="viridis")
        except (ValueError, RuntimeError):  # too few or collinear points
            mesh = ax.scatter(xv[use], yv[use], c=zv[use], s=18, cmap="viridis")
        ax.plot(xv, yv, "k.", ms=1.5, alpha=0.4)
    fig.colorbar(mesh, ax=ax, label=result.label(output))
    ax.set_xlabel(result.label(x))
    ax.set_ylabel(result.label(y))
    ax.set_title(f"{result.info.get('model', '')}: {output}", fontsize=10)
    fig.tight_layout()
    return fig


def _edges(levels: np.ndarray) -> np.ndarray:
    """Cell edges halfway between sorted levels, extended by half a cell at the ends."""
    mid = 0.5 * (levels[1:] + levels[:-1])
    return np.concatenate([[levels[0] - (mid[0] - levels[0])], mid,
                           [levels[-1] + (levels[-1] - mid[-1])]])
