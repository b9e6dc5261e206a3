"""The study app in a real browser: Playwright driving the system's Chromium.

Playwright's own browser download is not used: the test passes the executable of
the system's ``chromium`` (the Debian package, which ``.ci/run`` installs) and skips
only where there is none. ``DRIVETRAIN_APP_SCREENSHOT=docs/app.png`` keeps the
screenshot it takes (the README's picture).
"""

from __future__ import annotations

import json
import os
import shutil
import urllib.parse
import urllib.request
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

pytest.importorskip("dash", reason="the app needs the app extra (dash)")
sync_api = pytest.importorskip("playwright.sync_api", reason="needs playwright (dev extra)")

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="no system Chromium (Debian package 'chromium'; .ci/run installs it)"
)

# the current design's vehicle acceleration: the time plot's second trace (baseline first)
CURRENT_ACCELERATION = (
    "() => { const g = document.querySelector('#time-plots .js-plotly-plot');"
    " const t = g.data.find(d => d.meta.output === 'vehicle_acceleration'"
    " && d.meta.design === 'current'); return t.y; }"
)


def modes_text(page) -> str:
    return page.inner_text("#modes")


def api_modes(url: str, query: dict) -> dict:
    with urllib.request.urlopen(f"{url}api/modes?{urllib.parse.urlencode(query)}") as reply:
        return json.load(reply)


def set_parameter(page, name: str, value: float) -> None:
    before = modes_text(page)
    box = page.locator(f"input[id*='\"{name}\"']")
    box.fill(str(value))
    box.press("Enter")
    page.wait_for_function("t => document.querySelector('#modes').innerText !== t",
                           arg=before, timeout=20_000)


def test_moving_a_parameter_changes_the_plots_and_the_modes(app_server, tmp_path):
    host = urllib.parse.urlsplit(app_server).netloc
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            first = browser.new_page(viewport={"width": 1400, "height": 1000})
            other = browser.new_context().new_page()
            hosts = set()
            for page in (first, other):
                page.on("request", lambda r: hosts.add(urllib.parse.urlsplit(r.url).netloc))
                page.goto(app_server)
                page.wait_for_selector("#modes td", timeout=30_000)
            before_plot = first.evaluate(CURRENT_ACCELERATION)
            before_modes = modes_text(first)

            set_parameter(first, "clutch.stiffness", 800)
            after_plot = first.evaluate(CURRENT_ACCELERATION)
            assert len(after_plot) == len(before_plot)
            assert max(abs(a - b) for a, b in zip(after_plot, before_plot, strict=True)) > 0.01
            # the table shows the modes of the new design (the API's, 4 digits)
            expected = api_modes(app_server, {"clutch.stiffness": 800})
            rows = [r.split("\t") for r in modes_text(first).splitlines()[1:]]
            assert [r[1] for r in rows] == [m["name"] for m in expected["modes"]]
            assert_allclose([float(r[3]) for r in rows],
                            [m["natural_frequency_hz"] for m in expected["modes"]], rtol=1e-3)
            assert modes_text(first) != before_modes

            # a second session changes its own design only
            first_modes = modes_text(first)
            set_parameter(other, "driveshaft.damping", 400)
            assert modes_text(other) != before_modes
            assert modes_text(first) == first_modes
            assert first.locator("input[id*='\"driveshaft.damping\"']").input_value() == "200"
            assert other.locator("input[id*='\"clutch.stiffness\"']").input_value() == "500"
            assert first.evaluate(CURRENT_ACCELERATION) == after_plot

            shot = Path(os.environ.get("DRIVETRAIN_APP_SCREENSHOT", tmp_path / "app.png"))
            first.screenshot(path=str(shot))
            assert shot.read_bytes()[:4] == b"\x89PNG"

            first.click("#reset")
            first.wait_for_function("t => document.querySelector('#modes').innerText === t",
                                    arg=before_modes, timeout=20_000)
            assert first.locator("input[id*='\"clutch.stiffness\"']").input_value() == "500"
            assert hosts == {host}, f"the page fetched from {hosts - {host}}"
        finally:
            browser.close()
