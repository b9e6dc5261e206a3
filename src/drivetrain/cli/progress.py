"""Progress of a long time simulation on stderr: the simulated time reached.

Nothing is shown for the first few seconds, so quick runs stay silent. On a
terminal one line is rewritten in place (and cleared at the end); otherwise a
plain line is written every half minute, so a log shows the run is alive.
"""

from __future__ import annotations

import sys
import time

__all__ = ["SimulationProgress"]


class SimulationProgress:
    """Callable for ``simulate(progress=...)``: report ``t`` of ``t_end`` on stderr.

    Parameters
    ----------
    label : str
        Start of the line, e.g. ``"drivetrain simulate"``.
    t_end : float
        End time of the run [s].
    delay : float
        Wall time [s] before the first report.
    stream : file, optional
        Default ``sys.stderr``.
    """

    def __init__(self, label: str, t_end: float, delay: float = 3.0, stream=None):
        self.label = label
        self.t_end = float(t_end)
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.live = bool(isatty and isatty())
        self.start = time.monotonic()
        self.next_report = self.start + delay
        self.shown = False

    def __call__(self, t: float) -> None:
        now = time.monotonic()
        if now < self.next_report:
            return
        self.next_report = now + (0.25 if self.live else 30.0)
        share = 100.0 * t / self.t_end if self.t_end > 0 else 100.0
        text = (
            f"{self.label}: t = {t:.4g} s of {self.t_end:g} s ({share:.0f} %), "
            f"{now - self.start:.0f} s"
        )
        if self.live:
            self.stream.write("\r" + text + "\033[K")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        """Clear the live line (if one was shown)."""
        if self.live and self.shown:
            self.stream.write("\r\033[K")
            self.stream.flush()
