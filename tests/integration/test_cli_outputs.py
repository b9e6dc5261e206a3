"""Output files of the commands: checked before computing, written atomically, kept on failure.

Every command that writes a file checks it before any computing (a known
extension, a folder that exists and takes a new file, not a folder itself) and
exits with status 2 and one line otherwise. A file is written to a temporary
name beside it and renamed, so an earlier file at that path, and the files a
command wrote before a later one failed, are kept. SIGINT and SIGTERM remove the
temporary file in flight, print one line and exit with 130 and 143.
"""

import errno
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

import drivetrain.cli.bode_cmd
import drivetrain.cli.simulate_cmd
import drivetrain.cli.sweep_cmd
import drivetrain.models
import drivetrain.report.build
import drivetrain.simulation.result
import drivetrain.sweep
from cli_helpers import run_command
from drivetrain.io import atomic_output, temporaries
from drivetrain.linear import modes
from drivetrain.models import build_model

EARLIER = b"an earlier result that took minutes\n\x00\xff"
SWEEP = ["sweep", "--vary", "vehicle.mass=1000,1300", "--t-end", "2"]


def listing(folder):
    return sorted(os.listdir(folder))


@pytest.fixture
def no_computing(monkeypatch):
    """Make every command's computing fail loudly: the checks must come before it."""

    def computed(*args, **kwargs):
        raise AssertionError("the command computed before checking its outputs")

    monkeypatch.setattr(drivetrain.cli.simulate_cmd, "simulate_from_args", computed)
    monkeypatch.setattr(drivetrain.cli.sweep_cmd, "_target", computed)
    monkeypatch.setattr(drivetrain.sweep, "run_sweep", computed)
    monkeypatch.setattr(drivetrain.cli.bode_cmd, "model_from_args", computed)
    monkeypatch.setattr(drivetrain.models, "build_model", computed)
    monkeypatch.setattr(drivetrain.report.build, "compute_report", computed)


def test_sweep_with_an_unknown_figure_format_keeps_the_earlier_table(tmp_path, capsys,
                                                                      no_computing):
    """Guards against the lost result: ``--out keep.parquet --plot fig.xyz`` replaced the
    table, failed on the figure with a traceback, then deleted the new table."""
    keep = tmp_path / "keep.parquet"
    keep.write_bytes(EARLIER)
    rc, out, err = run_command(capsys, *SWEEP, "--out", keep, "--plot", tmp_path / "fig.xyz")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"drivetrain sweep: error: --plot '{tmp_path / 'fig.xyz'}': "
                          "unknown extension '.xyz'; expected one of ")
    assert all(f" {ext}," in err for ext in (".eps", ".pdf", ".png", ".ps", ".svg"))
    assert keep.read_bytes() == EARLIER
    assert listing(tmp_path) == ["keep.parquet"]


def _cases(tmp):
    """(arguments, text of the one-line message) of outputs refused before computing."""
    (tmp / "plain").write_bytes(EARLIER)  # a file where a folder is expected
    (tmp / "folder.csv").mkdir()
    return {
        "sweep heatmap format": ([*SWEEP, "--vary", "clutch.damping=5,9", "--out",
                                  tmp / "s.parquet", "--heatmap", tmp / "h.xyz"],
                                 "--heatmap '{tmp}/h.xyz': unknown extension '.xyz'"),
        "sweep table format": ([*SWEEP, "--out", tmp / "s.txt"],
                               "--out '{tmp}/s.txt': unknown extension '.txt'; expected one "
                               "of .csv, .parquet"),
        "sweep no extension": ([*SWEEP, "--out", tmp / "s"],
                               "--out '{tmp}/s' has no extension; expected one of .csv, "
                               ".parquet"),
        "sweep under a file": ([*SWEEP, "--out", tmp / "plain" / "s.parquet"],
                               "'{tmp}/plain' is not a folder"),
        "sweep into /proc": ([*SWEEP, "--out", "/proc/s.parquet"],
                             "--out '/proc/s.parquet': cannot write in folder '/proc'"),
        "simulate figure format": (["simulate", "--plot", tmp / "fig.xyz"],
                                   "--plot '{tmp}/fig.xyz': unknown extension '.xyz'"),
        "simulate table format": (["simulate", "--out", tmp / "o.parquet"],
                                  "--out '{tmp}/o.parquet': unknown extension '.parquet'; "
                                  "expected one of .csv"),
        "simulate into a folder": (["simulate", "--out", tmp / "folder.csv"],
                                   "--out '{tmp}/folder.csv' is a folder"),
        "simulate into a device": (["simulate", "--out", "/dev/null"],
                                   "--out '/dev/null' exists and is not a regular file"),
        "simulate figure under a file": (["simulate", "--plot", tmp / "plain" / "f.png"],
                                         "'{tmp}/plain' is not a folder"),
        "bode table format": (["bode", "--csv", tmp / "b.tsv"],
                              "--csv '{tmp}/b.tsv': unknown extension '.tsv'"),
        "bode figure format": (["bode", "--plot", tmp / "b.xyz"],
                               "--plot '{tmp}/b.xyz': unknown extension '.xyz'"),
        "campbell figure format": (["campbell", "--plot", tmp / "c.xyz"],
                                   "--plot '{tmp}/c.xyz': unknown extension '.xyz'"),
        "report under a file": (["report", "--out", tmp / "plain" / "r"],
                                "--out '{tmp}/plain/r': '{tmp}/plain' is not a folder"),
        "report into /proc": (["report", "--out", "/proc/r"],
                              "--out '/proc/r': cannot write in folder '/proc'"),
    }


CASES = [
    "sweep heatmap format", "sweep table format", "sweep no extension", "sweep under a file",
    "sweep into /proc", "simulate figure format", "simulate table format",
    "simulate into a folder", "simulate into a device", "simulate figure under a file",
    "bode table format", "bode figure format", "campbell figure format",
    "report under a file", "report into /proc",
]


@pytest.mark.parametrize("case", CASES)
def test_outputs_are_refused_before_computing(case, tmp_path, capsys, no_computing):
    if "/proc" in case and not sys.platform.startswith("linux"):
        pytest.skip("/proc is Linux's")
    args, message = _cases(tmp_path)[case]
    before = listing(tmp_path)
    rc, out, err = run_command(capsys, *args)
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"drivetrain {args[0]}: error: "), err
    assert message.format(tmp=tmp_path) in err, err
    assert listing(tmp_path) == before
    assert (tmp_path / "plain").read_bytes() == EARLIER


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0,
                    reason="root writes into a read-only folder; the /proc cases cover the "
                    "probe then")
def test_read_only_folder_is_refused_before_computing(tmp_path, capsys, no_computing):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        rc, _, err = run_command(capsys, "simulate", "--out", folder / "o.csv")
    finally:
        folder.chmod(0o755)
    assert rc == 2 and err.count("\n") == 1
    assert f"cannot write in folder '{folder}' (Permission denied)" in err
    assert listing(folder) == []


def test_figure_format_matplotlib_cannot_write_here_is_refused(tmp_path, capsys, no_computing,
                                                               monkeypatch):
    """A format on matplotlib's list that fails on this machine (pgf without its TeX)."""
    import shutil

    import matplotlib

    missing = [tex for tex in ("xelatex", "lualatex", "pdflatex") if shutil.which(tex) is None]
    if not missing:
        pytest.skip("every TeX system of the pgf backend is installed")
    monkeypatch.setitem(matplotlib.rcParams, "pgf.texsystem", missing[0])
    rc, _, err = run_command(capsys, "simulate", "--plot", tmp_path / "fig.pgf")
    assert rc == 2 and err.count("\n") == 1
    assert f"--plot '{tmp_path / 'fig.pgf'}': cannot write pgf figures here" in err
    assert f"{missing[0]!r} not found" in err
    assert listing(tmp_path) == []


def test_sweep_out_csv_writes_a_csv_table(tmp_path, capsys):
    """Guards against ``sweep --out s.csv`` writing Parquet under a .csv name."""
    path = tmp_path / "s.csv"
    rc, _, err = run_command(capsys, *SWEEP, "--out", path, "--quiet")
    assert rc == 0, err
    assert path.read_text(encoding="utf-8").startswith("variant,vehicle.mass [kg],")
    df = pd.read_csv(path)
    assert_allclose(df["vehicle.mass [kg]"], [1000, 1300], rtol=0)
    for mass, got in zip((1000, 1300), df["shuffle_frequency [Hz]"], strict=True):
        m = modes(build_model("clutch-driveshaft", overrides={"vehicle.mass": mass})
                  .state_space())
        osc = np.abs(m.damping_ratio) < 1
        assert_allclose(got, m.natural_frequency[osc][0] / (2 * np.pi), rtol=1e-9)
    assert listing(tmp_path) == ["s.csv"]


def _failing_savefig(fh, **kwargs):
    fh.write(b"half a figure")
    raise OSError(errno.ENOSPC, "No space left on device")


def test_later_output_that_fails_keeps_the_files_written_before(tmp_path, capsys, monkeypatch):
    """A figure that cannot be written (a full disk) neither deletes the table just
    written nor touches the earlier figure at its path."""
    real_plot = drivetrain.sweep.SweepResult.plot

    def plot(self, *args, **kwargs):
        fig = real_plot(self, *args, **kwargs)
        fig.savefig = _failing_savefig
        return fig

    monkeypatch.setattr(drivetrain.sweep.SweepResult, "plot", plot)
    table, figure = tmp_path / "o.csv", tmp_path / "p.png"
    table.write_bytes(EARLIER)
    figure.write_bytes(EARLIER)
    rc, out, err = run_command(capsys, *SWEEP, "--quiet", "--out", table, "--plot", figure)
    assert rc == 2 and out == ""
    assert err == (f"drivetrain sweep: error: --plot '{figure}': cannot write the file "
                   "(No space left on device); nothing at that path was changed\n")
    assert figure.read_bytes() == EARLIER
    df = pd.read_csv(table)  # the new table, whole
    assert_allclose(df["vehicle.mass [kg]"], [1000, 1300], rtol=0)
    assert (df["status"] == 0).all()
    assert listing(tmp_path) == ["o.csv", "p.png"]


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX file-size limit")
def test_figure_that_cannot_be_written_keeps_the_table_written_before(tmp_path):
    """The figure of ``simulate`` is written by a second process: a write that fails
    there (a file-size limit, as a full disk would) comes back as the command's one
    line, the table just written stays and the earlier figure is untouched."""
    import resource

    table, figure = tmp_path / "o.csv", tmp_path / "p.png"
    figure.write_bytes(EARLIER)
    limit = 30_000  # bytes: the 0.3 s table is below it, the figure above

    def limited():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a failed write, not a kill
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    proc = subprocess.run(
        [sys.executable, "-m", "drivetrain.cli.main", "simulate", "--model", "rigid",
         "--t-step", "0.1", "--t-end", "0.3", "--out", str(table), "--plot", str(figure)],
        capture_output=True, text=True, preexec_fn=limited, timeout=120,
        env=dict(os.environ, PYTHONWARNINGS="ignore"),
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    assert proc.stderr == (f"drivetrain simulate: error: --plot '{figure}': cannot write the "
                           "file (File too large); nothing at that path was changed\n")
    assert figure.read_bytes() == EARLIER
    df = pd.read_csv(table)  # the new table, whole
    assert_allclose(df["time_s"].iloc[[0, -1]], [0.0, 0.3], atol=1e-12)
    assert len(df) == 301
    assert listing(tmp_path) == ["o.csv", "p.png"]


@pytest.mark.parametrize(("signum", "rc", "word"), [(signal.SIGINT, 130, "interrupted"),
                                                     (signal.SIGTERM, 143, "terminated")])
def test_signal_while_writing_removes_the_temporary_in_process(tmp_path, capsys, monkeypatch,
                                                               signum, rc, word):
    """The signal arrives while the CSV is half written: one line, 128 + signal, the
    temporary file gone and the earlier file intact; the handlers are restored."""
    seen = []

    def write_text(path, text):
        with atomic_output(path) as fh:
            fh.write(text[: len(text) // 2].encode())
            seen.extend(temporaries())
            assert all(os.path.exists(name) for name in seen)
            os.kill(os.getpid(), signum)
            time.sleep(20)  # the handler interrupts this
        raise AssertionError("the signal did not stop the write")

    monkeypatch.setattr(drivetrain.simulation.result, "write_text", write_text)
    target = tmp_path / "o.csv"
    target.write_bytes(EARLIER)
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    start = time.monotonic()
    got, out, err = run_command(capsys, "simulate", "--model", "rigid", "--t-end", "1.5",
                        "--out", target)
    assert time.monotonic() - start < 15
    assert got == rc and out == ""
    assert err.endswith(f"drivetrain simulate: {word}\n") and "Traceback" not in err
    assert len(seen) == 1 and not os.path.exists(seen[0])
    assert target.read_bytes() == EARLIER
    assert listing(tmp_path) == ["o.csv"] and temporaries() == []
    assert {s: signal.getsignal(s) for s in handlers} == handlers


# A process that runs ``drivetrain simulate`` and tells the test, through a file, when
# it is computing or writing; the test then sends it the signal.
DRIVER = textwrap.dedent("""
    import sys, time
    import drivetrain.cli.main as cli
    import drivetrain.simulation as simulation
    import drivetrain.simulation.result as result
    from drivetrain.io import atomic_output, temporaries

    ready, phase, *argv = sys.argv[1:]
    if phase == "computing":
        real = simulation.simulate
        def simulate(*args, **kwargs):
            open(ready, "w").close()
            return real(*args, **kwargs)
        simulation.simulate = simulate
    else:
        def write_text(path, text):
            with atomic_output(path) as fh:
                fh.write(text[: len(text) // 2].encode())
                fh.flush()
                with open(ready, "w") as note:
                    note.write(temporaries()[0])
                time.sleep(60)
        result.write_text = write_text
    sys.exit(cli.main(argv))
""")


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
@pytest.mark.parametrize(("phase", "signum", "rc", "word", "t_end"), [
    ("computing", signal.SIGINT, 130, "interrupted", "300"),
    ("writing", signal.SIGINT, 130, "interrupted", "1.5"),
    ("writing", signal.SIGTERM, 143, "terminated", "1.5"),
])
def test_signal_to_a_running_command(tmp_path, phase, signum, rc, word, t_end):
    """Guards against a traceback, a leftover temporary file or a lost earlier result
    when a running command is interrupted (Ctrl-C) or terminated."""
    ready = tmp_path / "ready"
    work = tmp_path / "work"
    work.mkdir()
    target = work / "o.csv"
    target.write_bytes(EARLIER)
    proc = subprocess.Popen(
        [sys.executable, "-c", DRIVER, str(ready), phase, "simulate", "--model", "rigid",
         "--t-end", t_end, "--out", str(target)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ, MPLBACKEND="Agg", PYTHONWARNINGS="ignore"),
    )
    try:
        deadline = time.monotonic() + 120
        while not ready.exists() or (phase == "writing" and not ready.read_text()):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the command never got going"
            time.sleep(0.05)
        if phase == "writing":
            temporary = ready.read_text()
            assert os.path.dirname(temporary) == str(work) and os.path.exists(temporary)
        else:
            time.sleep(0.2)  # well inside the integration of a 300 s manoeuvre (seconds)
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == rc, err
    assert out == ""
    # a slow machine may show a progress line first; the message is the last line
    assert err.endswith(f"drivetrain simulate: {word}\n"), err
    assert "Traceback" not in err
    assert listing(work) == ["o.csv"]  # no temporary file
    assert target.read_bytes() == EARLIER


# ``drivetrain simulate --plot`` that notes its figure process's pid and when it computes.
PLOT_DRIVER = textwrap.dedent("""
    import sys
    import time
    import drivetrain.cli.main as cli
    import drivetrain.figures as figures
    import drivetrain.simulation as simulation

    ready, pidfile, *argv = sys.argv[1:]
    start = figures.FigureProcess.__init__
    def init(self):
        start(self)
        with open(pidfile, "w") as note:
            note.write(str(self._proc.pid))
    figures.FigureProcess.__init__ = init
    real = simulation.simulate
    def simulate(*args, **kwargs):
        open(ready, "w").close()
        # mid-run until the test's signal comes: however loaded the machine, the
        # command cannot finish first
        time.sleep(120)
        return real(*args, **kwargs)
    simulation.simulate = simulate
    sys.exit(cli.main(argv))
""")


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_terminated_command_stops_its_figure_process(tmp_path):
    """Guards against an orphan figure process that would write the figure after the
    command ended with 143: the command stops it, and nothing is written."""
    ready, pidfile = tmp_path / "ready", tmp_path / "pid"
    work = tmp_path / "work"
    work.mkdir()
    figure = work / "f.png"
    figure.write_bytes(EARLIER)
    proc = subprocess.Popen(
        [sys.executable, "-c", PLOT_DRIVER, str(ready), str(pidfile), "simulate", "--model",
         "rigid", "--t-end", "300", "--plot", str(figure)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ, PYTHONWARNINGS="ignore"),
    )
    try:
        deadline = time.monotonic() + 120
        while not ready.exists():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the command never got going"
            time.sleep(0.05)
        child = int(pidfile.read_text())
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143 and out == ""
    assert err.endswith("drivetrain simulate: terminated\n") and "Traceback" not in err
    with pytest.raises(ProcessLookupError):
        os.kill(child, 0)
    assert listing(work) == ["f.png"] and figure.read_bytes() == EARLIER
