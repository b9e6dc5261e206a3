"""Exports of a driveline model to other tools: an FMU (FMI 2.0) with generated C source.

>>> from drivetrain.export import export_fmu
>>> # export_fmu("clutch_driveshaft.fmu", "clutch-driveshaft", v0=5.0)
"""

from drivetrain.export.fmu import CompilerError, FmuExport, export_fmu

__all__ = ["CompilerError", "FmuExport", "export_fmu"]
