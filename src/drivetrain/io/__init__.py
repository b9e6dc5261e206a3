"""Writing output files: whole or not at all, and checked before any computing."""

from drivetrain.io.atomic import (
    atomic_output,
    check_writable_folder,
    remove_temporaries,
    temporaries,
    write_bytes,
    write_text,
)
from drivetrain.io.table import csv_text

__all__ = [
    "atomic_output",
    "csv_text",
    "check_writable_folder",
    "remove_temporaries",
    "temporaries",
    "write_bytes",
    "write_text",
]
