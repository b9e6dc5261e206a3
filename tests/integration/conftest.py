"""A ``drivetrain app`` server for the app tests: the real command in its own process."""

from __future__ import annotations

import os
import queue
import subprocess
import sys
import threading

import pytest


@pytest.fixture(scope="module")
def app_server():
    """URL of ``drivetrain app --no-open --port 0`` (the default host, 127.0.0.1)."""
    pytest.importorskip("flask", reason="the app needs the app extra (flask, plotly)")
    proc = subprocess.Popen(
        [sys.executable, "-m", "drivetrain.cli.main", "app", "--no-open", "--port", "0"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=dict(os.environ),
    )
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in proc.stderr], daemon=True).start()
    try:
        # the first start in a new cache directory compiles the model's kernels, and
        # says so first
        line = lines.get(timeout=120)
        notices = []
        while line.startswith("drivetrain app: compiling"):
            notices.append(line)
            line = lines.get(timeout=120)
        assert line.startswith("drivetrain app: serving http://127.0.0.1:"), line
        proc.notices = notices
        yield line.split()[3]
    finally:
        proc.terminate()
        proc.wait(timeout=10)
        # what the server wrote (a traceback of a failed request, say) is shown with
        # the report of a test that failed
        rest = []
        while not lines.empty():
            rest.append(lines.get())
        if rest:
            sys.stderr.write("drivetrain app server's stderr:\n" + "".join(rest))
