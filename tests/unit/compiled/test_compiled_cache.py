"""Kernel cache: directory choice, atomic single write, numba cache hit in a new process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

from drivetrain.compiled import kernel_cache_dir
from drivetrain.compiled.cache import load_kernel_module, module_name_for


def test_cache_dir_precedence(monkeypatch, tmp_path):
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(tmp_path / "explicit"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert kernel_cache_dir() == tmp_path / "explicit"
    monkeypatch.delenv("DRIVETRAIN_CACHE_DIR")
    assert kernel_cache_dir() == tmp_path / "xdg" / "drivetrain" / "kernels"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert kernel_cache_dir() == tmp_path / "home" / ".cache" / "drivetrain" / "kernels"


def test_module_written_once_under_its_hash(tmp_path):
    source = "VALUE = 42\n"
    module = load_kernel_module(source, tmp_path)
    path = tmp_path / f"{module_name_for(source)}.py"
    assert module.VALUE == 42 and path.read_text() == source
    stamp = path.stat().st_mtime_ns
    # A second process would find the file; it must not be rewritten (numba's cache
    # index is keyed on the file's modification time).
    del sys.modules[module_name_for(source)]
    again = load_kernel_module(source, tmp_path)
    assert again.VALUE == 42 and path.stat().st_mtime_ns == stamp
    assert not list(tmp_path.glob("*.tmp"))
    # A damaged file is replaced by the right content.
    path.write_text("VALUE = 0\n")
    del sys.modules[module_name_for(source)]
    assert load_kernel_module(source, tmp_path).VALUE == 42


CHILD = textwrap.dedent(
    """
    import json, sys
    import sympy as sp
    from drivetrain.compiled import compile_system
    x, v, k = sp.symbols("x v k")
    system = compile_system([x, v], [k], [v, -k * x], {"x": x}, cache_dir=sys.argv[1])
    t, X, Y = system.simulate([1.0, 0.0], [4.0], [0.0, 1.0], [0.0, 1.0])
    print(json.dumps({"x_end": X[-1, 0], "stats": system.cache_stats()}))
    """
)


def _numba_files(directory: Path) -> set[str]:
    return {p.name for p in directory.rglob("*") if p.suffix in (".nbi", ".nbc")}


def _run_child(cache: Path, hash_seed: str) -> dict:
    env = dict(os.environ, PYTHONHASHSEED=hash_seed)
    out = subprocess.run([sys.executable, "-c", CHILD, str(cache)], env=env, check=True,
                         capture_output=True, text=True, timeout=300)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_second_process_hits_the_numba_cache(tmp_path):
    first = _run_child(tmp_path, "1")
    files_after_first = _numba_files(tmp_path)
    sources = list(tmp_path.glob("drivetrain_kernel_*.py"))
    assert len(sources) == 1
    stamp = sources[0].stat().st_mtime_ns
    assert first["stats"]["run_dopri5"] == [0, 1]  # compiled: one miss, no hit
    assert files_after_first

    # Another hash seed: the generated source (and so the module name) must not
    # depend on the iteration order of sets or dicts.
    second = _run_child(tmp_path, "2")
    assert second["stats"]["run_dopri5"] == [1, 0]  # loaded from the cache
    assert all(misses == 0 for _, misses in second["stats"].values())
    assert _numba_files(tmp_path) == files_after_first
    assert sources[0].stat().st_mtime_ns == stamp
    assert second["x_end"] == first["x_end"]


def test_store_pickle_writes_atomically_or_leaves_nothing(tmp_path):
    import pickle
    import threading

    from drivetrain.compiled.cache import store_pickle

    target = tmp_path / "sub" / "entry.pkl"
    assert store_pickle(target, {"a": [1, 2.5]})
    with open(target, "rb") as fh:
        assert pickle.load(fh) == {"a": [1, 2.5]}
    # An unpicklable value: no file, no temporary left behind, the old entry kept.
    assert not store_pickle(target, threading.Lock())
    with open(target, "rb") as fh:
        assert pickle.load(fh) == {"a": [1, 2.5]}
    assert sorted(p.name for p in target.parent.iterdir()) == ["entry.pkl"]
    assert not store_pickle(None, 1)
