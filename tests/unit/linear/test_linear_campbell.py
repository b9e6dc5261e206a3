"""Tests of drivetrain.linear.campbell (module orders): order-line crossings and mode tracking."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure
from numpy.testing import assert_allclose

from drivetrain.errors import ParameterError
from drivetrain.linear import StateSpace, campbell


def oscillator(frequency_hz: float, zeta: float) -> np.ndarray:
    """2x2 real block with eigenvalues wn (-zeta +- j sqrt(1 - zeta^2)), wn = 2 pi f."""
    wn = 2.0 * np.pi * frequency_hz
    sigma, wd = -zeta * wn, wn * np.sqrt(1.0 - zeta**2)
    return np.array([[sigma, wd], [-wd, sigma]])


def block_system(*blocks: np.ndarray) -> StateSpace:
    n = sum(b.shape[0] for b in blocks)
    A = np.zeros((n, n))
    i = 0
    for b in blocks:
        A[i : i + b.shape[0], i : i + b.shape[0]] = b
        i += b.shape[0]
    return StateSpace(A, np.zeros((n, 1)), np.zeros((1, n)))


def test_constant_frequency_mode_crosses_at_60_f_over_order() -> None:
    f = 12.5  # Hz
    speeds = np.arange(0.0, 6001.0, 50.0)
    result = campbell(lambda rpm: block_system(oscillator(f, 0.05)), speeds, orders=(0.5, 1, 2, 4))
    assert result.n_modes == 1
    assert_allclose(result.natural_frequency_hz[:, 0], f, rtol=1e-12)
    found = {c.order: c for c in result.crossings}
    assert sorted(found) == [0.5, 1.0, 2.0, 4.0]
    for order, crossing in found.items():
        assert_allclose(crossing.speed_rpm, 60.0 * f / order, rtol=1e-12)  # 1500 .. 187.5 rpm
    assert all(c.mode == 0 for c in result.crossings)
    assert_allclose([c.frequency_hz for c in result.crossings], f, rtol=1e-12)


def test_crossings_outside_range_are_not_reported() -> None:
    f = 100.0  # order 0.5 would need 12000 rpm
    result = campbell(
        lambda rpm: oscillator(f, 0.1), np.linspace(500.0, 6000.0, 12), orders=(0.5, 1.5)
    )
    assert [c.order for c in result.crossings] == [1.5]
    assert_allclose(result.crossings[0].speed_rpm, 60.0 * f / 1.5, rtol=1e-12)


def test_speed_dependent_mode_crossing_is_exact_for_linear_frequency() -> None:
    a, b = 8.0, 0.004  # f(N) = a + b N [Hz]
    speeds = np.linspace(200.0, 6000.0, 30)  # crossings near 632 rpm (order 1), 273 (order 2)
    result = campbell(lambda rpm: oscillator(a + b * rpm, 0.08), speeds, orders=(1.0, 2.0))
    assert_allclose(result.natural_frequency_hz[:, 0], a + b * speeds, rtol=1e-12)
    for crossing in result.crossings:
        # a + b N = order N / 60  ->  N = a / (order/60 - b)
        assert_allclose(crossing.speed_rpm, a / (crossing.order / 60.0 - b), rtol=1e-10)
    assert len(result.crossings) == 2


def test_tracking_follows_modes_through_a_frequency_crossing() -> None:
    """Guards against sorting modes by frequency, which swaps them where they cross."""
    speeds = np.linspace(1000.0, 5000.0, 81)
    fixed, zeta_fixed = 10.0, 0.02
    rising = lambda rpm: 5.0 + 10.0 * (rpm - 1000.0) / 4000.0  # noqa: E731 - 5 -> 15 Hz
    result = campbell(
        lambda rpm: block_system(oscillator(fixed, zeta_fixed), oscillator(rising(rpm), 0.2)),
        speeds,
        orders=(1.0,),
    )
    assert result.n_modes == 2
    frequencies = result.natural_frequency_hz
    constant = np.argmin(np.ptp(frequencies, axis=0))
    assert_allclose(frequencies[:, constant], fixed, rtol=1e-12)
    assert_allclose(result.damping_ratio[:, constant], zeta_fixed, rtol=1e-9)
    assert_allclose(frequencies[:, 1 - constant], rising(speeds), rtol=1e-12)


def test_mode_that_becomes_overdamped_is_nan_beyond_critical_damping() -> None:
    m, k = 1.0, 400.0  # wn = 20 rad/s; critical damping c = 40 N s/m
    c_of_speed = lambda rpm: 40.0 * rpm / 3000.0  # noqa: E731 - critical at 3000 rpm
    speeds = np.linspace(500.0, 5000.0, 10)

    def model(rpm: float) -> StateSpace:
        return StateSpace(
            [[0.0, 1.0], [-k / m, -c_of_speed(rpm) / m]], [[0.0], [1.0]], [[1.0, 0.0]]
        )

    result = campbell(model, speeds, orders=(1.0,))
    underdamped = speeds < 3000.0
    assert result.n_modes == 1
    assert_allclose(result.natural_frequency_hz[underdamped, 0], 20.0 / (2 * np.pi), rtol=1e-12)
    assert np.all(np.isnan(result.natural_frequency_hz[~underdamped, 0]))
    zeta = c_of_speed(speeds[underdamped]) / (2 * np.sqrt(k * m))
    assert_allclose(result.damping_ratio[underdamped, 0], zeta, rtol=1e-9)
    df = result.to_dataframe()
    assert len(df) == int(np.sum(underdamped))
    assert_allclose(df["speed_rpm"], speeds[underdamped])


def test_tables_and_plot() -> None:
    f = 20.0
    result = campbell(lambda rpm: oscillator(f, 0.1), np.linspace(0.0, 3000.0, 31))
    table = result.crossings_dataframe()
    assert list(table.columns) == ["mode", "order", "speed_rpm", "frequency_hz"]
    assert_allclose(table["speed_rpm"], [60.0 * f / o for o in table["order"]], rtol=1e-12)
    assert_allclose(result.order_frequency_hz(2.0), 2.0 * result.speeds_rpm / 60.0)
    fig = result.plot()
    assert isinstance(fig, Figure)
    mode_line = fig.axes[0].get_lines()[0]
    assert_allclose(mode_line.get_ydata(), f, rtol=1e-12)


def test_bad_arguments() -> None:
    with pytest.raises(ParameterError, match="orders"):
        campbell(lambda rpm: oscillator(1.0, 0.1), [0.0, 100.0], orders=(0.0,))
    with pytest.raises(ParameterError, match="speeds_rpm must be strictly increasing"):
        campbell(lambda rpm: oscillator(1.0, 0.1), [100.0, 0.0])
    with pytest.raises(ParameterError, match="callable"):
        campbell(None, [0.0, 100.0])  # type: ignore[arg-type]
