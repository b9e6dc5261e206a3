"""The package's names load their modules on first use and are the objects, never modules."""

import subprocess
import sys
import types

import drivetrain.linear as linear


def test_every_public_name_is_its_object():
    for name in linear.__all__:
        assert not isinstance(getattr(linear, name), types.ModuleType), name


def test_modes_do_not_import_scipy_signal_or_optimize():
    code = ("import sys; from drivetrain.linear import modes, StateSpace, mode_shapes; "
            "print([m for m in ('scipy.signal', 'scipy.optimize') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]"
