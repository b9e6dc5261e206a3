"""Atomic output files: whole or not at all, earlier files untouched, temporaries removable."""

import os
import stat
import sys

import pytest

from drivetrain.errors import ParameterError
from drivetrain.io import (
    atomic_output,
    check_writable_folder,
    remove_temporaries,
    temporaries,
    write_bytes,
    write_text,
)

EARLIER = b"earlier result\n\x00\xff"


def umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_new_file_has_the_content_and_the_umask_permissions(tmp_path):
    target = tmp_path / "f.csv"
    assert write_text(target, "a,b\r\n1,2\n") == target
    assert target.read_bytes() == b"a,b\r\n1,2\n"  # newlines as given
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask()
    assert os.listdir(tmp_path) == ["f.csv"]
    assert temporaries() == []


def test_replacing_keeps_the_permissions_of_the_earlier_file(tmp_path):
    target = tmp_path / "f.bin"
    target.write_bytes(EARLIER)
    target.chmod(0o640)
    write_bytes(target, b"new")
    assert target.read_bytes() == b"new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640


@pytest.mark.parametrize("error", [OSError("disk full"), KeyboardInterrupt()])
def test_failure_in_the_middle_leaves_the_earlier_file_and_no_temporary(tmp_path, error):
    """Guards against a failed or interrupted write replacing an earlier result."""
    target = tmp_path / "keep.parquet"
    target.write_bytes(EARLIER)
    with pytest.raises(type(error)):
        with atomic_output(target) as fh:
            fh.write(b"half of the new")
            raise error
    assert target.read_bytes() == EARLIER
    assert os.listdir(tmp_path) == ["keep.parquet"]
    assert temporaries() == []


def test_failed_rename_leaves_nothing(tmp_path, monkeypatch):
    target = tmp_path / "f.csv"

    def refuse(*args):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(OSError, match="disk full"):
        write_text(target, "a,b\n1,2\n")
    assert list(tmp_path.iterdir()) == []


def test_into_a_missing_folder_fails_and_creates_nothing(tmp_path):
    with pytest.raises(FileNotFoundError):
        write_text(tmp_path / "missing" / "f.csv", "x")
    assert list(tmp_path.iterdir()) == []


def test_content_is_synced_before_the_rename(tmp_path, monkeypatch):
    """A crash after the rename must not leave an empty file: fsync comes first."""
    events = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (events.append("fsync"), real_fsync(fd)))
    monkeypatch.setattr(os, "replace", lambda a, b: (events.append("replace"), real_replace(a, b)))
    write_bytes(tmp_path / "f.bin", b"data")
    assert events[:2] == ["fsync", "replace"]


def test_temporary_is_hidden_beside_the_target_and_registered(tmp_path):
    target = tmp_path / "out.csv"
    with atomic_output(target) as fh:
        fh.write(b"x")
        (name,) = temporaries()
        assert os.path.dirname(name) == str(tmp_path)
        assert os.path.basename(name).startswith(".out.csv.") and name.endswith(".tmp")
        assert os.path.exists(name) and not target.exists()
    assert temporaries() == [] and not os.path.exists(name)
    assert target.read_bytes() == b"x"


def test_removing_temporaries_in_flight_leaves_the_earlier_file(tmp_path):
    """What a signal handler does: the writer then fails and the target is kept."""
    target = tmp_path / "keep.csv"
    target.write_bytes(EARLIER)
    with pytest.raises(FileNotFoundError):
        with atomic_output(target) as fh:
            fh.write(b"new")
            remove_temporaries()
            assert os.listdir(tmp_path) == ["keep.csv"]
    assert target.read_bytes() == EARLIER
    assert os.listdir(tmp_path) == ["keep.csv"] and temporaries() == []


def test_folder_check_passes_and_leaves_nothing(tmp_path):
    assert check_writable_folder(tmp_path, "--out 'x.csv'") == tmp_path.resolve()
    assert list(tmp_path.iterdir()) == [] and temporaries() == []


def test_folder_check_names_a_missing_folder(tmp_path):
    with pytest.raises(ParameterError, match=r"--out 'x.csv': folder .*missing.* does not exist"):
        check_writable_folder(tmp_path / "missing", "--out 'x.csv'")


def test_folder_check_names_a_file_that_is_no_folder(tmp_path):
    (tmp_path / "plain").write_text("x")
    with pytest.raises(ParameterError, match="plain' is not a folder"):
        check_writable_folder(tmp_path / "plain", "--out 'x.csv'")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc is Linux's")
def test_folder_check_probes_with_a_real_file():
    """/proc takes no new file even from root, although os.access says it may."""
    with pytest.raises(ParameterError, match="cannot write in folder '/proc'"):
        check_writable_folder("/proc", "--out 'x.csv'")


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0,
                    reason="root writes into a read-only folder; /proc covers the probe then")
def test_folder_check_refuses_a_read_only_folder(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(ParameterError, match="cannot write in folder.*Permission denied"):
            check_writable_folder(folder, "--out 'x.csv'")
    finally:
        folder.chmod(0o755)
