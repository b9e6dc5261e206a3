"""The shuffle seen in the time response is the shuffle mode of the linear model.

For the chapter's tip-ins and tip-outs (Section 6.5, Examples 6.5.1-6.5.3: the
clutch, driveshaft and clutch-driveshaft compliance models, textbook vehicle,
gear 1, from 5 m/s), the shuffle frequency and damping ratio that
:func:`drivetrain.metrics.driveability_metrics` reads off the vehicle acceleration
(extrema spacing and logarithmic decrement about the rigid-body trend) must agree
with the eigenvalue of the shuffle mode that ``drivetrain modes`` reports: within
5 % in frequency and 15 % in damping, at every record length. The modes come from
the state matrix alone (``numpy.linalg.eigvals``), independently of the time
integration and of the metric's extremum fit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.linear import modes
from drivetrain.models import build_model
from drivetrain.simulation import TipIn, TipOut, simulate

MODELS = ("clutch", "driveshaft", "clutch-driveshaft")
MANEUVERS = {"tip-in": TipIn(), "tip-out": TipOut()}
T_ENDS = (2.5, 5.0, 10.0)


@pytest.fixture(scope="module")
def models():
    return {name: build_model(name, "textbook", 1) for name in MODELS}


def shuffle_mode(model):
    """(damped frequency [Hz], damping ratio) of the lowest oscillating mode, from
    the eigenvalue and damping ratio `drivetrain modes` lists."""
    result = modes(model.state_space())
    lam = result.eigenvalues[result.eigenvalues.imag > 0]
    k = int(np.argmin(np.abs(lam)))
    i = int(np.flatnonzero(result.eigenvalues == lam[k])[0])
    return float(lam[k].imag) / (2 * math.pi), float(result.damping_ratio[i])


@pytest.mark.parametrize("maneuver", list(MANEUVERS))
@pytest.mark.parametrize("name", MODELS)
def test_shuffle_frequency_and_damping_agree_with_the_shuffle_mode(models, name, maneuver):
    model = models[name]
    f_d, zeta = shuffle_mode(model)
    for t_end in T_ENDS:
        m = simulate(model, MANEUVERS[maneuver], v0=5.0, t_end=t_end).metrics
        where = f"{name} {maneuver}, t_end = {t_end} s"
        # the extrema are half a damped period apart: compare with Im(lambda) / 2 pi;
        # `modes` prints |lambda| / 2 pi, 1.4 % higher at zeta = 0.17 (and 14 % for
        # the clutch model's zeta = 0.48)
        assert_allclose(m.shuffle_frequency, f_d, rtol=0.05, err_msg=where)
        assert_allclose(m.damping_ratio, zeta, rtol=0.15, err_msg=where)
