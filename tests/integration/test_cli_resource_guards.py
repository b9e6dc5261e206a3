"""No run exhausts the machine or hangs: memory estimates, stiff models, dead schedulers.

Each refusal is one line on stderr with exit status 2, reached before any large
allocation or long wait. The memory limit is set through DRIVETRAIN_MEMORY_LIMIT
where the outcome must not depend on the machine running the tests.
"""

import http.server
import json
import socket
import threading
import time

import pytest
from numpy.testing import assert_allclose

from drivetrain.cli.main import main
from drivetrain.memory import MEMORY_LIMIT_VARIABLE, memory_limit

pytest.importorskip("distributed")

SWEEP = ["sweep", "--vary", "clutch.stiffness=300,700"]  # two variants


def run_main(capsys, *args):
    start = time.monotonic()
    rc = main([*map(str, args)])
    elapsed = time.monotonic() - start
    out, err = capsys.readouterr()
    return rc, out, err, elapsed


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# --- memory ---------------------------------------------------------------------------


def test_sweep_dt_1e_8_is_refused_above_the_limit(capsys, tmp_path, monkeypatch):
    """Guards against `sweep --dt 1e-8` with 2 variants taking 11.8 GB: the figures are
    taken from the event (1 s) to 5 s, 4e8 + 1 points of 8 bytes = 3.2 GB, which is all the
    sweep holds now; above a 2 GB limit it is refused and writes nothing."""
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "2GB")
    out = tmp_path / "s.parquet"
    rc, _, err, _ = run_main(capsys, *SWEEP, "--dt", "1e-8", "--out", out)
    assert rc == 2
    line = one_line(err)
    assert "400,000,001 points x 8 bytes" in line and "3.2 GB" in line
    assert "limit of 2.0 GB" in line and MEMORY_LIMIT_VARIABLE in line
    assert not out.exists()


@pytest.mark.parametrize("limit", ["16GB", None])
def test_sweep_dt_1e_9_is_refused(capsys, tmp_path, monkeypatch, limit):
    """Guards against `sweep --dt 1e-9` dying with a 37 GiB allocation traceback: 4e9 + 1
    figure points = 32 GB, refused by a set limit and by the machine's own (half its
    memory, or what is available)."""
    if limit is None:
        monkeypatch.delenv(MEMORY_LIMIT_VARIABLE, raising=False)
        if memory_limit().bytes >= 32.1e9:
            pytest.skip("this machine allows 32 GB")
    else:
        monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, limit)
    rc, _, err, _ = run_main(capsys, *SWEEP, "--dt", "1e-9", "--out", tmp_path / "s.parquet")
    assert rc == 2
    line = one_line(err)
    assert "4,000,000,001 points" in line and "32.0 GB" in line
    assert ("limit of 16.0 GB" if limit else "memory limit of") in line


def test_simulate_t_end_1e6_is_refused(capsys, monkeypatch):
    """Guards against `simulate --t-end 1e6` (1e9 samples at 1 ms) allocating arrays of
    100+ GB: refused with the machine's own limit, before integrating."""
    monkeypatch.delenv(MEMORY_LIMIT_VARIABLE, raising=False)
    if memory_limit().bytes >= 1e11:
        pytest.skip("this machine allows 100 GB")
    rc, out, err, _ = run_main(capsys, "simulate", "--t-end", "1e6")
    assert rc == 2 and out == ""
    line = one_line(err)
    assert "1,000,000,001 samples" in line and "memory limit of" in line
    size_gb = float(line.split("needs about ")[1].split(" GB")[0])
    assert size_gb >= 8 * 1_000_000_001 * 2 / 1e9  # time and the engine torque at least


# --- a stiff model --------------------------------------------------------------------


def test_simulate_a_very_stiff_clutch_finishes_near_the_driveshaft_model(capsys):
    """Guards against `simulate --set clutch.stiffness=1e9` running over 300 s in LSODA
    without output: the stiff model is integrated with Radau, and with so stiff a clutch
    the final values are those of the model without clutch compliance (rtol 1e-6 keeps
    the test short; the default 1e-8 takes a few thousand steps)."""
    common = ["--t-end", "1.5", "--rtol", "1e-6", "--json"]
    rc, out, err, _ = run_main(capsys, "simulate", "--set", "clutch.stiffness=1e9", *common)
    assert rc == 0, err
    stiff = json.loads(out)["final"]
    rc, out, err, _ = run_main(capsys, "simulate", "--model", "driveshaft", *common)
    assert rc == 0, err
    limit = json.loads(out)["final"]
    for key in ("engine_speed_rpm", "vehicle_speed_m_s", "engine_torque_nm"):
        assert_allclose(stiff[key], limit[key], rtol=1e-5, err_msg=key)
    assert_allclose(stiff["vehicle_acceleration_m_s2"], limit["vehicle_acceleration_m_s2"],
                    rtol=1e-4)
    assert abs(stiff["clutch_twist_deg"]) < 1e-5  # 9.5 deg at the nominal 500 N m/rad


# --- Dask scheduler addresses ---------------------------------------------------------


class _Peer:
    """A local TCP service that is not a Dask scheduler, in a thread."""

    def __init__(self, banner: bytes | None):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(4)
        self.banner = banner
        self.address = f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"
        self.accepted = []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.accepted.append(conn)
            if self.banner is not None:
                conn.sendall(self.banner)

    def close(self):
        self.sock.close()
        for c in self.accepted:
            c.close()


def _refused_address() -> str:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    return f"tcp://127.0.0.1:{port}"  # closed again: nothing listens there


def _sweep_on(capsys, tmp_path, address):
    out = tmp_path / "s.parquet"
    rc, _, err, elapsed = run_main(capsys, *SWEEP, "--out", out, "--scheduler", address)
    assert rc == 2
    assert not out.exists()
    return one_line(err), elapsed


def test_a_refused_scheduler_port_fails_at_once(capsys, tmp_path):
    """Guards against `--scheduler tcp://127.0.0.1:1` taking 22 s to fail (distributed
    retries a refused port until its timeout)."""
    address = _refused_address()
    line, elapsed = _sweep_on(capsys, tmp_path, address)
    assert address in line and "connection refused" in line
    assert elapsed < 10.0


@pytest.mark.parametrize(
    ("banner", "expected"),
    [
        (b"SSH-2.0-OpenSSH_9.6\r\n", "sent b'SSH-2.0-', not a Dask handshake"),
        (b"220 smtp.example.org ESMTP ready\r\n", "not a Dask handshake"),
        (None, "sent no Dask handshake within 5 s"),
    ],
    ids=["ssh-banner", "smtp-banner", "silent"],
)
def test_a_service_that_is_not_dask_is_rejected(capsys, tmp_path, banner, expected):
    """Guards against a peer that sends a banner (read as a frame length: an allocation
    traceback and a 40 s stall) or accepts and never answers (a hang)."""
    peer = _Peer(banner)
    try:
        line, elapsed = _sweep_on(capsys, tmp_path, peer.address)
    finally:
        peer.close()
    assert peer.address in line and expected in line
    assert elapsed < 12.0


def test_an_http_server_as_scheduler_is_rejected(capsys, tmp_path):
    """Guards against `python -m http.server` as scheduler hanging: a web server waits for
    the client's request, so no Dask handshake arrives."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        address = f"tcp://127.0.0.1:{server.server_address[1]}"
        line, elapsed = _sweep_on(capsys, tmp_path, address)
    finally:
        server.shutdown()
        server.server_close()
    assert "sent no Dask handshake" in line
    assert elapsed < 12.0


def test_a_malformed_port_is_one_line(capsys, tmp_path):
    line, _ = _sweep_on(capsys, tmp_path, "tcp://127.0.0.1:80x")
    assert "port '80x' is not a number" in line
