"""Result objects of :meth:`CompiledSystem.simulate_batch` and
:meth:`~CompiledSystem.simulate_events`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BatchResult", "EventRun", "STATUS_MESSAGES"]

#: Meaning of the per-variant status codes.
STATUS_MESSAGES = {
    0: "ok",
    1: "too many steps (max_steps reached)",
    2: "step size underflow",
    3: "state not finite",
    4: "iteration matrix singular (Rosenbrock method)",
    6: "more regime events than max_events (lash chatter?)",
}


@dataclass(frozen=True)
class BatchResult:
    """Results of many variants of one system on a common output grid.

    Attributes
    ----------
    t_out : numpy.ndarray, shape (nt,)
        Output times [s].
    status : numpy.ndarray of int, shape (nv,)
        0 for a variant that was integrated to the end; see ``STATUS_MESSAGES``.
    summary : dict of str to numpy.ndarray or None
        Per-variant figures of every monitored output, keyed
        ``"<output>.<figure>"`` with the figures of ``SUMMARY_FIELDS``; NaN for
        variants whose status is not 0 and for first-cycle figures that do not
        exist (no local maximum after ``t_from``).
    Y : numpy.ndarray or None, shape (nv, nt, nout)
        Outputs on the grid (``full=True``).
    X : numpy.ndarray or None, shape (nv, nt, nx)
        States on the grid (``full=True, return_states=True``).
    output_names : tuple of str
        Names of the last axis of `Y`.
    state_names : tuple of str
        Names of the last axis of `X`.
    n_steps : numpy.ndarray of int, shape (nv,)
        Accepted steps per variant.
    n_rhs : numpy.ndarray of int, shape (nv,)
        Right-hand-side evaluations per variant.
    stats : numpy.ndarray, shape (nv, NSTATS)
        The counters of each variant's run, with the time and segment of a failure
        (:mod:`drivetrain.compiled.layout`; :meth:`CompiledSystem.failure` reads them).
    """

    t_out: np.ndarray
    status: np.ndarray
    summary: dict[str, np.ndarray] | None
    Y: np.ndarray | None
    X: np.ndarray | None
    output_names: tuple[str, ...]
    state_names: tuple[str, ...]
    n_steps: np.ndarray
    n_rhs: np.ndarray
    stats: np.ndarray | None = None

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the variants with status 0."""
        return self.status == 0

    def to_dataframe(self):
        """Summary figures as a table, one row per variant.

        Returns
        -------
        pandas.DataFrame
            Columns ``status``, ``n_steps`` and every summary figure; without
            summary figures (``full=True``) only the first two.
        """
        import pandas as pd

        columns: dict[str, np.ndarray] = {"status": self.status, "n_steps": self.n_steps}
        if self.summary is not None:
            columns.update(self.summary)
        return pd.DataFrame(columns)

    def plot(self, output: str | None = None, max_variants: int = 50):
        """Plot the output traces (full results) or a histogram of a summary figure.

        Parameters
        ----------
        output : str, optional
            Output name (full results) or summary key; default the first one.
        max_variants : int
            Largest number of traces drawn.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots()
        if self.Y is not None:
            name = output if output is not None else self.output_names[0]
            j = self.output_names.index(name)
            for v in range(min(max_variants, self.Y.shape[0])):
                ax.plot(self.t_out, self.Y[v, :, j], lw=0.7)
            ax.set_xlabel("time [s]")
            ax.set_ylabel(name)
        elif self.summary:
            key = output if output is not None else next(iter(self.summary))
            values = self.summary[key]
            ax.hist(values[np.isfinite(values)], bins=50)
            ax.set_xlabel(key)
            ax.set_ylabel("variants")
        return fig


@dataclass(frozen=True)
class EventRun:
    """A run of one variant with regime events
    (:meth:`drivetrain.compiled.CompiledSystem.simulate_events`).

    Attributes
    ----------
    t_out : numpy.ndarray, shape (nt,)
        The output times reached [s]: all of them, or those up to a stop.
    X, Y : numpy.ndarray, shape (nt, nx) and (nt, nout)
        States and outputs there.
    record : numpy.ndarray, shape (n, 3)
        The events in order: time [s], row of the event table and the direction
        crossed.
    steps : int
        Accepted steps.
    stopped : bool
        True if an event that stops the run ended it (the last row of `record`).
    t_end : float
        Where the run ended [s]: the stop, else the last breakpoint.
    segment : int
        The segment it ended in.
    x_end : numpy.ndarray or None, shape (nx,)
        The state at the stop (None for a run to the end).
    """

    t_out: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    record: np.ndarray
    steps: int
    stopped: bool
    t_end: float
    segment: int
    x_end: np.ndarray | None
