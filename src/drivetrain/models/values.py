"""A model's parameter values: named by their bond-graph symbols, with units and sources.

A model is its structure (:mod:`drivetrain.models.structure`) and these values. Each
is a binding of the model's assembly: a symbol of the graph (``k_C``), its value [SI]
and where it comes from, a vehicle parameter (``clutch.stiffness``) times a scale
(0.5 for one side of an axle), a component's own parameter (``propshaft.stiffness``,
``lash.driveshaft.width``) or a value derived from several (the grade force). The unit
is the source's: the vehicle set's (:func:`drivetrain.parameters.parameter_info`), the
component parameters' (the dataclass of the section or of the custom chain's
instance), or the one a component declares with a derived value.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from functools import cache

import numpy as np

from drivetrain.errors import ModelError, ParameterError

__all__ = ["ModelParameter", "ParameterVector", "parameter_vector"]


@dataclass(frozen=True)
class ModelParameter:
    """One parameter of a model.

    Attributes
    ----------
    symbol : str
        Its symbol in the bond graph and the equations (``k_C``).
    value : float
        Its value [SI, `unit`].
    unit : str
        SI unit (``-`` for a ratio).
    source : str
        The parameter it comes from (``clutch.stiffness``), or what a derived value
        is derived from.
    scale : float
        ``value = scale * source`` (0.5 for one side of a split axle).
    """

    symbol: str
    value: float
    unit: str
    source: str
    scale: float = 1.0


class ParameterVector(Mapping):
    """A model's parameter values by symbol [SI], each with its unit and source.

    A read-only mapping ``symbol -> value``; :meth:`entry` gives the whole
    :class:`ModelParameter`.
    """

    def __init__(self, entries):
        self._entries = {e.symbol: e for e in entries}

    def __getitem__(self, symbol: str) -> float:
        return self.entry(symbol).value

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def entry(self, symbol: str) -> ModelParameter:
        """The parameter of `symbol`; ModelError naming the model's symbols if none."""
        try:
            return self._entries[symbol]
        except KeyError:
            raise ModelError(f"no parameter {symbol!r}; the model's: "
                             f"{', '.join(self._entries)}") from None

    def unit(self, symbol: str) -> str:
        """SI unit of a parameter."""
        return self.entry(symbol).unit

    @property
    def names(self) -> tuple[str, ...]:
        """Symbols in the order of the components."""
        return tuple(self._entries)

    @property
    def values(self) -> np.ndarray:
        """Values [SI] in the order of :attr:`names`."""
        return np.array([e.value for e in self._entries.values()], dtype=float)

    def to_dataframe(self):
        """One row per parameter: ``symbol, value, unit, source, scale``."""
        import pandas as pd

        return pd.DataFrame(
            [(e.symbol, e.value, e.unit, e.source, e.scale) for e in self._entries.values()],
            columns=["symbol", "value", "unit", "source", "scale"],
        )

    def __repr__(self) -> str:
        shown = ", ".join(f"{e.symbol}={e.value:g} {e.unit}" for e in self._entries.values())
        return f"ParameterVector({shown})"


@cache
def _section_parameters() -> dict[str, type]:
    """Component parameter dataclass of each section name (``dual_mass_flywheel``)."""
    # the modules that declare them
    import drivetrain.components.backlash
    import drivetrain.components.clutch_friction
    import drivetrain.components.registry  # noqa: F401
    from drivetrain.parameters._fields import ComponentParameters

    out: dict[str, type] = {}
    todo = list(ComponentParameters.__subclasses__())
    while todo:
        cls = todo.pop()
        todo.extend(cls.__subclasses__())
        out.setdefault(cls.section, cls)
    return out


def _unit(binding, instances: Mapping[str, str]) -> str:
    """The unit of a binding's source (see the module docstring)."""
    from drivetrain.components.registry import component_type
    from drivetrain.parameters import parameter_info

    if binding.unit is not None:
        return binding.unit
    path = re.sub(r"\[\d+\]$", "", binding.path)  # one ratio of a list: the list's unit
    try:
        return parameter_info(path).unit
    except ParameterError:
        pass
    section, _, field = path.rpartition(".")
    owner = _section_parameters().get(section.split(".")[0])
    if owner is None and section in instances:
        owner = component_type(instances[section]).parameters
    info = None if owner is None else owner.field_info().get(field)
    if info is None:
        raise ModelError(f"parameter {binding.symbol} ({binding.dotted}): no unit is known "
                         f"for its source {binding.path!r}")
    return info.unit


def parameter_vector(assembly, instances: Mapping[str, str] | None = None) -> ParameterVector:
    """The parameter values of an assembly's bindings, with their units.

    Parameters
    ----------
    assembly : Assembly
    instances : mapping of str to str, optional
        A custom chain's instance names and their component types (``propshaft`` ->
        ``shaft``), for the units of the instances' own parameters.
    """
    instances = instances or {}
    return ParameterVector(
        ModelParameter(b.symbol, float(b.value), _unit(b, instances), b.dotted, float(b.scale))
        for b in assembly.bindings.values()
    )
