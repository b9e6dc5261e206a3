"""Tests of drivetrain.linear.frequency_response against closed forms and python-control."""

from __future__ import annotations

import control
import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure
from numpy.testing import assert_allclose, assert_array_equal

from drivetrain.errors import ParameterError, SimulationError
from drivetrain.linear import (
    MODAL_CONDITION_LIMIT,
    ResponseMethod,
    StateSpace,
    default_frequency_grid,
    frequency_response,
)

M, K, C = 2.0, 800.0, 8.0


def mass_spring_damper() -> StateSpace:
    """States (x, v), input force F; outputs position x and velocity v."""
    return StateSpace(
        A=[[0.0, 1.0], [-K / M, -C / M]],
        B=[[0.0], [1.0 / M]],
        C=[[1.0, 0.0], [0.0, 1.0]],
        state_names=("x", "v"),
        input_names=("F",),
        output_names=("x", "v"),
        input_units=("N",),
        output_units=("m", "m/s"),
    )


def receptance(omega: np.ndarray) -> np.ndarray:
    """X/F = 1 / (k - m w^2 + j c w)."""
    return 1.0 / (K - M * omega**2 + 1j * C * omega)


def random_stable_system(seed: int, n: int = 6, m: int = 3, r: int = 2) -> StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)
    return StateSpace(A, rng.normal(size=(n, m)), rng.normal(size=(r, n)), rng.normal(size=(r, m)))


@pytest.mark.parametrize("method", ["auto", "modal", "solve"])
def test_mass_spring_damper_closed_form(method: str) -> None:
    omega = np.linspace(0.0, 100.0, 401)
    result = frequency_response(mass_spring_damper(), omega, method=method)
    H = receptance(omega)
    assert result.response.shape == (401, 2, 1)
    assert_allclose(result.pair("x", "F"), H, rtol=1e-10)
    assert_allclose(result.pair("v", 0), 1j * omega * H, rtol=1e-10, atol=1e-14)
    assert_allclose(result.magnitude_db[:, 0, 0], 20 * np.log10(np.abs(H)), rtol=1e-10)
    # Phase of 1/(k - m w^2 + j c w) runs continuously from 0 to -180 deg.
    expected_phase = -np.degrees(np.arctan2(C * omega, K - M * omega**2))
    assert_allclose(result.phase_deg[:, 0, 0], expected_phase, atol=1e-8)


def test_auto_uses_modal_path_for_well_conditioned_system() -> None:
    result = frequency_response(mass_spring_damper(), [1.0, 10.0])
    assert result.method is ResponseMethod.MODAL
    assert 1.0 <= result.condition < MODAL_CONDITION_LIMIT


def test_hz_argument_is_omega_over_two_pi() -> None:
    hz = np.array([0.5, 1.0, 3.0, 7.5])
    by_hz = frequency_response(mass_spring_damper(), hz=hz)
    assert_allclose(by_hz.omega, 2 * np.pi * hz, rtol=1e-15)
    assert_allclose(by_hz.frequency_hz, hz, rtol=1e-15)
    assert_allclose(by_hz.pair("x", "F"), receptance(2 * np.pi * hz), rtol=1e-10)


def test_phase_unwraps_past_minus_180() -> None:
    # Three equal first-order lags: phase -3 atan(w), reaching -270 deg.
    A = np.array([[-1.0, 0.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, -1.0]])
    ss = StateSpace(A, [[1.0], [0.0], [0.0]], [[0.0, 0.0, 1.0]])
    omega = np.logspace(-2, 3, 300)
    for method in ("solve", "auto"):
        result = frequency_response(ss, omega, method=method)
        assert_allclose(result.phase_deg[:, 0, 0], -3 * np.degrees(np.arctan(omega)), atol=1e-8)
        assert_allclose(result.pair(0, 0), 1.0 / (1j * omega + 1.0) ** 3, rtol=1e-9)


def test_modal_and_solve_paths_agree_mimo_with_feedthrough() -> None:
    for seed in range(5):
        ss = random_stable_system(seed)
        omega = np.logspace(-2, 2, 200)
        modal = frequency_response(ss, omega, method=ResponseMethod.MODAL)
        solved = frequency_response(ss, omega, method="solve")
        assert modal.method is ResponseMethod.MODAL and solved.method is ResponseMethod.SOLVE
        assert_allclose(modal.response, solved.response, rtol=1e-9, atol=1e-12)
        # Independent check of one point: explicit inverse.
        k = 57
        explicit = ss.C @ np.linalg.inv(1j * omega[k] * np.eye(6) - ss.A) @ ss.B + ss.D
        assert_allclose(solved.response[k], explicit, rtol=1e-10)


def test_defective_matrix_uses_solve_path() -> None:
    # Jordan block: one eigenvector only, V singular. X/U = 1 / (s + 1)^2.
    ss = StateSpace([[-1.0, 1.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 0.0]])
    omega = np.linspace(0.0, 20.0, 81)
    result = frequency_response(ss, omega)
    assert result.method is ResponseMethod.SOLVE
    assert not result.condition < MODAL_CONDITION_LIMIT
    assert_allclose(result.pair(0, 0), 1.0 / (1j * omega + 1.0) ** 2, rtol=1e-12)


def test_nearly_defective_matrix_uses_solve_path() -> None:
    eps = 1e-10
    ss = StateSpace([[-1.0, 1.0], [0.0, -1.0 - eps]], [[0.0], [1.0]], [[1.0, 0.0]])
    omega = np.linspace(0.0, 20.0, 81)
    result = frequency_response(ss, omega)
    assert result.method is ResponseMethod.SOLVE
    assert result.condition > MODAL_CONDITION_LIMIT
    s = 1j * omega
    assert_allclose(result.pair(0, 0), 1.0 / ((s + 1.0) * (s + 1.0 + eps)), rtol=1e-9)


@pytest.mark.parametrize("method", ["auto", "solve"])
def test_singular_frequency_raises(method: str) -> None:
    integrator = StateSpace([[0.0]], [[1.0]], [[1.0]])
    with pytest.raises(SimulationError, match="w = 0 rad/s"):
        frequency_response(integrator, [0.0, 1.0], method=method)
    assert_allclose(
        frequency_response(integrator, [0.5, 2.0], method=method).pair(0, 0), [-2j, -0.5j]
    )


def test_agrees_with_python_control() -> None:
    ss = random_stable_system(11, n=5, m=2, r=3)
    omega = np.logspace(-1, 2, 150)
    ours = frequency_response(ss, omega)
    reference = control.frequency_response(ss.to_control(), omega)
    magnitude = np.asarray(reference.magnitude)  # (outputs, inputs, omega)
    assert_allclose(np.moveaxis(ours.magnitude, 0, -1), magnitude, rtol=1e-9)
    siso = ss.select(inputs=1, outputs=2)
    siso_reference = control.frequency_response(siso.to_control(), omega)
    mag, phase = np.asarray(siso_reference.magnitude), np.asarray(siso_reference.phase)
    single = frequency_response(siso, omega)
    assert_allclose(single.magnitude[:, 0, 0], mag, rtol=1e-9)
    wrapped = np.angle(np.exp(1j * (np.radians(single.phase_deg[:, 0, 0]) - phase)))
    assert_allclose(wrapped, 0.0, atol=1e-9)


def test_default_grid_spans_a_decade_around_the_modes() -> None:
    # wn = sqrt(800/2) = 20 rad/s = 3.18 Hz -> 0.318 .. 31.8 Hz -> whole decades 0.1 .. 100 Hz
    grid = default_frequency_grid(mass_spring_damper())
    assert_allclose(grid, 2 * np.pi * np.logspace(-1, 2, 1000), rtol=1e-14)
    result = frequency_response(mass_spring_damper())
    assert_allclose(result.omega, grid, rtol=0)
    free = StateSpace([[0.0]], [[1.0]], [[1.0]])
    assert_allclose(default_frequency_grid(free, 5), 2 * np.pi * np.logspace(-2, 2, 5))


def test_invalid_grids_and_methods() -> None:
    ss = mass_spring_damper()
    with pytest.raises(ParameterError, match="not both"):
        frequency_response(ss, [1.0], hz=[1.0])
    with pytest.raises(ParameterError, match="strictly increasing"):
        frequency_response(ss, [2.0, 1.0])
    with pytest.raises(ParameterError, match=">= 0"):
        frequency_response(ss, hz=[-1.0, 1.0])
    with pytest.raises(ParameterError, match="method must be one of"):
        frequency_response(ss, [1.0], method="fast")
    with pytest.raises(ParameterError, match="StateSpace"):
        frequency_response(np.eye(2), [1.0])


def test_wide_and_long_dataframes() -> None:
    omega = np.array([1.0, 10.0, 30.0])
    result = frequency_response(mass_spring_damper(), omega)
    wide = result.to_dataframe()
    assert list(wide.columns) == [
        "frequency_hz",
        "omega_rad_s",
        "x/F magnitude_db re 1 m/N",
        "x/F phase_deg",
        "v/F magnitude_db re 1 (m/s)/N",
        "v/F phase_deg",
    ]
    assert_allclose(wide["frequency_hz"], omega / (2 * np.pi))
    assert_allclose(wide["v/F magnitude_db re 1 (m/s)/N"],
                    20 * np.log10(omega * np.abs(receptance(omega))))
    long = result.to_dataframe(long=True)
    assert len(long) == 3 * 2
    row = long[(long["output"] == "v") & (long["omega_rad_s"] == 10.0)].iloc[0]
    assert_allclose(row["real"] + 1j * row["imag"], 10j * receptance(np.array([10.0]))[0])
    assert row["input"] == "F" and row["reference_unit"] == "(m/s)/N"


def test_csv_is_written_atomically_and_reads_back(tmp_path) -> None:
    omega = np.logspace(0, 2, 50)
    result = frequency_response(mass_spring_damper(), omega)
    target = tmp_path / "bode.csv"
    target.write_text("old contents")
    written = result.to_csv(target)
    assert written == target
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bode.csv"]  # no temp file left
    back = pd.read_csv(target)
    assert_allclose(back["x/F magnitude_db re 1 m/N"], 20 * np.log10(np.abs(receptance(omega))),
                    rtol=1e-9)
    long_path = result.to_csv(tmp_path / "long.csv", long=True)
    assert len(pd.read_csv(long_path)) == 100


def test_csv_failure_leaves_no_partial_file(tmp_path) -> None:
    result = frequency_response(mass_spring_damper(), [1.0, 2.0])
    with pytest.raises(OSError):
        result.to_csv(tmp_path / "missing-dir" / "bode.csv")
    assert list(tmp_path.iterdir()) == []


def test_bode_plot() -> None:
    omega = np.logspace(-1, 3, 100)
    result = frequency_response(mass_spring_damper(), omega)
    fig = result.plot()
    assert isinstance(fig, Figure)
    ax_mag, ax_phase = fig.axes
    assert ax_mag.get_xscale() == "log" and ax_phase.get_xscale() == "log"
    assert len(ax_mag.get_lines()) == 2
    line = ax_mag.get_lines()[0]
    assert_allclose(line.get_xdata(), omega / (2 * np.pi))
    assert_allclose(line.get_ydata(), 20 * np.log10(np.abs(receptance(omega))), rtol=1e-10)
    only_v = result.plot(outputs="v")
    assert_array_equal(len(only_v.axes[0].get_lines()), 1)


def test_result_is_read_only_and_caller_array_untouched() -> None:
    """Guards against freezing the caller's own frequency array along with the result."""
    omega = np.array([1.0, 10.0, 30.0])
    result = frequency_response(mass_spring_damper(), omega)
    omega[0] = 2.0
    assert omega.flags.writeable
    assert result.omega[0] == 1.0
    with pytest.raises(ValueError):
        result.response[0, 0, 0] = 0.0
    assert_allclose(result.magnitude[:, 0, 0], np.abs(receptance(np.array([1.0, 10.0, 30.0]))))
