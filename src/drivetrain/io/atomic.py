"""Output files that appear whole or not at all.

Every file drivetrain writes goes through :func:`atomic_output`: the content is
written to a hidden temporary file beside the target (same folder, so the same
file system), flushed to the disk, and renamed over the target with
:func:`os.replace`. Until that rename the target, and any earlier file at that
path, is untouched; if anything fails (an exception, a full disk, an interrupt)
the temporary file is removed and the target stays as it was.

Temporary files in flight are registered, so that a signal handler can remove
them (:func:`remove_temporaries`) before the process ends.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from drivetrain.errors import ParameterError

__all__ = [
    "atomic_output",
    "write_bytes",
    "write_text",
    "temporaries",
    "remove_temporaries",
    "exit_at_once",
    "check_writable_folder",
]

# Temporary files that exist (or are about to) and are not yet renamed into place.
# A name is added before the file is created and discarded only after the rename or
# the removal, so a signal handler that removes every registered name can never
# miss one of ours; removing a name that is already gone is harmless.
_IN_FLIGHT: set[str] = set()


def _temporary_name(target: Path) -> str:
    """A hidden name beside ``target`` that no other writer will pick."""
    return str(target.parent / f".{target.name}.{secrets.token_hex(6)}.tmp")


def _create_temporary(target: Path) -> tuple[str, int]:
    """Create and register a new temporary file beside ``target``: (name, descriptor).

    The file is opened with mode 0o666 so that the umask, not a private 0o600, sets
    its permissions, as for a file opened the ordinary way.
    """
    for _ in range(100):
        name = _temporary_name(target)
        _IN_FLIGHT.add(name)
        try:
            fd = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0),
                         0o666)
        except FileExistsError:
            _IN_FLIGHT.discard(name)
            continue
        except BaseException:
            _IN_FLIGHT.discard(name)
            raise
        return name, fd
    raise FileExistsError(f"no free temporary name beside {str(target)!r}")  # pragma: no cover


def _sync_folder(folder: Path) -> None:
    """Flush the folder entry of a rename to the disk, where the platform allows it."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # e.g. Windows, where folders cannot be opened
        return
    try:
        os.fsync(fd)
    except OSError:  # some file systems refuse fsync on a folder; the rename stands
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """Write a file through a temporary file beside it and a rename.

    Parameters
    ----------
    path : path-like
        The file to write. Its folder must exist.

    Yields
    ------
    BinaryIO
        The open temporary file; write the whole content to it.

    Notes
    -----
    On leaving the block normally the temporary file is flushed and synced to the
    disk, given the permission bits of the file it replaces (or those the umask
    gives a new file) and renamed over ``path``. On any exception, including
    :class:`KeyboardInterrupt`, it is removed and ``path`` is left untouched.
    """
    target = Path(path)
    name, fd = _create_temporary(target)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        with contextlib.suppress(FileNotFoundError):
            st = os.stat(target)
            if (st.st_mode & 0o170000) == 0o100000:  # a regular file: keep its mode
                os.chmod(name, st.st_mode & 0o777)
        os.replace(name, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(name)
        raise
    finally:
        _IN_FLIGHT.discard(name)
    _sync_folder(target.parent)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_output`); returns the path."""
    with atomic_output(path) as fh:
        fh.write(data)
    return Path(path)


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` as UTF-8 to ``path`` atomically, newlines as given; returns the path."""
    return write_bytes(path, text.encode("utf-8"))


def temporaries() -> list[str]:
    """The temporary files now in flight (names, for inspection and tests)."""
    return sorted(_IN_FLIGHT)


def remove_temporaries() -> None:
    """Remove every temporary file in flight; for signal handlers.

    Safe at any moment: a name whose file is already renamed or removed is skipped.
    The registry is left to the writers, which discard their names as they unwind.
    """
    for name in list(_IN_FLIGHT):
        with contextlib.suppress(OSError):
            os.unlink(name)


def exit_at_once(signum: int, frame) -> None:
    """A signal handler that removes the temporary files in flight and ends the process
    with status 128 + `signum`, unwinding nothing."""
    remove_temporaries()
    os._exit(128 + signum)


def check_writable_folder(folder: str | os.PathLike[str], what: str) -> Path:
    """Check that files can be created in ``folder``, by creating and removing one.

    Parameters
    ----------
    folder : path-like
        The folder the output goes to.
    what : str
        How the message names the output, e.g. ``"--out 'r.csv'"``.

    Returns
    -------
    pathlib.Path
        The folder, resolved.

    Raises
    ------
    ParameterError
        If the folder does not exist, is not a folder, or refuses a new file
        (permissions, a read-only file system). The probe is the same temporary file
        that :func:`atomic_output` would create, so it answers for the process's
        real rights, whoever runs it.
    """
    resolved = Path(folder).resolve()
    if not resolved.exists():
        raise ParameterError(f"{what}: folder {str(resolved)!r} does not exist; create it first")
    if not resolved.is_dir():
        raise ParameterError(f"{what}: {str(resolved)!r} is not a folder")
    try:
        name, fd = _create_temporary(resolved / "probe")
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ParameterError(
            f"{what}: cannot write in folder {str(resolved)!r} ({reason})"
        ) from None
    try:
        os.close(fd)
        os.unlink(name)
    finally:
        _IN_FLIGHT.discard(name)
    return resolved
