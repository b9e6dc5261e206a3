"""Writing output files: whole or not at all, and checked before any computing."""

from drivetrain.io.atomic import (
    atomic_output,
    check_writable_folder,
    remove_temporaries,
    temporaries,
    write_bytes,
    write_text,
)

__all__ = [
    "atomic_output",
    "check_writable_folder",
    "remove_temporaries",
    "temporaries",
    "write_bytes",
    "write_text",
]
