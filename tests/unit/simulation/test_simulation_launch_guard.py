"""The sweep refuses a standing start, which needs a slipping clutch (simulate gives a
linear model one: tests/unit/simulation/test_simulation_one_entry.py)."""

import numpy as np
import pytest

from drivetrain.errors import ParameterError
from drivetrain.simulation import Launch
from drivetrain.sweep import make_design, parse_vary, run_sweep


def test_sweep_rejects_a_launch():
    design = make_design([parse_vary("clutch.stiffness=400,600")], "list")
    with pytest.raises(ParameterError, match="cannot be swept"):
        run_sweep(design, maneuver=Launch(), v0=0.0, t_end=3.0)
    assert np.isfinite(design.column("clutch.stiffness")).all()
