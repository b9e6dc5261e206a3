"""drivetrain: vehicle driveline dynamics on a bond-graph core."""

from drivetrain.errors import (
    BondGraphError,
    CausalityError,
    DrivetrainError,
    FileFormatError,
    MemoryLimitError,
    ModelError,
    ParameterError,
    SimulationError,
)

__version__ = "0.1.0"

__all__ = [
    "BondGraphError",
    "CausalityError",
    "DrivetrainError",
    "FileFormatError",
    "MemoryLimitError",
    "ModelError",
    "ParameterError",
    "SimulationError",
    "__version__",
]
