"""``simulate`` refuses a response larger than the memory limit before integrating."""

import pytest

from drivetrain.errors import MemoryLimitError
from drivetrain.memory import MEMORY_LIMIT_VARIABLE
from drivetrain.models import build_model
from drivetrain.simulation import TipIn, simulate


def test_a_long_run_with_lash_is_refused_before_integrating(monkeypatch):
    """Guards against t_end = 1e6 s integrating for hours and then allocating a grid of a
    billion samples: the estimate is refused before the integration starts."""
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "8GB")
    model = build_model("clutch-driveshaft", lash={"driveshaft": 0.05})
    with pytest.raises(MemoryLimitError, match=r"1,000,000,001 samples .* limit of 8\.0 GB"):
        simulate(model, TipIn(), t_end=1e6)
