"""A sweep's memory: estimated before any computing, and no larger than its figure grid."""

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from drivetrain.errors import MemoryLimitError
from drivetrain.memory import MEMORY_LIMIT_VARIABLE
from drivetrain.simulation import ThrottlePulse, TipIn, TipOut
from drivetrain.sweep import list_design, run_sweep
from drivetrain.sweep.kernel import SweepSettings

DESIGN = list_design({"clutch.stiffness": [300.0, 700.0]})


@pytest.mark.parametrize(
    "maneuver", [TipIn(), TipOut(t_step=1.0005), ThrottlePulse(t_step=0.3, duration=0.7)]
)
@pytest.mark.parametrize(("t_end", "dt"), [(5.0, 1e-3), (2.0, 7e-4), (3.3333, 1.1e-2)])
def test_figure_times_are_the_grid_from_the_event_to_the_last_bit(maneuver, t_end, dt):
    """Built without the whole grid, the figure times are still np.arange(n + 1) * dt
    (capped at t_end) from the last point at or before the event."""
    settings = SweepSettings(maneuver=maneuver, t_end=t_end, dt=dt)
    grid = np.arange(int(round(t_end / dt)) + 1) * dt
    grid[-1] = min(grid[-1], t_end)
    first = max(int(np.searchsorted(grid, maneuver.event_time, side="right")) - 1, 0)
    assert_array_equal(settings.figure_times(), grid[first:])
    assert_array_equal(settings.grid()[1], grid)


def test_a_fine_grid_is_refused_before_any_computing(monkeypatch):
    """Guards against dt = 1e-9 s allocating 4e9 figure points (32 GB) and dying with an
    allocation traceback."""
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "16GB")
    with pytest.raises(MemoryLimitError, match=r"4,000,000,001 points x 8 bytes\) needs about "
                                               r"32\.0 GB, more than the memory limit of 16\.0"):
        run_sweep(DESIGN, "clutch-driveshaft", dt=1e-9, progress=False)


def test_kept_histories_count_in_the_estimate(monkeypatch):
    """The figure grid of dt = 1e-5 (400,001 points, 3.2 MB) fits 100 MB; the full
    histories of both variants, 500,001 samples of every state and output (some 20
    signals, held twice), do not."""
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "100MB")
    settings = SweepSettings(dt=1e-5)
    nbytes, what = settings.memory_estimate(0, 20)
    assert nbytes == 8 * 400_001 and "400,001 points" in what
    with pytest.raises(MemoryLimitError, match="2 time histories"):
        run_sweep(DESIGN, "clutch-driveshaft", dt=1e-5, keep_histories=2, progress=False)
    nbytes, _ = settings.memory_estimate(2, 20)
    assert nbytes > 8 * 500_001 * 2 * 20 * 2
