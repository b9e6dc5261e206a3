"""The compiled methods: each is one module with ``method_segment``, known by its name.

A method is added by its module and its name in ``layout.METHODS``; these tests hold
every part that reads the list (the generated kernels, the solvers, the cache's
fingerprint of the integrators) to it, so that nothing else needs touching.
"""

from __future__ import annotations

import importlib
import inspect
from pathlib import Path

import pytest
import sympy as sp

import drivetrain.compiled as compiled_package
from drivetrain.compiled import codegen
from drivetrain.compiled.layout import METHODS
from drivetrain.compiled.system import symbolic_system
from drivetrain.errors import ParameterError
from drivetrain.simulation.solvers import (
    COMPILED_SOLVERS,
    SOLVER_NAMES,
    Auto,
    Compiled,
    Dopri5,
    Rosenbrock,
    solver_of,
)


def _arguments(module_name: str) -> list[str]:
    module = importlib.import_module(f"drivetrain.compiled.{module_name}")
    return list(inspect.signature(module.method_segment.py_func).parameters)


@pytest.mark.parametrize("method", METHODS)
def test_every_method_is_a_module_with_the_common_segment_function(method):
    assert _arguments(method) == _arguments("dopri5")


def _kernel_source() -> str:
    x, k = sp.symbols("x k")
    system, _ = symbolic_system([x], [k], [-k * x], {"x": x})
    return codegen.generate_source(system, compiled=True)


@pytest.mark.parametrize("method", METHODS)
def test_generated_kernels_bind_each_method_by_its_module(method):
    src = _kernel_source()
    assert f"from drivetrain.compiled import {method} as _method_{method}" in src
    assert f"def batch_{method}(" in src
    assert f"_integrators.batch(SYSTEM, _method_{method}.method_segment," in src
    # a single run is a batch of one: no second kernel per method
    assert f"def run_{method}(" not in src


@pytest.mark.parametrize("method", METHODS)
def test_every_method_is_a_solver_by_name(method):
    solver = solver_of(method, compiled_only=True)
    assert isinstance(solver, Compiled) and solver.compiled and solver.name == method
    assert solver == COMPILED_SOLVERS[method]()
    # a single run names scipy's "auto" by that name; the others are the kernels'
    if method != "auto":
        assert method in SOLVER_NAMES and solver_of(method).name == method


def test_the_named_classes_are_their_methods():
    named = (Dopri5(), Rosenbrock(), Auto())
    assert all(isinstance(s, Compiled) for s in named)
    assert [s.name for s in named] == ["dopri5", "rosenbrock", "auto"]
    assert repr(Dopri5()) == "Dopri5()"
    with pytest.raises(TypeError):
        Dopri5(method="rosenbrock")


def test_an_unknown_method_is_refused_with_the_methods_allowed():
    with pytest.raises(ParameterError, match=r"'rk4'; allowed: dopri5, rosenbrock, auto"):
        Compiled("rk4")


def test_the_integrators_fingerprint_covers_every_module_of_the_package(tmp_path,
                                                                       monkeypatch):
    # a copy of the package, so that a module can be added and one changed
    here = Path(compiled_package.__file__).parent
    copy = tmp_path / "compiled"
    copy.mkdir()
    for path in here.glob("*.py"):
        (copy / path.name).write_bytes(path.read_bytes())
    monkeypatch.setattr(codegen, "__file__", str(copy / "codegen.py"))
    before = codegen.integrator_fingerprint()
    (copy / "newmethod.py").write_text("def method_segment():\n    pass\n")
    added = codegen.integrator_fingerprint()
    (copy / "output.py").write_bytes((here / "output.py").read_bytes() + b"\n# changed\n")
    changed = codegen.integrator_fingerprint()
    assert len({before, added, changed}) == 3
