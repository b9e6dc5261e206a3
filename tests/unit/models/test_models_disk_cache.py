"""Cached derived equations and batch matrices' modules: a later process reads them, a damaged
one heals."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

import drivetrain.cache as cache
from drivetrain.models import build_model
from drivetrain.models.batch import BatchModel
from drivetrain.models.model import ENGINE_TORQUE


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(cache, "_SAID", set())
    return tmp_path


def _fresh_equations(name):
    """Equations derived again from a new assembly, bypassing every cache."""
    model = build_model(name)
    return model.assembly.graph.equations()


def _same_equations(got, want):
    assert got.states == want.states
    for a, b in zip(got.rhs, want.rhs, strict=True):
        assert sp.simplify(a - b) == 0


def test_equations_written_then_read_back(cache_dir, monkeypatch):
    first = build_model("clutch-driveshaft")
    files = list((cache_dir / "equations").glob("*.pkl"))
    assert len(files) == 1

    def fail(self):
        raise AssertionError("the equations must be read, not derived")

    from drivetrain.bondgraph import BondGraph

    monkeypatch.setattr(BondGraph, "equations", fail)
    cache.forget()  # as a new process: nothing in memory
    second = build_model("clutch-driveshaft")
    monkeypatch.undo()
    assert second.equations is not first.equations
    _same_equations(second.equations, _fresh_equations("clutch-driveshaft"))


@pytest.mark.parametrize("damage", [b"not a pickle", None])
def test_damaged_equations_file_is_discarded_and_derived_again(cache_dir, capsys, damage):
    build_model("clutch")
    (path,) = (cache_dir / "equations").glob("*.pkl")
    data = path.read_bytes()
    path.write_bytes(damage if damage is not None else data[: len(data) // 2])
    cache.forget()  # as a new process: nothing in memory
    model = build_model("clutch")
    _same_equations(model.equations, _fresh_equations("clutch"))
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "discarded a corrupt cache entry (equations/" in err
    assert path.is_file() and path.read_bytes() != damage  # written again, whole
    cache.forget()
    build_model("clutch")
    assert capsys.readouterr().err == ""


def _numeric_a(model):
    """A matrix of the model at its parameter values, by sympy substitution."""
    A, _, _, _ = model.equations.linearise(inputs=[ENGINE_TORQUE], outputs=[])
    return np.array(A.subs(model.parameter_values).evalf(), dtype=float)


def _array_sources(cache_dir):
    """The cached generated modules for arrays (a model's batch matrices)."""
    return [p for p in (cache_dir / "sources").glob("*.json")
            if b"numpy arrays" in cache._unseal("sources", p.read_bytes())]


def test_batch_matrices_are_a_generated_module_written_once_then_read_back(cache_dir):
    model = build_model("clutch-driveshaft")
    BatchModel(model).state_matrices(BatchModel(model).parameter_matrix({}))
    (path,) = _array_sources(cache_dir)
    written = path.stat().st_mtime_ns
    other = build_model("clutch-driveshaft", overrides={"clutch.stiffness": 650.0})
    batch = BatchModel(other)
    A, _ = batch.state_matrices(batch.parameter_matrix({}))
    assert_allclose(A[0], _numeric_a(other), rtol=1e-12, atol=1e-12)
    assert _array_sources(cache_dir) == [path] and path.stat().st_mtime_ns == written


def test_damaged_batch_module_is_discarded_and_generated_again(cache_dir, capsys):
    model = build_model("clutch-driveshaft")
    BatchModel(model).state_matrices(BatchModel(model).parameter_matrix({}))
    (path,) = _array_sources(cache_dir)
    path.write_bytes(b"\x80\x05garbage")
    batch = BatchModel(model)
    A, _ = batch.state_matrices(batch.parameter_matrix({}))
    assert_allclose(A[0], _numeric_a(model), rtol=1e-12, atol=1e-12)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"discarded a corrupt cache entry (sources/{path.name}" in err
    assert _array_sources(cache_dir) == [path]  # written again, whole


def test_batch_data_that_checks_out_but_is_not_a_module_is_discarded(cache_dir, capsys):
    model = build_model("clutch-driveshaft")
    BatchModel(model).state_matrices(BatchModel(model).parameter_matrix({}))
    (path,) = _array_sources(cache_dir)
    path.write_bytes(cache._seal("sources", b'{"source": 5}'))
    batch = BatchModel(model)
    A, _ = batch.state_matrices(batch.parameter_matrix({}))
    assert_allclose(A[0], _numeric_a(model), rtol=1e-12, atol=1e-12)
    assert "not a generated module" in capsys.readouterr().err
