"""CompiledSystem.needs_compiling: true exactly until numba has the kernel's machine code."""

import sys

import numpy as np
import sympy as sp

import drivetrain.cache as cache
from drivetrain.compiled import compile_system


def test_true_before_the_first_call_false_after_and_in_a_new_process(tmp_path, monkeypatch):
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(tmp_path / "cache"))
    x, k = sp.symbols("x k")
    # a system of its own (the constant 0.123 456) so that no other test compiled it
    system = compile_system([x], [k], [-k * x + sp.Float("0.123456")], {"x": x})
    assert system.needs_compiling("rhs")
    dx = np.zeros(1)
    system.rhs(0.0, np.array([1.0]), np.array([2.0]), dx)
    assert dx[0] == -2.0 + 0.123456
    assert not system.needs_compiling("rhs")
    system._called("rhs")  # records numba's new files, as every kernel call through it does
    # a new process: numba's index of the kernel is in the cache directory
    for name in [n for n in list(sys.modules) if n.startswith("drivetrain_kernel_")]:
        del sys.modules[name]
    cache.forget()
    again = compile_system([x], [k], [-k * x + sp.Float("0.123456")], {"x": x})
    assert not again.needs_compiling("rhs")
    assert again.needs_compiling("batch_dopri5")
