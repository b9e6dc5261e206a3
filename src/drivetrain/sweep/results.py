"""The result of a parameter sweep: one row per variant, parameters and outputs."""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drivetrain.errors import FileFormatError, ParameterError
from drivetrain.io import atomic_output
from drivetrain.signals import Signal
from drivetrain.sweep.designs import Design, variable_info

__all__ = ["SweepResult", "PARQUET_METADATA_KEY"]

#: Key of the sweep description (JSON) in the Parquet file's schema metadata.
PARQUET_METADATA_KEY = b"drivetrain.sweep"


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Per-variant modes and response figures of a sweep.

    Attributes
    ----------
    design : Design
        The variants (parameter values in SI units).
    outputs : dict of str to numpy.ndarray
        Per-variant figures in SI units, in column order: ``shuffle_frequency`` [Hz]
        and ``shuffle_damping_ratio`` [-] (the oscillatory mode of lowest natural
        frequency), ``mode2_...`` for higher oscillatory modes (NaN where a variant
        has fewer), then the response figures (``peak_acceleration`` [m/s^2],
        ``peak_time`` [s], ``min_acceleration``, ``final_acceleration``,
        ``first_cycle_p2p`` [m/s^2], ``final_vehicle_speed`` [m/s],
        ``peak_clutch_twist`` and ``peak_driveshaft_twist`` [rad] where the model
        has those compliances).  Response figures are NaN for failed variants.
    signals : dict of str to Signal
        What each output is; the table, the files and the plots show its display
        unit (a twist in degrees, :mod:`drivetrain.signals`).
    status : numpy.ndarray of int
        0 where the integration reached the end (see
        ``drivetrain.compiled.STATUS_MESSAGES``).
    n_steps : numpy.ndarray of int
        Accepted integrator steps per variant.
    histories : dict of int to TimeResult
        Full time histories of the variants that were asked for (``keep_histories``).
    info : dict
        Model, vehicle, gear, manoeuvre, grid, tolerances, design, elapsed time.
    """

    design: Design
    outputs: dict[str, np.ndarray]
    signals: dict[str, Signal]
    status: np.ndarray
    n_steps: np.ndarray
    histories: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        missing = [n for n in self.outputs if n not in self.signals]
        if missing:
            raise ParameterError(
                f"sweep outputs {', '.join(missing)} have no Signal (unit and meaning)"
            )

    def __len__(self) -> int:
        return self.design.n_variants

    @property
    def units(self) -> dict[str, str]:
        """SI unit of each output (of :attr:`outputs`)."""
        return {n: self.signals[n].unit for n in self.outputs}

    @property
    def n_variants(self) -> int:
        """Number of variants."""
        return self.design.n_variants

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the variants integrated to the end."""
        return self.status == 0

    @property
    def n_failed(self) -> int:
        """Number of variants whose integration failed."""
        return int(np.sum(self.status != 0))

    @property
    def parameters(self) -> dict[str, np.ndarray]:
        """``{dotted name: values}`` of the varied parameters."""
        return self.design.to_dict()

    def column(self, name: str) -> np.ndarray:
        """Values of a varied parameter (dotted name) or an output, one per variant [SI]."""
        if name in self.outputs:
            return self.outputs[name]
        if name in self.design.names:
            return self.design.column(name)
        raise ParameterError(
            f"no parameter or output {name!r}; varied: {', '.join(self.design.names)}; "
            f"outputs: {', '.join(self.outputs)}"
        )

    def label(self, name: str) -> str:
        """``"name [unit]"`` of a varied parameter (SI) or an output (display unit).

        The heading of its column in the table and the files, and its axis label.
        """
        if name in self.outputs:
            return self.signals[name].heading
        return f"{name} [{variable_info(name).unit}]"

    def display(self, name: str) -> tuple[str, np.ndarray]:
        """(:meth:`label`, values in that unit) of a varied parameter or an output."""
        values = self.column(name)
        if name in self.outputs:
            values = self.signals[name].to_display(values)
        return self.label(name), values

    def history(self, index: int):
        """The full :class:`drivetrain.simulation.TimeResult` of a kept variant."""
        try:
            return self.histories[int(index)]
        except KeyError:
            kept = ", ".join(map(str, sorted(self.histories))) or "none"
            raise ParameterError(
                f"variant {index} has no time history (kept: {kept}); ask for it with "
                "keep_histories"
            ) from None

    def to_dataframe(self):
        """One row per variant: parameters, outputs and status.

        Returns
        -------
        pandas.DataFrame
            Columns ``"<dotted name> [<unit>]"`` for the parameters (SI units),
            ``"<output> [<unit>]"`` for the outputs in their display units (the
            twists in degrees: ``peak_clutch_twist [deg]``), then ``status`` and
            ``n_steps``; the index is the variant number.
        """
        import pandas as pd

        df = pd.DataFrame(self.columns())
        df.index.name = "variant"
        return df

    def columns(self) -> dict[str, np.ndarray]:
        """The table as ``{column: values}`` (the columns of :meth:`to_dataframe`)."""
        data = dict(self.display(n) for n in self.design.names)
        data.update(self.display(n) for n in self.outputs)
        data["status"] = self.status
        data["n_steps"] = self.n_steps
        return data

    def to_parquet(self, path: str | Path) -> None:
        """Write the table to a Parquet file, atomically (pyarrow).

        Columns: ``variant`` (the variant number), then those of
        :meth:`to_dataframe`.  The sweep description (:attr:`info`) is stored as JSON
        in the schema metadata under :data:`PARQUET_METADATA_KEY`.

        Notes
        -----
        The table goes straight from the numpy buffers to pyarrow: ``pyarrow.array``
        would import pandas (to check for pandas types), most of a second of a sweep
        process's start.
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = _output_path(path)
        meta = {PARQUET_METADATA_KEY: json.dumps(self.info, default=str).encode("utf-8")}
        data = self._table()
        table = pa.Table.from_arrays([_arrow(v) for v in data.values()], names=list(data),
                                     metadata=meta)
        with atomic_output(path) as fh:
            pq.write_table(table, fh)

    def to_csv(self, path: str | Path) -> None:
        """Write the table to a CSV file, atomically.

        The columns are those of :meth:`to_parquet`, under the same header names;
        numbers are written with as many digits as read back to the same value, and
        the figures of failed variants (NaN) as empty fields.  The sweep description
        (:attr:`info`) has no place in a CSV file: write Parquet to keep it.
        """
        path = _output_path(path)
        data = self._table()
        columns = [[_csv_field(x) for x in v.tolist()] for v in data.values()]
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(list(data))
        writer.writerows(zip(*columns, strict=True))
        with atomic_output(path) as fh:
            fh.write(buffer.getvalue().encode("utf-8"))

    def _table(self) -> dict[str, np.ndarray]:
        """The columns of the written table: ``variant``, then :meth:`columns`."""
        data = {"variant": np.arange(self.n_variants, dtype=np.int64)}
        data.update(self.columns())
        return data

    def history_metrics(self, **options):
        """Driveability metrics of the kept time histories (:mod:`drivetrain.metrics`).

        Parameters
        ----------
        **options
            Options of :func:`drivetrain.metrics.batch_driveability_metrics`; the
            ``trend`` is by default each variant's rigid-body response
            (:attr:`drivetrain.simulation.TimeResult.rigid_body_acceleration`).

        Returns
        -------
        pandas.DataFrame
            One row per kept variant (index ``variant``), columns as
            :meth:`drivetrain.metrics.DriveabilityMetrics.to_dataframe` names them.
        """
        import pandas as pd

        from drivetrain.metrics import DriveabilityMetrics, batch_driveability_metrics

        kept = sorted(self.histories)
        if not kept:
            raise ParameterError("no time histories were kept; run the sweep with keep_histories")
        first = self.histories[kept[0]]
        acc = np.stack([self.histories[i].outputs["vehicle_acceleration"] for i in kept])
        trends = [self.histories[i].rigid_body_acceleration for i in kept]
        if "trend" not in options and all(r is not None for r in trends):
            options["trend"] = np.stack(trends)
        values = batch_driveability_metrics(first.time, acc, first.event_time, **options)
        names = DriveabilityMetrics.column_names()
        df = pd.DataFrame({names.get(k, k): v for k, v in values.items()},
                          index=pd.Index(kept, name="variant"))
        return df

    def sensitivities(self, outputs=None):
        """Normalised sensitivities of outputs to the varied parameters.

        A least-squares plane ``y = b0 + sum_j b_j x_j`` is fitted to the variants
        that succeeded; the sensitivity is the elasticity at the mean,
        ``b_j * mean(x_j) / mean(y)``: the relative change of `y` per relative
        change of ``x_j``.

        Parameters
        ----------
        outputs : sequence of str, optional
            Default the shuffle frequency, its damping ratio and the peak acceleration.

        Returns
        -------
        pandas.DataFrame
            One row per output, one column per varied parameter.
        """
        import pandas as pd

        outputs = list(outputs or _default_outputs(self))
        X = self.design.values
        rows = {}
        for name in outputs:
            y = self.column(name)
            use = np.isfinite(y) & self.ok
            if use.sum() <= X.shape[1]:
                rows[name] = np.full(X.shape[1], np.nan)
                continue
            M = np.column_stack([np.ones(use.sum()), X[use]])
            coef = np.linalg.lstsq(M, y[use], rcond=None)[0]
            ybar = np.mean(y[use])
            with np.errstate(divide="ignore", invalid="ignore"):
                rows[name] = coef[1:] * np.mean(X[use], axis=0) / ybar
        return pd.DataFrame(rows, index=list(self.design.names)).T

    def plot(self, outputs=None):
        """Sensitivity plot: each output against each varied parameter.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from drivetrain.sweep.plots import plot_sensitivity

        return plot_sensitivity(self, outputs)

    def plot_heatmap(self, x: str | None = None, y: str | None = None,
                     output: str = "peak_acceleration"):
        """Heat map of an output over two varied parameters (default the first two).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from drivetrain.sweep.plots import plot_heatmap

        return plot_heatmap(self, x, y, output)


def _arrow(values: np.ndarray):
    """A pyarrow array on the buffer of a 1-D numeric numpy array (NaN stays NaN)."""
    import pyarrow as pa

    v = np.ascontiguousarray(values)
    if v.dtype == np.float64 or v.dtype == np.int64:
        return pa.Array.from_buffers(pa.from_numpy_dtype(v.dtype), len(v), [None, pa.py_buffer(v)])
    return pa.array(v)


def _output_path(path: str | Path) -> Path:
    """``path`` as a Path, if its folder exists."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise FileFormatError(f"{path}: folder {str(folder)!r} does not exist")
    return path


def _csv_field(value: float | int) -> str:
    """A CSV field: the shortest text that reads back to ``value``; NaN as empty."""
    if isinstance(value, float) and value != value:
        return ""
    return repr(value)


def _default_outputs(result: SweepResult) -> list[str]:
    return [
        n
        for n in ("shuffle_frequency", "shuffle_damping_ratio", "peak_acceleration")
        if n in result.outputs
    ]
