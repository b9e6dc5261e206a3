"""The study app: its server and JSON API against the command line's own results, and
the page in a real browser.

One server (the ``app_server`` fixture) serves every test here, so that its model's
kernel is compiled once.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import urllib.error
import urllib.parse
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cli_helpers import run_command
from drivetrain.cli.main import main

pytest.importorskip("flask", reason="the app needs the app extra (flask, plotly)")


def get(url: str, path: str, query=(), timeout: float = 60) -> tuple[int, dict | str]:
    """(status, JSON document or text) of a GET."""
    full = url.rstrip("/") + path + ("?" + urllib.parse.urlencode(query) if query else "")
    try:
        with urllib.request.urlopen(full, timeout=timeout) as reply:
            status, body, kind = reply.status, reply.read().decode(), reply.headers["Content-Type"]
    except urllib.error.HTTPError as exc:
        status, body, kind = exc.code, exc.read().decode(), exc.headers["Content-Type"]
    return status, json.loads(body) if kind.startswith("application/json") else body


def read_csv(path: Path) -> dict[str, np.ndarray]:
    header, *rows = path.read_text().splitlines()
    data = np.array([[float(v) for v in row.split(",")] for row in rows])
    return {name: data[:, i] for i, name in enumerate(header.split(","))}


@pytest.mark.parametrize("query, options", [
    ({"clutch.stiffness": 800}, ["--set", "clutch.stiffness=800"]),
    ({"maneuver": "tip-out", "t_step": 0.5, "t_end": 2.0, "driveshaft.damping": 400},
     ["--maneuver", "tip-out", "--t-step", "0.5", "--t-end", "2", "--set",
      "driveshaft.damping=400"]),
])
def test_api_simulate_has_the_columns_and_metrics_of_the_cli(app_server, tmp_path, capsys,
                                                              query, options):
    status, doc = get(app_server, "/api/simulate", query)
    assert status == 200
    out = tmp_path / "run.csv"
    rc, stdout, _ = run_command(capsys, "simulate", *options, "--out", out, "--json")
    assert rc == 0
    expected = read_csv(out)
    assert list(doc["columns"]) == list(expected)
    for name, values in expected.items():
        # the app's compiled kernel against scipy's LSODA, both at rtol 1e-8; the CSV
        # keeps 9 digits
        assert_allclose(doc["columns"][name], values, rtol=1e-5,
                        atol=1e-5 * np.max(np.abs(values)), err_msg=name)
    metrics = json.loads(stdout)["metrics"]
    assert doc["metrics"].keys() == metrics.keys()
    for key in ("reference_acceleration", "first_peak_acceleration", "first_cycle_peak_to_peak",
                "shuffle_frequency", "damping_ratio", "vdv"):
        assert_allclose(doc["metrics"][key], metrics[key], rtol=1e-4, err_msg=key)


def test_api_launch_is_the_cli_launch(app_server, tmp_path, capsys):
    """A launch runs with a slipping clutch in the app as on the command line."""
    query = {"maneuver": "launch", "v0": 0, "t_end": 3.0}
    status, doc = get(app_server, "/api/simulate", query)
    assert status == 200 and doc["metrics"] is None
    out = tmp_path / "launch.csv"
    rc, _, _ = run_command(capsys, "simulate", "--maneuver", "launch", "--v0", "0", "--t-end",
                           "3", "--out", out)
    assert rc == 0
    for name, values in read_csv(out).items():
        assert_allclose(doc["columns"][name], values, rtol=1e-6,
                        atol=1e-6 * np.max(np.abs(values)), err_msg=name)


@pytest.mark.parametrize("query, options", [
    ({"clutch.stiffness": 800, "gear": 2}, ["--set", "clutch.stiffness=800", "--gear", "2"]),
    # lash: the modes in the regime of steady motion, gearbox lash two states more
    ({"lash": "gearbox=0.03"}, ["--lash", "gearbox=0.03"]),
    # downhill at 40 m/s the drag carries the lash onto its drive flank (at 5 m/s the
    # coast flank)
    ({"lash": "driveshaft=0.05", "vehicle.grade": -0.03, "v0": 40},
     ["--lash", "driveshaft=0.05", "--set", "vehicle.grade=-0.03", "--v0", "40"]),
])
def test_api_modes_is_the_json_of_drivetrain_modes(app_server, capsys, query, options):
    status, doc = get(app_server, "/api/modes", query)
    assert status == 200
    rc, out, _ = run_command(capsys, "modes", "--json", *options)
    expected = json.loads(out)
    assert doc.get("regimes") == expected.get("regimes")
    assert doc["model"] == expected["model"]
    assert [m["name"] for m in doc["modes"]] == [m["name"] for m in expected["modes"]]
    for got, want in zip(doc["modes"], expected["modes"], strict=True):
        assert got.keys() == want.keys()
        assert_allclose(got["natural_frequency_hz"], want["natural_frequency_hz"], rtol=1e-9)
        assert_allclose(got["damping_ratio"], want["damping_ratio"], rtol=1e-9)


@pytest.mark.parametrize("query, options", [
    ({"clutch.stiffness": -1}, ["--set", "clutch.stiffness=-1"]),
    ({"clutch.stifness": 800}, ["--set", "clutch.stifness=800"]),
    ({"clutch.stiffness": "2*400"}, ["--set", "clutch.stiffness=2*400"]),
    ({"clutch.stiffness": "__import__('os')"}, ["--set", "clutch.stiffness=__import__('os')"]),
    ({"gear": 3}, ["--gear", "3"]),
    ({"t_step": 2, "t_end": 1}, ["--t-step", "2", "--t-end", "1"]),
    ({"lash": "axle=0.1"}, ["--lash", "axle=0.1"]),
])
def test_bad_parameters_are_http_400_with_the_cli_message(app_server, capsys, query, options):
    status, doc = get(app_server, "/api/simulate", query)
    rc, _, err = run_command(capsys, "simulate", *options)
    assert status == 400 and rc == 2
    assert err == f"drivetrain simulate: error: {doc['error']}\n"


def test_values_must_be_numbers(app_server):
    """Guards against a query value reaching anything but a number parser."""
    for query in ({"throttle": "50+50"}, {"v0": "nan"}, {"clutch.stiffness": "inf"}):
        status, doc = get(app_server, "/api/simulate", query)
        assert status == 400
        assert "number" in doc["error"] or "finite" in doc["error"]


def test_twenty_concurrent_requests_all_succeed(app_server):
    from drivetrain.cli.modes_cmd import modes_document
    from drivetrain.models import build_model

    stiffness = np.linspace(300.0, 1200.0, 10)
    jobs = [("/api/modes", {"clutch.stiffness": k}) for k in stiffness]
    jobs += [("/api/simulate", {"clutch.stiffness": k, "t_end": 2.0}) for k in stiffness]
    with ThreadPoolExecutor(max_workers=20) as pool:
        replies = list(pool.map(lambda job: get(app_server, *job), jobs))
    assert [status for status, _ in replies] == [200] * 20
    for k, (_, doc) in zip(stiffness, replies[:10], strict=True):
        expected = modes_document(build_model(overrides={"clutch.stiffness": k}))
        assert_allclose([m["natural_frequency_hz"] for m in doc["modes"]],
                        [m["natural_frequency_hz"] for m in expected["modes"]], rtol=1e-9)
    # each simulation answers its own design: the shuffle frequency of the metrics
    # follows the modes of that design
    for (_, modes_doc), (_, sim) in zip(replies[:10], replies[10:], strict=True):
        shuffle = next(m for m in modes_doc["modes"] if m["name"] == "shuffle")
        assert_allclose(sim["metrics"]["shuffle_frequency"], shuffle["natural_frequency_hz"],
                        rtol=0.05)


def test_the_page_loads_nothing_from_outside(app_server):
    status, page = get(app_server, "/")
    assert status == 200 and 'id="time-plots"' in page
    assert not re.search(r"https?://", page), "the page names an external URL"
    sources = re.findall(r'<(?:script|link)[^>]*(?:src|href)="([^"]+)"', page)
    assert sources, "the page loads its scripts"
    for src in sources:
        assert src.startswith("/") and not src.startswith("//"), src
        with urllib.request.urlopen(app_server.rstrip("/") + src, timeout=30) as reply:
            assert reply.status == 200


def test_the_server_listens_on_the_given_host_only(app_server):
    port = urllib.parse.urlsplit(app_server).port
    table = Path("/proc/net/tcp")
    if not table.exists():
        pytest.skip("no /proc/net/tcp to read the listening address from")
    listening = [line.split()[1] for line in table.read_text().splitlines()[1:]
                 if line.split()[3] == "0A"]  # state LISTEN
    assert f"0100007F:{port:04X}" in listening  # 127.0.0.1, little-endian
    assert f"00000000:{port:04X}" not in listening  # not every address


def test_the_design_toml_loads_as_the_same_design(tmp_path, capsys):
    from drivetrain.app import Study

    study = Study()
    req = study.request({"clutch.stiffness": "800", "vehicle.mass": "1500"})
    path = tmp_path / "design.toml"
    path.write_text(study.vehicle_toml(req))
    rc, out, _ = run_command(capsys, "modes", "--json", "--vehicle", path)
    assert rc == 0
    rc, ref, _ = run_command(capsys, "modes", "--json", "--set", "clutch.stiffness=800", "--set",
                     "vehicle.mass=1500")
    assert_allclose([m["natural_frequency_hz"] for m in json.loads(out)["modes"]],
                    [m["natural_frequency_hz"] for m in json.loads(ref)["modes"]], rtol=1e-12)


def test_the_csv_download_is_the_cli_csv(tmp_path, capsys):
    from drivetrain.app import Study

    study = Study()
    got = tmp_path / "app.csv"
    got.write_text(study.csv_text(study.request({"clutch.damping": "20", "t_end": "2"})))
    want = tmp_path / "cli.csv"
    rc, _, _ = run_command(capsys, "simulate", "--set", "clutch.damping=20", "--t-end", "2",
                   "--out", want)
    assert rc == 0
    assert got.read_text().splitlines()[0] == want.read_text().splitlines()[0]
    a, b = read_csv(got), read_csv(want)
    for name in b:
        assert_allclose(a[name], b[name], rtol=1e-5, atol=1e-5 * np.max(np.abs(b[name])))


def test_the_page_update_compares_with_the_baseline():
    from drivetrain.app import Study
    from drivetrain.app.page import page_update
    from drivetrain.cli.modes_cmd import modes_document
    from drivetrain.models import build_model

    study = Study()

    def baseline_of(req, part):
        base = study.request({"maneuver": req.maneuver})
        return study.simulate(base)[1] if part == "response" else study.analysis(base)

    out = page_update(study, [("driveshaft.damping", 400.0)], baseline_of)
    assert out["error"] == ""
    rows = {row[0]: row for row in out["metrics"]}
    _, base_json, _ = _json_run(["simulate", "--json"])
    _, cur_json, _ = _json_run(["simulate", "--json", "--set", "driveshaft.damping=400"])
    want = cur_json["metrics"]["damping_ratio"] - base_json["metrics"]["damping_ratio"]
    assert_allclose(float(rows["damping_ratio"][4].split()[0]), want, rtol=1e-3)
    bad = page_update(study, [("driveshaft.damping", -1.0)], baseline_of)
    assert bad["error"].startswith("driveshaft.damping = -1.0 is not allowed")
    # the analysis part: the modes of the design against those of the baseline
    modes = page_update(study, [("driveshaft.damping", 400.0)], baseline_of, "analysis")
    shuffle = next(r for r in modes["modes"] if r[1] == "shuffle")
    expected = modes_document(build_model(overrides={"driveshaft.damping": 400.0}))
    want = next(m for m in expected["modes"] if m["name"] == "shuffle")
    assert_allclose(float(shuffle[4]), want["damping_ratio"], rtol=1e-3)
    base = next(m for m in modes_document(build_model())["modes"] if m["name"] == "shuffle")
    assert_allclose(float(shuffle[6]), base["damping_ratio"], rtol=1e-3)


def test_the_page_parts_plot_what_the_api_simulates(app_server):
    """The page's own requests: the plotted current design is the run of
    /api/simulate (every k-th sample), the modes table that of /api/modes."""
    query = {"driveshaft.damping": 400, "t_end": 2.0}
    status, doc = get(app_server, "/api/page/response", query)
    assert status == 200 and doc["error"] == ""
    trace = next(t for t in doc["time"]["data"]
                 if t["meta"] == {"output": "vehicle_acceleration", "design": "current"})
    _, sim = get(app_server, "/api/simulate", query)
    time = np.array(sim["columns"]["time_s"])
    k = round(trace["x"][1] / (time[1] - time[0]))
    assert_allclose(trace["x"], time[::k], rtol=1e-12)
    assert_allclose(trace["y"], sim["columns"]["vehicle_acceleration_m_s2"][::k], rtol=1e-9)
    assert any(t["meta"]["design"] == "baseline" for t in doc["time"]["data"])
    status, doc = get(app_server, "/api/page/analysis", query)
    _, modes = get(app_server, "/api/modes", query)
    assert status == 200
    assert [row[1] for row in doc["modes"]] == [m["name"] for m in modes["modes"]]
    assert_allclose([float(row[3]) for row in doc["modes"]],
                    [m["natural_frequency_hz"] for m in modes["modes"]], rtol=1e-3)


@pytest.mark.parametrize("path", ["/api/page/response", "/api/page/analysis", "/api/csv",
                                  "/api/toml"])
def test_the_page_requests_refuse_a_bad_design_with_the_cli_message(app_server, capsys, path):
    status, doc = get(app_server, path, {"clutch.stiffness": -1})
    rc, _, err = run_command(capsys, "simulate", "--set", "clutch.stiffness=-1")
    assert status == 400 and rc == 2
    assert err == f"drivetrain simulate: error: {doc['error']}\n"


def test_an_unknown_page_part_is_not_found(app_server):
    status, doc = get(app_server, "/api/page/everything")
    assert status == 404 and "expected response or analysis" in doc["error"]


def test_the_downloads_are_the_cli_csv_and_a_loadable_toml(app_server, tmp_path, capsys):
    query = {"clutch.damping": 20, "t_end": 2.0}
    url = app_server.rstrip("/") + "/api/csv?" + urllib.parse.urlencode(query)
    with urllib.request.urlopen(url, timeout=60) as reply:
        assert reply.headers["Content-Disposition"] == (
            'attachment; filename="clutch-driveshaft_tip-in.csv"')
        (tmp_path / "app.csv").write_bytes(reply.read())
    want = tmp_path / "cli.csv"
    rc, _, _ = run_command(capsys, "simulate", "--set", "clutch.damping=20", "--t-end", "2",
                           "--out", want)
    assert rc == 0
    a, b = read_csv(tmp_path / "app.csv"), read_csv(want)
    assert list(a) == list(b)
    for name in b:
        assert_allclose(a[name], b[name], rtol=1e-5, atol=1e-5 * np.max(np.abs(b[name])))
    status, text = get(app_server, "/api/toml", query)
    assert status == 200
    (tmp_path / "design.toml").write_text(text)
    rc, out, _ = run_command(capsys, "modes", "--json", "--vehicle", tmp_path / "design.toml")
    _, ref, _ = run_command(capsys, "modes", "--json", "--set", "clutch.damping=20")
    assert rc == 0
    assert_allclose([m["damping_ratio"] for m in json.loads(out)["modes"]],
                    [m["damping_ratio"] for m in json.loads(ref)["modes"]], rtol=1e-12)


def _json_run(args):
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(args)
    return rc, json.loads(buf.getvalue()), ""


@pytest.mark.parametrize("args, text", [
    (["--port", "70000"], "--port 70000: expected a port number from 0 to 65535"),
    (["--set", "clutch.stifness=1"], "unknown parameter 'clutch.stifness'"),
    (["--model", "chain.toml"], "the app studies a named model"),
])
def test_app_refuses_bad_options_in_one_line(capsys, args, text):
    rc, out, err = run_command(capsys, "app", "--no-open", *args)
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and text in err and "Traceback" not in err


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="no system Chromium (Debian package 'chromium'; .ci/run installs it)"
)

# the current design's vehicle acceleration as plotted (each trace names its output and
# design in its meta)
CURRENT_ACCELERATION = (
    "() => { const g = document.getElementById('time-plots');"
    " const t = g.data.find(d => d.meta.output === 'vehicle_acceleration'"
    " && d.meta.design === 'current'); return t.y; }"
)


# true once the time plot holds the current design (the page's two requests answer in
# either order: the modes table may be there first)
PLOTTED = (
    "() => { const g = document.getElementById('time-plots');"
    " return !!(g.data && g.data.some(d => d.meta && d.meta.design === 'current')); }"
)


def modes_text(page) -> str:
    return page.inner_text("#modes")


def set_parameter(page, name: str, value: float) -> None:
    """Type a value into a parameter's box and wait for the modes table and the time plot
    (two requests) to change."""
    before, plotted = modes_text(page), page.evaluate(CURRENT_ACCELERATION)
    box = page.locator(f"input[name='{name}']")
    box.fill(str(value))
    box.press("Enter")
    page.wait_for_function("t => document.querySelector('#modes').innerText !== t",
                           arg=before, timeout=20_000)
    page.wait_for_function(
        f"s => Math.abs(({CURRENT_ACCELERATION})().reduce((a, b) => a + b, 0) - s) > 1e-9",
        arg=sum(plotted), timeout=20_000)


@needs_chromium
def test_in_a_browser_moving_a_parameter_changes_the_plots_and_the_modes(app_server, tmp_path):
    """In a real browser: Playwright driving the system's Chromium.

    Playwright's own browser download is not used: the test passes the executable of
    the system's ``chromium`` (the Debian package, which ``.ci/run`` installs) and
    skips only where there is none. ``DRIVETRAIN_APP_SCREENSHOT=docs/app.png`` keeps
    the screenshot it takes (the README's picture).
    """
    sync_api = pytest.importorskip("playwright.sync_api", reason="needs playwright (dev extra)")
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
                page.wait_for_function(PLOTTED, timeout=30_000)
            before_plot = first.evaluate(CURRENT_ACCELERATION)
            before_modes = modes_text(first)
            # the key says which line is which
            assert "Twists: clutch twist solid, driveshaft twist dashed" in first.inner_text(
                "#time-key")

            set_parameter(first, "clutch.stiffness", 800)
            after_plot = first.evaluate(CURRENT_ACCELERATION)
            assert len(after_plot) == len(before_plot)
            assert max(abs(a - b) for a, b in zip(after_plot, before_plot, strict=True)) > 0.01
            # the table shows the modes of the new design (the API's, 4 digits)
            _, expected = get(app_server, "/api/modes", {"clutch.stiffness": 800})
            rows = [r.split("\t") for r in modes_text(first).splitlines()[1:]]
            assert [r[1] for r in rows] == [m["name"] for m in expected["modes"]]
            assert_allclose([float(r[3]) for r in rows],
                            [m["natural_frequency_hz"] for m in expected["modes"]], rtol=1e-3)
            assert modes_text(first) != before_modes

            # the download button saves the current design's run
            with first.expect_download() as download:
                first.click("#download-csv")
            assert download.value.suggested_filename == "clutch-driveshaft_tip-in.csv"
            saved = read_csv(Path(download.value.path()))
            _, run = get(app_server, "/api/simulate", {"clutch.stiffness": 800})
            assert_allclose(saved["vehicle_acceleration_m_s2"],
                            run["columns"]["vehicle_acceleration_m_s2"], rtol=1e-6, atol=1e-8)

            # a second session changes its own design only
            first_modes = modes_text(first)
            set_parameter(other, "driveshaft.damping", 400)
            assert modes_text(other) != before_modes
            assert modes_text(first) == first_modes
            assert first.locator("input[name='driveshaft.damping']").input_value() == "200"
            assert other.locator("input[name='clutch.stiffness']").input_value() == "500"
            assert first.evaluate(CURRENT_ACCELERATION) == after_plot

            shot = Path(os.environ.get("DRIVETRAIN_APP_SCREENSHOT", tmp_path / "app.png"))
            first.screenshot(path=str(shot))
            assert shot.read_bytes()[:4] == b"\x89PNG"

            # lash on and a tip-out: the run crosses the free play. The first lash run
            # of a cache directory derives the clutch phases and their linearisation
            # (a minute on a loaded 2-core machine): done here first, one request at a
            # time, so that a failure shows the server's message.
            lash = {"lash": "driveshaft=0.05", "maneuver": "tip-out"}
            for part in ("response", "analysis"):
                status, doc = get(app_server, f"/api/page/{part}", lash, timeout=300)
                assert status == 200 and not doc["error"], doc
            first.check("#lash_on")
            first.select_option("#maneuver", "tip-out")
            first.wait_for_function(
                "() => /tip-out.*lash at driveshaft 0.05 rad, [1-9]\\d* regime changes/"
                ".test(document.getElementById('summary').innerText)"
                " || document.getElementById('error').innerText !== ''", timeout=120_000)
            assert first.inner_text("#error") == ""
            assert "regime changes" in first.inner_text("#summary")

            first.click("#reset")
            first.wait_for_function("t => document.querySelector('#modes').innerText === t",
                                    arg=before_modes, timeout=20_000)
            first.wait_for_function(f"y => ({CURRENT_ACCELERATION})()[200] === y",
                                    arg=before_plot[200], timeout=20_000)
            assert first.locator("input[name='clutch.stiffness']").input_value() == "500"
            assert not first.is_checked("#lash_on")
            assert first.input_value("#maneuver") == "tip-in"
            assert "regime changes" not in first.inner_text("#summary")
            assert hosts == {host}, f"the page fetched from {hosts - {host}}"
        finally:
            browser.close()
