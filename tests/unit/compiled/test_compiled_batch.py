"""simulate_batch: equal to single runs; summary figures equal numpy on the full output."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose, assert_array_equal

from drivetrain.compiled import SUMMARY_FIELDS, compile_system
from drivetrain.errors import ParameterError

q, v = sp.symbols("q v")
k, c, force = sp.symbols("k c force")


@pytest.fixture(scope="module")
def shuttle():
    """Mass on a spring with a force step (a tip-in in miniature), two monitored outputs."""
    return compile_system(
        [q, v], [k, c, force], [v, force - k * q - c * v],
        {"position": q, "spring_force": k * q, "velocity": v},
        monitors=["position", "spring_force"],
    )


def variants(nv: int, seed: int = 7):
    rng = np.random.default_rng(seed)
    kk = rng.uniform(20.0, 80.0, nv)
    cc = rng.uniform(0.2, 3.0, nv)
    P = np.empty((nv, 2, 3))
    P[:, :, 0] = kk[:, None]
    P[:, :, 1] = cc[:, None]
    P[:, 0, 2] = 0.0
    P[:, 1, 2] = rng.uniform(5.0, 15.0, nv)  # force step at the breakpoint
    X0 = np.column_stack([rng.uniform(-0.05, 0.05, nv), np.zeros(nv)])
    return X0, P


T_BREAKS = np.array([0.0, 0.5, 3.0])
T_OUT = np.linspace(0.0, 3.0, 601)
T_FROM = 0.5


@pytest.mark.parametrize("method", ["dopri5", "rosenbrock"])
def test_full_batch_equals_single_runs(shuttle, method):
    X0, P = variants(12)
    res = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, rtol=1e-8, atol=1e-10, method=method,
                                 full=True, return_states=True)
    assert res.Y.shape == (12, T_OUT.size, 3) and res.X.shape == (12, T_OUT.size, 2)
    assert_array_equal(res.status, 0)
    for i in range(12):
        _, X, Y = shuttle.simulate(X0[i], P[i], T_BREAKS, T_OUT, rtol=1e-8, atol=1e-10,
                                   method=method)
        # Same arithmetic in the same order: identical to the last bit.
        assert_array_equal(res.X[i], X)
        assert_array_equal(res.Y[i], Y)


def numpy_summary(t, y, t_from):
    """The documented summary figures, computed independently on a full trace."""
    inner = np.arange(1, y.size - 1)
    cand = inner[t[inner] >= t_from]
    peaks = cand[(y[cand] > y[cand - 1]) & (y[cand] >= y[cand + 1])]
    out = {
        "max": y.max(), "t_max": t[np.argmax(y)], "min": y.min(), "t_min": t[np.argmin(y)],
        "final": y[-1], "abs_max": np.abs(y).max(),
        "first_peak": math.nan, "t_first_peak": math.nan, "first_trough": math.nan,
        "t_first_trough": math.nan, "p2p_first_cycle": math.nan,
    }
    if peaks.size:
        i = peaks[0]
        out["first_peak"], out["t_first_peak"] = y[i], t[i]
        after = cand[cand > i]
        troughs = after[(y[after] < y[after - 1]) & (y[after] <= y[after + 1])]
        if troughs.size:
            j = troughs[0]
            out["first_trough"], out["t_first_trough"] = y[j], t[j]
            out["p2p_first_cycle"] = y[i] - y[j]
    return out


@pytest.mark.parametrize("method", ["dopri5", "rosenbrock", "auto"])
def test_summary_equals_numpy_on_full_output(shuttle, method):
    X0, P = variants(40, seed=11)
    full = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, rtol=1e-8, atol=1e-10,
                                  method=method, full=True)
    summ = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, rtol=1e-8, atol=1e-10,
                                  method=method, t_from=T_FROM)
    assert summ.Y is None and full.summary is None
    assert set(summ.summary) == {f"{m}.{f}" for m in ("position", "spring_force")
                                 for f in SUMMARY_FIELDS}
    assert set(summ.summary) == set(shuttle.summary_fields)
    for j, name in ((0, "position"), (1, "spring_force")):
        for i in range(40):
            ref = numpy_summary(T_OUT, full.Y[i, :, j], T_FROM)
            got = {f: summ.summary[f"{name}.{f}"][i] for f in SUMMARY_FIELDS}
            assert_allclose([got[f] for f in SUMMARY_FIELDS],
                            [ref[f] for f in SUMMARY_FIELDS], rtol=0, atol=0)
    # The force step excites an oscillation: every variant has a first cycle.
    assert np.all(np.isfinite(summ.summary["position.p2p_first_cycle"]))
    assert np.all(summ.summary["position.t_first_peak"] >= T_FROM)


def test_summary_without_oscillation_is_nan(shuttle):
    # Overdamped and no force step: the position decays monotonically.
    P = np.array([[[10.0, 40.0, 0.0], [10.0, 40.0, 0.0]]])
    res = shuttle.simulate_batch([0.1, 0.0], P, T_BREAKS, T_OUT, t_from=0.0)
    assert np.isnan(res.summary["position.first_peak"][0])
    assert np.isnan(res.summary["position.p2p_first_cycle"][0])
    assert_allclose(res.summary["position.max"][0], 0.1)
    assert_allclose(res.summary["position.t_max"][0], 0.0)


def test_failed_variant_gets_status_not_exception(shuttle):
    X0, P = variants(6)
    P[2, :, 0] = 1e9  # very stiff spring: the explicit method runs out of steps
    res = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, max_steps=20_000)
    assert res.status[2] == 1
    assert_array_equal(np.delete(res.status, 2), 0)
    assert np.isnan(res.summary["position.max"][2])
    assert np.all(np.isfinite(np.delete(res.summary["position.max"], 2)))
    full = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, max_steps=20_000, full=True)
    assert np.all(np.isnan(full.Y[2])) and np.all(np.isfinite(np.delete(full.Y, 2, axis=0)))
    df = res.to_dataframe()
    assert list(df["status"]) == list(res.status)
    assert "spring_force.p2p_first_cycle" in df.columns


def test_thread_count_is_honoured_and_restored(shuttle):
    X0, P = variants(8)
    before = numba.get_num_threads()
    one = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, num_threads=1, full=True)
    assert numba.get_num_threads() == before
    alln = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, full=True)
    assert_array_equal(one.Y, alln.Y)
    with pytest.raises(ParameterError, match="num_threads"):
        shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, num_threads=10_000)


def test_batch_shape_errors_name_the_argument(shuttle):
    X0, P = variants(3)
    with pytest.raises(ParameterError, match="P must have shape"):
        shuttle.simulate_batch(X0, P[:, :1], T_BREAKS, T_OUT)
    with pytest.raises(ParameterError, match="X0"):
        shuttle.simulate_batch(X0[:2], P, T_BREAKS, T_OUT)


def test_output_buffer_is_filled_in_place(shuttle):
    X0, P = variants(5)
    buffer = np.full((5, T_OUT.size, 3), np.nan)
    res = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, full=True, out=buffer)
    assert res.Y is buffer
    fresh = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, full=True)
    assert_array_equal(buffer, fresh.Y)
    with pytest.raises(ParameterError, match="out must be"):
        shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, full=True, out=buffer[:, ::2])
    with pytest.raises(ParameterError, match="only used with full=True"):
        shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, out=buffer)


def test_plot_draws_one_trace_per_variant(shuttle):
    import matplotlib

    matplotlib.use("Agg")
    X0, P = variants(4)
    full = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, full=True)
    fig = full.plot("spring_force")
    assert len(fig.axes[0].lines) == 4
    assert_allclose(fig.axes[0].lines[2].get_ydata(), full.Y[2, :, 1])
    summ = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, t_from=T_FROM)
    fig = summ.plot("position.p2p_first_cycle")
    assert fig.axes[0].get_xlabel() == "position.p2p_first_cycle"


@pytest.fixture(scope="module")
def shuttle_squared():
    """The shuttle with a monitor that is not affine in the states (energy-like)."""
    return compile_system(
        [q, v], [k, c, force], [v, force - k * q - c * v],
        {"position": q, "spring_energy": k * q**2 / 2, "velocity": v},
        monitors=["position", "spring_energy"],
    )


def check_summary(system, names, X0, P, t_out, method="dopri5"):
    full = system.simulate_batch(X0, P, T_BREAKS, t_out, rtol=1e-8, atol=1e-10,
                                 method=method, full=True)
    summ = system.simulate_batch(X0, P, T_BREAKS, t_out, rtol=1e-8, atol=1e-10,
                                 method=method, t_from=T_FROM)
    for j, name in names:
        for i in range(len(X0)):
            ref = numpy_summary(t_out, full.Y[i, :, j], T_FROM)
            got = [summ.summary[f"{name}.{f}"][i] for f in SUMMARY_FIELDS]
            assert_allclose(got, [ref[f] for f in SUMMARY_FIELDS], rtol=0, atol=0)


def test_affine_monitors_take_the_step_polynomial_path(shuttle, shuttle_squared):
    # Affine monitors are summarised from each step's polynomial (exact values at the
    # points that matter); any other monitor makes every grid point evaluated.
    assert "MON_AFFINE = True" in shuttle.source
    assert "MON_AFFINE = False" in shuttle_squared.source


def test_summary_of_a_non_affine_monitor_equals_numpy(shuttle_squared):
    X0, P = variants(15, seed=5)
    check_summary(shuttle_squared, ((0, "position"), (1, "spring_energy")), X0, P, T_OUT)


@pytest.mark.parametrize("method", ["dopri5", "rosenbrock"])
def test_summary_on_a_grid_starting_inside_a_step_equals_numpy(shuttle, method):
    # The first grid point falls inside a step (it initialises the figures) and the
    # grid is uneven, with a repeated time.
    X0, P = variants(15, seed=3)
    t_out = np.concatenate([np.linspace(0.23, 1.7, 300), [1.7], np.linspace(1.71, 3.0, 60)])
    check_summary(shuttle, ((0, "position"), (1, "spring_force")), X0, P, t_out, method)


def test_summary_of_a_flat_then_monotone_signal_equals_numpy(shuttle):
    # At rest, then a force step on a heavily damped shuttle: the position rises
    # monotonically (no cycle) from a flat start, the cases decided from the bounds.
    nv = 6
    P = np.empty((nv, 2, 3))
    P[:, :, 0] = 10.0
    P[:, :, 1] = np.linspace(20.0, 60.0, nv)[:, None]
    P[:, 0, 2] = 0.0
    P[:, 1, 2] = 5.0
    X0 = np.zeros((nv, 2))
    check_summary(shuttle, ((0, "position"), (1, "spring_force")), X0, P, T_OUT)
    res = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, t_from=T_FROM)
    assert np.all(np.isnan(res.summary["position.first_peak"]))
    assert_allclose(res.summary["position.t_max"], T_OUT[-1])


def test_paired_variants_equal_single_variant_runs(shuttle):
    # A summary-only DOPRI5 batch must take the steps of each variant integrated for
    # its full output and give the figures of that run's grid values, also next to
    # a variant that fails early (a very stiff spring runs out of steps).
    X0, P = variants(7, seed=13)
    P[4, :, 0] = 1e9
    paired = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, max_steps=20_000, t_from=T_FROM)
    alone = shuttle.simulate_batch(X0, P, T_BREAKS, T_OUT, max_steps=20_000, full=True)
    assert paired.status[4] == 1 and np.all(np.delete(paired.status, 4) == 0)
    assert_array_equal(paired.status, alone.status)
    assert_array_equal(paired.n_steps, alone.n_steps)
    assert_array_equal(paired.n_rhs, alone.n_rhs)
    for i in np.flatnonzero(alone.status == 0):
        for j, name in ((0, "position"), (1, "spring_force")):
            ref = numpy_summary(T_OUT, alone.Y[i, :, j], T_FROM)
            got = [paired.summary[f"{name}.{f}"][i] for f in SUMMARY_FIELDS]
            assert_allclose(got, [ref[f] for f in SUMMARY_FIELDS], rtol=0, atol=0)
