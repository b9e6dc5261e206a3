"""One cache directory for the whole test session, kept between sessions.

numba compiles each kernel once per cache directory (half a minute for a sweep
kernel), so every test, and every process a test starts, shares this one unless
``DRIVETRAIN_CACHE_DIR`` is already set.  Tests of the cache itself use their own.

The suite runs in one process per core (pytest-xdist, whole files per process);
each process has its own directory inside that one, since some tests empty parts
of the session's cache to imitate a new machine.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest


@pytest.fixture(scope="session", autouse=True)
def _session_cache_dir(request):
    given = os.environ.get("DRIVETRAIN_CACHE_DIR")
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if given and worker is None:
        yield
        return
    if given:
        base = Path(given)
    else:
        cache = getattr(request.config, "cache", None)
        base = Path(cache.mkdir("drivetrain-cache") if cache is not None else tempfile.mkdtemp())
    path = base / worker if worker else base
    path.mkdir(mode=0o700, parents=True, exist_ok=True)
    os.chmod(base, 0o700)  # drivetrain reads no cache that other users can write
    os.chmod(path, 0o700)
    os.environ["DRIVETRAIN_CACHE_DIR"] = str(path)
    yield
    if given:
        os.environ["DRIVETRAIN_CACHE_DIR"] = given
    else:
        os.environ.pop("DRIVETRAIN_CACHE_DIR", None)


@pytest.fixture(scope="session")
def custom_chain():
    """A driveline from a component list (engine to vehicle body), named ``my-chain``:
    the same parts as the clutch model, but not one of the named models."""
    from drivetrain.models.custom import build_custom_model

    return build_custom_model(
        [("engine", {}), ("clutch", {}), ("gearbox", {"gear": 1}), ("final_drive", {}),
         ("shaft", {"role": "drive"}), ("wheel", {}), ("vehicle", {})],
        vehicle="textbook", name="my-chain")
