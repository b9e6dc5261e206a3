"""The cache module: directory, keys, checked entries, trust, healing, info and clear.

Kernel modules are exercised with a tiny numba module (compiled in a fraction of a
second), which goes through the same loader as the generated kernels.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import threading

import numba
import pytest

import drivetrain.cache as cache
from drivetrain.cache import (
    cache_dir,
    cache_info,
    clear_cache,
    entry_key,
    entry_path,
    load_entry,
    load_kernel_module,
    module_name_for,
    record_kernel_files,
    store_entry,
)

SOURCE = textwrap.dedent(
    """
    # tests/unit/test_cache.py
    from numba import njit


    @njit(cache=True)
    def leaf(x):
        return 2.0 * x


    @njit(cache=True)
    def twice_plus_one(x):
        return leaf(x) + 1.0
    """
)
NAME = module_name_for(SOURCE)


@pytest.fixture
def root(tmp_path, monkeypatch):
    """A fresh cache directory, with every notice shown again."""
    path = tmp_path / "cache"
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(path))
    monkeypatch.setattr(cache, "_SAID", set())
    return path


@pytest.fixture(scope="module")
def kernel_root(tmp_path_factory):
    """One cache directory for the kernel tests of this module (numba compiles rarely)."""
    path = tmp_path_factory.mktemp("kernels") / "cache"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("DRIVETRAIN_CACHE_DIR", str(path))
        yield path


@pytest.fixture
def kroot(kernel_root, monkeypatch):
    monkeypatch.setattr(cache, "_SAID", set())
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(kernel_root))
    return kernel_root


def _new_process_module():
    """The module loaded as a new process would: its file and numba's files read again."""
    sys.modules.pop(NAME, None)
    cache._SEEN.pop(NAME, None)
    return load_kernel_module(SOURCE)


def _stats(dispatcher) -> tuple[int, int]:
    return sum(dispatcher.stats.cache_hits.values()), sum(dispatcher.stats.cache_misses.values())


def _one_line(err: str, *words: str) -> None:
    lines = [line for line in err.splitlines() if line]
    assert len(lines) == 1, err
    assert lines[0].startswith("drivetrain: ")
    for w in words:
        assert w in lines[0], lines[0]


def _files(kroot, suffix: str, function: str = "twice_plus_one"):
    pycache = kroot / "kernels" / "__pycache__"
    return sorted(p for p in pycache.iterdir()
                  if p.name.startswith(f"{NAME}.{function}-") and p.name.endswith(suffix))


# -- directory and keys ------------------------------------------------------------------
def test_cache_dir_precedence(monkeypatch, tmp_path):
    monkeypatch.setenv("DRIVETRAIN_CACHE_DIR", str(tmp_path / "explicit"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "explicit"
    monkeypatch.delenv("DRIVETRAIN_CACHE_DIR")
    assert cache_dir() == tmp_path / "xdg" / "drivetrain"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_dir() == tmp_path / "home" / ".cache" / "drivetrain"


def test_one_key_covers_kind_parts_code_and_versions(monkeypatch):
    base = entry_key("plans", "a", "b")
    assert base == entry_key("plans", "a", "b")
    assert len({base, entry_key("equations", "a", "b"), entry_key("plans", "a", "c"),
                entry_key("plans", "ab")}) == 4
    monkeypatch.setattr(cache, "_FINGERPRINT", "edited source")
    assert entry_key("plans", "a", "b") != base
    monkeypatch.undo()
    monkeypatch.setattr(cache, "_version", lambda name: "0.0" if name == "numba" else "1")
    assert entry_key("plans", "a", "b") != base


def test_the_package_fingerprint_is_not_taken_at_import():
    code = "import drivetrain.cache as c, drivetrain.sweep.plan; print(c._FINGERPRINT)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "None"


def test_versions_are_found_without_importing_the_packages():
    code = ("import sys, drivetrain.cache as c; v = c._version('numba'); "
            "print(v, 'numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.split() == [numba.__version__, "False"]


# -- entries ------------------------------------------------------------------------------
def test_entries_round_trip_with_a_checksum_header(root):
    key = entry_key("plans", "round trip")
    value = {"a": [1, 2.5, float("inf")], "b": "text"}
    assert store_entry("plans", key, value)
    assert load_entry("plans", key) == value
    first_line = entry_path("plans", key).read_bytes().split(b"\n", 1)[0].split()
    assert first_line[:3] == [b"drivetrain-cache", b"1", b"plans"] and len(first_line[3]) == 64
    pkey = entry_key("equations", "round trip")
    assert store_entry("equations", pkey, {"x": (1, 2)})
    assert load_entry("equations", pkey) == {"x": (1, 2)}
    for path in (root, root / "plans", entry_path("plans", key)):
        assert path.stat().st_mode & 0o077 == 0  # private to the user


def test_a_failed_write_keeps_the_old_entry_and_leaves_nothing(root):
    key = entry_key("equations", "atomic")
    assert store_entry("equations", key, [1, 2])
    assert not store_entry("equations", key, threading.Lock())  # not picklable
    assert load_entry("equations", key) == [1, 2]
    assert sorted(p.name for p in (root / "equations").iterdir()) == [f"{key}.pkl"]


@pytest.mark.parametrize("damage", ["truncate", "random", "flip", "empty"])
def test_a_damaged_entry_is_discarded_with_one_line(root, capsys, damage):
    key = entry_key("plans", damage)
    store_entry("plans", key, {"values": list(range(100))})
    path = entry_path("plans", key)
    data = path.read_bytes()
    if damage == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "random":
        path.write_bytes(os.urandom(len(data)))
    elif damage == "flip":
        path.write_bytes(data[:-5] + bytes([data[-5] ^ 1]) + data[-4:])
    else:
        path.write_bytes(b"")
    assert load_entry("plans", key) is None
    _one_line(capsys.readouterr().err, "discarded a corrupt cache entry", f"plans/{key}.json",
              "rebuilding")
    assert not path.exists()
    assert store_entry("plans", key, {"values": [1]})
    assert load_entry("plans", key) == {"values": [1]}


def test_an_entry_that_does_not_decode_is_discarded(root, capsys):
    key = entry_key("equations", "bad pickle")
    path = entry_path("equations", key)
    path.parent.mkdir(parents=True, mode=0o700)
    path.write_bytes(cache._seal("equations", b"\x80\x05garbage"))
    assert load_entry("equations", key) is None
    _one_line(capsys.readouterr().err, "cannot be decoded")
    assert not path.exists()


def _no_unpickling(monkeypatch):
    def fail(*args, **kwargs):
        raise AssertionError("a pickle from an untrusted cache must not be loaded")

    monkeypatch.setattr(cache.pickle, "loads", fail)


def test_nothing_is_read_from_a_directory_others_can_write(root, capsys, monkeypatch):
    key = entry_key("equations", "shared")
    assert store_entry("equations", key, {"x": 1})
    os.chmod(root, 0o777)
    _no_unpickling(monkeypatch)
    assert load_entry("equations", key) is None
    assert not store_entry("equations", key, {"x": 2})
    _one_line(capsys.readouterr().err, f"not using the cache directory {root}",
              "writable by other users")
    assert cache_info()["state"].startswith("not used: ")


def test_nothing_is_read_from_a_folder_or_file_others_can_write(root, capsys, monkeypatch):
    key = entry_key("equations", "shared file")
    assert store_entry("equations", key, {"x": 1})
    _no_unpickling(monkeypatch)
    os.chmod(entry_path("equations", key), 0o666)
    assert load_entry("equations", key) is None
    _one_line(capsys.readouterr().err, "not using the cache entry", "writable by other users")
    os.chmod(entry_path("equations", key), 0o600)
    os.chmod(root / "equations", 0o775)
    assert load_entry("equations", key) is None
    _one_line(capsys.readouterr().err, "not using the cache folder", "writable by other users")


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0,
                    reason="giving a file to another user needs root")
def test_nothing_is_read_from_a_file_of_another_user(root, capsys, monkeypatch):
    key = entry_key("equations", "foreign")
    assert store_entry("equations", key, {"x": 1})
    os.chown(entry_path("equations", key), 12345, 12345)
    _no_unpickling(monkeypatch)
    assert load_entry("equations", key) is None
    _one_line(capsys.readouterr().err, "belongs to another user (uid 12345)")


def test_a_read_only_cache_is_read_and_not_written(root, capsys, monkeypatch):
    key = entry_key("plans", "read-only")
    assert store_entry("plans", key, [1])
    monkeypatch.setattr(cache, "_probe_writable", lambda path: False)
    assert load_entry("plans", key) == [1]
    assert not store_entry("plans", entry_key("plans", "other"), [2])
    _one_line(capsys.readouterr().err, "is read-only")
    assert cache_info()["state"] == "read-only"


def test_info_counts_and_clear_removes_only_drivetrains_files(root):
    for i in range(3):
        store_entry("plans", entry_key("plans", str(i)), {"i": i})
    store_entry("equations", entry_key("equations", "e"), [1])
    (root / "notes.txt").write_text("the user's own file")
    # an earlier release's
    for old in ("kernels/index/0123", "kernels/batch/4567.pkl", "matrices/89ab.json"):
        (root / old).parent.mkdir(parents=True, exist_ok=True)
        (root / old).write_bytes(b"old entry")
    info = cache_info()
    assert info["path"] == str(root) and info["state"] == "usable"
    assert info["entries"] == {"sources": 0, "equations": 1, "plans": 3, "kernels": 0}
    assert info["legacy_files"] == 3
    on_disk = sum(p.stat().st_size for p in root.rglob("*") if p.is_file()) - len(
        "the user's own file")
    assert info["bytes"] == on_disk and info["other_files"] == 1
    freed = clear_cache()
    assert freed["files"] == 7 and freed["bytes"] == on_disk and freed["other_files"] == 1
    assert sorted(p.name for p in root.iterdir()) == ["notes.txt"]
    assert cache_info()["bytes"] == 0


# -- kernel modules -----------------------------------------------------------------------------
def test_module_written_once_under_its_hash_and_mended(kroot, capsys):
    module = _new_process_module()
    path = kroot / "kernels" / f"{NAME}.py"
    assert module.__file__ == str(path) and path.read_text() == SOURCE
    stamp = path.stat().st_mtime_ns
    _new_process_module()
    assert path.stat().st_mtime_ns == stamp  # not rewritten with the same content
    assert capsys.readouterr().err == ""
    for damage in (SOURCE[:40], os.urandom(300)):
        if isinstance(damage, str):
            path.write_text(damage)
        else:
            path.write_bytes(damage)
        module = _new_process_module()
        assert module.twice_plus_one(3.0) == 7.0
        _one_line(capsys.readouterr().err, "discarded a corrupt cache entry",
                  f"kernels/{NAME}.py", "content does not match its name")
        cache._SAID.clear()
        assert path.read_text() == SOURCE


def test_numba_files_are_recorded_and_hit_by_a_later_process(kroot, capsys):
    module = _new_process_module()
    assert module.twice_plus_one(3.0) == 7.0
    record_kernel_files(module)
    manifest = kroot / "kernels" / f"{NAME}.json"
    recorded = json.loads(cache._unseal("kernels", manifest.read_bytes()))
    assert _files(kroot, ".nbi") and all(p.name in recorded for p in _files(kroot, ".nb"))
    again = _new_process_module()
    assert again.twice_plus_one(3.0) == 7.0
    assert _stats(again.twice_plus_one) == (1, 0)
    assert capsys.readouterr().err == ""


def _compile_and_record():
    module = _new_process_module()
    assert module.twice_plus_one(3.0) == 7.0
    record_kernel_files(module)


@pytest.mark.parametrize("suffix, damage", [(".nbi", "random"), (".nbc", "truncate")])
def test_a_corrupt_numba_file_is_discarded_and_recompiled(kroot, capsys, suffix, damage):
    """Guards against a damaged numba file failing every later process until deleted by hand."""
    _compile_and_record()
    (path,) = _files(kroot, suffix)
    data = path.read_bytes()
    path.write_bytes(os.urandom(len(data)) if damage == "random" else data[:20])
    # numba itself does not survive the damage
    import importlib.util

    spec = importlib.util.spec_from_file_location("unchecked", kroot / "kernels" / f"{NAME}.py")
    unchecked = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(unchecked)
    with pytest.raises(Exception):  # noqa: B017 - whatever numba raises on the bad file
        unchecked.twice_plus_one(3.0)
    capsys.readouterr()

    module = _new_process_module()
    _one_line(capsys.readouterr().err, "discarded 1 corrupt compiled file(s)", NAME,
              path.name, "recompiling")
    assert not _files(kroot, ".nbi")  # the function's other file went with it
    assert module.twice_plus_one(3.0) == 7.0
    assert _stats(module.twice_plus_one) == (0, 1)
    record_kernel_files(module)
    later = _new_process_module()
    assert later.twice_plus_one(3.0) == 7.0 and _stats(later.twice_plus_one) == (1, 0)
    assert capsys.readouterr().err == ""


def test_files_never_recorded_are_dropped_quietly(kroot, capsys):
    _compile_and_record()
    stray = kroot / "kernels" / "__pycache__" / f"{NAME}.twice_plus_one-9.py311.1.nbc"
    stray.write_bytes(b"left by a process that stopped")
    _new_process_module()
    assert not stray.exists() and capsys.readouterr().err == ""


def test_numba_keeps_its_files_in_the_cache_whatever_numba_cache_dir(kroot, tmp_path):
    elsewhere = tmp_path / "numba-elsewhere"
    for p in _files(kroot, ".nb"):
        p.unlink()
    code = textwrap.dedent(
        f"""
        from drivetrain.cache import load_kernel_module
        module = load_kernel_module({SOURCE!r})
        print(module.twice_plus_one(3.0))
        """
    )
    env = dict(os.environ, NUMBA_CACHE_DIR=str(elsewhere), DRIVETRAIN_CACHE_DIR=str(kroot))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True, timeout=300)
    assert out.stdout.strip() == "7.0"
    assert _files(kroot, ".nbi") and not elsewhere.exists()


def test_a_read_only_cache_loads_the_compiled_code_without_compiling(kroot, capsys,
                                                                      monkeypatch):
    _compile_and_record()
    before = {p: p.stat().st_mtime_ns for p in kroot.rglob("*")}
    monkeypatch.setattr(cache, "_probe_writable", lambda path: False)
    monkeypatch.setattr(cache, "_PRIVATE", [])  # as in a new process
    module = _new_process_module()
    assert module.__file__ != str(kroot / "kernels" / f"{NAME}.py")  # a private copy
    assert module.twice_plus_one(3.0) == 7.0
    assert _stats(module.twice_plus_one) == (1, 0)  # numba loaded, did not compile
    assert module.leaf(2.0) == 4.0  # and compiling what is missing works
    _one_line(capsys.readouterr().err, "is read-only")
    assert {p: p.stat().st_mtime_ns for p in kroot.rglob("*")} == before


def test_an_untrusted_cache_compiles_in_a_private_folder(kroot, capsys, monkeypatch):
    _compile_and_record()
    monkeypatch.setattr(cache, "_PRIVATE", [])  # as in a new process
    os.chmod(kroot, 0o777)
    try:
        module = _new_process_module()
        assert module.__file__ != str(kroot / "kernels" / f"{NAME}.py")
        assert module.twice_plus_one(3.0) == 7.0
        assert _stats(module.twice_plus_one) == (0, 1)  # nothing of the cache was used
        _one_line(capsys.readouterr().err, "writable by other users")
    finally:
        os.chmod(kroot, 0o700)


def test_kernel_files_count_in_info_and_clear(kroot):
    _compile_and_record()
    info = cache_info()
    assert info["entries"]["kernels"] == 1
    numba_files = list((kroot / "kernels" / "__pycache__").iterdir())
    assert info["numba_files"] == len(numba_files) > 0
    assert info["numba_bytes"] == sum(p.stat().st_size for p in numba_files)
    clear_cache()
    assert not (kroot / "kernels").exists()
    assert _new_process_module().twice_plus_one(1.0) == 3.0  # and it all comes back


_CHILD = textwrap.dedent(
    """
    import json, sys
    import sympy as sp
    from drivetrain.compiled import compile_system
    x, v, k = sp.symbols("x v k")
    system = compile_system([x, v], [k], [v, -k * x], {"x": x})
    print(json.dumps({"file": str(system.module_path)}))
    """
)


def test_the_generated_module_does_not_depend_on_the_hash_seed(root):
    """Another hash seed must give the same module (and so numba's cached code)."""
    files = set()
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        out = subprocess.run([sys.executable, "-c", _CHILD], env=env, check=True,
                             capture_output=True, text=True, timeout=300)
        files.add(json.loads(out.stdout.strip().splitlines()[-1])["file"])
    assert len(files) == 1 and str(root) in files.pop()

