"""On-disk cache of generated kernel modules.

Each module is written once, under a name derived from the hash of its source, to
the kernel cache directory; numba then keeps its compiled machine code next to it
(``__pycache__``), so a later process with the same system loads the compiled
kernels instead of compiling them again.  The file is never rewritten with the same
content: numba's cache index is keyed on the file's modification time.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import pickle
import sys
import tempfile
from pathlib import Path
from types import ModuleType

from drivetrain.errors import SimulationError

__all__ = ["kernel_cache_dir", "load_kernel_module", "module_name_for", "store_pickle"]

_ENV_VAR = "DRIVETRAIN_CACHE_DIR"


def kernel_cache_dir() -> Path:
    """Directory of the generated kernel modules.

    Returns
    -------
    pathlib.Path
        ``$DRIVETRAIN_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/drivetrain/kernels``,
        else ``~/.cache/drivetrain/kernels``.
    """
    explicit = os.environ.get(_ENV_VAR)
    if explicit:
        return Path(explicit).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "drivetrain" / "kernels"


def module_name_for(source: str) -> str:
    """Importable module name derived from the SHA-256 of `source`."""
    digest = hashlib.sha256(source.encode("utf-8")).hexdigest()[:24]
    return f"drivetrain_kernel_{digest}"


def _write_atomically(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def store_pickle(path: Path | None, value: object) -> bool:
    """Pickle `value` to `path` atomically, as a best-effort cache entry.

    Parameters
    ----------
    path : pathlib.Path or None
        Target file (its folder is created); None stores nothing.
    value : object
        Anything picklable.

    Returns
    -------
    bool
        True if written.  A failure (an unpicklable value, a read-only disk) leaves
        no file behind and only costs a later process the time to recompute it.
    """
    if path is None:
        return False
    tmp = None
    try:
        data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
        return True
    except Exception:  # noqa: BLE001 - the disk cache is optional
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        return False


def load_kernel_module(source: str, directory: Path | None = None) -> ModuleType:
    """Write `source` to the cache (if not there yet) and import it.

    Parameters
    ----------
    source : str
        Module source from :func:`drivetrain.compiled.codegen.generate_source`.
    directory : pathlib.Path, optional
        Cache directory; default :func:`kernel_cache_dir`.

    Returns
    -------
    types.ModuleType
        The imported module; importing the same source again in one process
        returns the same module object (and its already compiled kernels).

    Raises
    ------
    SimulationError
        If the cache directory cannot be created or written.
    """
    name = module_name_for(source)
    loaded = sys.modules.get(name)
    if loaded is not None:
        return loaded
    directory = kernel_cache_dir() if directory is None else Path(directory)
    path = directory / f"{name}.py"
    try:
        directory.mkdir(parents=True, exist_ok=True)
        try:
            current = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            current = None
        if current != source:
            _write_atomically(path, source)
    except OSError as exc:
        raise SimulationError(
            f"cannot write the kernel cache directory {directory}: {exc}; set "
            f"{_ENV_VAR} to a writable directory"
        ) from exc
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # pragma: no cover - path is a .py file
        raise SimulationError(f"cannot import the generated kernel module {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


_GENERATOR = (
    "codegen.py", "printer.py", "cache.py",
    # The integrators a generated module runs (codegen.INTEGRATOR_MODULES).
    "binding.py", "dense.py", "dopri5.py", "integrators.py", "layout.py",
    "linalg.py", "output.py", "rosenbrock.py", "special.py", "steps.py", "summary.py",
    "tableaus.py",
)


def _generator_fingerprint() -> str:
    """Hash of the code generator's own source: a new generator never reuses old keys."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        here = Path(__file__).resolve().parent
        h = hashlib.sha256()
        for name in _GENERATOR:
            h.update((here / name).read_bytes())
        _FINGERPRINT = h.hexdigest()
    return _FINGERPRINT


_FINGERPRINT: str | None = None


def system_key(*parts: str) -> str:
    """Key of a symbolic system (its printed expressions) and of the generator version."""
    h = hashlib.sha256(_generator_fingerprint().encode())
    for part in parts:
        h.update(b"\0" + part.encode("utf-8"))
    return h.hexdigest()[:32]


def cached_source(key: str, directory: Path | None = None) -> str | None:
    """The generated source recorded for `key`, or None (generation is then needed).

    Generating a module derives the exact Jacobian and eliminates common
    sub-expressions, which costs more than loading numba's cached machine code; the
    index lets a second process skip it.
    """
    directory = kernel_cache_dir() if directory is None else Path(directory)
    try:
        name = (directory / "index" / key).read_text(encoding="utf-8").strip()
        return (directory / f"{name}.py").read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None


def record_source(key: str, source: str, directory: Path | None = None) -> None:
    """Remember which module `key` generates (best effort: a failure only costs time)."""
    directory = kernel_cache_dir() if directory is None else Path(directory)
    try:
        (directory / "index").mkdir(parents=True, exist_ok=True)
        _write_atomically(directory / "index" / key, module_name_for(source))
    except OSError:
        pass
