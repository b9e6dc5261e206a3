"""The recorded source of a symbolic system lets a later process skip code generation."""

import sys

import pytest
import sympy as sp

import drivetrain.cache as cache
import drivetrain.compiled.system as system_module
from drivetrain.cache import module_name_for
from drivetrain.compiled import compile_system


@pytest.fixture
def root(tmp_path, monkeypatch):
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(cache, "_SAID", set())
    return tmp_path


def _oscillator():
    x, v, k, c = sp.symbols("x v k c", real=True)
    return [x, v], [k, c], [v, -k * x - c * v], {"position": x}


def _no_generation(monkeypatch):
    def fail(_):
        raise AssertionError("generate_source must not run when the source is recorded")

    monkeypatch.setattr(system_module, "generate_source", fail)


def test_second_compile_reuses_the_recorded_source(root, monkeypatch):
    first = compile_system(*_oscillator())
    # forget the imported module, as a new process would
    del sys.modules[module_name_for(first.source)]
    _no_generation(monkeypatch)
    second = compile_system(*_oscillator())
    assert second.source == first.source
    assert second.module_path == root / "kernels" / f"{module_name_for(first.source)}.py"


def test_a_changed_system_gets_a_new_key(root):
    states, params, rhs, outputs = _oscillator()
    a = compile_system(states, params, rhs, outputs)
    b = compile_system(states, params, [rhs[0], 2 * rhs[1]], outputs)
    assert a.source != b.source
    assert len(list((root / "sources").iterdir())) == 2


def test_a_corrupt_source_entry_is_generated_again(root, capsys, monkeypatch):
    """Guards against a damaged recorded source being imported or failing later runs."""
    first = compile_system(*_oscillator())
    del sys.modules[module_name_for(first.source)]
    (entry,) = (root / "sources").iterdir()
    entry.write_bytes(entry.read_bytes()[:500])
    again = compile_system(*_oscillator())
    assert again.source == first.source
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "discarded a corrupt cache entry (sources/" in err
    del sys.modules[module_name_for(first.source)]
    _no_generation(monkeypatch)  # it was recorded again
    assert compile_system(*_oscillator()).source == first.source
