"""The cache: one directory for what drivetrain keeps between processes, checked on every read.

Compiling a model's kernels takes numba half a minute, and deriving and printing a
model's equations a good part of a second; a later process with the same model
reads them from here instead.

Where
    ``$DRIVETRAIN_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/drivetrain``, else
    ``~/.cache/drivetrain`` (:func:`cache_dir`).

What (one folder per kind of entry)
    ``kernels/drivetrain_kernel_<h>.py``
        Generated numba modules; ``<h>`` is the SHA-256 of the source.
    ``kernels/__pycache__/drivetrain_kernel_<h>.*``
        numba's machine code (``.nbi``, ``.nbc``) and Python's bytecode of each module.
    ``kernels/drivetrain_kernel_<h>.json``
        The SHA-256 of each of those files.
    ``sources/<key>.json``
        The module generated for a symbolic system (spares the exact Jacobian and
        the common sub-expressions).
    ``equations/<key>.pkl``
        Derived state equations (sympy objects, so pickled).
    ``plans/<key>.json``
        Model plans (:mod:`drivetrain.models.system`) and sweep plans
        (:mod:`drivetrain.sweep.plan`), one per model structure
        (:mod:`drivetrain.models.plans`).

Every entry file starts with a line holding the SHA-256 of the rest, and is written
under a temporary name and renamed, so a reader sees a whole entry or none.  An
entry whose checksum or content does not check out is deleted and built again, with
one line on stderr; so are numba's files whose checksum differs from the one
recorded when numba wrote them.  A key (:func:`entry_key`) covers the kind, the
caller's description of what the entry derives from (a model structure, a parameter
set), the source of the ``drivetrain`` package and the versions of Python, numba,
sympy and numpy: other code never reads an entry.

The cache is read only if no other user can have written it: the directory, each
folder read and each file must belong to the current user (or root) and be
writable by nobody else; otherwise nothing in it is read (one line says so) and
kernels are compiled in a private temporary folder.  A read-only cache is read;
what this process compiles anew then lives in a private temporary folder that is
removed at exit.

numba keeps its machine code of the generated modules beside them (its
``__pycache__``), inside this directory, also when ``NUMBA_CACHE_DIR`` is set.

The same module keeps the few in-memory tables that pay within one process
(:func:`remember`).
"""

from __future__ import annotations

import atexit
import hashlib
import json
import os
import pickle
import shutil
import stat
import sys
import tempfile
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

__all__ = [
    "CACHE_ENV",
    "KINDS",
    "CacheState",
    "cache_dir",
    "cache_info",
    "cache_state",
    "clear_cache",
    "discard_entry",
    "entry_key",
    "entry_path",
    "forget",
    "load_entry",
    "load_kernel_module",
    "module_name_for",
    "prune_entries",
    "record_kernel_files",
    "remember",
    "store_entry",
]

#: Environment variable that names the cache directory.
CACHE_ENV = "DRIVETRAIN_CACHE_DIR"

#: Folder of each kind of entry and the format of its files.
KINDS = {
    "sources": "json",
    "equations": "pickle",
    "plans": "json",
}

_KERNELS = "kernels"
_PYCACHE = "__pycache__"
_PREFIX = "drivetrain_kernel_"
_EXT = {"json": ".json", "pickle": ".pkl"}
# Version of the layout of entries; a new one never reads the old ones.
_FORMAT = "1"
_MAGIC = b"drivetrain-cache"


def cache_dir() -> Path:
    """The cache directory.

    Returns
    -------
    pathlib.Path
        ``$DRIVETRAIN_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/drivetrain``, else
        ``~/.cache/drivetrain``.
    """
    explicit = os.environ.get(CACHE_ENV)
    if explicit:
        return Path(explicit).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "drivetrain"


# -- notices ---------------------------------------------------------------------------
_SAID: set[str] = set()


def _notice(message: str) -> None:
    """One line on stderr, once per process for the same message."""
    if message not in _SAID:
        _SAID.add(message)
        print(f"drivetrain: {message}", file=sys.stderr, flush=True)


# -- trust -------------------------------------------------------------------------------
def _problem(st: os.stat_result) -> str | None:
    """Why a file or folder with status `st` may have been written by another user."""
    if not hasattr(os, "getuid"):  # pragma: no cover - no POSIX owners
        return None
    if st.st_uid not in (os.getuid(), 0):
        return f"it belongs to another user (uid {st.st_uid})"
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"it is writable by other users (mode {stat.filemode(st.st_mode)})"
    return None


def _folder_problem(path: Path, follow: bool = False) -> str | None:
    """Why the folder `path` cannot be trusted (None: it can, or it does not exist)."""
    try:
        st = path.stat() if follow else path.lstat()
    except FileNotFoundError:
        return None
    except OSError as exc:
        return f"it cannot be read ({exc.strerror})"
    if not stat.S_ISDIR(st.st_mode):
        return "it is not a folder"
    return _problem(st)


@dataclass(frozen=True)
class CacheState:
    """What this process may do with the cache directory.

    Attributes
    ----------
    path : pathlib.Path
        The directory.
    readable : bool
        Entries may be read (the directory is trusted).
    writable : bool
        Entries may be written.
    reason : str or None
        Why the directory is not used fully (None when it is).
    """

    path: Path
    readable: bool
    writable: bool
    reason: str | None

    @property
    def summary(self) -> str:
        """``"usable"``, ``"read-only"`` or ``"not used: <reason>"``."""
        if self.readable and self.writable:
            return "usable"
        if self.readable:
            return "read-only"
        return f"not used: {self.reason}"


def _probe_writable(path: Path) -> bool:
    """True if a file can be created in the folder `path`."""
    try:
        tempfile.TemporaryFile(dir=path).close()
        return True
    except OSError:
        return False


def cache_state(create: bool = True) -> CacheState:
    """Whether the cache directory may be read and written (checked on every call).

    Parameters
    ----------
    create : bool
        Create the directory if it does not exist.

    Returns
    -------
    CacheState
    """
    root = cache_dir()
    if not root.exists():
        if not create:
            return CacheState(root, False, False, "it does not exist")
        try:
            root.mkdir(mode=0o700, parents=True, exist_ok=True)
        except OSError as exc:
            return CacheState(root, False, False, f"it cannot be created ({exc.strerror})")
    problem = _folder_problem(root, follow=True)  # the directory itself may be a link
    if problem is not None:
        return CacheState(root, False, False, problem)
    if not _probe_writable(root):
        return CacheState(root, True, False, "it is read-only")
    return CacheState(root, True, True, None)


def _announce(state: CacheState) -> None:
    if state.readable and not state.writable:
        _notice(
            f"the cache directory {state.path} is read-only: using what it holds; "
            "what is compiled anew is kept for this process only"
        )
    elif not state.readable:
        _notice(
            f"not using the cache directory {state.path}: {state.reason}; set "
            f"{CACHE_ENV} to a folder of your own"
        )


def _trusted_folder(path: Path, state: CacheState) -> bool:
    """Create the folder `path` if missing (writable cache); True if it can be trusted."""
    if state.writable and not path.exists():
        try:
            path.mkdir(mode=0o700, exist_ok=True)
        except OSError:
            pass
    problem = _folder_problem(path)
    if problem is not None:
        _notice(f"not using the cache folder {path}: {problem}")
        return False
    return True


def _kind_dir(kind: str, state: CacheState) -> Path | None:
    """The trusted folder of `kind` (created when the cache is writable), or None."""
    if not state.readable:
        _announce(state)
        return None
    path = state.path / kind
    if not _trusted_folder(path, state):
        return None
    if not state.writable:
        _announce(state)
    return path


# -- keys ------------------------------------------------------------------------------------
_FINGERPRINT: str | None = None


def _fingerprint() -> str:
    """SHA-256 of the drivetrain package's source (computed on first use, a few ms)."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        root = Path(__file__).resolve().parent
        h = hashlib.sha256()
        try:
            for path in sorted(root.rglob("*.py")):
                h.update(path.relative_to(root).as_posix().encode("utf-8") + b"\0")
                h.update(path.read_bytes() + b"\0")
        except OSError:  # an unreadable install: every key is then this process's own
            h.update(os.urandom(16))
        _FINGERPRINT = h.hexdigest()
    return _FINGERPRINT


def _version(name: str) -> str:
    """Version of an installed package without importing it (importlib.metadata is slow)."""
    module = sys.modules.get(name)
    if module is not None and hasattr(module, "__version__"):
        return str(module.__version__)
    import importlib.util

    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        spec = None
    if spec is None or spec.origin is None:
        return "absent"
    site = Path(spec.origin).parent.parent
    try:
        found = sorted(
            n for n in os.listdir(site) if n.startswith(f"{name}-") and n.endswith(".dist-info")
        )
    except OSError:
        found = []
    return found[-1][len(name) + 1 : -len(".dist-info")] if found else f"at {spec.origin}"


def entry_key(kind: str, *parts: str) -> str:
    """The key of a cache entry: the one function that names every entry.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.
    *parts : str
        What the entry derives from (a model structure, a parameter set, ...).

    Returns
    -------
    str
        32 hex digits of a SHA-256 over the layout version, `kind`, `parts`, the
        drivetrain package's source and the versions of Python, numba, sympy and
        numpy.
    """
    h = hashlib.sha256()
    for part in (
        _FORMAT,
        kind,
        _fingerprint(),
        sys.version,
        _version("numba"),
        _version("sympy"),
        _version("numpy"),
        *parts,
    ):
        h.update(str(part).encode("utf-8") + b"\0")
    return h.hexdigest()[:32]


# -- entries ----------------------------------------------------------------------------------
def _seal(kind: str, payload: bytes) -> bytes:
    digest = hashlib.sha256(payload).hexdigest()
    return b"%s %s %s %s\n" % (_MAGIC, _FORMAT.encode(), kind.encode(), digest.encode()) + payload


def _unseal(kind: str, data: bytes) -> bytes | None:
    """The payload of an entry file, None if its header or checksum is wrong."""
    header, sep, payload = data.partition(b"\n")
    fields = header.split(b" ")
    if not sep or len(fields) != 4 or fields[0] != _MAGIC or fields[1] != _FORMAT.encode():
        return None
    if fields[2] != kind.encode():
        return None
    if hashlib.sha256(payload).hexdigest().encode() != fields[3]:
        return None
    return payload


def _read_trusted(path: Path) -> bytes | None:
    """The bytes of a regular file no other user can have written; None if missing.

    Raises
    ------
    PermissionError
        With the reason, if the file may have been written by another user.
    """
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise PermissionError(f"it cannot be read ({exc.strerror})") from exc
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())
        if not stat.S_ISREG(st.st_mode):
            raise PermissionError("it is not a regular file")
        problem = _problem(st)
        if problem is not None:
            raise PermissionError(problem)
        return fh.read()


def _write_atomically(path: Path, data: bytes) -> None:
    """Write under a temporary name in the same folder, then rename (readers see all or none)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _entry_path(folder: Path, kind: str, key: str) -> Path:
    return folder / f"{key}{_EXT[KINDS[kind]]}"


def entry_path(kind: str, key: str) -> Path:
    """The file of the entry `key` of `kind` (which may not exist)."""
    return _entry_path(cache_dir() / kind, kind, key)


def _discard(path: Path, reason: str, state: CacheState) -> None:
    """Delete a bad entry (when the cache is writable) and say so."""
    shown = path.relative_to(state.path) if path.is_relative_to(state.path) else path
    if state.writable:
        try:
            path.unlink(missing_ok=True)
        except OSError:
            pass
        _notice(f"discarded a corrupt cache entry ({shown}: {reason}); rebuilding")
    else:
        _notice(f"ignored a corrupt cache entry ({shown}: {reason}); rebuilding")


def load_entry(kind: str, key: str) -> Any | None:
    """The entry `key` of `kind`, or None if there is none that checks out.

    A file whose checksum or content is wrong is deleted with one line on stderr;
    nothing is read from a cache that another user can write.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS` (its format: JSON data or a pickle).
    key : str
        From :func:`entry_key`.

    Returns
    -------
    object or None
    """
    state = cache_state()
    folder = _kind_dir(kind, state)
    if folder is None:
        return None
    path = _entry_path(folder, kind, key)
    try:
        data = _read_trusted(path)
    except PermissionError as exc:
        _notice(f"not using the cache entry {path}: {exc}")
        return None
    if data is None:
        return None
    payload = _unseal(kind, data)
    if payload is None:
        _discard(path, "checksum mismatch", state)
        return None
    try:
        if KINDS[kind] == "json":
            return json.loads(payload.decode("utf-8"))
        return pickle.loads(payload)  # noqa: S301 - a trusted file with a verified checksum
    except Exception as exc:  # noqa: BLE001 - any failure to decode is a bad entry
        _discard(path, f"cannot be decoded: {type(exc).__name__}", state)
        return None


def discard_entry(kind: str, key: str, reason: str) -> None:
    """Delete an entry that decoded but is not what it should be, and say so."""
    state = cache_state()
    folder = _kind_dir(kind, state)
    if folder is not None:
        _discard(_entry_path(folder, kind, key), reason, state)


def store_entry(kind: str, key: str, value: Any) -> bool:
    """Write an entry atomically (best effort: a failure only costs a later process time).

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.
    key : str
        From :func:`entry_key`.
    value : object
        JSON data (lists, dicts, strings, numbers) or, for a pickled kind, any
        picklable object.

    Returns
    -------
    bool
        True if written; False for a read-only or untrusted cache, an unserialisable
        value or a full disk (no file is left behind then).
    """
    state = cache_state()
    if not state.writable:
        return False
    folder = _kind_dir(kind, state)
    if folder is None:
        return False
    try:
        if KINDS[kind] == "json":
            payload = json.dumps(value, separators=(",", ":")).encode("utf-8")
        else:
            payload = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        _write_atomically(_entry_path(folder, kind, key), _seal(kind, payload))
        return True
    except Exception:  # noqa: BLE001 - the cache is only an accelerator
        return False


def prune_entries(kind: str, keep: int) -> None:
    """Remove the least recently written entries of `kind` beyond `keep`."""
    state = cache_state()
    folder = _kind_dir(kind, state) if state.writable else None
    if folder is None:
        return
    try:
        ext = _EXT[KINDS[kind]]
        files = sorted(folder.glob(f"*{ext}"), key=lambda p: p.stat().st_mtime)
        for old in files[:-keep] if keep > 0 else files:
            old.unlink(missing_ok=True)
    except OSError:  # another process cleaning up at the same time
        pass


# -- kernel modules ----------------------------------------------------------------------------
def module_name_for(source: str) -> str:
    """Importable module name derived from the SHA-256 of `source`."""
    digest = hashlib.sha256(source.encode("utf-8")).hexdigest()[:24]
    return f"{_PREFIX}{digest}"


def _group(name: str) -> str:
    """numba's files of one function share a group: ``<module>.<function>-<line>.pyXY``."""
    if name.endswith(".nbi"):
        return name[:-4]
    if name.endswith(".nbc"):
        return name[:-4].rsplit(".", 1)[0]
    return name


def _module_files(pycache: Path, module: str) -> dict[str, os.stat_result]:
    """numba's and Python's cached files of `module` (no temporary files), with their status."""
    try:
        entries = list(os.scandir(pycache))
    except OSError:
        return {}
    out = {}
    for e in entries:
        if e.name.startswith(f"{module}.") and e.name.endswith((".nbi", ".nbc", ".pyc")):
            try:
                out[e.name] = e.stat(follow_symlinks=False)
            except OSError:
                continue
    return out


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _load_manifest(folder: Path, module: str, state: CacheState) -> dict[str, str]:
    """File name -> SHA-256 recorded for the cached files of `module` (empty: none)."""
    path = folder / f"{module}.json"
    try:
        data = _read_trusted(path)
    except PermissionError as exc:
        _notice(f"not using the cache entry {path}: {exc}")
        return {}
    if data is None:
        return {}
    payload = _unseal(_KERNELS, data)
    recorded = None
    if payload is not None:
        try:
            recorded = json.loads(payload.decode("utf-8"))
        except ValueError:
            recorded = None
    if not isinstance(recorded, dict) or not all(
        isinstance(k, str) and isinstance(v, str) for k, v in recorded.items()
    ):
        _discard(path, "checksum mismatch", state)
        return {}
    return recorded


# module -> {file name: (size, mtime_ns, sha256)} as last verified or recorded here
_SEEN: dict[str, dict[str, tuple[int, int, str]]] = {}
_PRIVATE: list[Path] = []


def _verified_files(folder: Path, module: str, state: CacheState) -> list[str]:
    """Names of the cached files of `module` whose checksums match the recorded ones.

    In a writable cache the others are deleted: those whose checksum differs (one
    line says so) and those never recorded (written by a process that stopped
    before recording them, or that another process is writing now: numba then
    only compiles them again).  A bad file takes the other files of its function
    with it.
    """
    pycache = folder / _PYCACHE
    files = _module_files(pycache, module)
    recorded = _load_manifest(folder, module, state) if files else {}
    bad_groups: set[str] = set()
    corrupt: list[str] = []
    seen: dict[str, tuple[int, int, str]] = {}
    for name, st in files.items():
        want = recorded.get(name)
        ok = False
        if want is not None and stat.S_ISREG(st.st_mode) and _problem(st) is None:
            try:
                ok = _sha256(pycache / name) == want
            except OSError:
                ok = False
        if ok:
            seen[name] = (st.st_size, st.st_mtime_ns, want)
        else:
            bad_groups.add(_group(name))
            if want is not None:
                corrupt.append(name)
    good = [n for n in files if _group(n) not in bad_groups]
    if state.writable:
        for name in files:
            if name not in good:
                try:
                    (pycache / name).unlink(missing_ok=True)
                except OSError:
                    pass
    if corrupt:
        verb = "discarded" if state.writable else "ignored"
        _notice(
            f"{verb} {len(corrupt)} corrupt compiled file(s) of kernel {module} "
            f"(checksum mismatch: {_KERNELS}/{_PYCACHE}/{corrupt[0]}); recompiling"
        )
    _SEEN[module] = {n: seen[n] for n in good}
    return good


def _private_dir() -> Path:
    """A folder of this process only, removed at exit."""
    if not _PRIVATE:
        path = Path(tempfile.mkdtemp(prefix="drivetrain-kernels-"))
        (path / _PYCACHE).mkdir(mode=0o700)
        atexit.register(shutil.rmtree, path, True)
        _PRIVATE.append(path)
    return _PRIVATE[0]


def _exec_module(name: str, path: Path, compiled: bool) -> ModuleType:
    """Import the module file `path` so that numba caches its functions beside it.

    numba picks the cache folder of a function when it is defined; with
    ``NUMBA_CACHE_DIR`` cleared while the module runs, that is the module's
    ``__pycache__``, so the machine code stays in the cache directory whatever
    the user's setting.  A plain-Python module (not `compiled`) is imported
    without importing numba.
    """
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # pragma: no cover - path is a .py file
        raise ImportError(f"cannot import the generated kernel module {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    config = None
    if compiled:
        import numba

        config = numba.config
        previous = config.CACHE_DIR
        config.CACHE_DIR = ""
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    finally:
        if config is not None:
            config.CACHE_DIR = previous
    return module


def _kernel_folder(state: CacheState) -> Path | None:
    """The trusted kernels folder with a trusted ``__pycache__``, or None."""
    folder = _kind_dir(_KERNELS, state)
    if folder is None or not _trusted_folder(folder / _PYCACHE, state):
        return None
    return folder


def load_kernel_module(source: str) -> ModuleType:
    """Import a generated kernel module from the cache, writing or mending it first.

    The module's file is named after the hash of `source`; a file there with other
    content is replaced, and numba's files of the module are checked against their
    recorded checksums first (a bad one is deleted, and numba compiles that
    function again).  In a read-only cache the module and its verified files are
    copied into a private temporary folder and imported from there; in a cache
    that is not used, the module is compiled in that folder.

    Parameters
    ----------
    source : str
        Module source from :func:`drivetrain.compiled.codegen.generate_source`.

    Returns
    -------
    types.ModuleType
        The imported module; the same source again in one process returns the same
        module object (with its already compiled kernels).
    """
    name = module_name_for(source)
    loaded = sys.modules.get(name)
    if loaded is not None:
        return loaded
    code = source.encode("utf-8")
    compiled = b"\nfrom numba import" in code  # a plain-Python module needs no numba
    state = cache_state()
    folder = _kernel_folder(state)
    intact = False
    if folder is not None:
        path = folder / f"{name}.py"
        try:
            intact = _read_trusted(path) == code
        except PermissionError as exc:
            _notice(f"not using the cache entry {path}: {exc}")
            folder = None
        else:
            if not intact and path.exists():
                _discard(path, "content does not match its name", state)
    if folder is not None and state.writable:
        _verified_files(folder, name, state)
        if not intact:
            _write_atomically(path, code)
        module = _exec_module(name, path, compiled)
        record_kernel_files(module)  # Python's bytecode, if it was written now
        return module
    private = _private_dir()
    target = private / f"{name}.py"
    if folder is not None and intact:  # read-only: bring along what checks out
        shutil.copy2(path, target)  # with its time stamp, which Python's bytecode records
        for fname in _verified_files(folder, name, state):
            shutil.copy2(folder / _PYCACHE / fname, private / _PYCACHE / fname)
    if not target.exists():
        _write_atomically(target, code)
    return _exec_module(name, target, compiled)


def record_kernel_files(module: ModuleType) -> None:
    """Record the checksums of a kernel module's cached files, after numba wrote some.

    Files already verified or recorded by this process are not read again; the
    record is written only if something changed.  The files lose any group or
    world write permission they were created with.
    """
    name = module.__name__
    folder = Path(getattr(module, "__file__", "") or ".").parent
    if _PRIVATE and folder == _PRIVATE[0]:
        return
    pycache = folder / _PYCACHE
    known = _SEEN.get(name, {})
    now: dict[str, tuple[int, int, str]] = {}
    try:
        for fname, st in _module_files(pycache, name).items():
            if not stat.S_ISREG(st.st_mode):
                continue
            old = known.get(fname)
            if old is not None and old[:2] == (st.st_size, st.st_mtime_ns):
                now[fname] = old
                continue
            path = pycache / fname
            if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
                os.chmod(path, stat.S_IMODE(st.st_mode) & ~(stat.S_IWGRP | stat.S_IWOTH))
            now[fname] = (st.st_size, st.st_mtime_ns, _sha256(path))
        if now == known and name in _SEEN:
            return
        recorded = {fname: v[2] for fname, v in sorted(now.items())}
        payload = json.dumps(recorded, separators=(",", ":")).encode("utf-8")
        _write_atomically(folder / f"{name}.json", _seal(_KERNELS, payload))
    except OSError:  # a read-only disk, a file renamed meanwhile: the next call tries again
        return
    _SEEN[name] = now


# -- in-memory tables -----------------------------------------------------------------------
_MEMO: dict[str, OrderedDict] = {}


def remember(kind: str, key, build: Callable[[], Any], limit: int = 8, valid=None):
    """The value of `key` in the in-memory table `kind`, built on a miss.

    Parameters
    ----------
    kind : str
        Table name.
    key : hashable
    build : callable
        Makes the value (None: nothing is kept, the next call builds again).
    limit : int
        Values kept in the table; the least recently used go first.
    valid : callable, optional
        ``valid(value)`` False makes a hit a miss.

    Returns
    -------
    object
    """
    table = _MEMO.setdefault(kind, OrderedDict())
    value = table.get(key)
    if value is not None and (valid is None or valid(value)):
        table.move_to_end(key)
        return value
    value = build()
    if value is not None:
        table[key] = value
        while len(table) > limit:
            table.popitem(last=False)
    return value


def forget(kind: str | None = None) -> None:
    """Empty the in-memory table `kind` (all tables if None)."""
    for name, table in _MEMO.items():
        if kind is None or name == kind:
            table.clear()


# -- inspection ---------------------------------------------------------------------------------
# Folders of entries inside ``kernels/`` where releases before this layout kept them.
_LEGACY = ("index", "equations", "batch", "plans")
# Folders of the cache directory that earlier releases of this layout wrote and this one
# no longer does (a sweep's matrices are generated modules now, in ``sources/``).
_LEGACY_KINDS = {"matrices": "json"}


def _ours(root: Path) -> dict[str, list[Path]]:
    """The files drivetrain put in `root`, by kind (numba's files under ``"numba"``)."""
    out: dict[str, list[Path]] = {k: [] for k in (_KERNELS, "numba", *KINDS, "legacy")}
    for kind, form in KINDS.items():
        folder = root / kind
        if folder.is_dir() and not folder.is_symlink():
            ext = _EXT[form]
            out[kind] = [
                p for p in folder.iterdir()
                if p.is_file() and (p.name.endswith(ext) or p.name.endswith(".tmp"))
            ]
    folder = root / _KERNELS
    if folder.is_dir() and not folder.is_symlink():
        out[_KERNELS] = [
            p for p in folder.iterdir()
            if p.is_file() and p.name.startswith((_PREFIX, f".{_PREFIX}"))
        ]
        pycache = folder / _PYCACHE
        if pycache.is_dir() and not pycache.is_symlink():
            out["numba"] = [
                p for p in pycache.iterdir() if p.is_file() and p.name.startswith(_PREFIX)
            ]
        for name in _LEGACY:
            old = folder / name
            if old.is_dir() and not old.is_symlink():
                out["legacy"] += [p for p in old.iterdir() if p.is_file()]
    for name, form in _LEGACY_KINDS.items():
        old = root / name
        if old.is_dir() and not old.is_symlink():
            out["legacy"] += [p for p in old.iterdir() if p.is_file() and (
                p.name.endswith(_EXT[form]) or p.name.endswith(".tmp"))]
    return out


def _size(paths) -> int:
    total = 0
    for p in paths:
        try:
            total += p.lstat().st_size
        except OSError:
            pass
    return total


def cache_info() -> dict:
    """Where the cache is, whether it is used, and what it holds.

    Returns
    -------
    dict
        ``path``, ``state`` (``"usable"``, ``"read-only"``, ``"not used: <why>"`` or
        ``"not created yet ..."``),
        ``bytes`` (all of drivetrain's files), ``entries`` (kind -> count, with
        ``kernels`` the generated modules), ``bytes_by_kind``, ``numba_files`` and
        ``numba_bytes`` (numba's and Python's compiled files of the modules),
        ``legacy_files`` (entries in the folders of earlier releases, which clear
        removes) and ``other_files`` (files in the directory that are not
        drivetrain's).
    """
    root = cache_dir()
    state = cache_state(create=False)
    summary = state.summary if root.exists() else "not created yet (made on first use)"
    files = _ours(root)
    entries = {kind: len(files[kind]) for kind in KINDS}
    entries[_KERNELS] = sum(1 for p in files[_KERNELS] if p.suffix == ".py")
    mine = {p for paths in files.values() for p in paths}
    others = 0
    if root.is_dir():
        for dirpath, _, names in os.walk(root):
            others += sum(1 for n in names if Path(dirpath, n) not in mine)
    return {
        "path": str(root),
        "state": summary,
        "bytes": _size(mine),
        "entries": entries,
        "bytes_by_kind": {kind: _size(paths) for kind, paths in files.items()},
        "numba_files": len(files["numba"]),
        "numba_bytes": _size(files["numba"]),
        "legacy_files": len(files["legacy"]),
        "other_files": others,
    }


def clear_cache() -> dict:
    """Delete every file drivetrain put in the cache directory (nothing else).

    Returns
    -------
    dict
        ``path``, ``files`` and ``bytes`` removed, and ``other_files`` left in place.
    """
    root = cache_dir()
    files = _ours(root)
    removed = 0
    freed = 0
    for paths in files.values():
        for p in paths:
            try:
                size = p.lstat().st_size
                p.unlink()
            except OSError:
                continue
            removed += 1
            freed += size
    legacy = [root / _KERNELS / name for name in _LEGACY] + [root / n for n in _LEGACY_KINDS]
    for folder in [*legacy, root / _KERNELS / _PYCACHE, root / _KERNELS,
                   *(root / k for k in KINDS)]:
        try:
            folder.rmdir()  # only if empty
        except OSError:
            pass
    _SEEN.clear()
    others = 0
    if root.is_dir():
        others = sum(len(names) for _, _, names in os.walk(root))
    return {"path": str(root), "files": removed, "bytes": freed, "other_files": others}
