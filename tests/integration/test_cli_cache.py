"""``drivetrain cache info|clear``, and commands that heal a damaged cache by themselves.

The damage is done the ways it happens (a truncated file, random bytes, a changed
byte); each later command must give the right results, say once on stderr that it
discarded an entry, and leave a cache that the next command uses without a word.
A new process is imitated by forgetting the imported kernel modules and the
in-memory tables, so the kernel compiled once for the session is loaded again from
the cache directory.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import drivetrain.cache as cache
from cli_helpers import run_command
from drivetrain.cli.main import main
from drivetrain.linear import modes
from drivetrain.models import build_model

SWEEP = ["sweep", "--quiet", "--t-end", "2", "--vary", "clutch.stiffness=400,600"]


def as_new_process(monkeypatch):
    for name in [n for n in sys.modules if n.startswith("drivetrain_kernel_")]:
        del sys.modules[name]
    cache._SEEN.clear()
    cache.forget()
    monkeypatch.setattr(cache, "_SAID", set())


def read(path):
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pandas()


def shuffle_hz(k_clutch):
    m = modes(build_model("clutch-driveshaft", overrides={"clutch.stiffness": k_clutch})
              .state_space())
    osc = np.abs(m.damping_ratio) < 1
    return m.natural_frequency[osc][0] / (2 * np.pi)


@pytest.fixture
def own_cache(tmp_path, monkeypatch):
    path = tmp_path / "cache"
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(path))
    monkeypatch.setattr(cache, "_SAID", set())
    return path


def test_info_and_clear(own_cache, capsys):
    assert run_command(capsys, "equations", "--model", "clutch")[0] == 0
    assert run_command(capsys, "equations", "--model", "driveshaft")[0] == 0
    (own_cache / "mine.txt").write_text("kept")
    rc, out, err = run_command(capsys, "cache", "info", "--json")
    assert rc == 0 and err == ""
    info = json.loads(out)
    assert info["path"] == str(own_cache) and info["state"] == "usable"
    assert info["entries"]["equations"] == 2 and info["other_files"] == 1
    files = [p for p in (own_cache / "equations").iterdir()]
    assert info["bytes"] == sum(p.stat().st_size for p in files)
    rc, out, _ = run_command(capsys, "cache", "info")
    assert rc == 0 and str(own_cache) in out.splitlines()[0] and "usable" in out
    assert "derived equations" in out and "1 files that drivetrain did not write" in out
    rc, out, _ = run_command(capsys, "cache", "clear")
    assert rc == 0
    assert out.splitlines()[0] == (f"removed 2 files ({info['bytes'] / 1e3:.1f} kB) "
                                   f"from {own_cache}")
    assert sorted(p.name for p in own_cache.iterdir()) == ["mine.txt"]
    rc, out, _ = run_command(capsys, "cache", "info", "--json")
    assert json.loads(out)["bytes"] == 0


def test_info_of_a_cache_others_can_write_says_it_is_not_used(own_cache, capsys):
    own_cache.mkdir(mode=0o700)
    os.chmod(own_cache, 0o777)
    rc, out, _ = run_command(capsys, "cache", "info")
    assert rc == 0 and "not used: it is writable by other users" in out


def test_info_of_a_missing_cache(own_cache, capsys):
    rc, out, _ = run_command(capsys, "cache", "info", "--json")
    assert rc == 0 and json.loads(out)["state"].startswith("not created yet")
    assert not own_cache.exists()


# -- healing -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def healing_root(tmp_path_factory):
    """A cache with one entry of each kind: the session's compiled kernels, then one sweep."""
    import shutil

    root = tmp_path_factory.mktemp("healing") / "cache"
    root.mkdir(mode=0o700)
    session = Path(os.environ["DRIVETRAIN_CACHE_DIR"]) / "kernels"
    if session.is_dir():  # numba compiled the sweep kernel once for the session
        shutil.copytree(session, root / "kernels")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("DRIVETRAIN_CACHE_DIR", str(root))
        as_new_process(mp)  # a kernel held in memory would spare the sweep its plan
        yield root


@pytest.fixture(scope="module")
def reference(healing_root, tmp_path_factory):
    """A sweep from an intact cache, and the file of its kernel module."""
    out = tmp_path_factory.mktemp("reference") / "ref.parquet"
    assert main([*SWEEP, "--out", str(out)]) == 0
    (plan,) = (healing_root / "plans").glob("*.json")
    source = json.loads(cache._unseal("plans", plan.read_bytes()))["kernel_source"]
    return read(out), healing_root / "kernels" / f"{cache.module_name_for(source)}.py"


def _damage(path: Path, how: str) -> None:
    data = path.read_bytes()
    if how == "truncate":
        path.write_bytes(data[: len(data) // 3])
    elif how == "random":
        path.write_bytes(os.urandom(len(data)))
    else:  # one changed byte in the middle
        i = len(data) // 2
        path.write_bytes(data[:i] + bytes([data[i] ^ 0x20]) + data[i + 1:])


@pytest.mark.parametrize("kind, how", [
    ("plans", "truncate"),
    ("kernels", "truncate"),
    ("kernels", "random"),
    ("equations", "flip"),
    ("sources", "flip"),
])
def test_a_sweep_heals_a_damaged_cache_entry(healing_root, reference, capsys, tmp_path,
                                             monkeypatch, kind, how):
    """Guards against a damaged cache entry failing every later sweep until deleted by hand."""
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(healing_root))
    reference, kernel = reference
    if kind == "kernels":
        target = kernel
    elif kind == "sources":  # the kernel module's (the modes check adds a plain one)
        (target,) = [p for p in (healing_root / kind).iterdir()
                     if b"from numba import" in cache._unseal(kind, p.read_bytes())]
    else:
        (target,) = (healing_root / kind).iterdir()
    if kind != "plans":  # the plan would spare the sweep this entry: build the model
        for plan in (healing_root / "plans").glob("*.json"):
            plan.unlink()
    _damage(target, how)
    as_new_process(monkeypatch)
    out = tmp_path / "s.parquet"
    rc, _, err = run_command(capsys, *SWEEP, "--out", out)
    assert rc == 0
    assert err.startswith(f"drivetrain: discarded a corrupt cache entry ({kind}/{target.name}")
    assert err.endswith("; rebuilding\n") and err.count("\n") == 1
    got = read(out)
    for name in reference.columns:
        assert_array_equal(got[name].to_numpy(), reference[name].to_numpy(), err_msg=name)
    assert_allclose(got["shuffle_frequency [Hz]"].to_numpy(),
                    [shuffle_hz(400.0), shuffle_hz(600.0)], rtol=1e-9)
    # the next run finds everything in order and says nothing
    as_new_process(monkeypatch)
    rc, _, err = run_command(capsys, *SWEEP, "--out", tmp_path / "again.parquet")
    assert rc == 0 and err == ""


def test_simulate_heals_damaged_equations(healing_root, capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(healing_root))
    args = ["simulate", "--t-end", "2", "--out"]
    assert run_command(capsys, *args, tmp_path / "a.csv")[0] == 0
    for plan in (healing_root / "plans").glob("*.json"):
        plan.unlink()  # the model's plan would spare simulate its equations
    (target,) = (healing_root / "equations").glob("*.pkl")
    _damage(target, "truncate")
    as_new_process(monkeypatch)
    rc, _, err = run_command(capsys, *args, tmp_path / "b.csv")
    assert rc == 0
    assert err == (f"drivetrain: discarded a corrupt cache entry (equations/{target.name}: "
                   "checksum mismatch); rebuilding\n")
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()


def test_simulate_heals_a_damaged_model_plan(healing_root, capsys, tmp_path, monkeypatch):
    """Guards against a damaged model plan failing every later command of that model."""
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(healing_root))
    args = ["simulate", "--t-end", "2", "--model", "clutch", "--out"]
    assert run_command(capsys, *args, tmp_path / "a.csv")[0] == 0
    # the plan the command just wrote: the newest
    target = max((healing_root / "plans").glob("*.json"), key=lambda p: p.stat().st_mtime_ns)
    _damage(target, "truncate")
    as_new_process(monkeypatch)
    rc, _, err = run_command(capsys, *args, tmp_path / "b.csv")
    assert rc == 0
    assert err == (f"drivetrain: discarded a corrupt cache entry (plans/{target.name}: "
                   "checksum mismatch); rebuilding\n")
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
    as_new_process(monkeypatch)
    rc, _, err = run_command(capsys, *args, tmp_path / "c.csv")
    assert rc == 0 and err == ""
