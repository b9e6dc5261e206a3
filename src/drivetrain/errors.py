"""Exceptions raised by drivetrain.

Every error a user can cause derives from :class:`DrivetrainError`; the command
line turns these into a one-line message and exit status 2.
"""

from __future__ import annotations

__all__ = [
    "DrivetrainError",
    "ParameterError",
    "BondGraphError",
    "CausalityError",
    "FileFormatError",
    "ModelError",
    "SimulationError",
    "MemoryLimitError",
]


class DrivetrainError(Exception):
    """Base class of all user-facing drivetrain errors."""


class ParameterError(DrivetrainError, ValueError):
    """A parameter has an invalid value; the message names it and what is allowed."""


class BondGraphError(DrivetrainError):
    """A bond graph is malformed (unknown element, port used twice, ...)."""


class CausalityError(BondGraphError):
    """Causality cannot be assigned (e.g. two sources impose the same variable)."""


class FileFormatError(DrivetrainError):
    """An input file (TOML, CSV) is invalid; the message names the file and key."""


class ModelError(DrivetrainError):
    """A model cannot be built or does not have what was asked of it."""


class SimulationError(DrivetrainError):
    """A simulation or analysis could not be carried out as requested."""


class MemoryLimitError(SimulationError):
    """A run would need more memory than the limit; the message gives both sizes."""
