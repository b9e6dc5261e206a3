"""Integrators in real modules give bit for bit the results of the string templates.

Temporary: the templates (``_legacy_codegen``) go once this holds.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_array_equal

import drivetrain.compiled.system as system_module
from drivetrain.compiled import _legacy_codegen, compile_system
from drivetrain.compiled.layout import NSTATS, NSUMMARY

x, v, w = sp.symbols("x v w")
k, c, a, force, mode = sp.symbols("k c a force mode")
t = sp.Symbol("t")

SYSTEMS = {
    # Affine monitors (step-polynomial figures), a force step between segments.
    "affine": dict(
        states=[x, v], params=[k, c, force], rhs=[v, force - k * x - c * v],
        outputs={"position": x, "spring_force": k * x, "velocity": v},
        monitors=["position", "spring_force"],
    ),
    # Non-affine monitors, explicit time, a memoised exponential, a Piecewise law.
    "nonlinear": dict(
        states=[x, v, w], params=[k, c, a, force, mode],
        rhs=[v, sp.Piecewise((force * sp.exp(-a * t), mode < 0.5), (force, True))
             - k * x - c * v * sp.Abs(v) + w, -50.0 * w + sp.sin(x)],
        outputs={"x": x, "energy": k * x**2 / 2 + v**2 / 2, "w": w},
        time=t, monitors=["energy", "x"],
    ),
}


@pytest.fixture(scope="module", params=list(SYSTEMS))
def pair(request, tmp_path_factory):
    spec = SYSTEMS[request.param]
    new = compile_system(**spec, cache_dir=tmp_path_factory.mktemp("new"))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(system_module, "generate_source", _legacy_codegen.generate_source)
        old = compile_system(**spec, cache_dir=tmp_path_factory.mktemp("old"))
    assert new.source != old.source
    return request.param, new._module, old._module


def _inputs(name, nv, seed=3):
    rng = np.random.default_rng(seed)
    if name == "affine":
        P = np.empty((nv, 2, 3))
        P[:, :, 0] = rng.uniform(20.0, 80.0, nv)[:, None]
        P[:, :, 1] = rng.uniform(0.2, 3.0, nv)[:, None]
        P[:, 0, 2] = 0.0
        P[:, 1, 2] = rng.uniform(5.0, 15.0, nv)
        X0 = np.column_stack([rng.uniform(-0.05, 0.05, nv), np.zeros(nv)])
    else:
        P = np.empty((nv, 2, 5))
        P[:, :, 0] = rng.uniform(20.0, 80.0, nv)[:, None]
        P[:, :, 1] = rng.uniform(0.2, 3.0, nv)[:, None]
        P[:, :, 2] = rng.uniform(0.5, 2.0, nv)[:, None]
        P[:, :, 3] = rng.uniform(1.0, 5.0, nv)[:, None]
        P[:, 0, 4] = 0.0
        P[:, 1, 4] = 1.0
        X0 = np.column_stack([rng.uniform(-0.5, 0.5, nv), np.zeros(nv), np.zeros(nv)])
    return X0, P


TB = np.array([0.0, 0.5, 3.0])
TOUT = np.linspace(0.0, 3.0, 601)


@pytest.mark.parametrize("method", ["dopri5", "rosenbrock", "auto"])
def test_single_runs_are_identical(pair, method):
    name, new, old = pair
    X0, P = _inputs(name, 3)
    for i in range(3):
        out = []
        for mod in (new, old):
            X = np.empty((TOUT.size, X0.shape[1]))
            Y = np.empty((TOUT.size, mod.NOUT))
            S = np.empty((1, NSUMMARY))
            stats = np.zeros(NSTATS)
            status = getattr(mod, f"run_{method}")(X0[i], P[i], TB, TOUT, 1e-7, 1e-10, 100000,
                                                   X, Y, S, 3, 0.0, stats)
            out.append((status, X, Y, stats))
        assert out[0][0] == out[1][0] == 0
        for got, ref in zip(out[0][1:], out[1][1:], strict=True):
            assert_array_equal(got, ref)


@pytest.mark.parametrize("method", ["dopri5", "rosenbrock", "auto"])
@pytest.mark.parametrize("flags", [3, 4])
def test_batches_are_identical(pair, method, flags):
    name, new, old = pair
    nv = 7
    X0, P = _inputs(name, nv, seed=5)
    nmon = max(new.NMON, 1)
    out = []
    for mod in (new, old):
        X = np.empty((nv if flags & 1 else 1, TOUT.size, X0.shape[1]))
        Y = np.empty((nv if flags & 2 else 1, TOUT.size, mod.NOUT))
        S = np.empty((nv if flags & 4 else 1, nmon, NSUMMARY))
        status = np.zeros(nv, np.int64)
        stats = np.zeros((nv, NSTATS))
        getattr(mod, f"batch_{method}")(X0, P, TB, TOUT, 1e-7, 1e-10, 100000, X, Y, S, flags,
                                        0.5, status, stats)
        out.append((status, X if flags & 1 else None, Y if flags & 2 else None,
                    S if flags & 4 else None, stats))
    assert_array_equal(out[0][0], 0)
    for got, ref in zip(out[0], out[1], strict=True):
        if ref is not None:
            assert_array_equal(got, ref)


def test_summary_batches_equal_pairs(pair):
    name, new, old = pair
    nv = 9  # odd: the templates run a last variant next to a copy of itself
    X0, P = _inputs(name, nv, seed=8)
    P[4, :, 0] = np.nan  # a variant that fails at once, next to one that does not
    nmon = max(new.NMON, 1)
    S = np.empty((2, nv, nmon, NSUMMARY))
    status = np.zeros((2, nv), np.int64)
    stats = np.zeros((2, nv, NSTATS))
    new.batch_dopri5(X0, P, TB, TOUT, 1e-7, 1e-10, 100000, np.empty((1, 1, 1)),
                     np.empty((1, 1, 1)), S[0], 4, 0.5, status[0], stats[0])
    old.batch_pairs_dopri5(X0, P, TB, TOUT, 1e-7, 1e-10, 100000, S[1], 0.5, status[1],
                           stats[1])
    assert status[1][4] != 0 and np.all(np.delete(status[1], 4) == 0)
    assert_array_equal(status[0], status[1])
    ok = status[1] == 0
    assert_array_equal(S[0][ok], S[1][ok])
    assert_array_equal(stats[0][ok], stats[1][ok])


def test_stiffness_and_public_functions_are_identical(pair):
    name, new, old = pair
    X0, P = _inputs(name, 1)
    x0, p = X0[0], P[0, 1]
    assert new.segment_is_stiff(0.5, x0, p, 2.5, 1e-6, 1e-9) == old.segment_is_stiff(
        0.5, x0, p, 2.5, 1e-6, 1e-9)
    nx = x0.size
    for fn, size in (("rhs", (nx,)), ("jac", (nx, nx)), ("outputs", (new.NOUT,))):
        got, ref = np.empty(size), np.empty(size)
        getattr(new, fn)(0.7, x0 + 0.1, p, got)
        getattr(old, fn)(0.7, x0 + 0.1, p, ref)
        assert_array_equal(got, ref)
