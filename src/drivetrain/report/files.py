"""Writing the report folder: each file whole or not at all."""

from __future__ import annotations

import os
from pathlib import Path

from drivetrain.errors import ParameterError
from drivetrain.io import check_writable_folder

__all__ = ["check_output_folder", "make_output_folder"]


def check_output_folder(out_dir: str | os.PathLike[str]) -> Path:
    """The report folder as a Path; ParameterError if it cannot be made or used.

    The folder itself may be missing (it is created when the report is written), its
    parent may not: a typing error in the path should fail, not grow a tree. The
    folder that will receive the files (or its parent, which will receive the folder)
    must take a new file.
    """
    path = Path(out_dir).expanduser()
    what = f"--out {str(out_dir)!r}"
    if path.exists() and not path.is_dir():
        raise ParameterError(f"{what} exists and is not a folder")
    if path.is_dir():
        check_writable_folder(path, what)
        return path
    check_writable_folder(path.resolve().parent, what)
    return path


def make_output_folder(path: Path) -> Path:
    """Create the report folder if it is missing (its parent must exist)."""
    check_output_folder(path)
    try:
        path.mkdir(exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"--out {str(path)!r}: cannot create the folder ({exc})") from exc
    return path
