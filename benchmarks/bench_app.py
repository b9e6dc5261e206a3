"""Benchmark: how fast the study app answers a control change, against the command line.

Starts ``drivetrain app --no-open --port 0`` (the five-state ``clutch-driveshaft``
model, textbook set) in its own process, waits for it to listen (the kernel is
compiled then, once per cache directory), and times, each with a new parameter value
so that nothing is answered from a result cache:

* ``GET /api/simulate`` (a 5 s tip-in, 5001 samples of every CSV column, and the
  metrics) and ``GET /api/modes``, over HTTP, warm;
* a control change in the page, in the system's Chromium driven by Playwright, from
  pressing Enter in a parameter box until the time plot is redrawn (plotly's
  ``afterplot``), and until both plots are and the modes table shows the new design
  (the page's two requests, the JSON of two figures and three tables, and the
  drawing); left out where there is no Chromium or no playwright;
* the server's share of a control change, in this process: both parts' work
  (``/api/page/response`` and ``/api/page/analysis``) and their JSON.

Baselines in the same run: a ``drivetrain simulate --json`` process for a new
``--set`` value (what answering by the command line costs) and one LSODA run of the
same tip-in in this process (``simulate`` with the scipy backend on the model's
numeric system, metrics included).

Targets: the page updates in under 200 ms and ``/api/simulate`` answers in under
100 ms warm, on 2 cores.

Run with ``python benchmarks/bench_app.py [--repeat 15]``.
"""

from __future__ import annotations

import argparse
import json
import os
import queue
import shutil
import statistics
import subprocess
import sys
import threading
import time
import urllib.request


def start_server():
    proc = subprocess.Popen(
        [sys.executable, "-m", "drivetrain.cli.main", "app", "--no-open", "--port", "0"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(x) for x in proc.stderr], daemon=True).start()
    line = lines.get(timeout=300)
    if not line.startswith("drivetrain app: serving"):
        proc.kill()
        raise SystemExit(f"the app did not start: {line}")
    return proc, line.split()[3]


def timed_get(url: str) -> float:
    t = time.perf_counter()
    with urllib.request.urlopen(url, timeout=60) as reply:
        reply.read()
    return time.perf_counter() - t


def api_times(base: str, path: str, repeat: int, offset: float) -> list[float]:
    timed_get(f"{base}{path}?clutch.stiffness={offset}")  # warm: first request of the kind
    return [timed_get(f"{base}{path}?clutch.stiffness={offset + k + 1}") for k in range(repeat)]


# the time at which each graph last finished drawing (plotly's afterplot event)
HOOK = """() => { window.__drawn = {};
  for (const id of ['time-plots', 'bode-plot']) {
    const g = document.getElementById(id);
    g.on('plotly_afterplot', () => { window.__drawn[id] = performance.now(); });
  } }"""
DRAWN = ("t => ['time-plots', 'bode-plot'].every(id => (window.__drawn[id] || 0) > t)"
         " && document.querySelector('#modes').innerText !== window.__modes")


def browser_times(base: str, repeat: int) -> tuple[list[float], list[float]] | str:
    """(until the time plot is redrawn, until both plots are redrawn and the modes
    table shows the new design) [s], from pressing Enter in a parameter box."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        return "no system Chromium"
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return "no playwright"
    plots, pages = [], []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(base)
        page.wait_for_selector("#modes td", timeout=60_000)
        page.wait_for_function(
            "() => ['time-plots', 'bode-plot'].every(id => { const g = document.getElementById("
            "id); return !!(g.data && g.data.length); })",
            timeout=60_000)
        page.evaluate(HOOK)
        box = page.locator("input[name='clutch.stiffness']")
        for k in range(repeat + 1):
            box.fill(str(600 + 10 * k))
            t0 = page.evaluate("() => { window.__modes = document.querySelector('#modes')"
                               ".innerText; return performance.now(); }")
            box.press("Enter")
            page.wait_for_function(DRAWN, arg=t0, timeout=20_000, polling="raf")
            drawn = page.evaluate("() => window.__drawn")
            if k:  # the first change warms the page's plotting
                plots.append((drawn["time-plots"] - t0) / 1e3)
                pages.append((max(drawn.values()) - t0) / 1e3)
        browser.close()
    return plots, pages


def server_times(repeat: int) -> list[float]:
    """The server's share of a control change: both parts' work and their JSON."""
    from drivetrain.app import Study, create_app
    from drivetrain.app.page import _json_safe, page_update

    study = Study()
    create_app(study)  # warms the kernels as the server does

    def baseline_of(req, part, cache={}):  # noqa: B006 - one baseline per part
        if part not in cache:
            cache[part] = (study.simulate(req)[1] if part == "response"
                           else study.analysis(req))
        return cache[part]

    out = []
    for k in range(repeat + 1):
        query = [("clutch.stiffness", 610.0 + 10 * k)]
        t = time.perf_counter()
        for part in ("response", "analysis"):
            json.dumps(_json_safe(page_update(study, query, baseline_of, part)))
        if k:
            out.append(time.perf_counter() - t)
    return out


def cli_times(repeat: int) -> list[float]:
    out = []
    for k in range(repeat):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "drivetrain.cli.main", "simulate", "--json",
                        "--set", f"clutch.stiffness={700 + k}"], check=True,
                       stdout=subprocess.DEVNULL)
        out.append(time.perf_counter() - t)
    return out


def lsoda_times(repeat: int) -> list[float]:
    from drivetrain.models import build_model
    from drivetrain.simulation import TipIn, simulate

    out = []
    for k in range(repeat + 1):
        model = build_model(overrides={"clutch.stiffness": 900.0 + k}).numeric
        t = time.perf_counter()
        simulate(model, TipIn(), v0=5.0, t_end=5.0, rtol=1e-8).metrics.to_dict()
        if k:
            out.append(time.perf_counter() - t)
    return out


def row(label: str, times: list[float] | str, baseline: float | None = None) -> None:
    if isinstance(times, str):
        print(f"{label:44s} skipped ({times})")
        return
    med = statistics.median(times)
    ratio = f"   {baseline / med:7.1f}x faster than the CLI" if baseline else ""
    print(f"{label:44s} median {1e3 * med:8.1f} ms  max {1e3 * max(times):8.1f} ms{ratio}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=15)
    args = p.parse_args(argv)
    print(f"cores: {os.cpu_count()}, python {sys.version.split()[0]}")
    t = time.perf_counter()
    proc, base = start_server()
    print(f"server up in {time.perf_counter() - t:.1f} s at {base}")
    try:
        sim = api_times(base, "api/simulate", args.repeat, 500.0)
        modes = api_times(base, "api/modes", args.repeat, 800.0)
        page = browser_times(base, args.repeat)
        with urllib.request.urlopen(f"{base}api/simulate?clutch.stiffness=777") as reply:
            samples = len(json.load(reply)["columns"]["time_s"])
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    cli = cli_times(max(3, args.repeat // 5))
    lsoda = lsoda_times(args.repeat)
    cli_med = statistics.median(cli)
    print(f"\nclutch-driveshaft tip-in to 5 s, {samples} samples, a new clutch.stiffness "
          "each time")
    row("baseline: drivetrain simulate --json process", cli)
    row("baseline: one LSODA run + metrics (in process)", lsoda)
    row("GET /api/simulate (warm)", sim, cli_med)
    row("GET /api/modes (warm)", modes, cli_med)
    if isinstance(page, str):
        row("page: control change until redrawn", page)
    else:
        row("page: control change until the time plot is redrawn", page[0], cli_med)
        row("page: control change until every plot and table is", page[1], cli_med)
    row("server share of a control change (in process)", server_times(args.repeat), cli_med)
    ratio = statistics.median(lsoda) / statistics.median(sim)
    print(f"\nLSODA run / GET /api/simulate: {ratio:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
