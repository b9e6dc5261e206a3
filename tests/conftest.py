"""One cache directory for the whole test session, kept between sessions.

numba compiles each kernel once per cache directory (half a minute for a sweep
kernel), so every test, and every process a test starts, shares this one unless
``DRIVETRAIN_CACHE_DIR`` is already set.  Tests of the cache itself use their own.
"""

from __future__ import annotations

import os
import tempfile

import pytest


@pytest.fixture(scope="session", autouse=True)
def _session_cache_dir(request):
    if os.environ.get("DRIVETRAIN_CACHE_DIR"):
        yield
        return
    cache = getattr(request.config, "cache", None)
    path = cache.mkdir("drivetrain-cache") if cache is not None else tempfile.mkdtemp()
    os.chmod(path, 0o700)  # drivetrain reads no cache that other users can write
    os.environ["DRIVETRAIN_CACHE_DIR"] = str(path)
    yield
    os.environ.pop("DRIVETRAIN_CACHE_DIR", None)
