"""Writing output files: whole or not at all, and checked before any computing."""

from drivetrain._lazy import lazy_names
from drivetrain.io.atomic import (
    atomic_output,
    check_writable_folder,
    exit_at_once,
    remove_temporaries,
    temporaries,
    write_bytes,
    write_text,
)

# the table writer needs numpy; a command that writes no table (or writes it later)
# starts without it
__getattr__, __dir__ = lazy_names(__name__, {"csv_text": "table"})

__all__ = [
    "atomic_output",
    "csv_text",
    "check_writable_folder",
    "exit_at_once",
    "remove_temporaries",
    "temporaries",
    "write_bytes",
    "write_text",
]
